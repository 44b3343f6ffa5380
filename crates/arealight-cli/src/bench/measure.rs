//! Timing renders and measuring their error against the reference.

use std::hint::black_box;
use std::time::Instant;

use anyhow::Context;
use arealight::Method;
use arealight_render::compare::{compare, ErrorMetrics};
use arealight_render::sampling::pixel_offsets;
use arealight_render::{Image, RenderSettings, Renderer, Scene, Visible};
use rayon::prelude::*;
use serde::Serialize;

use super::plan::{Family, Plan, MAX_RUNS};

/// How many times a row is rendered: at least `min_runs`, then more until
/// the renders add up to `min_seconds`, never more than `max_runs`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Repeats {
    /// Renders always made.
    pub min_runs: u32,
    /// Total render time to reach with extra renders.
    pub min_seconds: f64,
    /// Cap on the renders.
    pub max_runs: u32,
}

impl Repeats {
    /// The plan's repeats.
    pub fn of(plan: &Plan) -> Self {
        Self {
            min_runs: plan.repeats.max(1),
            min_seconds: plan.min_timed_seconds,
            max_runs: MAX_RUNS.max(plan.repeats),
        }
    }

    /// Whether to render again after `runs_s`.
    fn again(&self, runs_s: &[f64]) -> bool {
        let n = runs_s.len() as u32;
        n < self.min_runs || (n < self.max_runs && runs_s.iter().sum::<f64>() < self.min_seconds)
    }
}

/// Wall times of the repeated renders of one row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Timing {
    /// Median render time in seconds (the row's time).
    pub median_s: f64,
    /// Fastest render.
    pub min_s: f64,
    /// Slowest render.
    pub max_s: f64,
    /// Every render, in order.
    pub runs_s: Vec<f64>,
    /// Preparing the renderer once (BVH, and the Chebyshev table of each
    /// exponent), not included in the render times.
    pub setup_s: f64,
}

/// One rendered image and its timings.
#[derive(Debug, Clone)]
pub struct Measurement {
    /// The image of the first render (every render gives the same image).
    pub image: Image,
    /// Times.
    pub timing: Timing,
    /// The companion's renders, one after each of these (see [`measure`]).
    pub alongside: Option<Timing>,
    /// Kernel evaluations of one render.
    pub evaluations: u64,
}

/// `t / t_companion` from the medians of renders timed in alternation, or
/// against `fallback_s` when there was no companion.
pub fn paired_ratio(timing: &Timing, alongside: Option<&Timing>, fallback_s: f64) -> f64 {
    timing.median_s / alongside.map_or(fallback_s, |a| a.median_s)
}

/// Companion renders after one render of a row, at most: as many as fit
/// in that render's time, so a slow row's few renders still give the
/// companion enough for a stable median.
pub const MAX_COMPANION_RUNS: usize = 5;

/// Prepares a renderer for `scene` once, then renders as often as
/// `repeats` asks and times each render. With a `companion` (the Chebyshev
/// renderer), each render is followed by companion renders (one, or as
/// many as fit in its time, up to [`MAX_COMPANION_RUNS`]), so that the
/// ratio of the two medians is taken under the same machine load: on a
/// shared machine the speed drifts by tens of percent over a bench run.
pub fn measure(
    scene: &Scene,
    settings: &RenderSettings,
    repeats: Repeats,
    companion: Option<&Renderer<'_>>,
) -> anyhow::Result<Measurement> {
    measure_prepared(&Prepared::new(scene, settings)?, repeats, companion)
}

/// A renderer prepared once, with the time its preparation took.
pub struct Prepared<'s> {
    /// The renderer.
    pub renderer: Renderer<'s>,
    /// Building it (BVH, and the Chebyshev table of each exponent).
    pub setup_s: f64,
}

impl<'s> Prepared<'s> {
    /// Prepares a renderer for `scene` with `settings`, timing it.
    pub fn new(scene: &'s Scene, settings: &RenderSettings) -> anyhow::Result<Self> {
        let started = Instant::now();
        let renderer = Renderer::new(scene, settings).with_context(|| {
            format!(
                "preparing {} with {}",
                scene.file.display(),
                settings.method
            )
        })?;
        Ok(Self {
            renderer,
            setup_s: started.elapsed().as_secs_f64(),
        })
    }
}

/// [`measure`] with a renderer already prepared.
pub fn measure_prepared(
    prepared: &Prepared<'_>,
    repeats: Repeats,
    companion: Option<&Renderer<'_>>,
) -> anyhow::Result<Measurement> {
    let Prepared { renderer, setup_s } = prepared;
    let setup_s = *setup_s;
    let mut runs_s = Vec::new();
    let mut companion_s = Vec::new();
    let mut first = None;
    while repeats.again(&runs_s) {
        let started = Instant::now();
        let rendering = renderer.render(&|_| {})?;
        let elapsed = started.elapsed().as_secs_f64();
        runs_s.push(elapsed);
        first.get_or_insert(rendering);
        if let Some(companion) = companion {
            let mut spent = 0.0;
            for _ in 0..MAX_COMPANION_RUNS {
                let started = Instant::now();
                black_box(companion.render(&|_| {})?);
                let t = started.elapsed().as_secs_f64();
                companion_s.push(t);
                spent += t;
                if spent >= elapsed {
                    break;
                }
            }
        }
    }
    let rendering = first.context("no render was made")?;
    Ok(Measurement {
        image: rendering.image,
        timing: timing(runs_s, setup_s),
        alongside: companion.map(|_| timing(companion_s, 0.0)),
        evaluations: rendering.stats.evaluations,
    })
}

/// Times casting the primary rays alone, without shading, the same way
/// the renderer does (every pixel's sub-pixel offsets, rows in parallel):
/// the cost every method shares. `prepared` (made for `settings`'s image)
/// only casts: its kernels are not used.
pub fn measure_visibility(
    prepared: &Prepared<'_>,
    settings: &RenderSettings,
    repeats: Repeats,
) -> anyhow::Result<Timing> {
    let Prepared { renderer, setup_s } = prepared;
    let setup_s = *setup_s;
    let offsets = pixel_offsets(settings.spp);
    let cast = || -> u64 {
        (0..settings.height)
            .into_par_iter()
            .map(|y| {
                let mut hits = 0;
                for x in 0..settings.width {
                    for o in &offsets {
                        let seen = renderer.trace(x as f64 + o.x, y as f64 + o.y);
                        hits += u64::from(matches!(black_box(seen), Visible::Surface(_)));
                    }
                }
                hits
            })
            .sum()
    };
    let pool = match settings.threads {
        0 => None,
        threads => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .context("building the thread pool")?,
        ),
    };
    let mut runs_s = Vec::new();
    while repeats.again(&runs_s) {
        let started = Instant::now();
        let hits = match &pool {
            Some(pool) => pool.install(cast),
            None => cast(),
        };
        runs_s.push(started.elapsed().as_secs_f64());
        black_box(hits);
    }
    Ok(timing(runs_s, setup_s))
}

/// Times rendering `scene` with Lambert's D alone: every material's S
/// term dropped (k_s = 0), so the analytic method computes D only. Its
/// time is what any analytic method pays before S: the primary rays, the
/// light's projection and clipping and one arc tangent per edge.
pub fn measure_diffuse_only(
    scene: &Scene,
    settings: &RenderSettings,
    repeats: Repeats,
    companion: Option<&Renderer<'_>>,
) -> anyhow::Result<Measurement> {
    let mut diffuse = scene.clone();
    for material in &mut diffuse.materials {
        material.ks = 0.0;
    }
    measure(&diffuse, settings, repeats, companion)
}

/// The statistics of `runs_s`.
fn timing(runs_s: Vec<f64>, setup_s: f64) -> Timing {
    Timing {
        median_s: median(&runs_s),
        min_s: runs_s.iter().copied().fold(f64::INFINITY, f64::min),
        max_s: runs_s.iter().copied().fold(0.0, f64::max),
        runs_s,
        setup_s,
    }
}

/// The median of `values` (the mean of the middle two for an even count;
/// NaN for none).
pub fn median(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    match sorted.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => sorted[n / 2],
        n => 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]),
    }
}

/// The text that selects `method` on the command line (`points:28`).
pub fn spec(method: &Method) -> String {
    match method {
        Method::Chebyshev { tolerance } => format!("chebyshev:{tolerance:e}"),
        Method::Exact => "exact".into(),
        Method::Points { count } => format!("points:{count}"),
        Method::MonteCarlo { samples, seed } => format!("mc:{samples}:{seed}"),
        other => other.to_string(),
    }
}

/// One row of the table: a method, its time and its error.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// The method's family.
    pub family: Family,
    /// The method, as `--method` would take it (per light).
    pub method: String,
    /// K or N in total over the scene's lights (`None` for the analytic
    /// methods).
    pub parameter: Option<u32>,
    /// K or N per light.
    pub per_light: Option<u32>,
    /// Render times.
    pub timing: Timing,
    /// The Chebyshev renders timed in alternation with this row's (none
    /// for the Chebyshev row itself).
    pub chebyshev_alongside: Option<Timing>,
    /// Kernel evaluations of one render (shading points × lights).
    pub evaluations: u64,
    /// Root mean square error of the linear radiance.
    pub rmse: f64,
    /// Maximum absolute error of the linear radiance.
    pub max_abs: f64,
    /// Pixel `[x, y]` of the maximum error.
    pub max_abs_at: [u32; 2],
    /// `rmse / peak`.
    pub rel_rmse: f64,
    /// `max_abs / peak`.
    pub rel_max_abs: f64,
}

/// What a row is: its family and per-light parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowSpec {
    /// The family.
    pub family: Family,
    /// The kernel method.
    pub method: Method,
    /// K or N per light, for the sampled families.
    pub per_light: Option<u32>,
    /// The scene's number of lights.
    pub lights: u32,
}

impl Row {
    /// This row's time over the Chebyshev method's, from the renders timed
    /// in alternation with it, or against `chebyshev_s` without them.
    pub fn ratio_to_chebyshev(&self, chebyshev_s: f64) -> f64 {
        paired_ratio(&self.timing, self.chebyshev_alongside.as_ref(), chebyshev_s)
    }

    /// This row's time at the Chebyshev row's machine speed: its paired
    /// ratio times `chebyshev_s`, the Chebyshev row's median.
    pub fn paired_time_s(&self, chebyshev_s: f64) -> f64 {
        self.ratio_to_chebyshev(chebyshev_s) * chebyshev_s
    }

    /// The row for `measurement`, compared with `reference`.
    pub fn new(what: RowSpec, measurement: &Measurement, reference: &Image) -> anyhow::Result<Row> {
        let metrics: ErrorMetrics = compare(reference, &measurement.image)
            .with_context(|| format!("comparing {} with the reference", what.method))?;
        let peak = metrics.reference_peak.max(f64::MIN_POSITIVE);
        Ok(Row {
            family: what.family,
            method: spec(&what.method),
            parameter: what.per_light.map(|k| k * what.lights),
            per_light: what.per_light,
            timing: measurement.timing.clone(),
            chebyshev_alongside: measurement.alongside.clone(),
            evaluations: measurement.evaluations,
            rmse: metrics.rmse,
            max_abs: metrics.max_abs,
            max_abs_at: [metrics.max_abs_at.x, metrics.max_abs_at.y],
            rel_rmse: metrics.rmse / peak,
            rel_max_abs: metrics.max_abs / peak,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
        assert_eq!(median(&[7.0]), 7.0);
        assert!(median(&[]).is_nan());
    }

    #[test]
    fn fast_rows_render_again_until_the_time_is_reached_or_the_cap() {
        let repeats = Repeats {
            min_runs: 3,
            min_seconds: 0.5,
            max_runs: 31,
        };
        // Slow renders stop at the minimum count.
        assert!(repeats.again(&[0.4, 0.4]));
        assert!(!repeats.again(&[0.4, 0.4, 0.4]));
        // Fast ones go on until they add up to 0.5 s...
        assert!(repeats.again(&[0.1; 4]));
        assert!(!repeats.again(&[0.1; 5]));
        // ... but never past the cap.
        assert!(repeats.again(&[0.001; 30]));
        assert!(!repeats.again(&[0.001; 31]));
        // With no time asked for, the count alone decides.
        let fixed = Repeats {
            min_seconds: 0.0,
            ..repeats
        };
        assert!(!fixed.again(&[0.001; 3]));
    }

    #[test]
    fn specs_parse_back_to_the_method() {
        for method in [
            Method::Exact,
            Method::Chebyshev { tolerance: 1e-6 },
            Method::Points { count: 28 },
            Method::MonteCarlo {
                samples: 16,
                seed: 3,
            },
        ] {
            assert_eq!(spec(&method).parse::<Method>().unwrap(), method);
        }
    }
}
