//! `arealight query`: the kernel over JSON lines.
//!
//! Each non-blank line of standard input is one query; each gets one line
//! of output, in order: `{"diffuse":D,"specular":S}` or
//! `{"error":"line N: ..."}`. The exit code is non-zero if any line failed.

use std::collections::HashMap;
use std::io::{self, BufRead, BufWriter, Write};
use std::process::ExitCode;

use anyhow::Context;
use arealight::{DVec3, Kernel, Method, PolygonLight, Region, ShadingPoint};
use serde::Deserialize;
use serde_json::json;

/// Arguments of `arealight query`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Input, one JSON object per line:\n  \
{\"point\":[x,y,z],\"normal\":[x,y,z],\"view\":[x,y,z],\"light\":[[x,y,z],...],\n   \
\"exponent\":64,\"method\":\"chebyshev\",\"tolerance\":1e-6}\n\
`view` points from the point toward the viewer. `light` is one outline (a list of\n\
points, counter-clockwise seen from the front) or a region: a list of contours, each a\n\
list of points, outer boundaries counter-clockwise and holes clockwise seen from the\n\
front, e.g. [[[x,y,z],...],[[x,y,z],...]]. `method` is \"chebyshev\" (default), \"auto\",\n\
\"exact\", \"points:K\" or \"mc:N\"; `tolerance` (chebyshev, auto) defaults to 1e-6.\n\
Optional \"occluders\":[[[x,y,z],[x,y,z],[x,y,z]],...]: triangles (either orientation)\n\
between the point and the light; D and S are then over the part of the light they\n\
leave visible (exact shadows).\n\
Output, one line per query: {\"diffuse\":D,\"specular\":S} or {\"error\":\"line N: ...\"}.")]
pub struct Args {}

/// One query line.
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
    /// Occluding triangles, either orientation: D and S are then over the
    /// part of the light they leave visible (exact shadows).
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

/// Kernels already built, by exponent and method (the Chebyshev table
/// takes milliseconds to build; queries usually share a few exponents).
#[derive(Default)]
struct Kernels {
    built: HashMap<(u64, String), Kernel>,
}

impl Kernels {
    fn get(&mut self, exponent: f64, method: Method) -> Result<&Kernel, arealight::Error> {
        let key = (exponent.to_bits(), format!("{method:?}"));
        if !self.built.contains_key(&key) {
            let kernel = Kernel::new(exponent, method)?;
            self.built.insert(key.clone(), kernel);
        }
        Ok(&self.built[&key])
    }
}

/// Runs the subcommand.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    let stdin = io::stdin().lock();
    let mut out = BufWriter::new(io::stdout().lock());
    let mut kernels = Kernels::default();
    let mut failed = 0usize;
    for (index, line) in stdin.lines().enumerate() {
        let number = index + 1;
        let line = line.with_context(|| format!("reading standard input at line {number}"))?;
        if line.trim().is_empty() {
            continue;
        }
        let reply = match answer(&line, &mut kernels) {
            Ok(value) => value,
            Err(message) => {
                failed += 1;
                json!({ "error": format!("line {number}: {message}") })
            }
        };
        writeln!(out, "{reply}").context("writing standard output")?;
        // Scripts may drive the command interactively, one line at a time.
        out.flush().context("writing standard output")?;
    }
    if failed > 0 {
        log::warn!("{failed} queries failed");
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}

/// The reply to one line, or the reason it failed.
fn answer(line: &str, kernels: &mut Kernels) -> Result<serde_json::Value, String> {
    let query: Query = serde_json::from_str(line).map_err(|e| format!("invalid query: {e}"))?;
    let method = method_of(&query)?;
    let light = query.light.region().map_err(|e| format!("light: {e}"))?;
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
        None => kernel.shade(&light, &point),
        Some(triangles) => {
            let triangles: Vec<[DVec3; 3]> = triangles.iter().map(|t| t.map(DVec3::from)).collect();
            kernel
                .shade_occluded(&light, &point, &triangles)
                .map_err(|e| format!("occluders: {e}"))?
        }
    };
    Ok(json!({ "diffuse": shading.diffuse, "specular": shading.specular }))
}

fn method_of(query: &Query) -> Result<Method, String> {
    let name = query.method.as_deref().unwrap_or("chebyshev");
    let method: Method = name.parse().map_err(|e: arealight::Error| e.to_string())?;
    match (method, query.tolerance) {
        (Method::Chebyshev { .. }, Some(tolerance)) => Ok(Method::Chebyshev { tolerance }),
        (Method::Auto { .. }, Some(tolerance)) => Ok(Method::Auto { tolerance }),
        (_, None) => Ok(method),
        (other, Some(_)) => Err(format!(
            "\"tolerance\" applies to the chebyshev and auto methods only, not to {other}"
        )),
    }
}
