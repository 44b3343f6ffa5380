//! Degenerate but valid configurations: the kernel must return the right
//! values, never NaN.

mod common;

use std::f64::consts::PI;

use arealight::{DVec3, Kernel, Method, PolygonLight, ShadingPoint};
use common::{ceiling, corner_form_factor, corner_solid_angle, rectangle, Config3};

/// Exponents checked against the reference.
const EXPONENTS: [u32; 6] = [0, 1, 2, 7, 32, 64];

/// The Chebyshev tolerances checked.
const TOLERANCES: [f64; 2] = [arealight::DEFAULT_TOLERANCE, 1e-9];

/// Which of the kernel's values to check against the reference.
#[derive(Clone, Copy, PartialEq)]
enum Check {
    /// D, and S in exact mode, to [`common::AGREEMENT`].
    Exact,
    /// S by the Chebyshev method, within each tolerance of [`TOLERANCES`].
    Chebyshev,
}

/// The disagreements of `config`'s values with the reference, one line each.
fn disagreements(what: &str, config: &Config3, check: Check) -> Vec<String> {
    let mut out = Vec::new();
    if check == Check::Exact {
        let d = config.shade(0.0, Method::Exact).diffuse;
        let reference = config.reference_diffuse();
        if (d - reference).abs() >= common::AGREEMENT {
            out.push(format!(
                "{what}: D = {d} vs reference {reference} (error {:e})",
                d - reference
            ));
        }
    }
    for n in EXPONENTS {
        let reference = config.reference_specular(f64::from(n));
        let checks: Vec<(Method, f64)> = match check {
            Check::Exact => vec![(Method::Exact, common::AGREEMENT)],
            Check::Chebyshev => TOLERANCES
                .iter()
                .map(|&t| {
                    (
                        Method::Chebyshev { tolerance: t },
                        t + common::REFERENCE_ERROR,
                    )
                })
                .collect(),
        };
        for (method, bound) in checks {
            let s = config.shade(f64::from(n), method).specular;
            if (s - reference).abs() > bound {
                out.push(format!(
                    "{what}, n = {n}, {method}: S = {s} vs reference {reference} (error {:e})",
                    s - reference
                ));
            }
        }
    }
    out
}

/// Panics listing every disagreement, if any.
fn assert_all_agree(failures: Vec<String>) {
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// D and S of `config` agree with the reference: D and exact-mode S to
/// [`common::AGREEMENT`], Chebyshev S within its tolerance.
fn assert_matches_reference(what: &str, config: &Config3) {
    let mut failures = disagreements(what, config, Check::Exact);
    failures.extend(disagreements(what, config, Check::Chebyshev));
    assert_all_agree(failures);
}

/// D and S are exactly zero for every method and several exponents.
fn assert_zero(what: &str, config: &Config3) {
    for n in [0.0, 1.0, 10.0, 1000.0] {
        for method in [
            Method::Exact,
            Method::Chebyshev {
                tolerance: arealight::DEFAULT_TOLERANCE,
            },
        ] {
            let s = config.shade(n, method);
            assert_eq!(
                (s.diffuse, s.specular),
                (0.0, 0.0),
                "{what}, n = {n}, {method}"
            );
        }
    }
}

/// A 1 × 1.4 light in the plane x = 1 facing −x (toward P = 0), spanning
/// y ∈ [−0.5, 0.5], z ∈ [z0, z0 + 1.4].
fn wall(z0: f64, normal: DVec3, view: DVec3) -> Config3 {
    let z1 = z0 + 1.4;
    Config3 {
        light: vec![
            DVec3::new(1.0, -0.5, z0),
            DVec3::new(1.0, -0.5, z1),
            DVec3::new(1.0, 0.5, z1),
            DVec3::new(1.0, 0.5, z0),
        ],
        position: DVec3::ZERO,
        normal,
        view,
    }
}

/// The view whose mirror about N = z is `mirror`.
fn view_for_mirror_about_z(mirror: DVec3) -> DVec3 {
    DVec3::new(-mirror.x, -mirror.y, mirror.z)
}

#[test]
fn point_on_or_behind_the_light_plane_gives_zero() {
    // The light emits from its front face only (Tanaka–Takahashi 1991, §2).
    let mut config = ceiling(-1.0, 1.0, -1.0, 1.0, 1.0);
    for position in [
        DVec3::new(0.2, 0.3, 1.0),   // on the plane, inside the polygon
        DVec3::new(3.0, 0.0, 1.0),   // on the plane, outside
        DVec3::new(1.0, 0.0, 1.0),   // on an edge
        DVec3::new(-1.0, -1.0, 1.0), // at a vertex
        DVec3::new(0.0, 0.0, 1.5),   // behind
        DVec3::new(0.0, 0.0, 1.0 + 1e-12),
    ] {
        for normal in [-DVec3::Z, DVec3::Z, DVec3::X, DVec3::new(0.3, 0.2, -1.0)] {
            config.position = position;
            config.normal = normal;
            config.view = normal + DVec3::new(0.1, 0.0, 0.0);
            assert_zero(&format!("P = {position}, N = {normal}"), &config);
        }
    }
}

#[test]
fn light_wholly_below_the_horizon_gives_zero() {
    // A light below P facing up: P is in front, but N·u < 0 over all of it.
    let config = Config3 {
        light: vec![
            DVec3::new(-1.0, -1.0, -1.0),
            DVec3::new(1.0, -1.0, -1.0),
            DVec3::new(1.0, 1.0, -1.0),
            DVec3::new(-1.0, 1.0, -1.0),
        ],
        position: DVec3::ZERO,
        normal: DVec3::Z,
        view: DVec3::new(0.3, 0.0, 1.0),
    };
    assert_zero("below the horizon", &config);
    // A light that touches the horizon only along its top edge.
    let touching = wall(-1.4, DVec3::Z, DVec3::new(-1.0, 0.0, 1.0));
    for n in [0.0, 1.0, 64.0] {
        for method in [
            Method::Exact,
            Method::Chebyshev {
                tolerance: arealight::DEFAULT_TOLERANCE,
            },
        ] {
            let s = touching.shade(n, method);
            assert!(s.diffuse < 1e-15 && s.specular < 1e-15, "{s:?}");
        }
    }
}

#[test]
fn light_crossing_the_horizon_matches_reference() {
    for (z0, normal) in [
        (-0.7, DVec3::Z),
        (-0.2, DVec3::new(0.3, 0.1, 1.0)),
        (-1.2, DVec3::new(-0.4, 0.2, 1.0)),
        (0.3, DVec3::new(-0.5, 0.1, 1.0)),
    ] {
        let config = wall(z0, normal, DVec3::new(-1.0, 0.3, 1.0));
        assert_matches_reference(&format!("z0 = {z0}, N = {normal}"), &config);
    }
}

#[test]
fn horizon_through_an_edge_or_a_vertex_matches_reference() {
    // Bottom edge exactly on the horizon z = 0.
    let edge = wall(0.0, DVec3::Z, DVec3::new(-1.0, 0.0, 1.0));
    assert_matches_reference("horizon through an edge", &edge);
    // A diamond whose bottom vertex lies on the horizon.
    let vertex = Config3 {
        light: vec![
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, -0.6, 0.6),
            DVec3::new(1.0, 0.0, 1.2),
            DVec3::new(1.0, 0.6, 0.6),
        ],
        ..edge.clone()
    };
    assert_matches_reference("horizon through a vertex", &vertex);
    // The horizon through one vertex and across the opposite edges.
    let across = Config3 {
        normal: DVec3::new(-0.5, 0.0, 1.0),
        ..vertex
    };
    assert_matches_reference("horizon through a vertex and across", &across);
}

#[test]
fn light_straddling_the_lobe_hemisphere_matches_reference() {
    // A wide ceiling light with E_r at low elevations: the great circle
    // E_r·u = 0 cuts it.
    for elevation in [0.05_f64, 0.3, 0.8] {
        let mirror = DVec3::new(elevation.cos(), 0.2, elevation.sin()).normalize();
        let config = Config3 {
            view: view_for_mirror_about_z(mirror),
            ..ceiling(-1.5, 2.0, -1.0, 1.2, 0.8)
        };
        assert_matches_reference(&format!("elevation {elevation}"), &config);
    }
}

#[test]
fn lobe_boundary_through_an_edge_or_a_vertex_matches_reference() {
    // Wall light z ∈ [0, 1.4] at x = 1; E_r ⟂ (1, y, 1.4) for every y puts
    // the top edge on the lobe's boundary great circle; E_r ⟂ (1, 0.5, 1.4)
    // alone puts only that vertex on it.
    let top_edge = DVec3::new(-1.4, 0.0, 1.0).normalize();
    let one_vertex = DVec3::new(-0.2, -1.0, 0.5).normalize();
    assert!(one_vertex.dot(DVec3::new(1.0, 0.5, 1.4)).abs() < 1e-15);
    for (what, mirror) in [("edge", top_edge), ("vertex", one_vertex)] {
        let config = wall(0.0, DVec3::Z, view_for_mirror_about_z(mirror));
        assert_matches_reference(&format!("lobe boundary through a {what}"), &config);
    }
}

#[test]
fn mirror_direction_at_a_vertex_or_an_edge() {
    // E_r = N = z pointing exactly at a corner of a ceiling light: two edges
    // pass through the lobe's axis and the light fills a quarter of the
    // lobe's neighbourhood, the rest being at least 45° away, so
    // S = 1/4 − O(cos^{n+1} 45°). At the middle of an edge, S → 1/2.
    let corner = ceiling(0.0, 1.0, 0.0, 1.0, 1.0);
    let middle = ceiling(-1.0, 1.0, 0.0, 1.0, 1.0);
    assert_matches_reference("E_r at a vertex", &corner);
    assert_matches_reference("E_r at an edge", &middle);
    for n in [300u32, 1000, 10_000, 100_000] {
        for (config, expected) in [(&corner, 0.25), (&middle, 0.5)] {
            let exact = config.shade(f64::from(n), Method::Exact).specular;
            assert!(
                (exact - expected).abs() < 1e-12,
                "n = {n}: exact S = {exact}"
            );
            for tolerance in TOLERANCES {
                let s = config
                    .shade(f64::from(n), Method::Chebyshev { tolerance })
                    .specular;
                assert!(
                    (s - expected).abs() <= tolerance + 1e-12,
                    "n = {n}, tolerance {tolerance:e}: S = {s}, expected {expected}"
                );
            }
        }
    }
}

#[test]
fn point_very_close_to_the_light() {
    // P at height h below the centre of a 2 × 2 ceiling light, facing it:
    // D and S (n = 0) by the closed forms, → 1 as h → 0.
    for h in [1e-3, 1e-6, 1e-9] {
        let config = ceiling(-1.0, 1.0, -1.0, 1.0, h);
        let d = config.shade(0.0, Method::Exact);
        let form_factor = rectangle(corner_form_factor, -1.0, 1.0, -1.0, 1.0, h);
        let solid_angle = rectangle(corner_solid_angle, -1.0, 1.0, -1.0, 1.0, h);
        assert!(
            (d.diffuse - form_factor).abs() < 1e-9,
            "h = {h}: D = {}",
            d.diffuse
        );
        assert!(
            (d.specular - solid_angle / (2.0 * PI)).abs() < 1e-9,
            "h = {h}: S = {}",
            d.specular
        );
        assert_matches_reference(&format!("h = {h}, facing"), &config);
    }
}

/// P at height h below a 2 × 2 ceiling light with N tilted: the horizon
/// (and here the lobe's boundary) cuts the light along lines passing
/// within about h of P, so the clipped region seen from P has nearly
/// opposite vertices and edges of nearly half a circle.
fn near_and_tilted() -> Vec<(String, Config3)> {
    let mut out = Vec::new();
    for h in [1e-3, 1e-6, 1e-9] {
        for normal in [DVec3::new(1.0, 0.0, 1.0), DVec3::new(0.2, -0.1, 1.0)] {
            let config = Config3 {
                normal,
                view: DVec3::new(-0.2, 0.4, 1.0),
                ..ceiling(-1.0, 1.0, -1.0, 1.0, h)
            };
            out.push((format!("h = {h:e}, N = {normal}"), config));
        }
    }
    out
}

#[test]
fn point_very_close_to_the_light_with_a_tilted_horizon_exact() {
    let failures = near_and_tilted()
        .iter()
        .flat_map(|(what, config)| disagreements(what, config, Check::Exact))
        .collect();
    assert_all_agree(failures);
}

#[test]
fn point_very_close_to_the_light_with_a_tilted_horizon_chebyshev() {
    let failures = near_and_tilted()
        .iter()
        .flat_map(|(what, config)| disagreements(what, config, Check::Chebyshev))
        .collect();
    assert_all_agree(failures);
}

#[test]
fn collinear_and_repeated_vertices_change_nothing() {
    let clean = ceiling(-0.5, 1.0, -0.3, 0.8, 0.9);
    let v = &clean.light;
    let messy = Config3 {
        light: vec![
            v[0],
            v[0],
            v[0].lerp(v[1], 0.25),
            v[0].lerp(v[1], 0.75),
            v[1],
            v[2],
            v[2],
            v[2].lerp(v[3], 0.5),
            v[3],
            v[0],
        ],
        view: DVec3::new(0.3, -0.2, 1.0),
        ..clean.clone()
    };
    let clean = Config3 {
        view: messy.view,
        ..clean
    };
    for n in [0.0, 1.0, 5.0, 64.0, 1000.0] {
        for method in [
            Method::Exact,
            Method::Chebyshev {
                tolerance: arealight::DEFAULT_TOLERANCE,
            },
        ] {
            let (a, b) = (clean.shade(n, method), messy.shade(n, method));
            assert!((a.diffuse - b.diffuse).abs() < 1e-13, "{a:?} vs {b:?}");
            assert!((a.specular - b.specular).abs() < 1e-13, "{a:?} vs {b:?}");
        }
    }
}

#[test]
fn tiny_distant_light_approaches_a_point_source() {
    // A light of area A at distance r seen at angle ψ from its normal:
    // D → A cos ψ (N·u) / (π r²), S → ((n+1)/2π) (E_r·u)^n A cos ψ / r²
    // (Tanaka–Takahashi 1991, eq. 3 and 9), to second order in size/r.
    let size = 1e-4;
    let centre = DVec3::new(3.0, 4.0, 12.0);
    let light_normal = DVec3::new(-0.2, -0.3, -1.0).normalize();
    let light = common::place(
        &[[-size, -size], [size, -size], [size, size], [-size, size]],
        centre,
        light_normal,
    );
    let area = 4.0 * size * size;
    let normal = DVec3::new(0.1, 0.2, 1.0).normalize();
    let mirror = (centre + DVec3::new(0.5, -0.3, 0.0)).normalize();
    let view = 2.0 * normal.dot(mirror) * normal - mirror;
    let (light, point) = (
        PolygonLight::new(light).unwrap(),
        ShadingPoint::new(DVec3::ZERO, normal, view).unwrap(),
    );
    let r = centre.length();
    let u = centre / r;
    let solid_angle = area * (-u).dot(light_normal) / (r * r);
    for n in [0u32, 1, 8, 64] {
        let s = Kernel::new(f64::from(n), Method::Exact)
            .unwrap()
            .shade(&light, &point);
        let d_point = normal.dot(u) * solid_angle / PI;
        let s_point =
            (f64::from(n) + 1.0) / (2.0 * PI) * point.mirror().dot(u).powi(n as i32) * solid_angle;
        assert!(
            (s.diffuse / d_point - 1.0).abs() < 1e-6,
            "D = {} vs {d_point}",
            s.diffuse
        );
        assert!(
            (s.specular / s_point - 1.0).abs() < 1e-5,
            "S = {} vs {s_point}",
            s.specular
        );
    }
}

#[test]
fn grazing_view_and_normal_are_finite() {
    // View in the tangent plane (E_r = E mirrored stays in it) and views
    // from below the surface: valid input, finite values in [0, 1].
    let config = wall(-0.3, DVec3::Z, DVec3::X);
    for view in [
        DVec3::X,
        -DVec3::X,
        DVec3::new(0.0, 1.0, 0.0),
        DVec3::new(0.5, 0.0, -1.0),
        -DVec3::Z,
    ] {
        for n in [0.0, 1.0, 3.5, 64.0, 1e4] {
            let config = Config3 {
                view,
                ..config.clone()
            };
            for method in [
                Method::Chebyshev {
                    tolerance: arealight::DEFAULT_TOLERANCE,
                },
                Method::Exact,
            ] {
                if method == Method::Exact && n != (n as u32) as f64 {
                    continue;
                }
                let s = config.shade(n, method);
                assert!((0.0..=1.0).contains(&s.diffuse) && (0.0..=1.0).contains(&s.specular));
            }
            if n <= 64.0 {
                let s = config
                    .shade(n, Method::Chebyshev { tolerance: 1e-9 })
                    .specular;
                let reference = config.reference_specular(n);
                assert!(
                    (s - reference).abs() <= 1e-9 + common::REFERENCE_ERROR,
                    "view {view}, n = {n}: S = {s} vs {reference}"
                );
            }
        }
    }
}
