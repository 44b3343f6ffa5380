//! Disk lights: a one-sided disk as the regular K-gon of equal area in its
//! plane (Tanaka–Takahashi 1991, §4.5: curved sources by polygonal
//! approximation).
//!
//! The K-gon's circumradius is `R = r sqrt((2π/K) / sin(2π/K))`, so its
//! area is πr²: the first-order error term, the integrand times the signed
//! area between polygon and circle, cancels (an inscribed polygon would lose
//! ~(2π/K)²/6 of the area). What is left is bounded by the annulus
//! `R cos(π/K) ≤ ρ ≤ R` that holds the difference (`Circle::segments`).

use std::f64::consts::{PI, TAU};

use glam::DVec3;

use super::bound::{distance_to_ball, segments_for_angle, strip_coefficient, Demand};
use super::resolution::{Resolution, MIN_ADAPTIVE_SEGMENTS};
use super::{check_positive, check_unit, check_vector, ring, Outline};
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

    /// The disk's polygon for `point`; `None` behind or on its plane.
    pub(crate) fn outline(&self, point: &ShadingPoint, demand: Demand) -> Option<Outline> {
        self.circle.outline(point, demand, self.resolution)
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
    /// normal; `None` when P is behind or on the plane.
    pub fn outline(
        &self,
        point: &ShadingPoint,
        demand: Demand,
        resolution: Resolution,
    ) -> Option<Outline> {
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
        let vertices = ring(0.0, step, k)
            .map(|(c, s)| self.center + big_r * (c * self.e1 + s * self.e2))
            .collect();
        Some(Outline::single(self.normal, vertices))
    }

    /// The least K whose annulus bound meets `tolerance`.
    ///
    /// The polygon and the circle differ only inside the annulus
    /// `R cos(π/K) ≤ s ≤ R`, and for K ≥ [`MIN_ADAPTIVE_SEGMENTS`] that
    /// lies within radii `[r cos(π/8), R₈]`, at distance ≥ `d = sqrt(h² +
    /// q²)` from P (height h, q the radial gap from P's foot to those
    /// radii). Swept by the circles of radius s, whose projections are
    /// convex curves no longer than `2πR₈/d`, it is at most
    /// `R₈ (1 − cos(π/K)) / d` wide in angle (a planar step δ subtends at
    /// most δ/d), so the error is at most that width times G
    /// (`bound::strip_coefficient`), the lobes' distances taken to the
    /// ball of radius R₈ around the centre.
    fn segments(&self, point: &ShadingPoint, h: f64, demand: Demand, tolerance: f64) -> u32 {
        let p = point.position();
        let r = self.radius;
        let outer = r * equal_area_scale(MIN_ADAPTIVE_SEGMENTS);
        let inner = r * (PI / MIN_ADAPTIVE_SEGMENTS as f64).cos();
        let radial = ((p - self.center) - h * self.normal).length();
        let q = (inner - radial).max(radial - outer).max(0.0);
        let d = h.hypot(q);
        let g = strip_coefficient(
            TAU * outer / d,
            distance_to_ball(point.normal(), p, self.center, outer),
            distance_to_ball(point.mirror(), p, self.center, outer),
            false,
            demand,
        );
        // g · R₈ (1 − cos x) / d ≤ tolerance, x = π/K.
        let q = tolerance * d / (g * outer);
        segments_for_angle(2.0 * (0.5 * q).sqrt().min(1.0).asin())
    }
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
    fn polygon_has_the_disks_area() {
        for &k in &[3, 8, 100, 5000] {
            let r = 0.7;
            let big_r = r * equal_area_scale(k);
            let area = 0.5 * k as f64 * big_r * big_r * (TAU / k as f64).sin();
            assert!((area / (PI * r * r) - 1.0).abs() < 1e-13, "K {k}");
        }
    }
}
