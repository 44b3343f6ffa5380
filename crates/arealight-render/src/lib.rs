//! # arealight-render
//!
//! Scenes, ray casting and images for the [`arealight`] kernel: surfaces lit
//! by planar polygonal lights, shaded exactly (no sampling noise) after
//! Tanaka & Takahashi, "Shading method for objects illuminated by area
//! light sources", IPSJ Journal, 1991 (see `REFERENCES.md`).
//!
//! * [`Scene`]: camera, materials (the paper's `k_d R_d D + k_s R_s S`
//!   model), meshes (built-in primitives, OBJ/MTL, Bézier patches) and
//!   lights, read from a TOML file (format in `scenes/README.md`);
//! * [`render()`]: primary visibility through an `obvhs` BVH with a
//!   watertight triangle test, a per-pixel scrambled Sobol' sub-pixel
//!   pattern, and the kernel at every hit;
//! * [`ShadowMode`]: exact soft shadows (the visible part of each light,
//!   [`shadow`]), none, or the shadow-ray and ratio-estimator baselines;
//! * [`write_png`] / [`write_exr`]: atomic image output;
//! * [`paper`]: the paper's figures as built-in scenes.
//!
//! ```
//! use arealight_render::{render, RenderSettings, Scene};
//!
//! let scene = Scene::from_toml_str(r#"
//!     [camera]
//!     position = [0.0, 1.0, 3.0]
//!     look_at = [0.0, 0.0, 0.0]
//!     vertical_fov = 50.0
//!     resolution = [32, 24]
//!
//!     [materials.floor]
//!     diffuse = [0.8, 0.8, 0.8]
//!     kd = 0.7
//!     exponent = 20.0
//!
//!     [[objects]]
//!     type = "quad"
//!     material = "floor"
//!     origin = [-2.0, 0.0, 2.0]
//!     edge_u = [4.0, 0.0, 0.0]
//!     edge_v = [0.0, 0.0, -4.0]
//!
//!     [[lights]]
//!     type = "quad"
//!     radiance = [5.0, 5.0, 5.0]
//!     origin = [-0.5, 2.0, -0.5]
//!     edge_u = [1.0, 0.0, 0.0]
//!     edge_v = [0.0, 0.0, 1.0]
//! "#, ".", "example.toml")?;
//! let settings = RenderSettings::for_scene(&scene);
//! let rendering = render(&scene, &settings, &|_| {})?;
//! assert_eq!(rendering.image.radiance.len(), 32 * 24);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod accel;
pub mod bezier;
pub mod camera;
pub mod compare;
pub mod error;
mod format;
pub mod light;
mod load;
pub mod material;
pub mod mesh;
pub mod obj;
pub mod output;
pub mod paper;
pub mod primitives;
pub mod render;
pub mod sampling;
pub mod scene;
pub mod shadow;
pub mod shape_light;
mod shape_shadow;
pub mod source;
pub mod watertight;

pub use camera::{Camera, Resolution, ResolutionError, MAX_IMAGE_SIDE};
pub use error::{GeometryError, Location, OutputError, RenderError, SceneError, SceneErrorCause};
pub use light::Light;
pub use load::lights::MAX_STAR_POINTS;
pub use load::materials::ENERGY_SUM_TOLERANCE;
pub use load::objects::DEFAULT_BEZIER_RESOLUTION;
pub use load::SceneDefaults;
pub use material::Material;
pub use mesh::Mesh;
pub use output::{
    write_bytes, write_exr, write_image, write_png, write_srgb_png, ExrLayers, ImageFormat,
    OutputOptions, SrgbImage,
};
pub use render::{
    render, Image, Progress, Radiance, RenderSettings, RenderStats, Renderer, Rendering,
    SurfacePoint, Visible,
};
pub use scene::Scene;
pub use shadow::ShadowMode;
pub use shape_light::ShapeLamp;
