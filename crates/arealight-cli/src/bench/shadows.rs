//! The shadow case of `arealight bench --shadows`: shadowed Fig. 9 with
//! exact shadows against shadow rays (`rays:N`) and the ratio estimator
//! (`ratio:N`, Heitz, Hill & McGuire 2018) at equal error.
//!
//! The reference is exact shadows with the exact recurrence for S. The
//! product's mode (exact shadows, Chebyshev S) is one row; each sampled
//! family grows N per light ×4 from 4 until its error reaches the exact
//! row's, or a row would take longer than the plan allows, then measures
//! the row halfway (×2) inside the bracket so found. Errors are RMSE of
//! the linear radiance, floored at 1/1000 of the reference's peak as in
//! the other cases; times are medians of renders timed in alternation with
//! the exact-shadow renderer, and speedups are ratios of those paired
//! medians. The equal-error time is interpolated log-log between the last
//! row that misses the error and the first that reaches it, as in the
//! other cases ([`super::speedup::equal_cost`]).

use anyhow::Context;
use arealight::Method;
use arealight_render::compare::compare;
use arealight_render::paper;
use arealight_render::{RenderSettings, Renderer, ShadowMode};
use serde::Serialize;

use super::measure::{measure, measure_prepared, paired_ratio, Prepared, Repeats};
use super::plan::Plan;
use super::speedup::{equal_cost, EqualCost, Point};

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
    /// The first row (in order of N) whose floored error is at most the
    /// exact row's.
    pub reached_by: Option<String>,
    /// Where the rows meet the error, with times as ratios to the exact
    /// render (time_s) and N per light (parameter).
    pub cost: EqualCost,
    /// The family's time over the exact-shadow time at equal error:
    /// interpolated between the bracketing rows; the first row's ratio
    /// (an upper bound) when that one already reaches the error; the last
    /// row's (a lower bound) when none does.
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
        let mode = |samples: u32| match family {
            "rays" => ShadowMode::Rays { samples, seed: 0 },
            _ => ShadowMode::Ratio { samples, seed: 0 },
        };
        // This family's rows: N, time over the exact time, error. The
        // target is floored, so an error reaches it exactly when the
        // floored one does; interpolation needs the errors themselves.
        let mut points: Vec<Point> = Vec::new();
        // Measures N, adds its row; the point and the row's median time.
        let mut measure_row = |samples: u32| -> anyhow::Result<(Point, f64)> {
            let settings = RenderSettings {
                shadows: mode(samples),
                ..base
            };
            let measurement = measure(&scene, &settings, repeats, Some(&exact.renderer))?;
            let r = row(mode(samples), &measurement, 0)?;
            let point = Point {
                parameter: samples,
                time_s: r.ratio_to_exact,
                error: r.rel_rmse,
            };
            let median_s = r.median_s;
            rows.push(r);
            points.push(point);
            Ok((point, median_s))
        };
        // Bracket the error ×4 at a time.
        let mut samples = 4u32;
        let reached = loop {
            let (point, time) = measure_row(samples)?;
            if point.error <= target {
                break true;
            }
            // The next row has 4× the rays: stop when it would be too slow.
            if plan.quick || 4.0 * time > limit_s || samples >= 1 << 16 {
                break false;
            }
            samples *= 4;
        };
        // Then halve the bracket: the row between the last that missed
        // and the first that reached the error, put before the latter.
        if reached && samples > 4 && !plan.quick {
            measure_row(samples / 2)?;
            let last = rows.len() - 1;
            rows.swap(last - 1, last);
        }
        equal_error.push(equal_error_of(family, &mode, points, target));
    }
    Ok(ShadowReport {
        width: plan.width,
        height: plan.height,
        rows,
        equal_error,
    })
}

/// Where a family's rows (N per light, time over the exact time, error
/// over the peak), in any order, meet the floored `target`.
fn equal_error_of(
    family: &str,
    mode: &impl Fn(u32) -> ShadowMode,
    mut points: Vec<Point>,
    target: f64,
) -> EqualError {
    points.sort_by_key(|p| p.parameter);
    let cost = equal_cost(&points, target);
    let speedup_of_exact = match cost {
        EqualCost::AtMost { first } => first.time_s,
        EqualCost::Between { time_s, .. } => time_s,
        EqualCost::NotReached { last, .. } => last.time_s,
        EqualCost::NoRows => f64::NAN,
    };
    EqualError {
        family: family.into(),
        reached_by: points
            .iter()
            .find(|p| p.error <= target)
            .map(|p| mode(p.parameter).to_string()),
        cost,
        speedup_of_exact,
    }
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
        text += &match e.cost {
            EqualCost::Between {
                missed,
                met,
                parameter,
                ..
            } => format!(
                "- `{0}` reaches the exact-shadow error between `{0}:{1}` and `{0}:{2}`: \
                 {3:.2}× the exact-shadow time, log-log interpolated at N ≈ {4:.0} \
                 (measured bracket {5:.2}–{6:.2}×).\n",
                e.family,
                missed.parameter,
                met.parameter,
                e.speedup_of_exact,
                parameter,
                missed.time_s,
                met.time_s
            ),
            EqualCost::AtMost { first } => format!(
                "- `{0}` already reaches the exact-shadow error at `{0}:{1}`: at most {2:.2}× \
                 the exact-shadow time.\n",
                e.family, first.parameter, e.speedup_of_exact
            ),
            EqualCost::NotReached { last, .. } => format!(
                "- `{0}` did not reach the exact-shadow error within the row limit; its last \
                 row (`{0}:{1}`) took {2:.2}× the exact-shadow time (a lower bound).\n",
                e.family, last.parameter, e.speedup_of_exact
            ),
            EqualCost::NoRows => format!("- `{}`: no rows.\n", e.family),
        };
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rays(samples: u32) -> ShadowMode {
        ShadowMode::Rays { samples, seed: 0 }
    }

    /// Rows as (N, time over exact, error over the peak).
    fn points(rows: &[(u32, f64, f64)]) -> Vec<Point> {
        rows.iter()
            .map(|&(parameter, time_s, error)| Point {
                parameter,
                time_s,
                error,
            })
            .collect()
    }

    #[test]
    fn equal_error_interpolates_between_the_bracketing_rows() {
        // Rows out of order, as measured (the halfway row last); errors as
        // fractions of the peak, times as ratios to exact shadows.
        let rows = points(&[
            (4, 0.34, 1.049e-2),
            (16, 0.82, 3.280e-3),
            (64, 2.71, 1.051e-3),
            (256, 10.85, 3.863e-4),
            (128, 5.26, 6.850e-4),
        ]);
        let e = equal_error_of("rays", &rays, rows, ERROR_FLOOR);
        assert_eq!(e.reached_by.as_deref(), Some("rays:128"));
        let EqualCost::Between {
            missed,
            met,
            parameter,
            ..
        } = e.cost
        else {
            panic!("{:?}", e.cost);
        };
        assert_eq!((missed.parameter, met.parameter), (64, 128));
        // log t linear in log e: f = ln(1.051/1)/ln(1.051/0.685).
        let f = (1.051f64).ln() / (1.051f64 / 0.685).ln();
        let expected = (2.71f64.ln() + f * (5.26f64 / 2.71).ln()).exp();
        assert!(
            (e.speedup_of_exact - expected).abs() < 1e-12,
            "{}",
            e.speedup_of_exact
        );
        assert!(e.speedup_of_exact > 2.71 && e.speedup_of_exact < 5.26);
        assert!(parameter > 64.0 && parameter < 128.0, "{parameter}");
    }

    #[test]
    fn equal_error_bounds_when_the_first_or_no_row_reaches_it() {
        let e = equal_error_of("rays", &rays, points(&[(4, 0.5, 1e-4)]), ERROR_FLOOR);
        assert!(matches!(e.cost, EqualCost::AtMost { .. }));
        assert_eq!(
            (e.speedup_of_exact, e.reached_by.as_deref()),
            (0.5, Some("rays:4"))
        );
        let e = equal_error_of(
            "rays",
            &rays,
            points(&[(4, 0.5, 1e-2), (16, 2.0, 5e-3)]),
            ERROR_FLOOR,
        );
        assert!(matches!(e.cost, EqualCost::NotReached { .. }));
        assert_eq!((e.speedup_of_exact, e.reached_by), (2.0, None));
    }
}
