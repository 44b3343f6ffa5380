//! Spherical lights: the silhouette cap seen from P as a regular K-gon
//! whose first axial moment equals the cap's (Tanaka–Takahashi 1991, §4.5:
//! curved sources by polyhedral approximation).
//!
//! From P at distance d from the centre, a sphere of radius r fills the
//! spherical cap of half-angle γ, `sin γ = r/d`, around the axis a towards
//! the centre. The cap is replaced by the regular spherical K-gon around a
//! whose vertices lie at polar angle β, chosen so that the polygon's first
//! axial moment `∫ a·u dω` equals the cap's, `π sin²γ`. By the K-fold
//! symmetry (K ≥ 3) `∫ u dω` of the polygon is parallel to a, so for every
//! normal N with the polygon wholly above the horizon
//! `D = (1/π) N·∫u dω = (N·a) sin²γ` exactly — the form factor of a sphere,
//! `(r/d)² cos θ`. An inscribed polygon (β = γ) would instead lose
//! ~(2π/K)²/6 of it. S and the clipped D keep an error of third order in
//! π/K, bounded in `bound.rs` and `Cap::segments`.

use std::f64::consts::{PI, TAU};

use glam::DVec3;

use super::bound::{
    clipped_error, diffuse_trace, least_count, power_plus, specular_trace, step_for_cubic,
    AngleRange, Demand, Sliver, Trace, SAFETY,
};
use super::resolution::{Resolution, MIN_ADAPTIVE_SEGMENTS};
use super::{check_positive, check_vector, ring, Curved};
use crate::error::Result;
use crate::frame::ShadingPoint;
use crate::geometry::{angle_between, safe_sqrt};

/// A point closer to the sphere than this fraction of its radius sees the
/// cap as if from this distance: the cap's half-angle approaches π/2 and
/// its polygon's vertices run off to infinity on any plane. The cap is
/// then at most `sqrt(2·1e-9) ≈ 4.5e-5` rad narrower than the true one.
pub const SPHERE_NEAR_SURFACE: f64 = 1e-9;

/// A sphere emitting outward with uniform radiance.
#[derive(Debug, Clone, PartialEq)]
pub struct SphereLight {
    center: DVec3,
    radius: f64,
    resolution: Resolution,
}

impl SphereLight {
    /// Validates a finite centre, a finite radius > 0 and the resolution.
    pub fn new(center: DVec3, radius: f64, resolution: Resolution) -> Result<Self> {
        check_vector("center", center)?;
        check_positive("radius", radius)?;
        resolution.validate()?;
        Ok(Self {
            center,
            radius,
            resolution,
        })
    }

    /// The centre.
    pub fn center(&self) -> DVec3 {
        self.center
    }

    /// The radius.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// How the silhouette is polygonised.
    pub fn resolution(&self) -> Resolution {
        self.resolution
    }
}

impl Curved for SphereLight {
    /// The cap seen from `point`: `None` when P is inside or on the sphere,
    /// or the cap lies wholly below P's horizon.
    fn outline_into(
        &self,
        point: &ShadingPoint,
        demand: Demand,
        vertices: &mut Vec<DVec3>,
    ) -> Option<DVec3> {
        let cap = Cap::seen_from(self.center, self.radius, point.position())?;
        let normal = point.normal();
        // Wholly below the horizon: N·a ≤ −sin γ.
        if normal.dot(cap.axis) <= -cap.sin {
            return None;
        }
        let k = match self.resolution {
            Resolution::Segments(k) => k,
            Resolution::Tolerance(t) => cap.segments(point, demand, t),
        };
        Some(cap.polygon(k, vertices))
    }
}

/// The cap of directions towards the sphere from P.
#[derive(Debug, Clone, Copy)]
struct Cap {
    /// P.
    origin: DVec3,
    /// Distance d from P to the centre.
    distance: f64,
    /// Unit axis a from P to the centre.
    axis: DVec3,
    /// sin γ = r/d.
    sin: f64,
    /// cos γ.
    cos: f64,
}

impl Cap {
    fn seen_from(center: DVec3, radius: f64, origin: DVec3) -> Option<Self> {
        let v = center - origin;
        let distance = v.length();
        if distance <= radius {
            return None;
        }
        // Near the surface, look from SPHERE_NEAR_SURFACE·r away.
        let seen = distance.max(radius * (1.0 + SPHERE_NEAR_SURFACE));
        let sin = radius / seen;
        let cos = safe_sqrt((seen - radius) * (seen + radius)) / seen;
        Some(Self {
            origin,
            distance,
            axis: v / distance,
            sin,
            cos,
        })
    }

    /// The half-angle γ.
    fn angle(&self) -> f64 {
        self.sin.atan2(self.cos)
    }

    /// The least K meeting `tolerance` at `point` (`bound.rs`).
    ///
    /// On the cap's circle C (arc length `s = sin γ · φ`) the matched
    /// K-gon's side at azimuth x ∈ [−ε, ε] from its middle, ε = π/K, lies
    /// at polar angle ψ with `tan ψ = tan α / cos x`, α the inradius; its
    /// offset from C in solid angle per unit length,
    /// `δ = (cos γ − cos ψ) / sin γ ≈ sin α cos α (x² − ε²/3) / 2`, has zero
    /// mean over the side to leading order (the moment is matched), and
    /// its running integral peaks at `x = ε/√3`:
    ///
    /// ```text
    ///   ‖Δ₁‖∞ ≤ sin²γ cos α₀ ε³ (1 + ε/2) / (9√3)
    /// ```
    ///
    /// with α₀ ≤ α the inradius at K = [`MIN_ADAPTIVE_SEGMENTS`]. The
    /// factor 1 + ε/2 covers the departure from the parabola (measured
    /// ≤ 3% at K = 8, O(ε²)) and the solid angle X the moment matching
    /// leaves in excess (an offset of δ's mean, O(ε⁴)), which adds at most
    /// X·TV/4: f less its multiple of a·u (constant on C, integrated
    /// exactly) oscillates by at most TV/2. Measured, X/4 ≤ 0.11 ‖Δ₁‖∞ at
    /// K = 8, falling as 1/K; `offset_meets_its_bound` re-measures both.
    ///
    /// The excess X itself, `π sin⁴γ cos α₀ ε⁴ (1 + ε) / 45` to leading
    /// order (zero moment: `∫ (sin²ψ − sin²γ) dφ = 0` leaves
    /// `X = ∫ η² sin²γ / (2 cos γ) dφ`, with `⟨η²⟩ = sin²γ cos²γ ε⁴/45`),
    /// also enters times the integrand's peak (a constant integrand sees
    /// it whole), and the band and horizon terms of `Sliver` are added.
    ///
    /// The traces' ranges are taken over the strip between the K = 8
    /// polygon's in- and circumradius, where every K ≥ 8 polygon lies; e·u
    /// has one maximum along a circle. D is exact when the strip lies
    /// wholly above the horizon; otherwise its error is also that of
    /// `max(0, −N·u)` (the two differ by N·u, integrated exactly), so the
    /// smaller trace counts. S at n = 1 inside both hemispheres is exact.
    /// All of this holds for the whole polygon only: when occluders may clip
    /// it, [`Self::clipped_segments`].
    fn segments(&self, point: &ShadingPoint, demand: Demand, tolerance: f64) -> u32 {
        let c = (PI / MIN_ADAPTIVE_SEGMENTS as f64).cos();
        let tan = self.sin / self.cos;
        let (outer, inner) = ((tan / c).atan(), (tan * c).atan());
        let theta_n = angle_between(point.normal(), self.axis);
        let theta_e = angle_between(point.mirror(), self.axis);
        let normal = AngleRange::of_annulus(theta_n, inner, outer);
        let mirror = AngleRange::of_annulus(theta_e, inner, outer);
        if !demand.whole {
            return self.clipped_segments(normal, mirror, inner, outer, demand, tolerance);
        }
        let above = normal.cos_far >= 0.0;
        // D: the lit part's trace max(0, N·u) or the unlit part's
        // max(0, −N·u), whichever is smaller; either bends by at most
        // 6 sin θ_N / π along the circle (curvature and the two kinks).
        let diffuse = (!above).then(|| {
            let lit = diffuse_trace(normal, 1.0);
            let unlit = diffuse_trace(normal.flipped(), 1.0);
            let trace = if lit.peak <= unlit.peak { lit } else { unlit };
            Trace {
                bend: 6.0 * theta_n.sin() / PI,
                ..trace
            }
        });
        let n = demand.exponent;
        let linear = n == 1.0 && above && mirror.cos_far >= 0.0;
        let specular = (demand.specular && !linear).then(|| {
            let trace = specular_trace(normal, mirror, n, 1.0);
            Trace {
                bend: specular_bend(normal, mirror, theta_e, n),
                ..trace
            }
        });
        let traces = [diffuse, specular];
        let traces = traces.iter().flatten();
        let (sin, cos_a0) = (self.sin, inner.cos());
        let cubic = sin * sin * cos_a0 / (9.0 * 3f64.sqrt());
        let smooth = sin.powi(3) * cos_a0 / 48.0;
        let quartic = PI * sin.powi(4) * cos_a0 / 45.0;
        let bound = |k: u32| {
            let e = PI / k as f64;
            let a = sin * cos_a0 * e * e;
            let sliver = Sliver {
                offset: a / 3.0 * (1.0 + e),
                mean_square: a * a / 45.0 * (1.0 + e),
                length: TAU * sin,
                curvature: self.cos / sin,
            };
            let (delta_1, delta_2) = (
                cubic * e.powi(3) * (1.0 + 0.5 * e),
                smooth * e.powi(4) * (1.0 + e),
            );
            traces.clone().fold(0.0f64, |worst, t| {
                let lobe = (delta_1 * 2.0 * t.maxima * t.rise).min(delta_2 * t.bend);
                let first = lobe + delta_1 * t.jumps;
                let excess = quartic * e.powi(4) * (1.0 + e) * t.peak;
                let second = sliver.second_order(t.slope, t.rise, t.jumps);
                worst.max(first + excess + second)
            })
        };
        let limit = tolerance / SAFETY;
        // A lower estimate: the least K of either route's own term.
        let start = || {
            traces.clone().fold(0.0f64, |k, t| {
                let cubic_route = PI / step_for_cubic(limit / (cubic * t.variation()));
                let quartic_route = PI * (smooth * t.bend / limit).powf(0.25);
                k.max(cubic_route.min(quartic_route))
            })
        };
        least_count(MIN_ADAPTIVE_SEGMENTS, limit, start, bound)
    }

    /// The least K meeting `tolerance` when occluders may clip the polygon
    /// (`bound.rs`, "Clipped polygons"): the strip bound
    /// `max f · sin β₀ · 2π √⟨η²⟩`, with `⟨η²⟩ ≤ (sin γ cos α₀ ε²)² (1 + ε) / 45`
    /// (`radial_offset_meets_its_bounds`) and f's largest value over the
    /// strip between the K = 8 polygon's in- and circumradius `[α₀, β₀]`
    /// (`normal`, `mirror`: its angle ranges; `inner` = α₀, `outer` = β₀).
    /// No exact case.
    fn clipped_segments(
        &self,
        normal: AngleRange,
        mirror: AngleRange,
        inner: f64,
        outer: f64,
        demand: Demand,
        tolerance: f64,
    ) -> u32 {
        let diffuse = diffuse_trace(normal, 1.0).peak;
        let specular = if demand.specular {
            specular_trace(normal, mirror, demand.exponent, 1.0).peak
        } else {
            0.0
        };
        let peak = diffuse.max(specular);
        let (reach, sin_cos) = (outer.sin(), self.sin * inner.cos());
        let bound = |k: u32| {
            let e = PI / k as f64;
            let a = sin_cos * e * e;
            clipped_error(peak, reach, TAU, a * a / 45.0 * (1.0 + e))
        };
        let limit = tolerance / SAFETY;
        // The bound at ε without its factor √(1 + ε), solved for K = π/ε.
        let start =
            || PI * (clipped_error(peak, reach, TAU, sin_cos * sin_cos / 45.0) / limit).sqrt();
        least_count(MIN_ADAPTIVE_SEGMENTS, limit, start, bound)
    }

    /// The moment-matched K-gon, on the plane through the centre
    /// perpendicular to the axis, counter-clockwise seen from P, into
    /// `vertices`; returns its front normal −a.
    fn polygon(&self, k: u32, vertices: &mut Vec<DVec3>) -> DVec3 {
        let beta = matched_circumradius(self.angle(), k);
        let (e1, e2) = self.axis.any_orthonormal_pair();
        // Counter-clockwise about the front normal −a: e1 × e2 = −a.
        let (e1, e2) = if e1.cross(e2).dot(self.axis) > 0.0 {
            (e2, e1)
        } else {
            (e1, e2)
        };
        let center = self.origin + self.distance * self.axis;
        let rho = self.distance * beta.tan();
        let step = TAU / k as f64;
        vertices.clear();
        vertices.extend(ring(0.0, step, k).map(|(c, s)| center + rho * (c * e1 + s * e2)));
        -self.axis
    }
}

/// A bound on the total variation, along the cap's circle (arc length on
/// the unit sphere), of the derivative of S's smooth part
/// `c h(w)`, `h = w₊ⁿ`, `w = E_r·u = a + b cos φ`, c = (n+1)/2π: with
/// `|w′| ≤ sin θ_E` and `∫|w″| ds = 4 sin θ_E`, w monotone on each half,
/// `∫|(c h)″| ≤ c sin θ_E (2 (h′(w_hi) − h′(w_lo)) + 4 h′(w_hi))`, and the
/// lit arc's two ends add `2 c sin θ_E h′(w_hi)`: at most
/// `8 c n sin θ_E w_hi^{n−1}`. Infinite for 0 < n < 1 (h′ unbounded at
/// E_r's plane) and for n = 0 when E_r's plane crosses the strip (a step).
fn specular_bend(normal: AngleRange, mirror: AngleRange, theta_e: f64, n: f64) -> f64 {
    if normal.cos_near <= 0.0 || mirror.cos_near <= 0.0 {
        return 0.0;
    }
    if n < 1.0 {
        return if n == 0.0 && mirror.cos_far > 0.0 {
            0.0
        } else {
            f64::INFINITY
        };
    }
    let w_hi = mirror.cos_near;
    (n + 1.0) / TAU * 8.0 * n * theta_e.sin() * power_plus(w_hi, n - 1.0)
}

/// First axial moment `∫ a·u dω` of the regular spherical K-gon with
/// circumradius β around a: K edges, each subtending
/// `Θ = 2 asin(sin β sin(π/K))` with inward great-circle normal at angle
/// `π/2 − α` from a (α the inradius, `tan α = tan β cos(π/K)`); by
/// Lambert's formula (Tanaka–Takahashi 1991, eq. 12) the moment is
/// `(1/2) Σ Θ (a·ν) = (K/2) Θ sin α`.
fn axial_moment(beta: f64, k: u32) -> f64 {
    let x = PI / k as f64;
    let (sb, cb) = beta.sin_cos();
    let c = x.cos();
    let theta = 2.0 * (sb * x.sin()).min(1.0).asin();
    let sin_alpha = sb * c / (cb * cb + sb * sb * c * c).sqrt();
    0.5 * k as f64 * theta * sin_alpha
}

/// The circumradius β of the K-gon whose first axial moment equals the
/// cap's, `π sin²γ`: Newton steps (with [`axial_moment_and_slope`]) from the
/// planar limit, the equal-area K-gon `tan β = tan γ sqrt(x / sin x)`,
/// x = 2π/K, which is within O((γ π/K)²) relative; quadratic convergence
/// takes 1–3 evaluations (`matched_polygon_has_the_caps_moment` counts
/// them). Should a step leave the bracket `[γ, β₀]` (β₀ circumscribed:
/// the moment grows with β, the inscribed polygon has less, the
/// circumscribed one more) or the steps stall, the Illinois variant of
/// false position on the bracket finishes.
pub(crate) fn matched_circumradius(gamma: f64, k: u32) -> f64 {
    matched_circumradius_counted(gamma, k).0
}

/// [`matched_circumradius`] and the number of moment evaluations it took.
fn matched_circumradius_counted(gamma: f64, k: u32) -> (f64, u32) {
    let target = PI * gamma.sin().powi(2);
    let (lo, hi) = (gamma, (gamma.tan() / (PI / k as f64).cos()).atan());
    let x = TAU / k as f64;
    let mut beta = (gamma.tan() * (x / x.sin()).sqrt()).atan().clamp(lo, hi);
    for evaluations in 1..=NEWTON_STEPS {
        let (moment, slope) = axial_moment_and_slope(beta, k);
        let step = (moment - target) / slope;
        let next = beta - step;
        if !(lo..=hi).contains(&next) || !step.is_finite() {
            break;
        }
        // Quadratic convergence: after a step this small the next one is
        // below rounding.
        if step.abs() <= NEWTON_DONE * beta {
            return (next, evaluations);
        }
        beta = next;
    }
    let f = |beta: f64| axial_moment(beta, k) - target;
    let (beta, more) = illinois(&f, lo, hi);
    (beta, NEWTON_STEPS + more)
}

/// Newton steps before [`matched_circumradius`] falls back to bracketing.
const NEWTON_STEPS: u32 = 8;

/// A relative Newton step below this ends the iteration: the error left
/// is ~its square (times M''/2M', O(1/β)), ~1e-14 relative, far below any
/// shape tolerance; the moment test checks 1e-12.
const NEWTON_DONE: f64 = 1e-7;

/// [`axial_moment`] `M = (K/2) Θ sin α` and its slope `dM/dβ`, sharing
/// the trigonometry: `Θ = 2 asin(sin β sin x)`,
/// `sin α = t c / sqrt(1 + t² c²)` with t = tan β, c = cos x, x = π/K.
fn axial_moment_and_slope(beta: f64, k: u32) -> (f64, f64) {
    let x = PI / k as f64;
    let (sb, cb) = beta.sin_cos();
    let (sx, c) = x.sin_cos();
    let s = (sb * sx).min(1.0);
    let theta = 2.0 * s.asin();
    let d_theta = 2.0 * cb * sx / safe_sqrt(1.0 - s * s);
    let q = cb * cb + sb * sb * c * c;
    let root = q.sqrt();
    let sin_alpha = sb * c / root;
    // d/dβ of t c / sqrt(1 + t² c²) = c sec²β / (1 + t² c²)^{3/2}
    // = c cb / q^{3/2}.
    let d_sin_alpha = c * cb / (q * root);
    let half_k = 0.5 * k as f64;
    (
        half_k * theta * sin_alpha,
        half_k * (d_theta * sin_alpha + theta * d_sin_alpha),
    )
}

/// The root of the increasing `f` on `[lo, hi]` by the Illinois variant
/// of false position, and the number of evaluations.
fn illinois(f: &dyn Fn(f64) -> f64, lo: f64, hi: f64) -> (f64, u32) {
    let (mut lo, mut hi) = (lo, hi);
    let (mut f_lo, mut f_hi) = (f(lo), f(hi));
    if f_lo >= 0.0 {
        return (lo, 2);
    }
    if f_hi <= 0.0 {
        return (hi, 2);
    }
    let mut side = 0;
    for evaluations in 3..103 {
        let mid = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
        let f_mid = f(mid);
        if f_mid == 0.0 || hi - lo <= 4.0 * f64::EPSILON * hi {
            return (mid, evaluations);
        }
        if (f_mid < 0.0) == (f_lo < 0.0) {
            lo = mid;
            f_lo = f_mid;
            if side == -1 {
                f_hi *= 0.5;
            }
            side = -1;
        } else {
            hi = mid;
            f_hi = f_mid;
            if side == 1 {
                f_lo *= 0.5;
            }
            side = 1;
        }
    }
    (0.5 * (lo + hi), 103)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matched_polygon_has_the_caps_moment() {
        let mut most = 0;
        for &gamma in &[1e-4, 0.01, 0.3, 1.0, 1.5, 1.57] {
            for &k in &[3, 8, 9, 13, 64, 1000] {
                let (beta, evaluations) = matched_circumradius_counted(gamma, k);
                most = most.max(evaluations);
                let inradius = (beta.tan() * (PI / k as f64).cos()).atan();
                assert!(inradius < gamma && gamma < beta, "γ {gamma}, K {k}");
                let relative = axial_moment(beta, k) / (PI * gamma.sin().powi(2)) - 1.0;
                assert!(relative.abs() < 1e-12, "γ {gamma}, K {k}: {relative:e}");
            }
        }
        println!("matched circumradius: at most {most} moment evaluations");
        assert!(most <= 8, "the secant steps stall: {most} evaluations");
    }

    /// `‖Δ₁‖∞` and the excess solid angle X of the matched K-gon, measured
    /// by the trapezoidal
    /// rule over one side (the offset in solid angle per unit azimuth,
    /// `cos γ − cos ψ`), against the bound of `Cap::segments`.
    fn measured_offset(gamma: f64, k: u32) -> (f64, f64) {
        let eps = PI / k as f64;
        let beta = matched_circumradius(gamma, k);
        let tan_alpha = beta.tan() * eps.cos();
        let m = 20_000;
        let offset = |i: usize| {
            let x = -eps + 2.0 * eps * i as f64 / m as f64;
            gamma.cos() - (tan_alpha / x.cos()).atan().cos()
        };
        let h = 2.0 * eps / m as f64;
        let mut running = vec![0.0];
        for i in 0..m {
            let last = running[running.len() - 1];
            running.push(last + 0.5 * h * (offset(i) + offset(i + 1)));
        }
        let side = running[m];
        // Less the mean drift, the running integral is periodic; its
        // half range is what the bound needs.
        let drift = |i: usize| running[i] - side * i as f64 / m as f64;
        let (lo, hi) = (0..=m)
            .map(drift)
            .fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)));
        (0.5 * (hi - lo), k as f64 * side)
    }

    /// `‖Δ₂‖∞` of the matched K-gon: the half range over one side of the
    /// running integral, in arc length `sin γ · φ`, of Δ₁ less its mean.
    fn measured_second_offset(gamma: f64, k: u32) -> f64 {
        let eps = PI / k as f64;
        let beta = matched_circumradius(gamma, k);
        let tan_alpha = beta.tan() * eps.cos();
        let m = 20_000;
        let h = 2.0 * eps / m as f64;
        let offset = |i: usize| {
            let x = -eps + 2.0 * eps * i as f64 / m as f64;
            gamma.cos() - (tan_alpha / x.cos()).atan().cos()
        };
        let mut delta_1 = vec![0.0];
        for i in 0..m {
            let last = delta_1[i];
            delta_1.push(last + 0.5 * h * (offset(i) + offset(i + 1)));
        }
        let side = delta_1[m];
        let drift: Vec<f64> = (0..=m)
            .map(|i| delta_1[i] - side * i as f64 / m as f64)
            .collect();
        let mean = drift.iter().sum::<f64>() / (m + 1) as f64;
        let (mut run, mut lo, mut hi) = (0.0f64, 0.0f64, 0.0f64);
        for i in 0..m {
            run += 0.5 * h * gamma.sin() * (drift[i] + drift[i + 1] - 2.0 * mean);
            lo = lo.min(run);
            hi = hi.max(run);
        }
        0.5 * (hi - lo)
    }

    #[test]
    fn specular_bend_bounds_the_lobes_bending_along_circles() {
        // Along random circles of directions: the total variation of the
        // derivative (in arc length) of c·max(0, E_r·u)ⁿ plus twice its
        // largest slope (the lit arc's ends), sampled finely, against
        // `specular_bend`.
        let mut worst: f64 = 0.0;
        let mut uniform = crate::shape::test_support::uniform(0x9e37_79b9_7f4a_7c15);
        for case in 0..300 {
            let axis = DVec3::new(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5).normalize();
            let mirror = DVec3::new(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5).normalize();
            let gamma = 0.02 + 1.4 * uniform();
            let n = [1.0, 2.0, 5.0, 40.0, 700.0][case % 5];
            let (e1, e2) = axis.any_orthonormal_pair();
            let m = 40_000;
            let ds = TAU * gamma.sin() / m as f64;
            let g = |i: usize| {
                let phi = TAU * i as f64 / m as f64;
                let u = gamma.cos() * axis + gamma.sin() * (phi.cos() * e1 + phi.sin() * e2);
                (n + 1.0) / TAU * power_plus(mirror.dot(u), n)
            };
            let measured = crate::shape::test_support::bending(g, m, ds);
            let theta_e = angle_between(mirror, axis);
            let range = AngleRange::of_annulus(theta_e, gamma, gamma);
            let lit = AngleRange {
                cos_near: 1.0,
                cos_far: 0.1f64.cos(),
            };
            let bound = specular_bend(lit, range, theta_e, n);
            assert!(
                measured <= bound * (1.0 + 1e-6) + 1e-9,
                "case {case}: {measured} > {bound}"
            );
            if bound > 0.0 {
                worst = worst.max(measured / bound);
            }
        }
        println!("sphere: lobe bending / bound at most {worst:.3}");
        assert!(worst > 0.2, "bound looser than derived: {worst}");
    }

    #[test]
    fn second_offset_meets_its_bound() {
        let mut worst: f64 = 0.0;
        for &gamma in &[0.01f64, 0.3, 1.0, 1.4, 1.55] {
            let c = (PI / MIN_ADAPTIVE_SEGMENTS as f64).cos();
            let alpha0 = (gamma.tan() * c).atan();
            for &k in &[8u32, 12, 16, 64, 256] {
                let eps = PI / k as f64;
                let bound = gamma.sin().powi(3) * alpha0.cos() * eps.powi(4) * (1.0 + eps) / 48.0;
                let ratio = measured_second_offset(gamma, k) / bound;
                assert!(ratio <= 1.0, "γ {gamma}, K {k}: {ratio}");
                worst = worst.max(ratio);
            }
        }
        println!("sphere: measured second offset / bound at most {worst:.3}");
        assert!(worst > 0.8, "bound looser than derived: {worst}");
    }

    #[test]
    fn radial_offset_meets_its_bounds() {
        // η = ψ − γ over one side: its largest value and mean square
        // against the sliver of `Cap::segments`.
        let mut worst: f64 = 0.0;
        for &gamma in &[0.01f64, 0.3, 1.0, 1.4, 1.55] {
            let c = (PI / MIN_ADAPTIVE_SEGMENTS as f64).cos();
            let alpha0 = (gamma.tan() * c).atan();
            for &k in &[8u32, 12, 16, 64, 256] {
                let eps = PI / k as f64;
                let beta = matched_circumradius(gamma, k);
                let tan_alpha = beta.tan() * eps.cos();
                let m = 4000;
                let (mut largest, mut square) = (0.0f64, 0.0);
                for i in 0..m {
                    let x = -eps + 2.0 * eps * (i as f64 + 0.5) / m as f64;
                    let eta = (tan_alpha / x.cos()).atan() - gamma;
                    largest = largest.max(eta.abs());
                    square += eta * eta / m as f64;
                }
                let a = gamma.sin() * alpha0.cos() * eps * eps;
                let r1 = largest / (a / 3.0 * (1.0 + eps));
                let r2 = square / (a * a / 45.0 * (1.0 + eps));
                assert!(r1 <= 1.0 && r2 <= 1.0, "γ {gamma}, K {k}: {r1}, {r2}");
                worst = worst.max(r1).max(r2);
            }
        }
        println!("sphere: radial offset / bound at most {worst:.3}");
        assert!(worst > 0.7, "bound looser than derived: {worst}");
    }

    #[test]
    fn offset_meets_its_bound() {
        let (mut worst, mut worst_x): (f64, f64) = (0.0, 0.0);
        for &gamma in &[0.01f64, 0.3, 1.0, 1.4, 1.55] {
            let c = (PI / MIN_ADAPTIVE_SEGMENTS as f64).cos();
            let alpha0 = (gamma.tan() * c).atan();
            for &k in &[8, 12, 16, 64, 256] {
                let eps = PI / k as f64;
                let leading =
                    gamma.sin().powi(2) * alpha0.cos() * eps.powi(3) / (9.0 * 3f64.sqrt());
                let (half_range, excess) = measured_offset(gamma, k);
                let ratio = (half_range + 0.25 * excess.abs()) / (leading * (1.0 + 0.5 * eps));
                assert!(ratio <= 1.0, "γ {gamma}, K {k}: {ratio}");
                worst = worst.max(ratio);
                let x_bound = PI * gamma.sin().powi(4) * alpha0.cos() * eps.powi(4) / 45.0;
                // Resolvable above the rounding of cos γ − cos ψ only.
                if x_bound > 1e-9 * gamma.sin().powi(2) {
                    let x_ratio = excess / (x_bound * (1.0 + eps));
                    assert!(
                        (0.0..=1.0).contains(&x_ratio),
                        "γ {gamma}, K {k}: X {x_ratio}"
                    );
                    worst_x = worst_x.max(x_ratio);
                }
            }
        }
        println!("sphere: measured offset / bound at most {worst:.3}, excess X {worst_x:.3}");
        assert!(worst > 0.9, "bound looser than derived: {worst}");
        assert!(worst_x > 0.5, "excess bound looser than derived: {worst_x}");
    }

    #[test]
    fn moment_tends_to_the_caps_for_many_sides() {
        // The inscribed K-gon's moment approaches π sin²γ from below.
        let gamma: f64 = 0.4;
        let cap = PI * gamma.sin().powi(2);
        let m1 = axial_moment(gamma, 100);
        let m2 = axial_moment(gamma, 1000);
        assert!(m1 < m2 && m2 < cap);
        assert!((cap - m2) < 0.011 * (cap - m1));
    }
}
