//! Shadows of shape lights (spheres, disks, tubes, boxes and meshes) in
//! every shadow mode.
//!
//! * Exact: the BVH gives the casters that meet the light's shadow volume
//!   ([`arealight::ShapeLight::shadow_volume`]); with none, the outline is
//!   shaded whole; otherwise [`arealight::ShapeLight::shade_occluded`]
//!   integrates the visible part of each piece of the light.
//! * `rays:N`: N stratified solid-angle samples over the outline, each
//!   with a shadow ray that stops at the light's emitting surface
//!   ([`arealight::ShapeLight::hit_distance`]).
//! * `ratio:N`: the exact unshadowed D and S times the visible fraction
//!   the same samples measure (Heitz, Hill & McGuire 2018).
//!
//! Lights must not intersect the objects that cast shadows (the exact
//! mode treats the space between a light's surface and its pieces' planes
//! as the light's inside).

use arealight::{
    shade_with_visibility, Kernel, Occluder, SampledShading, Shading, ShadingPoint, ShapeLight,
};

/// A mesh face's sampled direction counts when the first face the ray
/// meets is no nearer than the face's plane by more than this fraction
/// (rounding of the two distances).
const SAME_HIT: f64 = 1e-9;

use crate::shadow::{ShadowCasters, ShadowMode};
use crate::shape_light::ShapeLamp;

/// How a shape light reached a point, for the render's counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) struct ShapeReach {
    /// Some piece was partly hidden (the exact boolean ran).
    pub partial: bool,
    /// Every piece was wholly hidden.
    pub covered: bool,
}

/// Per-thread buffers of the exact query.
#[derive(Default)]
struct Scratch {
    ids: Vec<u32>,
    occluders: Vec<Occluder>,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::default();
}

/// What one shape light's shadowing needs from the renderer.
pub(crate) struct ShapeShadowQuery<'a> {
    /// The kernel of the point's material (`None`: D only).
    pub kernel: Option<&'a Kernel>,
    /// The material's Phong exponent (for the sampled modes).
    pub exponent: f64,
    /// The scene's casters, when the mode casts shadows.
    pub casters: Option<&'a ShadowCasters>,
    /// The shadow mode.
    pub mode: ShadowMode,
    /// The receiver's own triangle (it casts no shadow on itself).
    pub receiver: Option<u32>,
}

impl ShapeShadowQuery<'_> {
    /// D and S of `lamp` at `point` with the query's shadow mode.
    pub fn shade(&self, lamp: &ShapeLamp, point: &ShadingPoint) -> (Shading, ShapeReach) {
        let unshadowed = || match self.kernel {
            Some(kernel) => lamp.shape.shade(kernel, point),
            None => Shading {
                diffuse: lamp.shape.diffuse(point),
                specular: 0.0,
            },
        };
        let Some(casters) = self.casters else {
            return (unshadowed(), ShapeReach::default());
        };
        match self.mode {
            ShadowMode::None => (unshadowed(), ShapeReach::default()),
            ShadowMode::Exact => self.exact(lamp, point, casters, unshadowed),
            ShadowMode::Rays { samples, seed } | ShadowMode::Ratio { samples, seed } => {
                let sampled = self.sampled(lamp, point, casters, samples, seed);
                let shading = match self.mode {
                    ShadowMode::Ratio { .. } => sampled.ratio_estimate(unshadowed()),
                    _ => sampled.shadowed,
                };
                (shading, ShapeReach::default())
            }
        }
    }

    /// The shadow-ray estimates: over the outline, each ray stopping at
    /// the light's surface; for a mesh light, over each front face, a ray
    /// counting only where the face is the first thing of the mesh it
    /// meets.
    fn sampled(
        &self,
        lamp: &ShapeLamp,
        point: &ShadingPoint,
        casters: &ShadowCasters,
        samples: u32,
        seed: u64,
    ) -> SampledShading {
        let p = point.position();
        let n = self.exponent;
        if let ShapeLight::Mesh(_) = lamp.shape {
            let mut sum = SampledShading::default();
            for piece in lamp.shape.pieces(point, Some(n)) {
                let region = &piece.region;
                let (d_p, n_l) = (region.signed_distance(p), region.normal());
                let s = shade_with_visibility(region, point, n, samples, seed, |u| {
                    let distance = d_p / -n_l.dot(u);
                    let first = lamp.shape.hit_distance(p, u);
                    first.is_some_and(|t| t >= distance * (1.0 - SAME_HIT))
                        && !casters.occluded(p, u, distance, self.receiver)
                });
                for (total, part) in [
                    (&mut sum.shadowed, s.shadowed),
                    (&mut sum.unshadowed, s.unshadowed),
                ] {
                    total.diffuse += part.diffuse;
                    total.specular += part.specular;
                }
            }
            return sum;
        }
        let Some(region) = lamp.shape.region(point, n) else {
            return SampledShading::default();
        };
        let (d_p, n_l) = (region.signed_distance(p), region.normal());
        shade_with_visibility(&region, point, n, samples, seed, |u| {
            // To the emitting surface; a direction in the polygon's sliver
            // beside the true outline stops at the outline's plane.
            let distance = lamp
                .shape
                .hit_distance(p, u)
                .unwrap_or_else(|| d_p / -n_l.dot(u));
            !casters.occluded(p, u, distance, self.receiver)
        })
    }

    fn exact(
        &self,
        lamp: &ShapeLamp,
        point: &ShadingPoint,
        casters: &ShadowCasters,
        unshadowed: impl Fn() -> Shading,
    ) -> (Shading, ShapeReach) {
        let exponent = self.kernel.map(Kernel::exponent);
        SCRATCH.with(|scratch| {
            let scratch = &mut *scratch.borrow_mut();
            let volume = lamp.shape.shadow_volume(point, exponent);
            if volume.is_empty() {
                return (unshadowed(), ShapeReach::default());
            }
            casters.candidates(&volume, point.position(), self.receiver, &mut scratch.ids);
            if scratch.ids.is_empty() {
                return (unshadowed(), ShapeReach::default());
            }
            casters.occluders(&scratch.ids, &mut scratch.occluders);
            let result = match self.kernel {
                Some(kernel) => lamp.shape.shade_occluded(kernel, point, &scratch.occluders),
                None => lamp.shape.diffuse_occluded(point, &scratch.occluders),
            };
            match result {
                Ok(report) => (
                    report.shading,
                    ShapeReach {
                        partial: report.partial > 0,
                        covered: report.pieces > 0 && report.covered == report.pieces,
                    },
                ),
                Err(error) => {
                    // Scene triangles are validated finite and linked
                    // within the list: this cannot happen.
                    log::error!("shadow query for light {:?} failed: {error}", lamp.name);
                    (unshadowed(), ShapeReach::default())
                }
            }
        })
    }
}
