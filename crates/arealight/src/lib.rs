//! # arealight
//!
//! Exact shading of surfaces lit by planar polygonal area lights, after
//! Tanaka & Takahashi, "Shading method for objects illuminated by area
//! light sources", IPSJ Journal, 1991 (see `REFERENCES.md`; the model, its
//! conventions and the reference formulas are restated in `docs/model.md`).
//!
//! For a shading point P with normal N, view direction E and a polygonal
//! light of constant radiance L, the reflected radiance is
//! `k_d R_d L · D + k_s R_s L · S` with
//!
//! * `D = (1/π) ∫ (N·u) dω` — Lambert's closed form (paper eq. 12);
//! * `S = ((n+1)/2π) ∫ max(0, E_r·u)^n dω` — the normalised Phong lobe
//!   around the mirror direction E_r, by the paper's pole-triangle and
//!   Chebyshev method with a user-set error bound ([`Method::Chebyshev`]),
//!   by an exact boundary recurrence for integer n ([`Method::Exact`]), or
//!   by whichever of the two is faster for the tolerance ([`Method::Auto`],
//!   the default).
//!
//! For comparison the crate also has the two usual sampling baselines,
//! which approximate both D and S: the light replaced by K point lights
//! ([`Method::Points`], the paper's §4.4 comparison) and Monte Carlo
//! direct lighting with stratified solid-angle sampling of the light's
//! triangles ([`Method::MonteCarlo`], after Arvo 1995;
//! [`sample_spherical_triangle`]).
//!
//! # Conventions
//!
//! * **Front face.** A light's vertices run counter-clockwise seen from its
//!   front (right-hand rule: the front normal is the normalised Newell
//!   normal). A light is a simple planar polygon; [`PolygonLight::new`]
//!   rejects anything else, naming what is wrong and where.
//! * **One-sided lights.** A light emits from its front face only: a point
//!   on or behind its plane gets D = S = 0.
//! * **View vector.** E points from the shading point **toward the viewer**;
//!   neither N nor E need be unit length.
//! * **Regions.** [`Kernel::shade`] integrates over any [`Region`] of a
//!   light's plane: outer boundaries counter-clockwise seen from the front,
//!   holes clockwise. The contours' unclamped terms are summed and the total
//!   clamped to [0, 1]; a [`PolygonLight`] is a one-contour region.
//! * **Units.** Lengths in any consistent unit (D and S are dimensionless
//!   and scale-invariant); the exponent n is real, 0 ≤ n ≤ [`MAX_EXPONENT`].
//! * **Tolerance.** For the Chebyshev and auto methods, the absolute error
//!   of S, guaranteed for every shading point and every region whatever its
//!   edge count (finer tables are built when a region needs them; see
//!   [`TableReport`]). D is exact to rounding with every analytic method.
//!
//! ```
//! use arealight::{Kernel, Method, PolygonLight, Region, ShadingPoint};
//! use glam::DVec3;
//!
//! // A 1 × 1 ceiling light at height 2, facing down (counter-clockwise
//! // seen from below).
//! let outline = vec![
//!     DVec3::new(-0.5, -0.5, 2.0),
//!     DVec3::new(-0.5, 0.5, 2.0),
//!     DVec3::new(0.5, 0.5, 2.0),
//!     DVec3::new(0.5, -0.5, 2.0),
//! ];
//! let light = PolygonLight::new(outline.clone())?;
//! let point = ShadingPoint::new(DVec3::ZERO, DVec3::Z, DVec3::new(0.3, 0.0, 1.0))?;
//! let kernel = Kernel::new(64.0, Method::Chebyshev { tolerance: 1e-6 })?;
//! let s = kernel.shade(&light, &point);
//! assert!(s.diffuse > 0.0 && s.diffuse < 1.0);
//! assert!(s.specular >= 0.0 && s.specular <= 1.0);
//!
//! // The same light with a square hole (clockwise seen from below).
//! let hole: Vec<DVec3> = outline.iter().rev().map(|v| DVec3::new(0.4 * v.x, 0.4 * v.y, 2.0)).collect();
//! let region = Region::new(vec![outline, hole])?;
//! assert!(kernel.shade(&region, &point).diffuse < s.diffuse);
//! # Ok::<(), arealight::Error>(())
//! ```

mod chebyshev;
mod diffuse;
mod error;
mod exact;
mod fastmath;
mod frame;
mod geometry;
mod integrand;
mod interior;
mod kernel;
mod light;
mod lobe;
mod method;
mod montecarlo;
mod noding;
mod occluder_set;
mod points;
mod region;
mod sampling;
mod shading;
mod shape;
mod simplicity;
mod specular;
mod spherical;
mod triangulate;
mod visibility;

pub use error::{Error, Result};
pub use frame::ShadingPoint;
pub use interior::{interior_occluders, INTERIOR_MARGIN};
pub use kernel::{diffuse, shade, Kernel};
pub use light::PolygonLight;
pub use lobe::{Coordinates, TableReport};
pub use method::{Method, DEFAULT_SEED, DEFAULT_TOLERANCE, MAX_EXPONENT};
pub use montecarlo::{shade_with_visibility, SampledShading};
pub use occluder_set::OccluderSet;
pub use region::Region;
pub use sampling::{
    sample_spherical_triangle, spherical_triangle_pdf, SphericalSample, SphericalTriangle,
};
pub use shading::Shading;
pub use shape::{
    ConvexPolyhedron, CylinderLight, DiskLight, MeshLight, OccludedShading, Resolution, ShapeLight,
    ShapePiece, SphereLight, CONVEXITY_TOLERANCE, DEFAULT_SHAPE_TOLERANCE, MAX_SEGMENTS,
    MAX_SHAPE_TOLERANCE, MIN_ADAPTIVE_SEGMENTS, MIN_SEGMENTS, MIN_SHAPE_TOLERANCE,
    SPHERE_NEAR_SURFACE,
};
pub use triangulate::Triangle;
pub use visibility::{
    coplanar_groups, diffuse_visibility, facing_from, link_shared_edges, seen_edge_on,
    shadow_pyramid, shadow_pyramid_coplanar, shared_shadow_volume, visible_region,
    visible_region_with_stats, visible_regions_coplanar, weld_triangles, CoplanarPyramid,
    CoplanarReport, HalfSpace, Occluder, Visibility, VisibilityReport, VisibilityStats,
    COPLANAR_TOLERANCE, COVER_TOLERANCE, FACING_ROUNDING, NEAR_APEX, ON_LIGHT_PLANE,
    PLANE_THROUGH_APEX,
};

pub use glam::DVec3;

/// Internals that the crate's integration tests and benches check directly
/// (the spherical polygons, the closed forms one by one, the samplers'
/// helpers, the tables). Not part of the API: it may change at any time.
#[doc(hidden)]
pub mod internals {
    pub use crate::diffuse::lambert;
    pub use crate::exact::specular as exact_specular;
    pub use crate::geometry::{angle_between, newell_normal, spherical_triangle_solid_angle};
    pub use crate::lobe::{PhongTable, MAX_TOLERANCE, MIN_TOLERANCE};
    pub use crate::sampling::{sample_triangle_area, solid_angle_pdf_from_area, triangle_area_pdf};
    pub use crate::spherical::{clip_to_hemisphere, SphericalPolygon};
    pub use crate::triangulate::triangulate;
}
