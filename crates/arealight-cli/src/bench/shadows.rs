//! The shadow case of `arealight bench --shadows`: shadowed Fig. 9 with
//! exact shadows against shadow rays (`rays:N`) and the ratio estimator
//! (`ratio:N`, Heitz, Hill & McGuire 2018) at equal error.
//!
//! The reference is exact shadows with the exact recurrence for S. The
//! product's mode (exact shadows, Chebyshev S) is one row; each sampled
//! family doubles N per light (×4 from 4) until its error reaches the
//! exact row's, or a row would take longer than the plan allows. Errors
//! are RMSE of the linear radiance, floored at 1/1000 of the reference's
//! peak as in the other cases; times are medians of renders timed in
//! alternation with the exact-shadow renderer, and speedups are ratios of
//! those paired medians.

use anyhow::Context;
use arealight::Method;
use arealight_render::compare::compare;
use arealight_render::paper;
use arealight_render::{RenderSettings, Renderer, ShadowMode};
use serde::Serialize;

use super::measure::{measure, measure_prepared, paired_ratio, Prepared, Repeats};
use super::plan::Plan;

/// Errors below this fraction of the reference's peak count as equal.
const ERROR_FLOOR: f64 = 1e-3;

/// One measured row.
#[derive(Debug, Clone, Serialize)]
pub struct ShadowRow {
    /// `exact`, `rays:N` or `ratio:N` (N per light).
    pub shadows: String,
    /// Median render time, seconds.
    pub median_s: f64,
    /// Time over the exact-shadow render's, from paired medians.
    pub ratio_to_exact: f64,
    /// RMSE of the linear radiance against the reference.
    pub rmse: f64,
    /// RMSE over the reference's peak.
    pub rel_rmse: f64,
    /// Point–light pairs that needed the boolean (exact shadows).
    pub booleans: u64,
    /// Point–light pairs in one render.
    pub pairs: u64,
}

/// A sampled family's speed at the exact row's error.
#[derive(Debug, Clone, Serialize)]
pub struct EqualError {
    /// "rays" or "ratio".
    pub family: String,
    /// The first row whose floored error is at most the exact row's.
    pub reached_by: Option<String>,
    /// Its time over the exact-shadow time (a lower bound, from the last
    /// row, when no row reached the error).
    pub speedup_of_exact: f64,
}

/// The shadow case's results.
#[derive(Debug, Clone, Serialize)]
pub struct ShadowReport {
    /// Image size.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Every row, exact first.
    pub rows: Vec<ShadowRow>,
    /// Equal-error comparisons.
    pub equal_error: Vec<EqualError>,
}

/// Runs the case.
pub fn run(plan: &Plan) -> anyhow::Result<ShadowReport> {
    let scene = paper::find("fig9-shadows")
        .context("the built-in fig9-shadows scene")?
        .load()?;
    let base = RenderSettings {
        width: plan.width,
        height: plan.height,
        spp: plan.spp,
        threads: plan.threads,
        exposure: 0.0,
        method: Method::Chebyshev {
            tolerance: plan.tolerance,
        },
        shadows: ShadowMode::Exact,
    };
    let repeats = Repeats::of(plan);
    let reference = Renderer::new(
        &scene,
        &RenderSettings {
            method: Method::Exact,
            ..base
        },
    )?
    .render(&|_| {})?
    .image;
    let exact = Prepared::new(&scene, &base)?;
    let exact_measurement = measure_prepared(&exact, repeats, None)?;
    let exact_s = exact_measurement.timing.median_s;
    let row = |shadows: ShadowMode,
               measurement: &super::measure::Measurement,
               booleans: u64|
     -> anyhow::Result<ShadowRow> {
        let metrics = compare(&reference, &measurement.image)?;
        let peak = metrics.reference_peak.max(f64::MIN_POSITIVE);
        Ok(ShadowRow {
            shadows: shadows.to_string(),
            median_s: measurement.timing.median_s,
            ratio_to_exact: paired_ratio(
                &measurement.timing,
                measurement.alongside.as_ref(),
                exact_s,
            ),
            rmse: metrics.rmse,
            rel_rmse: metrics.rmse / peak,
            booleans,
            pairs: measurement.evaluations,
        })
    };
    let booleans = exact.renderer.render(&|_| {})?.stats.booleans;
    let exact_row = row(ShadowMode::Exact, &exact_measurement, booleans)?;
    let target = exact_row.rel_rmse.max(ERROR_FLOOR);
    let mut rows = vec![exact_row];
    let mut equal_error = Vec::new();
    let limit_s = plan.max_row_seconds.min(plan.max_row_ratio * exact_s);
    for family in ["rays", "ratio"] {
        let mut reached_by = None;
        let mut last_ratio;
        let mut samples = 4u32;
        loop {
            let shadows = match family {
                "rays" => ShadowMode::Rays { samples, seed: 0 },
                _ => ShadowMode::Ratio { samples, seed: 0 },
            };
            let settings = RenderSettings { shadows, ..base };
            let measurement = measure(&scene, &settings, repeats, Some(&exact.renderer))?;
            let r = row(shadows, &measurement, 0)?;
            let (error, ratio, time) = (r.rel_rmse.max(ERROR_FLOOR), r.ratio_to_exact, r.median_s);
            rows.push(r);
            last_ratio = ratio;
            if error <= target {
                reached_by = Some(shadows.to_string());
                break;
            }
            // The next row has 4× the rays: stop when it would be too slow.
            if plan.quick || 4.0 * time > limit_s || samples >= 1 << 16 {
                break;
            }
            samples *= 4;
        }
        equal_error.push(EqualError {
            family: family.into(),
            reached_by,
            speedup_of_exact: last_ratio,
        });
    }
    Ok(ShadowReport {
        width: plan.width,
        height: plan.height,
        rows,
        equal_error,
    })
}

/// The case as a Markdown section.
pub fn markdown(report: &ShadowReport) -> String {
    let mut text = format!(
        "## Shadow case: shadowed Fig. 9, {}x{}, 1 spp\n\n\
         Reference: exact shadows with the exact recurrence for S. Error: RMSE of \
         the linear radiance over the reference's peak (floored at {ERROR_FLOOR:e} \
         when comparing). Times: medians; ratios from renders timed in alternation \
         with the exact-shadow render.\n\n\
         | shadows | median (s) | time / exact | RMSE / peak | boolean pairs |\n\
         |---|---|---|---|---|\n",
        report.width, report.height
    );
    for r in &report.rows {
        text += &format!(
            "| {} | {:.4} | {:.2} | {:.3e} | {} |\n",
            r.shadows,
            r.median_s,
            r.ratio_to_exact,
            r.rel_rmse,
            if r.shadows == "exact" {
                format!(
                    "{} of {} ({:.1} %)",
                    r.booleans,
                    r.pairs,
                    100.0 * r.booleans as f64 / r.pairs.max(1) as f64
                )
            } else {
                "–".into()
            }
        );
    }
    text += "\n";
    for e in &report.equal_error {
        text += &match &e.reached_by {
            Some(row) => format!(
                "- `{}` reaches the exact-shadow error at `{row}`: {:.1}× the exact-shadow time.\n",
                e.family, e.speedup_of_exact
            ),
            None => format!(
                "- `{}` did not reach the exact-shadow error within the row limit; its last row took {:.1}× the exact-shadow time (a lower bound).\n",
                e.family, e.speedup_of_exact
            ),
        };
    }
    text
}
