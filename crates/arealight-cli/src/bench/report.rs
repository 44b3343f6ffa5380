//! The bench's report: the summary printed at the end, and the text of
//! bench.json, bench.csv and bench.md (written atomically by the caller).
//! It reports what was measured; it sets no targets and gives no verdicts.

use std::fmt::Write as _;

use serde::Serialize;

use super::plan::{Family, Plan, MAX_RUNS, QUALITY_FLOOR};
use super::run::{CaseResult, Stop};
use super::speedup::format_ratio;

/// The whole run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// The command that made it.
    pub command: String,
    /// How it was measured.
    pub plan: Plan,
    /// Cores the process could use.
    pub cores: usize,
    /// /proc/loadavg when the bench started (the machine may be shared).
    pub load_average: Option<String>,
    /// Wall time of the whole bench, seconds.
    pub total_s: f64,
    /// Each case.
    pub cases: Vec<CaseResult>,
}

/// How a family ended, in words.
fn stop_text(stop: &Stop, family: Family) -> String {
    let k = family.parameter_symbol();
    match *stop {
        Stop::Reached { parameter } => format!("equal quality reached at {k} = {parameter}"),
        Stop::ListDone => "fixed list done".into(),
        Stop::ParameterLimit { next } => format!("stopped: {k} = {next} is past the largest tried"),
        Stop::TimeLimit {
            next,
            predicted_s,
            limit_s,
        } => format!(
            "stopped: {k} = {next} would take ≈ {predicted_s:.1} s per render (limit {limit_s:.1} s)"
        ),
    }
}

/// The speedup lines of one case.
pub fn speedup_lines(case: &CaseResult) -> Vec<String> {
    let exact = case
        .family_rows(Family::Exact)
        .next()
        .zip(case.chebyshev())
        .map(|(e, c)| {
            format!(
                "{}: exact mode (the reference) takes {} the Chebyshev render's time",
                case.case.name(),
                format_ratio(e.ratio_to_chebyshev(c.timing.median_s))
            )
        });
    let speedups = case.speedups.iter().map(|s| {
        format!(
            "{} over {} at equal {} (target {:.3e} = {}): {}",
            case.case.name(),
            s.family.label(),
            s.target.metric.label(),
            s.target.value,
            s.target.equality.label(),
            s.summary()
        )
    });
    speedups.chain(ceiling(case)).chain(exact).collect()
}

/// What the point-light speedup would be if S cost nothing: the baseline's
/// time at equal quality over the D-alone render's.
fn ceiling(case: &CaseResult) -> Option<String> {
    let points = case.speedups.iter().find(|s| s.family == Family::Points)?;
    let share = case.diffuse_only_ratio();
    let estimate = points.render.estimate.or(points.render.at_least)? / share;
    Some(format!(
        "{}: Lambert's D alone (S not computed) takes {:.2} of the Chebyshev render's time, so \
         even with S for free the analytic render would be at most {} faster than point lights \
         at equal quality",
        case.case.name(),
        share,
        format_ratio(estimate)
    ))
}

/// The summary printed at the end.
pub fn summary(report: &Report) -> String {
    let mut text =
        String::from("\nEqual-error speedups of the Chebyshev method (render times, medians):\n");
    for case in &report.cases {
        for line in speedup_lines(case) {
            let _ = writeln!(text, "  {line}");
        }
        for run in &case.families {
            let _ = writeln!(
                text,
                "  {} {}: {}",
                case.case.name(),
                run.family.label(),
                stop_text(&run.stop, run.family)
            );
        }
    }
    let _ = writeln!(text, "\nTotal bench time: {:.1} s", report.total_s);
    text
}

/// bench.csv: one line per row.
pub fn csv(report: &Report) -> String {
    let mut text = String::from(
        "case,family,method,parameter,per_light,median_s,min_s,max_s,repeats,setup_s,\
         x_chebyshev,evaluations,rmse,max_abs,max_abs_x,max_abs_y,peak,rel_rmse,rel_max_abs\n",
    );
    let opt = |v: Option<u32>| v.map_or(String::new(), |k| k.to_string());
    for case in &report.cases {
        let v = &case.visibility;
        let _ = writeln!(
            text,
            "{},primary_rays,,,,{:.6},{:.6},{:.6},{},{:.6},,,,,,,{:.6e},,",
            case.case.name(),
            v.median_s,
            v.min_s,
            v.max_s,
            v.runs_s.len(),
            v.setup_s,
            case.peak
        );
        let d = &case.diffuse_only;
        let _ = writeln!(
            text,
            "{},diffuse_only,,,,{:.6},{:.6},{:.6},{},{:.6},{:.4},,,,,,{:.6e},,",
            case.case.name(),
            d.median_s,
            d.min_s,
            d.max_s,
            d.runs_s.len(),
            d.setup_s,
            case.diffuse_only_ratio(),
            case.peak
        );
        let chebyshev_s = case.chebyshev_s();
        for r in &case.rows {
            let t = &r.timing;
            let _ = writeln!(
                text,
                "{},{},{},{},{},{:.6},{:.6},{:.6},{},{:.6},{:.4},{},{:.6e},{:.6e},{},{},{:.6e},{:.6e},{:.6e}",
                case.case.name(),
                r.family.key(),
                r.method,
                opt(r.parameter),
                opt(r.per_light),
                t.median_s,
                t.min_s,
                t.max_s,
                t.runs_s.len(),
                t.setup_s,
                r.ratio_to_chebyshev(chebyshev_s),
                r.evaluations,
                r.rmse,
                r.max_abs,
                r.max_abs_at[0],
                r.max_abs_at[1],
                case.peak,
                r.rel_rmse,
                r.rel_max_abs
            );
        }
    }
    text
}

/// How many renders each row's median is taken over, in words.
pub fn repeats_text(plan: &Plan) -> String {
    if plan.min_timed_seconds > 0.0 {
        format!(
            "at least {} timed renders per row, more for fast rows until they add up to \
             {} s, at most {}; the median is shown, the count is in bench.csv",
            plan.repeats,
            plan.min_timed_seconds,
            MAX_RUNS.max(plan.repeats)
        )
    } else {
        format!(
            "{} timed renders per row; the median is shown",
            plan.repeats
        )
    }
}

/// bench.md: the command, the tables, the speedups, the plot and the notes.
pub fn markdown(report: &Report) -> String {
    let plan = &report.plan;
    let mut md = String::from(
        "# `arealight bench`: the analytic method against point lights and Monte Carlo\n\n",
    );
    let _ = writeln!(md, "Made by\n\n```sh\n{}\n```\n", report.command);
    let _ = writeln!(
        md,
        "{}×{} pixels, {} sample per pixel, Chebyshev tolerance {:e} on S; {} cores{}; \
         whole bench {:.1} s. Timing: {}.\n",
        plan.width,
        plan.height,
        plan.spp,
        plan.tolerance,
        report.cores,
        report
            .load_average
            .as_deref()
            .map_or(String::new(), |l| format!(", load average at start {l}")),
        report.total_s,
        repeats_text(plan)
    );
    md.push_str("![Error against render time](bench.png)\n\n");
    for case in &report.cases {
        case_markdown(&mut md, case);
    }
    md.push_str(&notes(report));
    md
}

fn case_markdown(md: &mut String, case: &CaseResult) {
    let _ = writeln!(
        md,
        "## {} — {}\n\nReference: exact mode; peak {:.4}; a priori bound on the Chebyshev error {:.2e}. \
         Equal quality: max abs error ≤ {:.3e}, RMSE ≤ {:.3e} (the larger of the Chebyshev error and \
         {QUALITY_FLOOR} × peak). K and N are totals over the {} light{} (per light in the method column).\n",
        case.case.name(),
        case.description,
        case.peak,
        case.chebyshev_bound,
        case.targets.max_abs,
        case.targets.rmse,
        case.lights,
        if case.lights == 1 { "" } else { "s" }
    );
    md.push_str("| method | K/N | time [s] | × Chebyshev | min–max [s] | setup [s] | RMSE | max abs | RMSE / peak | max / peak |\n");
    md.push_str("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    let chebyshev_s = case.chebyshev_s();
    let v = &case.visibility;
    let _ = writeln!(
        md,
        "| primary rays only (no shading) | - | {:.4} | {:.2} | {:.4}–{:.4} | - | | | | |",
        v.median_s,
        v.median_s / chebyshev_s,
        v.min_s,
        v.max_s
    );
    let d = &case.diffuse_only;
    let _ = writeln!(
        md,
        "| Lambert's D alone (S not computed) | - | {:.4} | {:.2} | {:.4}–{:.4} | {:.4} | | | | |",
        d.median_s,
        case.diffuse_only_ratio(),
        d.min_s,
        d.max_s,
        d.setup_s
    );
    for r in &case.rows {
        let t = &r.timing;
        let _ = writeln!(
            md,
            "| `{}` | {} | {:.4} | {:.2} | {:.4}–{:.4} | {:.4} | {:.3e} | {:.3e} | {:.3e} | {:.3e} |",
            r.method,
            r.parameter.map_or("-".into(), |k| k.to_string()),
            t.median_s,
            r.ratio_to_chebyshev(chebyshev_s),
            t.min_s,
            t.max_s,
            t.setup_s,
            r.rmse,
            r.max_abs,
            r.rel_rmse,
            r.rel_max_abs
        );
    }
    md.push('\n');
    for line in speedup_lines(case) {
        let _ = writeln!(md, "- {line}");
    }
    for run in &case.families {
        let _ = writeln!(
            md,
            "- {}: {}",
            run.family.label(),
            stop_text(&run.stop, run.family)
        );
    }
    md.push('\n');
}

fn notes(report: &Report) -> String {
    format!(
        "\n## How it is measured\n\n\
         - Each row renders the same view with one method: a renderer is prepared once (BVH, \
         and for the Chebyshev method its table per exponent: the *setup* column, not in the \
         times), then the image is rendered in the same process ({}). The median wall \
         time is the row's time. The machine may be shared with other work, so times are noisy; \
         the min–max column shows the spread. So that ratios do not drift with the load, every \
         render of a row is followed by renders of the Chebyshev renderer (one, or as many as fit \
         in the row's render time, up to five), and the *× Chebyshev* \
         column (and every speedup) is the ratio of the two medians.\n\
         - Errors are against the exact-mode image (Arvo's recurrence), on linear radiance over \
         every pixel and RGB channel. The Chebyshev error is bounded a priori by its tolerance.\n\
         - Point lights and Monte Carlo replace both D and S, on every material (also on Fig. 9's \
         diffuse-only floor).\n\
         - *Primary rays only* casts the image's rays and shades nothing; *Lambert's D alone* is the \
         analytic render with every material's S dropped. Both are timed like the rows. The \
         point-light time at equal quality over the D-alone time bounds the speedup any faster S \
         could give.\n\
         - Point-light rows follow the paper's K = 84, 108, 243 (Tanaka–Takahashi 1991, §4.4), then \
         double K, until equal quality (max abs error). Monte Carlo rows take N = 1, 4, 16 per \
         light, then ×4, until the strict Chebyshev RMSE (so in practice until the time limit). \
         A family also stops when its next row is predicted to take longer than {}× the \
         Chebyshev render or {} s, whichever is smaller.\n\
         - Equal-error speedup = (baseline time at the target error) / (Chebyshev time), each row \
         entering by its paired ratio. Between \
         two rows the baseline's time is interpolated linearly in log time against log error, \
         with the two rows' ratios as the bracket. When no row reaches the target the last \
         row's ratio is a lower bound (\"> X×\"), and a least-squares line through the last rows \
         gives an extrapolated estimate, marked as such.\n",
        repeats_text(&report.plan), report.plan.max_row_ratio, report.plan.max_row_seconds
    )
}
