//! Checks of the reference integrator itself (tests/common), before it is
//! used as the oracle for the kernel: against closed forms, and against the
//! library's exact recurrence and Lambert formula called directly.

mod common;

use std::f64::consts::{PI, TAU};

use arealight::internals::{clip_to_hemisphere, SphericalPolygon};
use arealight::DVec3;
use common::{ceiling, corner_form_factor, corner_solid_angle, rectangle, Config3, Factor};
use proptest::prelude::*;

const RECTANGLES: [(f64, f64, f64, f64, f64); 5] = [
    (0.0, 1.0, 0.0, 2.0, 1.0),    // foot of P at a corner
    (-0.5, 1.5, -1.0, 0.7, 0.8),  // foot inside
    (0.4, 1.3, 0.2, 0.9, 0.5),    // foot outside
    (-2.0, -0.1, -0.3, 0.3, 2.0), // outside, across one edge's line
    (-3.0, 3.0, -3.0, 3.0, 0.05), // large and close
];

#[test]
fn reference_diffuse_matches_rectangle_form_factors() {
    // Tanaka–Takahashi 1991, eq. (11): D = (1/π) ∫ N·u dω.
    for (x0, x1, y0, y1, h) in RECTANGLES {
        let got = ceiling(x0, x1, y0, y1, h).reference_diffuse();
        let expected = rectangle(corner_form_factor, x0, x1, y0, y1, h);
        assert!((got - expected).abs() < 1e-11, "{got} vs {expected}");
    }
}

#[test]
fn reference_specular_at_exponent_zero_is_the_solid_angle() {
    // Tanaka–Takahashi 1991, eq. (9) with n = 0: S = Ω / 2π.
    for (x0, x1, y0, y1, h) in RECTANGLES {
        let got = ceiling(x0, x1, y0, y1, h).reference_specular(0.0);
        let expected = rectangle(corner_solid_angle, x0, x1, y0, y1, h) / TAU;
        assert!((got - expected).abs() < 1e-11, "{got} vs {expected}");
    }
}

#[test]
fn reference_is_clipped_by_the_horizon() {
    // A vertical light beside P, half above and half below the horizon of
    // N = z: only the upper half counts, so the whole light and its upper
    // half must give the same D and S.
    let whole = Config3 {
        light: vec![
            DVec3::new(1.0, -0.5, -0.7),
            DVec3::new(1.0, -0.5, 0.7),
            DVec3::new(1.0, 0.5, 0.7),
            DVec3::new(1.0, 0.5, -0.7),
        ],
        position: DVec3::ZERO,
        normal: DVec3::Z,
        view: DVec3::new(-1.0, 0.0, 1.0),
    };
    let mut upper = whole.clone();
    upper.light[0].z = 0.0;
    upper.light[3].z = 0.0;
    let (a, b) = (whole.reference_diffuse(), upper.reference_diffuse());
    assert!(a > 0.01 && (a - b).abs() < 1e-12, "{a} vs {b}");
    let (a, b) = (whole.reference_specular(7.5), upper.reference_specular(7.5));
    assert!(a > 0.01 && (a - b).abs() < 1e-12, "{a} vs {b}");
}

#[test]
fn reference_matches_the_cone_formula_for_a_disk() {
    // A regular 256-gon of circumradius R at height h, centred above P,
    // facing down, with N = E_r = z: it lies between the cones of half-
    // angles atan(R cos(π/m) / h) and atan(R / h), so Tanaka–Takahashi
    // 1991, eq. (10) brackets S (S = 1 − cos^{n+1} ε), and Nusselt's
    // analogue brackets D (D = sin² ε).
    let (m, radius, h) = (256, 0.8, 1.0);
    let light: Vec<DVec3> = (0..m)
        .map(|k| {
            let a = -TAU * k as f64 / m as f64;
            DVec3::new(radius * a.cos(), radius * a.sin(), h)
        })
        .collect();
    let config = Config3 {
        light,
        position: DVec3::ZERO,
        normal: DVec3::Z,
        view: DVec3::Z,
    };
    let inner = (radius * (PI / m as f64).cos() / h).atan();
    let outer = (radius / h).atan();
    let d = config.reference_diffuse();
    assert!(inner.sin().powi(2) < d && d < outer.sin().powi(2));
    for n in [1.0, 4.5, 16.0, 64.0] {
        let s = config.reference_specular(n);
        let cone = |e: f64| 1.0 - e.cos().powf(n + 1.0);
        assert!(cone(inner) < s && s < cone(outer), "n = {n}: {s}");
    }
}

#[test]
fn reference_of_a_hemisphere_filling_light_is_one() {
    // Tanaka–Takahashi 1991, eq. (8)–(11): D = 1 and S = 1 for a light
    // over the whole upper hemisphere (here up to 1e-7 rad of the horizon).
    let s = 1e7;
    let config = ceiling(-s, s, -s, s, 1.0);
    assert!((config.reference_diffuse() - 1.0).abs() < 1e-10);
    for n in [1.0, 2.0, 10.0, 64.0] {
        assert!((config.reference_specular(n) - 1.0).abs() < 1e-10);
    }
}

/// The light projected and clipped as the kernel does, for comparing the
/// reference with the library's formulas called directly.
fn library_region(config: &Config3, axes: &[DVec3]) -> SphericalPolygon {
    let (light, point) = config.build();
    let mut vertices = SphericalPolygon::project(light.vertices(), point.position());
    for &m in axes {
        vertices = clip_to_hemisphere(&vertices, m);
    }
    SphericalPolygon::from_unit_vertices(vertices)
}

proptest! {
    #![proptest_config(common::seeded(48))]

    /// The reference and the exact recurrence (Arvo 1995), two unrelated
    /// methods, agree on random lights, stars and clipped cases.
    #[test]
    fn reference_agrees_with_the_exact_recurrence(
        config in common::config(),
        n in 0u32..=64,
    ) {
        let (light, point) = config.build();
        prop_assume!(light.signed_distance(point.position()) > 0.0);
        let w = point.mirror();
        let region = library_region(&config, &[point.normal(), w]);
        let exact = arealight::internals::exact_specular(&region, w, n);
        let reference = common::reference(&config, Factor::Specular { exponent: f64::from(n) });
        prop_assert!((exact - reference).abs() < 1e-10, "n = {}: {} vs {}", n, exact, reference);
        let lit = library_region(&config, &[point.normal()]);
        let lambert = arealight::internals::lambert(&lit, point.normal());
        let reference = config.reference_diffuse();
        prop_assert!((lambert - reference).abs() < 1e-10, "{} vs {}", lambert, reference);
    }
}
