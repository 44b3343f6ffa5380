//! Disk lights: a one-sided disk as the regular K-gon of equal area in its
//! plane (Tanaka–Takahashi 1991, §4.5: curved sources by polygonal
//! approximation).
//!
//! The K-gon's circumradius is `R = r sqrt((2π/K) / sin(2π/K))`, so its
//! area is πr²: the error's second-order term, the integrand's mean times
//! the signed area between polygon and circle, cancels (an inscribed
//! polygon would lose ~(2π/K)²/6 of the area). What is left is of third
//! order in π/K, bounded in `bound.rs` and `Circle::segments`.

use std::f64::consts::{PI, TAU};

use glam::DVec3;

use super::bound::{
    clipped_error, least_count, planar_variation, step_for_cubic, Demand, PlanarRing, Sliver,
    SmoothRoute, SAFETY,
};
use super::resolution::{Resolution, MIN_ADAPTIVE_SEGMENTS};
use super::{check_positive, check_unit, check_vector, ring, Curved};
use crate::error::Result;
use crate::frame::ShadingPoint;

/// A one-sided disk emitting towards its normal with uniform radiance.
#[derive(Debug, Clone, PartialEq)]
pub struct DiskLight {
    circle: Circle,
    resolution: Resolution,
}

impl DiskLight {
    /// Validates a finite centre, a non-zero normal (the emitting side;
    /// normalised here), a radius > 0 and the resolution.
    pub fn new(center: DVec3, normal: DVec3, radius: f64, resolution: Resolution) -> Result<Self> {
        check_vector("center", center)?;
        let normal = check_unit("normal", normal)?;
        check_positive("radius", radius)?;
        resolution.validate()?;
        Ok(Self {
            circle: Circle::new(center, normal, radius),
            resolution,
        })
    }

    /// The centre.
    pub fn center(&self) -> DVec3 {
        self.circle.center
    }

    /// The unit normal of the emitting side.
    pub fn normal(&self) -> DVec3 {
        self.circle.normal
    }

    /// The radius.
    pub fn radius(&self) -> f64 {
        self.circle.radius
    }

    /// How the disk is polygonised.
    pub fn resolution(&self) -> Resolution {
        self.resolution
    }
}

impl Curved for DiskLight {
    /// The disk's polygon for `point`; `None` behind or on its plane.
    fn outline_into(
        &self,
        point: &ShadingPoint,
        demand: Demand,
        vertices: &mut Vec<DVec3>,
    ) -> Option<DVec3> {
        self.circle
            .outline_into(point, demand, self.resolution, vertices)
    }
}

/// A circle with its plane's frame, for the disk and the cylinder's caps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Circle {
    pub center: DVec3,
    /// Unit normal; the frame (e1, e2, normal) is right-handed.
    pub normal: DVec3,
    pub radius: f64,
    pub e1: DVec3,
    pub e2: DVec3,
}

impl Circle {
    pub fn new(center: DVec3, normal: DVec3, radius: f64) -> Self {
        let (e1, e2) = normal.any_orthonormal_pair();
        let e2 = if e1.cross(e2).dot(normal) < 0.0 {
            -e2
        } else {
            e2
        };
        Self {
            center,
            normal,
            radius,
            e1,
            e2,
        }
    }

    /// The equal-area K-gon seen from `point`, counter-clockwise about the
    /// normal, into `vertices` (cleared first); returns the normal, or
    /// `None` when P is behind or on the plane.
    pub fn outline_into(
        &self,
        point: &ShadingPoint,
        demand: Demand,
        resolution: Resolution,
        vertices: &mut Vec<DVec3>,
    ) -> Option<DVec3> {
        let h = (point.position() - self.center).dot(self.normal);
        if h <= 0.0 {
            return None;
        }
        let k = match resolution {
            Resolution::Segments(k) => k,
            Resolution::Tolerance(t) => self.segments(point, h, demand, t),
        };
        let big_r = self.radius * equal_area_scale(k);
        let step = TAU / k as f64;
        vertices.clear();
        vertices.extend(
            ring(0.0, step, k).map(|(c, s)| self.center + big_r * (c * self.e1 + s * self.e2)),
        );
        Some(self.normal)
    }

    /// The least K meeting `tolerance` at `point` (`bound.rs`).
    ///
    /// On the circle C (arc length `s = r φ`) the equal-area K-gon's side
    /// at azimuth x ∈ [−ε, ε] from its middle, ε = π/K, lies at radius
    /// `ρ = R cos ε / cos x`; its offset in area per unit length,
    /// `δ = (ρ² − r²) / 2r ≈ R cos ε (x² − ε²/3) / 2`, has exactly zero mean
    /// over the side (the area is matched), and its running integral peaks
    /// at `x = ε/√3`:
    ///
    /// ```text
    ///   ‖Δ₁‖∞ ≤ r R₈ ε³ (1 + ε/2) / (9√3)
    /// ```
    ///
    /// (R₈ ≥ R the circumradius at K = [`MIN_ADAPTIVE_SEGMENTS`]; the factor
    /// covers the departure from the parabola, measured in
    /// `offset_meets_its_bound`). The solid angle per unit area is
    /// `J = h / d³`, between `h / d_max³` and `h / d_min³` over the annulus
    /// `r cos(π/8) ≤ ρ ≤ R₈` that holds every K ≥ 8 polygon, and unimodal
    /// along C; seen from P, C is a conic, so N·u and E_r·u have at most two
    /// maxima along it, their ranges taken over the ball of radius R₈.
    fn segments(&self, point: &ShadingPoint, h: f64, demand: Demand, tolerance: f64) -> u32 {
        let p = point.position();
        let r = self.radius;
        let outer = r * equal_area_scale(MIN_ADAPTIVE_SEGMENTS);
        let inner = r * (PI / MIN_ADAPTIVE_SEGMENTS as f64).cos();
        let radial = ((p - self.center) - h * self.normal).length();
        let gap = (inner - radial).max(radial - outer).max(0.0);
        let ring = PlanarRing::new(point, demand, self.center, outer, h, gap, radial + outer);
        let traces = ring.traces();
        if !demand.whole {
            return clipped_segments(ring.clipped_peak(), outer, tolerance);
        }
        let cubic = r * outer / (9.0 * 3f64.sqrt());
        let smooth = r * r * outer / 48.0;
        let planar = ring.planar;
        let (j_min, j_max) = (planar.j_min, planar.j_max);
        let bound = |k: u32| {
            let e = PI / k as f64;
            let a = outer * e * e;
            let sliver = Sliver {
                offset: a / 3.0 * (1.0 + e),
                mean_square: a * a / 45.0 * (1.0 + e),
                length: TAU * outer,
                curvature: 1.0 / r,
            };
            traces.clone().fold(0.0f64, |worst, t| {
                let route = SmoothRoute {
                    delta_2: smooth * e.powi(4) * (1.0 + e),
                    radius: r,
                };
                let delta_1 = cubic * e.powi(3) * (1.0 + 0.5 * e);
                worst.max(planar.error(t, delta_1, Some(route), &sliver))
            })
        };
        let limit = tolerance / SAFETY;
        // A lower estimate: the least K of either route's own term.
        let start = || {
            traces.clone().fold(0.0f64, |k, t| {
                let cubic_route =
                    PI / step_for_cubic(limit / (cubic * planar_variation(*t, j_min, j_max)));
                let unit = SmoothRoute {
                    delta_2: smooth,
                    radius: r,
                };
                let quartic_route = PI * (planar.smooth_route(t, unit) / limit).powf(0.25);
                k.max(cubic_route.min(quartic_route))
            })
        };
        least_count(MIN_ADAPTIVE_SEGMENTS, limit, start, bound)
    }
}

/// The least K meeting `tolerance` when occluders may clip the polygon
/// (`bound.rs`, "Clipped polygons"): the strip bound
/// `max (f J) · R₈ · 2π √⟨η²⟩` with `⟨η²⟩ ≤ (R₈ ε²)² (1 + ε) / 45`
/// (`radial_offset_meets_its_bounds`), `peak` the largest f J over the
/// annulus `r cos(π/8) ≤ ρ ≤ R₈` (`outer` = R₈). No cancellation is used.
fn clipped_segments(peak: f64, outer: f64, tolerance: f64) -> u32 {
    let bound = |k: u32| {
        let e = PI / k as f64;
        let a = outer * e * e;
        clipped_error(peak, outer, TAU, a * a / 45.0 * (1.0 + e))
    };
    let limit = tolerance / SAFETY;
    // The bound at ε without its factor √(1 + ε), solved for K = π/ε.
    let start = || PI * (clipped_error(peak, outer, TAU, outer * outer / 45.0) / limit).sqrt();
    least_count(MIN_ADAPTIVE_SEGMENTS, limit, start, bound)
}

/// `R / r` for the regular K-gon of area πr²: `sqrt((2π/K) / sin(2π/K))`.
pub(crate) fn equal_area_scale(k: u32) -> f64 {
    let x = TAU / k as f64;
    (x / x.sin()).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offset_meets_its_bound() {
        // The running integral of the area offset (ρ² − r²)/2 per unit
        // azimuth over one side, by the trapezoidal rule: its half range
        // against r R ε³ (1 + ε/2) / (9√3) (the side's total is zero).
        let mut worst: f64 = 0.0;
        let r = 0.7;
        for &k in &[8u32, 12, 16, 64, 256] {
            let eps = PI / k as f64;
            let big_r = r * equal_area_scale(k);
            let m = 20_000;
            let h = 2.0 * eps / m as f64;
            let offset = |i: usize| {
                let x = -eps + 2.0 * eps * i as f64 / m as f64;
                let rho = big_r * eps.cos() / x.cos();
                0.5 * (rho * rho - r * r)
            };
            let (mut run, mut lo, mut hi) = (0.0f64, 0.0f64, 0.0f64);
            for i in 0..m {
                run += 0.5 * h * (offset(i) + offset(i + 1));
                lo = lo.min(run);
                hi = hi.max(run);
            }
            assert!(run.abs() < 1e-6 * hi, "K {k}: side total {run:e}");
            let bound = r * big_r * eps.powi(3) * (1.0 + 0.5 * eps) / (9.0 * 3f64.sqrt());
            let ratio = 0.5 * (hi - lo) / bound;
            assert!(ratio <= 1.0, "K {k}: {ratio}");
            worst = worst.max(ratio);
        }
        println!("disk: measured offset / bound at most {worst:.3}");
        assert!(worst > 0.9, "bound looser than derived: {worst}");
    }

    #[test]
    fn radial_offset_meets_its_bounds() {
        // η = ρ − r over one side: its largest value and mean square
        // against the sliver of `Circle::segments` (with R₈ ≥ R).
        let mut worst: f64 = 0.0;
        let r = 0.7;
        let outer = r * equal_area_scale(MIN_ADAPTIVE_SEGMENTS);
        for &k in &[8u32, 12, 16, 64, 256] {
            let eps = PI / k as f64;
            let big_r = r * equal_area_scale(k);
            let m = 4000;
            let (mut largest, mut square) = (0.0f64, 0.0);
            for i in 0..m {
                let x = -eps + 2.0 * eps * (i as f64 + 0.5) / m as f64;
                let eta = big_r * eps.cos() / x.cos() - r;
                largest = largest.max(eta.abs());
                square += eta * eta / m as f64;
            }
            let a = outer * eps * eps;
            let r1 = largest / (a / 3.0 * (1.0 + eps));
            let r2 = square / (a * a / 45.0 * (1.0 + eps));
            assert!(r1 <= 1.0 && r2 <= 1.0, "K {k}: {r1}, {r2}");
            worst = worst.max(r1).max(r2);
        }
        println!("disk: radial offset / bound at most {worst:.3}");
        assert!(worst > 0.6, "bound looser than derived: {worst}");
    }

    #[test]
    fn second_offset_meets_its_bound() {
        // ‖Δ₂‖∞: the half range over one side of the running integral, in
        // arc length r φ, of Δ₁ (the area offset's running integral, whose
        // side total is zero) less its mean, against r² R₈ ε⁴ (1 + ε) / 48.
        let mut worst: f64 = 0.0;
        let r = 0.7;
        let outer = r * equal_area_scale(MIN_ADAPTIVE_SEGMENTS);
        for &k in &[8u32, 12, 16, 64, 256] {
            let eps = PI / k as f64;
            let big_r = r * equal_area_scale(k);
            let m = 20_000;
            let h = 2.0 * eps / m as f64;
            let offset = |i: usize| {
                let x = -eps + 2.0 * eps * i as f64 / m as f64;
                let rho = big_r * eps.cos() / x.cos();
                0.5 * (rho * rho - r * r)
            };
            let mut delta_1 = vec![0.0];
            for i in 0..m {
                let last = delta_1[i];
                delta_1.push(last + 0.5 * h * (offset(i) + offset(i + 1)));
            }
            let mean = delta_1.iter().sum::<f64>() / (m + 1) as f64;
            let (mut run, mut lo, mut hi) = (0.0f64, 0.0f64, 0.0f64);
            for i in 0..m {
                run += 0.5 * h * r * (delta_1[i] + delta_1[i + 1] - 2.0 * mean);
                lo = lo.min(run);
                hi = hi.max(run);
            }
            let bound = r * r * outer * eps.powi(4) * (1.0 + eps) / 48.0;
            let ratio = 0.5 * (hi - lo) / bound;
            assert!(ratio <= 1.0, "K {k}: {ratio}");
            worst = worst.max(ratio);
        }
        println!("disk: measured second offset / bound at most {worst:.3}");
        assert!(worst > 0.8, "bound looser than derived: {worst}");
    }

    #[test]
    fn polygon_has_the_disks_area() {
        for &k in &[3, 8, 100, 5000] {
            let r = 0.7;
            let big_r = r * equal_area_scale(k);
            let area = 0.5 * k as f64 * big_r * big_r * (TAU / k as f64).sin();
            assert!((area / (PI * r * r) - 1.0).abs() < 1e-13, "K {k}");
        }
    }
}
