//! Turning a scene file's TOML tables into validated scene parts, one
//! module per table: [`view`] (`[camera]`, `[render]`), [`materials`],
//! [`objects`] and [`lights`], each on the shared helpers of `loader`.
//! [`crate::Scene`] assembles the parts; this module does not know the
//! scene type, so the two import in one direction only, as do this
//! module, its tables and the helpers.

pub(crate) mod lights;
mod loader;
pub(crate) mod materials;
pub(crate) mod objects;
mod shapes;
pub(crate) mod view;

use std::collections::BTreeMap;
use std::path::Path;

use crate::camera::{Camera, Resolution};
use crate::format::SceneFile;
use crate::light::Light;
use crate::material::Material;
use crate::mesh::Mesh;
use crate::shape_light::ShapeLamp;
use crate::source::FileSource;

use loader::{Loader, Result};
pub use view::SceneDefaults;

/// Everything a scene file describes, validated.
pub(crate) struct Parts {
    pub camera: Camera,
    pub resolution: Resolution,
    pub defaults: SceneDefaults,
    pub materials: Vec<Material>,
    pub meshes: Vec<Mesh>,
    pub lights: Vec<Light>,
    pub shape_lights: Vec<ShapeLamp>,
}

/// Parses and validates scene text; `file` names it in errors and
/// `source` reads the files it refers to.
pub(crate) fn load(text: &str, file: &Path, source: &dyn FileSource) -> Result<Parts> {
    let loader = Loader { file, text, source };
    let parsed: SceneFile = toml::from_str(text).map_err(|e| loader.syntax_error(&e))?;
    parts(&loader, parsed)
}

/// The parts of the parsed file, each table checked by its module.
fn parts(loader: &Loader<'_>, file: SceneFile) -> Result<Parts> {
    let (camera, resolution) = loader.camera(file.camera.get_ref())?;
    let defaults = loader.defaults(file.render.as_ref())?;
    let mut materials = Vec::new();
    let mut by_name = BTreeMap::new();
    for (name, def) in &file.materials {
        by_name.insert(name.clone(), materials.len());
        materials.push(loader.material(name, def)?);
    }
    let mut meshes = Vec::new();
    for (index, def) in file.objects.iter().enumerate() {
        let field = format!("objects[{index}]");
        meshes.extend(loader.object(&field, def, &by_name, &mut materials)?);
    }
    let (mut lights, mut shape_lights) = (Vec::new(), Vec::new());
    for (index, def) in file.lights.iter().enumerate() {
        let field = format!("lights[{index}]");
        match def.get_ref().kind.as_ref() {
            Some(kind) if kind.get_ref().is_shape() => {
                shape_lights.push(loader.shape_light(&field, def)?)
            }
            _ => lights.push(loader.light(&field, def)?),
        }
    }
    Ok(Parts {
        camera,
        resolution,
        defaults,
        materials,
        meshes,
        lights,
        shape_lights,
    })
}
