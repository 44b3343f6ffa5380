//! The visible part of a light against an independent reference: the
//! fraction of uniformly sampled light points that a ray from P reaches past
//! every triangle (Möller–Trumbore, written here), times the light's area.

use arealight::{visible_region, weld_triangles, Occluder, Visibility};
use arealight::{DVec3, Kernel, Method, PolygonLight, Region, ShadingPoint};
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
    let light = PolygonLight::new(light()).unwrap();
    match visible_region(&light, point, occluders).unwrap() {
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

/// The visible area of the unit square light at height 2 seen from the
/// origin past `triangles` (all between heights 0 and 2), by slabs: the
/// shadows' corners, their edges' crossings with each other and with the
/// light's sides cut x into slabs in which
/// every shadow's cross-section, clipped to the light, is an interval
/// whose ends move linearly and in the same order, so the uncovered length
/// is linear in x and the midpoint rule is exact. Independent of the boolean and its grid.
fn slab_area(triangles: &[[DVec3; 3]]) -> f64 {
    let shadows: Vec<[[f64; 2]; 3]> = triangles
        .iter()
        .map(|t| t.map(|q| [2.0 * q.x / q.z, 2.0 * q.y / q.z]))
        .collect();
    let edges: Vec<[[f64; 2]; 2]> = shadows
        .iter()
        .flat_map(|s| (0..3).map(move |i| [s[i], s[(i + 1) % 3]]))
        .collect();
    let mut cuts: Vec<f64> = vec![-0.5, 0.5];
    cuts.extend(shadows.iter().flatten().map(|q| q[0]));
    // Where an edge crosses the light's sides y = ±0.5, the clipped
    // cross-section bends.
    for [a, b] in &edges {
        for side in [-0.5, 0.5] {
            let t = (side - a[1]) / (b[1] - a[1]);
            if (0.0..=1.0).contains(&t) {
                cuts.push(a[0] + t * (b[0] - a[0]));
            }
        }
    }
    for (i, [a, b]) in edges.iter().enumerate() {
        for [c, d] in &edges[i + 1..] {
            let (r, s) = ([b[0] - a[0], b[1] - a[1]], [d[0] - c[0], d[1] - c[1]]);
            let det = r[0] * s[1] - r[1] * s[0];
            if det == 0.0 {
                continue;
            }
            let w = [c[0] - a[0], c[1] - a[1]];
            let (t, u) = (
                (w[0] * s[1] - w[1] * s[0]) / det,
                (w[0] * r[1] - w[1] * r[0]) / det,
            );
            if (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u) {
                cuts.push(a[0] + t * r[0]);
            }
        }
    }
    cuts.retain(|x| (-0.5..=0.5).contains(x));
    cuts.sort_by(f64::total_cmp);
    cuts.windows(2)
        .map(|w| (w[1] - w[0]) * uncovered_length(&shadows, 0.5 * (w[0] + w[1])))
        .sum()
}

/// The length of the light's cross-section at `x` (y in [−0.5, 0.5]) that
/// no shadow covers.
fn uncovered_length(shadows: &[[[f64; 2]; 3]], x: f64) -> f64 {
    let mut spans: Vec<[f64; 2]> = shadows
        .iter()
        .filter_map(|s| {
            let ys: Vec<f64> = (0..3)
                .filter_map(|i| {
                    let (a, b) = (s[i], s[(i + 1) % 3]);
                    let t = (x - a[0]) / (b[0] - a[0]);
                    (0.0..=1.0).contains(&t).then(|| a[1] + t * (b[1] - a[1]))
                })
                .collect();
            let lo = ys.iter().copied().fold(f64::INFINITY, f64::min).max(-0.5);
            let hi = ys
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max)
                .min(0.5);
            (lo < hi).then_some([lo, hi])
        })
        .collect();
    spans.sort_by(|p, q| p[0].total_cmp(&q[0]));
    let (mut covered, mut reach) = (0.0, -0.5);
    for [lo, hi] in spans {
        if hi > reach {
            covered += hi - lo.max(reach);
            reach = hi;
        }
    }
    1.0 - covered
}

/// Triangles that each have one edge in a plane through P: all those
/// edges' shadows fall on one line of the light's plane, and the grid puts
/// their ends up to half a cell to either side of it. Before the edges
/// were split at nearby ends, the boolean's rounds multiplied the pieces
/// there: 35 s for this case, a region of 229,003 edges (134 now) and an
/// area off by 1.9e-8 relative.
#[test]
fn many_edges_on_one_line_through_the_point_give_the_slab_area() {
    let mut rng = Pcg64Mcg::seed_from_u64(17);
    // The plane through P = 0 spanned by (1, 0.3, 0) and z; its normal n.
    let along = |s: f64, z: f64| DVec3::new(s, 0.3 * s, z);
    let n = DVec3::new(-0.3, 1.0, 0.0).normalize();
    let triangles: Vec<[DVec3; 3]> = (0..50)
        .map(|_| {
            let mut corner = || along(rng.gen_range(-0.25..0.25), rng.gen_range(0.8..1.6));
            let (a, b) = (corner(), corner());
            let off = 0.5 * (a + b)
                + rng.gen_range(0.05..0.3) * n
                + 0.2 * DVec3::X * rng.gen_range(-1.0..1.0);
            [a, b, off]
        })
        .collect();
    let point = ShadingPoint::new(DVec3::ZERO, DVec3::Z, DVec3::Z).unwrap();
    let soup: Vec<Occluder> = triangles.iter().map(|&t| Occluder::triangle(t)).collect();
    let light = PolygonLight::new(light()).unwrap();
    let Visibility::Partial(region) = visible_region(&light, &point, &soup).unwrap() else {
        panic!("the triangles cover part of the light");
    };
    let reference = slab_area(&triangles);
    assert!(
        (region.area() - reference).abs() < 1e-12,
        "boolean {}, slabs {reference}",
        region.area()
    );
    // 150 shadow edges and the light's 4 cross at most 11,781 times.
    assert!(
        region.edge_count() < 2 * (154 + 11_781),
        "{} edges",
        region.edge_count()
    );
}

/// Random soups against the slab integration: triangles with an edge in
/// one of a few planes through P, triangles whose corners come from a
/// small shared pool, and free triangles, all between heights 0.3 and 1.95
/// (so their shadows need no clipping in the reference). Before the edges
/// were split at nearby ends, 20 of these 60 cases missed the slab area by
/// more than 1e-12 (by up to 9.0e-10), and 18 took over a second (up to
/// 30 s; 131 s in all).
#[test]
fn random_soups_with_shared_corners_and_lines_give_the_slab_area() {
    let point = ShadingPoint::new(DVec3::ZERO, DVec3::Z, DVec3::Z).unwrap();
    for case in 0..60 {
        let mut rng = Pcg64Mcg::seed_from_u64(1000 + case);
        let triangles = random_soup(&mut rng);
        assert_slab_area(&point, &triangles, &format!("case {case}"));
    }
}

/// 10 to 150 triangles of the three kinds the test above names.
fn random_soup(rng: &mut Pcg64Mcg) -> Vec<[DVec3; 3]> {
    let planes: Vec<DVec3> = (0..rng.gen_range(1..4))
        .map(|_| {
            let a: f64 = rng.gen_range(0.0..std::f64::consts::PI);
            DVec3::new(a.cos(), a.sin(), 0.0)
        })
        .collect();
    let pool: Vec<DVec3> = (0..rng.gen_range(6..30))
        .map(|_| {
            DVec3::new(
                rng.gen_range(-0.35..0.35),
                rng.gen_range(-0.35..0.35),
                rng.gen_range(0.5..1.8),
            )
        })
        .collect();
    let n = rng.gen_range(10..150);
    let mut triangles = Vec::with_capacity(n);
    while triangles.len() < n {
        let t = match rng.gen_range(0..3) {
            0 => {
                // Two corners in the plane through P spanned by d and z.
                let d = planes[rng.gen_range(0..planes.len())];
                let mut corner =
                    || d * rng.gen_range(-0.3..0.3) + DVec3::Z * rng.gen_range(0.5..1.8);
                let (a, b) = (corner(), corner());
                let side = if rng.gen_bool(0.5) { 1.0 } else { -1.0 };
                let off = side * rng.gen_range(0.02..0.3) * DVec3::new(-d.y, d.x, 0.0);
                [
                    a,
                    b,
                    0.5 * (a + b) + off + DVec3::Z * rng.gen_range(-0.2..0.2),
                ]
            }
            1 => {
                let k = [0; 3].map(|_| rng.gen_range(0..pool.len()));
                if k[0] == k[1] || k[1] == k[2] || k[0] == k[2] {
                    continue;
                }
                k.map(|i| pool[i])
            }
            _ => triangle_about(rng, 0.4, 0.5..1.8, DVec3::splat(0.2)),
        };
        if t.iter().all(|v| v.z > 0.3 && v.z < 1.95) {
            triangles.push(t);
        }
    }
    triangles
}

/// A triangle whose corners lie within `spread` (per axis) of a centre
/// drawn with |x|, |y| < `reach` and z in `heights`.
fn triangle_about(
    rng: &mut Pcg64Mcg,
    reach: f64,
    heights: std::ops::Range<f64>,
    spread: DVec3,
) -> [DVec3; 3] {
    let c = DVec3::new(
        rng.gen_range(-reach..reach),
        rng.gen_range(-reach..reach),
        rng.gen_range(heights),
    );
    [0; 3].map(|_| {
        c + DVec3::new(
            rng.gen_range(-spread.x..spread.x),
            rng.gen_range(-spread.y..spread.y),
            rng.gen_range(-spread.z..spread.z),
        )
    })
}

/// The visible region of the unit square light at height 2 behind the
/// square occluder [a, b]² at height 1, seen from P on the floor: the
/// central projection from P = (p, q, 0) maps (x, y, 1) to (2x − p, 2y − q, 2),
/// so the shadow is a square, and light minus shadow is built by hand.
fn occluder_square(a: f64, b: f64) -> Vec<[DVec3; 3]> {
    let c = |x: f64, y: f64| DVec3::new(x, y, 1.0);
    vec![[c(a, a), c(b, a), c(b, b)], [c(a, a), c(b, b), c(a, b)]]
}

fn hand_built(contours: Vec<Vec<[f64; 2]>>) -> Region {
    Region::new(
        contours
            .into_iter()
            .map(|c| c.into_iter().map(|[x, y]| DVec3::new(x, y, 2.0)).collect())
            .collect(),
    )
    .unwrap()
}

#[test]
fn square_over_parallel_square_matches_the_hand_built_region() {
    // Tanaka–Takahashi 1991, eq. 12 (D) and eq. 18–25 (S), over the visible
    // region (Tanaka & Takahashi 1997: the same integrals over the uncovered
    // part of the light).
    let light = PolygonLight::new(light()).unwrap();
    let kernels = [
        Kernel::new(20.0, Method::Exact).unwrap(),
        Kernel::new(37.5, Method::Chebyshev { tolerance: 1e-9 }).unwrap(),
    ];
    // (P, occluder, region): the light seen from below runs (−,−) → (−,+)
    // → (+,+) → (+,−) counter-clockwise; holes the other way.
    let (h0, h1) = (-0.1, 0.15);
    let cases = [
        // Shadow [2·h0 − p, 2·h1 − p]² strictly inside: a square hole.
        (
            [0.05, -0.02],
            (h0, h1),
            vec![
                vec![[-0.5, -0.5], [-0.5, 0.5], [0.5, 0.5], [0.5, -0.5]],
                vec![[-0.25, -0.18], [0.25, -0.18], [0.25, 0.32], [-0.25, 0.32]],
            ],
        ),
        // Occluder [0.1, 0.4]² from P = (0, 0): shadow [0.2, 0.8]², cut by
        // the light's corner: an L-shaped region with two new vertices.
        (
            [0.0, 0.0],
            (0.1, 0.4),
            vec![vec![
                [-0.5, -0.5],
                [-0.5, 0.5],
                [0.2, 0.5],
                [0.2, 0.2],
                [0.5, 0.2],
                [0.5, -0.5],
            ]],
        ),
    ];
    for (k, (p, (a, b), contours)) in cases.into_iter().enumerate() {
        let region = hand_built(contours);
        let occluders = occluder_square(a, b);
        for view in [
            DVec3::Z,
            DVec3::new(0.4, -0.3, 1.0),
            DVec3::new(-1.0, 0.2, 0.5),
        ] {
            for normal in [DVec3::Z, DVec3::new(0.2, 0.1, 1.0)] {
                let point = ShadingPoint::new(DVec3::new(p[0], p[1], 0.0), normal, view).unwrap();
                for kernel in &kernels {
                    let got = kernel.shade_occluded(&light, &point, &occluders).unwrap();
                    let want = kernel.shade(&region, &point);
                    assert!(
                        (got.diffuse - want.diffuse).abs() <= 1e-12
                            && (got.specular - want.specular).abs() <= 1e-12,
                        "case {k}: {got:?} against {want:?}"
                    );
                    assert!(
                        got.diffuse > 0.0 && got.diffuse < kernel.shade(&light, &point).diffuse
                    );
                }
            }
        }
    }
}

#[test]
fn edge_cases_give_finite_shading_in_the_unit_interval() {
    let light = PolygonLight::new(light()).unwrap();
    let kernel = Kernel::new(30.0, Method::Exact).unwrap();
    let p = DVec3::new(0.1, 0.05, 0.0);
    let point = ShadingPoint::new(p, DVec3::Z, DVec3::new(0.3, 0.1, 1.0)).unwrap();
    let cases: Vec<(&str, Vec<[DVec3; 3]>)> = vec![
        (
            "touching the receiver at P",
            vec![[
                p,
                p + DVec3::new(0.6, 0.1, 1.0),
                p + DVec3::new(-0.2, 0.5, 1.2),
            ]],
        ),
        (
            "lying on the receiver around P",
            vec![[
                DVec3::new(-1.0, -1.0, 0.0),
                DVec3::new(1.0, -1.0, 0.0),
                DVec3::new(0.0, 1.0, 0.0),
            ]],
        ),
        (
            "crossing the light's plane",
            vec![[
                DVec3::new(-1.0, 0.1, 1.0),
                DVec3::new(1.0, 0.1, 1.0),
                DVec3::new(0.0, 0.3, 3.0),
            ]],
        ),
        (
            "behind P",
            vec![[
                DVec3::new(-1.0, -1.0, -0.5),
                DVec3::new(1.0, -1.0, -0.5),
                DVec3::new(0.0, 1.0, -0.5),
            ]],
        ),
        (
            "a shadow edge through P's line of sight to a light corner",
            // The occluder's edge x = 0.3 at height 1 projects from
            // P = (0.1, ·, 0) to x = 0.5: exactly the light's edge.
            occluder_square(0.3, 0.45),
        ),
    ];
    for (what, occluders) in cases {
        let s = kernel.shade_occluded(&light, &point, &occluders).unwrap();
        for v in [s.diffuse, s.specular] {
            assert!(v.is_finite() && (0.0..=1.0).contains(&v), "{what}: {s:?}");
        }
    }
    // A point exactly on a shadow boundary: the occluder [0, 0.2]² projects
    // from the origin to [0, 0.4]², whose edge x = 0 passes over P's own
    // vertical line; and a point on the penumbra's outer boundary.
    for p in [DVec3::ZERO, DVec3::new(-0.5, 0.0, 0.0)] {
        let point = ShadingPoint::new(p, DVec3::Z, DVec3::Z).unwrap();
        let s = kernel
            .shade_occluded(&light, &point, &occluder_square(0.0, 0.2))
            .unwrap();
        assert!(s.diffuse.is_finite() && (0.0..=1.0).contains(&s.diffuse));
        assert!(s.specular.is_finite() && (0.0..=1.0).contains(&s.specular));
    }
}

#[test]
fn non_finite_occluders_are_named() {
    let light = PolygonLight::new(light()).unwrap();
    let kernel = Kernel::new(10.0, Method::Exact).unwrap();
    let point = ShadingPoint::new(DVec3::ZERO, DVec3::Z, DVec3::Z).unwrap();
    let bad = [
        [DVec3::ZERO, DVec3::X, DVec3::Y],
        [DVec3::ZERO, DVec3::new(f64::INFINITY, 0.0, 1.0), DVec3::Y],
    ];
    match kernel.shade_occluded(&light, &point, &bad) {
        Err(arealight::Error::NonFinite { what, index, .. }) => {
            assert_eq!((what, index), ("occluder corner", 4));
        }
        other => panic!("expected a non-finite error, got {other:?}"),
    }
}

/// Dense soups against the slab integration: 200 to 410 small triangles
/// over the light's middle, whose shadows overlap many times over: 585 to
/// 1216 boundary edges with 1553 to 4941 hot pixels (ends and crossings,
/// measured).
#[test]
fn dense_soups_give_the_slab_area() {
    let point = ShadingPoint::new(DVec3::ZERO, DVec3::Z, DVec3::Z).unwrap();
    for case in 0..4 {
        let mut rng = Pcg64Mcg::seed_from_u64(2000 + case);
        let count = 200 + 70 * case as usize;
        let spread = DVec3::new(0.06, 0.06, 0.05);
        let triangles: Vec<[DVec3; 3]> = (0..count)
            .map(|_| triangle_about(&mut rng, 0.3, 0.8..1.6, spread))
            .collect();
        let area = assert_slab_area(&point, &triangles, &format!("soup {case}"));
        assert!(
            area > 0.05 && area < 0.95,
            "soup {case}: covers part of the light ({area})"
        );
    }
}

/// The visible area past `triangles`, asserted within 1e-12 of the slab
/// integration.
fn assert_slab_area(point: &ShadingPoint, triangles: &[[DVec3; 3]], name: &str) -> f64 {
    let soup: Vec<Occluder> = triangles.iter().map(|&t| Occluder::triangle(t)).collect();
    let area = visible_area(point, &soup);
    let reference = slab_area(triangles);
    assert!(
        (area - reference).abs() < 1e-12,
        "{name}: boolean {area}, slabs {reference}"
    );
    area
}

/// Pencils against the slab integration: 32 to 150 thin triangles (2e-3 to
/// 5e-3 wide, some 10^6 grid cells) through points within 1e-3 of one
/// centre, their directions spread evenly over 0.3 rad (neighbours 1e-3 to
/// 1.5e-2 rad apart): the crossings crowd about the centre, so the long
/// edges' bands of x hold thousands of hot pixels and snap rounding finds
/// the ones each meets through its k-d tree. Before a crossing at under 6°
/// was taken wherever it lay on both segments, these missed the slab area
/// by 3.7e-9, 2.3e-9 and 3.2e-9 (a 2,000,000-slab midpoint rule agreed
/// with the slab area to 7e-13).
#[test]
fn pencils_of_thin_triangles_give_the_slab_area() {
    let point = ShadingPoint::new(DVec3::ZERO, DVec3::Z, DVec3::Z).unwrap();
    for count in [32, 60, 150] {
        let mut rng = Pcg64Mcg::seed_from_u64(3000);
        let centre = DVec3::new(0.05, -0.05, 1.4);
        let triangles: Vec<[DVec3; 3]> = (0..count)
            .map(|i| {
                let angle = 0.3 * (i as f64 + rng.gen_range(0.25..0.75)) / count as f64;
                let d = DVec3::new(angle.cos(), angle.sin(), rng.gen_range(-0.1..0.1));
                let n = DVec3::new(-angle.sin(), angle.cos(), 0.0);
                let jitter =
                    DVec3::new(rng.gen_range(-1e-3..1e-3), rng.gen_range(-1e-3..1e-3), 0.0);
                let start = centre + jitter - d * rng.gen_range(0.1..0.4);
                let end = start + d * rng.gen_range(0.5..0.8);
                [start, end, end + n * rng.gen_range(2e-3..5e-3)]
            })
            .collect();
        let area = assert_slab_area(&point, &triangles, &format!("pencil of {count}"));
        assert!(
            area > 0.5 && area < 0.99,
            "pencil of {count}: covers part of the light ({area})"
        );
    }
}

/// Bundles of slivers against the slab integration: 3 to 30 thin triangles
/// (1e-7 to 1e-3 wide) whose long edges lie within 1e-9 to 1e-4 rad of one
/// direction, crossing one another at those angles. Before a crossing at
/// under 6° was taken wherever it lies on both segments, 3 of these 40
/// missed the slab area by 2.7e-10 to 1.7e-9 (now: within 1.5e-15).
#[test]
fn bundles_of_nearly_parallel_slivers_give_the_slab_area() {
    let point = ShadingPoint::new(DVec3::ZERO, DVec3::Z, DVec3::Z).unwrap();
    for case in 0..40 {
        let mut rng = Pcg64Mcg::seed_from_u64(case);
        let spread: f64 = 10f64.powf(rng.gen_range(-9.0..-4.0));
        let base: f64 = rng.gen_range(0.0..std::f64::consts::PI);
        let count = rng.gen_range(3..30);
        let triangles: Vec<[DVec3; 3]> = (0..count)
            .map(|_| {
                let angle = base + spread * rng.gen_range(-1.0..1.0);
                let d = DVec3::new(angle.cos(), angle.sin(), 0.0);
                let n = DVec3::new(-d.y, d.x, 0.0);
                let c = DVec3::new(
                    rng.gen_range(-0.15..0.15),
                    rng.gen_range(-0.15..0.15),
                    rng.gen_range(0.75..1.5),
                );
                let length = rng.gen_range(0.5..1.5);
                let width = 0.5 * 10f64.powf(rng.gen_range(-7.0..-3.0));
                let start = c - d * length * 0.5;
                [
                    start,
                    start + d * length,
                    start + d * length * rng.gen_range(0.3..0.9) + n * width,
                ]
            })
            .collect();
        assert_slab_area(&point, &triangles, &format!("case {case}"));
    }
}
