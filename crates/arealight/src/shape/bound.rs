//! Error bounds of the polygonal approximations, and the segment counts
//! they ask for.
//!
//! Every curved light is replaced, per shading point, by a polygon whose
//! boundary runs close to the true outline C: on the unit sphere around P
//! for the sphere, in the light's plane for the disk and the cylinder's
//! end curves. Let δ(s) be the signed normal distance from C to the
//! polygon at arc length s along C (outward positive). For any integrand
//! f (D's `(1/π) max(0, N·u)`, S's `((n+1)/2π) max(0, E_r·u)^n`, both cut
//! at P's horizon), the error of `∫ f dω` is to first order in δ
//!
//! ```text
//!   ε_f = ∮_C f J δ ds,    J = 1 on the sphere, J = |h| / d³ on a plane
//! ```
//!
//! (h the height of P over the plane, d the distance to the point: the
//! solid angle per unit area). The constructions match the area or the
//! first axial moment, so δ has zero mean over every side of the polygon
//! (for the cylinder's polylines, over the whole arc), and its running
//! integral `Δ₁(s) = ∫^s δ` is periodic, or vanishes at the arc's ends.
//! Integrating by parts (Stieltjes, f J of bounded variation),
//!
//! ```text
//!   |ε_f| = |∮ Δ₁ d(f J)| ≤ ‖Δ₁‖∞ · TV_C(f J).
//! ```
//!
//! `‖Δ₁‖∞` is third order in the side's angle, `c ε³ (1 + ε/2)` (ε = π/K, the
//! constant per construction in `sphere.rs`, `disk.rs`, `cylinder.rs`),
//! which is the observed order of the error: the horizon cuts S's
//! integrand with a jump (its trace on C jumps by `f` at the crossings),
//! and a narrow lobe (width ~ 1/√n against the side's length) does not
//! average over a side. Both sit in the total variation, bounded here from
//! the angular ranges of N·u and E_r·u over the curve ([`AngleRange`]):
//! along a circle e·u has one maximum and one minimum, along a planar
//! circle seen from P (a conic on the sphere, which meets any circle of
//! directions in at most 4 points) at most two of each, so
//! `TV(g(e·u)) ≤ 2 m (g(cos t_near) − g(cos t_far))` with m maxima, for g
//! monotone, and the horizon (a plane through P, meeting a circle in at
//! most 2 points) adds at most two jumps of at most `max f`. On a plane,
//! `TV(f J) ≤ max f · TV(J) + max J · TV(f)`.
//!
//! D's trace has no jump (a kink at the horizon), so its true error is of
//! fourth order where S's is of third; the bound keeps the third-order
//! term for both, so for D alone it is one order pessimistic. The sphere's
//! D is exact when the whole polygon is integrated and lies wholly above
//! the horizon (and S at n = 1 when it is inside both hemispheres): both
//! integrands are then linear in u, and the moment is matched.
//!
//! What the first-order term leaves out is added explicitly ([`Sliver`]:
//! the integrand's change across the thin region between C and the
//! polygon, the horizon crossing it; the sphere's excess solid angle in
//! `sphere.rs`), and the count makes [`SAFETY`] times the sum at most the
//! tolerance. `shape_bounds_hold_over_random_configurations` in
//! `tests/shapes.rs` measures the true error (against cubature) over random
//! configurations and asserts it stays within the tolerance; how the bound
//! was made, its interval and the measured ratios: `docs/shape-bounds.md`.
//!
//! **Clipped polygons** ([`Demand::whole`] false: occluders may cut the
//! polygon, `occluded.rs`). The integrand is then `f χ_V`, χ_V the
//! visibility of each direction, whose trace along C jumps wherever an
//! occluder's edge crosses C — any number of times, so `TV_C(f J χ_V)` has
//! no bound from the light and the point alone, and the cancellation of δ
//! over a side is lost (a comb of occluders can keep exactly the sides'
//! outward halves). What holds whatever χ_V is the strip bound: the error
//! is `∫_Σ (±) f χ_V dω` over the symmetric difference Σ of polygon and
//! true region, so
//!
//! ```text
//!   |ε| ≤ max_Σ (f J) · |Σ|,   |Σ| = ∫ |ρ² − r²| / 2 dφ ≤ R ∫ |η| dφ ≤ R Φ √⟨η²⟩
//! ```
//!
//! on a plane (ρ(φ) the polygon's radius at azimuth φ, η = ρ − r, R the
//! largest radius, Φ the azimuth span; on the sphere `|cos γ − cos ψ| ≤
//! sin β₀ |ψ − γ|` gives the same with R = sin β₀ and J = 1), with the
//! maximum taken over the annulus that holds every polygon, where the
//! traces' ranges already are ([`clipped_error`]). This is not a first-
//! order estimate: the maximum over Σ covers the integrand's change across
//! it and the horizon crossing it, and |Σ| holds the sphere's excess solid
//! angle, so no [`Sliver`] terms are added. It is second order in the
//! side's angle (K grows as `tolerance^{-1/2}` instead of `^{-1/3}`), and
//! no case is exact (the sphere's D above the horizon and S at n = 1 rest
//! on the moment over the whole polygon).

use std::f64::consts::{PI, TAU};

use glam::DVec3;

use super::resolution::MAX_SEGMENTS;
use crate::frame::ShadingPoint;
use crate::geometry::safe_sqrt;

/// Factor between the error bound and the tolerance it is held to: the
/// segment count makes `SAFETY · bound ≤ tolerance`. It covers what the
/// bound's terms leave out (third order in δ, the departure of each
/// construction's offset from its measured constants); over the random
/// configurations of `tests/shapes.rs`
/// (`shape_bounds_hold_over_random_configurations`) the true error stays
/// below the tolerance by the margin reported in `docs/shape-bounds.md`.
pub(crate) const SAFETY: f64 = 2.0;

/// What the polygon must be accurate for at one shading point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Demand {
    /// The Phong exponent n of S.
    pub exponent: f64,
    /// False when only D is wanted (no bound on S).
    pub specular: bool,
    /// True when the polygon is integrated whole, so errors that cancel by
    /// its symmetry need no bound; false when occluders may clip it
    /// (`occluded.rs`), where only the strip bound [`clipped_error`] holds.
    pub whole: bool,
}

/// The error bound for a polygon that occluders may clip (see the module
/// notes, "Clipped polygons"): `peak · reach · span · √⟨η²⟩`, with `peak`
/// the largest f J over the annulus holding every polygon, `reach` the
/// largest radius there (R on a plane, sin β₀ on the sphere), `span` the
/// curve's azimuth span and `mean_square` the mean over azimuth of the
/// squared radial offset η (an angle on the sphere, a length on a plane).
/// `∫ |η| dφ ≤ span √⟨η²⟩` by Cauchy–Schwarz.
#[inline]
pub(crate) fn clipped_error(peak: f64, reach: f64, span: f64, mean_square: f64) -> f64 {
    peak * reach * span * mean_square.sqrt()
}

/// The angular distances from a unit vector e to the nearest and the
/// farthest direction of a set of directions holding the curve, as their
/// cosines (what the traces need; no inverse trigonometry per point).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AngleRange {
    /// cos of the nearest angular distance (1 when e is in the set).
    pub cos_near: f64,
    /// cos of the farthest (−1 when −e is in the set).
    pub cos_far: f64,
}

impl AngleRange {
    /// Directions from `p` into the ball of radius `radius` around
    /// `center` (every direction when P is in it): with θ the angle to the
    /// centre and h its half-angle, `cos(θ ∓ h)` by the sum formulas,
    /// clamped at θ ≤ h (1) and θ + h ≥ π (−1).
    #[inline]
    pub fn to_ball(e: DVec3, p: DVec3, center: DVec3, radius: f64) -> Self {
        let v = center - p;
        let d = v.length();
        if d <= radius {
            return Self {
                cos_near: 1.0,
                cos_far: -1.0,
            };
        }
        let (c, s) = (e.dot(v) / d, (e.cross(v).length() / d).min(1.0));
        let sh = radius / d;
        let ch = safe_sqrt((1.0 - sh) * (1.0 + sh));
        Self {
            cos_near: if c >= ch { 1.0 } else { c * ch + s * sh },
            cos_far: if c <= -ch { -1.0 } else { c * ch - s * sh },
        }
    }

    /// Directions at polar angles in `[inner, outer]` around an axis at
    /// angle `theta` from e.
    #[inline]
    pub fn of_annulus(theta: f64, inner: f64, outer: f64) -> Self {
        Self {
            cos_near: (theta - outer).max(inner - theta).max(0.0).cos(),
            cos_far: (theta + outer).min(PI).cos(),
        }
    }

    /// The same set seen from −e.
    #[inline]
    pub fn flipped(self) -> Self {
        Self {
            cos_near: -self.cos_far,
            cos_far: -self.cos_near,
        }
    }
}

/// Bounds on an integrand f near the curve: its largest value, the rise
/// of its smooth part (`max − min`, per monotone piece), the sum of its
/// jumps along the curve (at P's horizon), and its largest angular slope
/// `|∇f|` (per radian; infinite for a step), over the set of directions
/// the ranges were taken on.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Trace {
    pub peak: f64,
    pub rise: f64,
    pub jumps: f64,
    pub slope: f64,
    /// Local maxima of the smooth part along the curve.
    pub maxima: f64,
    /// A bound on the total variation of the smooth part's derivative along
    /// the curve (kinks included), for the fourth-order route
    /// `‖Δ₂‖∞ · TV(f′)` on a circle of directions; infinite where none is
    /// derived (planar curves use `hess`).
    pub bend: f64,
    /// The largest Hessian norm of the smooth part on the unit sphere (per
    /// radian²; infinite where unbounded).
    pub hess: f64,
}

impl Trace {
    /// The total variation along the curve: `2 m · rise + jumps`.
    #[inline]
    pub fn variation(&self) -> f64 {
        2.0 * self.maxima * self.rise + self.jumps
    }
}

/// D's trace `(1/π) max(0, N·u)` along a curve on which N·u has at most
/// `maxima` local maxima: no jump (the horizon is a kink), slope ≤ 1/π.
#[inline]
pub(crate) fn diffuse_trace(normal: AngleRange, maxima: f64) -> Trace {
    let (hi, lo) = (normal.cos_near.max(0.0), normal.cos_far.max(0.0));
    Trace {
        peak: hi / PI,
        rise: (hi - lo) / PI,
        jumps: 0.0,
        slope: if hi > 0.0 { 1.0 / PI } else { 0.0 },
        maxima,
        bend: f64::INFINITY,
        // N·u restricted to the sphere: ∇² = −(N·u) I.
        hess: hi / PI,
    }
}

/// S's trace `((n+1)/2π) max(0, E_r·u)^n`, cut to zero below P's horizon,
/// along a curve on which E_r·u has at most `maxima` local maxima: the
/// lobe's rise and, when the horizon may cross the curve, two jumps.
#[inline]
pub(crate) fn specular_trace(normal: AngleRange, mirror: AngleRange, n: f64, maxima: f64) -> Trace {
    if normal.cos_near <= 0.0 {
        return Trace::default();
    }
    let scale = (n + 1.0) / TAU;
    let hi = power_plus(mirror.cos_near, n);
    let lo = power_plus(mirror.cos_far, n);
    let jumps = if normal.cos_far < 0.0 { 2.0 * hi } else { 0.0 };
    Trace {
        peak: scale * hi,
        rise: scale * (hi - lo),
        jumps: scale * jumps,
        slope: scale * lobe_slope(mirror, n),
        maxima,
        bend: f64::INFINITY,
        hess: scale * lobe_hess(mirror, n),
    }
}

/// `max |d/dt cosⁿt|₊ = n cos^{n−1}t sin t` over t in the range: rising up
/// to `t* = atan(1/√(n−1))`, falling after; infinite for n < 1 when the
/// range reaches E_r's plane (the lobe's edge is then a cusp or a step).
#[inline]
fn lobe_slope(mirror: AngleRange, n: f64) -> f64 {
    if mirror.cos_near <= 0.0 {
        return 0.0;
    }
    if n < 1.0 {
        return if n == 0.0 && mirror.cos_far > 0.0 {
            0.0
        } else {
            f64::INFINITY
        };
    }
    // cos t* = sqrt((n−1)/n); t* = π/2 for n = 1.
    let peak_at = ((n - 1.0) / n).sqrt();
    let c = peak_at.clamp(mirror.cos_far.max(0.0), mirror.cos_near);
    n * c.powf(n - 1.0) * safe_sqrt((1.0 - c) * (1.0 + c))
}

/// `max |∇² wⁿ|` on the unit sphere over the range, w = E_r·u: with
/// `|∇w| ≤ 1`, `|∇²w| = |w| ≤ 1`, at most `n (n−1) w^{n−2} + n w^{n−1}`,
/// largest at the nearest w for n ≥ 2 and at the farthest for 1 < n < 2
/// (infinite there when the range reaches E_r's plane); infinite for
/// 0 < n < 1, zero for n = 0 inside E_r's hemisphere.
#[inline]
fn lobe_hess(mirror: AngleRange, n: f64) -> f64 {
    if mirror.cos_near <= 0.0 {
        return 0.0;
    }
    let w_hi = mirror.cos_near;
    let w_lo = mirror.cos_far.max(0.0);
    if n == 0.0 {
        return if w_lo > 0.0 { 0.0 } else { f64::INFINITY };
    }
    if n < 1.0 {
        return f64::INFINITY;
    }
    let bend = if n >= 2.0 {
        n * (n - 1.0) * w_hi.powf(n - 2.0)
    } else if n > 1.0 {
        if w_lo > 0.0 {
            n * (n - 1.0) * w_lo.powf(n - 2.0)
        } else {
            f64::INFINITY
        }
    } else {
        0.0
    };
    bend + n * w_hi.powf(n - 1.0)
}

/// `TV(f J) ≤ max f · TV(J) + max J · TV(f)` along a planar curve on which
/// J, between `j_min` and `j_max`, has one maximum and one minimum.
#[inline]
pub(crate) fn planar_variation(trace: Trace, j_min: f64, j_max: f64) -> f64 {
    trace.peak * 2.0 * (j_max - j_min) + j_max * trace.variation()
}

/// What the bounds need of a planar circle seen from P (a disk's rim, a
/// cylinder's end arc): J's range and least distance over the annulus
/// from `gap` to `reach` around the foot of P on the circle's plane, P at
/// height `h` above it, and the traces of D's and S's integrands, their
/// angular ranges taken over the ball of radius `ball` around `center`
/// with two maxima each (the circle is a conic seen from P).
pub(crate) struct PlanarRing {
    pub planar: PlanarBound,
    pub diffuse: Trace,
    /// `None` when only D is wanted.
    pub specular: Option<Trace>,
}

impl PlanarRing {
    pub fn new(
        point: &ShadingPoint,
        demand: Demand,
        center: DVec3,
        ball: f64,
        height: f64,
        gap: f64,
        reach: f64,
    ) -> Self {
        let h = height;
        // Plain square roots: hypot's overflow care costs and is not needed here.
        let d_min = (h * h + gap * gap).sqrt();
        let d_max = (h * h + reach * reach).sqrt();
        let planar = PlanarBound {
            j_min: h / d_max.powi(3),
            j_max: h / d_min.powi(3),
            d_min,
        };
        let p = point.position();
        let normal = AngleRange::to_ball(point.normal(), p, center, ball);
        let specular = demand.specular.then(|| {
            let mirror = AngleRange::to_ball(point.mirror(), p, center, ball);
            specular_trace(normal, mirror, demand.exponent, 2.0)
        });
        Self {
            planar,
            diffuse: diffuse_trace(normal, 2.0),
            specular,
        }
    }

    /// The traces to bound: D's, and S's when wanted.
    pub fn traces(&self) -> impl Iterator<Item = &Trace> + Clone {
        std::iter::once(&self.diffuse).chain(self.specular.as_ref())
    }

    /// The largest integrand times the largest J: the peak of f J that the
    /// bound for clipped polygons takes.
    pub fn clipped_peak(&self) -> f64 {
        self.traces().fold(0.0f64, |p, t| p.max(t.peak)) * self.planar.j_max
    }
}

/// The solid angle per unit area `J = |h| / d³` over a planar curve seen
/// from P: its range, and the least distance, for its gradient
/// `|∇J| ≤ 3 J / d`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PlanarBound {
    pub j_min: f64,
    pub j_max: f64,
    pub d_min: f64,
}

impl PlanarBound {
    /// The error bound for one integrand on a planar curve: the first-order
    /// term and the sliver's second-order terms for f J, whose spatial
    /// slope is at most `|∇f| J + f |∇J| ≤ (slope_f + 3 f) J_max / d_min`
    /// (an angle moves by at most 1/d per unit length) and which changes
    /// by at most its peak. The first-order term is `‖Δ₁‖∞ · TV(f J)`
    /// (`delta_1` = ‖Δ₁‖∞), its smooth part also bounded, when `second` is
    /// given, by the fourth-order route [`PlanarBound::smooth_route`].
    #[inline]
    pub fn error(
        &self,
        trace: &Trace,
        delta_1: f64,
        second: Option<SmoothRoute>,
        sliver: &Sliver,
    ) -> f64 {
        let jumps = delta_1 * trace.jumps * self.j_max;
        let smooth = delta_1
            * (trace.peak * 2.0 * (self.j_max - self.j_min)
                + self.j_max * 2.0 * trace.maxima * trace.rise);
        let smooth = match second {
            Some(route) => smooth.min(self.smooth_route(trace, route)),
            None => smooth,
        };
        let slope = (trace.slope + 3.0 * trace.peak) * self.j_max / self.d_min;
        let second = sliver.second_order(slope, trace.peak * self.j_max, trace.jumps * self.j_max);
        jumps + smooth + second
    }

    /// `‖Δ₂‖∞ · TV((f J)′)` along a circle of radius r (arc length s):
    /// integrating by parts on the lit arc, `TV ≤ L max |g″| + 2 max |g′|`
    /// for g = f J. With v = x − P (|v′| = 1, |v″| = 1/r), `|u′| ≤ 1/d`,
    /// `|u″| ≤ 2/(r d) + 5/d²`, `|d″| ≤ 1/d + 1/r`, so `|J′| ≤ 3J/d`,
    /// `|J″| ≤ 15 J/d² + 3 J/(r d)` and
    /// `|g″| ≤ J/d² (hess + 11 slope + 15 f) + J/(r d) (2 slope + 3 f)`,
    /// `|g′| ≤ (slope + 3 f) J / d`, at J_max and d_min.
    #[inline]
    pub fn smooth_route(&self, trace: &Trace, route: SmoothRoute) -> f64 {
        let (d, r) = (self.d_min, route.radius);
        let (f, slope) = (trace.peak, trace.slope);
        let g2 = self.j_max / (d * d) * (trace.hess + 11.0 * slope + 15.0 * f)
            + self.j_max / (r * d) * (2.0 * slope + 3.0 * f);
        let g1 = (slope + 3.0 * f) * self.j_max / d;
        route.delta_2 * (TAU * r * g2 + 2.0 * g1)
    }
}

/// The fourth-order route's data for a planar circle: `‖Δ₂‖∞` and the
/// circle's radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SmoothRoute {
    pub delta_2: f64,
    pub radius: f64,
}

/// The thin region between the curve C and its polygon, for the terms of
/// second order: the polygon lies within `offset` (η, an angle on the
/// sphere, a length on a plane) of C, with mean square offset
/// `mean_square` (⟨η²⟩ along C), and C has length `length` and geodesic
/// curvature `curvature`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Sliver {
    pub offset: f64,
    pub mean_square: f64,
    pub length: f64,
    pub curvature: f64,
}

impl Sliver {
    /// What the first-order term leaves out, `∫ (f − f|_C)` over the
    /// region between C and the polygon, for an integrand whose smooth part
    /// has slope at most `slope` (and changes by no more than `spread`)
    /// across it and which jumps by `jumps` in all where a curve of
    /// curvature 0 (the horizon) crosses C. Across the band at s,
    /// `|∫₀^η (f(t) − f(0)) dt| ≤ min(slope η²/2, spread |η|)`, so along C
    /// it is at most `L min(slope ⟨η²⟩/2, spread √⟨η²⟩)`; near each crossing
    /// the horizon stays within η of C along at most `2 √(2η/κ)` (its
    /// tangency), so the jumps add at most `jumps · η · min(2 √(2η/κ), L)`.
    #[inline]
    pub fn second_order(&self, slope: f64, spread: f64, jumps: f64) -> f64 {
        let ms = self.mean_square;
        let band = self.length * (0.5 * slope * ms).min(spread * ms.sqrt());
        let crossings = if jumps > 0.0 {
            let eta = self.offset;
            let along = (2.0 * (2.0 * eta / self.curvature).sqrt()).min(self.length);
            jumps * eta * along
        } else {
            0.0
        };
        band + crossings
    }
}

/// The least count in `[least, MAX_SEGMENTS]` whose `bound(count)` is at
/// most `limit`, for a bound that falls as the count grows: `least` first
/// (most points: the lobe misses the light), then `start()` (the cubic
/// term's own count, a lower estimate), growth by a quarter until the
/// bound holds, and bisection back to the least. A NaN bound counts as not
/// met.
#[inline]
pub(crate) fn least_count(
    least: u32,
    limit: f64,
    start: impl FnOnce() -> f64,
    bound: impl Fn(u32) -> f64,
) -> u32 {
    let met = |k: u32| bound(k) <= limit;
    if met(least) {
        return least;
    }
    let start = start();
    let mut k = if start.is_nan() {
        MAX_SEGMENTS
    } else {
        (start.ceil().min(MAX_SEGMENTS as f64) as u32).max(least)
    };
    let mut below = least;
    while !met(k) {
        if k == MAX_SEGMENTS {
            return MAX_SEGMENTS;
        }
        below = k;
        k = (k + k / 4 + 1).min(MAX_SEGMENTS);
    }
    // bound(below) > limit ≥ bound(k).
    while k - below > 1 {
        let mid = below + (k - below) / 2;
        if met(mid) {
            k = mid;
        } else {
            below = mid;
        }
    }
    k
}

/// `x^n` for x > 0, else 0 (also for n = 0: the lobe is zero behind E_r's
/// plane).
#[inline]
pub(crate) fn power_plus(x: f64, n: f64) -> f64 {
    if x <= 0.0 {
        0.0
    } else {
        x.powf(n)
    }
}

/// The largest step x with `x³ (1 + x/2) ≤ q`, from below: with
/// `x₀ = ∛q ≥ x*`, `x = ∛(q / (1 + x₀/2))` meets the condition. The
/// factor `1 + x/2` holds the departures of each construction's offset
/// from its leading term (measured in their tests). Infinite for q = ∞
/// (nothing to bound), NaN for NaN.
#[inline]
pub(crate) fn step_for_cubic(q: f64) -> f64 {
    if q == f64::INFINITY {
        return q;
    }
    let x0 = q.cbrt();
    (q / (1.0 + 0.5 * x0)).cbrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Total variation of `f(φ)` sampled finely over a full turn.
    fn variation(f: impl Fn(f64) -> f64) -> f64 {
        let m = 20_000;
        (0..m)
            .map(|i| {
                let (a, b) = (TAU * i as f64 / m as f64, TAU * (i + 1) as f64 / m as f64);
                (f(b) - f(a)).abs()
            })
            .sum()
    }

    #[test]
    fn traces_bound_the_variation_along_circles_and_conics() {
        // Random circles of directions (one maximum) and planar circles
        // seen from P (conics, two), against a fine sampling of the trace.
        let mut worst: f64 = 0.0;
        let mut uniform = crate::shape::test_support::uniform(0x2545_f491_4f6c_dd1d);
        let mut unit = || loop {
            let v = DVec3::new(
                uniform() * 2.0 - 1.0,
                uniform() * 2.0 - 1.0,
                uniform() * 2.0 - 1.0,
            );
            if (0.01..1.0).contains(&v.length_squared()) {
                return v.normalize();
            }
        };
        for case in 0..400 {
            let (normal, mirror) = (unit(), unit());
            let center = 2.0 * unit();
            let axis = unit();
            let radius = 0.1 + 1.5 * (case as f64 / 400.0);
            let (e1, e2) = axis.any_orthonormal_pair();
            let at = |phi: f64| (center + radius * (phi.cos() * e1 + phi.sin() * e2)).normalize();
            let n = [0.0, 1.0, 4.0, 64.0, 1000.0][case % 5];
            let d_true = variation(|phi| normal.dot(at(phi)).max(0.0) / PI);
            let s_true = variation(|phi| {
                let u = at(phi);
                if normal.dot(u) <= 0.0 {
                    0.0
                } else {
                    (n + 1.0) / TAU * power_plus(mirror.dot(u), n)
                }
            });
            let nr = AngleRange::to_ball(normal, DVec3::ZERO, center, radius);
            let mr = AngleRange::to_ball(mirror, DVec3::ZERO, center, radius);
            if center.length() <= radius {
                continue;
            }
            let d_bound = diffuse_trace(nr, 2.0).variation();
            let s_bound = specular_trace(nr, mr, n, 2.0).variation();
            assert!(
                d_true <= d_bound * (1.0 + 1e-9) + 1e-12,
                "D {d_true} > {d_bound}"
            );
            assert!(
                s_true <= s_bound * (1.0 + 1e-9) + 1e-9,
                "n {n}: S {s_true} > {s_bound}"
            );
            if s_bound > 0.0 {
                worst = worst.max(s_true / s_bound);
            }
        }
        println!("S trace: largest variation / bound {worst:.3}");
        assert!(worst > 0.2, "bound is looser than derived: {worst}");
    }

    #[test]
    fn smooth_route_bounds_the_bending_along_planar_circles() {
        // g = f J along random planar circles seen from P = 0, f D's
        // max(0, N·u)/π (kinked at the horizon) or S's smooth part
        // c max(0, E_r·u)ⁿ: TV(g′) + 2 max |g′| sampled finely, against
        // `PlanarBound::smooth_route` with ‖Δ₂‖∞ = 1.
        let mut worst: f64 = 0.0;
        let mut uniform = crate::shape::test_support::uniform(0x5851_f42d_4c95_7f2d);
        for case in 0..300 {
            let mut unit = |_: ()| {
                let v = DVec3::new(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5);
                (v.normalize(), uniform())
            };
            let ((normal, _), (mirror, _), (axis, _)) = (unit(()), unit(()), unit(()));
            let (direction, a) = unit(());
            let (_, b) = unit(());
            let center = (0.3 + 2.0 * a) * direction;
            let radius = (0.05 + 0.9 * b) * center.length();
            let height = center.dot(axis).abs();
            if height < 0.05 * center.length() {
                continue;
            }
            let n = [1.0, 2.0, 6.0, 50.0, 600.0][case % 5];
            let diffuse = case % 2 == 0;
            let (e1, e2) = axis.any_orthonormal_pair();
            let m = 40_000;
            let ds = TAU * radius / m as f64;
            let at = |i: usize| {
                let phi = TAU * i as f64 / m as f64;
                center + radius * (phi.cos() * e1 + phi.sin() * e2)
            };
            let g = |i: usize| {
                let x = at(i);
                let d = x.length();
                let u = x / d;
                let f = if diffuse {
                    normal.dot(u).max(0.0) / PI
                } else {
                    (n + 1.0) / TAU * power_plus(mirror.dot(u), n)
                };
                f * height / (d * d * d)
            };
            let measured = crate::shape::test_support::bending(g, m, ds);
            let (d_min, d_max) = (0..m)
                .map(|i| at(i).length())
                .fold((f64::MAX, 0.0f64), |(lo, hi), d| (lo.min(d), hi.max(d)));
            let planar = PlanarBound {
                j_min: height / d_max.powi(3),
                j_max: height / d_min.powi(3),
                d_min,
            };
            let nr = AngleRange::to_ball(normal, DVec3::ZERO, center, radius);
            let mr = AngleRange::to_ball(mirror, DVec3::ZERO, center, radius);
            let trace = if diffuse {
                diffuse_trace(nr, 2.0)
            } else {
                // The smooth part, without the horizon's cut.
                let all = AngleRange {
                    cos_near: 1.0,
                    cos_far: 1.0,
                };
                specular_trace(all, mr, n, 2.0)
            };
            let route = SmoothRoute {
                delta_2: 1.0,
                radius,
            };
            let bound = planar.smooth_route(&trace, route);
            assert!(
                measured <= bound * (1.0 + 1e-6) + 1e-9,
                "case {case}: {measured} > {bound}"
            );
            if bound > 0.0 {
                worst = worst.max(measured / bound);
            }
        }
        println!("planar circles: bending / smooth route at most {worst:.3}");
        assert!(worst > 0.01, "bound looser than derived: {worst}");
    }

    #[test]
    fn steps_meet_their_condition() {
        for &q in &[1e-15, 1e-9, 1e-4, 0.1, 1.0] {
            let x = step_for_cubic(q);
            assert!(x.powi(3) * (1.0 + 0.5 * x) <= q * (1.0 + 1e-12), "q {q}");
            assert!(
                x.powi(3) * (1.0 + 0.5 * x) > 0.7 * q,
                "q {q}: step too small"
            );
        }
        assert_eq!(step_for_cubic(f64::INFINITY), f64::INFINITY);
        assert!(step_for_cubic(f64::NAN).is_nan());
    }

    #[test]
    fn least_count_is_the_least_that_meets_the_limit() {
        let bound = |k: u32| 1.0 / (k as f64).powi(3);
        for &limit in &[1.0, 1e-4, 1e-7, 1e-9, 1e-13] {
            for &start in &[0.0, 3.0, 20.0] {
                let k = least_count(8, limit, || start, bound);
                let exact = ((1.0 / limit).cbrt() * (1.0 - 1e-12)).ceil() as u32;
                let want = exact.clamp(8, MAX_SEGMENTS);
                // From a start above the least, the start is kept.
                if start <= want as f64 {
                    assert_eq!(k, want, "limit {limit}, start {start}");
                }
                assert!(k == MAX_SEGMENTS || bound(k) <= limit);
            }
        }
        assert_eq!(least_count(8, 1.0, || 0.0, |_| f64::NAN), MAX_SEGMENTS);
        // A NaN start still finds the least count.
        assert_eq!(least_count(8, 1e-6, || f64::NAN, bound), 100);
    }
}
