//! How finely a curved light is polygonised: a tolerance on D and S, or a
//! fixed segment count.

use crate::error::{Error, Result};

/// Default largest error in D and in S caused by polygonising a curved
/// light ([`Resolution::Tolerance`]).
pub const DEFAULT_SHAPE_TOLERANCE: f64 = 1e-4;

/// Smallest accepted shape tolerance: the bounds are first order in a
/// strip width ~ (π/K)², so below ~1e-8 they would ask for more than
/// [`MAX_SEGMENTS`] segments at ordinary distances (light size ~ distance).
pub const MIN_SHAPE_TOLERANCE: f64 = 1e-8;

/// Largest accepted shape tolerance: D and S lie in [0, 1], so an error
/// of more than a tenth of their range is no approximation at all.
pub const MAX_SHAPE_TOLERANCE: f64 = 0.1;

/// Fewest segments of a polygonised curve: three is the smallest polygon;
/// the K-fold symmetry the sphere's moment matching relies on needs K ≥ 3.
pub const MIN_SEGMENTS: u32 = 3;

/// Most segments of one polygonised curve per shading point. The bounds
/// grow without limit as P nears the light's surface (or a disk's or a
/// cylinder end's rim); where they ask for more than this, the count is
/// capped here and the error may exceed the tolerance.
pub const MAX_SEGMENTS: u32 = 1 << 14;

/// Fewest segments a tolerance-driven curve gets, whatever the bound says:
/// keeps polygons of far-away lights round enough to look round in
/// reflections (the error bound is met either way).
pub const MIN_ADAPTIVE_SEGMENTS: u32 = 8;

/// How a curved light (sphere, disk, cylinder) is polygonised per shading
/// point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Resolution {
    /// Choose the segment count per shading point so that the error of the
    /// polygonal approximation is at most this, in D and in S separately
    /// (absolute: D and S lie in [0, 1]).
    Tolerance(f64),
    /// A fixed number of segments per curve (per full circle for the
    /// cylinder's end curves).
    Segments(u32),
}

impl Default for Resolution {
    fn default() -> Self {
        Resolution::Tolerance(DEFAULT_SHAPE_TOLERANCE)
    }
}

impl Resolution {
    /// The resolution from a scene file's optional `tolerance` and
    /// `segments` keys: at most one may be given; neither gives the default
    /// tolerance. Errors name the key; callers add the light.
    pub fn from_keys(tolerance: Option<f64>, segments: Option<i64>) -> Result<Self> {
        let resolution = match (tolerance, segments) {
            (Some(_), Some(_)) => {
                return Err(Error::InvalidParameter {
                    what: "tolerance, segments",
                    reason: "give either `tolerance` or `segments`, not both".into(),
                })
            }
            (Some(t), None) => Resolution::Tolerance(t),
            (None, Some(k)) => {
                Resolution::Segments(u32::try_from(k).map_err(|_| Error::InvalidParameter {
                    what: "segments",
                    reason: format!(
                        "must be an integer in [{MIN_SEGMENTS}, {MAX_SEGMENTS}], got {k}"
                    ),
                })?)
            }
            (None, None) => Resolution::default(),
        };
        resolution.validate()?;
        Ok(resolution)
    }

    /// Checks the tolerance range or segment count.
    pub fn validate(&self) -> Result<()> {
        match *self {
            Resolution::Tolerance(t) => {
                if (MIN_SHAPE_TOLERANCE..=MAX_SHAPE_TOLERANCE).contains(&t) {
                    Ok(())
                } else {
                    Err(Error::InvalidParameter {
                        what: "tolerance",
                        reason: format!(
                            "must be in [{MIN_SHAPE_TOLERANCE:e}, {MAX_SHAPE_TOLERANCE}], got {t}"
                        ),
                    })
                }
            }
            Resolution::Segments(k) => {
                if (MIN_SEGMENTS..=MAX_SEGMENTS).contains(&k) {
                    Ok(())
                } else {
                    Err(Error::InvalidParameter {
                        what: "segments",
                        reason: format!(
                            "must be an integer in [{MIN_SEGMENTS}, {MAX_SEGMENTS}], got {k}"
                        ),
                    })
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_exclusive_and_checked() {
        assert_eq!(Resolution::from_keys(None, None), Ok(Resolution::default()));
        assert_eq!(
            Resolution::from_keys(None, Some(64)),
            Ok(Resolution::Segments(64))
        );
        let both = Resolution::from_keys(Some(1e-3), Some(64)).unwrap_err();
        assert!(both.to_string().contains("not both"), "{both}");
        for bad in [
            Resolution::from_keys(Some(0.0), None),
            Resolution::from_keys(Some(f64::NAN), None),
            Resolution::from_keys(Some(0.5), None),
            Resolution::from_keys(None, Some(2)),
            Resolution::from_keys(None, Some(-5)),
            Resolution::from_keys(None, Some(1 << 20)),
        ] {
            assert!(
                matches!(bad, Err(Error::InvalidParameter { .. })),
                "{bad:?}"
            );
        }
    }
}
