//! `[[objects]]`: built-in primitives, planar polygons, OBJ meshes and
//! Bézier patches, each placed by its transform.

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::ops::Range;
use std::path::{Path, PathBuf};

use arealight::PolygonLight;
use glam::{DAffine3, DQuat, DVec3, EulerRot};
use toml::Spanned;

use super::loader::{span_of, Loader, Result};
use super::materials::mtl_to_material;
use crate::bezier;
use crate::error::{GeometryError, SceneErrorCause};
use crate::format::{ObjectDef, ObjectKind, ScaleDef, Vec3};
use crate::material::Material;
use crate::mesh::Mesh;
use crate::obj;
use crate::primitives::{cuboid, polygon_mesh, quad, Triangulated};

/// Default tessellation of Bézier patches (quads per patch side).
pub const DEFAULT_BEZIER_RESOLUTION: u32 = 8;

/// Largest accepted Bézier resolution (quads per patch side).
pub const MAX_BEZIER_RESOLUTION: u32 = 256;

impl Loader<'_> {
    pub(super) fn object(
        &self,
        field: &str,
        def: &Spanned<ObjectDef>,
        by_name: &BTreeMap<String, usize>,
        materials: &mut Vec<Material>,
    ) -> Result<Vec<Mesh>> {
        let o = def.get_ref();
        let kind = *o.kind.get_ref();
        self.check_fields(
            field,
            &format!("{kind:?}").to_lowercase(),
            &object_fields(o),
            allowed_object_fields(kind),
        )?;
        let name = o
            .name
            .as_ref()
            .map_or_else(|| field.to_string(), |n| n.get_ref().clone());
        let material = match &o.material {
            Some(m) => Some(*by_name.get(m.get_ref()).ok_or_else(|| {
                self.invalid(
                    m.span(),
                    format!("{field}.material"),
                    format!("no material named {:?}", m.get_ref()),
                )
            })?),
            None => None,
        };
        let need_material = || {
            material.ok_or_else(|| {
                self.invalid(
                    def.span(),
                    format!("{field}.material"),
                    "missing field `material`",
                )
            })
        };
        let req = |f: &str, v: &Option<Spanned<Vec3>>| -> Result<DVec3> {
            let v = v.as_ref().ok_or_else(|| {
                self.invalid(
                    def.span(),
                    format!("{field}.{f}"),
                    format!("missing field `{f}` for type {kind:?}"),
                )
            })?;
            self.finite(&format!("{field}.{f}"), v)
        };
        let flat = |t: Triangulated, material: usize| Mesh {
            name: name.clone(),
            positions: t.positions,
            normals: None,
            triangles: t.triangles,
            material,
        };
        let mut meshes = match kind {
            ObjectKind::Quad => vec![flat(
                quad(
                    req("origin", &o.origin)?,
                    req("edge_u", &o.edge_u)?,
                    req("edge_v", &o.edge_v)?,
                ),
                need_material()?,
            )],
            ObjectKind::Box => {
                let (lo, hi) = (req("min", &o.min)?, req("max", &o.max)?);
                if lo.cmpge(hi).any() {
                    return Err(self.invalid(
                        o.max.as_ref().map_or(def.span(), Spanned::span),
                        format!("{field}.max"),
                        "every component of max must exceed min",
                    ));
                }
                vec![flat(cuboid(lo, hi), need_material()?)]
            }
            ObjectKind::Polygon => vec![self.polygon(field, def, o, need_material()?, &name)?],
            ObjectKind::Mesh => self.obj_meshes(field, def, o, material, materials)?,
            ObjectKind::Bezier => vec![self.bezier(field, def, o, need_material()?, &name)?],
        };
        let transform = self.transform(field, o)?;
        let origin = o.file.as_ref().map_or_else(
            || PathBuf::from(field),
            |f| self.source.display_path(Path::new(f.get_ref())),
        );
        let smooth = o.smooth.as_ref().is_none_or(|s| *s.get_ref());
        for mesh in &mut meshes {
            if !smooth {
                mesh.normals = None;
            }
            mesh.transform(&transform);
            let span = o.file.as_ref().map_or(def.span(), Spanned::span);
            let geometry_field = if o.file.is_some() {
                format!("{field}.file")
            } else {
                field.to_string()
            };
            mesh.validate(&origin)
                .map_err(|e| self.error(span, geometry_field, SceneErrorCause::Geometry(e)))?;
        }
        Ok(meshes)
    }

    fn polygon(
        &self,
        field: &str,
        def: &Spanned<ObjectDef>,
        o: &ObjectDef,
        material: usize,
        name: &str,
    ) -> Result<Mesh> {
        let vertices = o.vertices.as_ref().ok_or_else(|| {
            self.invalid(
                def.span(),
                format!("{field}.vertices"),
                "missing field `vertices` for type polygon",
            )
        })?;
        let points = self.points(&format!("{field}.vertices"), vertices)?;
        // Validated and triangulated by the same rules as lights: planar,
        // non-zero area, simple.
        let polygon = PolygonLight::new(points).map_err(|e| {
            self.error(
                vertices.span(),
                format!("{field}.vertices"),
                SceneErrorCause::Light(e),
            )
        })?;
        let Triangulated {
            positions,
            triangles,
        } = polygon_mesh(&polygon);
        Ok(Mesh {
            name: name.to_string(),
            positions,
            normals: None,
            triangles,
            material,
        })
    }

    fn file_field<'b>(
        &self,
        field: &str,
        def: &Spanned<ObjectDef>,
        o: &'b ObjectDef,
    ) -> Result<&'b Spanned<String>> {
        o.file.as_ref().ok_or_else(|| {
            self.invalid(def.span(), format!("{field}.file"), "missing field `file`")
        })
    }

    fn obj_meshes(
        &self,
        field: &str,
        def: &Spanned<ObjectDef>,
        o: &ObjectDef,
        material: Option<usize>,
        materials: &mut Vec<Material>,
    ) -> Result<Vec<Mesh>> {
        let file = self.file_field(field, def, o)?;
        let relative = Path::new(file.get_ref());
        let models = obj::load_obj(self.source, relative)
            .map_err(|cause| self.error(file.span(), format!("{field}.file"), cause))?;
        if models.is_empty() {
            let cause = SceneErrorCause::Geometry(GeometryError::Empty {
                path: self.source.display_path(relative),
            });
            return Err(self.error(file.span(), format!("{field}.file"), cause));
        }
        models
            .into_iter()
            .map(|model| {
                let index = match (material, &model.material) {
                    (Some(index), _) => index,
                    (None, Some(mtl)) => {
                        materials.push(mtl_to_material(file.get_ref(), mtl));
                        materials.len() - 1
                    }
                    (None, None) => {
                        return Err(self.invalid(
                            def.span(),
                            format!("{field}.material"),
                            format!(
                                "model {:?} in {} has no MTL material: give `material`",
                                model.name,
                                file.get_ref()
                            ),
                        ))
                    }
                };
                Ok(Mesh {
                    name: model.name,
                    positions: model.positions,
                    normals: model.normals,
                    triangles: model.triangles,
                    material: index,
                })
            })
            .collect()
    }

    fn bezier(
        &self,
        field: &str,
        def: &Spanned<ObjectDef>,
        o: &ObjectDef,
        material: usize,
        name: &str,
    ) -> Result<Mesh> {
        let file = self.file_field(field, def, o)?;
        let relative = Path::new(file.get_ref());
        let shown = self.source.display_path(relative);
        let at_file = |cause| self.error(file.span(), format!("{field}.file"), cause);
        let bytes = self.source.read(relative).map_err(|error| {
            at_file(SceneErrorCause::Io {
                path: shown.clone(),
                error,
            })
        })?;
        let text = String::from_utf8(bytes).map_err(|_| {
            at_file(SceneErrorCause::Geometry(GeometryError::Parse {
                path: shown.clone(),
                line: None,
                message: "not UTF-8 text".into(),
            }))
        })?;
        let patches =
            bezier::parse_bpt(&text, &shown).map_err(|e| at_file(SceneErrorCause::Geometry(e)))?;
        let resolution = match &o.resolution {
            Some(r) if !(1..=MAX_BEZIER_RESOLUTION).contains(r.get_ref()) => {
                return Err(self.invalid(
                    r.span(),
                    format!("{field}.resolution"),
                    format!("resolution must be in 1..={MAX_BEZIER_RESOLUTION}"),
                ))
            }
            Some(r) => *r.get_ref(),
            None => DEFAULT_BEZIER_RESOLUTION,
        };
        let t = bezier::tessellate(&patches, resolution, &shown)
            .map_err(|e| at_file(SceneErrorCause::Geometry(e)))?;
        Ok(Mesh {
            name: name.to_string(),
            positions: t.positions,
            normals: Some(t.normals),
            triangles: t.triangles,
            material,
        })
    }

    /// Scale, then rotate about x, y, z (degrees, in that order), then translate.
    fn transform(&self, field: &str, o: &ObjectDef) -> Result<DAffine3> {
        self.transform_keys(field, &o.scale, &o.rotate, &o.translate)
    }

    /// The affine map of a table's `scale`, `rotate` (degrees about x, y,
    /// z in that order) and `translate` keys.
    pub(super) fn transform_keys(
        &self,
        field: &str,
        scale: &Option<Spanned<ScaleDef>>,
        rotate: &Option<Spanned<Vec3>>,
        translate: &Option<Spanned<Vec3>>,
    ) -> Result<DAffine3> {
        let scale = match scale {
            Some(s) => {
                let v = match *s.get_ref() {
                    ScaleDef::Uniform(k) => DVec3::splat(k),
                    ScaleDef::Axes(a) => DVec3::from_array(a),
                };
                if !v.is_finite() || v.cmpeq(DVec3::ZERO).any() {
                    return Err(self.invalid(
                        s.span(),
                        format!("{field}.scale"),
                        "scale must be finite and non-zero",
                    ));
                }
                v
            }
            None => DVec3::ONE,
        };
        let degrees = match rotate {
            Some(r) => self.finite(&format!("{field}.rotate"), r)?,
            None => DVec3::ZERO,
        };
        let translate = match translate {
            Some(t) => self.finite(&format!("{field}.translate"), t)?,
            None => DVec3::ZERO,
        };
        let r = degrees * (PI / 180.0);
        let rotation = DQuat::from_euler(EulerRot::ZYX, r.z, r.y, r.x);
        Ok(DAffine3::from_scale_rotation_translation(
            scale, rotation, translate,
        ))
    }
}

fn object_fields(o: &ObjectDef) -> Vec<(&'static str, Range<usize>)> {
    [
        span_of("origin", &o.origin),
        span_of("edge_u", &o.edge_u),
        span_of("edge_v", &o.edge_v),
        span_of("min", &o.min),
        span_of("max", &o.max),
        span_of("vertices", &o.vertices),
        span_of("file", &o.file),
        span_of("smooth", &o.smooth),
        span_of("resolution", &o.resolution),
    ]
    .into_iter()
    .flatten()
    .collect()
}

fn allowed_object_fields(kind: ObjectKind) -> &'static [&'static str] {
    match kind {
        ObjectKind::Quad => &["origin", "edge_u", "edge_v"],
        ObjectKind::Box => &["min", "max"],
        ObjectKind::Polygon => &["vertices"],
        ObjectKind::Mesh => &["file", "smooth"],
        ObjectKind::Bezier => &["file", "smooth", "resolution"],
    }
}
