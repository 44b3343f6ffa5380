//! Error bounds of the polygonal approximations, and the segment counts
//! they ask for.
//!
//! Every curved light is replaced, per shading point, by a polygon whose
//! boundary stays within a thin strip Δ around the true outline (on the
//! unit sphere around P for the sphere, in the light's plane for the disk
//! and the cylinder's end curves). The error of any integral `∫ f dω` is
//! then at most `∫_Δ |f| dω`, and with f the integrand of D,
//! `(1/π) max(0, N·u)`, or of S, `((n+1)/2π) max(0, E_r·u)^n`, that is at
//! most the strip's width times the line integral of |f| along the curve.
//! The bounds below are first order in the width, which the constructions
//! make O(K⁻²); the errors they bound are smaller still (the constructions
//! match the area or moment, so the first-order terms cancel), which the
//! tests measure.

use std::f64::consts::{PI, TAU};

use glam::DVec3;

use super::resolution::{MAX_SEGMENTS, MIN_ADAPTIVE_SEGMENTS};
use crate::geometry::angle_between;

/// What the polygon must be accurate for at one shading point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Demand {
    /// The Phong exponent n of S.
    pub exponent: f64,
    /// False when only D is wanted (no bound on S).
    pub specular: bool,
    /// True when the polygon is integrated whole, so errors that cancel by
    /// its symmetry need no bound; false when occluders may clip it
    /// (`occluded.rs`), where only the strip bound holds.
    pub whole: bool,
}

/// `L_n`: an upper bound on the line integral, along any convex curve of
/// the unit sphere (arc length), of `max(0, e·u)^n` for any unit e.
///
/// Derivation (layer cake): `∫ cosⁿt ds = ∫₀^{π/2} ℓ(t) n cos^{n−1}t sin t dt`
/// with ℓ(t) the curve's length within angle t of e. A convex curve inside
/// the convex cap of radius t ≤ π/2 is no longer than its perimeter
/// `2π sin t`, so the integral is at most
/// `2πn ∫ sin²t cos^{n−1}t dt = 2πn W_{n−1}/(n+1)` with Wallis' integral
/// `W_m = ∫₀^{π/2} cos^m t dt`, `W_m ≤ sqrt(π/2m)` for m ≥ 1 (from
/// `W_m W_{m−1} = π/2m` and W decreasing) and ≤ π/2 otherwise; and, the
/// curve lying in the hemisphere `e·u > 0` where the integrand is non-zero,
/// never more than that hemisphere's perimeter 2π. For large n the bound is
/// `~ 2π sqrt(π/2n) ≈ 7.9/sqrt(n)`; `line_integral_bound_holds` in the tests
/// re-measures it on circles.
#[inline]
pub(crate) fn lobe_line_bound(n: f64) -> f64 {
    if n < 1.0 {
        return TAU;
    }
    // W_{n−1} with m = n − 1.
    let wallis = if n >= 2.0 {
        (PI / (2.0 * (n - 1.0))).sqrt()
    } else {
        PI / 2.0
    };
    (TAU * n * wallis / (n + 1.0)).min(TAU)
}

/// The coefficient G with `|error| ≤ w · G` for a strip of angular width
/// at most w swept by convex curves of angular length at most `length`,
/// lying at angular distance at least `t_normal` from N and `t_mirror`
/// from E_r: the larger of D's (unless `diffuse_exact`) and, when wanted,
/// S's. Each is the largest integrand's line integral along one curve,
/// `min(length · peak, L_n)`, times the integrand's scale.
#[inline]
pub(crate) fn strip_coefficient(
    length: f64,
    t_normal: f64,
    t_mirror: f64,
    diffuse_exact: bool,
    demand: Demand,
) -> f64 {
    // D: (1/π)·∫ max(0, N·u) ds.
    let d = if diffuse_exact {
        0.0
    } else {
        (length * cos_plus(t_normal)).min(lobe_line_bound(1.0)) / PI
    };
    if !demand.specular {
        return d;
    }
    let n = demand.exponent;
    let peak = cos_plus(t_mirror).powf(n);
    let s = (n + 1.0) / TAU * (length * peak).min(lobe_line_bound(n));
    d.max(s)
}

/// Angular distance from the unit vector `e` to every direction from `p`
/// into the ball of radius `radius` around `center` (0 when P is in it).
#[inline]
pub(crate) fn distance_to_ball(e: DVec3, p: DVec3, center: DVec3, radius: f64) -> f64 {
    let v = center - p;
    let d = v.length();
    if d <= radius {
        return 0.0;
    }
    (angle_between(e, v) - (radius / d).asin()).max(0.0)
}

/// `max(0, cos t)` for t ≥ 0.
#[inline]
fn cos_plus(t: f64) -> f64 {
    if t >= PI / 2.0 {
        0.0
    } else {
        t.cos()
    }
}

/// The least K in [[`MIN_ADAPTIVE_SEGMENTS`], [`MAX_SEGMENTS`]] with
/// `sin²(π/K) / cos(π/K) ≤ q` (the sphere's strip width in units of
/// `sin γ cos γ`, see `sphere.rs`).
#[inline]
pub(crate) fn segments_for_sin2_over_cos(q: f64) -> u32 {
    // sin²x = q cos x  ⇔  cos x = 2 / (q + sqrt(q² + 4)).
    let c = 2.0 / (q + (q * q + 4.0).sqrt());
    let x = (1.0 - c * c).max(0.0).sqrt().atan2(c);
    segments_for_angle(x)
}

/// The least K in [[`MIN_ADAPTIVE_SEGMENTS`], [`MAX_SEGMENTS`]] with
/// `π/K ≤ x`.
#[inline]
pub(crate) fn segments_for_angle(x: f64) -> u32 {
    if x.is_nan() || x <= 0.0 {
        return MAX_SEGMENTS;
    }
    let k = (PI / x).ceil();
    if k >= MAX_SEGMENTS as f64 {
        MAX_SEGMENTS
    } else {
        (k as u32).max(MIN_ADAPTIVE_SEGMENTS)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Trapezoidal rule over the full period: spectrally accurate for the
    /// smooth periodic integrand, and exact enough at the kink of (·)₊
    /// with this many nodes for a bound check.
    fn circle_integral(psi: f64, theta_e: f64, n: f64) -> f64 {
        let (a, b) = (psi.cos() * theta_e.cos(), psi.sin() * theta_e.sin());
        let m = 4000;
        let sum: f64 = (0..m)
            .map(|i| {
                let phi = TAU * i as f64 / m as f64;
                (a + b * phi.cos()).max(0.0).powf(n)
            })
            .sum();
        psi.sin() * TAU * sum / m as f64
    }

    #[test]
    fn line_integral_bound_holds() {
        let mut worst: f64 = 0.0;
        for &n in &[0.0, 0.5, 1.0, 2.0, 8.0, 64.0, 512.0, 4096.0] {
            for i in 1..=60 {
                let psi = PI / 2.0 * i as f64 / 60.0;
                for j in 0..=60 {
                    let theta_e = PI * j as f64 / 60.0;
                    let ratio = circle_integral(psi, theta_e, n) / lobe_line_bound(n);
                    worst = worst.max(ratio);
                }
            }
            // Around the worst small circle for large n, sample finely.
            let psi_star = (1.0 / (n + 1.0)).sqrt().asin();
            for i in 0..200 {
                let psi = psi_star * (0.2 + 3.0 * i as f64 / 200.0);
                if psi < PI / 2.0 {
                    worst = worst.max(circle_integral(psi, 0.0, n) / lobe_line_bound(n));
                    worst = worst.max(circle_integral(psi, psi, n) / lobe_line_bound(n));
                }
            }
        }
        assert!(
            worst <= 1.0 + 1e-12,
            "line integral reaches {worst} of the bound"
        );
        println!("line integral over circles: at most {worst:.4} of L_n");
        assert!(worst > 0.3, "bound is looser than derived: {worst}");
    }

    #[test]
    fn segment_counts_meet_their_conditions() {
        for &q in &[1e-12, 1e-8, 1e-5, 1e-3, 0.05] {
            let k = segments_for_sin2_over_cos(q) as f64;
            let x = PI / k;
            if k < MAX_SEGMENTS as f64 {
                assert!(
                    x.sin().powi(2) / x.cos() <= q * (1.0 + 1e-12),
                    "q {q}: K {k}"
                );
            }
            if k > MIN_ADAPTIVE_SEGMENTS as f64 {
                let y = PI / (k - 1.0);
                assert!(
                    y.sin().powi(2) / y.cos() > q,
                    "q {q}: K {k} is not the least"
                );
            }
        }
        assert_eq!(segments_for_angle(2.0), MIN_ADAPTIVE_SEGMENTS);
        assert_eq!(segments_for_angle(0.0), MAX_SEGMENTS);
    }
}
