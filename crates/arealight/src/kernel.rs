//! The public entry point: D and S for one exponent and method, over any
//! region of a light's plane.
//!
//! D and S are sums of boundary terms (Tanaka–Takahashi 1991, eq. 12 and
//! 18; `docs/model.md`, §Regions): each contour is projected onto the unit
//! sphere around P and clipped (horizon, then lobe hemisphere) on its own,
//! the unclamped terms of all contours are added, and the total is clamped
//! to [0, 1]. Holes (clockwise contours) contribute negative terms; whether
//! E_r lies inside is decided by the signed winding number of all contours
//! together.

use crate::diffuse::lambert_sum;
use crate::error::Result;
use crate::exact;
use crate::frame::ShadingPoint;
use crate::lobe::{PhongTable, TableReport};
use crate::method::Method;
use crate::region::Region;
use crate::shading::Shading;
use crate::specular::pole_triangle_sum;
use crate::spherical::{inside_hemisphere, SphericalPolygon};
use crate::{montecarlo, points};

/// Precomputed state for shading with one Phong exponent and one method.
///
/// Building it is the expensive step for [`Method::Chebyshev`] (the table
/// of K for this exponent, a few milliseconds); build one per material and
/// share it across threads. The sampling baselines precompute nothing.
#[derive(Debug, Clone)]
pub struct Kernel {
    exponent: f64,
    method: Method,
    evaluator: Evaluator,
}

/// What [`Kernel::shade`] runs: one closed set, matched once per call.
#[derive(Debug, Clone)]
enum Evaluator {
    /// Lambert's D and S by the pole-triangle sum over the table.
    Chebyshev(Box<PhongTable>),
    /// Lambert's D and S by the exact boundary recurrence.
    Exact {
        /// The integer exponent.
        n: u32,
    },
    /// K point lights (Tanaka–Takahashi 1991, §4.4).
    Points {
        /// K.
        count: u32,
    },
    /// Stratified solid-angle sampling (Arvo 1995).
    MonteCarlo {
        /// N per point.
        samples: u32,
        /// Seed of the per-point generators.
        seed: u64,
    },
}

impl Kernel {
    /// Validates the exponent and method ([`Method::validate`],
    /// [`Method::check_exponent`]) and precomputes what the method needs.
    pub fn new(exponent: f64, method: Method) -> Result<Self> {
        method.validate()?;
        method.check_exponent(exponent)?;
        let evaluator = match method {
            Method::Chebyshev { tolerance } => {
                Evaluator::Chebyshev(Box::new(PhongTable::new(exponent, tolerance)?))
            }
            // Integer-valued and in range: checked above.
            Method::Exact => Evaluator::Exact { n: exponent as u32 },
            Method::Points { count } => Evaluator::Points { count },
            Method::MonteCarlo { samples, seed } => Evaluator::MonteCarlo { samples, seed },
        };
        Ok(Self {
            exponent,
            method,
            evaluator,
        })
    }

    /// The Phong exponent n.
    pub fn exponent(&self) -> f64 {
        self.exponent
    }

    /// The method for S.
    pub fn method(&self) -> Method {
        self.method
    }

    /// How the Chebyshev table was made and how accurate it measured;
    /// `None` when the kernel uses no table.
    pub fn table_report(&self) -> Option<&TableReport> {
        match &self.evaluator {
            Evaluator::Chebyshev(table) => Some(table.report()),
            Evaluator::Exact { .. } | Evaluator::Points { .. } | Evaluator::MonteCarlo { .. } => {
                None
            }
        }
    }

    /// D and S at `point` over `light`: a [`crate::PolygonLight`], or any
    /// [`Region`] of a light's plane (a light's visible part, a region with
    /// holes). Zero when the point is behind or on the plane, or the region
    /// is wholly below the horizon.
    pub fn shade(&self, light: &(impl AsRef<Region> + ?Sized), point: &ShadingPoint) -> Shading {
        let region = light.as_ref();
        match &self.evaluator {
            Evaluator::Chebyshev(table) => {
                shade_analytic(region, point, |lobe, w| pole_triangle_sum(table, lobe, w))
            }
            Evaluator::Exact { n } => {
                shade_analytic(region, point, |lobe, w| exact::specular_sum(lobe, w, *n))
            }
            Evaluator::Points { count } => points::shade(region, point, self.exponent, *count),
            Evaluator::MonteCarlo { samples, seed } => {
                montecarlo::shade(region, point, self.exponent, *samples, *seed)
            }
        }
    }
}

/// Lambert's D (Tanaka–Takahashi 1991, eq. 12) and the analytic S, summed
/// unclamped over the contours and clamped once. `specular` gives one
/// contour's unclamped S term from its polygon clipped to both hemispheres.
#[inline]
fn shade_analytic(
    region: &Region,
    point: &ShadingPoint,
    specular: impl Fn(&SphericalPolygon, glam::DVec3) -> f64,
) -> Shading {
    let p = point.position();
    if region.signed_distance(p) <= 0.0 {
        return Shading::default();
    }
    let (normal, w) = (point.normal(), point.mirror());
    debug_assert!((normal.length() - 1.0).abs() < 1e-12, "unit normal");
    debug_assert!((w.length() - 1.0).abs() < 1e-12, "unit mirror direction");
    // Filled in place and reused across contours: the polygons are large
    // and on the hot path.
    let mut lit = SphericalPolygon::default();
    let mut lobe = SphericalPolygon::default();
    let (mut diffuse, mut s) = (0.0, 0.0);
    for contour in region.contours() {
        // Ω⁺: the contour seen from P (eq. 14), clipped to N's hemisphere.
        lit.set_projected_clipped(contour, p, normal);
        if lit.is_empty() {
            continue;
        }
        diffuse += lambert_sum(&lit, normal);
        // The lobe is zero for E_r·u < 0: clip again unless already inside.
        s += if inside_hemisphere(lit.vertices(), w) {
            specular(&lit, w)
        } else {
            lobe.set_clipped_after(lit.vertices(), w, normal);
            specular(&lobe, w)
        };
    }
    // Clamp rounding only: the exact totals lie in [0, 1].
    Shading {
        diffuse: diffuse.clamp(0.0, 1.0),
        specular: s.clamp(0.0, 1.0),
    }
}

/// D alone, by Lambert's closed form (Tanaka–Takahashi 1991, eq. 12), for
/// materials without a specular term: no kernel needed. `light` is a
/// [`crate::PolygonLight`] or any [`Region`].
pub fn diffuse(light: &(impl AsRef<Region> + ?Sized), point: &ShadingPoint) -> f64 {
    let region = light.as_ref();
    let p = point.position();
    if region.signed_distance(p) <= 0.0 {
        return 0.0;
    }
    let mut lit = SphericalPolygon::default();
    let mut sum = 0.0;
    for contour in region.contours() {
        lit.set_projected_clipped(contour, p, point.normal());
        sum += lambert_sum(&lit, point.normal());
    }
    sum.clamp(0.0, 1.0)
}

/// One-off convenience: builds a [`Kernel`] and shades a single point.
/// Engines shading many points should build the kernel once.
pub fn shade(
    light: &(impl AsRef<Region> + ?Sized),
    point: &ShadingPoint,
    exponent: f64,
    method: Method,
) -> Result<Shading> {
    Ok(Kernel::new(exponent, method)?.shade(light, point))
}
