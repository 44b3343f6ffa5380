//! Turning a scene file's TOML tables into a validated [`Scene`].

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::ops::Range;
use std::path::{Path, PathBuf};

use arealight::{PolygonLight, MAX_EXPONENT};
use glam::{DAffine3, DQuat, DVec3, EulerRot};
use toml::Spanned;

use crate::bezier;
use crate::camera::Camera;
use crate::error::{Location, SceneError, SceneErrorCause};
use crate::format::{
    CameraDef, LightDef, LightKind, MaterialDef, ObjectDef, ObjectKind, ScaleDef, SceneFile, Vec3,
};
use crate::mesh::Mesh;
use crate::obj::{self, MtlMaterial};
use crate::primitives::{cuboid, quad, triangulate_polygon, Triangulated};
use crate::scene::{Light, Material, Resolution, Scene, SceneDefaults};
use crate::source::FileSource;

/// Tolerance on `k_d + k_s = 1`: the values are typed by hand, so only
/// rounding of decimal fractions (≈1e-16) is forgiven.
pub const ENERGY_SUM_TOLERANCE: f64 = 1e-9;

/// Largest accepted image side in pixels (keeps buffers below a few GiB).
pub const MAX_IMAGE_SIDE: u32 = 16384;

/// Default tessellation of Bézier patches (quads per patch side).
pub const DEFAULT_BEZIER_RESOLUTION: u32 = 8;

/// Largest accepted Bézier resolution (quads per patch side).
pub const MAX_BEZIER_RESOLUTION: u32 = 256;

/// Everything needed to report errors against the scene text.
struct Loader<'a> {
    file: &'a Path,
    text: &'a str,
    source: &'a dyn FileSource,
}

type Result<T> = std::result::Result<T, SceneError>;

pub(crate) fn load(text: &str, file: &Path, source: &dyn FileSource) -> Result<Scene> {
    let loader = Loader { file, text, source };
    let parsed: SceneFile = toml::from_str(text).map_err(|e| loader.syntax_error(&e))?;
    loader.build(parsed)
}

impl Loader<'_> {
    fn error(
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

    fn invalid(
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

    fn build(&self, file: SceneFile) -> Result<Scene> {
        let (camera, resolution) = self.camera(file.camera.get_ref())?;
        let defaults = self.defaults(&file)?;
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
        let lights = file
            .lights
            .iter()
            .enumerate()
            .map(|(index, def)| self.light(&format!("lights[{index}]"), def))
            .collect::<Result<Vec<_>>>()?;
        Ok(Scene {
            file: self.file.to_path_buf(),
            camera,
            resolution,
            defaults,
            materials,
            meshes,
            lights,
        })
    }

    fn finite(&self, field: &str, v: &Spanned<Vec3>) -> Result<DVec3> {
        let d = DVec3::from_array(*v.get_ref());
        if d.is_finite() {
            Ok(d)
        } else {
            Err(self.invalid(v.span(), field, format!("{:?} is not finite", v.get_ref())))
        }
    }

    fn camera(&self, def: &CameraDef) -> Result<(Camera, Resolution)> {
        let position = self.finite("camera.position", &def.position)?;
        let look_at = self.finite("camera.look_at", &def.look_at)?;
        let up = match &def.up {
            Some(up) => self.finite("camera.up", up)?,
            None => DVec3::Y,
        };
        let fov = *def.vertical_fov.get_ref();
        let camera = Camera::new(position, look_at, up, fov).map_err(|e| {
            let (span, field) = match e {
                crate::camera::CameraError::BadFov(_) => {
                    (def.vertical_fov.span(), "camera.vertical_fov")
                }
                crate::camera::CameraError::BadUp => (
                    def.up.as_ref().map_or(def.look_at.span(), Spanned::span),
                    "camera.up",
                ),
                _ => (def.look_at.span(), "camera.look_at"),
            };
            self.invalid(span, field, e.to_string())
        })?;
        let [width, height] = *def.resolution.get_ref();
        let resolution = check_resolution(width, height)
            .map_err(|message| self.invalid(def.resolution.span(), "camera.resolution", message))?;
        Ok((camera, resolution))
    }

    fn defaults(&self, file: &SceneFile) -> Result<SceneDefaults> {
        let Some(render) = &file.render else {
            return Ok(SceneDefaults::default());
        };
        if let Some(spp) = &render.spp {
            if *spp.get_ref() == 0 {
                return Err(self.invalid(
                    spp.span(),
                    "render.spp",
                    "samples per pixel must be at least 1",
                ));
            }
        }
        if let Some(exposure) = &render.exposure {
            if !exposure.get_ref().is_finite() {
                return Err(self.invalid(
                    exposure.span(),
                    "render.exposure",
                    "exposure must be finite",
                ));
            }
        }
        let shadows = match &render.shadows {
            Some(text) => Some(
                text.get_ref()
                    .parse::<crate::shadow::ShadowMode>()
                    .map_err(|reason| self.invalid(text.span(), "render.shadows", reason))?,
            ),
            None => None,
        };
        Ok(SceneDefaults {
            spp: render.spp.as_ref().map(|s| *s.get_ref()),
            exposure: render.exposure.as_ref().map(|e| *e.get_ref()),
            shadows,
        })
    }

    /// Tanaka–Takahashi 1991, eq. 9–11: `k_d + k_s = 1` keeps the
    /// normalised model energy-conserving.
    fn material(&self, name: &str, def: &Spanned<MaterialDef>) -> Result<Material> {
        let field = |f: &str| format!("materials.{name}.{f}");
        let m = def.get_ref();
        let reflectance = |f: &str, v: &Spanned<Vec3>| -> Result<DVec3> {
            let d = self.finite(&field(f), v)?;
            if d.min_element() < 0.0 || d.max_element() > 1.0 {
                return Err(self.invalid(
                    v.span(),
                    field(f),
                    format!("reflectance {:?} must lie in [0, 1]", v.get_ref()),
                ));
            }
            Ok(d)
        };
        let diffuse = reflectance("diffuse", &m.diffuse)?;
        let specular = match &m.specular {
            Some(s) => reflectance("specular", s)?,
            None => DVec3::ONE,
        };
        let fraction = |f: &str, v: &Spanned<f64>| -> Result<f64> {
            let x = *v.get_ref();
            if (0.0..=1.0).contains(&x) {
                Ok(x)
            } else {
                Err(self.invalid(v.span(), field(f), format!("{f} = {x} must lie in [0, 1]")))
            }
        };
        let (kd, ks) = match (&m.kd, &m.ks) {
            (Some(kd), Some(ks)) => {
                let (d, s) = (fraction("kd", kd)?, fraction("ks", ks)?);
                if (d + s - 1.0).abs() > ENERGY_SUM_TOLERANCE {
                    return Err(self.invalid(
                        kd.span().start..ks.span().end,
                        field("kd"),
                        format!("kd + ks = {} but the paper's model needs kd + ks = 1 (give one and the other follows)", d + s),
                    ));
                }
                (d, s)
            }
            (Some(kd), None) => fraction("kd", kd).map(|d| (d, 1.0 - d))?,
            (None, Some(ks)) => fraction("ks", ks).map(|s| (1.0 - s, s))?,
            (None, None) => (1.0, 0.0),
        };
        let exponent = match &m.exponent {
            Some(n) => {
                let x = *n.get_ref();
                if !(0.0..=MAX_EXPONENT).contains(&x) {
                    return Err(self.invalid(
                        n.span(),
                        field("exponent"),
                        format!("exponent {x} must lie in [0, {MAX_EXPONENT}]"),
                    ));
                }
                x
            }
            None => 1.0,
        };
        Ok(Material {
            name: name.to_string(),
            diffuse,
            specular,
            kd,
            ks,
            exponent,
        })
    }

    fn object(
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
        // Planarity and area are checked by the same rules as lights.
        PolygonLight::new(points.clone()).map_err(|e| {
            self.error(
                vertices.span(),
                format!("{field}.vertices"),
                SceneErrorCause::Light(e),
            )
        })?;
        let triangles = triangulate_polygon(&points).map_err(|e| {
            self.invalid(vertices.span(), format!("{field}.vertices"), e.to_string())
        })?;
        Ok(Mesh {
            name: name.to_string(),
            positions: points,
            normals: None,
            triangles,
            material,
        })
    }

    fn points(&self, field: &str, v: &Spanned<Vec<Vec3>>) -> Result<Vec<DVec3>> {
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
            let cause = SceneErrorCause::Geometry(crate::error::GeometryError::Empty {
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
            at_file(SceneErrorCause::Geometry(
                crate::error::GeometryError::Parse {
                    path: shown.clone(),
                    line: None,
                    message: "not UTF-8 text".into(),
                },
            ))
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
        let scale = match &o.scale {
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
        let degrees = match &o.rotate {
            Some(r) => self.finite(&format!("{field}.rotate"), r)?,
            None => DVec3::ZERO,
        };
        let translate = match &o.translate {
            Some(t) => self.finite(&format!("{field}.translate"), t)?,
            None => DVec3::ZERO,
        };
        let r = degrees * (PI / 180.0);
        let rotation = DQuat::from_euler(EulerRot::ZYX, r.z, r.y, r.x);
        Ok(DAffine3::from_scale_rotation_translation(
            scale, rotation, translate,
        ))
    }

    fn light(&self, field: &str, def: &Spanned<LightDef>) -> Result<Light> {
        let l = def.get_ref();
        let kind = l.kind.as_ref().map_or(LightKind::Polygon, |k| *k.get_ref());
        self.check_fields(
            field,
            &format!("{kind:?}").to_lowercase(),
            &light_fields(l),
            allowed_light_fields(kind),
        )?;
        let radiance = self.finite(&format!("{field}.radiance"), &l.radiance)?;
        if radiance.min_element() < 0.0 {
            return Err(self.invalid(
                l.radiance.span(),
                format!("{field}.radiance"),
                "radiance must not be negative",
            ));
        }
        let (vertices, span, vertex_field) = self.light_outline(field, def, kind)?;
        let polygon = PolygonLight::new(vertices).map_err(|e| {
            self.error(
                span.clone(),
                vertex_field.clone(),
                SceneErrorCause::Light(e),
            )
        })?;
        let triangles = triangulate_polygon(polygon.vertices())
            .map_err(|e| self.invalid(span, vertex_field, e.to_string()))?;
        Ok(Light {
            name: l
                .name
                .as_ref()
                .map_or_else(|| field.to_string(), |n| n.get_ref().clone()),
            polygon,
            radiance,
            visible: l.visible.unwrap_or(true),
            triangles,
        })
    }

    /// The light's vertices (counter-clockwise seen from its front), with
    /// the span and field to blame if the kernel rejects them.
    fn light_outline(
        &self,
        field: &str,
        def: &Spanned<LightDef>,
        kind: LightKind,
    ) -> Result<(Vec<DVec3>, Range<usize>, String)> {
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
        match kind {
            LightKind::Polygon => {
                let v = l.vertices.as_ref().ok_or_else(|| missing("vertices"))?;
                Ok((
                    self.points(&format!("{field}.vertices"), v)?,
                    v.span(),
                    format!("{field}.vertices"),
                ))
            }
            LightKind::Quad => {
                let (o, u, v) = (
                    vec3("origin", &l.origin)?,
                    vec3("edge_u", &l.edge_u)?,
                    vec3("edge_v", &l.edge_v)?,
                );
                Ok((
                    vec![o, o + u, o + u + v, o + v],
                    def.span(),
                    field.to_string(),
                ))
            }
            LightKind::Star => self.star(field, def, &missing),
        }
    }

    /// A star polygon: `points` tips on a circle of `outer_radius`, inner
    /// corners on `inner_radius`, centred at `center` in the plane normal
    /// to `normal` (its front), the first tip toward `toward`.
    fn star(
        &self,
        field: &str,
        def: &Spanned<LightDef>,
        missing: &dyn Fn(&str) -> SceneError,
    ) -> Result<(Vec<DVec3>, Range<usize>, String)> {
        let l = def.get_ref();
        let vec3 = |f: &str, v: &Option<Spanned<Vec3>>| -> Result<DVec3> {
            self.finite(
                &format!("{field}.{f}"),
                v.as_ref().ok_or_else(|| missing(f))?,
            )
        };
        let center = vec3("center", &l.center)?;
        let normal = vec3("normal", &l.normal)?.try_normalize().ok_or_else(|| {
            self.invalid(
                def.span(),
                format!("{field}.normal"),
                "normal must be non-zero",
            )
        })?;
        let toward = match &l.toward {
            Some(t) => self.finite(&format!("{field}.toward"), t)?,
            None => normal.any_orthonormal_vector(),
        };
        let a = (toward - toward.dot(normal) * normal)
            .try_normalize()
            .ok_or_else(|| {
                self.invalid(
                    def.span(),
                    format!("{field}.toward"),
                    "toward must not be parallel to normal",
                )
            })?;
        let b = normal.cross(a);
        let points = l.points.as_ref().ok_or_else(|| missing("points"))?;
        if *points.get_ref() < 2 {
            return Err(self.invalid(
                points.span(),
                format!("{field}.points"),
                "a star needs at least 2 points",
            ));
        }
        let outer = l
            .outer_radius
            .as_ref()
            .ok_or_else(|| missing("outer_radius"))?;
        let inner = l
            .inner_radius
            .as_ref()
            .ok_or_else(|| missing("inner_radius"))?;
        let (ro, ri) = (*outer.get_ref(), *inner.get_ref());
        if !(ri > 0.0 && ro > ri && ro.is_finite()) {
            return Err(self.invalid(
                inner.span(),
                format!("{field}.inner_radius"),
                "need 0 < inner_radius < outer_radius",
            ));
        }
        let n = *points.get_ref() as usize;
        // (a, b, normal) is right-handed, so increasing angle runs
        // counter-clockwise seen from the front.
        let vertices = (0..2 * n)
            .map(|k| {
                let r = if k % 2 == 0 { ro } else { ri };
                let angle = k as f64 * PI / n as f64;
                center + r * (angle.cos() * a + angle.sin() * b)
            })
            .collect();
        Ok((vertices, def.span(), field.to_string()))
    }

    /// Rejects fields that do not apply to the entry's type.
    fn check_fields(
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

fn check_resolution(width: u32, height: u32) -> std::result::Result<Resolution, String> {
    if width == 0 || height == 0 {
        return Err(format!("image size {width}x{height} has no pixels"));
    }
    if width > MAX_IMAGE_SIDE || height > MAX_IMAGE_SIDE {
        return Err(format!(
            "image size {width}x{height} exceeds {MAX_IMAGE_SIDE} pixels per side"
        ));
    }
    Ok(Resolution { width, height })
}

/// Validates an image size (zero or oversized sides are rejected).
pub fn resolution(width: u32, height: u32) -> std::result::Result<Resolution, String> {
    check_resolution(width, height)
}

/// The paper's model from an MTL material: `k_d R_d = Kd` and
/// `k_s R_s = Ks`, split by their largest components; `n = Ns`.
fn mtl_to_material(file: &str, m: &MtlMaterial) -> Material {
    let (sd, ss) = (m.kd.max_element().max(0.0), m.ks.max_element().max(0.0));
    let total = sd + ss;
    if total > 1.0 {
        log::warn!(
            "{file}: MTL material {:?} reflects more than it receives (max Kd + max Ks = {total})",
            m.name
        );
    }
    let (kd, ks) = if total > 0.0 {
        (sd / total, ss / total)
    } else {
        (1.0, 0.0)
    };
    Material {
        name: format!("{file}:{}", m.name),
        diffuse: if kd > 0.0 { m.kd / kd } else { DVec3::ZERO },
        specular: if ks > 0.0 { m.ks / ks } else { DVec3::ONE },
        kd,
        ks,
        exponent: m.ns.clamp(0.0, MAX_EXPONENT),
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

fn span_of<T>(name: &'static str, v: &Option<Spanned<T>>) -> Option<(&'static str, Range<usize>)> {
    v.as_ref().map(|v| (name, v.span()))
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

fn light_fields(l: &LightDef) -> Vec<(&'static str, Range<usize>)> {
    [
        span_of("vertices", &l.vertices),
        span_of("origin", &l.origin),
        span_of("edge_u", &l.edge_u),
        span_of("edge_v", &l.edge_v),
        span_of("center", &l.center),
        span_of("normal", &l.normal),
        span_of("toward", &l.toward),
        span_of("points", &l.points),
        span_of("outer_radius", &l.outer_radius),
        span_of("inner_radius", &l.inner_radius),
    ]
    .into_iter()
    .flatten()
    .collect()
}

fn allowed_light_fields(kind: LightKind) -> &'static [&'static str] {
    match kind {
        LightKind::Polygon => &["vertices"],
        LightKind::Quad => &["origin", "edge_u", "edge_v"],
        LightKind::Star => &[
            "center",
            "normal",
            "toward",
            "points",
            "outer_radius",
            "inner_radius",
        ],
    }
}
