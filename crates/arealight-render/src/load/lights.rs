//! `[[lights]]`: polygon, quad and star outlines, validated and
//! triangulated by the kernel ([`arealight::PolygonLight`]).

use std::ops::Range;

use arealight::PolygonLight;
use glam::DVec3;
use toml::Spanned;

use super::loader::{span_of, Loader, Result};
use crate::error::{SceneError, SceneErrorCause};
use crate::format::{LightDef, LightKind, Vec3};
use crate::light::Light;
use crate::primitives::{quad_outline, star_outline, StarShape};

/// Most tips of a star light. Its outline has twice as many vertices,
/// each an edge of every kernel evaluation; far more is a typing error
/// (that would allocate without bound), not a luminaire.
pub const MAX_STAR_POINTS: u32 = 512;

/// The keys every `[[lights]]` entry shares, checked.
pub(super) struct LightKeys {
    pub kind: LightKind,
    pub radiance: DVec3,
    pub name: String,
    pub visible: bool,
}

impl Loader<'_> {
    /// The keys every light type shares, checked: its type, the fields
    /// that type allows, a finite non-negative radiance, its name (the
    /// field path when unnamed) and whether the camera sees it.
    pub(super) fn light_keys(&self, field: &str, def: &Spanned<LightDef>) -> Result<LightKeys> {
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
        Ok(LightKeys {
            kind,
            radiance,
            name: l
                .name
                .as_ref()
                .map_or_else(|| field.to_string(), |n| n.get_ref().clone()),
            visible: l.visible.unwrap_or(true),
        })
    }

    pub(super) fn light(&self, field: &str, def: &Spanned<LightDef>) -> Result<Light> {
        let LightKeys {
            kind,
            radiance,
            name,
            visible,
        } = self.light_keys(field, def)?;
        let (vertices, span, vertex_field) = self.light_outline(field, def, kind)?;
        // The kernel validates the outline (finite, planar, non-zero
        // area, simple) and triangulates it once for ray casting and the
        // sampling baselines alike.
        let polygon = PolygonLight::new(vertices)
            .map_err(|e| self.error(span, vertex_field, SceneErrorCause::Light(e)))?;
        Ok(Light {
            name,
            polygon,
            radiance,
            visible,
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
                    quad_outline(o, u, v).to_vec(),
                    def.span(),
                    field.to_string(),
                ))
            }
            LightKind::Star => self.star(field, def, &missing),
            // Shape lights are loaded by `shapes.rs`, never as outlines.
            LightKind::Box
            | LightKind::Mesh
            | LightKind::Sphere
            | LightKind::Disk
            | LightKind::Cylinder => Err(self.invalid(
                def.span(),
                field.to_string(),
                format!("light type {kind:?} has no single outline"),
            )),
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
        let points = l.points.as_ref().ok_or_else(|| missing("points"))?;
        if !(2..=MAX_STAR_POINTS).contains(points.get_ref()) {
            return Err(self.invalid(
                points.span(),
                format!("{field}.points"),
                format!("a star needs 2 to {MAX_STAR_POINTS} points"),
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
        let vertices = star_outline(&StarShape {
            center,
            normal,
            toward: a,
            points: *points.get_ref(),
            outer_radius: ro,
            inner_radius: ri,
        });
        Ok((vertices, def.span(), field.to_string()))
    }
}

pub(super) fn light_fields(l: &LightDef) -> Vec<(&'static str, Range<usize>)> {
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
        span_of("radius", &l.radius),
        span_of("p0", &l.p0),
        span_of("p1", &l.p1),
        span_of("caps", &l.caps),
        span_of("min", &l.min),
        span_of("max", &l.max),
        span_of("file", &l.file),
        span_of("closed", &l.closed),
        span_of("tolerance", &l.tolerance),
        span_of("segments", &l.segments),
        span_of("scale", &l.scale),
        span_of("rotate", &l.rotate),
        span_of("translate", &l.translate),
    ]
    .into_iter()
    .flatten()
    .collect()
}

pub(super) fn allowed_light_fields(kind: LightKind) -> &'static [&'static str] {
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
        LightKind::Box => &["min", "max", "scale", "rotate", "translate"],
        LightKind::Mesh => &["file", "closed", "scale", "rotate", "translate"],
        LightKind::Sphere => &["center", "radius", "tolerance", "segments"],
        LightKind::Disk => &["center", "normal", "radius", "tolerance", "segments"],
        LightKind::Cylinder => &["p0", "p1", "radius", "caps", "tolerance", "segments"],
    }
}
