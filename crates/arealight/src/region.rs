//! Regions of a light's plane: what the kernel integrates over.
//!
//! A region is one or more closed contours on one plane: outer boundaries
//! counter-clockwise seen from the front (the emitting side), holes
//! clockwise, pieces disjoint or sharing only edges and vertices. D and S
//! are sums of boundary terms (Tanaka–Takahashi 1991, eq. 12 and 18;
//! `docs/model.md`, §Regions), so a region is integrated contour by contour
//! and the unclamped sums are added.
//!
//! [`Region::new`] validates a region given by a user;
//! [`Region::from_trusted`] wraps one the crate built itself (such as the
//! visible part of a light computed by an exact boolean), checking its
//! invariants only in debug builds.

use std::sync::OnceLock;

use glam::DVec3;

use crate::error::{Error, Result};
use crate::geometry::newell_normal;
use crate::simplicity::{self, Cleaned};
use crate::triangulate::{triangulate, triangulate_with_holes, Triangle, Triangles};

/// Largest distance of a vertex from the region's plane, relative to the
/// region's diameter, that is still accepted as planar. Lights read from
/// text files with 6–7 significant digits deviate by ~1e-7; anything much
/// larger is a modelling error the kernel cannot integrate exactly.
pub(crate) const PLANARITY_TOLERANCE: f64 = 1e-6;

/// Two consecutive vertices closer than this (relative to the diameter) are
/// one vertex: such an edge subtends no angle and is dropped.
pub(crate) const DUPLICATE_TOLERANCE: f64 = 1e-12;

/// A contour whose Newell area is below this fraction of the region's
/// diameter² is collinear and has no area to emit from.
const ZERO_AREA_TOLERANCE: f64 = 1e-14;

/// One or more closed contours on one plane: outer boundaries
/// counter-clockwise seen from the front (the emitting side), holes
/// clockwise; pieces disjoint or sharing only edges and vertices.
///
/// A [`crate::PolygonLight`] is a one-contour region
/// ([`crate::PolygonLight::region`]); both can be passed to
/// [`crate::Kernel::shade`] and [`crate::diffuse`].
#[derive(Debug, Clone)]
pub struct Region {
    contours: Vec<Vec<DVec3>>,
    normal: DVec3,
    area: f64,
    edge_count: usize,
    /// Triangles of the region for the sampling baselines, made on first use.
    triangles: OnceLock<Triangles>,
}

impl PartialEq for Region {
    /// Same contours (in the same order) and the same normal; the lazily
    /// built triangulation is a function of those.
    fn eq(&self, other: &Self) -> bool {
        self.contours == other.contours && self.normal == other.normal
    }
}

impl AsRef<Region> for Region {
    fn as_ref(&self) -> &Region {
        self
    }
}

impl Region {
    /// Validates a region: finite coordinates, every contour with at least
    /// 3 distinct vertices and non-zero area, all contours on one plane
    /// (within a relative 1e-6 of the region's diameter; the front
    /// normal comes from the signed Newell area of all contours together,
    /// which must be positive), each contour simple, no two contours
    /// crossing, every hole inside an outer boundary and no two pieces
    /// overlapping. Consecutive duplicate vertices (and a closing copy of
    /// the first) are removed; collinear vertices are kept.
    ///
    /// Errors of a one-contour region are those of
    /// [`crate::PolygonLight::new`]; with several contours they are wrapped
    /// in [`Error::Contour`], naming the contour. Vertex and edge indices
    /// are those of the given lists.
    pub fn new(contours: Vec<Vec<DVec3>>) -> Result<Region> {
        if contours.is_empty() {
            return Err(Error::NoContours);
        }
        let single = contours.len() == 1;
        let in_contour = |contour: usize, error: Error| {
            if single {
                error
            } else {
                Error::Contour {
                    contour,
                    error: Box::new(error),
                }
            }
        };
        // Step 1: finite coordinates, then the diameter of everything.
        for (c, vertices) in contours.iter().enumerate() {
            check_finite(vertices).map_err(|e| in_contour(c, e))?;
        }
        let diameter = diameter(contours.iter().flatten().copied());
        // Step 2: per contour, duplicates removed, ≥ 3 distinct vertices,
        // non-zero area.
        let cleaned: Vec<Cleaned> = contours
            .iter()
            .map(|v| without_duplicates(v, diameter * DUPLICATE_TOLERANCE))
            .collect();
        let mut twice_area = DVec3::ZERO;
        for (c, contour) in cleaned.iter().enumerate() {
            if contour.vertices.len() < 3 || diameter == 0.0 {
                return Err(in_contour(
                    c,
                    Error::TooFewVertices {
                        distinct: contour.vertices.len(),
                    },
                ));
            }
            let own = newell_normal(&contour.vertices);
            if own.length() <= ZERO_AREA_TOLERANCE * diameter * diameter {
                return Err(in_contour(c, Error::ZeroArea));
            }
            twice_area += own;
        }
        // Step 3: the front normal from the net signed area, and planarity.
        if twice_area.length() <= ZERO_AREA_TOLERANCE * diameter * diameter {
            return Err(if single {
                Error::ZeroArea
            } else {
                Error::NoNetArea
            });
        }
        let normal = twice_area.normalize();
        check_planar(&cleaned, normal, diameter).map_err(|(c, e)| in_contour(c, e))?;
        // Step 4: simple contours, no crossings, proper nesting.
        simplicity::check(&cleaned, normal, diameter)?;
        let contours: Vec<Vec<DVec3>> = cleaned.into_iter().map(|c| c.vertices).collect();
        Ok(Self::assemble(normal, contours, 0.5 * twice_area.length()))
    }

    /// A region the crate built and knows to be valid (the visible part of
    /// a light computed by an exact boolean): `normal` is its unit front
    /// normal and the contours follow the orientation rules of
    /// [`Region::new`]. Only `debug_assert!`s check it; no simplicity test
    /// and no triangulation (the sampling baselines triangulate on first
    /// use).
    #[allow(dead_code)] // The visibility code builds regions through it.
    pub(crate) fn from_trusted(normal: DVec3, contours: Vec<Vec<DVec3>>) -> Region {
        debug_assert!((normal.length() - 1.0).abs() < 1e-12, "normal must be unit");
        debug_assert!(!contours.is_empty(), "a region has at least one contour");
        debug_assert!(
            contours.iter().all(|c| c.len() >= 3),
            "every contour has at least 3 vertices"
        );
        debug_assert!(
            contours.iter().flatten().all(|v| v.is_finite()),
            "finite vertices"
        );
        let area = contours
            .iter()
            .map(|c| newell_normal(c).dot(normal))
            .sum::<f64>()
            * 0.5;
        debug_assert!(area > 0.0, "net area along the normal must be positive");
        Self::assemble(normal, contours, area)
    }

    fn assemble(normal: DVec3, contours: Vec<Vec<DVec3>>, area: f64) -> Self {
        let edge_count = contours.iter().map(Vec::len).sum();
        Self {
            contours,
            normal,
            area,
            edge_count,
            triangles: OnceLock::new(),
        }
    }

    /// A one-contour region with its triangulation already made (by
    /// [`crate::PolygonLight::new`]).
    pub(crate) fn with_triangles(mut self, triangles: Triangles) -> Self {
        self.triangles = OnceLock::from(triangles);
        self
    }

    /// The contours, each a closed list of vertices: outer boundaries
    /// counter-clockwise seen from the front, holes clockwise.
    pub fn contours(&self) -> impl ExactSizeIterator<Item = &[DVec3]> + '_ {
        self.contours.iter().map(Vec::as_slice)
    }

    /// Unit normal of the front (emitting) face.
    pub fn normal(&self) -> DVec3 {
        self.normal
    }

    /// Net area: outer boundaries' areas minus the holes'.
    pub fn area(&self) -> f64 {
        self.area
    }

    /// Signed distance of `point` from the region's plane, positive in front.
    #[inline]
    pub fn signed_distance(&self, point: DVec3) -> f64 {
        debug_assert!(!self.contours.is_empty(), "non-empty region");
        (point - self.contours[0][0]).dot(self.normal)
    }

    /// Number of edges of all contours together (one per vertex).
    pub fn edge_count(&self) -> usize {
        self.edge_count
    }

    /// The region cut into triangles of its plane, each counter-clockwise
    /// about the front normal; their areas sum to the net area. Made on
    /// first use (ear clipping; with holes bridged, for several contours).
    pub(crate) fn triangles(&self) -> &[Triangle] {
        self.triangles.get_or_init(|| {
            if self.contours.len() == 1 {
                triangulate(&self.contours[0], self.normal)
            } else {
                triangulate_with_holes(&self.contours, self.normal)
            }
        })
    }

    /// The first contour, for one-contour regions (lights).
    pub(crate) fn outline(&self) -> &[DVec3] {
        &self.contours[0]
    }

    /// Whether the region is a single contour.
    pub(crate) fn is_single(&self) -> bool {
        self.contours.len() == 1
    }

    /// The same region moved by `offset`.
    pub(crate) fn translated(&self, offset: DVec3) -> Self {
        let contours = self
            .contours
            .iter()
            .map(|c| c.iter().map(|&v| v + offset).collect())
            .collect();
        Self::assemble(self.normal, contours, self.area)
    }
}

fn check_finite(vertices: &[DVec3]) -> Result<()> {
    match vertices.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(Error::NonFinite {
            what: "light vertex",
            index,
            value: vertices[index].to_array(),
        }),
        None => Ok(()),
    }
}

/// Largest extent of the bounding box: a cheap proxy for the diameter.
fn diameter(vertices: impl Iterator<Item = DVec3>) -> f64 {
    let (lo, hi, any) = vertices.fold(
        (DVec3::INFINITY, DVec3::NEG_INFINITY, false),
        |(lo, hi, _), v| (lo.min(v), hi.max(v), true),
    );
    if any {
        (hi - lo).max_element()
    } else {
        0.0
    }
}

fn without_duplicates(vertices: &[DVec3], epsilon: f64) -> Cleaned {
    let mut kept = Cleaned {
        vertices: Vec::with_capacity(vertices.len()),
        given_index: Vec::with_capacity(vertices.len()),
        run_end: Vec::with_capacity(vertices.len()),
    };
    for (i, &v) in vertices.iter().enumerate() {
        if kept
            .vertices
            .last()
            .is_none_or(|&last| (v - last).length() > epsilon)
        {
            kept.vertices.push(v);
            kept.given_index.push(i);
            kept.run_end.push(i);
        } else if let Some(end) = kept.run_end.last_mut() {
            *end = i;
        }
    }
    while kept.vertices.len() > 1
        && (kept.vertices[0] - kept.vertices[kept.vertices.len() - 1]).length() <= epsilon
    {
        kept.vertices.pop();
        kept.given_index.pop();
        kept.run_end.pop();
    }
    kept
}

/// Planarity of all contours about the plane through their vertex
/// centroid; the error names the contour and the farthest vertex.
fn check_planar(
    contours: &[Cleaned],
    normal: DVec3,
    diameter: f64,
) -> std::result::Result<(), (usize, Error)> {
    let count: usize = contours.iter().map(|c| c.vertices.len()).sum();
    let centroid = contours
        .iter()
        .flat_map(|c| c.vertices.iter().copied())
        .sum::<DVec3>()
        / count as f64;
    let mut worst = (0, 0, 0.0);
    for (c, contour) in contours.iter().enumerate() {
        for (i, &v) in contour.vertices.iter().enumerate() {
            let d = (v - centroid).dot(normal).abs() / diameter;
            if d > worst.2 {
                worst = (c, contour.given_index[i], d);
            }
        }
    }
    let (contour, index, deviation) = worst;
    if deviation > PLANARITY_TOLERANCE {
        return Err((
            contour,
            Error::NonPlanar {
                index,
                deviation,
                tolerance: PLANARITY_TOLERANCE,
            },
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(x: f64, y: f64, size: f64) -> Vec<DVec3> {
        vec![
            DVec3::new(x, y, 0.0),
            DVec3::new(x + size, y, 0.0),
            DVec3::new(x + size, y + size, 0.0),
            DVec3::new(x, y + size, 0.0),
        ]
    }

    fn reversed(mut v: Vec<DVec3>) -> Vec<DVec3> {
        v.reverse();
        v
    }

    #[test]
    fn square_with_a_hole_has_the_net_area() {
        let region = Region::new(vec![
            square(0.0, 0.0, 1.0),
            reversed(square(0.25, 0.25, 0.5)),
        ])
        .unwrap();
        assert!((region.normal() - DVec3::Z).length() < 1e-15);
        assert!((region.area() - 0.75).abs() < 1e-15);
        assert_eq!(region.edge_count(), 8);
        assert_eq!(region.contours().len(), 2);
        assert!(region.signed_distance(DVec3::new(0.5, 0.5, 1.0)) > 0.0);
        let sum: f64 = region.triangles().iter().map(Triangle::area).sum();
        assert!((sum - 0.75).abs() < 1e-14, "{sum}");
        for t in region.triangles() {
            assert!(t.twice_area_vector().dot(DVec3::Z) > 0.0);
        }
    }

    #[test]
    fn errors_name_the_contour() {
        let mut bad = square(0.25, 0.25, 0.5);
        bad[1].x = f64::NAN;
        let error = Region::new(vec![square(0.0, 0.0, 1.0), bad]).unwrap_err();
        assert!(
            matches!(&error, Error::Contour { contour: 1, error } if matches!(**error, Error::NonFinite { index: 1, .. })),
            "{error:?}"
        );
        assert!(error.to_string().contains("contour 1"), "{error}");
        assert_eq!(Region::new(vec![]), Err(Error::NoContours));
        // Two opposite squares cancel.
        assert_eq!(
            Region::new(vec![square(0.0, 0.0, 1.0), reversed(square(3.0, 0.0, 1.0))]),
            Err(Error::NoNetArea)
        );
        let tiny = vec![DVec3::ZERO, DVec3::X];
        assert!(matches!(
            Region::new(vec![square(0.0, 0.0, 1.0), tiny]),
            Err(Error::Contour { contour: 1, .. })
        ));
    }

    #[test]
    fn trusted_regions_match_validated_ones() {
        let contours = vec![square(0.0, 0.0, 1.0), reversed(square(0.25, 0.25, 0.5))];
        let checked = Region::new(contours.clone()).unwrap();
        let trusted = Region::from_trusted(DVec3::Z, contours);
        assert_eq!(checked, trusted);
        assert!((trusted.area() - checked.area()).abs() < 1e-15);
    }
}
