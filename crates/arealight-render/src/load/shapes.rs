//! `[[lights]]` of the shape types (`box`, `mesh`, `sphere`, `disk`,
//! `cylinder`), validated by the kernel ([`arealight::ShapeLight`]).

use std::collections::HashMap;
use std::path::Path;

use arealight::{
    ConvexPolyhedron, CylinderLight, DiskLight, MeshLight, Resolution, ShapeLight, SphereLight,
};
use glam::DVec3;
use toml::Spanned;

use super::lights::LightKeys;
use super::{Loader, Result};
use crate::error::{GeometryError, SceneErrorCause};
use crate::format::{LightDef, LightKind, Vec3};
use crate::obj;
use crate::shape_light::{DisplayMesh, ShapeLamp};

impl Loader<'_> {
    pub(super) fn shape_light(&self, field: &str, def: &Spanned<LightDef>) -> Result<ShapeLamp> {
        let LightKeys {
            kind,
            radiance,
            name,
            visible,
        } = self.light_keys(field, def)?;
        debug_assert!(kind.is_shape());
        let shape = self.shape(field, def, kind)?;
        Ok(ShapeLamp {
            name,
            display: DisplayMesh::of(&shape),
            shape,
            radiance,
            visible,
        })
    }

    fn shape(&self, field: &str, def: &Spanned<LightDef>, kind: LightKind) -> Result<ShapeLight> {
        let l = def.get_ref();
        let missing = |f: &str| {
            self.invalid(
                def.span(),
                format!("{field}.{f}"),
                format!("missing field `{f}` for light type {kind:?}"),
            )
        };
        let vec3 = |f: &str, v: &Option<Spanned<Vec3>>| -> Result<DVec3> {
            self.finite(
                &format!("{field}.{f}"),
                v.as_ref().ok_or_else(|| missing(f))?,
            )
        };
        let radius = || {
            l.radius
                .as_ref()
                .map(|r| *r.get_ref())
                .ok_or_else(|| missing("radius"))
        };
        // The kernel's errors name the field (`radius`, `normal`, `p1`,
        // `tolerance`, ...); the whole table is the span to show.
        let kernel_error = |e: arealight::Error| {
            let named = match &e {
                arealight::Error::InvalidParameter { what, .. } => format!("{field}.{what}"),
                arealight::Error::NonFinite { what, .. }
                | arealight::Error::ZeroLength { what } => {
                    format!("{field}.{what}")
                }
                _ => field.to_string(),
            };
            self.error(def.span(), named, SceneErrorCause::Light(e))
        };
        let resolution = || {
            Resolution::from_keys(
                l.tolerance.as_ref().map(|t| *t.get_ref()),
                l.segments.as_ref().map(|s| *s.get_ref()),
            )
            .map_err(kernel_error)
        };
        let shape = match kind {
            LightKind::Sphere => ShapeLight::Sphere(
                SphereLight::new(vec3("center", &l.center)?, radius()?, resolution()?)
                    .map_err(kernel_error)?,
            ),
            LightKind::Disk => ShapeLight::Disk(
                DiskLight::new(
                    vec3("center", &l.center)?,
                    vec3("normal", &l.normal)?,
                    radius()?,
                    resolution()?,
                )
                .map_err(kernel_error)?,
            ),
            LightKind::Cylinder => ShapeLight::Cylinder(
                CylinderLight::new(
                    vec3("p0", &l.p0)?,
                    vec3("p1", &l.p1)?,
                    radius()?,
                    l.caps.as_ref().is_none_or(|c| *c.get_ref()),
                    resolution()?,
                )
                .map_err(kernel_error)?,
            ),
            LightKind::Box => {
                let transform = self.transform_keys(field, &l.scale, &l.rotate, &l.translate)?;
                let solid = ConvexPolyhedron::cuboid(vec3("min", &l.min)?, vec3("max", &l.max)?)
                    .and_then(|b| b.transformed(|v| transform.transform_point3(v)))
                    .map_err(kernel_error)?;
                ShapeLight::Polyhedron(solid)
            }
            LightKind::Mesh => self.mesh_light(field, def)?,
            LightKind::Polygon | LightKind::Quad | LightKind::Star => {
                unreachable!("polygon lights are loaded by lights.rs")
            }
        };
        Ok(shape)
    }

    /// An OBJ mesh light, vertices welded where their positions coincide,
    /// transformed by the table's keys: a closed convex polyhedron by its
    /// silhouette, any other closed polyhedron or (`closed = false`) open
    /// mesh face by face ([`arealight::MeshLight`]).
    fn mesh_light(&self, field: &str, def: &Spanned<LightDef>) -> Result<ShapeLight> {
        let l = def.get_ref();
        let file = l.file.as_ref().ok_or_else(|| {
            self.invalid(
                def.span(),
                format!("{field}.file"),
                "missing field `file` for light type Mesh",
            )
        })?;
        let relative = Path::new(file.get_ref());
        let models = obj::load_obj(self.source, relative)
            .map_err(|cause| self.error(file.span(), format!("{field}.file"), cause))?;
        if models.is_empty() {
            let cause = SceneErrorCause::Geometry(GeometryError::Empty {
                path: self.source.display_path(relative),
            });
            return Err(self.error(file.span(), format!("{field}.file"), cause));
        }
        let transform = self.transform_keys(field, &l.scale, &l.rotate, &l.translate)?;
        let mut vertices = Vec::new();
        let mut index: HashMap<[u64; 3], usize> = HashMap::new();
        let mut faces = Vec::new();
        for model in &models {
            for tri in &model.triangles {
                let face = tri
                    .iter()
                    .map(|&i| {
                        let p = model.positions[i as usize];
                        *index
                            .entry(p.to_array().map(f64::to_bits))
                            .or_insert_with(|| {
                                vertices.push(transform.transform_point3(p));
                                vertices.len() - 1
                            })
                    })
                    .collect::<Vec<_>>();
                faces.push(face);
            }
        }
        let closed = l.closed.as_ref().is_none_or(|c| *c.get_ref());
        if closed {
            if let Ok(solid) = ConvexPolyhedron::new(vertices.clone(), &faces) {
                return Ok(ShapeLight::Polyhedron(solid));
            }
        }
        MeshLight::new(vertices, &faces, closed)
            .map(ShapeLight::Mesh)
            .map_err(|e| {
                let hint = if closed {
                    " (a mesh light is a closed polyhedron unless `closed = false`)"
                } else {
                    ""
                };
                self.invalid(
                    file.span(),
                    format!("{field}.file"),
                    format!("{}: {e}{hint}", file.get_ref()),
                )
            })
    }
}
