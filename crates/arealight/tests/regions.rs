//! Regions with holes: D and S are sums of boundary terms (Tanaka–Takahashi
//! 1991, eq. 12 and 18; `docs/model.md`, §Regions), so a region with a hole
//! must give the outer polygon's values minus the hole's, wherever the hole
//! lies: around the mirror direction, across the horizon, beside it.

mod common;

use arealight::{DVec3, Kernel, Method, PolygonLight, Region, ShadingPoint};
use common::view_for_mirror;

/// Counter-clockwise seen from below (the front faces −z), at height 2.
fn rectangle(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<DVec3> {
    vec![
        DVec3::new(x0, y0, 2.0),
        DVec3::new(x0, y1, 2.0),
        DVec3::new(x1, y1, 2.0),
        DVec3::new(x1, y0, 2.0),
    ]
}

fn reversed(mut v: Vec<DVec3>) -> Vec<DVec3> {
    v.reverse();
    v
}

/// Shading points on the floor: straight below, with the mirror direction
/// through the hole's centre, and with the horizon cutting the hole.
fn points(hole_centre: DVec3) -> Vec<(&'static str, ShadingPoint)> {
    let p = DVec3::new(0.1, -0.05, 0.0);
    let to_hole = (hole_centre - p).normalize();
    // The mirror direction on E_r = to_hole.
    let view = view_for_mirror(DVec3::Z, to_hole);
    // A normal whose horizon plane passes through the hole's centre.
    let d = hole_centre - p;
    let tilted = DVec3::new(-d.z, 0.0, d.x).normalize();
    let tilted = if tilted.z < 0.0 { -tilted } else { tilted };
    vec![
        (
            "overhead",
            ShadingPoint::new(p, DVec3::Z, DVec3::new(0.3, 0.2, 1.0)).unwrap(),
        ),
        (
            "mirror through the hole",
            ShadingPoint::new(p, DVec3::Z, view).unwrap(),
        ),
        (
            "horizon across the hole",
            ShadingPoint::new(p, tilted, DVec3::new(0.2, -0.1, 1.0)).unwrap(),
        ),
        (
            "grazing, horizon across the hole",
            ShadingPoint::new(p, tilted, tilted.cross(DVec3::Y) + 0.05 * tilted).unwrap(),
        ),
    ]
}

#[test]
fn a_hole_subtracts_its_polygon_in_exact_mode() {
    let outer = rectangle(-1.0, -0.8, 1.2, 0.9);
    let holes = [
        rectangle(-0.3, -0.2, 0.4, 0.3),  // around the point's zenith
        rectangle(0.5, -0.6, 1.0, -0.1),  // off to one side
        rectangle(-0.9, 0.5, -0.5, 0.85), // near the outer boundary
    ];
    let mut checked = 0;
    for hole in holes {
        let centre = hole.iter().copied().sum::<DVec3>() / 4.0;
        let region = Region::new(vec![outer.clone(), reversed(hole.clone())]).unwrap();
        let outer_light = PolygonLight::new(outer.clone()).unwrap();
        let hole_light = PolygonLight::new(hole.clone()).unwrap();
        assert!((region.area() - (outer_light.area() - hole_light.area())).abs() < 1e-14);
        for n in [0u32, 1, 2, 7, 64, 1000] {
            let kernel = Kernel::new(f64::from(n), Method::Exact).unwrap();
            for (what, point) in points(centre) {
                let whole = kernel.shade(&region, &point);
                let (o, h) = (
                    kernel.shade(&outer_light, &point),
                    kernel.shade(&hole_light, &point),
                );
                let (d, s) = (o.diffuse - h.diffuse, o.specular - h.specular);
                assert!(
                    (whole.diffuse - d).abs() < 1e-12,
                    "{what}, n = {n}: D {} vs {d}",
                    whole.diffuse
                );
                assert!(
                    (whole.specular - s).abs() < 1e-12,
                    "{what}, n = {n}: S {} vs {s}",
                    whole.specular
                );
                assert!(
                    (arealight::diffuse(&region, &point) - d).abs() < 1e-12,
                    "{what}: D alone"
                );
                // The hole takes something away wherever it is seen.
                if h.diffuse > 1e-9 {
                    assert!(
                        whole.diffuse < o.diffuse,
                        "{what}: the hole removed nothing"
                    );
                }
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 3 * 6 * 4);
}

#[test]
fn the_mirror_direction_inside_a_hole_sees_no_lobe_peak() {
    // A narrow lobe (n = 10⁴) aimed at the middle of a hole: S is the
    // lobe's small mass over the surrounding region, far below the
    // outer polygon's alone — the winding number, not parity, decides.
    let outer = rectangle(-1.0, -1.0, 1.0, 1.0);
    let hole = rectangle(-0.4, -0.4, 0.4, 0.4);
    let region = Region::new(vec![outer.clone(), reversed(hole)]).unwrap();
    let p = DVec3::new(0.0, 0.0, 0.0);
    let point = ShadingPoint::new(p, DVec3::Z, DVec3::Z).unwrap();
    for method in [Method::Exact, Method::Chebyshev { tolerance: 1e-6 }] {
        let kernel = Kernel::new(1e4, method).unwrap();
        let whole = kernel.shade(&region, &point);
        let outer_only = kernel.shade(&PolygonLight::new(outer.clone()).unwrap(), &point);
        assert!(outer_only.specular > 0.99, "{method}: {outer_only:?}");
        assert!(whole.specular < 1e-6, "{method}: {whole:?}");
    }
}

#[test]
fn chebyshev_stays_within_its_tolerance_on_regions_with_holes() {
    let outer = rectangle(-1.0, -0.8, 1.2, 0.9);
    let hole = rectangle(-0.3, -0.2, 0.4, 0.3);
    let centre = hole.iter().copied().sum::<DVec3>() / 4.0;
    let region = Region::new(vec![outer, reversed(hole)]).unwrap();
    for n in [1.0, 16.0, 64.0, 1000.0] {
        for tolerance in [1e-3, 1e-6] {
            let chebyshev = Kernel::new(n, Method::Chebyshev { tolerance }).unwrap();
            let exact = Kernel::new(n, Method::Exact).unwrap();
            for (what, point) in points(centre) {
                let (c, e) = (
                    chebyshev.shade(&region, &point),
                    exact.shade(&region, &point),
                );
                assert!(
                    (c.specular - e.specular).abs() <= tolerance,
                    "{what}, n = {n}, tolerance {tolerance:e}: {} vs {}",
                    c.specular,
                    e.specular
                );
                assert!((c.diffuse - e.diffuse).abs() < 1e-15);
            }
        }
    }
}

#[test]
fn the_sampling_baselines_see_the_hole() {
    // Point lights and Monte Carlo over the triangulation of a region with
    // a hole converge to the exact values; without the hole they would be
    // off by the hole's share (over 10 % of D here).
    let outer = rectangle(-1.0, -0.8, 1.2, 0.9);
    let hole = rectangle(-0.3, -0.2, 0.4, 0.3);
    let region = Region::new(vec![outer.clone(), reversed(hole)]).unwrap();
    let point = ShadingPoint::new(
        DVec3::new(0.1, -0.05, 0.0),
        DVec3::Z,
        DVec3::new(0.3, 0.2, 1.0),
    )
    .unwrap();
    let exact = Kernel::new(4.0, Method::Exact)
        .unwrap()
        .shade(&region, &point);
    let outer_only = Kernel::new(4.0, Method::Exact)
        .unwrap()
        .shade(&PolygonLight::new(outer).unwrap(), &point);
    assert!(
        outer_only.diffuse > 1.1 * exact.diffuse,
        "{outer_only:?} vs {exact:?}"
    );
    for method in [
        Method::Points { count: 20_000 },
        Method::MonteCarlo {
            samples: 20_000,
            seed: 3,
        },
    ] {
        let s = Kernel::new(4.0, method).unwrap().shade(&region, &point);
        assert!(
            (s.diffuse / exact.diffuse - 1.0).abs() < 0.01,
            "{method}: D {} vs {}",
            s.diffuse,
            exact.diffuse
        );
        assert!(
            (s.specular / exact.specular - 1.0).abs() < 0.02,
            "{method}: S {} vs {}",
            s.specular,
            exact.specular
        );
    }
}
