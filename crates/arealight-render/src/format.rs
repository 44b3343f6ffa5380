//! The scene file format: TOML tables as written on disk.
//!
//! Every table rejects unknown keys. Fields whose value is checked after
//! parsing are wrapped in [`Spanned`] so that errors can name their line.
//! The format is documented in `scenes/README.md`; [`crate::load`] checks
//! these tables and [`crate::Scene`] assembles what it returns.

use std::collections::BTreeMap;

use serde::Deserialize;
use toml::Spanned;

/// A 3-vector as written in the file: `[x, y, z]`.
pub(crate) type Vec3 = [f64; 3];

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SceneFile {
    pub camera: Spanned<CameraDef>,
    #[serde(default)]
    pub render: Option<RenderDef>,
    #[serde(default)]
    pub materials: BTreeMap<String, Spanned<MaterialDef>>,
    #[serde(default)]
    pub objects: Vec<Spanned<ObjectDef>>,
    #[serde(default)]
    pub lights: Vec<Spanned<LightDef>>,
}

/// `[camera]`: a pinhole camera.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CameraDef {
    pub position: Spanned<Vec3>,
    pub look_at: Spanned<Vec3>,
    #[serde(default)]
    pub up: Option<Spanned<Vec3>>,
    /// Vertical field of view in degrees.
    pub vertical_fov: Spanned<f64>,
    /// `[width, height]` in pixels.
    pub resolution: Spanned<[u32; 2]>,
}

/// `[render]`: defaults the command line may override.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RenderDef {
    #[serde(default)]
    pub spp: Option<Spanned<u32>>,
    #[serde(default)]
    pub exposure: Option<Spanned<f64>>,
    /// "exact", "none", "rays:N" or "ratio:N".
    #[serde(default)]
    pub shadows: Option<Spanned<String>>,
}

/// `[materials.NAME]`: the paper's reflection model.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MaterialDef {
    /// R_d.
    pub diffuse: Spanned<Vec3>,
    /// R_s (default white).
    #[serde(default)]
    pub specular: Option<Spanned<Vec3>>,
    #[serde(default)]
    pub kd: Option<Spanned<f64>>,
    #[serde(default)]
    pub ks: Option<Spanned<f64>>,
    /// The Phong exponent n (default 1).
    #[serde(default)]
    pub exponent: Option<Spanned<f64>>,
}

/// The kinds of `[[objects]]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum ObjectKind {
    Quad,
    Box,
    Polygon,
    Mesh,
    Bezier,
}

/// `[[objects]]`: one table for every kind; which fields apply depends on
/// `type` and is checked after parsing (so that errors keep their lines).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ObjectDef {
    #[serde(rename = "type")]
    pub kind: Spanned<ObjectKind>,
    #[serde(default)]
    pub name: Option<Spanned<String>>,
    #[serde(default)]
    pub material: Option<Spanned<String>>,
    // quad
    #[serde(default)]
    pub origin: Option<Spanned<Vec3>>,
    #[serde(default)]
    pub edge_u: Option<Spanned<Vec3>>,
    #[serde(default)]
    pub edge_v: Option<Spanned<Vec3>>,
    // box
    #[serde(default)]
    pub min: Option<Spanned<Vec3>>,
    #[serde(default)]
    pub max: Option<Spanned<Vec3>>,
    // polygon
    #[serde(default)]
    pub vertices: Option<Spanned<Vec<Vec3>>>,
    // mesh, bezier
    #[serde(default)]
    pub file: Option<Spanned<String>>,
    #[serde(default)]
    pub smooth: Option<Spanned<bool>>,
    // bezier
    #[serde(default)]
    pub resolution: Option<Spanned<u32>>,
    // any kind: scale, then rotate (x, y, z in that order), then translate
    #[serde(default)]
    pub scale: Option<Spanned<ScaleDef>>,
    #[serde(default)]
    pub rotate: Option<Spanned<Vec3>>,
    #[serde(default)]
    pub translate: Option<Spanned<Vec3>>,
}

/// A uniform (`2.0`) or per-axis (`[1, 2, 1]`) scale.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(untagged)]
pub(crate) enum ScaleDef {
    Uniform(f64),
    Axes(Vec3),
}

/// The kinds of `[[lights]]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum LightKind {
    Polygon,
    Quad,
    Star,
    Box,
    Mesh,
    Sphere,
    Disk,
    Cylinder,
}

impl LightKind {
    /// True for the light shapes the kernel shades by their outline per
    /// shading point (Tanaka–Takahashi 1991, §4.5), not as one polygon.
    pub fn is_shape(self) -> bool {
        match self {
            LightKind::Polygon | LightKind::Quad | LightKind::Star => false,
            LightKind::Box
            | LightKind::Mesh
            | LightKind::Sphere
            | LightKind::Disk
            | LightKind::Cylinder => true,
        }
    }
}

/// `[[lights]]`: a planar polygon of constant RGB radiance.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LightDef {
    #[serde(rename = "type", default)]
    pub kind: Option<Spanned<LightKind>>,
    #[serde(default)]
    pub name: Option<Spanned<String>>,
    pub radiance: Spanned<Vec3>,
    #[serde(default)]
    pub visible: Option<bool>,
    // polygon
    #[serde(default)]
    pub vertices: Option<Spanned<Vec<Vec3>>>,
    // quad
    #[serde(default)]
    pub origin: Option<Spanned<Vec3>>,
    #[serde(default)]
    pub edge_u: Option<Spanned<Vec3>>,
    #[serde(default)]
    pub edge_v: Option<Spanned<Vec3>>,
    // star
    #[serde(default)]
    pub center: Option<Spanned<Vec3>>,
    #[serde(default)]
    pub normal: Option<Spanned<Vec3>>,
    #[serde(default)]
    pub toward: Option<Spanned<Vec3>>,
    #[serde(default)]
    pub points: Option<Spanned<u32>>,
    #[serde(default)]
    pub outer_radius: Option<Spanned<f64>>,
    #[serde(default)]
    pub inner_radius: Option<Spanned<f64>>,
    // shapes: sphere and disk (`center`, `normal`), cylinder, box, mesh
    #[serde(default)]
    pub radius: Option<Spanned<f64>>,
    #[serde(default)]
    pub p0: Option<Spanned<Vec3>>,
    #[serde(default)]
    pub p1: Option<Spanned<Vec3>>,
    #[serde(default)]
    pub caps: Option<Spanned<bool>>,
    #[serde(default)]
    pub min: Option<Spanned<Vec3>>,
    #[serde(default)]
    pub max: Option<Spanned<Vec3>>,
    #[serde(default)]
    pub file: Option<Spanned<String>>,
    /// Mesh lights: whether the mesh is a closed polyhedron (default true).
    #[serde(default)]
    pub closed: Option<Spanned<bool>>,
    #[serde(default)]
    pub tolerance: Option<Spanned<f64>>,
    #[serde(default)]
    pub segments: Option<Spanned<i64>>,
    // box and mesh: scale, then rotate, then translate, as for objects
    #[serde(default)]
    pub scale: Option<Spanned<ScaleDef>>,
    #[serde(default)]
    pub rotate: Option<Spanned<Vec3>>,
    #[serde(default)]
    pub translate: Option<Spanned<Vec3>>,
}
