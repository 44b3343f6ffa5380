//! Light shapes (Tanaka–Takahashi 1991, §4.5) against independent
//! references: closed forms (the form factor of a sphere and of a coaxial
//! disk, the Phong lobe's integral over a centred cap), cubature over the
//! emitting surface written here without the library's outlines, and the
//! per-face reference integrator of `common` for polyhedra.

mod common;

use std::f64::consts::{PI, TAU};

use arealight::{
    ConvexPolyhedron, CylinderLight, DVec3, DiskLight, Kernel, Method, PolygonLight, Resolution,
    ShadingPoint, ShapeLight, SphereLight,
};
use common::{checked, point, view_for_mirror, Config3, Factor};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// The integrand of D or S at direction u, without the solid-angle measure.
fn integrand(factor: Factor, point: &ShadingPoint, u: DVec3) -> f64 {
    let horizon = point.normal().dot(u);
    if horizon <= 0.0 {
        return 0.0;
    }
    match factor {
        Factor::Diffuse => horizon / PI,
        // Zero behind E_r's plane, also for n = 0 (where 0⁰ would be 1).
        Factor::Specular { exponent } => match point.mirror().dot(u) {
            c if c > 0.0 => (exponent + 1.0) / TAU * c.powf(exponent),
            _ => 0.0,
        },
    }
}

/// Splits `[a, b]` at the roots of the given functions' sign changes,
/// found by bisection on a fine grid, so each piece is smooth.
fn split(a: f64, b: f64, fs: &[&dyn Fn(f64) -> f64]) -> Vec<f64> {
    let mut cuts = vec![a, b];
    let n = 64;
    for f in fs {
        for i in 0..n {
            let (mut lo, mut hi) = (
                a + (b - a) * i as f64 / n as f64,
                a + (b - a) * (i + 1) as f64 / n as f64,
            );
            if (f(lo) > 0.0) == (f(hi) > 0.0) {
                continue;
            }
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if (f(mid) > 0.0) == (f(lo) > 0.0) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            cuts.push(0.5 * (lo + hi));
        }
    }
    cuts.sort_by(f64::total_cmp);
    cuts
}

fn integrate_split(f: &dyn Fn(f64) -> f64, cuts: &[f64], tolerance: f64) -> f64 {
    cuts.windows(2)
        .map(|w| checked(f, w[0], w[1], tolerance, 10))
        .sum()
}

/// D or S from a spherical cap of half-angle γ around axis a, by nested
/// quadrature in polar coordinates (ψ, φ) around a, each inner interval
/// split where the horizon or the lobe's plane crosses it.
fn cap_cubature(point: &ShadingPoint, axis: DVec3, gamma: f64, factor: Factor) -> f64 {
    let (e1, e2) = axis.any_orthonormal_pair();
    let dir = |psi: f64, phi: f64| psi.cos() * axis + psi.sin() * (phi.cos() * e1 + phi.sin() * e2);
    let outer = |phi: f64| {
        let inner = |psi: f64| integrand(factor, point, dir(psi, phi)) * psi.sin();
        let horizon = |psi: f64| point.normal().dot(dir(psi, phi));
        let lobe = |psi: f64| point.mirror().dot(dir(psi, phi));
        integrate_split(&inner, &split(0.0, gamma, &[&horizon, &lobe]), 1e-13)
    };
    checked(&outer, 0.0, TAU, 1e-11, 12)
}

/// D or S from a flat emitter in polar coordinates (s, φ) around `centre`
/// on the plane spanned by (e1, e2), emitting towards `normal`, for
/// s ∈ [0, radius]: dω = cos θ_L dA / d².
fn disk_cubature(
    point: &ShadingPoint,
    centre: DVec3,
    normal: DVec3,
    radius: f64,
    factor: Factor,
) -> f64 {
    let p = point.position();
    if (p - centre).dot(normal) <= 0.0 {
        return 0.0;
    }
    let (e1, e2) = normal.any_orthonormal_pair();
    let at = |s: f64, phi: f64| centre + s * (phi.cos() * e1 + phi.sin() * e2);
    let outer = |phi: f64| {
        let inner = |s: f64| {
            let v = at(s, phi) - p;
            let d2 = v.length_squared();
            let u = v / d2.sqrt();
            integrand(factor, point, u) * (-normal.dot(u)) / d2 * s
        };
        let horizon = |s: f64| point.normal().dot(at(s, phi) - p);
        let lobe = |s: f64| point.mirror().dot(at(s, phi) - p);
        integrate_split(&inner, &split(0.0, radius, &[&horizon, &lobe]), 1e-13)
    };
    checked(&outer, 0.0, TAU, 1e-11, 12)
}

/// D or S from a cylinder's lateral surface (and caps) by nested quadrature
/// over (φ, t), the axial parameter t ∈ [0, 1], front-facing part only.
fn cylinder_cubature(
    point: &ShadingPoint,
    p0: DVec3,
    p1: DVec3,
    radius: f64,
    caps: bool,
    factor: Factor,
) -> f64 {
    let p = point.position();
    let axis = (p1 - p0).normalize();
    let length = (p1 - p0).length();
    let (e1, e2) = axis.any_orthonormal_pair();
    let outward = |phi: f64| phi.cos() * e1 + phi.sin() * e2;
    let at = |phi: f64, t: f64| p0 + t * (p1 - p0) + radius * outward(phi);
    let facing = |phi: f64| outward(phi).dot(p - at(phi, 0.0));
    let outer = |phi: f64| {
        if facing(phi) <= 0.0 {
            return 0.0;
        }
        let inner = |t: f64| {
            let v = at(phi, t) - p;
            let d2 = v.length_squared();
            let u = v / d2.sqrt();
            integrand(factor, point, u) * (-outward(phi).dot(u)).max(0.0) / d2 * radius * length
        };
        let horizon = |t: f64| point.normal().dot(at(phi, t) - p);
        let lobe = |t: f64| point.mirror().dot(at(phi, t) - p);
        integrate_split(&inner, &split(0.0, 1.0, &[&horizon, &lobe]), 1e-13)
    };
    let mut total = integrate_split(&outer, &split(0.0, TAU, &[&facing]), 1e-11);
    if caps {
        total += disk_cubature(point, p1, axis, radius, factor);
        total += disk_cubature(point, p0, -axis, radius, factor);
    }
    total
}

fn random_unit(rng: &mut Pcg64) -> DVec3 {
    loop {
        let v = DVec3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        );
        if (0.01..1.0).contains(&v.length_squared()) {
            return v.normalize();
        }
    }
}

fn sphere(center: DVec3, radius: f64, resolution: Resolution) -> ShapeLight {
    ShapeLight::Sphere(SphereLight::new(center, radius, resolution).unwrap())
}

#[test]
fn sphere_above_the_horizon_has_the_form_factor_of_a_sphere() {
    // The configuration factor from a differential element to a sphere
    // wholly above its horizon is (r/d)² cos θ (Howell's catalogue; see
    // REFERENCES.md, "Configuration factors of a sphere"). The moment-
    // matched polygon reproduces it for any K ≥ 3.
    let mut rng = Pcg64::seed_from_u64(7);
    let kernel = Kernel::new(16.0, Method::Exact).unwrap();
    let mut checked_points = 0;
    for _ in 0..400 {
        let center = DVec3::new(0.0, 0.0, 2.0);
        let radius = rng.gen_range(0.01..1.5);
        let p = center + random_unit(&mut rng) * rng.gen_range(radius * 1.01..6.0);
        let n = random_unit(&mut rng);
        let to_centre = center - p;
        let (d, cos_theta) = (to_centre.length(), n.dot(to_centre.normalize()));
        let gamma = (radius / d).asin();
        let theta = n.cross(to_centre).length().atan2(n.dot(to_centre));
        // The K-gon lies within its circumscribed polygon's circumradius
        // atan(tan γ / cos(π/K)); above the horizon, D is exact.
        let circumradius = |k: f64| (gamma.tan() / (PI / k).cos()).atan();
        if theta + circumradius(3.0) >= PI / 2.0 {
            continue;
        }
        checked_points += 1;
        let expected = (radius / d).powi(2) * cos_theta;
        let at = point(p, n, random_unit(&mut rng));
        for resolution in [
            Resolution::default(),
            Resolution::Segments(3),
            Resolution::Segments(7),
            Resolution::Segments(500),
        ] {
            let d_lib = sphere(center, radius, resolution)
                .shade(&kernel, &at)
                .diffuse;
            assert!(
                (d_lib - expected).abs() < 1e-12 * expected.max(1e-3),
                "{resolution:?}: D {d_lib} vs (r/d)² cos θ {expected}"
            );
        }
    }
    assert!(checked_points > 100);
}

#[test]
fn sphere_specular_with_the_mirror_at_the_centre() {
    // With E_r towards the centre, S = ((n+1)/2π) ∫_cap cosⁿψ dω
    // = 1 − cos^{n+1} γ, sin γ = r/d (Tanaka–Takahashi 1991, eq. 9).
    let center = DVec3::new(0.3, -0.2, 2.0);
    for &(radius, tolerance) in &[(0.3, 1e-4), (0.3, 1e-6), (1.2, 1e-4), (0.05, 1e-6)] {
        let light = sphere(center, radius, Resolution::Tolerance(tolerance));
        let p = DVec3::ZERO;
        let axis = (center - p).normalize();
        let n = (axis + DVec3::new(0.2, 0.1, 0.0)).normalize();
        let at = point(p, n, view_for_mirror(n, axis));
        let gamma = (radius / center.length()).asin();
        for &exponent in &[1.0, 16.0, 256.0, 4096.0] {
            let expected = 1.0 - gamma.cos().powf(exponent + 1.0);
            for method in [Method::Exact, Method::Chebyshev { tolerance: 1e-9 }] {
                let kernel = Kernel::new(exponent, method).unwrap();
                let s = light.shade(&kernel, &at).specular;
                assert!(
                    (s - expected).abs() <= tolerance,
                    "r {radius}, n {exponent}, {method}: S {s} vs {expected} (tol {tolerance:e})"
                );
            }
        }
    }
}

/// Random points seeing a sphere partly below their horizon, with random
/// mirror directions and some aimed at the silhouette.
fn clipped_sphere_cases(count: usize, seed: u64) -> Vec<(DVec3, f64, ShadingPoint)> {
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut cases = Vec::new();
    while cases.len() < count {
        let center = DVec3::new(0.0, 0.0, 1.0);
        let radius = rng.gen_range(0.1..0.8);
        let p = center + random_unit(&mut rng) * rng.gen_range(radius * 1.05..4.0);
        let axis = (center - p).normalize();
        let gamma = (radius / (center - p).length()).asin();
        // A normal whose horizon cuts the cap.
        let tilt = PI / 2.0 + rng.gen_range(-0.9..0.9) * gamma;
        let side = axis.any_orthonormal_vector();
        let n = (tilt.cos() * axis + tilt.sin() * side).normalize();
        let mirror = if cases.len() % 2 == 0 {
            // On the silhouette, where S's error is largest.
            let (e1, _) = axis.any_orthonormal_pair();
            (gamma.cos() * axis + gamma.sin() * e1).normalize()
        } else {
            random_unit(&mut rng)
        };
        if n.dot(mirror) <= 0.05 {
            continue;
        }
        cases.push((center, radius, point(p, n, view_for_mirror(n, mirror))));
    }
    cases
}

#[test]
fn sphere_partly_below_the_horizon_meets_its_tolerance_against_cubature() {
    let mut worst: [f64; 2] = [0.0; 2];
    for &tolerance in &[1e-4, 1e-6] {
        for (center, radius, at) in clipped_sphere_cases(12, 11) {
            let light = sphere(center, radius, Resolution::Tolerance(tolerance));
            let axis = (center - at.position()).normalize();
            let gamma = (radius / (center - at.position()).length()).asin();
            let d_ref = cap_cubature(&at, axis, gamma, Factor::Diffuse);
            assert!((light.diffuse(&at) - d_ref).abs() <= tolerance);
            for &exponent in &[1.0, 16.0, 256.0] {
                let kernel = Kernel::new(exponent, Method::Exact).unwrap();
                let s = light.shade(&kernel, &at);
                let s_ref = cap_cubature(&at, axis, gamma, Factor::Specular { exponent });
                let (ed, es) = ((s.diffuse - d_ref).abs(), (s.specular - s_ref).abs());
                assert!(
                    ed <= tolerance,
                    "D {} vs {d_ref}: {ed:e} > {tolerance:e}",
                    s.diffuse
                );
                assert!(
                    es <= tolerance,
                    "n {exponent}: S {} vs {s_ref}: {es:e} > {tolerance:e}",
                    s.specular
                );
                worst[0] = worst[0].max(ed / tolerance);
                worst[1] = worst[1].max(es / tolerance);
            }
        }
    }
    println!(
        "clipped sphere: largest error / tolerance: D {:.3e}, S {:.3e}",
        worst[0], worst[1]
    );
}

/// The sphere's cap as an inscribed polygon of `k` vertices, built here
/// from the tangent circle, for a fine-polygon reference in exact mode.
fn fine_cap_polygon(center: DVec3, radius: f64, p: DVec3, k: usize) -> PolygonLight {
    let v = center - p;
    let d = v.length();
    let axis = v / d;
    let (e1, e2) = axis.any_orthonormal_pair();
    let e2 = if e1.cross(e2).dot(axis) > 0.0 {
        -e2
    } else {
        e2
    };
    // The tangent circle: centre at distance d − r²/d from P, radius r·cos γ.
    let foot = p + axis * (d - radius * radius / d);
    let rho = radius * (1.0 - (radius / d).powi(2)).sqrt();
    let vertices: Vec<DVec3> = (0..k)
        .map(|i| {
            let phi = TAU * i as f64 / k as f64;
            foot + rho * (phi.cos() * e1 + phi.sin() * e2)
        })
        .collect();
    PolygonLight::new(vertices).unwrap()
}

#[test]
fn sphere_specular_against_a_fine_polygon_in_exact_mode() {
    // The inscribed 8000-gon loses ~(2π/K)²/6 ≈ 1e-7 of the cap: a
    // reference far below the tolerance 1e-4 checked here.
    let mut worst: f64 = 0.0;
    for (center, radius, at) in clipped_sphere_cases(10, 5) {
        let light = sphere(center, radius, Resolution::default());
        let fine = fine_cap_polygon(center, radius, at.position(), 8_000);
        for &exponent in &[1.0, 16.0, 256.0, 4096.0] {
            let kernel = Kernel::new(exponent, Method::Exact).unwrap();
            let s = light.shade(&kernel, &at).specular;
            let reference = kernel.shade(&fine, &at).specular;
            worst = worst.max((s - reference).abs());
            assert!(
                (s - reference).abs() <= 1e-4,
                "n {exponent}: S {s} vs fine polygon {reference}"
            );
        }
    }
    println!("S against the fine polygon, n = 1…4096: largest error {worst:.3e}");
}

#[test]
fn sphere_error_against_segment_count_has_the_bounds_order() {
    // Fixed K, one clipped configuration with E_r near the silhouette:
    // measure |error| for K = 8 … 1024 against cubature and fit the order.
    let (center, radius, at) = clipped_sphere_cases(1, 3).remove(0);
    let axis = (center - at.position()).normalize();
    let gamma = (radius / (center - at.position()).length()).asin();
    for &(factor, exponent) in &[
        (Factor::Diffuse, 1.0),
        (Factor::Specular { exponent: 16.0 }, 16.0),
    ] {
        let reference = cap_cubature(&at, axis, gamma, factor);
        let kernel = Kernel::new(exponent, Method::Exact).unwrap();
        let mut rows = Vec::new();
        for k in [8u32, 16, 32, 64, 128, 256] {
            let s = sphere(center, radius, Resolution::Segments(k)).shade(&kernel, &at);
            let value = match factor {
                Factor::Diffuse => s.diffuse,
                Factor::Specular { .. } => s.specular,
            };
            rows.push((k as f64, (value - reference).abs()));
        }
        let (first, last) = (rows[0], rows[rows.len() - 1]);
        let order = (first.1 / last.1).ln() / (last.0 / first.0).ln();
        // Least-squares slope of log error against log K over K = 16 … 128,
        // clear of the smallest K and of the cubature's floor at K = 256:
        // S jumps at the horizon (third order, the bound's), D only kinks
        // (fourth order; the bound keeps the third for both).
        let fit: Vec<(f64, f64)> = rows[1..5].iter().map(|&(k, e)| (k.ln(), e.ln())).collect();
        let (mx, my) = fit
            .iter()
            .fold((0.0, 0.0), |(a, b), &(x, y)| (a + x / 4.0, b + y / 4.0));
        let (sxy, sxx) = fit.iter().fold((0.0, 0.0), |(a, b), &(x, y)| {
            (a + (x - mx) * (y - my), b + (x - mx) * (x - mx))
        });
        let fitted = -sxy / sxx;
        println!(
            "{factor:?}: error against K {rows:?}; observed order {order:.2} (K 8…256), \
             {fitted:.2} (least squares, K 16…128)"
        );
        assert!(order >= 2.5, "{factor:?}: order {order}");
        match factor {
            Factor::Diffuse => assert!(fitted >= 3.5, "D: fitted order {fitted}"),
            Factor::Specular { .. } => {
                assert!((2.5..=3.8).contains(&fitted), "S: fitted order {fitted}")
            }
        }
    }
}

#[test]
fn disk_on_its_axis_has_the_coaxial_form_factor() {
    // A differential element facing a parallel coaxial disk of radius r at
    // height h: D = r² / (r² + h²) (Howell's catalogue; REFERENCES.md,
    // "Configuration factors of a sphere and of a coaxial disk").
    let kernel = Kernel::new(16.0, Method::Exact).unwrap();
    for &(radius, h, tolerance) in &[
        (0.5, 1.0, 1e-4),
        (0.5, 1.0, 1e-6),
        (2.0, 0.3, 1e-4),
        (0.1, 3.0, 1e-6),
    ] {
        let light = ShapeLight::Disk(
            DiskLight::new(
                DVec3::new(0.0, 0.0, h),
                -DVec3::Z,
                radius,
                Resolution::Tolerance(tolerance),
            )
            .unwrap(),
        );
        let at = point(DVec3::ZERO, DVec3::Z, DVec3::Z);
        let expected = radius * radius / (radius * radius + h * h);
        let d = light.shade(&kernel, &at).diffuse;
        assert!(
            (d - expected).abs() <= tolerance,
            "r {radius}, h {h}: D {d} vs {expected}"
        );
        // The same lobe closed form as the sphere's: a centred disk subtends
        // a cap of half-angle atan(r/h).
        let gamma = (radius / h).atan();
        let s = light.shade(&kernel, &at).specular;
        let expected = 1.0 - gamma.cos().powf(17.0);
        assert!((s - expected).abs() <= tolerance, "S {s} vs {expected}");
    }
}

#[test]
fn disk_off_axis_meets_its_tolerance_against_cubature() {
    let mut rng = Pcg64::seed_from_u64(21);
    let center = DVec3::new(0.0, 0.0, 1.5);
    let normal = DVec3::new(0.3, -0.2, -1.0).normalize();
    let radius = 0.6;
    for _ in 0..12 {
        let p = DVec3::new(
            rng.gen_range(-2.0..2.0),
            rng.gen_range(-2.0..2.0),
            rng.gen_range(-0.5..0.8),
        );
        let n = (DVec3::Z + 0.8 * random_unit(&mut rng)).normalize();
        let at = point(p, n, random_unit(&mut rng) + n);
        let light = ShapeLight::Disk(
            DiskLight::new(center, normal, radius, Resolution::Tolerance(1e-5)).unwrap(),
        );
        for &exponent in &[1.0, 16.0] {
            let kernel = Kernel::new(exponent, Method::Exact).unwrap();
            let s = light.shade(&kernel, &at);
            let d_ref = disk_cubature(&at, center, normal, radius, Factor::Diffuse);
            let s_ref = disk_cubature(&at, center, normal, radius, Factor::Specular { exponent });
            assert!(
                (s.diffuse - d_ref).abs() <= 1e-5,
                "D {} vs {d_ref}",
                s.diffuse
            );
            assert!(
                (s.specular - s_ref).abs() <= 1e-5,
                "S {} vs {s_ref}",
                s.specular
            );
        }
    }
}

#[test]
fn cylinder_meets_its_tolerance_against_cubature() {
    let mut rng = Pcg64::seed_from_u64(33);
    let (p0, p1, radius) = (DVec3::new(-0.8, 0.1, 1.6), DVec3::new(0.7, -0.2, 1.9), 0.12);
    let mut cases = 0;
    while cases < 16 {
        let p = DVec3::new(
            rng.gen_range(-2.5..2.5),
            rng.gen_range(-2.0..2.0),
            rng.gen_range(0.0..3.5),
        );
        let axis = (p1 - p0).normalize();
        let z = (p - p0).dot(axis);
        let rho = ((p - p0) - z * axis).length();
        if rho < radius * 1.2 && (-0.1..1.7).contains(&z) {
            continue;
        }
        cases += 1;
        let n = random_unit(&mut rng);
        let at = point(p, n, random_unit(&mut rng) + n);
        for caps in [true, false] {
            let light = ShapeLight::Cylinder(
                CylinderLight::new(p0, p1, radius, caps, Resolution::Tolerance(1e-5)).unwrap(),
            );
            for &exponent in &[1.0, 16.0] {
                let kernel = Kernel::new(exponent, Method::Exact).unwrap();
                let s = light.shade(&kernel, &at);
                let d_ref = cylinder_cubature(&at, p0, p1, radius, caps, Factor::Diffuse);
                let s_ref =
                    cylinder_cubature(&at, p0, p1, radius, caps, Factor::Specular { exponent });
                assert!(
                    (s.diffuse - d_ref).abs() <= 1e-5,
                    "caps {caps}: D {} vs {d_ref}",
                    s.diffuse
                );
                assert!(
                    (s.specular - s_ref).abs() <= 1e-5,
                    "caps {caps}, n {exponent}: S {} vs {s_ref}",
                    s.specular
                );
            }
        }
    }
}

fn tilted_box() -> ConvexPolyhedron {
    let rotation = glam::DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -0.5, 0.8);
    ConvexPolyhedron::cuboid(DVec3::new(-0.4, -0.2, -0.3), DVec3::new(0.4, 0.25, 0.3))
        .unwrap()
        .transformed(|v| rotation * v + DVec3::new(0.1, 0.2, 1.8))
        .unwrap()
}

#[test]
fn box_silhouette_equals_the_sum_of_its_front_faces() {
    let solid = tilted_box();
    let light = ShapeLight::Polyhedron(solid.clone());
    let mut rng = Pcg64::seed_from_u64(99);
    let mut compared = 0;
    for _ in 0..1000 {
        let p = DVec3::new(
            rng.gen_range(-3.0..3.0),
            rng.gen_range(-3.0..3.0),
            rng.gen_range(-1.0..4.5),
        );
        if (0..solid.face_count()).all(|f| solid.face_distance(f, p) <= 0.0) {
            continue;
        }
        let n = random_unit(&mut rng);
        let at = point(p, n, random_unit(&mut rng) + n);
        let kernel = Kernel::new(32.0, Method::Exact).unwrap();
        let silhouette = light.shade(&kernel, &at);
        let (mut d, mut s) = (0.0, 0.0);
        for f in 0..solid.face_count() {
            if solid.face_distance(f, p) > 0.0 {
                let face = PolygonLight::new(solid.face(f).collect::<Vec<_>>()).unwrap();
                let part = kernel.shade(&face, &at);
                d += part.diffuse;
                s += part.specular;
            }
        }
        assert!(
            (silhouette.diffuse - d).abs() <= 1e-12,
            "D {} vs faces {d}",
            silhouette.diffuse
        );
        assert!(
            (silhouette.specular - s).abs() <= 1e-12,
            "S {} vs faces {s}",
            silhouette.specular
        );
        compared += 1;
    }
    assert!(compared > 900);
}

#[test]
fn box_against_the_reference_integrator_per_face() {
    let solid = tilted_box();
    let light = ShapeLight::Polyhedron(solid.clone());
    let mut rng = Pcg64::seed_from_u64(5);
    for _ in 0..10 {
        let p = DVec3::new(
            rng.gen_range(-2.0..2.0),
            rng.gen_range(-2.0..2.0),
            rng.gen_range(-0.5..0.5),
        );
        let n = (DVec3::Z + 0.7 * random_unit(&mut rng)).normalize();
        let view = random_unit(&mut rng) + n;
        let at = point(p, n, view);
        for &exponent in &[1.0, 64.0] {
            let kernel = Kernel::new(exponent, Method::Exact).unwrap();
            let s = light.shade(&kernel, &at);
            let (mut d_ref, mut s_ref) = (0.0, 0.0);
            for f in (0..solid.face_count()).filter(|&f| solid.face_distance(f, p) > 0.0) {
                let config = Config3 {
                    light: solid.face(f).collect(),
                    position: p,
                    normal: n,
                    view,
                };
                d_ref += config.reference_diffuse();
                s_ref += config.reference_specular(exponent);
            }
            assert!(
                (s.diffuse - d_ref).abs() < 1e-9,
                "D {} vs {d_ref}",
                s.diffuse
            );
            assert!(
                (s.specular - s_ref).abs() < 1e-9,
                "S {} vs {s_ref}",
                s.specular
            );
        }
    }
}

#[test]
fn every_method_shades_every_shape() {
    let shapes = [
        sphere(DVec3::new(0.0, 0.0, 2.0), 0.3, Resolution::default()),
        ShapeLight::Disk(
            DiskLight::new(
                DVec3::new(0.0, 0.0, 2.0),
                -DVec3::Z,
                0.4,
                Resolution::default(),
            )
            .unwrap(),
        ),
        ShapeLight::Cylinder(
            CylinderLight::new(
                DVec3::new(-0.5, 0.0, 2.0),
                DVec3::new(0.5, 0.0, 2.0),
                0.1,
                true,
                Resolution::default(),
            )
            .unwrap(),
        ),
        ShapeLight::Polyhedron(tilted_box()),
    ];
    let at = point(
        DVec3::new(0.2, 0.1, 0.0),
        DVec3::Z,
        DVec3::new(0.1, 0.0, 1.0),
    );
    for light in &shapes {
        let exact = light.shade(&Kernel::new(8.0, Method::Exact).unwrap(), &at);
        assert!(exact.diffuse > 0.0 && exact.specular > 0.0, "{light:?}");
        let cheb = light.shade(
            &Kernel::new(8.0, Method::Chebyshev { tolerance: 1e-8 }).unwrap(),
            &at,
        );
        assert!((cheb.specular - exact.specular).abs() < 1e-6);
        for method in [
            Method::Points { count: 400 },
            Method::MonteCarlo {
                samples: 20_000,
                seed: 1,
            },
        ] {
            let sampled = light.shade(&Kernel::new(8.0, method).unwrap(), &at);
            assert!(
                (sampled.diffuse / exact.diffuse - 1.0).abs() < 0.05,
                "{method}: D {} vs {}",
                sampled.diffuse,
                exact.diffuse
            );
            assert!(
                (sampled.specular / exact.specular - 1.0).abs() < 0.1,
                "{method}: S {} vs {}",
                sampled.specular,
                exact.specular
            );
        }
        assert!((light.diffuse(&at) - exact.diffuse).abs() < 1e-4);
    }
}

#[test]
fn bad_shapes_are_rejected_naming_the_field() {
    let r = Resolution::default();
    let named = |e: arealight::Error, field: &str| {
        assert!(e.to_string().contains(field), "{e} does not name {field}");
    };
    named(SphereLight::new(DVec3::ZERO, 0.0, r).unwrap_err(), "radius");
    named(
        SphereLight::new(DVec3::ZERO, -1.0, r).unwrap_err(),
        "radius",
    );
    named(
        SphereLight::new(DVec3::splat(f64::NAN), 1.0, r).unwrap_err(),
        "center",
    );
    named(
        DiskLight::new(DVec3::ZERO, DVec3::ZERO, 1.0, r).unwrap_err(),
        "normal",
    );
    named(
        DiskLight::new(DVec3::ZERO, DVec3::Z, f64::INFINITY, r).unwrap_err(),
        "radius",
    );
    named(
        CylinderLight::new(DVec3::ONE, DVec3::ONE, 0.1, true, r).unwrap_err(),
        "p1",
    );
    named(
        CylinderLight::new(DVec3::ZERO, DVec3::ONE, 0.0, true, r).unwrap_err(),
        "radius",
    );
    named(
        SphereLight::new(DVec3::ZERO, 1.0, Resolution::Segments(2)).unwrap_err(),
        "segments",
    );
    named(
        SphereLight::new(DVec3::ZERO, 1.0, Resolution::Tolerance(0.0)).unwrap_err(),
        "tolerance",
    );
    named(
        Resolution::from_keys(Some(1e-4), Some(32)).unwrap_err(),
        "segments",
    );
    // An open mesh, and a non-convex one (an L-shaped prism).
    let b = ConvexPolyhedron::cuboid(DVec3::ZERO, DVec3::ONE).unwrap();
    let mut faces = b.face_lists();
    faces.pop();
    named(
        ConvexPolyhedron::new(b.vertices().to_vec(), &faces).unwrap_err(),
        "not closed",
    );
}

#[test]
fn points_inside_or_behind_see_nothing() {
    let kernel = Kernel::new(8.0, Method::Exact).unwrap();
    let inside = point(DVec3::new(0.0, 0.0, 2.0), DVec3::Z, DVec3::Z);
    assert_eq!(
        sphere(DVec3::new(0.0, 0.0, 2.0), 0.3, Resolution::default())
            .shade(&kernel, &inside)
            .diffuse,
        0.0
    );
    let disk = ShapeLight::Disk(
        DiskLight::new(
            DVec3::new(0.0, 0.0, 2.0),
            DVec3::Z,
            0.4,
            Resolution::default(),
        )
        .unwrap(),
    );
    let below = point(DVec3::ZERO, DVec3::Z, DVec3::Z);
    assert_eq!(disk.shade(&kernel, &below).diffuse, 0.0);
    let tube = ShapeLight::Cylinder(
        CylinderLight::new(DVec3::ZERO, DVec3::Z, 0.5, false, Resolution::default()).unwrap(),
    );
    // Looking into an open tube along its axis: only the (non-emitting)
    // inside is seen.
    let above = point(DVec3::new(0.0, 0.0, 2.0), -DVec3::Z, -DVec3::Z);
    assert_eq!(tube.shade(&kernel, &above).diffuse, 0.0);
}

/// A log-uniform integer exponent in [1, 10⁴], or 0 one time in eight.
fn random_exponent(rng: &mut Pcg64) -> f64 {
    if rng.gen_range(0..8) == 0 {
        0.0
    } else {
        10f64.powf(rng.gen_range(0.0..4.0)).round()
    }
}

/// A unit normal whose horizon passes within `spread` (radians) of the
/// direction `towards`: the shape straddles the horizon half the time.
fn normal_near_horizon(rng: &mut Pcg64, towards: DVec3, spread: f64) -> DVec3 {
    let tilt = PI / 2.0 + rng.gen_range(-1.0..1.0) * spread;
    let side = (random_unit(rng) - towards * towards.dot(random_unit(rng))).normalize();
    let side = (side - towards * towards.dot(side)).normalize();
    (tilt.cos() * towards + tilt.sin() * side).normalize()
}

/// Ratios true error / tolerance, collected per factor.
#[derive(Default)]
struct Tightness {
    diffuse: Vec<f64>,
    specular: Vec<f64>,
}

impl Tightness {
    fn add(&mut self, what: &str, got: (f64, f64), reference: (f64, f64), tolerance: f64) {
        let (ed, es) = ((got.0 - reference.0).abs(), (got.1 - reference.1).abs());
        assert!(
            ed <= tolerance,
            "{what}: D {} vs reference {}: error {ed:e} > tolerance {tolerance:e}",
            got.0,
            reference.0
        );
        assert!(
            es <= tolerance,
            "{what}: S {} vs reference {}: error {es:e} > tolerance {tolerance:e}",
            got.1,
            reference.1
        );
        self.diffuse.push(ed / tolerance);
        self.specular.push(es / tolerance);
    }

    /// min / median / max of one list.
    fn summary(values: &mut [f64]) -> (f64, f64, f64) {
        values.sort_by(f64::total_cmp);
        (
            values[0],
            values[values.len() / 2],
            values[values.len() - 1],
        )
    }

    fn report(&mut self, shape: &str) -> f64 {
        let d = Self::summary(&mut self.diffuse);
        let s = Self::summary(&mut self.specular);
        println!(
            "{shape}: {} cases; true error / tolerance: D min {:.1e} median {:.1e} max {:.2}; \
             S min {:.1e} median {:.1e} max {:.2}",
            self.diffuse.len(),
            d.0,
            d.1,
            d.2,
            s.0,
            s.1,
            s.2
        );
        d.2.max(s.2)
    }
}

/// D and S of a shape light at `at` with exponent n, exact recurrence.
fn shaded(light: &ShapeLight, at: &ShadingPoint, n: f64) -> (f64, f64) {
    let s = light.shade(&Kernel::new(n, Method::Exact).unwrap(), at);
    (light.diffuse(at), s.specular)
}

#[test]
fn shape_bounds_hold_over_random_configurations() {
    // The third-order bound of `bound.rs` against cubature over the true
    // shapes: distances from near the surface to far, normals whose horizon
    // cuts the shape half the time, mirror directions on the outline, at
    // the centre or random, n from 0 to 10⁴, tolerances 1e-4 and 1e-6.
    let mut rng = Pcg64::seed_from_u64(2026);
    let tolerances = [1e-4, 1e-6];
    let mut worst: f64 = 0.0;
    // Sphere.
    let mut tight = Tightness::default();
    for case in 0..160 {
        let tolerance = tolerances[case % 2];
        let (center, radius) = (DVec3::new(0.2, -0.1, 1.0), rng.gen_range(0.05..1.0));
        let distance = radius * 10f64.powf(rng.gen_range(0.01..1.3));
        let p = center - random_unit(&mut rng) * distance;
        let axis = (center - p).normalize();
        let gamma = (radius / distance).asin();
        let n = if case % 4 < 2 {
            normal_near_horizon(&mut rng, axis, gamma)
        } else {
            (axis + random_unit(&mut rng)).normalize()
        };
        let (e1, _) = axis.any_orthonormal_pair();
        let mirror = match case % 3 {
            0 => (gamma.cos() * axis + gamma.sin() * e1).normalize(),
            1 => (axis + 0.3 * gamma * random_unit(&mut rng)).normalize(),
            _ => random_unit(&mut rng),
        };
        if n.dot(mirror) <= 0.02 {
            continue;
        }
        let at = point(p, n, view_for_mirror(n, mirror));
        let exponent = random_exponent(&mut rng);
        let light = sphere(center, radius, Resolution::Tolerance(tolerance));
        let reference = (
            cap_cubature(&at, axis, gamma, Factor::Diffuse),
            cap_cubature(&at, axis, gamma, Factor::Specular { exponent }),
        );
        let what =
            format!("sphere r {radius:.3}, d {distance:.3}, n {exponent}, tol {tolerance:e}");
        tight.add(&what, shaded(&light, &at, exponent), reference, tolerance);
    }
    worst = worst.max(tight.report("sphere"));
    // Disk.
    let mut tight = Tightness::default();
    let (center, normal) = (
        DVec3::new(0.0, 0.0, 1.5),
        DVec3::new(0.3, -0.2, -1.0).normalize(),
    );
    for case in 0..120 {
        let tolerance = tolerances[case % 2];
        let radius = rng.gen_range(0.1..0.8);
        let (e1, e2) = normal.any_orthonormal_pair();
        let spot = center
            + radius
                * rng.gen_range(0.0..2.0)
                * (rng.gen_range(-1.0..1.0) * e1 + rng.gen_range(-1.0..1.0) * e2);
        let p = spot + normal * radius * 10f64.powf(rng.gen_range(-1.3..1.0));
        let towards = (center - p).normalize();
        let n = if case % 4 < 2 {
            normal_near_horizon(&mut rng, towards, 0.5)
        } else {
            (towards + random_unit(&mut rng)).normalize()
        };
        let rim = center + radius * e1;
        let mirror = match case % 3 {
            0 => (rim - p).normalize(),
            1 => towards,
            _ => random_unit(&mut rng),
        };
        if n.dot(mirror) <= 0.02 {
            continue;
        }
        let at = point(p, n, view_for_mirror(n, mirror));
        let exponent = random_exponent(&mut rng);
        let light = ShapeLight::Disk(
            DiskLight::new(center, normal, radius, Resolution::Tolerance(tolerance)).unwrap(),
        );
        let reference = (
            disk_cubature(&at, center, normal, radius, Factor::Diffuse),
            disk_cubature(&at, center, normal, radius, Factor::Specular { exponent }),
        );
        let what = format!("disk r {radius:.3}, P {p:?}, n {exponent}, tol {tolerance:e}");
        tight.add(&what, shaded(&light, &at, exponent), reference, tolerance);
    }
    worst = worst.max(tight.report("disk"));
    // Cylinder.
    let mut tight = Tightness::default();
    let (p0, p1) = (DVec3::new(-0.8, 0.1, 1.6), DVec3::new(0.7, -0.2, 1.9));
    let axis = (p1 - p0).normalize();
    for case in 0..100 {
        let tolerance = tolerances[case % 2];
        let radius = rng.gen_range(0.03..0.3);
        let along = p0 + (p1 - p0) * rng.gen_range(-0.3..1.3);
        let out = (random_unit(&mut rng) - axis * 0.0).normalize();
        let out = (out - axis * axis.dot(out)).normalize();
        let p = along + out * radius * 10f64.powf(rng.gen_range(0.05..1.2));
        let z = (p - p0).dot(axis);
        if !(0.0..=(p1 - p0).length()).contains(&z)
            && ((p - p0) - z * axis).length() < radius * 1.05
        {
            continue;
        }
        let towards = ((p0 + p1) * 0.5 - p).normalize();
        let n = if case % 4 < 2 {
            normal_near_horizon(&mut rng, towards, 0.5)
        } else {
            (towards + random_unit(&mut rng)).normalize()
        };
        let mirror = match case % 3 {
            0 => (p1 + radius * out - p).normalize(),
            1 => towards,
            _ => random_unit(&mut rng),
        };
        if n.dot(mirror) <= 0.02 {
            continue;
        }
        let at = point(p, n, view_for_mirror(n, mirror));
        let exponent = random_exponent(&mut rng);
        let caps = case % 5 != 0;
        let light = ShapeLight::Cylinder(
            CylinderLight::new(p0, p1, radius, caps, Resolution::Tolerance(tolerance)).unwrap(),
        );
        let reference = (
            cylinder_cubature(&at, p0, p1, radius, caps, Factor::Diffuse),
            cylinder_cubature(&at, p0, p1, radius, caps, Factor::Specular { exponent }),
        );
        let what = format!(
            "cylinder r {radius:.3}, P {p:?}, caps {caps}, n {exponent}, tol {tolerance:e}"
        );
        tight.add(&what, shaded(&light, &at, exponent), reference, tolerance);
    }
    worst = worst.max(tight.report("cylinder"));
    // The bound is meant to be tight: the worst case uses a fair share of it.
    assert!(
        worst > 0.05,
        "bounds far looser than derived: worst ratio {worst}"
    );
}
