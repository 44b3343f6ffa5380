//! Exact axial moments of spherical polygons, for integer exponents.
//!
//! The axial moment of a region Ω of the unit sphere about a unit axis w is
//! `τ_n = ∫_Ω (w·u)^n dω` (Arvo 1995, §5, "axial moments"); the normalised
//! Phong factor of the paper is `S = ((n+1)/2π) τ_n` (Tanaka–Takahashi 1991,
//! eq. 9 and 14). For a region bounded by great-circle arcs, τ_n reduces to
//! one-dimensional integrals along the edges, each given by a recurrence:
//! the cost is O(n) per edge and the result is exact up to rounding.
//!
//! # Boundary recurrence (Arvo 1995, axial moments of a polygon)
//!
//! Let `t = w·u` and let `F = t^{k−1} (w − t u)`, a tangent field on the
//! sphere (`w − t u` is the surface gradient of t). Its surface divergence
//! is `div F = (k−1) t^{k−2} (1 − t²) − 2 t^k = (k−1) t^{k−2} − (k+1) t^k`.
//! By the divergence theorem on Ω, with outward conormal `−ν_i` on edge i
//! (ν_i the *inward* unit normal of the edge's great-circle plane, so
//! `u·ν_i = 0` on the edge):
//!
//! ```text
//! (k+1) τ_k = (k−1) τ_{k−2} + Σ_i (w·ν_i) E_{k−1,i},
//! E_{j,i}   = ∫_0^{Θ_i} (w·u_i(s))^j ds,
//! ```
//!
//! the form stated in `docs/model.md` (§Exact reference). Arvo states it with vertices
//! counter-clockwise seen from outside and `ν_i = u_i × u_{i+1}`; this
//! crate's polygons run counter-clockwise seen from the centre with
//! `ν_i = normalize(u_{i+1} × u_i)`. In both conventions ν_i points into
//! the region, so the formula is the same; the unit tests check the sign
//! (τ_0 > 0, τ_1 equals Lambert's formula).
//!
//! Writing `T_k = (k+1) τ_k`, the recurrence telescopes to
//! `T_k = T_{k−2} + Σ_i (w·ν_i) E_{k−1,i}`, so that
//!
//! * n even: `T_n = τ_0 + Σ_i (w·ν_i) Σ_{j = 1, 3, …, n−1} E_{j,i}`,
//! * n odd:  `T_n =       Σ_i (w·ν_i) Σ_{j = 0, 2, …, n−1} E_{j,i}`,
//!
//! and `S = T_n / 2π` needs no division by n + 1.
//!
//! # Edge integrals
//!
//! Along edge `a → b` of angle Θ, `u(s) = a cos s + c sin s` with the unit
//! tangent `c = a × ν`, so `t(s) = A cos s + B sin s` with `A = w·a`,
//! `B = w·c`, and `t'(s)² + t(s)² = A² + B² = R²`. Differentiating
//! `t^{j−1} t'` gives `(j−1) R² t^{j−2} − j t^j`, hence
//!
//! ```text
//! j E_j = (j−1) R² E_{j−2} + t(0)^{j−1} t'(0) − t(Θ)^{j−1} t'(Θ),
//! E_0 = Θ,   E_1 = t'(0) − t'(Θ),
//! ```
//!
//! with `t(0) = w·a`, `t'(0) = w·(a × ν)`, `t(Θ) = w·b`, `t'(Θ) = w·(b × ν)`
//! (the recurrence for `∫ (A cos s + B sin s)^j ds` used in Arvo's edge
//! integral; it is the standard reduction formula for powers of a cosine).
//!
//! # Stability
//!
//! Both recurrences run forward and damp errors: an error in `E_{j−2}` is
//! multiplied by `(j−1) R²/j < 1`, and `T_k = T_{k−2} + …` only adds. The
//! boundary terms are powers `t^{j−1}` with `|t| ≤ 1`, built by repeated
//! multiplication (relative error growing like `√j` ulps). The absolute
//! error of S is therefore a few ulps times `Σ_j |E_j|`, which is at most
//! of order `√n` when an edge passes through the lobe's axis: below 1e-12
//! at n = 1e5 (the unit tests check n = 1e5 against closed forms).

use std::f64::consts::TAU;

use glam::DVec3;

use crate::geometry::spherical_triangle_solid_angle;
use crate::spherical::{Edge, SphericalPolygon};

/// Once an edge's running integral and both boundary powers fall below
/// this, every later term of the recurrence is smaller still (`|t| ≤ 1`
/// and `(j−1) R²/j < 1`), so the remaining sum — at most n such terms —
/// is negligible and the loop stops early. It also keeps the loop out of
/// the slow subnormal range.
const NEGLIGIBLE_TERM: f64 = 1e-280;

/// Axial moment `τ_n = ∫_Ω (w·u)^n dω` of the spherical polygon `region`
/// about the unit axis `w` (Arvo 1995, axial moments of a polygon).
///
/// `region` must lie in the closed hemisphere `w·u ≥ 0` (the caller clips
/// it); its vertices run counter-clockwise seen from the centre of the
/// sphere. Exact up to rounding; cost O(n) per edge.
#[cfg(test)]
pub fn axial_moment(region: &SphericalPolygon, w: DVec3, n: u32) -> f64 {
    boundary_sum(region, w, n) / (f64::from(n) + 1.0)
}

/// Solid angle `τ_0` of a spherical polygon whose vertices run
/// counter-clockwise seen from the centre (positive for such a polygon).
///
/// Sum of the signed triangles fanned from the first vertex, each by the
/// atan2 form (Van Oosterom & Strackee 1983), so non-convex polygons such
/// as stars are handled. Accuracy degrades when a vertex is nearly
/// antipodal to the first one (a fan triangle then has two nearly
/// opposite corners); [`axial_moment`] fans from its axis instead, which
/// avoids that for regions in the axis's hemisphere.
#[cfg(test)]
pub fn solid_angle(region: &SphericalPolygon) -> f64 {
    let v = region.vertices();
    if region.is_empty() || v.len() < 3 {
        return 0.0;
    }
    // The atan2 form is positive counter-clockwise seen from outside:
    // this crate's orientation gives the opposite sign.
    -(1..v.len() - 1)
        .map(|i| spherical_triangle_solid_angle(v[0], v[i], v[i + 1]))
        .sum::<f64>()
}

/// The normalised Phong factor `S = ((n+1)/2π) τ_n` over `region`
/// (Tanaka–Takahashi 1991, eq. 9 and 14), exact for integer n.
///
/// `region` must already be clipped to the hemisphere `w·u ≥ 0`, with `w`
/// the unit mirror direction E_r. The result is clamped to `[0, 1]`, which
/// only removes rounding: the exact value lies there.
pub fn specular(region: &SphericalPolygon, w: DVec3, n: u32) -> f64 {
    specular_sum(region, w, n).clamp(0.0, 1.0)
}

/// [`specular`] unclamped: the contour's signed boundary term, negative for
/// a hole (clockwise). A region's S is the clamped sum of its contours'.
pub fn specular_sum(region: &SphericalPolygon, w: DVec3, n: u32) -> f64 {
    debug_assert!((w.length() - 1.0).abs() < 1e-12, "unit lobe axis");
    boundary_sum(region, w, n) / TAU
}

/// `T_n = (n+1) τ_n` by the telescoped boundary recurrence (module docs).
fn boundary_sum(region: &SphericalPolygon, w: DVec3, n: u32) -> f64 {
    if region.is_empty() {
        return 0.0;
    }
    // Even n starts from T_0 = τ_0; odd n from T_{−1} = 0.
    let base = if n.is_multiple_of(2) {
        pole_fan_solid_angle(region, w)
    } else {
        0.0
    };
    if n == 0 {
        return base;
    }
    // Σ_i (w·ν_i) Σ_j E_{j,i}, j ≡ n−1 (mod 2), j ≤ n−1.
    let edges: f64 = region
        .edges()
        .iter()
        .map(|edge| w.dot(edge.normal) * edge_power_sum(edge, w, n - 1))
        .sum();
    base + edges
}

/// `Σ_{j ≡ top (mod 2), 0 ≤ j ≤ top} ∫_0^Θ (w·u(s))^j ds` along one edge,
/// by the forward recurrence `j E_j = (j−1) R² E_{j−2} + boundary_j`.
fn edge_power_sum(edge: &Edge, w: DVec3, top: u32) -> f64 {
    // t and t' = dt/ds at both ends of the arc.
    let t_a = w.dot(edge.a);
    let dt_a = w.dot(edge.a.cross(edge.normal));
    let t_b = w.dot(edge.b);
    let dt_b = w.dot(edge.b.cross(edge.normal));
    // R² = t² + t'², constant along the great circle.
    let r2 = t_a * t_a + dt_a * dt_a;
    // Base case: E_0 = Θ or E_1 = t'(0) − t'(Θ).
    let (first, mut e) = if top.is_multiple_of(2) {
        (0, edge.angle)
    } else {
        (1, dt_a - dt_b)
    };
    let mut sum = e;
    // Boundary powers t^{j−1} at both ends, for the first step j = first + 2.
    let (mut p_a, mut p_b) = if first == 0 {
        (t_a, t_b)
    } else {
        (t_a * t_a, t_b * t_b)
    };
    let (t2_a, t2_b) = (t_a * t_a, t_b * t_b);
    let mut j = first + 2;
    while j <= top {
        let jf = f64::from(j);
        e = ((jf - 1.0) * r2 * e + p_a * dt_a - p_b * dt_b) / jf;
        sum += e;
        p_a *= t2_a;
        p_b *= t2_b;
        if e.abs() < NEGLIGIBLE_TERM && p_a.abs() < NEGLIGIBLE_TERM && p_b.abs() < NEGLIGIBLE_TERM {
            break;
        }
        j += 2;
    }
    sum
}

/// Solid angle by signed triangles fanned from the axis `w` (the paper's
/// pole triangles, Tanaka–Takahashi 1991, eq. 15–16). For vertices in the
/// closed hemisphere `w·u ≥ 0` the atan2 denominator
/// `1 + w·a + w·b + a·b ≥ 1 + cos Θ` stays positive, so no triangle is
/// ill-conditioned unless its edge itself is nearly a half circle — even
/// when every vertex lies on w's horizon (a hemisphere-filling region).
fn pole_fan_solid_angle(region: &SphericalPolygon, w: DVec3) -> f64 {
    let v = region.vertices();
    let m = v.len();
    -(0..m)
        .map(|i| spherical_triangle_solid_angle(w, v[i], v[(i + 1) % m]))
        .sum::<f64>()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diffuse::lambert;
    use crate::spherical::{clip_to_hemisphere, Vertices};
    use quadrature::double_exponential;
    use std::f64::consts::{FRAC_PI_2, PI};

    /// A spherical polygon from unit vertices, checking that they run
    /// counter-clockwise seen from the centre: for a convex region every
    /// inward edge normal must point toward the vertex centroid.
    fn convex_region(vertices: &[DVec3]) -> SphericalPolygon {
        let unit: Vertices = vertices.iter().map(|v| v.normalize()).collect();
        let region = SphericalPolygon::from_unit_vertices(unit);
        let centroid: DVec3 = region.vertices().iter().copied().sum();
        assert!(region.edges().iter().all(|e| e.normal.dot(centroid) > 0.0));
        region
    }

    /// The octant x, y, z ≥ 0, counter-clockwise seen from the centre.
    fn octant() -> SphericalPolygon {
        convex_region(&[DVec3::X, DVec3::Z, DVec3::Y])
    }

    /// Regular m-gon centred on `axis` with circumradius `radius` (rad).
    fn regular_polygon(axis: DVec3, radius: f64, m: usize) -> SphericalPolygon {
        let (e1, e2) = axis.any_orthonormal_pair();
        let vertices: Vec<DVec3> = (0..m)
            .map(|k| {
                // Decreasing azimuth: counter-clockwise seen from inside.
                let phi = -TAU * k as f64 / m as f64;
                radius.cos() * axis + radius.sin() * (phi.cos() * e1 + phi.sin() * e2)
            })
            .collect();
        convex_region(&vertices)
    }

    /// Adaptive double-exponential quadrature: bisects until each piece
    /// reports an error estimate below its share of `tolerance`.
    fn integrate(f: &dyn Fn(f64) -> f64, a: f64, b: f64, tolerance: f64, depth: u32) -> f64 {
        let out = double_exponential::integrate(f, a, b, tolerance);
        if out.error_estimate <= tolerance || depth == 0 {
            return out.integral;
        }
        let mid = 0.5 * (a + b);
        integrate(f, a, mid, 0.5 * tolerance, depth - 1)
            + integrate(f, mid, b, 0.5 * tolerance, depth - 1)
    }

    /// The paper's H (Tanaka–Takahashi 1991, eq. 22) by quadrature:
    /// `∫_{β0}^{β1} (cos²φ / (tan²α + cos²φ))^{(n+1)/2} dφ`.
    fn paper_h(n: u32, alpha: f64, beta0: f64, beta1: f64) -> f64 {
        let tan2 = alpha.tan().powi(2);
        let f = move |phi: f64| {
            let c2 = phi.cos().powi(2);
            (c2 / (tan2 + c2)).powf((f64::from(n) + 1.0) / 2.0)
        };
        integrate(&f, beta0, beta1, 1e-15, 16)
    }

    /// S of a cone of half-angle ε around the lobe axis:
    /// Tanaka–Takahashi 1991, eq. (10): `S = 1 − cos^{n+1} ε`.
    fn cone(n: u32, epsilon: f64) -> f64 {
        1.0 - epsilon.cos().powf(f64::from(n) + 1.0)
    }

    #[test]
    fn solid_angle_is_positive_for_this_crates_orientation() {
        assert!((solid_angle(&octant()) - FRAC_PI_2).abs() < 1e-15);
        assert!((axial_moment(&octant(), DVec3::Z, 0) - FRAC_PI_2).abs() < 1e-15);
        let cap = regular_polygon(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.4, 7);
        assert!(solid_angle(&cap) > 0.0);
        let pole = axial_moment(&cap, DVec3::new(1.0, 2.0, 3.0).normalize(), 0);
        assert!((solid_angle(&cap) - pole).abs() < 1e-15);
    }

    #[test]
    fn star_solid_angle_is_the_sum_of_its_fan_from_the_centre() {
        // A non-convex five-pointed star around z: fanning from its first
        // vertex (signed triangles) must agree with fanning from the centre
        // (all triangles positive).
        let (outer, inner) = (0.5_f64, 0.2_f64);
        let vertices: Vertices = (0..10)
            .map(|k| {
                let r = if k % 2 == 0 { outer } else { inner };
                let phi = -TAU * k as f64 / 10.0;
                DVec3::new(r.sin() * phi.cos(), r.sin() * phi.sin(), r.cos())
            })
            .collect();
        let star = SphericalPolygon::from_unit_vertices(vertices.clone());
        let from_centre: f64 = (0..10)
            .map(|k| -spherical_triangle_solid_angle(DVec3::Z, vertices[k], vertices[(k + 1) % 10]))
            .sum();
        assert!(from_centre > 0.0);
        assert!((solid_angle(&star) - from_centre).abs() < 1e-15);
        assert!((axial_moment(&star, DVec3::Z, 0) - from_centre).abs() < 1e-15);
    }

    #[test]
    fn first_moment_is_lamberts_formula() {
        // τ_1 = (1/2) Σ (w·ν_i) Θ_i with the inward ν_i (Arvo 1995; the
        // irradiance formula of Tanaka–Takahashi 1991, eq. 12, is τ_1/π).
        let w = DVec3::new(0.2, -0.3, 0.9).normalize();
        for region in [
            octant(),
            regular_polygon(DVec3::new(0.1, 0.2, 1.0).normalize(), 0.7, 5),
        ] {
            let lambert_sum: f64 = region
                .edges()
                .iter()
                .map(|e| 0.5 * w.dot(e.normal) * e.angle)
                .sum();
            assert!((axial_moment(&region, w, 1) - lambert_sum).abs() < 1e-15);
            let d = lambert(&region, w);
            assert!((specular(&region, w, 1) - d).abs() < 1e-15);
        }
    }

    #[test]
    fn octant_moments_match_closed_forms() {
        // About a vertex (w = z): τ_n = (π/2) ∫_0^{π/2} cos^n θ sin θ dθ
        // = π / (2 (n+1)), so S = 1/4 for every n, including n = 1e5 where
        // two edges pass through the lobe's axis.
        for n in [0, 1, 2, 3, 10, 101, 1000, 12345, 100_000] {
            let tau = axial_moment(&octant(), DVec3::Z, n);
            let expected = PI / (2.0 * (f64::from(n) + 1.0));
            assert!((tau / expected - 1.0).abs() < 1e-12, "n = {n}: {tau}");
            assert!((specular(&octant(), DVec3::Z, n) - 0.25).abs() < 1e-12);
        }
        // About the diagonal: τ_2 = wᵀ M w with M = ∫ u uᵀ dω over the
        // octant (π/6 on the diagonal, 1/3 off it): τ_2 = π/6 + 2/3.
        let w = DVec3::ONE.normalize();
        let tau2 = axial_moment(&octant(), w, 2);
        assert!((tau2 - (PI / 6.0 + 2.0 / 3.0)).abs() < 1e-14);
    }

    #[test]
    fn octant_moments_match_two_dimensional_quadrature() {
        // τ_n about a general axis, against ∫∫ (w·u)^n sin θ dθ dφ over
        // θ, φ ∈ [0, π/2].
        let w = DVec3::new(0.3, 0.5, 0.7).normalize();
        for n in [0, 1, 2, 3, 7, 16, 33, 64] {
            let inner = |phi: f64| {
                let f = |theta: f64| {
                    let u = DVec3::new(
                        theta.sin() * phi.cos(),
                        theta.sin() * phi.sin(),
                        theta.cos(),
                    );
                    w.dot(u).powi(n as i32) * theta.sin()
                };
                integrate(&f, 0.0, FRAC_PI_2, 1e-14, 4)
            };
            let reference = integrate(&inner, 0.0, FRAC_PI_2, 1e-13, 4);
            let tau = axial_moment(&octant(), w, n);
            assert!(
                (tau - reference).abs() < 1e-12,
                "n = {n}: {tau} vs {reference}"
            );
        }
    }

    #[test]
    fn regular_polygon_matches_cone_bounds_and_the_papers_h() {
        // A regular m-gon around w lies between its inscribed cone (half-angle
        // α, tan α = tan ε cos(π/m)) and its circumscribed cone (ε), so
        // Tanaka–Takahashi 1991, eq. (10) brackets S. Split into 2m right
        // pole triangles, eq. (21)–(22) give S = 1 − (m/π) H(n, α, π/m).
        let w = DVec3::new(-0.4, 0.1, 0.8).normalize();
        let (epsilon, m) = (0.3_f64, 64);
        let region = regular_polygon(w, epsilon, m);
        let alpha = (epsilon.tan() * (PI / m as f64).cos()).atan();
        for n in [0, 1, 2, 5, 10, 50, 200, 1000, 100_000] {
            let s = specular(&region, w, n);
            let (lo, hi) = (cone(n, alpha), cone(n, epsilon));
            assert!(
                lo - 1e-13 <= s && s <= hi + 1e-13,
                "n = {n}: {lo} ≤ {s} ≤ {hi}"
            );
            let h = paper_h(n, alpha, 0.0, PI / m as f64);
            let expected = 1.0 - m as f64 / PI * h;
            assert!((s - expected).abs() < 1e-12, "n = {n}: {s} vs {expected}");
        }
    }

    #[test]
    fn half_plane_through_the_axis_gives_one_half() {
        // w on an edge of the octant, far (45°) from the other two edges:
        // the lobe sees a half plane, S = 1/2 − O((n+1) cos^n 45°).
        let w = DVec3::new(1.0, 1.0, 0.0).normalize();
        for n in [1000, 10_000, 100_000] {
            let s = specular(&octant(), w, n);
            assert!((s - 0.5).abs() < 1e-12, "n = {n}: S = {s}");
        }
    }

    #[test]
    fn sharp_lobe_near_an_edge_matches_the_papers_h() {
        // w = z at angle α from one edge's great circle (the circle through
        // x and (0, sin α, cos α)), the other edges ≥ 0.5 rad away. The part
        // of the lobe beyond that circle is (1/2π) ∫_{−π/2}^{π/2} cos^{n+1}
        // θ_w(φ) dφ with θ_w from Tanaka–Takahashi 1991, eq. (19), i.e.
        // S = 1 − (1/π) H(n, α, π/2) (eq. 21–22).
        let n = 100_000;
        let alpha = 2.0 / f64::from(n).sqrt();
        let g = |s: f64| s.cos() * DVec3::X + s.sin() * DVec3::new(0.0, alpha.sin(), alpha.cos());
        // The circle's closest point to w is g(π/2); its arc runs from
        // g(π/2 + 1.2) to g(π/2 − 1.2), the region lies on the −y side.
        let region = convex_region(&[
            g(FRAC_PI_2 + 1.2),
            g(FRAC_PI_2 - 1.2),
            DVec3::new(0.3, -0.8, 0.5),
            DVec3::new(-0.3, -0.8, 0.5),
        ]);
        let w = DVec3::Z;
        let far = region.edges()[1..]
            .iter()
            .map(|e| w.dot(e.normal).asin())
            .fold(f64::INFINITY, f64::min);
        assert!(far > 0.5, "other edges at {far} rad");
        assert!((region.edges()[0].normal.dot(w) - alpha.sin()).abs() < 1e-15);
        let s = specular(&region, w, n);
        let expected = 1.0 - paper_h(n, alpha, 0.0, FRAC_PI_2) / PI;
        assert!(expected > 0.1 && expected < 0.99);
        assert!((s - expected).abs() < 1e-11, "S = {s}, expected {expected}");
    }

    #[test]
    fn hemisphere_region_is_accurate_for_every_exponent() {
        // All vertices on w's horizon: a vertex fan is degenerate there,
        // the pole fan is not. S over the hemisphere is 1 for every n
        // (Tanaka–Takahashi 1991, eq. 8–9).
        let w = DVec3::new(0.0, 0.6, 0.8);
        let (e1, e2) = w.any_orthonormal_pair();
        let vertices: Vertices = (0..6)
            .map(|k| {
                let phi = -TAU * k as f64 / 6.0;
                phi.cos() * e1 + phi.sin() * e2
            })
            .collect();
        let region = SphericalPolygon::from_unit_vertices(vertices);
        for n in [0, 1, 2, 3, 64, 1001, 100_000] {
            let s = boundary_sum(&region, w, n) / TAU;
            assert!((s - 1.0).abs() < 1e-13, "n = {n}: S = {s}");
        }
    }

    #[test]
    fn huge_exponents_stay_finite_and_in_range() {
        // Clipped, tilted regions at every exponent up to the kernel's
        // maximum: finite, in [0, 1], and monotone in n is not required,
        // but a region containing the axis must approach 1 and one not
        // containing it must approach 0.
        let w = DVec3::new(0.3, -0.2, 0.9).normalize();
        let inside = regular_polygon(DVec3::new(0.32, -0.2, 0.9).normalize(), 0.2, 5);
        let outside = regular_polygon(DVec3::new(0.9, 0.1, 0.3).normalize(), 0.3, 4);
        let clipped = SphericalPolygon::from_unit_vertices(clip_to_hemisphere(
            regular_polygon(DVec3::new(1.0, 0.0, 0.1).normalize(), 1.2, 6).vertices(),
            w,
        ));
        assert!(!clipped.is_empty());
        for n in [0, 1, 2, 99, 1000, 9999, 50_000, 99_999, 100_000] {
            for region in [&inside, &outside, &clipped] {
                let s = specular(region, w, n);
                assert!(
                    s.is_finite() && (0.0..=1.0).contains(&s),
                    "n = {n}: S = {s}"
                );
                let raw = boundary_sum(region, w, n) / TAU;
                assert!((-1e-12..=1.0 + 1e-12).contains(&raw), "n = {n}: {raw}");
            }
        }
        assert!((specular(&inside, w, 100_000) - 1.0).abs() < 1e-12);
        assert!(specular(&outside, w, 100_000) < 1e-12);
    }

    #[test]
    fn empty_region_gives_zero() {
        let empty = SphericalPolygon::default();
        assert_eq!(axial_moment(&empty, DVec3::Z, 7), 0.0);
        assert_eq!(solid_angle(&empty), 0.0);
        assert_eq!(specular(&empty, DVec3::Z, 0), 0.0);
    }
}
