//! Turning a scene file's TOML tables into validated scene parts, one
//! module per table: [`view`] (`[camera]`, `[render]`), [`materials`],
//! [`objects`] and [`lights`]. [`crate::Scene`] assembles the parts; this
//! module does not know the scene type, so the two import in one
//! direction only.

pub(crate) mod lights;
pub(crate) mod materials;
pub(crate) mod objects;
mod shapes;
pub(crate) mod view;

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::Path;

use glam::DVec3;
use toml::Spanned;

use crate::camera::{Camera, Resolution};
use crate::error::{Location, SceneError, SceneErrorCause};
use crate::format::{SceneFile, Vec3};
use crate::light::Light;
use crate::material::Material;
use crate::mesh::Mesh;
use crate::shape_light::ShapeLamp;
use crate::source::FileSource;

pub use view::SceneDefaults;

/// Results of loading: a scene error names the file, line and field.
pub(crate) type Result<T> = std::result::Result<T, SceneError>;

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

/// Everything needed to report errors against the scene text.
pub(crate) struct Loader<'a> {
    pub file: &'a Path,
    pub text: &'a str,
    pub source: &'a dyn FileSource,
}

/// Parses and validates scene text; `file` names it in errors and
/// `source` reads the files it refers to.
pub(crate) fn load(text: &str, file: &Path, source: &dyn FileSource) -> Result<Parts> {
    let loader = Loader { file, text, source };
    let parsed: SceneFile = toml::from_str(text).map_err(|e| loader.syntax_error(&e))?;
    loader.parts(parsed)
}

impl Loader<'_> {
    fn parts(&self, file: SceneFile) -> Result<Parts> {
        let (camera, resolution) = self.camera(file.camera.get_ref())?;
        let defaults = self.defaults(file.render.as_ref())?;
        let mut materials = Vec::new();
        let mut by_name = BTreeMap::new();
        for (name, def) in &file.materials {
            by_name.insert(name.clone(), materials.len());
            materials.push(self.material(name, def)?);
        }
        let mut meshes = Vec::new();
        for (index, def) in file.objects.iter().enumerate() {
            let field = format!("objects[{index}]");
            meshes.extend(self.object(&field, def, &by_name, &mut materials)?);
        }
        let (mut lights, mut shape_lights) = (Vec::new(), Vec::new());
        for (index, def) in file.lights.iter().enumerate() {
            let field = format!("lights[{index}]");
            match def.get_ref().kind.as_ref() {
                Some(kind) if kind.get_ref().is_shape() => {
                    shape_lights.push(self.shape_light(&field, def)?)
                }
                _ => lights.push(self.light(&field, def)?),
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

    /// An error at `span`, in `field`.
    pub(crate) fn error(
        &self,
        span: Range<usize>,
        field: impl Into<String>,
        cause: SceneErrorCause,
    ) -> SceneError {
        SceneError {
            file: self.file.to_path_buf(),
            location: Some(Location::of_offset(self.text, span.start)),
            field: Some(field.into()),
            cause: Box::new(cause),
        }
    }

    /// A value that is well-formed but not acceptable.
    pub(crate) fn invalid(
        &self,
        span: Range<usize>,
        field: impl Into<String>,
        message: impl Into<String>,
    ) -> SceneError {
        self.error(span, field, SceneErrorCause::Invalid(message.into()))
    }

    /// A TOML error: its span gives the line; the key on that line, if
    /// any, is the field (the message names unknown or missing keys).
    fn syntax_error(&self, e: &toml::de::Error) -> SceneError {
        let location = e.span().map(|s| Location::of_offset(self.text, s.start));
        let field = location.and_then(|l| key_on_line(self.text, l.line));
        SceneError {
            file: self.file.to_path_buf(),
            location,
            field,
            cause: Box::new(SceneErrorCause::Syntax(e.message().trim().to_string())),
        }
    }

    /// The vector, if finite.
    pub(crate) fn finite(&self, field: &str, v: &Spanned<Vec3>) -> Result<DVec3> {
        let d = DVec3::from_array(*v.get_ref());
        if d.is_finite() {
            Ok(d)
        } else {
            Err(self.invalid(v.span(), field, format!("{:?} is not finite", v.get_ref())))
        }
    }

    /// A list of points, if all finite.
    pub(crate) fn points(&self, field: &str, v: &Spanned<Vec<Vec3>>) -> Result<Vec<DVec3>> {
        let points: Vec<DVec3> = v.get_ref().iter().map(|p| DVec3::from_array(*p)).collect();
        match points.iter().position(|p| !p.is_finite()) {
            Some(i) => Err(self.invalid(
                v.span(),
                field,
                format!("vertex {i} {:?} is not finite", v.get_ref()[i]),
            )),
            None => Ok(points),
        }
    }

    /// Rejects fields that do not apply to the entry's type.
    pub(crate) fn check_fields(
        &self,
        field: &str,
        kind: &str,
        present: &[(&'static str, Range<usize>)],
        allowed: &[&str],
    ) -> Result<()> {
        match present.iter().find(|(name, _)| !allowed.contains(name)) {
            Some((name, span)) => Err(self.invalid(
                span.clone(),
                format!("{field}.{name}"),
                format!(
                    "field `{name}` does not apply to type {kind} (its fields: {})",
                    allowed.join(", ")
                ),
            )),
            None => Ok(()),
        }
    }
}

fn key_on_line(text: &str, line: usize) -> Option<String> {
    let content = text.lines().nth(line.checked_sub(1)?)?;
    let (key, _) = content.split_once('=')?;
    let key = key.trim();
    let ok = !key.is_empty()
        && key
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "_-.\"".contains(c));
    ok.then(|| key.trim_matches('"').to_string())
}

/// The name and span of an optional field that is present.
pub(crate) fn span_of<T>(
    name: &'static str,
    v: &Option<Spanned<T>>,
) -> Option<(&'static str, Range<usize>)> {
    v.as_ref().map(|v| (name, v.span()))
}
