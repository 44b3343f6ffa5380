//! The samplers (`sample_spherical_triangle` and the area sampler): density,
//! support and precision.
//!
//! Arvo 1995, "Stratified sampling of spherical triangles", §3: the map of
//! the unit square onto a spherical triangle is uniform in solid angle.
//! Checked here by a chi-square test against solid angles of bins computed
//! independently (Van Oosterom–Strackee on a planar subdivision).

use arealight::internals::{
    angle_between, sample_triangle_area, solid_angle_pdf_from_area, spherical_triangle_solid_angle,
    triangle_area_pdf,
};
use arealight::{sample_spherical_triangle, spherical_triangle_pdf, SphericalTriangle, Triangle};
use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Bins of a spherical triangle: the central projections of the k²
/// triangles of the regular subdivision of its chord triangle `a b c`.
struct Bins {
    a: DVec3,
    b: DVec3,
    c: DVec3,
    k: usize,
    /// Solid angle of each bin, by Van Oosterom–Strackee.
    solid_angles: Vec<f64>,
}

impl Bins {
    fn new(tri: &SphericalTriangle, k: usize) -> Self {
        let [a, b, c] = tri.vertices();
        let mut bins = Bins {
            a,
            b,
            c,
            k,
            solid_angles: vec![0.0; k * k],
        };
        for index in 0..k * k {
            let [p, q, r] = bins.corners(index).map(|v| v.normalize());
            bins.solid_angles[index] = spherical_triangle_solid_angle(p, q, r).abs();
        }
        bins
    }

    /// The three corners (on the chord plane) of bin `index`.
    fn corners(&self, index: usize) -> [DVec3; 3] {
        let k = self.k;
        let at = |i: usize, j: usize| {
            let (x, y) = (i as f64 / k as f64, j as f64 / k as f64);
            self.a + x * (self.b - self.a) + y * (self.c - self.a)
        };
        // Bins 0..k(k+1)/2 point "up", the rest "down".
        let ups = k * (k + 1) / 2;
        let (i, j, up) = if index < ups {
            let (i, j) = Self::pair(index, k);
            (i, j, true)
        } else {
            let (i, j) = Self::pair(index - ups, k - 1);
            (i, j, false)
        };
        if up {
            [at(i, j), at(i + 1, j), at(i, j + 1)]
        } else {
            [at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)]
        }
    }

    /// The `index`-th pair (i, j) with i + j < n, row by row.
    fn pair(mut index: usize, n: usize) -> (usize, usize) {
        for i in 0..n {
            let row = n - i;
            if index < row {
                return (i, index);
            }
            index -= row;
        }
        unreachable!("bin index out of range")
    }

    /// The bin hit by direction `u` (through the chord plane).
    fn of(&self, u: DVec3) -> usize {
        let n = (self.b - self.a).cross(self.c - self.a);
        let x = u * (n.dot(self.a) / n.dot(u));
        // Barycentric (x, y) on b − a and c − a.
        let (e1, e2, d) = (self.b - self.a, self.c - self.a, x - self.a);
        let (d11, d12, d22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
        let (d1, d2) = (d.dot(e1), d.dot(e2));
        let det = d11 * d22 - d12 * d12;
        let bx = (d22 * d1 - d12 * d2) / det * self.k as f64;
        let by = (d11 * d2 - d12 * d1) / det * self.k as f64;
        let k = self.k;
        let cell = |x: f64| (x.floor().max(0.0) as usize).min(k - 1);
        let (mut i, mut j) = (cell(bx), cell(by));
        // Rounding on the outer edge can give i + j = k: step back inside.
        while i + j > k - 1 {
            if i > j {
                i -= 1
            } else {
                j -= 1
            }
        }
        let down = (bx - i as f64) + (by - j as f64) >= 1.0 && i + j + 2 <= k;
        let rank = |i: usize, j: usize, n: usize| (0..i).map(|r| n - r).sum::<usize>() + j;
        if down {
            k * (k + 1) / 2 + rank(i, j, k - 1)
        } else {
            rank(i, j, k)
        }
    }
}

/// χ² of `directions` against the bins' solid-angle fractions.
fn chi_square(bins: &Bins, directions: impl Iterator<Item = DVec3>) -> (f64, usize) {
    let mut counts = vec![0usize; bins.solid_angles.len()];
    let mut total = 0usize;
    for u in directions {
        counts[bins.of(u)] += 1;
        total += 1;
    }
    let omega: f64 = bins.solid_angles.iter().sum();
    let chi2 = counts
        .iter()
        .zip(&bins.solid_angles)
        .map(|(&o, &w)| {
            let expected = total as f64 * w / omega;
            (o as f64 - expected).powi(2) / expected
        })
        .sum();
    (chi2, counts.len() - 1)
}

/// Upper quantile of χ² with `df` degrees of freedom at tail probability
/// 1e-6 (Wilson–Hilferty; z = 4.753).
fn chi_square_limit(df: usize) -> f64 {
    let d = df as f64;
    let h = 2.0 / (9.0 * d);
    d * (1.0 - h + 4.753 * h.sqrt()).powi(3)
}

fn unit(x: f64, y: f64, z: f64) -> DVec3 {
    DVec3::new(x, y, z).normalize()
}

/// Test triangles: large, thin, obtuse, near-hemispherical, small; both
/// orientations.
fn triangles() -> Vec<(&'static str, SphericalTriangle)> {
    let list = [
        ("octant", DVec3::X, DVec3::Y, DVec3::Z),
        (
            "sliver",
            unit(0.0, 0.0, 1.0),
            unit(1.0, 0.0, 1.0),
            unit(0.5, 0.03, 1.0),
        ),
        (
            "obtuse",
            unit(1.0, 0.0, 0.3),
            unit(-1.0, 0.1, 0.3),
            unit(0.0, 0.2, 1.0),
        ),
        (
            "near hemisphere",
            unit(1.0, 0.0, 0.05),
            unit(-0.5, 0.866, 0.05),
            unit(-0.5, -0.866, 0.05),
        ),
        (
            "small",
            unit(0.0, 0.0, 1.0),
            unit(0.01, 0.0, 1.0),
            unit(0.003, 0.008, 1.0),
        ),
    ];
    let mut out = Vec::new();
    for (name, a, b, c) in list {
        out.push((name, SphericalTriangle::new(a, b, c).unwrap()));
        out.push((name, SphericalTriangle::new(a, c, b).unwrap()));
    }
    out
}

#[test]
fn bins_partition_the_triangle() {
    // The independent reference itself: bins sum to Ω and each point
    // falls in the bin whose corners surround it.
    for (name, tri) in triangles() {
        let bins = Bins::new(&tri, 5);
        let sum: f64 = bins.solid_angles.iter().sum();
        assert!((sum / tri.solid_angle() - 1.0).abs() < 1e-10, "{name}");
        for index in 0..25 {
            let [p, q, r] = bins.corners(index);
            let centre = ((p + q + r) / 3.0).normalize();
            assert_eq!(bins.of(centre), index, "{name}: bin {index}");
        }
    }
}

#[test]
fn solid_angle_sampler_passes_chi_square() {
    // Arvo 1995, §3: the density is 1/Ω everywhere on the triangle.
    let mut rng = Pcg64Mcg::seed_from_u64(1995);
    for (name, tri) in triangles() {
        let bins = Bins::new(&tri, 6);
        let directions = (0..200_000).map(|_| {
            let u = [rng.gen::<f64>(), rng.gen::<f64>()];
            sample_spherical_triangle(&tri, u).direction
        });
        let (chi2, df) = chi_square(&bins, directions);
        assert!(
            chi2 < chi_square_limit(df),
            "{name}: χ² = {chi2:.1} with {df} dof (limit {:.1})",
            chi_square_limit(df)
        );
    }
}

#[test]
fn chi_square_detects_a_wrong_density() {
    // The test above has power: directions uniform in *area* over the
    // chord triangle (density ∝ cos ψ / r², not uniform in solid angle)
    // fail it clearly on a large triangle.
    let mut rng = Pcg64Mcg::seed_from_u64(7);
    let tri = SphericalTriangle::new(DVec3::X, DVec3::Y, DVec3::Z).unwrap();
    let chord = Triangle::new(DVec3::X, DVec3::Y, DVec3::Z);
    let bins = Bins::new(&tri, 6);
    let directions = (0..200_000).map(|_| {
        let u = [rng.gen::<f64>(), rng.gen::<f64>()];
        sample_triangle_area(&chord, u).point.normalize()
    });
    let (chi2, df) = chi_square(&bins, directions);
    assert!(chi2 > 10.0 * chi_square_limit(df), "χ² = {chi2}");
}

#[test]
fn sampled_directions_lie_inside_the_triangle() {
    let mut rng = Pcg64Mcg::seed_from_u64(11);
    for (name, tri) in triangles() {
        let [a, b, c] = tri.vertices();
        let orientation = a.dot(b.cross(c)).signum();
        let size = angle_between(a, b).max(angle_between(b, c));
        for _ in 0..20_000 {
            let u = [rng.gen::<f64>(), rng.gen::<f64>()];
            let s = sample_spherical_triangle(&tri, u);
            let d = s.direction;
            assert!((d.length() - 1.0).abs() < 1e-14);
            // Inside each edge's great circle (relative to the size).
            for (p, q) in [(a, b), (b, c), (c, a)] {
                let side = orientation * d.dot(p.cross(q).normalize());
                assert!(side >= -1e-14 * size, "{name}: {d} outside by {side}");
            }
            assert_eq!(s.pdf, spherical_triangle_pdf(&tri));
        }
    }
}

#[test]
fn second_moment_matches_quadrature() {
    // Moment test: E[g/p] = ∫ g dω for g = (z·u)², against quadrature.
    let mut rng = Pcg64Mcg::seed_from_u64(3);
    for (name, tri) in triangles() {
        let m = 100_000;
        let g = |u: DVec3| u.z * u.z;
        let mut sum = 0.0;
        let mut sum2 = 0.0;
        for _ in 0..m {
            let s = sample_spherical_triangle(&tri, [rng.gen(), rng.gen()]);
            let x = g(s.direction) / s.pdf;
            sum += x;
            sum2 += x * x;
        }
        let mean = sum / m as f64;
        let se = ((sum2 / m as f64 - mean * mean).max(0.0) / m as f64).sqrt();
        // Reference: ∫ over the chord triangle of g(x/|x|) h/|x|³ dA by
        // nested double-exponential quadrature (h: the plane's distance).
        let [a, b, c] = tri.vertices();
        let chord = Triangle::new(a, b, c);
        let n = chord.twice_area_vector().normalize();
        let h = n.dot(a).abs();
        let reference = integrate_over(&chord, |x| g(x.normalize()) * h / x.length().powi(3));
        let riemann_error = 1e-9 * reference.abs();
        assert!(se < 1e-2 * reference, "{name}: se {se} too large to test");
        assert!(
            (mean - reference).abs() < 5.0 * se + riemann_error,
            "{name}: {mean} vs {reference} (se {se})"
        );
    }
}

#[test]
fn area_sampler_converts_to_the_right_solid_angle_density() {
    // E[1/p_ω] = Ω for area samples converted to solid angle.
    let mut rng = Pcg64Mcg::seed_from_u64(5);
    let tri = Triangle::new(
        DVec3::new(-1.0, -1.0, 1.0),
        DVec3::new(2.0, -0.5, 1.5),
        DVec3::new(0.0, 1.0, 0.5),
    );
    let normal = tri.twice_area_vector().normalize();
    let omega =
        spherical_triangle_solid_angle(tri.a.normalize(), tri.b.normalize(), tri.c.normalize())
            .abs();
    let m = 200_000;
    let (mut sum, mut sum2) = (0.0, 0.0);
    for _ in 0..m {
        let s = sample_triangle_area(&tri, [rng.gen(), rng.gen()]);
        assert_eq!(s.pdf, triangle_area_pdf(&tri));
        let x = 1.0 / solid_angle_pdf_from_area(s.pdf, DVec3::ZERO, s.point, normal);
        sum += x;
        sum2 += x * x;
    }
    let mean = sum / m as f64;
    let se = ((sum2 / m as f64 - mean * mean) / m as f64).sqrt();
    assert!(
        (mean - omega).abs() < 5.0 * se,
        "{mean} vs {omega} (se {se})"
    );
    assert!(se < 1e-2 * omega);
}

/// `∫_T f dA` by nested double-exponential quadrature on the Duffy map
/// `Q(s, t) = a + s (1 − t)(b − a) + t (c − a)`, `dA = 2A (1 − t) ds dt`.
fn integrate_over(t: &Triangle, f: impl Fn(DVec3) -> f64) -> f64 {
    let twice_area = 2.0 * t.area();
    quadrature::integrate(
        |v| {
            let inner = quadrature::integrate(
                |s| f(t.a + s * (1.0 - v) * (t.b - t.a) + v * (t.c - t.a)),
                0.0,
                1.0,
                1e-13,
            );
            inner.integral * (1.0 - v) * twice_area
        },
        0.0,
        1.0,
        1e-12,
    )
    .integral
}

/// Step 1 of Arvo 1995 as published: `cos b̂ = q`.
fn published_point_on_ac(a: DVec3, b: DVec3, c: DVec3, sub_area: f64) -> DVec3 {
    let alpha = angle_between(a.cross(b), a.cross(c));
    let (s, t) = (sub_area - alpha).sin_cos();
    let u = t - alpha.cos();
    let v = s + alpha.sin() * a.dot(b);
    let q = ((v * t - u * s) * alpha.cos() - v) / ((v * s + u * t) * alpha.sin());
    let q = q.clamp(-1.0, 1.0);
    let toward_c = (c - c.dot(a) * a).normalize();
    q * a + (1.0 - q * q).max(0.0).sqrt() * toward_c
}

/// Largest relative error of the sub-triangle areas over u₀ = k/20.
fn sub_area_error(omega: f64, a: DVec3, b: DVec3, point: impl Fn(f64) -> DVec3) -> f64 {
    (1..20)
        .map(|k| {
            let target = omega * k as f64 / 20.0;
            (spherical_triangle_solid_angle(a, b, point(target)).abs() / target - 1.0).abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn half_angle_step_keeps_precision_on_tiny_triangles() {
    // The measurement behind MIN_SPHERICAL_SAMPLING_SOLID_ANGLE's comment:
    // the half-angle form of step 1 finds the sub-triangle of area u₀ Ω to
    // ~1e-15 at every size; the published formula loses ~1e-7 at 5e-8 sr
    // and ~1e-3 at 5e-12 sr.
    for e in 2..=28 {
        let s = 10f64.powf(-(e as f64) / 2.0);
        let (a, b, c) = (DVec3::Z, unit(s, 0.0, 1.0), unit(0.3 * s, 0.9 * s, 1.0));
        let tri = SphericalTriangle::new(a, b, c).unwrap();
        let omega = tri.solid_angle();
        let ours = sub_area_error(omega, a, b, |x| tri.point_on_ac(x));
        assert!(ours < 1e-13, "Ω = {omega:e}: {ours:e}");
        let published = sub_area_error(omega, a, b, |x| published_point_on_ac(a, b, c, x));
        if (4e-8..5e-8).contains(&omega) {
            assert!(
                (1e-8..1e-6).contains(&published),
                "Ω = {omega:e}: {published:e}"
            );
        }
        if (4e-12..5e-12).contains(&omega) {
            assert!(published > 1e-4, "Ω = {omega:e}: {published:e}");
        }
    }
}
