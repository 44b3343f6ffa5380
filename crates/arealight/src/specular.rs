//! The specular factor S (placeholder while the table is written).

use glam::DVec3;

use crate::error::Result;
use crate::method::Method;
use crate::spherical::SphericalPolygon;

/// Specular evaluator for one exponent and method.
#[derive(Debug, Clone)]
pub struct Specular {
    exponent: f64,
}

impl Specular {
    /// Precomputes what the method needs.
    pub fn new(exponent: f64, _method: Method) -> Result<Self> {
        Ok(Self { exponent })
    }

    /// S over a region already clipped to both hemispheres.
    pub fn evaluate(&self, _region: &SphericalPolygon, _w: DVec3) -> f64 {
        let _ = self.exponent;
        0.0
    }
}
