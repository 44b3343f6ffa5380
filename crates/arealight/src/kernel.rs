//! The public entry point: D and S for one exponent and method.

use crate::diffuse::lambert;
use crate::error::{Error, Result};
use crate::frame::ShadingPoint;
use crate::light::PolygonLight;
use crate::method::Method;
use crate::specular::Specular;
use crate::spherical::{clip_to_hemisphere, inside_hemisphere, SphericalPolygon};

/// Largest supported Phong exponent.
pub const MAX_EXPONENT: f64 = 1e5;

/// The two dimensionless factors of the paper's model (method.md):
/// `I_r = k_d R_d L · D + k_s R_s L · S`.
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
/// share it across threads.
#[derive(Debug, Clone)]
pub struct Kernel {
    exponent: f64,
    method: Method,
    specular: Specular,
}

impl Kernel {
    /// Validates the exponent and method and precomputes what the method needs.
    pub fn new(exponent: f64, method: Method) -> Result<Self> {
        if !(0.0..=MAX_EXPONENT).contains(&exponent) {
            return Err(Error::InvalidExponent {
                value: exponent,
                max: MAX_EXPONENT,
            });
        }
        let specular = Specular::new(exponent, method)?;
        Ok(Self {
            exponent,
            method,
            specular,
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

    /// The specular evaluator (its table report, for the Chebyshev method).
    pub fn specular(&self) -> &Specular {
        &self.specular
    }

    /// D and S at `point` for `light`. Zero when the point is behind or on
    /// the light's plane, or the light is wholly below the horizon.
    pub fn shade(&self, light: &PolygonLight, point: &ShadingPoint) -> Shading {
        let p = point.position();
        if light.signed_distance(p) <= 0.0 {
            return Shading::default();
        }
        // Ω: the light projected onto the unit sphere around P (eq. 14).
        let omega = SphericalPolygon::project(light.vertices(), p);
        // Ω⁺: clipped to the upper hemisphere of N.
        let lit = SphericalPolygon::from_unit_vertices(clip_to_hemisphere(&omega, point.normal()));
        if lit.is_empty() {
            return Shading::default();
        }
        let diffuse = lambert(&lit, point.normal());
        // The lobe is zero for E_r·u < 0: clip again unless already inside.
        let w = point.mirror();
        let specular = if inside_hemisphere(&lit.vertices, w) {
            self.specular.evaluate(&lit, w)
        } else {
            let lobe = SphericalPolygon::from_unit_vertices(clip_to_hemisphere(&lit.vertices, w));
            self.specular.evaluate(&lobe, w)
        };
        Shading { diffuse, specular }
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
