//! The scene model: camera, materials, meshes and polygonal lights, and
//! reading it from a scene file (the tables are checked in
//! the crate's `load` module, which returns the parts assembled here).

use std::path::{Path, PathBuf};

use crate::camera::{Camera, Resolution};
use crate::error::{SceneError, SceneErrorCause};
use crate::light::Light;
use crate::load::{self, SceneDefaults};
use crate::material::Material;
use crate::mesh::Mesh;
use crate::shape_light::ShapeLamp;
use crate::source::{Directory, FileSource};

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
    /// Lights of the kernel's shapes (box, mesh, sphere, disk, cylinder).
    pub shape_lights: Vec<ShapeLamp>,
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
        let parts = load::load(text, name, source)?;
        Ok(Self {
            file: name.to_path_buf(),
            camera: parts.camera,
            resolution: parts.resolution,
            defaults: parts.defaults,
            materials: parts.materials,
            meshes: parts.meshes,
            lights: parts.lights,
            shape_lights: parts.shape_lights,
        })
    }

    /// Number of triangles over all meshes.
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.triangles.len()).sum()
    }
}
