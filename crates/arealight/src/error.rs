//! Errors for invalid input to the kernel.

use thiserror::Error;

/// Why a light, region, shading point, exponent or method was rejected.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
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
    /// No table of the supported sizes reaches the target error of K that
    /// the tolerance needs for this many edges.
    #[error(
        "the Chebyshev table for n = {exponent} cannot reach tolerance {tolerance:e} on regions \
         with {edges} edges in the lobe's cone: K needs error {target:.2e}, the finest grid \
         measured {measured:.2e}"
    )]
    ToleranceUnreachable {
        /// The Phong exponent.
        exponent: f64,
        /// The requested tolerance on S.
        tolerance: f64,
        /// The edge budget of the table.
        edges: usize,
        /// The target maximum error of K.
        target: f64,
        /// The smallest error measured.
        measured: f64,
    },
    /// The exact (recurrence) mode only exists for integer exponents.
    #[error("exact mode needs an integer exponent, got {value}")]
    NonIntegerExponent {
        /// The exponent given.
        value: f64,
    },
    /// A region was given no contour at all.
    #[error("a region needs at least one contour, got none")]
    NoContours,
    /// The signed areas of a region's contours cancel.
    #[error(
        "the contours' signed areas cancel: a region needs a positive net area (outer \
         boundaries counter-clockwise seen from the front, holes clockwise)"
    )]
    NoNetArea,
    /// What is wrong with one contour of a region of several contours.
    #[error("contour {contour}: {error}")]
    Contour {
        /// Index of the contour in the given list.
        contour: usize,
        /// What is wrong with it.
        error: Box<Error>,
    },
    /// Two edges of one contour cross: the outline is not simple.
    #[error(
        "light polygon is self-intersecting: its edge {}–{} crosses its edge {}–{}",
        edge[0], edge[1], other[0], other[1]
    )]
    SelfIntersecting {
        /// The first edge, by the indices of its two vertices as given.
        edge: [usize; 2],
        /// The edge it crosses.
        other: [usize; 2],
    },
    /// Edges of two different contours of a region cross.
    #[error(
        "contours cross: edge {}–{} of contour {contour} crosses edge {}–{} of contour {other_contour}",
        edge[0], edge[1], other_edge[0], other_edge[1]
    )]
    ContoursCross {
        /// The first contour.
        contour: usize,
        /// Its edge, by the indices of its two vertices as given.
        edge: [usize; 2],
        /// The other contour.
        other_contour: usize,
        /// Its edge.
        other_edge: [usize; 2],
    },
    /// A contour is wrongly nested: a hole outside every outer boundary,
    /// overlapping pieces, or a contour running the wrong way.
    #[error("{}", misnested(*contour, *contours, *winding))]
    Misnested {
        /// The contour.
        contour: usize,
        /// Number of contours in the region.
        contours: usize,
        /// Winding number of all contours together beside it (must be 1
        /// on its inner side and 0 on its outer side).
        winding: i64,
    },
    /// The shadows' boundary edges do not close up, so no boolean can
    /// subtract them: an `interior` occluder of
    /// [`crate::CoplanarPyramid::visible_among`] has an edge that no
    /// candidate cancels.
    #[error(
        "the shadows' boundary does not close up at {at:?} on the light's plane: an interior \
         occluder has an edge that no candidate cancels (its neighbour left out of both lists, \
         clipped by the pyramid, or facing the point the other way)"
    )]
    OpenShadowBoundary {
        /// Where, on the light's plane.
        at: [f64; 3],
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

fn misnested(contour: usize, contours: usize, winding: i64) -> String {
    match winding {
        0 => format!(
            "contour {contour} of {contours} is not inside an outer boundary: a hole (clockwise \
             seen from the front) must lie inside a counter-clockwise outer boundary"
        ),
        w if w > 1 => format!(
            "contour {contour} of {contours} overlaps another contour (winding number {w}): \
             pieces of a region must be disjoint or share only edges and vertices"
        ),
        w => format!(
            "contour {contour} of {contours} lies inside a hole it does not fill (winding \
             number {w}): holes must not overlap or nest"
        ),
    }
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, Error>;
