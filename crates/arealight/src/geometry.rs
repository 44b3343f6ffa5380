//! Robust scalar and vector helpers for spherical geometry.
//!
//! Raw `acos(dot)` loses all precision for nearly parallel or antiparallel
//! unit vectors (the derivative of `acos` is infinite at ±1), so angles are
//! computed with `atan2` of the cross- and dot-products instead.

use glam::{DVec2, DVec3};

/// `sqrt(max(x, 0))`: a square root that tolerates tiny negative rounding.
#[inline]
pub fn safe_sqrt(x: f64) -> f64 {
    x.max(0.0).sqrt()
}

/// `acos(clamp(x, -1, 1))`: an arc cosine that tolerates rounding past ±1.
///
/// Prefer [`angle_between`] for the angle between two vectors.
/// 2-D coordinates in the plane with normal `normal`, in a basis
/// `(e₁, e₂)` with `e₁ × e₂ = n`, so that counter-clockwise about n stays
/// counter-clockwise; relative to `origin`.
pub(crate) fn plane_basis(normal: DVec3) -> (DVec3, DVec3) {
    let e1 = normal.any_orthonormal_vector();
    (e1, normal.cross(e1))
}

/// `vertices` in the plane coordinates of [`plane_basis`], relative to `origin`.
pub(crate) fn to_plane(vertices: &[DVec3], normal: DVec3, origin: DVec3) -> Vec<DVec2> {
    let (e1, e2) = plane_basis(normal);
    vertices
        .iter()
        .map(|&v| {
            let d = v - origin;
            DVec2::new(d.dot(e1), d.dot(e2))
        })
        .collect()
}

#[cfg(test)]
pub fn safe_acos(x: f64) -> f64 {
    x.clamp(-1.0, 1.0).acos()
}

/// `asin(clamp(x, -1, 1))`.
#[cfg(test)]
pub fn safe_asin(x: f64) -> f64 {
    x.clamp(-1.0, 1.0).asin()
}

/// `v / |v|` for a finite `v`, without overflow or underflow: the plain
/// reciprocal length when `|v|²` is a normal number, else `v` is first divided by its
/// largest component, so every length from the smallest normal f64
/// (~2.2e-308) up normalises. `None` for the zero vector, for vectors whose
/// components are all subnormal (too few bits for a direction) and for
/// non-finite `v`.
#[inline]
pub fn normalize_scaled(v: DVec3) -> Option<DVec3> {
    // |v|² must be a normal number: below ~2.2e-308 (|v| < 1.5e-154) it
    // has lost bits, and beyond f64::MAX (|v| > 1.3e154) it is infinite.
    let length_squared = v.length_squared();
    if (f64::MIN_POSITIVE..f64::INFINITY).contains(&length_squared) {
        return Some(v * length_squared.sqrt().recip());
    }
    // |v|² overflows or underflows in f64: scale v first.
    let scale = v.abs().max_element();
    (scale >= f64::MIN_POSITIVE && scale.is_finite()).then(|| (v / scale).normalize())
}

/// Angle in `[0, π]` between two vectors of any non-zero length,
/// as `atan2(|a × b|, a · b)`: accurate to rounding at every angle.
#[inline]
pub fn angle_between(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

/// Signed solid angle of the spherical triangle with unit vertices `a, b, c`,
/// by the atan2 form of Van Oosterom & Strackee (1983):
/// `tan(Ω/2) = a·(b×c) / (1 + a·b + b·c + c·a)`.
///
/// Positive when `a, b, c` run counter-clockwise seen from outside the
/// sphere (that is, `a·(b×c) > 0`).
#[inline]
pub fn spherical_triangle_solid_angle(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let numerator = a.dot(b.cross(c));
    let denominator = 1.0 + a.dot(b) + b.dot(c) + c.dot(a);
    2.0 * numerator.atan2(denominator)
}

/// Newell's normal of a polygon: twice its vector area. Its direction is the
/// right-hand-rule normal of the vertex order; its length is twice the area.
pub fn newell_normal(vertices: &[DVec3]) -> DVec3 {
    let m = vertices.len();
    // Relative to the first vertex, so large offsets do not cost precision.
    let origin = vertices.first().copied().unwrap_or(DVec3::ZERO);
    let mut sum = DVec3::ZERO;
    for i in 0..m {
        let a = vertices[i] - origin;
        let b = vertices[(i + 1) % m] - origin;
        sum += a.cross(b);
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn normalize_scaled_spans_the_exponent_range() {
        for scale in [1e-300, 1e-160, 1e-154, 1.0, 1e154, 1e160, 1e300, 1.7e308] {
            let v = DVec3::new(3.0, -4.0, 12.0) * (scale / 13.0);
            let u = normalize_scaled(v).unwrap();
            let expected = DVec3::new(3.0, -4.0, 12.0) / 13.0;
            assert!((u - expected).length() < 4e-16, "{scale:e}: {u}");
        }
        assert_eq!(normalize_scaled(DVec3::ZERO), None);
        // Subnormal components carry too few bits for a direction.
        assert_eq!(normalize_scaled(DVec3::new(1e-310, 0.0, 1e-311)), None);
        assert_eq!(normalize_scaled(DVec3::new(f64::INFINITY, 0.0, 0.0)), None);
    }

    #[test]
    fn angle_between_is_accurate_near_zero_and_pi() {
        let a = DVec3::X;
        let tiny = 1e-12;
        let b = DVec3::new(1.0, tiny, 0.0);
        assert!((angle_between(a, b) - tiny).abs() < 1e-24);
        let c = DVec3::new(-1.0, tiny, 0.0);
        assert!((angle_between(a, c) - (PI - tiny)).abs() < 1e-15);
        assert!((angle_between(a, DVec3::Y) - FRAC_PI_2).abs() < 1e-16);
    }

    #[test]
    fn safe_helpers_clamp() {
        assert_eq!(safe_sqrt(-1e-18), 0.0);
        assert_eq!(safe_acos(1.0 + 1e-15), 0.0);
        assert!((safe_acos(-1.0 - 1e-15) - PI).abs() < 1e-15);
        assert!((safe_asin(2.0) - FRAC_PI_2).abs() < 1e-15);
    }

    #[test]
    fn octant_triangle_has_solid_angle_pi_over_2() {
        let omega = spherical_triangle_solid_angle(DVec3::X, DVec3::Y, DVec3::Z);
        assert!((omega - FRAC_PI_2).abs() < 1e-15);
        let reversed = spherical_triangle_solid_angle(DVec3::X, DVec3::Z, DVec3::Y);
        assert!((reversed + FRAC_PI_2).abs() < 1e-15);
    }

    #[test]
    fn newell_normal_of_unit_square_is_twice_area() {
        let square = [
            DVec3::new(0.0, 0.0, 5.0),
            DVec3::new(1.0, 0.0, 5.0),
            DVec3::new(1.0, 1.0, 5.0),
            DVec3::new(0.0, 1.0, 5.0),
        ];
        let n = newell_normal(&square);
        assert!((n - DVec3::new(0.0, 0.0, 2.0)).length() < 1e-15);
    }
}
