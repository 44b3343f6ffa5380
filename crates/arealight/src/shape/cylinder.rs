//! Cylinder (tube) lights: the two tangent lines from P are exact, only the
//! end curves are polygonised (Tanaka–Takahashi 1991, §4.5).
//!
//! With P at radial distance ρ > r from the axis, the lateral surface's
//! front half is bounded by the two generators tangent to the view,
//! at angle `±φ_t`, `cos φ_t = r/ρ`, from the direction towards P, and by
//! an arc of each end circle: the near arc (through φ = 0) where that end's
//! cap is not seen, the far arc (the rest of the circle) where the cap is
//! seen and emits too (the cap and the strip share the near arc). The solid
//! is convex, so this loop is the whole outline. Each arc becomes a polyline
//! with its end points on the tangent points and its interior vertices at
//! the radius that keeps the fan's area equal to the sector's. With ρ ≤ r
//! only a cap can be seen: it is an equal-area disk polygon (`disk.rs`).

use std::f64::consts::TAU;

use glam::DVec3;

use super::bound::{
    clipped_error, least_count, planar_variation, step_for_cubic, Demand, PlanarRing, Sliver,
    SAFETY,
};
use super::disk::Circle;
use super::resolution::{Resolution, MIN_ADAPTIVE_SEGMENTS};
use super::{check_positive, check_vector, ring, Curved};
use crate::error::{Error, Result};
use crate::frame::ShadingPoint;
use crate::geometry::safe_sqrt;

/// A cylinder emitting outward from its lateral surface and, with `caps`,
/// from its two end disks.
#[derive(Debug, Clone, PartialEq)]
pub struct CylinderLight {
    p0: DVec3,
    p1: DVec3,
    radius: f64,
    caps: bool,
    resolution: Resolution,
    /// Unit axis from p0 to p1.
    axis: DVec3,
    length: f64,
}

impl CylinderLight {
    /// Validates finite end centres `p0 ≠ p1`, a radius > 0 and the
    /// resolution (per full circle for [`Resolution::Segments`]).
    pub fn new(
        p0: DVec3,
        p1: DVec3,
        radius: f64,
        caps: bool,
        resolution: Resolution,
    ) -> Result<Self> {
        check_vector("p0", p0)?;
        check_vector("p1", p1)?;
        check_positive("radius", radius)?;
        resolution.validate()?;
        let length = (p1 - p0).length();
        // NaN fails the comparison too.
        if length.partial_cmp(&(1e-12 * radius)) != Some(std::cmp::Ordering::Greater) {
            return Err(Error::InvalidParameter {
                what: "p1",
                reason: format!(
                    "must differ from p0 (p0 {:?}, p1 {:?}): the axis has no length",
                    p0.to_array(),
                    p1.to_array()
                ),
            });
        }
        Ok(Self {
            p0,
            p1,
            radius,
            caps,
            resolution,
            axis: (p1 - p0) / length,
            length,
        })
    }

    /// Centre of the first end.
    pub fn p0(&self) -> DVec3 {
        self.p0
    }

    /// Centre of the second end.
    pub fn p1(&self) -> DVec3 {
        self.p1
    }

    /// The radius.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// True when the end disks emit too.
    pub fn caps(&self) -> bool {
        self.caps
    }

    /// How the end curves are polygonised.
    pub fn resolution(&self) -> Resolution {
        self.resolution
    }

    /// Only a cap can be seen (ρ ≤ r): the cap beyond which P lies, if
    /// the cylinder has caps.
    fn cap_outline(
        &self,
        point: &ShadingPoint,
        demand: Demand,
        z: f64,
        vertices: &mut Vec<DVec3>,
    ) -> Option<DVec3> {
        if !self.caps {
            return None;
        }
        let circle = if z > self.length {
            Circle::new(self.p1, self.axis, self.radius)
        } else if z < 0.0 {
            Circle::new(self.p0, -self.axis, self.radius)
        } else {
            return None;
        };
        circle.outline_into(point, demand, self.resolution, vertices)
    }

    /// The polyline count for one arc meeting `tolerance` (`bound.rs`).
    ///
    /// The fan of m segments (step Δ = span/m) has the sector's area, so
    /// the area offset `(ρ² − r²)/2` per unit azimuth integrates to zero
    /// over the arc, and its running integral vanishes at both ends (the
    /// tangent points); in between it drifts through the two end segments,
    /// whose chords start on the circle, and oscillates over each side:
    ///
    /// ```text
    ///   ‖Δ₁‖∞ ≤ r R Δ³ / 20
    /// ```
    ///
    /// (measured 1/20.3 for many segments, less for few:
    /// `arc_offset_meets_its_bound`), R the interior vertices' radius at
    /// the fewest segments (the largest). J = |h| / d³ over the arc, h the
    /// height of P over this end's plane, is unimodal; the traces' ranges
    /// are taken over the ball of radius R around the end's centre, two
    /// maxima each (the arc is part of a conic seen from P).
    pub(super) fn arc_segments(
        &self,
        point: &ShadingPoint,
        rim: &Rim,
        rho: f64,
        span: f64,
        demand: Demand,
        tolerance: f64,
    ) -> u32 {
        let r = self.radius;
        let least = arc_segments_fixed(MIN_ADAPTIVE_SEGMENTS, span);
        let big_r = fan_radius(r, span / least as f64, least);
        let gap = (rho - big_r).max(0.0);
        let ring = PlanarRing::new(
            point,
            demand,
            rim.center,
            big_r,
            rim.height.abs(),
            gap,
            rho + big_r,
        );
        let traces = ring.traces();
        if !demand.whole {
            return clipped_arc_segments(ring.clipped_peak(), big_r, span, least, tolerance);
        }
        let cubic = r * big_r / ARC_OFFSET_DIVISOR;
        let planar = ring.planar;
        let (j_min, j_max) = (planar.j_min, planar.j_max);
        let bound = |m: u32| {
            let step = span / m as f64;
            let a = big_r * step * step;
            let sliver = Sliver {
                offset: a / 6.0,
                mean_square: a * a / ARC_MEAN_SQUARE_DIVISOR,
                length: span * big_r,
                curvature: 1.0 / r,
            };
            traces.clone().fold(0.0f64, |worst, t| {
                worst.max(planar.error(t, cubic * step.powi(3), None, &sliver))
            })
        };
        let limit = tolerance / SAFETY;
        let start = || {
            let variation = traces
                .clone()
                .fold(0.0f64, |v, t| v.max(planar_variation(*t, j_min, j_max)));
            span / step_for_cubic(limit / (cubic * variation))
        };
        least_count(least, limit, start, bound)
    }

    /// The loop projected from P onto the plane that separates P from the
    /// cylinder best: the tangent plane of the generator nearest P, or a
    /// cap's plane, whichever P is farthest in front of. Every point of
    /// the loop lies in the plane's back half-space, at least that far
    /// along its normal from P, so the central projection moves it towards P
    /// and keeps it finite.
    fn project(&self, p: DVec3, z: f64, rho: f64, e1: DVec3, vertices: &mut [DVec3]) -> DVec3 {
        let candidates = [
            (e1, rho - self.radius),
            (self.axis, z - self.length),
            (-self.axis, -z),
        ];
        let (m, _) =
            candidates
                .into_iter()
                .fold(candidates[0], |best, c| if c.1 > best.1 { c } else { best });
        // Interior arc vertices lie slightly outside the cylinder: use the
        // nearest vertex's depth.
        let depth = vertices
            .iter()
            .map(|&x| (p - x).dot(m))
            .fold(f64::INFINITY, f64::min);
        if depth > 0.0 {
            for x in vertices.iter_mut() {
                *x = p + (*x - p) * (depth / (p - *x).dot(m));
            }
        } else {
            // P within the arcs' outward bulge (≲ rΔ²/12 of the surface):
            // no plane through the loop's vertices separates them from P.
            // Fall back to the true circle's points, radially pulled in.
            let depth = (rho - self.radius).max(f64::MIN_POSITIVE);
            for x in vertices.iter_mut() {
                let along = self.p0 + (*x - self.p0).dot(self.axis) * self.axis;
                let radial = *x - along;
                let on = along + radial * (self.radius / radial.length());
                *x = p + (on - p) * (depth / (p - on).dot(m).max(depth));
            }
        }
        m
    }
}

impl Curved for CylinderLight {
    /// The outline seen from `point`; `None` inside, or with only an
    /// unseen or absent cap in view.
    fn outline_into(
        &self,
        point: &ShadingPoint,
        demand: Demand,
        vertices: &mut Vec<DVec3>,
    ) -> Option<DVec3> {
        let p = point.position();
        let z = (p - self.p0).dot(self.axis);
        let radial = (p - self.p0) - z * self.axis;
        let rho = radial.length();
        let r = self.radius;
        if rho <= r {
            return self.cap_outline(point, demand, z, vertices);
        }
        let e1 = radial / rho;
        let e2 = self.axis.cross(e1);
        let (cos_t, sin_t) = (r / rho, safe_sqrt((rho - r) * (rho + r)) / rho);
        let phi_t = sin_t.atan2(cos_t);
        let far1 = self.caps && z > self.length;
        let far0 = self.caps && z < 0.0;
        let rims = [
            Rim {
                center: self.p1,
                height: z - self.length,
                far: far1,
            },
            Rim {
                center: self.p0,
                height: z,
                far: far0,
            },
        ];
        // Right line up, top arc from +φ_t leftwards, left line down,
        // bottom arc from −φ_t rightwards: counter-clockwise seen from P.
        vertices.clear();
        for (index, rim) in rims.iter().enumerate() {
            let near_span = 2.0 * phi_t;
            let span = if rim.far { TAU - near_span } else { near_span };
            // Top (index 0) runs from +φ_t, bottom from −φ_t; near arcs
            // pass through φ = 0, far arcs through π.
            let (start, direction) = match (index, rim.far) {
                (0, false) => (phi_t, -1.0),
                (0, true) => (phi_t, 1.0),
                (_, false) => (-phi_t, 1.0),
                (_, true) => (-phi_t, -1.0),
            };
            let m = match self.resolution {
                Resolution::Segments(k) => arc_segments_fixed(k, span),
                Resolution::Tolerance(t) => self.arc_segments(
                    point,
                    rim,
                    rho,
                    span,
                    demand,
                    arc_tolerance(t, demand, &rims),
                ),
            };
            let big_r = fan_radius(r, span / m as f64, m);
            let step = direction * span / m as f64;
            for (i, (c, s)) in ring(start, step, m + 1).enumerate() {
                // The end points are the tangent points, on the circle.
                let radius = if i == 0 || i == m as usize { r } else { big_r };
                vertices.push(rim.center + radius * (c * e1 + s * e2));
            }
        }
        Some(self.project(p, z, rho, e1, vertices))
    }
}

/// The polyline count for one arc meeting `tolerance` when occluders may
/// clip the pieces it bounds (`bound.rs`, "Clipped polygons"): the strip
/// bound `max (f J) · R · span · √⟨η²⟩` with `⟨η²⟩ ≤ (R Δ²)² /`
/// [`ARC_MEAN_SQUARE_DIVISOR`] (`arc_offset_meets_its_bound`), R the
/// interior vertices' radius at the fewest segments `least` (the largest)
/// and `peak` the largest f J over the ball of radius R. No cancellation
/// is used: the running integral's vanishing at the arc's ends and the
/// near arc's absence from the whole outline (strip and cap share it)
/// both fail once occluders clip the pieces.
fn clipped_arc_segments(peak: f64, big_r: f64, span: f64, least: u32, tolerance: f64) -> u32 {
    let per_step = |step: f64| {
        let a = big_r * step * step;
        clipped_error(peak, big_r, span, a * a / ARC_MEAN_SQUARE_DIVISOR)
    };
    let limit = tolerance / SAFETY;
    // The bound is per_step(1) Δ²: solved for m = span / Δ.
    let start = || span * (per_step(1.0) / limit).sqrt();
    least_count(least, limit, start, |m| per_step(span / m as f64))
}

/// `r R Δ³ / ARC_OFFSET_DIVISOR` bounds the running integral of a fan
/// polyline's area offset (`CylinderLight::arc_segments`); measured
/// ‖Δ₁‖∞ / (r R Δ³) tends to 1/20.3 from below as m grows.
const ARC_OFFSET_DIVISOR: f64 = 20.0;

/// `(R Δ²)² / ARC_MEAN_SQUARE_DIVISOR` bounds the mean square radial
/// offset ⟨(ρ − r)²⟩ of a fan polyline over its arc, and `R Δ² / 6` its
/// largest: measured 1/274 and 0.165 at the fewest segments (m = 2), 1/708
/// and 0.087 for many (`arc_offset_meets_its_bound`).
const ARC_MEAN_SQUARE_DIVISOR: f64 = 250.0;

/// One end circle as the loop passes it.
pub(super) struct Rim {
    pub center: DVec3,
    /// Axial distance of P beyond this end's plane (signed).
    pub height: f64,
    /// True when the far arc is on the outline (this end's cap is seen).
    pub far: bool,
}

/// Each arc's share of the tolerance `t`, its error bounded on its own:
/// half for the whole outline's two arcs; for pieces occluders may clip,
/// a share for each of the two near arcs (borders between the strip and
/// the caps there, not interior as in the whole outline) and for each seen
/// cap's far arc, so the outline the shadow volume is built on has the
/// pieces' very polylines.
pub(super) fn arc_tolerance(t: f64, demand: Demand, rims: &[Rim]) -> f64 {
    if demand.whole {
        0.5 * t
    } else {
        t / (2 + rims.iter().filter(|rim| rim.far).count()) as f64
    }
}

/// The fixed segment count for an arc: `k` per full circle, at least 2.
pub(super) fn arc_segments_fixed(k: u32, span: f64) -> u32 {
    ((k as f64 * span / TAU).ceil() as u32).max(2)
}

/// The radius R of the interior vertices of an m-segment polyline over an
/// arc (step Δ) whose end points lie on the circle of radius r, such that
/// the fan from the centre has the sector's area: two end triangles
/// `r R sin Δ / 2` and m − 2 interior ones `R² sin Δ / 2` sum to `r² m Δ / 2`.
pub(super) fn fan_radius(r: f64, step: f64, m: u32) -> f64 {
    let s = step.sin();
    if m <= 2 {
        return r * step / s;
    }
    let a = (m - 2) as f64 * s;
    let b = 2.0 * r * s;
    let c = -(m as f64) * r * r * step;
    // The positive root of a R² + b R + c = 0, without cancellation.
    2.0 * -c / (b + (b * b - 4.0 * a * c).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arc_offset_meets_its_bound() {
        // The running integral of (ρ² − r²)/2 per unit azimuth along the
        // polyline, side by side by the trapezoidal rule, ρ(φ) where the
        // ray at azimuth φ meets the side's chord.
        let r = 0.3;
        let (mut worst, mut radial): (f64, f64) = (0.0, 0.0);
        for &m in &[2u32, 3, 4, 8, 32, 200] {
            for &span in &[0.5, 2.0, 5.0] {
                let step = span / m as f64;
                let big_r = fan_radius(r, step, m);
                let radius = |i: u32| if i == 0 || i == m { r } else { big_r };
                let samples = 400;
                let (mut run, mut largest) = (0.0f64, 0.0f64);
                let (mut eta_max, mut square) = (0.0f64, 0.0f64);
                for i in 0..m {
                    let a = DVec3::new(radius(i), 0.0, 0.0);
                    let b = DVec3::new(radius(i + 1) * step.cos(), radius(i + 1) * step.sin(), 0.0);
                    let d = b - a;
                    let offset = |j: u32| {
                        let phi = step * j as f64 / samples as f64;
                        let (s, c) = phi.sin_cos();
                        let t = (a.x * d.y - a.y * d.x) / (c * d.y - s * d.x);
                        0.5 * (t * t - r * r)
                    };
                    for j in 0..samples {
                        run += 0.5 * step / samples as f64 * (offset(j) + offset(j + 1));
                        largest = largest.max(run.abs());
                        // Radial offset at the middle of the sample.
                        let phi = step * (j as f64 + 0.5) / samples as f64;
                        let (s, c) = phi.sin_cos();
                        let eta = (a.x * d.y - a.y * d.x) / (c * d.y - s * d.x) - r;
                        eta_max = eta_max.max(eta.abs());
                        square += eta * eta / (m * samples) as f64;
                    }
                }
                let bound = r * big_r * step.powi(3) / ARC_OFFSET_DIVISOR;
                assert!(
                    run.abs() < 1e-2 * bound,
                    "m {m}, span {span}: total {run:e}"
                );
                let ratio = largest / bound;
                assert!(ratio <= 1.0, "m {m}, span {span}: {ratio}");
                worst = worst.max(ratio);
                let a = big_r * step * step;
                let r1 = eta_max / (a / 6.0);
                let r2 = square / (a * a / ARC_MEAN_SQUARE_DIVISOR);
                assert!(
                    r1 <= 1.0 && r2 <= 1.0,
                    "m {m}, span {span}: η {r1}, ⟨η²⟩ {r2}"
                );
                radial = radial.max(r1).max(r2);
            }
        }
        println!("arcs: measured offset / bound at most {worst:.3}, radial {radial:.3}");
        assert!(radial > 0.9, "radial bounds looser than measured: {radial}");
        assert!(worst > 0.95, "bound looser than derived: {worst}");
    }

    #[test]
    fn fan_has_the_sectors_area() {
        for &(m, span) in &[(2u32, 1.0f64), (3, 2.0), (40, 5.0), (1000, 0.1)] {
            let r = 0.3;
            let step = span / m as f64;
            let big_r = fan_radius(r, step, m);
            let fan = if m == 2 {
                r * big_r * step.sin()
            } else {
                (r * big_r * 2.0 + big_r * big_r * (m - 2) as f64) * step.sin() / 2.0
            };
            assert!((fan / (0.5 * r * r * span) - 1.0).abs() < 1e-13, "m {m}");
        }
    }
}
