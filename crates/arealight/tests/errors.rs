//! Invalid input is rejected with the right error, naming what is wrong.

use arealight::{DVec3, Error, Kernel, Method, PolygonLight, ShadingPoint, MAX_EXPONENT};

fn square() -> Vec<DVec3> {
    vec![
        DVec3::new(0.0, 0.0, 1.0),
        DVec3::new(0.0, 1.0, 1.0),
        DVec3::new(1.0, 1.0, 1.0),
        DVec3::new(1.0, 0.0, 1.0),
    ]
}

#[test]
fn non_planar_light_is_rejected() {
    let mut bent = square();
    bent[2].z = 1.2;
    let error = PolygonLight::new(bent).unwrap_err();
    match &error {
        Error::NonPlanar {
            deviation,
            tolerance,
            ..
        } => assert!(deviation > tolerance),
        other => panic!("expected NonPlanar, got {other:?}"),
    }
    let message = error.to_string();
    assert!(
        message.contains("not planar") && message.contains("vertex"),
        "{message}"
    );
    // Within the tolerance (text-file rounding) is accepted.
    let mut nearly = square();
    nearly[2].z += 1e-9;
    assert!(PolygonLight::new(nearly).is_ok());
}

#[test]
fn fewer_than_three_distinct_vertices() {
    let cases: [(Vec<DVec3>, usize); 4] = [
        (vec![], 0),
        (vec![DVec3::ONE], 1),
        (vec![DVec3::ZERO, DVec3::X], 2),
        (vec![DVec3::ZERO, DVec3::X, DVec3::X, DVec3::ZERO], 2),
    ];
    for (vertices, distinct) in cases {
        assert_eq!(
            PolygonLight::new(vertices.clone()),
            Err(Error::TooFewVertices { distinct }),
            "{vertices:?}"
        );
    }
    // Three copies of one point.
    assert!(matches!(
        PolygonLight::new(vec![DVec3::ONE; 3]),
        Err(Error::TooFewVertices { .. })
    ));
}

#[test]
fn collinear_vertices_have_zero_area() {
    let line = vec![
        DVec3::ZERO,
        DVec3::X,
        2.0 * DVec3::X,
        DVec3::new(3.0, 0.0, 0.0),
    ];
    assert_eq!(PolygonLight::new(line), Err(Error::ZeroArea));
}

#[test]
fn non_finite_coordinates_name_the_input_and_index() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut v = square();
        v[2].y = bad;
        match PolygonLight::new(v) {
            Err(Error::NonFinite { what, index, .. }) => {
                assert_eq!((what, index), ("light vertex", 2));
            }
            other => panic!("expected NonFinite, got {other:?}"),
        }
        let nan = DVec3::new(0.0, bad, 1.0);
        for (what, result) in [
            ("point", ShadingPoint::new(nan, DVec3::Z, DVec3::Z)),
            ("normal", ShadingPoint::new(DVec3::ZERO, nan, DVec3::Z)),
            ("view", ShadingPoint::new(DVec3::ZERO, DVec3::Z, nan)),
        ] {
            match result {
                Err(Error::NonFinite { what: named, .. }) => assert_eq!(named, what),
                other => panic!("expected NonFinite for {what}, got {other:?}"),
            }
        }
    }
    let message = PolygonLight::new(vec![DVec3::ZERO, DVec3::X, DVec3::new(f64::NAN, 1.0, 0.0)])
        .unwrap_err()
        .to_string();
    assert!(message.contains("light vertex 2"), "{message}");
}

#[test]
fn zero_normal_or_view() {
    assert_eq!(
        ShadingPoint::new(DVec3::ZERO, DVec3::ZERO, DVec3::Z),
        Err(Error::ZeroLength { what: "normal" })
    );
    assert_eq!(
        ShadingPoint::new(DVec3::ZERO, DVec3::Z, DVec3::ZERO),
        Err(Error::ZeroLength { what: "view" })
    );
    // Denormal lengths count as zero; tiny normal ones do not.
    assert!(ShadingPoint::new(DVec3::ZERO, DVec3::Z * 1e-320, DVec3::Z).is_err());
    assert!(ShadingPoint::new(DVec3::ZERO, DVec3::Z * 1e-300, DVec3::Z).is_ok());
}

#[test]
fn exponent_out_of_range() {
    for method in [
        Method::Exact,
        Method::Chebyshev {
            tolerance: arealight::DEFAULT_TOLERANCE,
        },
    ] {
        for n in [-1.0, -1e-300, f64::NAN, f64::INFINITY, MAX_EXPONENT * 2.0] {
            match Kernel::new(n, method) {
                Err(Error::InvalidExponent { max, .. }) => assert_eq!(max, MAX_EXPONENT),
                other => panic!("{method}, n = {n}: expected InvalidExponent, got {other:?}"),
            }
        }
        assert!(Kernel::new(MAX_EXPONENT, method).is_ok());
        assert!(Kernel::new(0.0, method).is_ok());
    }
    let message = Kernel::new(-2.0, Method::Exact).unwrap_err().to_string();
    assert!(
        message.contains("exponent") && message.contains("-2"),
        "{message}"
    );
}

#[test]
fn non_integer_exponent_in_exact_mode() {
    for n in [0.5, 1.000_000_1, 63.9, 99_999.5] {
        assert_eq!(
            Kernel::new(n, Method::Exact).err(),
            Some(Error::NonIntegerExponent { value: n })
        );
        // The Chebyshev method takes any real exponent.
        assert!(Kernel::new(
            n,
            Method::Chebyshev {
                tolerance: arealight::DEFAULT_TOLERANCE
            }
        )
        .is_ok());
    }
    let message = Kernel::new(2.5, Method::Exact).unwrap_err().to_string();
    assert!(
        message.contains("integer") && message.contains("2.5"),
        "{message}"
    );
}

#[test]
fn invalid_chebyshev_tolerance() {
    for tolerance in [0.0, -1e-6, f64::NAN, f64::INFINITY, 1e-30, 10.0] {
        assert!(
            matches!(
                Kernel::new(4.0, Method::Chebyshev { tolerance }),
                Err(Error::InvalidTolerance { .. })
            ),
            "tolerance {tolerance}"
        );
    }
}

#[test]
fn unknown_method_names() {
    for text in ["", "simpson", "chebyshev:", "chebyshev:abc", "exact:3"] {
        match text.parse::<Method>() {
            Err(Error::InvalidParameter { what, reason }) => {
                assert_eq!(what, "method");
                assert!(!reason.is_empty());
            }
            other => panic!("{text:?}: expected InvalidParameter, got {other:?}"),
        }
    }
    assert_eq!("exact".parse::<Method>(), Ok(Method::Exact));
    assert_eq!(
        "chebyshev:1e-9".parse::<Method>(),
        Ok(Method::Chebyshev { tolerance: 1e-9 })
    );
}
