//! Light shapes beyond the planar polygon (Tanaka–Takahashi 1991, §4.5):
//! convex polyhedra by their silhouette, other meshes face by face, and
//! spheres, disks and cylinders
//! by polygonising, per shading point, the outline P actually sees.
//!
//! A Lambertian emitter of uniform radiance L contributes to P exactly what
//! the region of directions it covers contributes, whatever its shape
//! (the integrands of D and S depend only on the direction: eq. 14). So
//! each shape here turns into, per shading point, a planar region whose
//! central projection from P is that region of directions — exactly for a
//! convex polyhedron, within a tested error bound for the curved ones
//! ([`Resolution`]) — and the kernel integrates it as it does a polygon.
//!
//! With occluders ([`ShapeLight::shade_occluded`]) the light is split into
//! [`ShapePiece`]s, each on a plane beyond which lies only what is behind
//! its emitting surface, and each piece is clipped by the exact visibility
//! step. Meshes that are not convex or not closed ([`MeshLight`]) are
//! always shaded that way, face by face with self-occlusion.
//!
//! ```
//! use arealight::{DVec3, Kernel, Method, Resolution, ShadingPoint, ShapeLight, SphereLight};
//!
//! let bulb = ShapeLight::Sphere(SphereLight::new(DVec3::new(0.0, 0.0, 2.0), 0.3, Resolution::default())?);
//! let point = ShadingPoint::new(DVec3::ZERO, DVec3::Z, DVec3::Z)?;
//! let kernel = Kernel::new(16.0, Method::Exact)?;
//! let d = bulb.shade(&kernel, &point).diffuse;
//! // The form factor of a sphere: (r/d)² cos θ.
//! assert!((d - 0.3f64.powi(2) / 4.0).abs() < 1e-12);
//! # Ok::<(), arealight::Error>(())
//! ```

mod bound;
mod cylinder;
mod disk;
mod mesh;
mod occluded;
mod polyhedron;
mod resolution;
mod sphere;

use std::cell::RefCell;

use glam::DVec3;

use crate::error::{Error, Result};
use crate::frame::ShadingPoint;
use crate::kernel::Kernel;
use crate::region::Region;
use crate::shading::Shading;

use bound::Demand;

pub use cylinder::CylinderLight;
pub use disk::DiskLight;
pub use mesh::MeshLight;
pub use occluded::{OccludedShading, ShapePiece};
pub use polyhedron::{ConvexPolyhedron, CONVEXITY_TOLERANCE};
pub use resolution::{
    Resolution, DEFAULT_SHAPE_TOLERANCE, MAX_SEGMENTS, MAX_SHAPE_TOLERANCE, MIN_ADAPTIVE_SEGMENTS,
    MIN_SEGMENTS, MIN_SHAPE_TOLERANCE,
};
pub use sphere::{SphereLight, SPHERE_NEAR_SURFACE};

/// A light of one of the shapes the kernel shades through its outline.
#[derive(Debug, Clone, PartialEq)]
pub enum ShapeLight {
    /// A closed convex polyhedron (a box, a convex mesh), emitting outward:
    /// exact, by its silhouette.
    Polyhedron(ConvexPolyhedron),
    /// A sphere emitting outward.
    Sphere(SphereLight),
    /// A one-sided disk.
    Disk(DiskLight),
    /// A cylinder (tube), with or without emitting end caps.
    Cylinder(CylinderLight),
    /// A polyhedral mesh that is not convex or not closed: exact, face by
    /// face with self-occlusion (`occluded.rs`).
    Mesh(MeshLight),
}

/// The planar region that P sees a shape as, for one shading point:
/// contours on one plane with front normal `normal` (facing P), outer
/// ones counter-clockwise about it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Outline {
    pub normal: DVec3,
    pub contours: Vec<Vec<DVec3>>,
}

impl Outline {
    /// The region, trusted: the shapes build valid contours (simple,
    /// counter-clockwise about a unit normal, positive area).
    fn region(self) -> Region {
        Region::from_trusted(self.normal, self.contours)
    }

    fn single(normal: DVec3, vertices: Vec<DVec3>) -> Self {
        Self {
            normal,
            contours: vec![vertices],
        }
    }
}

/// A curved shape, polygonised per shading point (sphere, disk, cylinder).
pub(crate) trait Curved {
    /// The outline seen from `point`, polygonised for `demand`, written
    /// into `vertices` (cleared first) with its plane's front normal
    /// returned: no allocation once `vertices` has the capacity. `None`
    /// when P sees none of the emitting side.
    fn outline_into(
        &self,
        point: &ShadingPoint,
        demand: Demand,
        vertices: &mut Vec<DVec3>,
    ) -> Option<DVec3>;

    /// [`Curved::outline_into`] as an owned outline.
    fn outline(&self, point: &ShadingPoint, demand: Demand) -> Option<Outline> {
        let mut vertices = Vec::new();
        let normal = self.outline_into(point, demand, &mut vertices)?;
        Some(Outline::single(normal, vertices))
    }
}

impl ShapeLight {
    /// D and S at `point` with `kernel`'s exponent and method; curved
    /// shapes are polygonised for that exponent (see [`Resolution`]). Zero
    /// when P is inside the light or sees none of its emitting side.
    pub fn shade(&self, kernel: &Kernel, point: &ShadingPoint) -> Shading {
        let demand = Demand {
            exponent: kernel.exponent(),
            specular: true,
            whole: true,
        };
        let shade = |outline: Option<DVec3>, vertices: &[DVec3]| match outline {
            Some(normal) => kernel.shade_contour(normal, vertices, point),
            None => Shading::default(),
        };
        if let Some(curved) = self.curved() {
            return with_outline_scratch(|v| shade(curved.outline_into(point, demand, v), v));
        }
        match self {
            ShapeLight::Mesh(_) => self
                .shade_occluded(kernel, point, &[])
                .map_or_else(|_| unreachable_occluders(), |report| report.shading),
            _ => match self.outline(point, demand) {
                Some(outline) => shade_outline(kernel, outline, point),
                None => Shading::default(),
            },
        }
    }

    /// D alone (Lambert's closed form, Tanaka–Takahashi 1991, eq. 12),
    /// polygonised for D only.
    pub fn diffuse(&self, point: &ShadingPoint) -> f64 {
        let demand = Demand {
            exponent: 1.0,
            specular: false,
            whole: true,
        };
        let diffuse = |outline: Option<DVec3>, vertices: &[DVec3]| {
            outline.map_or(0.0, |normal| {
                crate::kernel::diffuse_contour(normal, vertices, point)
            })
        };
        if let Some(curved) = self.curved() {
            return with_outline_scratch(|v| diffuse(curved.outline_into(point, demand, v), v));
        }
        match self {
            ShapeLight::Mesh(_) => self
                .diffuse_occluded(point, &[])
                .map_or_else(|_| unreachable_occluders().diffuse, |r| r.shading.diffuse),
            _ => self.outline(point, demand).map_or(0.0, |outline| {
                crate::kernel::diffuse(&outline.region(), point)
            }),
        }
    }

    /// The region `point` sees the light as, polygonised for D and for S
    /// with Phong exponent `exponent`: what [`Self::shade`] integrates
    /// (for the shadow code, which clips it against occluders). `None` when
    /// P is inside the light or sees none of its emitting side. Its plane
    /// is the one P's view of the outline was projected onto, not
    /// necessarily a plane of the light. Always `None` for a
    /// [`ShapeLight::Mesh`], whose faces may overlap as seen from P: see
    /// [`Self::pieces`].
    pub fn region(&self, point: &ShadingPoint, exponent: f64) -> Option<Region> {
        let demand = Demand {
            exponent,
            specular: true,
            whole: true,
        };
        self.outline(point, demand).map(Outline::region)
    }

    /// The number of outline edges the kernel integrates at `point` for
    /// exponent `exponent` (0 when nothing is seen): the cost per point,
    /// and the K of a curved shape's polygon.
    pub fn edge_count(&self, point: &ShadingPoint, exponent: f64) -> usize {
        let demand = Demand {
            exponent,
            specular: true,
            whole: true,
        };
        if let ShapeLight::Mesh(mesh) = self {
            return mesh
                .front_faces(point.position())
                .map(|(_, r)| r.edge_count())
                .sum();
        }
        self.outline(point, demand)
            .map_or(0, |o| o.contours.iter().map(Vec::len).sum())
    }

    /// The curved shapes, as [`Curved`]; `None` for polyhedra and meshes.
    fn curved(&self) -> Option<&dyn Curved> {
        match self {
            ShapeLight::Sphere(sphere) => Some(sphere),
            ShapeLight::Disk(disk) => Some(disk),
            ShapeLight::Cylinder(tube) => Some(tube),
            ShapeLight::Polyhedron(_) | ShapeLight::Mesh(_) => None,
        }
    }

    pub(crate) fn outline(&self, point: &ShadingPoint, demand: Demand) -> Option<Outline> {
        match self {
            ShapeLight::Polyhedron(solid) => solid.outline(point.position()),
            ShapeLight::Sphere(sphere) => sphere.outline(point, demand),
            ShapeLight::Disk(disk) => disk.outline(point, demand),
            ShapeLight::Cylinder(tube) => tube.outline(point, demand),
            ShapeLight::Mesh(_) => None,
        }
    }
}

/// The mesh's own triangles are validated finite and linked within their
/// list, so its self-occlusion query cannot fail.
fn unreachable_occluders() -> Shading {
    debug_assert!(false, "a mesh light's own faces were refused as occluders");
    Shading::default()
}

thread_local! {
    /// Each thread's vertex buffer for the curved shapes' outlines, reused
    /// from point to point: shading allocates only when an outline
    /// outgrows every earlier one on the thread.
    static OUTLINE_SCRATCH: RefCell<Vec<DVec3>> = const { RefCell::new(Vec::new()) };
}

/// Capacity (vertices) the outline buffer keeps between points; a rare
/// outline near [`MAX_SEGMENTS`] per curve does not pin ~1 MB per thread.
const SCRATCH_KEPT: usize = 4096;

/// Runs `f` with this thread's outline buffer (a fresh one if it is in use
/// further up the stack).
fn with_outline_scratch<R>(f: impl FnOnce(&mut Vec<DVec3>) -> R) -> R {
    OUTLINE_SCRATCH.with(|cell| match cell.try_borrow_mut() {
        Ok(mut vertices) => {
            let out = f(&mut vertices);
            if vertices.capacity() > SCRATCH_KEPT {
                vertices.clear();
                vertices.shrink_to(SCRATCH_KEPT);
            }
            out
        }
        Err(_) => f(&mut Vec::new()),
    })
}

/// D and S over an outline, as a region.
fn shade_outline(kernel: &Kernel, outline: Outline, point: &ShadingPoint) -> Shading {
    kernel.shade(&outline.region(), point)
}

/// `(cos φ_i, sin φ_i)` for `φ_i = start + i·step`, i = 0 … count − 1, by
/// rotating with the step's cosine and sine (one complex product per point
/// instead of a sine and a cosine), re-anchored on the exact angle every
/// [`RING_RESYNC`] points so rounding stays ~1e-15.
fn ring(start: f64, step: f64, count: u32) -> impl Iterator<Item = (f64, f64)> {
    let (ss, cs) = step.sin_cos();
    let mut at = (0.0, 0.0);
    (0..count).map(move |i| {
        at = if i % RING_RESYNC == 0 {
            let (s, c) = (start + step * i as f64).sin_cos();
            (c, s)
        } else {
            (at.0 * cs - at.1 * ss, at.1 * cs + at.0 * ss)
        };
        at
    })
}

/// Points between exact re-anchorings in [`ring`]: 32 rotations add at
/// most ~32 ulps of drift.
const RING_RESYNC: u32 = 32;

fn check_vector(what: &'static str, v: DVec3) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::NonFinite {
            what,
            index: 0,
            value: v.to_array(),
        })
    }
}

fn check_unit(what: &'static str, v: DVec3) -> Result<DVec3> {
    crate::frame::unit(what, v)
}

fn check_positive(what: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            what,
            reason: format!("must be finite and > 0, got {value}"),
        })
    }
}

/// Helpers shared by the shapes' bound tests.
#[cfg(test)]
pub(crate) mod test_support {
    /// A reproducible uniform generator on [0, 1) (xorshift64, 53 bits).
    pub(crate) fn uniform(mut state: u64) -> impl FnMut() -> f64 {
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// TV(g′) + 2 max |g′| of a closed curve's g sampled at `m` points
    /// `ds` apart (g(m) = g(0)): what the bending bounds must exceed.
    pub(crate) fn bending(g: impl Fn(usize) -> f64, m: usize, ds: f64) -> f64 {
        let slopes: Vec<f64> = (0..m).map(|i| (g(i + 1) - g(i)) / ds).collect();
        let variation: f64 = (0..m)
            .map(|i| (slopes[(i + 1) % m] - slopes[i]).abs())
            .sum();
        let steepest = slopes.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
        variation + 2.0 * steepest
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ring_matches_sine_and_cosine() {
        let (start, step) = (0.3, -std::f64::consts::TAU / 1000.0);
        for (i, (c, s)) in ring(start, step, 1000).enumerate() {
            let (s0, c0) = (start + step * i as f64).sin_cos();
            assert!(
                (c - c0).abs() < 1e-14 && (s - s0).abs() < 1e-14,
                "point {i}"
            );
        }
    }
}
