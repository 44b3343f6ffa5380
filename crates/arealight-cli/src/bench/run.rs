//! Measuring one case: the exact reference, the Chebyshev method, and the
//! two baseline families until they match its error or hit a limit.

use arealight_render::compare::peak;
use arealight_render::{Image, RenderSettings, Scene};
use serde::Serialize;

use super::cases::Case;
use super::console;
use super::measure::{
    measure, measure_diffuse_only, measure_prepared, measure_visibility, paired_ratio, Prepared,
    Repeats, Row, RowSpec, Timing,
};
use super::plan::{Family, Plan, Sequence, QUALITY_FLOOR};
use super::speedup::{Equality, Metric, Point, Speedup, Target, Times};

/// The errors a baseline must reach to count as equal in quality to the
/// Chebyshev image.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Targets {
    /// `QUALITY_FLOOR × peak`.
    pub floor: f64,
    /// max(Chebyshev max abs error, floor): the point-light target.
    pub max_abs: f64,
    /// max(Chebyshev RMSE, floor): the Monte Carlo target.
    pub rmse: f64,
    /// The Chebyshev RMSE itself (strict equal RMSE).
    pub rmse_strict: f64,
}

impl Targets {
    fn new(peak: f64, chebyshev: &Row) -> Self {
        let floor = QUALITY_FLOOR * peak;
        Self {
            floor,
            max_abs: chebyshev.max_abs.max(floor),
            rmse: chebyshev.rmse.max(floor),
            rmse_strict: chebyshev.rmse,
        }
    }

    /// The metric and error that end `family`'s sequence: point lights
    /// stop at equal quality (the floor included); Monte Carlo goes on to
    /// the strict Chebyshev RMSE, in practice to the row-time limit, so
    /// that its rows bound the strict speedup as far as they can.
    fn stopping(&self, family: Family) -> (Metric, f64) {
        match family {
            Family::Points => (Metric::MaxAbs, self.max_abs),
            Family::MonteCarlo | Family::Exact | Family::Chebyshev => {
                (Metric::Rmse, self.rmse_strict)
            }
        }
    }

    /// The errors the speedups are computed at, per baseline family.
    fn speedup_targets(&self) -> [(Family, Target); 3] {
        let target = |metric, equality, value| Target {
            metric,
            equality,
            value,
        };
        [
            (
                Family::Points,
                target(Metric::MaxAbs, Equality::WithFloor, self.max_abs),
            ),
            (
                Family::MonteCarlo,
                target(Metric::Rmse, Equality::WithFloor, self.rmse),
            ),
            (
                Family::MonteCarlo,
                target(Metric::Rmse, Equality::Strict, self.rmse_strict),
            ),
        ]
    }
}

/// Why a family has no more rows.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum Stop {
    /// Its error reached the target at this K or N (total).
    Reached {
        /// K or N.
        parameter: u32,
    },
    /// The fixed list (of `--quick`) is done.
    ListDone,
    /// The next K or N would exceed the largest tried.
    ParameterLimit {
        /// The next K or N (total).
        next: u32,
    },
    /// The next row was predicted to take longer than the per-row limit.
    TimeLimit {
        /// The next K or N (total).
        next: u32,
        /// Its predicted render time.
        predicted_s: f64,
        /// The limit.
        limit_s: f64,
    },
}

/// A baseline family's rows in one case and why they end.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FamilyRun {
    /// The family.
    pub family: Family,
    /// Why there are no more rows.
    pub stop: Stop,
}

/// Everything measured for one case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaseResult {
    /// The case.
    pub case: Case,
    /// What it is.
    pub description: &'static str,
    /// Number of lights (K and N are totals over them).
    pub lights: u32,
    /// Phong exponents of the specular materials.
    pub exponents: Vec<f64>,
    /// Brightest value of the reference.
    pub peak: f64,
    /// A priori bound on the Chebyshev image's error:
    /// `tolerance × max_c Σ_lights L_c × max_materials k_s R_s,c`.
    pub chebyshev_bound: f64,
    /// The equal-quality targets.
    pub targets: Targets,
    /// Casting the primary rays alone, without shading: the part of every
    /// row's time that does not depend on the method.
    pub visibility: Timing,
    /// The analytic render with every material's S dropped (Lambert's D
    /// alone): a floor on the cost of any analytic method.
    pub diffuse_only: Timing,
    /// The Chebyshev renders timed in alternation with those.
    pub diffuse_only_chebyshev_alongside: Option<Timing>,
    /// All rows: exact, Chebyshev, then the families.
    pub rows: Vec<Row>,
    /// How each baseline family ended.
    pub families: Vec<FamilyRun>,
    /// Equal-error speedups of the Chebyshev method.
    pub speedups: Vec<Speedup>,
}

impl CaseResult {
    /// The rows of `family`, in order.
    pub fn family_rows(&self, family: Family) -> impl Iterator<Item = &Row> {
        self.rows.iter().filter(move |r| r.family == family)
    }

    /// The Chebyshev row.
    pub fn chebyshev(&self) -> Option<&Row> {
        self.family_rows(Family::Chebyshev).next()
    }

    /// The Chebyshev row's median render time (NaN without the row).
    pub fn chebyshev_s(&self) -> f64 {
        self.chebyshev().map_or(f64::NAN, |c| c.timing.median_s)
    }

    /// The D-alone render's time over the Chebyshev render's, from renders
    /// timed in alternation.
    pub fn diffuse_only_ratio(&self) -> f64 {
        paired_ratio(
            &self.diffuse_only,
            self.diffuse_only_chebyshev_alongside.as_ref(),
            self.chebyshev_s(),
        )
    }
}

/// What the rows of a case share.
struct Context<'a> {
    plan: &'a Plan,
    scene: &'a Scene,
    settings: RenderSettings,
    lights: u32,
    /// The Chebyshev renderer: the Chebyshev row's, and timed in
    /// alternation with every other row.
    chebyshev: Prepared<'a>,
}

impl Context<'_> {
    /// Renders with `family` at `per_light`, prints and returns the row.
    fn row(
        &self,
        family: Family,
        per_light: Option<u32>,
        reference: &Image,
    ) -> anyhow::Result<Row> {
        let method = self.plan.method(family, per_light.unwrap_or(0));
        let settings = RenderSettings {
            method,
            ..self.settings
        };
        let repeats = Repeats::of(self.plan);
        let measurement = match family {
            Family::Chebyshev => measure_prepared(&self.chebyshev, repeats, None)?,
            Family::Exact | Family::Points | Family::MonteCarlo => measure(
                self.scene,
                &settings,
                repeats,
                Some(&self.chebyshev.renderer),
            )?,
        };
        let what = RowSpec {
            family,
            method,
            per_light,
            lights: self.lights,
        };
        let row = Row::new(what, &measurement, reference)?;
        console::say(&console::row_line(&row));
        Ok(row)
    }
}

/// Measures `case` by `plan`.
pub fn run_case(case: Case, plan: &Plan) -> anyhow::Result<CaseResult> {
    let scene = case.load()?;
    let settings = RenderSettings {
        width: plan.width,
        height: plan.height,
        spp: plan.spp,
        threads: plan.threads,
        exposure: 0.0,
        ..RenderSettings::for_scene(&scene)
    };
    let lights = scene.lights.len() as u32;
    let chebyshev_settings = RenderSettings {
        method: plan.method(Family::Chebyshev, 0),
        ..settings
    };
    let context = Context {
        plan,
        scene: &scene,
        settings,
        lights,
        chebyshev: Prepared::new(&scene, &chebyshev_settings)?,
    };
    console::say(&format!("\n{} — {}", case.name(), case.description()));
    console::say(&console::header_line());
    // Step 1: the exact reference, itself a row (of zero error).
    let exact = measure(
        &scene,
        &RenderSettings {
            method: plan.method(Family::Exact, 0),
            ..settings
        },
        Repeats::of(plan),
        Some(&context.chebyshev.renderer),
    )?;
    let reference = exact.image.clone();
    let exact_row = Row::new(
        RowSpec {
            family: Family::Exact,
            method: plan.method(Family::Exact, 0),
            per_light: None,
            lights,
        },
        &exact,
        &reference,
    )?;
    console::say(&console::row_line(&exact_row));
    let visibility = measure_visibility(&context.chebyshev, Repeats::of(plan))?;
    console::say(&console::visibility_line(&visibility));
    let diffuse_only = measure_diffuse_only(
        &scene,
        &chebyshev_settings,
        Repeats::of(plan),
        Some(&context.chebyshev.renderer),
    )?;
    console::say(&console::diffuse_only_line(&diffuse_only.timing));
    let peak = peak(&reference);
    // Step 2: the analytic method, and the targets it sets.
    let chebyshev = context.row(Family::Chebyshev, None, &reference)?;
    let targets = Targets::new(peak, &chebyshev);
    let mut rows = vec![exact_row, chebyshev.clone()];
    let mut families = Vec::new();
    // Step 3: each baseline family until equal quality or a limit.
    for family in [Family::Points, Family::MonteCarlo] {
        let Some(sequence) = plan.sequence(family, lights) else {
            continue;
        };
        let (metric, target) = targets.stopping(family);
        let rule = Rule {
            sequence,
            metric,
            target,
            limit_s: plan.row_limit_s(chebyshev.timing.median_s),
            chebyshev_s: chebyshev.timing.median_s,
            lights,
        };
        let stop = run_family(&context, family, &rule, &reference, &mut rows)?;
        families.push(FamilyRun { family, stop });
    }
    let times = Times {
        chebyshev_s: chebyshev.timing.median_s,
        visibility_s: visibility.median_s,
    };
    let speedups = speedups(&rows, &targets, times);
    Ok(CaseResult {
        case,
        description: case.description(),
        lights,
        exponents: scene
            .materials
            .iter()
            .filter(|m| m.ks > 0.0)
            .map(|m| m.exponent)
            .collect(),
        peak,
        chebyshev_bound: chebyshev_bound(&scene, plan.tolerance),
        targets,
        visibility,
        diffuse_only: diffuse_only.timing,
        diffuse_only_chebyshev_alongside: diffuse_only.alongside,
        rows,
        families,
        speedups,
    })
}

/// When a family's sequence ends.
#[derive(Debug, Clone)]
struct Rule {
    sequence: Sequence,
    /// The error that ends it, and its metric.
    metric: Metric,
    target: f64,
    /// The longest predicted render to extend it to.
    limit_s: f64,
    /// The Chebyshev row's median render time, the scale of the limit.
    chebyshev_s: f64,
    lights: u32,
}

/// Measures the rows of one family, appending them to `rows`.
fn run_family(
    context: &Context<'_>,
    family: Family,
    rule: &Rule,
    reference: &Image,
    rows: &mut Vec<Row>,
) -> anyhow::Result<Stop> {
    let mut last: Option<(u32, Row)> = None;
    let mut index = 0;
    loop {
        let per_light = match rule.sequence.start.get(index) {
            Some(&k) => k,
            None => match next_row(rule, &last) {
                Ok(k) => k,
                Err(stop) => return Ok(stop),
            },
        };
        let row = context.row(family, Some(per_light), reference)?;
        rows.push(row.clone());
        last = Some((per_light, row));
        index += 1;
    }
}

/// The next per-light parameter past the start list, or why there is none.
fn next_row(rule: &Rule, last: &Option<(u32, Row)>) -> Result<u32, Stop> {
    let Some((per_light, row)) = last else {
        return Err(Stop::ListDone);
    };
    let sequence = &rule.sequence;
    if !sequence.extend {
        return Err(Stop::ListDone);
    }
    if rule.metric.of(row) <= rule.target {
        return Err(Stop::Reached {
            parameter: row.parameter.unwrap_or(0),
        });
    }
    let next = per_light.saturating_mul(sequence.growth);
    if next > sequence.max {
        return Err(Stop::ParameterLimit {
            next: next.saturating_mul(rule.lights),
        });
    }
    // Render time grows linearly in K or N. The row's time is taken at the
    // Chebyshev row's machine speed (its paired ratio), so that a slow
    // spell of the machine does not stop a family short of its limit.
    let predicted_s = row.paired_time_s(rule.chebyshev_s) * next as f64 / *per_light as f64;
    if predicted_s > rule.limit_s {
        return Err(Stop::TimeLimit {
            next: next.saturating_mul(rule.lights),
            predicted_s,
            limit_s: rule.limit_s,
        });
    }
    Ok(next)
}

/// The equal-error speedups: point lights at equal maximum error, Monte
/// Carlo at equal RMSE (with the floor, and strictly).
/// Each row's time enters as its ratio to the Chebyshev renders timed
/// alongside it, times the Chebyshev row's median: the speedups are then
/// those paired ratios, free of the machine's drift between rows.
fn speedups(rows: &[Row], targets: &Targets, times: Times) -> Vec<Speedup> {
    let tc = times.chebyshev_s;
    let points_of = |family: Family, metric: Metric| -> Vec<Point> {
        rows.iter()
            .filter(|r| r.family == family)
            .map(|r| Point {
                parameter: r.parameter.unwrap_or(0),
                time_s: r.paired_time_s(tc),
                error: metric.of(r),
            })
            .collect()
    };
    targets
        .speedup_targets()
        .into_iter()
        .map(|(family, target)| {
            Speedup::new(family, target, times, &points_of(family, target.metric))
        })
        .collect()
}

/// The largest error the Chebyshev tolerance allows in one pixel: per
/// channel c, `Σ_lights L_c · k_s R_s,c · |S − S_exact|` with
/// `|S − S_exact| ≤ tolerance` for each light, maximised over materials.
/// D is Lambert's closed form in both modes.
pub fn chebyshev_bound(scene: &Scene, tolerance: f64) -> f64 {
    let radiance: glam::DVec3 = scene.lights.iter().map(|l| l.radiance).sum();
    let weight = scene
        .materials
        .iter()
        .map(|m| m.ks * m.specular)
        .fold(glam::DVec3::ZERO, |a, b| a.max(b));
    tolerance * (radiance * weight).max_element()
}
