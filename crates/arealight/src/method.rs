//! How the shading factors are computed: a closed set of methods.
//!
//! The analytic methods ([`Method::Chebyshev`], [`Method::Exact`]) compute
//! D by Lambert's closed form and S without sampling. The two baselines
//! ([`Method::Points`], [`Method::MonteCarlo`]) approximate both D and S,
//! for comparison with them.

use std::fmt;
use std::str::FromStr;

use crate::error::Error;
use crate::lobe::{MAX_TOLERANCE, MIN_TOLERANCE};

/// Largest supported Phong exponent.
pub const MAX_EXPONENT: f64 = 1e5;

/// [`Method::Auto`] uses the exact recurrence for integer exponents up to
/// this. Measured with `cargo bench -p arealight --bench kernel --
/// crossover` (medians per evaluation, quadrilateral / ten-vertex star, on
/// a loaded 2-core machine): at n = 16 the recurrence took 332 / 885 ns
/// and the table 366–401 / 1047–1110 ns at tolerances 1e-3 to 1e-9; at
/// n = 20, 380 / 1041 ns against 353–370 / 1018–1075 ns; at n = 24 the
/// table wins for both lights at every tolerance. The recurrence's cost
/// grows linearly in n and the table's does not, so the crossover lies
/// between 16 and 20 for both lights and all tolerances.
pub const EXACT_FASTER_UP_TO: f64 = 16.0;

/// Default absolute tolerance of the Chebyshev method on S.
pub const DEFAULT_TOLERANCE: f64 = 1e-6;

/// Seed of [`Method::MonteCarlo`] when none is given (`"mc:N"`).
pub const DEFAULT_SEED: u64 = 0;

/// Method for the shading factors: analytic S with Lambert's D, or one of
/// the sampling baselines for both.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Method {
    /// The paper's method (Tanaka–Takahashi 1991, eq. 13–25): signed pole
    /// triangles with the θ integral in closed form and the remaining
    /// integral H by Chebyshev series, tabulated per exponent so that the
    /// absolute error on S is at most `tolerance`.
    Chebyshev {
        /// Absolute error bound on S.
        tolerance: f64,
    },
    /// The boundary recurrence for axial moments (Arvo 1995), exact to
    /// rounding, for integer exponents only.
    Exact,
    /// S within `tolerance` by whichever analytic evaluator is faster: the
    /// exact recurrence for integer exponents up to
    /// 16 (exact, hence within any tolerance, and
    /// cheaper there than the table's look-ups: measured by the kernel
    /// bench), the Chebyshev table otherwise. The default method; the
    /// kernel's [`std::fmt::Display`] says which evaluator it chose.
    Auto {
        /// Absolute error bound on S.
        tolerance: f64,
    },
    /// The paper's baseline (Tanaka–Takahashi 1991, §4.4): the light
    /// replaced by `count` point lights on a regular grid over its area
    /// (over its triangles, for a non-parallelogram), each carrying its
    /// cell's share of the power; D and S both approximated.
    /// See `docs/model.md`, §Sampling baselines.
    Points {
        /// Number of point lights K ≥ 1.
        count: u32,
    },
    /// Monte Carlo direct lighting: `samples` directions per shading point,
    /// stratified and uniform in solid angle over the light's triangles
    /// (Arvo 1995), D and S estimated without bias. Deterministic: the
    /// generator of each point is seeded from `seed` and the point's
    /// position. See `docs/model.md`, §Sampling baselines.
    MonteCarlo {
        /// Samples per shading point N ≥ 1.
        samples: u32,
        /// Seed of the per-point generators.
        seed: u64,
    },
}

impl Method {
    /// Checks every parameter of the method: the Chebyshev tolerance in
    /// [1e-10, 0.1] (a finite number), K ≥ 1 point lights, N ≥ 1 samples.
    /// With [`Method::check_exponent`] this is everything
    /// [`crate::Kernel::new`] checks, so callers can validate user input
    /// without building a kernel.
    pub fn validate(&self) -> Result<(), Error> {
        match *self {
            Method::Chebyshev { tolerance } | Method::Auto { tolerance }
                if !(MIN_TOLERANCE..=MAX_TOLERANCE).contains(&tolerance) =>
            {
                Err(Error::InvalidTolerance {
                    value: tolerance,
                    min: MIN_TOLERANCE,
                    max: MAX_TOLERANCE,
                })
            }
            Method::Points { count: 0 } => Err(Error::InvalidParameter {
                what: "points: count",
                reason: "needs at least 1 point light, got 0".into(),
            }),
            Method::MonteCarlo { samples: 0, .. } => Err(Error::InvalidParameter {
                what: "mc: samples",
                reason: "needs at least 1 sample per point, got 0".into(),
            }),
            Method::Chebyshev { .. }
            | Method::Auto { .. }
            | Method::Exact
            | Method::Points { .. }
            | Method::MonteCarlo { .. } => Ok(()),
        }
    }

    /// Checks that the method can shade with Phong exponent `exponent`:
    /// finite and in [0, [`MAX_EXPONENT`]] for every method, and an integer
    /// for [`Method::Exact`].
    pub fn check_exponent(&self, exponent: f64) -> Result<(), Error> {
        if !(0.0..=MAX_EXPONENT).contains(&exponent) {
            return Err(Error::InvalidExponent {
                value: exponent,
                max: MAX_EXPONENT,
            });
        }
        match self {
            Method::Exact if exponent.fract() != 0.0 => {
                Err(Error::NonIntegerExponent { value: exponent })
            }
            Method::Chebyshev { .. }
            | Method::Auto { .. }
            | Method::Exact
            | Method::Points { .. }
            | Method::MonteCarlo { .. } => Ok(()),
        }
    }

    /// True for the sampling baselines, which approximate D as well as S.
    pub fn is_sampled(&self) -> bool {
        match self {
            Method::Chebyshev { .. } | Method::Auto { .. } | Method::Exact => false,
            Method::Points { .. } | Method::MonteCarlo { .. } => true,
        }
    }
}

impl Default for Method {
    fn default() -> Self {
        Method::Auto {
            tolerance: DEFAULT_TOLERANCE,
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Method::Chebyshev { tolerance } => write!(f, "chebyshev (tolerance {tolerance:e})"),
            Method::Auto { tolerance } => write!(f, "auto (tolerance {tolerance:e})"),
            Method::Exact => write!(f, "exact"),
            Method::Points { count } => write!(f, "points ({count} point lights)"),
            Method::MonteCarlo { samples, seed } => {
                write!(f, "monte carlo ({samples} samples per point, seed {seed})")
            }
        }
    }
}

impl FromStr for Method {
    type Err = Error;

    /// Parses `auto`, `auto:TOL`, `chebyshev`, `chebyshev:TOL`, `exact`,
    /// `points:K`, `mc:N` or `mc:N:SEED`.
    fn from_str(s: &str) -> Result<Self, Error> {
        let (name, arg) = match s.split_once(':') {
            Some((name, arg)) => (name, Some(arg)),
            None => (s, None),
        };
        let bad = |reason: String| Error::InvalidParameter {
            what: "method",
            reason,
        };
        match (name.trim().to_ascii_lowercase().as_str(), arg) {
            ("chebyshev", None) => Ok(Method::Chebyshev {
                tolerance: DEFAULT_TOLERANCE,
            }),
            ("auto", None) => Ok(Method::default()),
            ("auto", Some(t)) => {
                let tolerance = t
                    .trim()
                    .parse::<f64>()
                    .map_err(|_| bad(format!("cannot read tolerance {t:?} in {s:?}")))?;
                validated(Method::Auto { tolerance })
            }
            ("chebyshev", Some(t)) => {
                let tolerance = t
                    .trim()
                    .parse::<f64>()
                    .map_err(|_| bad(format!("cannot read tolerance {t:?} in {s:?}")))?;
                validated(Method::Chebyshev { tolerance })
            }
            ("exact", None) => Ok(Method::Exact),
            ("points", Some(k)) => {
                let count = parse_count(k, "point count", s)?;
                validated(Method::Points { count })
            }
            ("mc", Some(rest)) => {
                let (n, seed) = match rest.split_once(':') {
                    Some((n, seed)) => (n, Some(seed)),
                    None => (rest, None),
                };
                let samples = parse_count(n, "sample count", s)?;
                let seed = match seed {
                    Some(text) => text.trim().parse::<u64>().map_err(|_| {
                        bad(format!(
                            "cannot read seed {text:?} in {s:?} (an integer in [0, 2^64))"
                        ))
                    })?,
                    None => DEFAULT_SEED,
                };
                validated(Method::MonteCarlo { samples, seed })
            }
            ("points", None) | ("mc", None) => Err(bad(format!(
                "{s:?} needs a count: \"points:K\", \"mc:N\" or \"mc:N:SEED\""
            ))),
            _ => Err(bad(format!(
                "unknown method {s:?}; expected \"auto\", \"auto:TOL\", \"chebyshev\", \"chebyshev:TOL\", \"exact\", \
                 \"points:K\", \"mc:N\" or \"mc:N:SEED\""
            ))),
        }
    }
}

/// Reads a positive count (of points or samples) from `text` in `whole`.
fn parse_count(text: &str, what: &str, whole: &str) -> Result<u32, Error> {
    text.trim()
        .parse::<u32>()
        .map_err(|_| Error::InvalidParameter {
            what: "method",
            reason: format!("cannot read {what} {text:?} in {whole:?} (an integer in [1, 2^32))"),
        })
}

fn validated(method: Method) -> Result<Method, Error> {
    method.validate().map(|()| method)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_names() {
        assert_eq!("exact".parse::<Method>(), Ok(Method::Exact));
        assert_eq!(
            "chebyshev".parse::<Method>(),
            Ok(Method::Chebyshev {
                tolerance: DEFAULT_TOLERANCE
            })
        );
        assert_eq!("auto".parse::<Method>(), Ok(Method::default()));
        assert_eq!(
            "auto:1e-4".parse::<Method>(),
            Ok(Method::Auto { tolerance: 1e-4 })
        );
        assert_eq!(
            "chebyshev:1e-9".parse::<Method>(),
            Ok(Method::Chebyshev { tolerance: 1e-9 })
        );
        assert!("simpson".parse::<Method>().is_err());
        assert!(matches!(
            "chebyshev:1e-12".parse::<Method>(),
            Err(Error::InvalidTolerance { .. })
        ));
        assert!("chebyshev:x".parse::<Method>().is_err());
    }

    #[test]
    fn parses_sampling_baselines() {
        assert_eq!(
            "points:84".parse::<Method>(),
            Ok(Method::Points { count: 84 })
        );
        assert_eq!(
            "mc:16".parse::<Method>(),
            Ok(Method::MonteCarlo {
                samples: 16,
                seed: DEFAULT_SEED
            })
        );
        assert_eq!(
            "MC:16:12345".parse::<Method>(),
            Ok(Method::MonteCarlo {
                samples: 16,
                seed: 12345
            })
        );
        for bad in [
            "points",
            "points:",
            "points:-3",
            "points:2.5",
            "mc",
            "mc:x",
            "mc:4:",
            "mc:4:-1",
            "mc:4:1:2",
        ] {
            assert!(
                matches!(bad.parse::<Method>(), Err(Error::InvalidParameter { .. })),
                "{bad:?} was accepted"
            );
        }
        // Zero counts are rejected with the reason.
        let err = "points:0".parse::<Method>().unwrap_err();
        assert!(err.to_string().contains("at least 1 point light"), "{err}");
        let err = "mc:0:7".parse::<Method>().unwrap_err();
        assert!(err.to_string().contains("at least 1 sample"), "{err}");
    }

    #[test]
    fn display_names_the_parameters() {
        assert_eq!(
            Method::Points { count: 84 }.to_string(),
            "points (84 point lights)"
        );
        assert_eq!(
            Method::MonteCarlo {
                samples: 16,
                seed: 3
            }
            .to_string(),
            "monte carlo (16 samples per point, seed 3)"
        );
    }
}
