//! The Chebyshev method's tolerance holds for any edge count m
//! (`docs/model.md`, §Error bound; Tanaka–Takahashi 1991, eq. 23–25 with
//! the per-edge bound `ε_c + m ε_K / π`): checked against the exact
//! recurrence (Arvo 1995) on a 1000-edge region, a region with 20 holes,
//! and 10⁵ random regions of up to 1000 edges and 20 holes.

use std::f64::consts::TAU;

use arealight::{DVec3, Kernel, Method, Region, ShadingPoint};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// A star-shaped contour around `centre` in the plane z = `height`:
/// counter-clockwise seen from below (the front faces −z) unless `hole`.
fn contour(centre: (f64, f64), radii: &[f64], height: f64, hole: bool) -> Vec<DVec3> {
    let m = radii.len();
    let mut v: Vec<DVec3> = radii
        .iter()
        .enumerate()
        .map(|(k, &r)| {
            // Decreasing azimuth seen from above: counter-clockwise from below.
            let phi = -TAU * k as f64 / m as f64;
            DVec3::new(centre.0 + r * phi.cos(), centre.1 + r * phi.sin(), height)
        })
        .collect();
    if hole {
        v.reverse();
    }
    v
}

/// Holes on a 5 × 4 grid inside radius 0.45 of the outer's centre (the
/// outer boundary's radius is at least 0.7), each within 0.08 of its cell
/// centre: disjoint and inside by construction.
fn holes(count: usize, edges: &[usize], height: f64, rng: &mut impl Rng) -> Vec<Vec<DVec3>> {
    (0..count)
        .map(|i| {
            let (col, row) = (i % 5, i / 5);
            let centre = (-0.36 + 0.18 * col as f64, -0.27 + 0.18 * row as f64);
            let radii: Vec<f64> = (0..edges[i]).map(|_| rng.gen_range(0.04..0.08)).collect();
            contour(centre, &radii, height, true)
        })
        .collect()
}

/// A shading point below the light: on the floor around the light's
/// footprint, its normal tilted up to 80° (so the horizon often cuts the
/// region) and a random view.
fn shading_point(rng: &mut impl Rng) -> ShadingPoint {
    let p = DVec3::new(rng.gen_range(-1.5..1.5), rng.gen_range(-1.5..1.5), 0.0);
    let tilt = rng.gen_range(0.0..1.4_f64);
    let azimuth = rng.gen_range(0.0..TAU);
    let normal = DVec3::new(
        tilt.sin() * azimuth.cos(),
        tilt.sin() * azimuth.sin(),
        tilt.cos(),
    );
    let view = DVec3::new(
        rng.gen_range(-1.0..1.0),
        rng.gen_range(-1.0..1.0),
        rng.gen_range(0.05..1.0),
    );
    let view = if view.dot(normal) > 0.0 {
        view
    } else {
        view - 2.0 * view.dot(normal) * normal
    };
    ShadingPoint::new(p, normal, view).expect("valid point")
}

/// Largest |S_chebyshev − S_exact| / tolerance over the points, with where.
fn worst_ratio(
    region: &Region,
    chebyshev: &Kernel,
    exact: &Kernel,
    tolerance: f64,
    points: &[ShadingPoint],
) -> (f64, f64) {
    points
        .iter()
        .map(|point| {
            let (c, e) = (chebyshev.shade(region, point), exact.shade(region, point));
            assert_eq!(c.diffuse, e.diffuse, "D does not depend on the method");
            ((c.specular - e.specular).abs() / tolerance, e.specular)
        })
        .fold((0.0, 0.0), |best, x| if x.0 > best.0 { x } else { best })
}

#[test]
fn a_thousand_edge_region_and_a_twenty_hole_region_hold_the_tolerance() {
    let mut rng = Pcg64::seed_from_u64(11);
    // A 1000-gon disk of radius 1 at height 0.6 (huge in the lobe), and a
    // 200-gon with 20 holes of 40 edges each (1000 edges in all).
    let disk = Region::new(vec![contour((0.0, 0.0), &[1.0; 1000], 0.6, false)]).unwrap();
    let mut contours = vec![contour((0.0, 0.0), &[0.9; 200], 0.6, false)];
    contours.extend(holes(20, &[40; 20], 0.6, &mut rng));
    let holed = Region::new(contours).unwrap();
    assert_eq!(holed.contours().len(), 21);
    assert_eq!(holed.edge_count(), 1000);
    let points: Vec<ShadingPoint> = (0..40)
        .map(|_| shading_point(&mut rng))
        .chain([ShadingPoint::new(DVec3::new(0.05, 0.02, 0.0), DVec3::Z, DVec3::Z).unwrap()])
        .collect();
    for n in [0.0, 1.0, 2.0, 8.0, 64.0, 1000.0] {
        let exact = Kernel::new(n, Method::Exact).unwrap();
        for tolerance in [1e-3, 1e-6, 1e-9] {
            let chebyshev = Kernel::new(n, Method::Chebyshev { tolerance }).unwrap();
            for (name, region) in [("1000-gon", &disk), ("20 holes", &holed)] {
                let (ratio, s) = worst_ratio(region, &chebyshev, &exact, tolerance, &points);
                assert!(
                    ratio <= 1.0,
                    "{name}, n = {n}, tolerance {tolerance:e}: error {:.3e} (S = {s})",
                    ratio * tolerance
                );
            }
        }
    }
}

#[test]
fn random_regions_hold_the_tolerance() {
    // 10⁵ random regions: outer boundaries of 3 to 1000 edges (log-uniform),
    // up to 20 holes of 3 to 40 edges, at random heights, each shaded at
    // one random point with one of the exponents below; Chebyshev at the
    // default tolerance against the exact recurrence. The exact recurrence
    // costs O(n) per edge, so the two largest exponents go to regions of
    // at most 64 edges.
    const REGIONS: usize = 100_000;
    let tolerance = arealight::DEFAULT_TOLERANCE;
    let exponents = [
        0.0, 1.0, 2.0, 3.0, 8.0, 16.0, 50.0, 256.0, 1000.0, 4096.0, 20000.0,
    ];
    const LARGE: usize = 9;
    let kernels: Vec<(Kernel, Kernel)> = exponents
        .iter()
        .map(|&n| {
            (
                Kernel::new(n, Method::Chebyshev { tolerance }).unwrap(),
                Kernel::new(n, Method::Exact).unwrap(),
            )
        })
        .collect();
    let mut rng = Pcg64::seed_from_u64(2024);
    let mut worst = (0.0_f64, String::new());
    let mut lit = 0;
    for case in 0..REGIONS {
        let height = rng.gen_range(0.2..3.0);
        let hole_count = if rng.gen_bool(0.5) {
            rng.gen_range(0..=20)
        } else {
            0
        };
        let hole_edges: Vec<usize> = (0..hole_count).map(|_| rng.gen_range(3..=40)).collect();
        let budget = 1000 - hole_edges.iter().sum::<usize>();
        let outer_edges = (rng.gen_range(3f64.ln()..(budget as f64).ln()).exp()) as usize;
        // With holes, at least 8 edges: the outer boundary then keeps
        // 0.7 cos(π/8) > 0.64 from its centre, beyond the holes (≤ 0.53).
        let fewest = if hole_count > 0 { 8 } else { 3 };
        let radii: Vec<f64> = (0..outer_edges.max(fewest))
            .map(|_| rng.gen_range(0.7..1.0))
            .collect();
        let mut contours = vec![contour((0.0, 0.0), &radii, height, false)];
        contours.extend(holes(hole_count, &hole_edges, height, &mut rng));
        let region = Region::new(contours).expect("valid by construction");
        let point = shading_point(&mut rng);
        let k = if region.edge_count() <= 64 {
            rng.gen_range(0..exponents.len())
        } else {
            rng.gen_range(0..LARGE)
        };
        let (chebyshev, exact) = &kernels[k];
        let (c, e) = (
            chebyshev.shade(&region, &point),
            exact.shade(&region, &point),
        );
        lit += usize::from(e.diffuse > 0.0);
        let error = (c.specular - e.specular).abs();
        if error >= worst.0 {
            worst = (
                error,
                format!(
                    "case {case}: n = {}, {} edges ({} holes), S = {} (exact {})",
                    exponents[k],
                    region.edge_count(),
                    hole_count,
                    c.specular,
                    e.specular
                ),
            );
        }
    }
    println!(
        "worst |S_chebyshev − S_exact| over {REGIONS} random regions: {:.3e} \
         (tolerance {tolerance:e}) at {}",
        worst.0, worst.1
    );
    assert!(
        lit > REGIONS / 2,
        "most points must see their region ({lit})"
    );
    assert!(
        worst.0 <= tolerance,
        "{:.3e} > {tolerance:e}: {}",
        worst.0,
        worst.1
    );
}
