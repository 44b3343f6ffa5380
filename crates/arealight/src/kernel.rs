//! The public entry point: D and S for one exponent and method.

use crate::diffuse::lambert;
use crate::error::{Error, Result};
use crate::frame::ShadingPoint;
use crate::light::PolygonLight;
use crate::method::Method;
use crate::specular::Specular;
use crate::spherical::{inside_hemisphere, SphericalPolygon};
use crate::{montecarlo, points};

/// Largest supported Phong exponent.
pub const MAX_EXPONENT: f64 = 1e5;

/// The two dimensionless factors of the paper's model (method.md):
/// `I_r = k_d R_d L · D + k_s R_s L · S`.
///
/// The analytic methods give both in [0, 1]. The sampling baselines
/// ([`Method::Points`], [`Method::MonteCarlo`]) give approximations that
/// are not clamped (a Monte Carlo estimate is unbiased only unclamped), so
/// a single value may exceed 1.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Shading {
    /// D = (1/π) ∫_{Ω⁺} (N·u) dω, in [0, 1].
    pub diffuse: f64,
    /// S = ((n+1)/2π) ∫_{Ω⁺} max(0, E_r·u)^n dω, in [0, 1].
    pub specular: f64,
}

/// Precomputed state for shading with one Phong exponent and one method.
///
/// Building it is the expensive step for [`Method::Chebyshev`] (the table
/// of H for this exponent, a few milliseconds); build one per material and
/// share it across threads. The sampling baselines precompute nothing.
#[derive(Debug, Clone)]
pub struct Kernel {
    exponent: f64,
    method: Method,
    evaluator: Evaluator,
}

/// What [`Kernel::shade`] runs.
#[derive(Debug, Clone)]
enum Evaluator {
    /// Lambert's D and an analytic S.
    Analytic(Specular),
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
    /// Validates the exponent and method and precomputes what the method
    /// needs. A sampling method with K = 0 or N = 0 is an
    /// [`Error::InvalidParameter`].
    pub fn new(exponent: f64, method: Method) -> Result<Self> {
        if !(0.0..=MAX_EXPONENT).contains(&exponent) {
            return Err(Error::InvalidExponent {
                value: exponent,
                max: MAX_EXPONENT,
            });
        }
        method.validate()?;
        let evaluator = match method {
            Method::Chebyshev { .. } | Method::Exact => {
                Evaluator::Analytic(Specular::new(exponent, method)?)
            }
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

    /// The specular evaluator of the analytic methods (its table report,
    /// for the Chebyshev method); `None` for the sampling baselines.
    pub fn specular(&self) -> Option<&Specular> {
        match &self.evaluator {
            Evaluator::Analytic(specular) => Some(specular),
            Evaluator::Points { .. } | Evaluator::MonteCarlo { .. } => None,
        }
    }

    /// D and S at `point` for `light`. Zero when the point is behind or on
    /// the light's plane, or the light is wholly below the horizon.
    pub fn shade(&self, light: &PolygonLight, point: &ShadingPoint) -> Shading {
        match &self.evaluator {
            Evaluator::Analytic(specular) => shade_analytic(specular, light, point),
            Evaluator::Points { count } => points::shade(light, point, self.exponent, *count),
            Evaluator::MonteCarlo { samples, seed } => {
                montecarlo::shade(light, point, self.exponent, *samples, *seed)
            }
        }
    }
}

/// Lambert's D (Tanaka–Takahashi 1991, eq. 12) and the analytic S.
fn shade_analytic(evaluator: &Specular, light: &PolygonLight, point: &ShadingPoint) -> Shading {
    let mut lit = SphericalPolygon::default();
    if !lit_region(light, point, &mut lit) {
        return Shading::default();
    }
    let diffuse = lambert(&lit, point.normal());
    // The lobe is zero for E_r·u < 0: clip again unless already inside.
    let w = point.mirror();
    let specular = if inside_hemisphere(&lit.vertices, w) {
        evaluator.evaluate(&lit, w)
    } else {
        let mut lobe = SphericalPolygon::default();
        lobe.set_clipped_after(&lit.vertices, w, point.normal());
        evaluator.evaluate(&lobe, w)
    };
    Shading { diffuse, specular }
}

/// Fills `lit` with Ω⁺, the light seen from P: projected onto the unit
/// sphere around P (eq. 14) and clipped to N's upper hemisphere. False when
/// nothing is left (P behind or on the light's plane, light below the
/// horizon). Filled in place: the polygon is large and on the hot path.
#[inline]
fn lit_region(light: &PolygonLight, point: &ShadingPoint, lit: &mut SphericalPolygon) -> bool {
    let p = point.position();
    if light.signed_distance(p) <= 0.0 {
        return false;
    }
    lit.set_projected_clipped(light.vertices(), p, point.normal());
    !lit.is_empty()
}

/// D alone, by Lambert's closed form (Tanaka–Takahashi 1991, eq. 12), for
/// materials without a specular term: no kernel needed.
pub fn diffuse(light: &PolygonLight, point: &ShadingPoint) -> f64 {
    let mut lit = SphericalPolygon::default();
    if lit_region(light, point, &mut lit) {
        lambert(&lit, point.normal())
    } else {
        0.0
    }
}

/// One-off convenience: builds a [`Kernel`] and shades a single point.
/// Engines shading many points should build the kernel once.
pub fn shade(
    light: &PolygonLight,
    point: &ShadingPoint,
    exponent: f64,
    method: Method,
) -> Result<Shading> {
    Ok(Kernel::new(exponent, method)?.shade(light, point))
}
