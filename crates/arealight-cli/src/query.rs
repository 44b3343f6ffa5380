//! `arealight query`: the kernel over JSON lines.
//!
//! Each non-blank line of standard input is one query; each gets one line
//! of output, in order: `{"diffuse":D,"specular":S}` or
//! `{"error":"line N: ..."}`. The exit code is non-zero if any line failed.

use std::io::{self, BufRead, BufWriter, Write};
use std::process::ExitCode;

use anyhow::Context;
use arealight_query::QueryEngine;
use serde_json::json;

mod shape;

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
`light` may also be a shape with a scene file's keys: {\"type\":\"sphere\",\"center\":[0,0,2],\n  \
\"radius\":0.3,\"tolerance\":1e-6}, \"disk\" (center, normal, radius), \"cylinder\" (p0, p1,\n  \
radius, caps) or \"box\" (min, max); curved shapes take `tolerance` or `segments`.\n\
Optional \"occluders\":[[[x,y,z],[x,y,z],[x,y,z]],...]: triangles (either orientation)\n\
between the point and the light; D and S are then over the part of the light they\n\
leave visible (exact shadows), for polygon and shape lights alike.\n\
Output, one line per query: {\"diffuse\":D,\"specular\":S} or {\"error\":\"line N: ...\"}.")]
pub struct Args {}

/// Runs the subcommand.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    let stdin = io::stdin().lock();
    let mut out = BufWriter::new(io::stdout().lock());
    let mut engine = QueryEngine::new();
    let mut failed = 0usize;
    for (index, line) in stdin.lines().enumerate() {
        let number = index + 1;
        let line = line.with_context(|| format!("reading standard input at line {number}"))?;
        if line.trim().is_empty() {
            continue;
        }
        let reply = match answer(&line, &mut engine) {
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
fn answer(line: &str, engine: &mut QueryEngine) -> Result<serde_json::Value, String> {
    // A light given as an object with a scene file's keys is a shape light.
    if shape::is_shape(line) {
        return shape::answer(line, engine.kernels());
    }
    let shading = engine.shade(line)?;
    Ok(json!({ "diffuse": shading.diffuse, "specular": shading.specular }))
}
