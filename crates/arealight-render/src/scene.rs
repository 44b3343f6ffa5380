//! The scene model: camera, materials, meshes and polygonal lights.

use std::path::{Path, PathBuf};

use arealight::PolygonLight;
use glam::DVec3;

use crate::camera::Camera;
use crate::error::{SceneError, SceneErrorCause};
use crate::load;
use crate::mesh::Mesh;
use crate::source::{Directory, FileSource};

/// Image size in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Resolution {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

/// A material of the paper's model (Tanaka–Takahashi 1991, eq. 9–11):
/// `I_r = k_d R_d L · D + k_s R_s L · S`, with `k_d + k_s = 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Name (the scene's table key, or `file:newmtl` for MTL materials).
    pub name: String,
    /// Diffuse reflectance R_d (linear RGB).
    pub diffuse: DVec3,
    /// Specular reflectance R_s (linear RGB).
    pub specular: DVec3,
    /// Diffuse fraction k_d.
    pub kd: f64,
    /// Specular fraction k_s = 1 − k_d.
    pub ks: f64,
    /// Phong exponent n ≥ 0.
    pub exponent: f64,
}

/// A planar polygonal light of constant radiance, emitting from its front
/// face (Tanaka–Takahashi 1991, §2: a perfectly diffuse emitter).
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
    /// Triangulation of `polygon.vertices()`, for ray casting the emitter.
    pub triangles: Vec<[u32; 3]>,
}

/// Render settings a scene file may suggest; the command line overrides them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SceneDefaults {
    /// Samples per pixel.
    pub spp: Option<u32>,
    /// Exposure in stops for 8-bit output.
    pub exposure: Option<f64>,
    /// How shadows are computed (`[render] shadows`); files that do not say
    /// get [`ShadowMode::Exact`](crate::ShadowMode::Exact).
    pub shadows: Option<crate::shadow::ShadowMode>,
}

/// A loaded, validated scene.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The scene file (or built-in scene name), for messages.
    pub file: PathBuf,
    /// The camera.
    pub camera: Camera,
    /// The image size the scene asks for.
    pub resolution: Resolution,
    /// Suggested render settings.
    pub defaults: SceneDefaults,
    /// Materials; meshes refer to them by index.
    pub materials: Vec<Material>,
    /// Surfaces.
    pub meshes: Vec<Mesh>,
    /// Lights.
    pub lights: Vec<Light>,
}

impl Scene {
    /// Reads a scene file; relative paths in it resolve against its directory.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, SceneError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| SceneError {
            file: path.to_path_buf(),
            location: None,
            field: None,
            cause: Box::new(SceneErrorCause::Io {
                path: path.to_path_buf(),
                error: source,
            }),
        })?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Self::from_toml_str(&text, base, path)
    }

    /// Parses scene text; relative paths resolve against `base_dir`, and
    /// `name` names the scene in errors.
    pub fn from_toml_str(
        text: &str,
        base_dir: impl Into<PathBuf>,
        name: impl AsRef<Path>,
    ) -> Result<Self, SceneError> {
        let source = Directory {
            base: base_dir.into(),
        };
        Self::from_toml_with_source(text, name.as_ref(), &source)
    }

    /// Parses scene text, reading referenced files from `source`.
    pub fn from_toml_with_source(
        text: &str,
        name: &Path,
        source: &dyn FileSource,
    ) -> Result<Self, SceneError> {
        load::load(text, name, source)
    }

    /// Number of triangles over all meshes.
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.triangles.len()).sum()
    }
}
