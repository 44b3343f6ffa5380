//! How the specular factor is computed: a closed set of methods.

use std::fmt;
use std::str::FromStr;

use crate::error::Error;

/// Default absolute tolerance of the Chebyshev method on S.
pub const DEFAULT_TOLERANCE: f64 = 1e-6;

/// Method for the specular factor S (D always uses Lambert's closed form).
#[derive(Debug, Clone, Copy, PartialEq)]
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
}

impl Default for Method {
    fn default() -> Self {
        Method::Chebyshev {
            tolerance: DEFAULT_TOLERANCE,
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Method::Chebyshev { tolerance } => write!(f, "chebyshev (tolerance {tolerance:e})"),
            Method::Exact => write!(f, "exact"),
        }
    }
}

impl FromStr for Method {
    type Err = Error;

    /// Parses `chebyshev`, `chebyshev:TOL` or `exact`.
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
            ("chebyshev", None) => Ok(Method::default()),
            ("chebyshev", Some(t)) => t
                .trim()
                .parse::<f64>()
                .map(|tolerance| Method::Chebyshev { tolerance })
                .map_err(|_| bad(format!("cannot read tolerance {t:?} in {s:?}"))),
            ("exact", None) => Ok(Method::Exact),
            _ => Err(bad(format!(
                "unknown method {s:?}; expected \"chebyshev\", \"chebyshev:TOL\" or \"exact\""
            ))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_names() {
        assert_eq!("exact".parse::<Method>(), Ok(Method::Exact));
        assert_eq!("chebyshev".parse::<Method>(), Ok(Method::default()));
        assert_eq!(
            "chebyshev:1e-9".parse::<Method>(),
            Ok(Method::Chebyshev { tolerance: 1e-9 })
        );
        assert!("simpson".parse::<Method>().is_err());
        assert!("chebyshev:x".parse::<Method>().is_err());
    }
}
