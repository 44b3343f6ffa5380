//! The visible part of a light against an independent reference: the
//! fraction of uniformly sampled light points that a ray from P reaches past
//! every triangle (Möller–Trumbore, written here), times the light's area.

use arealight::visibility::{visible_outline, weld_triangles, LightOutline, Occluder, Visibility};
use arealight::{DVec3, ShadingPoint};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Unit square light at height 2, facing down.
fn light() -> Vec<DVec3> {
    vec![
        DVec3::new(-0.5, -0.5, 2.0),
        DVec3::new(-0.5, 0.5, 2.0),
        DVec3::new(0.5, 0.5, 2.0),
        DVec3::new(0.5, -0.5, 2.0),
    ]
}

fn visible_area(point: &ShadingPoint, occluders: &[Occluder]) -> f64 {
    let light = light();
    let contours = [light.as_slice()];
    let outline = LightOutline {
        normal: -DVec3::Z,
        contours: &contours,
    };
    match visible_outline(outline, point, occluders).unwrap().0 {
        Visibility::Unoccluded => 1.0,
        Visibility::Covered => 0.0,
        Visibility::Partial(region) => region.area(),
    }
}

/// Whether the segment from `origin` to `target` crosses the triangle
/// (Möller & Trumbore 1997), strictly between its ends.
fn blocks(origin: DVec3, target: DVec3, [a, b, c]: [DVec3; 3]) -> bool {
    let d = target - origin;
    let (e1, e2) = (b - a, c - a);
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-300 {
        return false;
    }
    let s = origin - a;
    let u = s.dot(p) / det;
    let q = s.cross(e1);
    let v = d.dot(q) / det;
    let t = e2.dot(q) / det;
    u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > 0.0 && t < 1.0
}

/// Monte Carlo visible area and its standard error.
fn reference(origin: DVec3, triangles: &[[DVec3; 3]], n: usize, seed: u64) -> (f64, f64) {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let mut seen = 0usize;
    for _ in 0..n {
        let target = DVec3::new(rng.gen::<f64>() - 0.5, rng.gen::<f64>() - 0.5, 2.0);
        if !triangles.iter().any(|&t| blocks(origin, target, t)) {
            seen += 1;
        }
    }
    let p = seen as f64 / n as f64;
    (p, (p * (1.0 - p) / n as f64).sqrt())
}

#[test]
fn random_triangles_either_orientation_match_ray_casting() {
    let mut rng = Pcg64Mcg::seed_from_u64(9);
    for case in 0..4 {
        let triangles: Vec<[DVec3; 3]> = (0..50 * (case + 1))
            .map(|_| {
                let centre = DVec3::new(
                    rng.gen_range(-0.6..0.6),
                    rng.gen_range(-0.6..0.6),
                    rng.gen_range(0.3..2.4),
                );
                let corner = |rng: &mut Pcg64Mcg| {
                    centre
                        + DVec3::new(
                            rng.gen_range(-0.15..0.15),
                            rng.gen_range(-0.15..0.15),
                            rng.gen_range(-0.3..0.3),
                        )
                };
                [corner(&mut rng), corner(&mut rng), corner(&mut rng)]
            })
            .collect();
        let origin = DVec3::new(rng.gen_range(-0.3..0.3), rng.gen_range(-0.3..0.3), 0.0);
        let point = ShadingPoint::new(origin, DVec3::new(0.1, 0.0, 1.0), DVec3::Z).unwrap();
        let soup: Vec<Occluder> = triangles.iter().map(|&t| Occluder::triangle(t)).collect();
        let exact = visible_area(&point, &soup);
        // The horizon N = (0.1, 0, 1) cuts the light at x = −20: nothing.
        let (mc, se) = reference(origin, &triangles, 40_000, case as u64);
        assert!(
            (exact - mc).abs() < 5.0 * se + 1e-9,
            "case {case}: exact {exact}, ray casting {mc} ± {se}"
        );
    }
}

/// A closed UV sphere, welded, so that only its silhouette reaches the
/// boolean.
fn sphere(centre: DVec3, radius: f64, rings: usize, segments: usize) -> Vec<[DVec3; 3]> {
    let at = |i: usize, j: usize| {
        let theta = std::f64::consts::PI * i as f64 / rings as f64;
        let phi = std::f64::consts::TAU * (j % segments) as f64 / segments as f64;
        if i == 0 {
            return centre + DVec3::Z * radius;
        }
        if i == rings {
            return centre - DVec3::Z * radius;
        }
        centre
            + radius
                * DVec3::new(
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    theta.cos(),
                )
    };
    let mut triangles = Vec::new();
    for i in 0..rings {
        for j in 0..segments {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            if i > 0 {
                triangles.push([a, b, d]);
            }
            if i + 1 < rings {
                triangles.push([b, c, d]);
            }
        }
    }
    triangles
}

#[test]
fn welded_sphere_uses_its_silhouette_and_matches_ray_casting() {
    let triangles = sphere(DVec3::new(0.1, 0.05, 1.0), 0.2, 24, 48);
    let origin = DVec3::new(0.05, -0.02, 0.0);
    let point = ShadingPoint::new(origin, DVec3::Z, DVec3::Z).unwrap();
    let welded = weld_triangles(&triangles).unwrap();
    assert!(welded
        .iter()
        .all(|o| o.neighbours.iter().all(Option::is_some)));
    let soup: Vec<Occluder> = triangles.iter().map(|&t| Occluder::triangle(t)).collect();
    let (a, b) = (visible_area(&point, &welded), visible_area(&point, &soup));
    assert!((a - b).abs() < 1e-12, "welded {a}, soup {b}");
    let (mc, se) = reference(origin, &triangles, 40_000, 1);
    assert!(
        (a - mc).abs() < 5.0 * se,
        "exact {a}, ray casting {mc} ± {se}"
    );
}
