//! Scene lights: a kernel polygon with a radiance and a name.

use arealight::PolygonLight;
use glam::DVec3;

/// A planar polygonal light of constant radiance, emitting from its front
/// face (Tanaka–Takahashi 1991, §2: a perfectly diffuse emitter).
///
/// The outline is validated and triangulated by the kernel
/// ([`PolygonLight::new`], [`PolygonLight::triangles`]): the renderer ray
/// casts the same triangles the sampling baselines integrate over.
#[derive(Debug, Clone, PartialEq)]
pub struct Light {
    /// Name for messages.
    pub name: String,
    /// The validated polygon (counter-clockwise seen from the front).
    pub polygon: PolygonLight,
    /// Radiance L (linear RGB).
    pub radiance: DVec3,
    /// Whether camera rays see the light (its front face shows L).
    pub visible: bool,
}
