//! The diffuse factor D by Lambert's closed form.
//!
//! Tanaka–Takahashi 1991, eq. (12) (after Nishita & Nakamae 1983):
//! `D = (1/2π) Σ_i γ_i cos δ_i`, with γ_i the angle edge i subtends at P and
//! δ_i the angle between N and the normal of the plane through P and the
//! edge. The region must already be clipped to the hemisphere `N · u ≥ 0`.

use std::f64::consts::TAU;

use glam::DVec3;

use crate::spherical::SphericalPolygon;

/// `D = (1/π) ∫_{Ω⁺} (N·u) dω` over a polygon already clipped to N's
/// hemisphere, by Lambert's formula (Tanaka–Takahashi 1991, eq. 12).
pub fn lambert(region: &SphericalPolygon, normal: DVec3) -> f64 {
    // Clamp rounding only: the exact value lies in [0, 1].
    lambert_sum(region, normal).clamp(0.0, 1.0)
}

/// [`lambert`] unclamped: the contour's signed boundary term
/// `(1/2π) Σ_i Θ_i (N·ν_i)`, negative for a hole (clockwise). A region's D
/// is the clamped sum of its contours'.
pub fn lambert_sum(region: &SphericalPolygon, normal: DVec3) -> f64 {
    let sum: f64 = region
        .edges()
        .iter()
        .map(|e| e.angle * normal.dot(e.normal))
        .sum();
    sum / TAU
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spherical::clip_to_hemisphere;

    #[test]
    fn hemisphere_filling_light_gives_one() {
        // Tanaka–Takahashi 1991, eq. (11): a light over the whole upper
        // hemisphere gives D = 1. A huge square just above P approaches it.
        let s = 1e7;
        let corners = [
            DVec3::new(s, s, 1.0),
            DVec3::new(s, -s, 1.0),
            DVec3::new(-s, -s, 1.0),
            DVec3::new(-s, s, 1.0),
        ];
        let u = SphericalPolygon::project(&corners, DVec3::ZERO);
        let region = SphericalPolygon::from_unit_vertices(clip_to_hemisphere(&u, DVec3::Z));
        let d = lambert(&region, DVec3::Z);
        assert!((d - 1.0).abs() < 1e-6, "D = {d}");
    }

    #[test]
    fn small_light_matches_point_source_limit() {
        // A light of area A at distance h straight above: D ≈ A / (π h²).
        let (h, a) = (100.0, 0.01);
        let corners = [
            DVec3::new(a, 0.0, h),
            DVec3::new(0.0, -a, h),
            DVec3::new(-a, 0.0, h),
            DVec3::new(0.0, a, h),
        ];
        let area = 2.0 * a * a;
        let u = SphericalPolygon::project(&corners, DVec3::ZERO);
        let d = lambert(&SphericalPolygon::from_unit_vertices(u), DVec3::Z);
        let expected = area / (std::f64::consts::PI * h * h);
        assert!((d / expected - 1.0).abs() < 1e-8);
    }
}
