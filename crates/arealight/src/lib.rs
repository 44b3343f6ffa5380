//! # arealight
//!
//! Exact shading of surfaces lit by planar polygonal area lights, after
//! Tanaka & Takahashi, "Shading method for objects illuminated by area
//! light sources", IPSJ Journal, 1991 (see `REFERENCES.md`).
//!
//! For a shading point P with normal N, view direction E and a polygonal
//! light of constant radiance L, the reflected radiance is
//! `k_d R_d L · D + k_s R_s L · S` with
//!
//! * `D = (1/π) ∫ (N·u) dω` — Lambert's closed form (paper eq. 12);
//! * `S = ((n+1)/2π) ∫ max(0, E_r·u)^n dω` — the normalised Phong lobe
//!   around the mirror direction E_r, by the paper's pole-triangle and
//!   Chebyshev method with a user-set error bound ([`Method::Chebyshev`]),
//!   or by an exact boundary recurrence for integer n ([`Method::Exact`]).
//!
//! For comparison the crate also has the two usual sampling baselines,
//! which approximate both D and S: the light replaced by K point lights
//! ([`Method::Points`], the paper's §4.4 comparison; [`points`]) and Monte
//! Carlo direct lighting with stratified solid-angle sampling of the
//! light's triangles ([`Method::MonteCarlo`], after Arvo 1995;
//! [`montecarlo`], [`sampling`]).
//!
//! ```
//! use arealight::{Kernel, Method, PolygonLight, ShadingPoint};
//! use glam::DVec3;
//!
//! // A 1 × 1 ceiling light at height 2, facing down (counter-clockwise
//! // seen from below).
//! let light = PolygonLight::new(vec![
//!     DVec3::new(-0.5, -0.5, 2.0),
//!     DVec3::new(-0.5, 0.5, 2.0),
//!     DVec3::new(0.5, 0.5, 2.0),
//!     DVec3::new(0.5, -0.5, 2.0),
//! ])?;
//! let point = ShadingPoint::new(DVec3::ZERO, DVec3::Z, DVec3::new(0.3, 0.0, 1.0))?;
//! let kernel = Kernel::new(64.0, Method::Chebyshev { tolerance: 1e-6 })?;
//! let s = kernel.shade(&light, &point);
//! assert!(s.diffuse > 0.0 && s.diffuse < 1.0);
//! assert!(s.specular >= 0.0 && s.specular <= 1.0);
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
mod kernel;
mod light;
mod lobe;
mod method;
mod montecarlo;
mod points;
mod region;
mod sampling;
mod shading;
mod simplicity;
mod specular;
mod spherical;
mod triangulate;

pub use error::{Error, Result};
pub use frame::ShadingPoint;
pub use kernel::{diffuse, shade, Kernel};
pub use light::PolygonLight;
pub use lobe::{Coordinates, TableReport};
pub use method::{Method, DEFAULT_SEED, DEFAULT_TOLERANCE, MAX_EXPONENT};
pub use region::Region;
pub use sampling::{
    sample_spherical_triangle, spherical_triangle_pdf, SphericalSample, SphericalTriangle,
};
pub use shading::Shading;
pub use triangulate::Triangle;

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
