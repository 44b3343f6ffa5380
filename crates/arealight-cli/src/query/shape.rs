//! Queries whose `"light"` is an object with a scene file's shape keys:
//! `{"type":"sphere","center":[0,0,2],"radius":0.3,"tolerance":1e-6}`,
//! `disk` (`center`, `normal`, `radius`), `cylinder` (`p0`, `p1`,
//! `radius`, `caps`), `box` (`min`, `max`). Curved shapes take `tolerance`
//! or `segments`, not both. `occluders` (triangles) shadow them exactly
//! ([`arealight::ShapeLight::shade_occluded`]).

use arealight::{
    weld_triangles, ConvexPolyhedron, CylinderLight, DVec3, DiskLight, Resolution, ShadingPoint,
    ShapeLight, SphereLight,
};
use serde::Deserialize;
use serde_json::json;

use arealight_query::Kernels;

/// A query line with a shape light.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ShapeQuery {
    point: [f64; 3],
    normal: [f64; 3],
    view: [f64; 3],
    light: ShapeKeys,
    exponent: f64,
    #[serde(default)]
    method: Option<String>,
    #[serde(default)]
    tolerance: Option<f64>,
    /// Occluding triangles, either orientation: D and S over the part of
    /// the light they leave visible.
    #[serde(default)]
    occluders: Option<Vec<[[f64; 3]; 3]>>,
}

/// The shape light's keys, as in a scene file's `[[lights]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ShapeKeys {
    #[serde(rename = "type")]
    kind: String,
    center: Option<[f64; 3]>,
    radius: Option<f64>,
    normal: Option<[f64; 3]>,
    p0: Option<[f64; 3]>,
    p1: Option<[f64; 3]>,
    caps: Option<bool>,
    min: Option<[f64; 3]>,
    max: Option<[f64; 3]>,
    tolerance: Option<f64>,
    segments: Option<i64>,
}

/// True when the line's `"light"` is an object (a shape), not a list of
/// points.
pub(super) fn is_shape(line: &str) -> bool {
    serde_json::from_str::<serde_json::Value>(line)
        .is_ok_and(|v| v.get("light").is_some_and(serde_json::Value::is_object))
}

/// The reply to a shape query, or the reason it failed.
pub(super) fn answer(line: &str, kernels: &mut Kernels) -> Result<serde_json::Value, String> {
    let query: ShapeQuery =
        serde_json::from_str(line).map_err(|e| format!("invalid query: {e}"))?;
    let light = shape(&query.light).map_err(|e| format!("light ({}): {e}", query.light.kind))?;
    // The kernel's tolerance; the shape's is inside `light`.
    let method = arealight_query::method_from(query.method.as_deref(), query.tolerance)?;
    let point = ShadingPoint::new(
        DVec3::from(query.point),
        DVec3::from(query.normal),
        DVec3::from(query.view),
    )
    .map_err(|e| e.to_string())?;
    let kernel = kernels
        .get(query.exponent, method)
        .map_err(|e| e.to_string())?;
    let shading = match &query.occluders {
        None => light.shade(kernel, &point),
        Some(triangles) => {
            let triangles: Vec<[DVec3; 3]> = triangles.iter().map(|t| t.map(DVec3::from)).collect();
            let occluders = weld_triangles(&triangles).map_err(|e| format!("occluders: {e}"))?;
            light
                .shade_occluded(kernel, &point, &occluders)
                .map_err(|e| format!("occluders: {e}"))?
                .shading
        }
    };
    Ok(json!({ "diffuse": shading.diffuse, "specular": shading.specular }))
}

/// The light from its keys; every missing or extra key is named.
fn shape(keys: &ShapeKeys) -> Result<ShapeLight, String> {
    let allowed: &[&str] = match keys.kind.as_str() {
        "sphere" => &["center", "radius"],
        "disk" => &["center", "normal", "radius"],
        "cylinder" => &["p0", "p1", "radius", "caps"],
        "box" => &["min", "max"],
        other => {
            return Err(format!(
            "unknown light type {other:?}; expected \"sphere\", \"disk\", \"cylinder\" or \"box\""
        ))
        }
    };
    let given = [
        ("center", keys.center.is_some()),
        ("radius", keys.radius.is_some()),
        ("normal", keys.normal.is_some()),
        ("p0", keys.p0.is_some()),
        ("p1", keys.p1.is_some()),
        ("caps", keys.caps.is_some()),
        ("min", keys.min.is_some()),
        ("max", keys.max.is_some()),
    ];
    if let Some((extra, _)) = given.iter().find(|(k, set)| *set && !allowed.contains(k)) {
        return Err(format!("`{extra}` does not apply to a {}", keys.kind));
    }
    let curved = keys.kind != "box";
    if !curved && (keys.tolerance.is_some() || keys.segments.is_some()) {
        return Err("a box is exact: `tolerance` and `segments` do not apply".into());
    }
    let need = |name: &str, v: Option<[f64; 3]>| {
        v.map(DVec3::from)
            .ok_or_else(|| format!("missing `{name}`"))
    };
    let radius = || keys.radius.ok_or_else(|| "missing `radius`".to_string());
    let resolution =
        || Resolution::from_keys(keys.tolerance, keys.segments).map_err(|e| e.to_string());
    let light = match keys.kind.as_str() {
        "sphere" => ShapeLight::Sphere(
            SphereLight::new(need("center", keys.center)?, radius()?, resolution()?)
                .map_err(|e| e.to_string())?,
        ),
        "disk" => ShapeLight::Disk(
            DiskLight::new(
                need("center", keys.center)?,
                need("normal", keys.normal)?,
                radius()?,
                resolution()?,
            )
            .map_err(|e| e.to_string())?,
        ),
        "cylinder" => ShapeLight::Cylinder(
            CylinderLight::new(
                need("p0", keys.p0)?,
                need("p1", keys.p1)?,
                radius()?,
                keys.caps.unwrap_or(true),
                resolution()?,
            )
            .map_err(|e| e.to_string())?,
        ),
        _ => ShapeLight::Polyhedron(
            ConvexPolyhedron::cuboid(need("min", keys.min)?, need("max", keys.max)?)
                .map_err(|e| e.to_string())?,
        ),
    };
    Ok(light)
}
