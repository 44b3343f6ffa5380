//! Equal-error speedups: how long a baseline takes to match the analytic
//! image's error, over the analytic method's time.
//!
//! A baseline family is a sequence of rows (time t_i, error e_i) with
//! errors falling as K or N grows. For a target error e*:
//!
//! * the first row with e_i ≤ e* bounds the baseline's equal-error time
//!   from above, and the row before it (e_{i−1} > e*) from below, if the
//!   error falls monotonically between rows;
//! * the estimate between them interpolates log t linearly in log e;
//! * when no row reaches e*, the last row's time is a lower bound, and a
//!   least-squares line through the last rows in log e against log t
//!   extrapolates an estimate, reported as such.

use serde::Serialize;

use super::measure::Row;
use super::plan::Family;

/// A fitted line must fall at least this steeply (in log e per log t) to
/// extrapolate from: flatter means the family has stopped converging in
/// the measured range, and any extrapolation would be meaningless.
pub const MIN_CONVERGENCE_SLOPE: f64 = 0.1;

/// Rows used for the extrapolating fit (the last ones).
pub const FIT_ROWS: usize = 3;

/// Which error is matched.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// Maximum absolute error of the linear radiance.
    MaxAbs,
    /// Root mean square error of the linear radiance.
    Rmse,
}

impl Metric {
    /// This metric of `row`.
    pub fn of(self, row: &Row) -> f64 {
        match self {
            Metric::MaxAbs => row.max_abs,
            Metric::Rmse => row.rmse,
        }
    }

    /// Name for tables.
    pub fn label(self) -> &'static str {
        match self {
            Metric::MaxAbs => "max abs error",
            Metric::Rmse => "RMSE",
        }
    }
}

/// Which definition of "equal" a target follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Equality {
    /// No larger than the Chebyshev image's error, or below the
    /// 1/1000-of-peak floor, whichever is larger.
    WithFloor,
    /// No larger than the Chebyshev image's error.
    Strict,
}

impl Equality {
    /// Words for tables.
    pub fn label(self) -> &'static str {
        match self {
            Equality::WithFloor => "max(Chebyshev's, peak/1000)",
            Equality::Strict => "Chebyshev's",
        }
    }
}

/// An error to match.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Target {
    /// The metric.
    pub metric: Metric,
    /// Its definition.
    pub equality: Equality,
    /// The error value.
    pub value: f64,
}

/// One measured row of a family: cost and error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Point {
    /// K or N (total over the lights).
    pub parameter: u32,
    /// Median render time, seconds.
    pub time_s: f64,
    /// The matched error.
    pub error: f64,
}

/// Where a family's rows meet a target error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum EqualCost {
    /// The first row already meets the target: the equal-error time is at
    /// most that row's.
    AtMost {
        /// The first row.
        first: Point,
    },
    /// Between the last row that misses the target and the first that
    /// meets it.
    Between {
        /// The last row with a larger error.
        missed: Point,
        /// The first row with an error at most the target.
        met: Point,
        /// log-log interpolated time at the target error.
        time_s: f64,
        /// log-log interpolated K or N.
        parameter: f64,
    },
    /// No row meets the target: the equal-error time exceeds the last
    /// row's.
    NotReached {
        /// The last (most expensive) row measured.
        last: Point,
        /// Time where the fitted line reaches the target, if the rows
        /// converge (an extrapolation, not a measurement).
        extrapolated_time_s: Option<f64>,
        /// K or N there, assuming time proportional to it.
        extrapolated_parameter: Option<f64>,
    },
    /// The family has no rows.
    NoRows,
}

/// Where the rows (in order of growing cost) meet `target`.
pub fn equal_cost(points: &[Point], target: f64) -> EqualCost {
    let Some(last) = points.last().copied() else {
        return EqualCost::NoRows;
    };
    match points.iter().position(|p| p.error <= target) {
        Some(0) => EqualCost::AtMost { first: points[0] },
        Some(i) => {
            let (missed, met) = (points[i - 1], points[i]);
            let (time_s, parameter) = interpolate(missed, met, target);
            EqualCost::Between {
                missed,
                met,
                time_s,
                parameter,
            }
        }
        None => {
            let fit = extrapolate(&points[points.len().saturating_sub(FIT_ROWS)..], target);
            EqualCost::NotReached {
                last,
                extrapolated_time_s: fit,
                extrapolated_parameter: fit.map(|t| last.parameter as f64 * t / last.time_s),
            }
        }
    }
}

/// Time and parameter at `target` on the log-log segment from `a`
/// (error above the target) to `b` (at or below it).
fn interpolate(a: Point, b: Point, target: f64) -> (f64, f64) {
    let ln = |x: f64| x.max(f64::MIN_POSITIVE).ln();
    let span = ln(a.error) - ln(b.error);
    // f: 0 at a, 1 at b; a flat segment (equal errors) takes b.
    let f = if span > 0.0 {
        ((ln(a.error) - ln(target)) / span).clamp(0.0, 1.0)
    } else {
        1.0
    };
    let lerp = |x: f64, y: f64| (ln(x) + f * (ln(y) - ln(x))).exp();
    (
        lerp(a.time_s, b.time_s),
        lerp(a.parameter as f64, b.parameter as f64),
    )
}

/// The time at which the least-squares line log e = c + s log t through
/// `points` reaches `target`, if it falls (s ≤ −[`MIN_CONVERGENCE_SLOPE`]).
fn extrapolate(points: &[Point], target: f64) -> Option<f64> {
    let usable: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.time_s > 0.0 && p.error > 0.0)
        .map(|p| (p.time_s.ln(), p.error.ln()))
        .collect();
    if usable.len() < 2 || target <= 0.0 {
        return None;
    }
    let n = usable.len() as f64;
    let mean_x = usable.iter().map(|p| p.0).sum::<f64>() / n;
    let mean_y = usable.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = usable.iter().map(|p| (p.0 - mean_x).powi(2)).sum();
    let sxy: f64 = usable.iter().map(|p| (p.0 - mean_x) * (p.1 - mean_y)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    if slope > -MIN_CONVERGENCE_SLOPE {
        return None;
    }
    Some((mean_x + (target.ln() - mean_y) / slope).exp())
}

/// A speedup with the bounds the measured rows give it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bounds {
    /// The speedup the measured rows establish (if the error falls
    /// monotonically between rows).
    pub at_least: Option<f64>,
    /// The largest speedup the measured rows allow.
    pub at_most: Option<f64>,
    /// Interpolated (or, when not reached, extrapolated) speedup.
    pub estimate: Option<f64>,
}

impl Bounds {
    /// The bounds of `cost` as ratios by `ratio` (a time to a speedup).
    fn new(cost: &EqualCost, ratio: impl Fn(f64) -> f64) -> Self {
        let (at_least, at_most, estimate) = match *cost {
            EqualCost::AtMost { first } => (None, Some(ratio(first.time_s)), None),
            EqualCost::Between {
                missed,
                met,
                time_s,
                ..
            } => (
                Some(ratio(missed.time_s)),
                Some(ratio(met.time_s)),
                Some(ratio(time_s)),
            ),
            EqualCost::NotReached {
                last,
                extrapolated_time_s,
                ..
            } => (
                Some(ratio(last.time_s)),
                None,
                extrapolated_time_s.map(&ratio),
            ),
            EqualCost::NoRows => (None, None, None),
        };
        Self {
            at_least,
            at_most,
            estimate,
        }
    }
}

/// The analytic method's advantage over one baseline family at equal error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Speedup {
    /// The baseline.
    pub family: Family,
    /// The error to match.
    pub target: Target,
    /// The Chebyshev method's median render time.
    pub chebyshev_time_s: f64,
    /// Casting the primary rays alone, which every method pays.
    pub visibility_time_s: f64,
    /// Where the baseline meets the target.
    pub cost: EqualCost,
    /// Ratio of render times: `t_baseline / t_chebyshev`.
    pub render: Bounds,
    /// Ratio of shading times, the primary rays' time taken off both:
    /// `(t_baseline − t_rays) / (t_chebyshev − t_rays)` (`None` when the
    /// Chebyshev render is not measurably slower than the rays alone).
    pub shading: Option<Bounds>,
}

impl Speedup {
    /// The speedup of the Chebyshev method over the family with `points`
    /// (in order of growing cost), at the `target` error.
    pub fn new(family: Family, target: Target, times: Times, points: &[Point]) -> Self {
        let cost = equal_cost(points, target.value);
        let Times {
            chebyshev_s: tc,
            visibility_s: tv,
        } = times;
        let render = Bounds::new(&cost, |t| t / tc);
        let shading = (tc > tv).then(|| Bounds::new(&cost, |t| (t - tv) / (tc - tv)));
        Self {
            family,
            target,
            chebyshev_time_s: tc,
            visibility_time_s: tv,
            cost,
            render,
            shading,
        }
    }

    /// One line: the speedup with its bounds and how it was found.
    pub fn summary(&self) -> String {
        let k = self.family.parameter_symbol();
        let b = &self.render;
        let x = |v: Option<f64>| v.map_or("?".to_string(), format_ratio);
        let shading = self.shading_text();
        match self.cost {
            EqualCost::AtMost { first } => format!(
                "at most {} (already reached at {k} = {}){shading}",
                x(b.at_most),
                first.parameter
            ),
            EqualCost::Between {
                missed,
                met,
                parameter,
                ..
            } => format!(
                "{} (log-log interpolated at {k} ≈ {:.0}; measured bracket {}–{} between {k} = {} and {}){shading}",
                x(b.estimate),
                parameter,
                x(b.at_least),
                x(b.at_most),
                missed.parameter,
                met.parameter
            ),
            EqualCost::NotReached {
                last,
                extrapolated_parameter,
                ..
            } => {
                let extrapolated = match (b.estimate, extrapolated_parameter) {
                    (Some(e), Some(p)) => format!(
                        "; extrapolated ≈ {} at {k} ≈ {}",
                        format_ratio(e),
                        format_count(p)
                    ),
                    _ => String::new(),
                };
                format!(
                    "> {} (not reached at {k} = {}, error {:.3e} > {:.3e}{extrapolated}){shading}",
                    x(b.at_least),
                    last.parameter,
                    last.error,
                    self.target.value
                )
            }
            EqualCost::NoRows => "no rows".into(),
        }
    }
}

impl Speedup {
    /// `; shading time alone ≈ X×` with the bounds that apply.
    fn shading_text(&self) -> String {
        let Some(b) = self.shading else {
            return String::new();
        };
        let text = match (self.cost, b.at_least, b.at_most, b.estimate) {
            (EqualCost::Between { .. }, Some(lo), Some(hi), Some(e)) => format!(
                "≈ {} ({}–{})",
                format_ratio(e),
                format_ratio(lo),
                format_ratio(hi)
            ),
            (EqualCost::NotReached { .. }, Some(lo), _, Some(e)) => {
                format!("> {}, extrapolated ≈ {}", format_ratio(lo), format_ratio(e))
            }
            (EqualCost::NotReached { .. }, Some(lo), _, None) => format!("> {}", format_ratio(lo)),
            (EqualCost::AtMost { .. }, _, Some(hi), _) => format!("≤ {}", format_ratio(hi)),
            _ => return String::new(),
        };
        format!("; shading time alone {text}")
    }
}

/// The times a speedup is relative to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Times {
    /// The Chebyshev method's median render time.
    pub chebyshev_s: f64,
    /// The primary rays' median time alone.
    pub visibility_s: f64,
}

/// `12.3×`, `4.56×`, `1234×`, `1.2e6×`.
pub fn format_ratio(r: f64) -> String {
    if !r.is_finite() {
        format!("{r}×")
    } else if r >= 1e5 {
        format!("{r:.1e}×")
    } else if r >= 100.0 {
        format!("{r:.0}×")
    } else if r >= 10.0 {
        format!("{r:.1}×")
    } else {
        format!("{r:.2}×")
    }
}

/// A large count, rounded: `12345`, `1.2e7`.
fn format_count(p: f64) -> String {
    if p >= 1e6 {
        format!("{p:.1e}")
    } else {
        format!("{p:.0}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rmse(value: f64) -> Target {
        Target {
            metric: Metric::Rmse,
            equality: Equality::Strict,
            value,
        }
    }

    fn times(chebyshev_s: f64, visibility_s: f64) -> Times {
        Times {
            chebyshev_s,
            visibility_s,
        }
    }

    fn p(parameter: u32, time_s: f64, error: f64) -> Point {
        Point {
            parameter,
            time_s,
            error,
        }
    }

    #[test]
    fn interpolation_is_exact_on_a_power_law() {
        // e = t^(-1/2): e* = 0.25 is reached at t = 16, between t = 4 and 64.
        let rows = [p(1, 1.0, 1.0), p(4, 4.0, 0.5), p(64, 64.0, 0.125)];
        let EqualCost::Between {
            missed,
            met,
            time_s,
            parameter,
        } = equal_cost(&rows, 0.25)
        else {
            panic!("not bracketed")
        };
        assert_eq!((missed.parameter, met.parameter), (4, 64));
        assert!((time_s - 16.0).abs() < 1e-9, "{time_s}");
        assert!((parameter - 16.0).abs() < 1e-9, "{parameter}");
        let s = Speedup::new(Family::MonteCarlo, rmse(0.25), times(0.5, 0.0), &rows);
        assert!((s.render.estimate.unwrap() - 32.0).abs() < 1e-9);
        assert_eq!(s.render.at_least, Some(8.0));
        assert_eq!(s.render.at_most, Some(128.0));
        // Shading alone: the rays' 0.25 s off every time.
        let s = Speedup::new(Family::MonteCarlo, rmse(0.25), times(0.5, 0.25), &rows);
        let shading = s.shading.unwrap();
        assert!((shading.estimate.unwrap() - 63.0).abs() < 1e-9);
        assert_eq!(shading.at_least, Some(15.0));
    }

    #[test]
    fn extrapolation_follows_the_fitted_rate_and_is_only_a_lower_bound() {
        // e = t^(-1/2) again, target 1/32 → t = 1024, beyond the last row.
        let rows = [p(1, 1.0, 1.0), p(4, 4.0, 0.5), p(16, 16.0, 0.25)];
        let s = Speedup::new(Family::MonteCarlo, rmse(1.0 / 32.0), times(2.0, 0.0), &rows);
        let EqualCost::NotReached {
            last,
            extrapolated_time_s,
            extrapolated_parameter,
        } = s.cost
        else {
            panic!("reached?")
        };
        assert_eq!(last.parameter, 16);
        assert!((extrapolated_time_s.unwrap() - 1024.0).abs() < 1e-6);
        assert!((extrapolated_parameter.unwrap() - 1024.0).abs() < 1e-6);
        assert_eq!(s.render.at_least, Some(8.0));
        assert_eq!(s.render.at_most, None);
        assert!(s.summary().starts_with("> 8.00×"), "{}", s.summary());
    }

    #[test]
    fn stalled_families_are_not_extrapolated() {
        let rows = [p(1, 1.0, 0.5), p(2, 2.0, 0.49), p(4, 4.0, 0.5)];
        let EqualCost::NotReached {
            extrapolated_time_s,
            ..
        } = equal_cost(&rows, 0.1)
        else {
            panic!()
        };
        assert_eq!(extrapolated_time_s, None);
    }

    #[test]
    fn a_first_row_that_meets_the_target_gives_only_an_upper_bound() {
        let rows = [p(84, 2.0, 0.01), p(108, 3.0, 0.005)];
        let s = Speedup::new(Family::Points, rmse(0.02), times(1.0, 1.0), &rows);
        assert!(matches!(s.cost, EqualCost::AtMost { .. }));
        let b = s.render;
        assert_eq!((b.at_least, b.at_most, b.estimate), (None, Some(2.0), None));
        // No shading ratio when the Chebyshev render is no slower than the rays.
        assert_eq!(s.shading, None);
        assert_eq!(equal_cost(&[], 1.0), EqualCost::NoRows);
    }

    #[test]
    fn ratios_are_formatted_by_size() {
        assert_eq!(format_ratio(3.25), "3.25×");
        assert_eq!(format_ratio(32.54), "32.5×");
        assert_eq!(format_ratio(325.4), "325×");
        assert_eq!(format_ratio(3.2e6), "3.2e6×");
    }
}
