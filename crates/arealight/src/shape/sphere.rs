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
//! ~(2π/K)²/6 of it. S and the clipped D keep an error, bounded by the
//! strip `α ≤ ψ ≤ β` between the polygon's in- and circumradius (`bound.rs`).

use std::f64::consts::PI;

use glam::DVec3;

use super::bound::{segments_for_sin2_over_cos, strip_coefficient, Demand};
use super::resolution::{Resolution, MIN_ADAPTIVE_SEGMENTS};
use super::{check_positive, check_vector, ring, Outline};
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

    /// The cap seen from `point`: `None` when P is inside or on the sphere,
    /// or the cap lies wholly below P's horizon.
    pub(crate) fn outline(&self, point: &ShadingPoint, demand: Demand) -> Option<Outline> {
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
        Some(cap.polygon(k))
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

    /// The least K meeting `tolerance` at `point`.
    ///
    /// The K-gon lies between its inradius α and circumradius β, and
    /// `α ≥ α₀`, `β ≤ β₀` with `tan α₀ = tan γ cos(π/K)` (inscribed) and
    /// `tan β₀ = tan γ / cos(π/K)` (circumscribed), so the strip width is
    /// `w ≤ β₀ − α₀ = atan(sin γ cos γ sin²(π/K) / cos(π/K))`. The error
    /// is at most `w·G` (`bound.rs`), with G taken at K =
    /// [`MIN_ADAPTIVE_SEGMENTS`], where the strip is widest: D's term is
    /// zero when the strip is wholly above the horizon (D exact there), and
    /// so is S's at n = 1 with the strip wholly in E_r's hemisphere.
    fn segments(&self, point: &ShadingPoint, demand: Demand, tolerance: f64) -> u32 {
        let gamma = self.angle();
        let c = (PI / MIN_ADAPTIVE_SEGMENTS as f64).cos();
        let tan = self.sin / self.cos;
        let outer = (tan / c).atan();
        let inner = (tan * c).atan();
        let theta_n = angle_between(point.normal(), self.axis);
        let theta_e = angle_between(point.mirror(), self.axis);
        let distance_to_strip = |theta: f64| (theta - outer).max(inner - theta).max(0.0);
        let diffuse_exact = demand.whole && theta_n + outer <= PI / 2.0;
        // S at n = 1 is D's integral about E_r: exact by the same symmetry.
        let demand = Demand {
            specular: demand.specular
                && !(demand.whole && demand.exponent == 1.0 && theta_e + outer <= PI / 2.0),
            ..demand
        };
        let g = strip_coefficient(
            std::f64::consts::TAU * outer.sin(),
            distance_to_strip(theta_n),
            distance_to_strip(theta_e),
            diffuse_exact,
            demand,
        );
        debug_assert!(gamma < PI / 2.0);
        segments_for_sin2_over_cos(tolerance.tan() / (g * self.sin * self.cos))
    }

    /// The moment-matched K-gon, on the plane through the centre
    /// perpendicular to the axis, counter-clockwise seen from P.
    fn polygon(&self, k: u32) -> Outline {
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
        let step = std::f64::consts::TAU / k as f64;
        let vertices = ring(0.0, step, k)
            .map(|(c, s)| center + rho * (c * e1 + s * e2))
            .collect();
        Outline::single(-self.axis, vertices)
    }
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
/// cap's, `π sin²γ`, by the Illinois variant of false position on
/// `[γ, β₀]` (β₀ circumscribed): the moment grows with β, the inscribed
/// polygon has less, the circumscribed one more.
pub(crate) fn matched_circumradius(gamma: f64, k: u32) -> f64 {
    let target = PI * gamma.sin().powi(2);
    let f = |beta: f64| axial_moment(beta, k) - target;
    let (mut lo, mut hi) = (gamma, (gamma.tan() / (PI / k as f64).cos()).atan());
    let (mut f_lo, mut f_hi) = (f(lo), f(hi));
    if f_lo >= 0.0 {
        return lo;
    }
    if f_hi <= 0.0 {
        return hi;
    }
    let mut side = 0;
    for _ in 0..100 {
        let mid = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
        let f_mid = f(mid);
        if f_mid == 0.0 || hi - lo <= 4.0 * f64::EPSILON * hi {
            return mid;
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
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matched_polygon_has_the_caps_moment() {
        for &gamma in &[1e-4, 0.01, 0.3, 1.0, 1.5, 1.57] {
            for &k in &[3, 8, 64, 1000] {
                let beta = matched_circumradius(gamma, k);
                let inradius = (beta.tan() * (PI / k as f64).cos()).atan();
                assert!(inradius < gamma && gamma < beta, "γ {gamma}, K {k}");
                let relative = axial_moment(beta, k) / (PI * gamma.sin().powi(2)) - 1.0;
                assert!(relative.abs() < 1e-12, "γ {gamma}, K {k}: {relative:e}");
            }
        }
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
