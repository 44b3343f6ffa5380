//! Errors for invalid input to the kernel.

use thiserror::Error;

/// Why a light, shading point, exponent or method was rejected.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A coordinate is NaN or infinite.
    #[error("{what} {index} has a non-finite coordinate ({value:?})")]
    NonFinite {
        /// Which input: "light vertex", "point", "normal", "view".
        what: &'static str,
        /// Index of the vertex (0 for single vectors).
        index: usize,
        /// The offending vector as given.
        value: [f64; 3],
    },
    /// Fewer than three distinct vertices, or all vertices collinear.
    #[error(
        "light polygon needs at least 3 distinct, non-collinear vertices (has {distinct} distinct)"
    )]
    TooFewVertices {
        /// Number of distinct vertices found.
        distinct: usize,
    },
    /// The polygon has (numerically) zero area: its vertices are collinear.
    #[error("light polygon has zero area (its vertices are collinear)")]
    ZeroArea,
    /// A vertex lies off the polygon's best-fit plane by more than the tolerance.
    #[error("light polygon is not planar: vertex {index} is {deviation:.3e} off its plane (tolerance {tolerance:.3e}, relative to the polygon's size)")]
    NonPlanar {
        /// The vertex farthest from the plane.
        index: usize,
        /// Its distance from the plane divided by the polygon's diameter.
        deviation: f64,
        /// The allowed relative deviation.
        tolerance: f64,
    },
    /// A direction vector has zero (or denormal) length.
    #[error("{what} has zero length")]
    ZeroLength {
        /// "normal" or "view".
        what: &'static str,
    },
    /// The Phong exponent is negative, NaN or too large.
    #[error("Phong exponent must be finite and in [0, {max}], got {value}")]
    InvalidExponent {
        /// The exponent given.
        value: f64,
        /// The largest supported exponent.
        max: f64,
    },
    /// The tolerance of the Chebyshev method is out of range.
    #[error("tolerance must be in [{min:e}, {max}], got {value}")]
    InvalidTolerance {
        /// The tolerance given.
        value: f64,
        /// Smallest supported tolerance.
        min: f64,
        /// Largest supported tolerance.
        max: f64,
    },
    /// The exact (recurrence) mode only exists for integer exponents.
    #[error("exact mode needs an integer exponent, got {value}")]
    NonIntegerExponent {
        /// The exponent given.
        value: f64,
    },
    /// A parameter of a sampling method is out of range.
    #[error("{what}: {reason}")]
    InvalidParameter {
        /// Which parameter.
        what: &'static str,
        /// What is wrong with it.
        reason: String,
    },
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, Error>;
