//! One `arealight query` object, answered by the kernel: the schema shared
//! by the command line (`arealight query`, which adds shape lights) and the
//! browser page (`window.arealight.shade`).
//!
//! The schema is the command line's (`arealight query --help`): `point`,
//! `normal`, `view`, `light` (one outline, or a list of contours: outer
//! boundaries, then holes), `exponent`, and optional `method` (default
//! `chebyshev`), `tolerance` (Chebyshev and auto only) and `occluders`
//! (triangles; D and S over the part of the light they leave visible).
//! Shape lights given as objects are not answered here. The reply is
//! `{"diffuse":D,"specular":S}` or `{"error":"..."}`, with the same
//! messages as the command line's minus its `line N: ` prefix.

use std::collections::HashMap;

use arealight::{DVec3, Kernel, Method, PolygonLight, Region, Shading, ShadingPoint};
use serde::Deserialize;
use serde_json::json;

/// Kernels kept at most; a page sending queries at ever new exponents
/// starts over rather than growing without bound (a Chebyshev table is
/// tens of kilobytes).
pub const MAX_CACHED_KERNELS: usize = 32;

/// One query.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Query {
    point: [f64; 3],
    normal: [f64; 3],
    view: [f64; 3],
    light: Light,
    exponent: f64,
    #[serde(default)]
    method: Option<String>,
    #[serde(default)]
    tolerance: Option<f64>,
    /// Occluding triangles, either orientation.
    #[serde(default)]
    occluders: Option<Vec<[[f64; 3]; 3]>>,
}

/// The `"light"` field: one outline, or a region of several contours.
#[derive(Debug, Deserialize)]
#[serde(
    untagged,
    expecting = "a list of points [[x,y,z],...] (one outline) or a list of \
contours [[[x,y,z],...],...] (outer boundaries, then holes)"
)]
enum Light {
    /// One outline, counter-clockwise seen from the front.
    Outline(Vec<[f64; 3]>),
    /// Contours: outer boundaries counter-clockwise, holes clockwise.
    Contours(Vec<Vec<[f64; 3]>>),
}

impl Light {
    /// The validated region; a single outline is validated as a light.
    fn region(&self) -> Result<Region, arealight::Error> {
        let points = |list: &[[f64; 3]]| list.iter().map(|&v| DVec3::from(v)).collect::<Vec<_>>();
        match self {
            Light::Outline(outline) => Ok(PolygonLight::new(points(outline))?.region().clone()),
            Light::Contours(contours) => Region::new(contours.iter().map(|c| points(c)).collect()),
        }
    }
}

/// Kernels already built, by exponent and method (building a Chebyshev
/// table takes milliseconds; queries usually share a few exponents).
#[derive(Debug, Default)]
pub struct Kernels {
    built: HashMap<(u64, String), Kernel>,
}

impl Kernels {
    /// The kernel for `exponent` and `method`, built on first use. At most
    /// [`MAX_CACHED_KERNELS`] are kept: a caller sending ever new exponents
    /// starts over rather than growing without bound.
    pub fn get(&mut self, exponent: f64, method: Method) -> Result<&Kernel, arealight::Error> {
        let key = (exponent.to_bits(), format!("{method:?}"));
        if !self.built.contains_key(&key) {
            let kernel = Kernel::new(exponent, method)?;
            if self.built.len() >= MAX_CACHED_KERNELS {
                self.built.clear();
            }
            self.built.insert(key.clone(), kernel);
        }
        Ok(&self.built[&key])
    }
}

/// Answers queries, keeping the kernels built for them.
#[derive(Debug, Default)]
pub struct QueryEngine {
    kernels: Kernels,
}

impl QueryEngine {
    /// An engine with no kernels built yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// The kernels built so far, for callers answering other kinds of
    /// query with the same cache.
    pub fn kernels(&mut self) -> &mut Kernels {
        &mut self.kernels
    }

    /// D and S for one query object in JSON, or the reason it was
    /// rejected.
    pub fn shade(&mut self, text: &str) -> Result<Shading, String> {
        let query: Query = serde_json::from_str(text).map_err(|e| format!("invalid query: {e}"))?;
        let method = method_from(query.method.as_deref(), query.tolerance)?;
        let light = query.light.region().map_err(|e| format!("light: {e}"))?;
        let point = ShadingPoint::new(
            DVec3::from(query.point),
            DVec3::from(query.normal),
            DVec3::from(query.view),
        )
        .map_err(|e| e.to_string())?;
        let kernel = self
            .kernels
            .get(query.exponent, method)
            .map_err(|e| e.to_string())?;
        match &query.occluders {
            None => Ok(kernel.shade(&light, &point)),
            Some(triangles) => {
                let triangles: Vec<[DVec3; 3]> =
                    triangles.iter().map(|t| t.map(DVec3::from)).collect();
                kernel
                    .shade_occluded(&light, &point, &triangles)
                    .map_err(|e| format!("occluders: {e}"))
            }
        }
    }

    /// The reply to one query as JSON: `{"diffuse":D,"specular":S}` or
    /// `{"error":"..."}`.
    pub fn reply(&mut self, text: &str) -> String {
        match self.shade(text) {
            Ok(s) => json!({ "diffuse": s.diffuse, "specular": s.specular }),
            Err(message) => json!({ "error": message }),
        }
        .to_string()
    }
}

/// The method from a query's `method` (default `chebyshev`) and
/// `tolerance` keys.
pub fn method_from(name: Option<&str>, tolerance: Option<f64>) -> Result<Method, String> {
    let name = name.unwrap_or("chebyshev");
    let method: Method = name.parse().map_err(|e: arealight::Error| e.to_string())?;
    match (method, tolerance) {
        (Method::Chebyshev { .. }, Some(tolerance)) => Ok(Method::Chebyshev { tolerance }),
        (Method::Auto { .. }, Some(tolerance)) => Ok(Method::Auto { tolerance }),
        (_, None) => Ok(method),
        (other, Some(_)) => Err(format!(
            "\"tolerance\" applies to the chebyshev and auto methods only, not to {other}"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const QUAD: &str = "[[-0.5,-0.5,2],[-0.5,0.5,2],[0.5,0.5,2],[0.5,-0.5,2]]";

    fn query(extra: &str) -> String {
        format!(
            "{{\"point\":[0,0,0],\"normal\":[0,0,1],\"view\":[0.3,0,1],\"light\":{QUAD},\
             \"exponent\":64{extra}}}"
        )
    }

    #[test]
    fn answers_match_the_kernel() {
        let mut engine = QueryEngine::new();
        let light = PolygonLight::new(vec![
            DVec3::new(-0.5, -0.5, 2.0),
            DVec3::new(-0.5, 0.5, 2.0),
            DVec3::new(0.5, 0.5, 2.0),
            DVec3::new(0.5, -0.5, 2.0),
        ])
        .unwrap();
        let point = ShadingPoint::new(DVec3::ZERO, DVec3::Z, DVec3::new(0.3, 0.0, 1.0)).unwrap();
        for (extra, method) in [
            ("", Method::default()),
            (",\"method\":\"exact\"", Method::Exact),
            (",\"method\":\"points:9\"", Method::Points { count: 9 }),
            (
                ",\"method\":\"chebyshev\",\"tolerance\":1e-8",
                Method::Chebyshev { tolerance: 1e-8 },
            ),
        ] {
            let expected = Kernel::new(64.0, method).unwrap().shade(&light, &point);
            assert_eq!(engine.shade(&query(extra)).unwrap(), expected, "{extra}");
        }
    }

    #[test]
    fn bad_queries_are_errors_naming_the_problem() {
        let mut engine = QueryEngine::new();
        for (text, needle) in [
            ("not json".to_string(), "invalid query"),
            (query(",\"colour\":1"), "unknown field"),
            (query(",\"method\":\"simpson\""), "unknown method"),
            (
                query(",\"method\":\"exact\",\"tolerance\":1e-3"),
                "tolerance",
            ),
            (
                query("").replace("\"exponent\":64", "\"exponent\":-1"),
                "exponent",
            ),
            (query("").replace("[0,0,1]", "[0,0,0]"), "normal"),
            (
                query("").replace(QUAD, "[[0,0,2],[1,0,2],[2,0,2]]"),
                "light",
            ),
            (format!("{}\n{}", query(""), query("")), "trailing"),
        ] {
            let reply = engine.reply(&text);
            assert!(
                reply.starts_with("{\"error\":") && reply.contains(needle),
                "{text} gave {reply}"
            );
        }
    }
}
