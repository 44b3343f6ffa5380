//! Properties of D and S that hold whatever the configuration: range,
//! limits, additivity and invariance.

mod common;

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use arealight::{DVec3, Kernel, Method, PolygonLight, Shading, ShadingPoint};
use common::{ceiling, Config3};
use glam::DQuat;
use proptest::prelude::*;

/// The methods under test: exact mode, and the Chebyshev method at its
/// default and at a tight tolerance, with the absolute error each may make.
const METHODS: [(Method, f64); 3] = [
    (Method::Exact, common::EXACT_ROUNDING),
    (
        Method::Chebyshev {
            tolerance: arealight::DEFAULT_TOLERANCE,
        },
        arealight::DEFAULT_TOLERANCE,
    ),
    (Method::Chebyshev { tolerance: 1e-9 }, 1e-9),
];

/// D and S of `config` with one kernel.
fn shade(kernel: &Kernel, config: &Config3) -> Shading {
    let (light, point) = config.build();
    kernel.shade(&light, &point)
}

proptest! {
    #![proptest_config(common::seeded(200))]

    /// D and S lie in [0, 1] and are never NaN (Tanaka–Takahashi 1991,
    /// eq. 9–11 normalise both), for exponents up to the kernel's maximum.
    #[test]
    fn factors_are_finite_and_in_the_unit_interval(
        config in common::config(),
        n in common::log_uniform_exponent(arealight::MAX_EXPONENT),
        fraction in 0.0..1.0f64,
    ) {
        let real = f64::from(n) + if n < 100_000 { fraction } else { 0.0 };
        let kernels = [
            Kernel::new(f64::from(n), Method::Exact).unwrap(),
            Kernel::new(real, Method::default()).unwrap(),
        ];
        for kernel in &kernels {
            let s = shade(kernel, &config);
            prop_assert!((0.0..=1.0).contains(&s.diffuse), "D = {}", s.diffuse);
            prop_assert!((0.0..=1.0).contains(&s.specular), "S = {}", s.specular);
        }
    }

    /// Splitting a light into two polygons adds D and S: a convex quad cut
    /// along a diagonal, a star cut through its centre into two halves
    /// (each with a collinear vertex at the centre).
    #[test]
    fn splitting_a_light_adds_up(
        quad in common::convex_quad(),
        star in common::star(),
        light_normal in common::unit_vector(),
        aim in common::aim(),
        r in (common::unit_vector(), common::unit_vector(), prop::array::uniform2(-1.0..1.0f64)),
        n in 0u32..=256,
    ) {
        let centre = DVec3::new(0.3, -0.2, 0.1);
        let splits = [
            (quad.clone(), vec![quad[0], quad[1], quad[2]], vec![quad[0], quad[2], quad[3]]),
            (
                star.clone(),
                std::iter::once([0.0, 0.0]).chain(star[0..=5].iter().copied()).collect(),
                std::iter::once([0.0, 0.0])
                    .chain(star[5..].iter().copied())
                    .chain(std::iter::once(star[0]))
                    .collect(),
            ),
        ];
        let kernels = METHODS.map(|(method, error)| {
            (Kernel::new(f64::from(n), method).unwrap(), method, error)
        });
        for (whole, left, right) in splits {
            let config = common::make_config(&whole, light_normal, centre, aim, r.0, r.1, r.2);
            let part = |shape: &[[f64; 2]]| Config3 {
                light: common::place(shape, centre, light_normal),
                ..config.clone()
            };
            let (a, b) = (part(&left), part(&right));
            for (kernel, method, error) in &kernels {
                let (sw, sa, sb) = (shade(kernel, &config), shade(kernel, &a), shade(kernel, &b));
                prop_assert!(
                    (sa.diffuse + sb.diffuse - sw.diffuse).abs() < 1e-12,
                    "D: {} + {} vs {}", sa.diffuse, sb.diffuse, sw.diffuse
                );
                // Each of the three values may be off by the method's error.
                prop_assert!(
                    (sa.specular + sb.specular - sw.specular).abs() <= 3.0 * *error,
                    "{}: S: {} + {} vs {}", method, sa.specular, sb.specular, sw.specular
                );
            }
        }
    }

    /// D and S do not change under translation, rotation, uniform scaling
    /// (1e-6 … 1e6) of the whole scene, nor under a cyclic shift of the
    /// light's vertex list.
    #[test]
    fn invariant_under_motions_scaling_and_vertex_shifts(
        config in common::config(),
        rotation in common::rotation(),
        offset in prop::array::uniform3(-10.0..10.0f64),
        log_scale in -6.0..6.0f64,
        shift in 0usize..10,
        n in common::log_uniform_exponent(1e4),
    ) {
        let scale = 10f64.powf(log_scale);
        let offset = DVec3::from(offset);
        // Offsets proportional to the scale: a tiny scene far from the
        // origin would lose its geometry to rounding, whatever the method.
        let moved = config.mapped(
            |x| scale * (rotation * x + offset),
            |d| rotation * d,
        );
        let mut shifted = config.clone();
        let k = shift % shifted.light.len();
        shifted.light.rotate_left(k);
        for (method, error) in METHODS {
            let kernel = Kernel::new(f64::from(n), method).unwrap();
            let base = shade(&kernel, &config);
            for (what, other) in [("moved", &moved), ("shifted", &shifted)] {
                let s = shade(&kernel, other);
                prop_assert!(
                    (s.diffuse - base.diffuse).abs() < 1e-10,
                    "{} D: {} vs {}", what, s.diffuse, base.diffuse
                );
                // Both values are within the method's error of the same S;
                // exact mode must agree to rounding.
                let bound = if method == Method::Exact { 1e-10 } else { 2.0 * error };
                prop_assert!(
                    (s.specular - base.specular).abs() <= bound,
                    "{} {} S: {} vs {}", what, method, s.specular, base.specular
                );
            }
        }
    }
}

#[test]
fn hemisphere_filling_light_gives_one() {
    // A 2e7 × 2e7 light at height 1 fills the upper hemisphere up to 1e-7
    // rad from the horizon: D = 1 (Tanaka–Takahashi 1991, eq. 11), and S is
    // at least the share of a cone of half-angle ε around E_r that lies in
    // it, 1 − cos^{n+1} ε (eq. 10), ε being E_r's elevation; S = 1 for
    // E_r = N.
    let half = 1e7;
    let config = ceiling(-half, half, -half, half, 1.0);
    let (light, _) = config.build();
    for n in [1u32, 2, 16, 64, 1000, 10_000, 100_000] {
        for (method, error) in METHODS {
            let kernel = Kernel::new(f64::from(n), method).unwrap();
            for elevation in [FRAC_PI_2, 1.2, 0.7, 0.3, 0.05] {
                // View mirrored so that E_r has this elevation.
                let view = DVec3::new(-elevation.cos(), 0.0, elevation.sin());
                let point = ShadingPoint::new(DVec3::ZERO, DVec3::Z, view).unwrap();
                let s = kernel.shade(&light, &point);
                assert!((s.diffuse - 1.0).abs() < 1e-9, "D = {}", s.diffuse);
                let cone = 1.0 - elevation.cos().powf(f64::from(n) + 1.0);
                assert!(
                    s.specular >= cone - error - 1e-9 && s.specular <= 1.0,
                    "elevation {elevation}, n = {n}, {method}: S = {} < {cone}",
                    s.specular
                );
                if elevation == FRAC_PI_2 {
                    assert!(
                        (s.specular - 1.0).abs() <= error + 1e-9,
                        "S = {}",
                        s.specular
                    );
                }
            }
        }
    }
}

#[test]
fn disk_light_obeys_the_cone_formula() {
    // A regular 256-gon of radius R at height h centred above P, N = E_r =
    // axis: it lies between the cones of half-angles atan(R cos(π/m)/h) and
    // atan(R/h), so S lies between their values 1 − cos^{n+1} ε
    // (Tanaka–Takahashi 1991, eq. 10) and D between sin² ε.
    let (m, radius, h) = (256, 0.6, 1.0);
    let vertices: Vec<DVec3> = (0..m)
        .map(|k| {
            let a = -TAU * k as f64 / m as f64;
            DVec3::new(radius * a.cos(), radius * a.sin(), h)
        })
        .collect();
    let light = PolygonLight::new(vertices).unwrap();
    let point = ShadingPoint::new(DVec3::ZERO, DVec3::Z, DVec3::Z).unwrap();
    let inner = (radius * (PI / m as f64).cos() / h).atan();
    let outer = (radius / h).atan();
    for n in [0u32, 1, 4, 16, 64, 1000, 10_000, 100_000] {
        let cone = |e: f64| 1.0 - e.cos().powf(f64::from(n) + 1.0);
        for (method, error) in METHODS {
            let s = Kernel::new(f64::from(n), method)
                .unwrap()
                .shade(&light, &point);
            assert!(
                inner.sin().powi(2) <= s.diffuse && s.diffuse <= outer.sin().powi(2),
                "D = {}",
                s.diffuse
            );
            assert!(
                cone(inner) - error <= s.specular && s.specular <= cone(outer) + error,
                "n = {n}, {method}: {} ≤ {} ≤ {}",
                cone(inner),
                s.specular,
                cone(outer)
            );
        }
    }
}

#[test]
fn quarter_turns_change_nothing() {
    // A fixed star under quarter turns about each axis: the same D and S
    // to 1e-12.
    let star = common::place(
        &common::star_2d(0.8, 0.45, 0.3),
        DVec3::new(0.1, 0.2, 1.5),
        -DVec3::Z,
    );
    let config = Config3 {
        light: star,
        position: DVec3::ZERO,
        normal: DVec3::new(0.1, 0.0, 1.0),
        view: DVec3::new(-0.2, 0.3, 1.0),
    };
    let kernel = Kernel::new(32.0, Method::Exact).unwrap();
    let base = shade(&kernel, &config);
    assert!(base.diffuse > 0.05 && base.specular > 0.05, "{base:?}");
    for axis in [DVec3::X, DVec3::Y, DVec3::Z] {
        for quarter in 1..4 {
            let q = DQuat::from_axis_angle(axis, FRAC_PI_2 * f64::from(quarter));
            let s = shade(&kernel, &config.mapped(|x| q * x, |d| q * d));
            assert!((s.diffuse - base.diffuse).abs() < 1e-12);
            assert!((s.specular - base.specular).abs() < 1e-12);
        }
    }
}
