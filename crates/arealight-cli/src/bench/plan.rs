//! What the bench measures: image size, repetitions, and the rows of each
//! method family with the rules that end a family.

use arealight::Method;
use serde::Serialize;

/// The point counts of the paper's comparison (Tanaka–Takahashi 1991,
/// §4.4): 84 points take about the analytic method's time, 108 take 1.3×
/// it, about 243 are needed for similar quality. They are totals over the
/// light (Fig. 9's three stripes get a third each: 28, 36, 81).
pub const PAPER_POINT_COUNTS: [u32; 3] = [84, 108, 243];

/// Past the paper's counts, each point-light row doubles K.
pub const POINT_GROWTH: u32 = 2;

/// Largest total point count tried.
pub const MAX_POINTS: u32 = 1 << 20;

/// The first Monte Carlo rows, in samples per light per shading point.
pub const MC_START_PER_LIGHT: [u32; 3] = [1, 4, 16];

/// Past the first rows, each Monte Carlo row multiplies N by this (halving
/// the expected RMSE).
pub const MC_GROWTH: u32 = 4;

/// Largest samples per light per shading point tried.
pub const MAX_MC_PER_LIGHT: u32 = 1 << 20;

/// Default image size: every row of the three cases, repeated, fits in
/// about two minutes on two idle cores (the row limits below scale with
/// the machine's speed, so a loaded machine takes proportionally longer).
pub const DEFAULT_SIZE: (u32, u32) = (192, 144);

/// Image size of `--quick`.
pub const QUICK_SIZE: (u32, u32) = (48, 36);

/// Timed renders per row by default; the median is reported.
pub const DEFAULT_REPEATS: u32 = 3;

/// Timed renders per row in `--quick`.
pub const QUICK_REPEATS: u32 = 2;

/// A row renders again, past its repeats, until its renders add up to
/// this many seconds: a 15 ms render timed three times gives a median
/// that moves by tens of percent with the machine's load, thirty renders
/// one that is stable to a few percent. Slow rows are unaffected.
pub const DEFAULT_MIN_TIMED_SECONDS: f64 = 0.5;

/// The cap on those extra renders.
pub const MAX_RUNS: u32 = 31;

/// A family is not extended past a row when the next one is predicted
/// (linearly in K or N from the last row) to take longer than this many
/// times the Chebyshev render: enough for a measured lower bound to decide
/// a 100× target whatever the growth factor (×4 at most) leaves as the
/// last row (400×), with room for the prediction's noise and for the
/// sharp case's last point-light row (~3 s at the default size).
pub const DEFAULT_MAX_ROW_RATIO: f64 = 600.0;

/// ... or longer than this many seconds, whichever is smaller (keeps the
/// whole bench within minutes when the analytic render is slow).
pub const DEFAULT_MAX_ROW_SECONDS: f64 = 20.0;

/// The equal-quality floor: an error below this fraction of the
/// reference's peak counts as equal to the analytic image's, whichever is
/// larger (the benchmark's definition of "equal quality").
pub const QUALITY_FLOOR: f64 = 1e-3;

/// A family of methods: one row each, or a sequence of rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// Exact mode (the reference).
    Exact,
    /// The paper's method.
    Chebyshev,
    /// K point lights (the paper's baseline).
    Points,
    /// Monte Carlo with N solid-angle samples.
    MonteCarlo,
}

impl Family {
    /// Short name for tables.
    pub fn label(self) -> &'static str {
        match self {
            Family::Exact => "exact",
            Family::Chebyshev => "chebyshev",
            Family::Points => "points",
            Family::MonteCarlo => "monte carlo",
        }
    }

    /// The name in bench.json and bench.csv.
    pub fn key(self) -> &'static str {
        match self {
            Family::Exact => "exact",
            Family::Chebyshev => "chebyshev",
            Family::Points => "points",
            Family::MonteCarlo => "monte_carlo",
        }
    }

    /// The symbol of a family's parameter.
    pub fn parameter_symbol(self) -> &'static str {
        match self {
            Family::Exact | Family::Chebyshev => "",
            Family::Points => "K",
            Family::MonteCarlo => "N",
        }
    }
}

/// Everything the bench needs to know about how to measure.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Samples per pixel (one: the methods are compared per shading point).
    pub spp: u32,
    /// Worker threads (0: every core).
    pub threads: usize,
    /// Timed renders per row, at least.
    pub repeats: u32,
    /// More renders, up to [`MAX_RUNS`], until they add up to this many
    /// seconds (0 in `--quick`).
    pub min_timed_seconds: f64,
    /// Chebyshev tolerance on S.
    pub tolerance: f64,
    /// See [`DEFAULT_MAX_ROW_RATIO`].
    pub max_row_ratio: f64,
    /// See [`DEFAULT_MAX_ROW_SECONDS`].
    pub max_row_seconds: f64,
    /// `--quick`: fixed short lists, no extension.
    pub quick: bool,
}

/// The sequence of rows of a sampled family in one scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Sequence {
    /// Rows always measured, as per-light parameters.
    pub start: Vec<u32>,
    /// Whether to go on past `start` until equal quality or a limit.
    pub extend: bool,
    /// Factor between successive rows past `start`.
    pub growth: u32,
    /// Largest per-light parameter.
    pub max: u32,
}

impl Plan {
    /// The rows of `family` for a scene with `lights` lights (`None` for
    /// the single-row families).
    pub fn sequence(&self, family: Family, lights: u32) -> Option<Sequence> {
        let lights = lights.max(1);
        match (family, self.quick) {
            (Family::Exact | Family::Chebyshev, _) => None,
            (Family::Points, false) => Some(Sequence {
                start: PAPER_POINT_COUNTS
                    .iter()
                    .map(|&k| per_light(k, lights))
                    .collect(),
                extend: true,
                growth: POINT_GROWTH,
                max: MAX_POINTS / lights,
            }),
            (Family::Points, true) => Some(Sequence {
                start: [84, 243, 972].map(|k| per_light(k, lights)).to_vec(),
                extend: false,
                growth: POINT_GROWTH,
                max: MAX_POINTS / lights,
            }),
            (Family::MonteCarlo, false) => Some(Sequence {
                start: MC_START_PER_LIGHT.to_vec(),
                extend: true,
                growth: MC_GROWTH,
                max: MAX_MC_PER_LIGHT,
            }),
            (Family::MonteCarlo, true) => Some(Sequence {
                start: vec![1, 16, 256],
                extend: false,
                growth: MC_GROWTH,
                max: MAX_MC_PER_LIGHT,
            }),
        }
    }

    /// The longest predicted render a family is extended to, given the
    /// Chebyshev render's time.
    pub fn row_limit_s(&self, chebyshev_s: f64) -> f64 {
        (self.max_row_ratio * chebyshev_s).min(self.max_row_seconds)
    }

    /// The kernel method of `family` with per-light parameter `parameter`.
    pub fn method(&self, family: Family, parameter: u32) -> Method {
        match family {
            Family::Exact => Method::Exact,
            Family::Chebyshev => Method::Chebyshev {
                tolerance: self.tolerance,
            },
            Family::Points => Method::Points { count: parameter },
            Family::MonteCarlo => Method::MonteCarlo {
                samples: parameter,
                seed: arealight::DEFAULT_SEED,
            },
        }
    }
}

/// A total count over `lights` lights as a per-light count (at least 1).
fn per_light(total: u32, lights: u32) -> u32 {
    ((total as f64 / lights as f64).round() as u32).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(quick: bool) -> Plan {
        Plan {
            width: 8,
            height: 6,
            spp: 1,
            threads: 1,
            repeats: 1,
            min_timed_seconds: 0.0,
            tolerance: 1e-6,
            max_row_ratio: 10.0,
            max_row_seconds: 1.0,
            quick,
        }
    }

    #[test]
    fn the_paper_counts_are_totals_over_the_flags_stripes() {
        // Tanaka–Takahashi 1991, §4.4: 84, 108, 243 points for the flag.
        let s = plan(false).sequence(Family::Points, 3).unwrap();
        assert_eq!(s.start, vec![28, 36, 81]);
        let s = plan(false).sequence(Family::Points, 1).unwrap();
        assert_eq!(s.start, vec![84, 108, 243]);
        assert!(s.extend);
    }

    #[test]
    fn the_row_limit_is_the_smaller_of_ratio_and_seconds() {
        let p = plan(false);
        assert_eq!(p.row_limit_s(0.05), 0.5);
        assert_eq!(p.row_limit_s(0.5), 1.0);
    }

    #[test]
    fn quick_lists_grow_and_do_not_extend() {
        for family in [Family::Points, Family::MonteCarlo] {
            let s = plan(true).sequence(family, 1).unwrap();
            assert!(!s.extend);
            assert!(s.start.windows(2).all(|w| w[0] < w[1]), "{:?}", s.start);
        }
        assert!(plan(true).sequence(Family::Chebyshev, 1).is_none());
    }
}
