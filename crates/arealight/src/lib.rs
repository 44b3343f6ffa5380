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

pub mod chebyshev;
pub mod diffuse;
pub mod error;
pub mod exact;
pub mod fastmath;
pub mod frame;
pub mod geometry;
pub mod integrand;
pub mod kernel;
pub mod light;
pub mod lobe;
pub mod method;
pub mod montecarlo;
pub mod points;
pub mod region;
pub mod sampling;
pub mod shading;
mod simplicity;
pub mod specular;
pub mod spherical;
pub mod triangulate;
pub mod visibility;

pub use error::{Error, Result};
pub use frame::ShadingPoint;
pub use kernel::{diffuse, shade, Kernel};
pub use light::PolygonLight;
pub use method::{Method, DEFAULT_SEED, DEFAULT_TOLERANCE, MAX_EXPONENT};
pub use region::Region;
pub use shading::Shading;
pub use visibility::{Occluder, Visibility};

pub use glam::DVec3;
