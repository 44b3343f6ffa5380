//! Sampling directions toward a triangle: uniform in solid angle (Arvo
//! 1995) and uniform in area, each paired with its pdf.
//!
//! # Solid-angle sampling (Arvo 1995)
//!
//! Arvo, "Stratified sampling of spherical triangles", SIGGRAPH 95, §3,
//! maps the unit square onto a spherical triangle `A B C` so that equal
//! areas of the square map to equal solid angles:
//!
//! 1. `u₀` picks the sub-triangle `A B Ĉ`, with `Ĉ` on the arc `A C`,
//!    whose solid angle is `Â = u₀ Ω`;
//! 2. `u₁` picks the point on the arc `B Ĉ` at angle θ from `B` with
//!    `1 − cos θ = u₁ (1 − cos d)`, d the length of that arc.
//!
//! Arvo locates `Ĉ` by `cos b̂ = q`, q a ratio of terms that are each
//! O(Ω) differences of O(1) trigonometric values. Measured in
//! `tests/sampling.rs` (`half_angle_step_keeps_precision_on_tiny_triangles`),
//! the sub-triangle that formula finds is off by a relative ~1e-7 at 5e-8 sr and ~1e-3 at 5e-12 sr. The same point
//! is found here from the half-angle formula for the excess of a triangle
//! with two sides `b̂, c` and the included angle α,
//! `tan(Â/2) = tan(b̂/2) tan(c/2) sin α / (1 + tan(b̂/2) tan(c/2) cos α)`,
//! solved for b̂:
//!
//! ```text
//! b̂ = 2 atan2( sin(Â/2) cos(c/2),  sin(c/2) sin(α − Â/2) )
//! ```
//!
//! which keeps full relative precision as Â → 0 (α − Â/2 > 0 in every
//! spherical triangle). Step 2 is likewise written with half angles,
//! `sin(θ/2) = √u₁ sin(d/2)`, instead of `z = 1 − u₁ (1 − Ĉ·B)`.
//!
//! # Area sampling
//!
//! Uniform points on the planar triangle, by the square-root map of the
//! unit square, with pdf 1/A per unit area; [`solid_angle_pdf_from_area`]
//! converts it to per steradian, `p_ω = p_A r² / |cos ψ|`. The Monte Carlo
//! estimator uses it for triangles below
//! [`MIN_SPHERICAL_SAMPLING_SOLID_ANGLE`].

use glam::DVec3;

use crate::geometry::{angle_between, safe_sqrt, spherical_triangle_solid_angle};
use crate::triangulate::Triangle;

/// Below this solid angle (sr) a triangle is sampled by area instead of
/// by Arvo's map. Arvo's inversion as published loses precision about
/// here (a relative 1e-7 in the sub-triangle's area at 5e-8 sr, growing
/// as Ω shrinks). The half-angle form used here does not, but the unit
/// vectors of a triangle only s ≈ √(2Ω) rad across carry a relative error
/// ε/s, and its edge-plane cross products likewise. Area sampling works on
/// the light's own points and has neither limit, is cheaper per sample, and
/// for a triangle this small its density is uniform in solid angle to
/// within ~s ≈ 5e-4 (times tan ψ at grazing angles), so switching costs no
/// visible variance.
pub const MIN_SPHERICAL_SAMPLING_SOLID_ANGLE: f64 = 1e-7;

/// A spherical triangle with the quantities Arvo's map needs, computed
/// once so that each sample costs a few trigonometric calls.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphericalTriangle {
    a: DVec3,
    b: DVec3,
    c: DVec3,
    /// Solid angle Ω.
    solid_angle: f64,
    /// Interior angle α at `a`.
    alpha: SinCos,
    /// `cos(c/2)`, `sin(c/2)` of the arc length c of side `a b`.
    half_c: SinCos,
    /// Unit tangent at `a` toward `c`, perpendicular to `a`.
    toward_c: DVec3,
}

/// Sine and cosine of one angle.
#[derive(Debug, Clone, Copy, PartialEq)]
struct SinCos {
    sin: f64,
    cos: f64,
}

impl SinCos {
    fn of(angle: f64) -> Self {
        let (sin, cos) = angle.sin_cos();
        Self { sin, cos }
    }
}

/// A direction sampled uniformly in solid angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphericalSample {
    /// Unit direction inside the triangle.
    pub direction: DVec3,
    /// Density of `direction` per steradian.
    pub pdf: f64,
}

/// A point sampled uniformly on a planar triangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AreaSample {
    /// The point on the triangle.
    pub point: DVec3,
    /// Density of `point` per unit area.
    pub pdf: f64,
}

impl SphericalTriangle {
    /// The spherical triangle with unit vertices `a, b, c` (either
    /// orientation), or `None` when it has no solid angle to sample.
    pub fn new(a: DVec3, b: DVec3, c: DVec3) -> Option<Self> {
        let solid_angle = spherical_triangle_solid_angle(a, b, c).abs();
        let (normal_ab, normal_ac) = (a.cross(b), a.cross(c));
        let toward_c = normal_ac.cross(a).try_normalize()?;
        if solid_angle.is_nan() || solid_angle <= 0.0 || normal_ab == DVec3::ZERO {
            return None;
        }
        Some(Self {
            a,
            b,
            c,
            solid_angle,
            alpha: SinCos::of(angle_between(normal_ab, normal_ac)),
            half_c: SinCos::of(0.5 * angle_between(a, b)),
            toward_c,
        })
    }

    /// The spherical triangle that the planar `triangle` subtends at `origin`.
    pub fn subtended(triangle: &Triangle, origin: DVec3) -> Option<Self> {
        let unit = |v: DVec3| (v - origin).try_normalize();
        Self::new(unit(triangle.a)?, unit(triangle.b)?, unit(triangle.c)?)
    }

    /// The vertices `a, b, c`.
    pub fn vertices(&self) -> [DVec3; 3] {
        [self.a, self.b, self.c]
    }

    /// Solid angle Ω in steradians.
    pub fn solid_angle(&self) -> f64 {
        self.solid_angle
    }

    /// The point `Ĉ` on the arc `a c` such that the sub-triangle `a b Ĉ`
    /// has solid angle `sub_area` (Arvo 1995, §3, step 1; half-angle form).
    pub fn point_on_ac(&self, sub_area: f64) -> DVec3 {
        let half = SinCos::of(0.5 * sub_area);
        // b̂/2 = atan2(y, x), y = sin(Â/2) cos(c/2), x = sin(c/2) sin(α − Â/2).
        let y = half.sin * self.half_c.cos;
        let x = self.half_c.sin * (self.alpha.sin * half.cos - self.alpha.cos * half.sin);
        // cos b̂ and sin b̂ from the half angle's (x, y)/ρ, without atan2.
        let rho2 = x * x + y * y;
        let (cos_b, sin_b) = ((x * x - y * y) / rho2, 2.0 * x * y / rho2);
        cos_b * self.a + sin_b * self.toward_c
    }
}

/// A direction uniform in solid angle over `tri`, from `u ∈ [0, 1)²`
/// (Arvo 1995, §3). Stratified `u` gives stratified directions: the map
/// preserves area. `u = (·, 0)` gives `b`, `(1, 1)` gives `c`.
pub fn sample_spherical_triangle(tri: &SphericalTriangle, u: [f64; 2]) -> SphericalSample {
    // Step 1: Ĉ on arc AC with area(A, B, Ĉ) = u₀ Ω.
    let c_hat = tri.point_on_ac(u[0] * tri.solid_angle);
    // Step 2: θ along arc B Ĉ with 1 − cos θ = u₁ (1 − cos d), that is
    // sin(θ/2) = √u₁ sin(d/2), with sin(d/2) = |Ĉ − B| / 2.
    let chord = c_hat - tri.b;
    let half_theta_sin = safe_sqrt(u[1]) * 0.5 * chord.length();
    let half_theta_cos = safe_sqrt(1.0 - half_theta_sin * half_theta_sin);
    let (sin_t, cos_t) = (
        2.0 * half_theta_sin * half_theta_cos,
        1.0 - 2.0 * half_theta_sin * half_theta_sin,
    );
    // Unit tangent at B toward Ĉ, from the chord (no cancellation near B).
    let tangent = (chord - chord.dot(tri.b) * tri.b).normalize_or_zero();
    SphericalSample {
        direction: (cos_t * tri.b + sin_t * tangent).normalize(),
        pdf: spherical_triangle_pdf(tri),
    }
}

/// Density of [`sample_spherical_triangle`], per steradian: `1/Ω` inside
/// the triangle.
pub fn spherical_triangle_pdf(tri: &SphericalTriangle) -> f64 {
    1.0 / tri.solid_angle
}

/// A point uniform in area on `tri`, from `u ∈ [0, 1)²` by the
/// square-root map `(1 − √u₀) a + √u₀ (1 − u₁) b + √u₀ u₁ c`.
pub fn sample_triangle_area(tri: &Triangle, u: [f64; 2]) -> AreaSample {
    let s = u[0].sqrt();
    AreaSample {
        point: tri.point(s * (1.0 - u[1]), s * u[1]),
        pdf: triangle_area_pdf(tri),
    }
}

/// Density of [`sample_triangle_area`], per unit area: `1/A`.
pub fn triangle_area_pdf(tri: &Triangle) -> f64 {
    1.0 / tri.area()
}

/// Converts a density per unit area at `point` (on a surface with unit
/// normal `normal`) to a density per steradian of directions from
/// `origin`: `p_ω = p_A r² / |cos ψ|`, ψ the angle between the normal and
/// the direction. Infinite when the direction grazes the surface.
pub fn solid_angle_pdf_from_area(pdf_area: f64, origin: DVec3, point: DVec3, normal: DVec3) -> f64 {
    let d = point - origin;
    let r2 = d.length_squared();
    // r² / |cos ψ| = r³ / |n·d|.
    let projected = normal.dot(d).abs();
    if projected > 0.0 {
        pdf_area * r2 * r2.sqrt() / projected
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn octant() -> SphericalTriangle {
        SphericalTriangle::new(DVec3::X, DVec3::Y, DVec3::Z).unwrap()
    }

    #[test]
    fn corners_of_the_square_map_to_vertices() {
        // Arvo 1995, §3: u = (·, 0) → B, (1, 1) → C, (0, 1) → A.
        let t = octant();
        let at = |u| sample_spherical_triangle(&t, u).direction;
        assert!((at([0.3, 0.0]) - DVec3::Y).length() < 1e-15);
        assert!((at([1.0, 1.0]) - DVec3::Z).length() < 1e-15);
        assert!((at([0.0, 1.0]) - DVec3::X).length() < 1e-15);
        assert!((spherical_triangle_pdf(&t) - 2.0 / std::f64::consts::PI).abs() < 1e-15);
    }

    #[test]
    fn sub_triangle_has_the_requested_solid_angle() {
        // Step 1 checked against the independent Van Oosterom–Strackee area.
        let t = octant();
        for k in 1..10 {
            let target = t.solid_angle() * k as f64 / 10.0;
            let c_hat = t.point_on_ac(target);
            let got = spherical_triangle_solid_angle(DVec3::X, DVec3::Y, c_hat);
            assert!((got / target - 1.0).abs() < 1e-13, "{got} vs {target}");
        }
    }

    #[test]
    fn area_pdf_converts_to_solid_angle() {
        // A tiny square patch at distance 2 seen head-on: p_ω ≈ p_A r².
        let p = solid_angle_pdf_from_area(0.5, DVec3::ZERO, DVec3::new(0.0, 0.0, 2.0), -DVec3::Z);
        assert!((p - 2.0).abs() < 1e-15);
        let tilted = solid_angle_pdf_from_area(
            1.0,
            DVec3::ZERO,
            DVec3::new(0.0, 0.0, 1.0),
            DVec3::new(0.0, 0.6, 0.8),
        );
        assert!((tilted - 1.0 / 0.8).abs() < 1e-15);
    }

    #[test]
    fn area_samples_lie_in_the_triangle() {
        let tri = Triangle::new(DVec3::ZERO, DVec3::X, DVec3::Y);
        for i in 0..100 {
            let u = [(i as f64 * 0.618).fract(), (i as f64 * 0.7548).fract()];
            let s = sample_triangle_area(&tri, u);
            assert!(s.point.x >= 0.0 && s.point.y >= 0.0 && s.point.x + s.point.y <= 1.0);
            assert_eq!(s.pdf, 2.0);
        }
    }
}
