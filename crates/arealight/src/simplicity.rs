//! Simplicity and nesting of a region's contours.
//!
//! A contour that crosses itself (an uneven bow-tie) has a boundary
//! integral that is not the integral over any region of the light's plane:
//! the exact terms, the triangulation and the sampling baselines then
//! disagree. [`check`] rejects:
//!
//! 1. two edges (of one contour or of two) crossing at a point inside both,
//!    found by a sweep over the edges sorted by their smallest x;
//! 2. contours wrongly nested — a hole outside every outer boundary, two
//!    pieces overlapping, a contour running the wrong way — found from the
//!    winding number of all contours together just left and right of a few
//!    edges of each contour: it must be 0 or 1 on both sides, and 1 on the
//!    left and 0 on the right of at least one of them (the left of an edge,
//!    seen from the front, is inside the region for outer boundaries and
//!    holes alike).
//!
//! Edges that touch (a shared vertex, a vertex on another edge, collinear
//! overlap) do not cross: pieces may share edges and vertices.

use glam::{DVec2, DVec3};

use crate::error::{Error, Result};
use crate::geometry::to_plane;

/// An orientation `(b − a) × (c − a)` within this fraction of the region's
/// diameter² of zero counts as collinear: a vertex shared by two contours
/// in 3-D can land ~1e-16 off the other's edge after projection, which
/// must read as touching, not crossing.
const COLLINEAR_TOLERANCE: f64 = 1e-12;

/// Edges of each contour whose sides are probed for the winding number.
const PROBED_EDGES: usize = 4;

/// Distance of a probe from its edge, relative to the edge's length.
const PROBE_OFFSET: f64 = 1e-6;

/// A contour after duplicate removal, with the given indices of each
/// vertex kept (errors name the vertices as the caller numbered them).
pub(crate) struct Cleaned {
    pub(crate) vertices: Vec<DVec3>,
    /// Given index of the first vertex of each run of duplicates.
    pub(crate) given_index: Vec<usize>,
    /// Given index of the last vertex of each run: where its outgoing edge
    /// starts.
    pub(crate) run_end: Vec<usize>,
}

/// One edge in the plane, with where it came from.
#[derive(Debug, Clone, Copy)]
struct PlaneEdge {
    a: DVec2,
    b: DVec2,
    contour: usize,
    /// Position of its start vertex in the cleaned contour.
    start: usize,
}

/// Checks the contours of a region (duplicates removed) on the plane with
/// unit `normal`; see the module documentation.
pub(crate) fn check(contours: &[Cleaned], normal: DVec3, diameter: f64) -> Result<()> {
    let origin = contours[0].vertices[0];
    let plane: Vec<Vec<DVec2>> = contours
        .iter()
        .map(|c| to_plane(&c.vertices, normal, origin))
        .collect();
    let eps = COLLINEAR_TOLERANCE * diameter * diameter;
    check_crossings(contours, &plane, eps)?;
    check_nesting(contours, &plane)
}

/// Step 1: no two edges cross at a point interior to both.
fn check_crossings(contours: &[Cleaned], plane: &[Vec<DVec2>], eps: f64) -> Result<()> {
    let mut edges: Vec<PlaneEdge> = plane
        .iter()
        .enumerate()
        .flat_map(|(contour, p)| {
            (0..p.len()).map(move |start| PlaneEdge {
                a: p[start],
                b: p[(start + 1) % p.len()],
                contour,
                start,
            })
        })
        .collect();
    edges.sort_by(|e, f| e.a.x.min(e.b.x).total_cmp(&f.a.x.min(f.b.x)));
    for (i, e) in edges.iter().enumerate() {
        let right = e.a.x.max(e.b.x);
        for f in &edges[i + 1..] {
            if f.a.x.min(f.b.x) > right {
                break;
            }
            if cross_properly(e, f, eps) {
                return Err(crossing_error(contours, e, f));
            }
        }
    }
    Ok(())
}

/// The error naming both edges by the caller's vertex indices.
fn crossing_error(contours: &[Cleaned], e: &PlaneEdge, f: &PlaneEdge) -> Error {
    // Report the edges in contour, then vertex order.
    let (e, f) = if (e.contour, e.start) <= (f.contour, f.start) {
        (e, f)
    } else {
        (f, e)
    };
    let given = |edge: &PlaneEdge| {
        let c = &contours[edge.contour];
        let m = c.given_index.len();
        [c.run_end[edge.start], c.given_index[(edge.start + 1) % m]]
    };
    if e.contour == f.contour {
        let error = Error::SelfIntersecting {
            edge: given(e),
            other: given(f),
        };
        if contours.len() == 1 {
            error
        } else {
            Error::Contour {
                contour: e.contour,
                error: Box::new(error),
            }
        }
    } else {
        Error::ContoursCross {
            contour: e.contour,
            edge: given(e),
            other_contour: f.contour,
            other_edge: given(f),
        }
    }
}

/// `(b − a) × (c − a)`, zero within `eps`.
#[inline]
fn orientation(a: DVec2, b: DVec2, c: DVec2, eps: f64) -> i8 {
    let o = (b - a).perp_dot(c - a);
    if o > eps {
        1
    } else if o < -eps {
        -1
    } else {
        0
    }
}

/// True when the segments cross at one point interior to both.
fn cross_properly(e: &PlaneEdge, f: &PlaneEdge, eps: f64) -> bool {
    let (o1, o2) = (
        orientation(e.a, e.b, f.a, eps),
        orientation(e.a, e.b, f.b, eps),
    );
    if o1 * o2 >= 0 {
        return false;
    }
    let (o3, o4) = (
        orientation(f.a, f.b, e.a, eps),
        orientation(f.a, f.b, e.b, eps),
    );
    o3 * o4 < 0
}

/// Step 2: the winding number beside a few edges of each contour.
fn check_nesting(contours: &[Cleaned], plane: &[Vec<DVec2>]) -> Result<()> {
    for (c, p) in plane.iter().enumerate() {
        let m = p.len();
        let longest = (0..m)
            .max_by(|&i, &j| {
                let len = |k: usize| (p[(k + 1) % m] - p[k]).length_squared();
                len(i).total_cmp(&len(j))
            })
            .unwrap_or(0);
        let probes = (0..PROBED_EDGES.min(m)).map(|k| (longest + k * m / PROBED_EDGES) % m);
        let mut inside_left = false;
        for start in probes {
            let (a, b) = (p[start], p[(start + 1) % m]);
            let mid = 0.5 * (a + b);
            let left = (b - a).perp() * PROBE_OFFSET;
            let (w_left, w_right) = (winding(plane, mid + left), winding(plane, mid - left));
            // The inner side decides the message; a negative winding on the
            // outer side means the contour's inside is in no piece at all.
            let bad = match (w_left, w_right) {
                (l, _) if !(0..=1).contains(&l) => Some(l),
                (_, r) if r > 1 => Some(r),
                (_, r) if r < 0 => Some(0),
                _ => None,
            };
            if let Some(winding) = bad {
                return Err(misnested(contours, c, winding));
            }
            inside_left |= w_left == 1 && w_right == 0;
        }
        if !inside_left {
            return Err(misnested(contours, c, 0));
        }
    }
    Ok(())
}

fn misnested(contours: &[Cleaned], contour: usize, winding: i64) -> Error {
    Error::Misnested {
        contour,
        contours: contours.len(),
        winding,
    }
}

/// Winding number of all contours about `q` (Sunday's crossing rule:
/// upward crossings left of q count +1, downward ones right of q −1).
fn winding(plane: &[Vec<DVec2>], q: DVec2) -> i64 {
    let mut w = 0;
    for p in plane {
        let m = p.len();
        for i in 0..m {
            let (a, b) = (p[i], p[(i + 1) % m]);
            let side = (b - a).perp_dot(q - a);
            if a.y <= q.y {
                if b.y > q.y && side > 0.0 {
                    w += 1;
                }
            } else if b.y <= q.y && side < 0.0 {
                w -= 1;
            }
        }
    }
    w
}

#[cfg(test)]
mod tests {
    use crate::{Error, PolygonLight, Region};
    use glam::DVec3;

    fn xy(points: &[(f64, f64)]) -> Vec<DVec3> {
        points.iter().map(|&(x, y)| DVec3::new(x, y, 1.0)).collect()
    }

    #[test]
    fn uneven_bow_tie_names_its_crossing_edges() {
        // Edges 1–2 and 3–0 cross at (1, 0.6).
        let bow = xy(&[(0.0, 0.0), (2.0, 1.0), (2.0, 0.0), (0.0, 1.5)]);
        let error = PolygonLight::new(bow).unwrap_err();
        assert_eq!(
            error,
            Error::SelfIntersecting {
                edge: [0, 1],
                other: [2, 3]
            }
        );
        let message = error.to_string();
        assert!(message.contains("self-intersecting"), "{message}");
        assert!(
            message.contains("0–1") && message.contains("2–3"),
            "{message}"
        );
    }

    #[test]
    fn indices_are_the_given_ones_after_duplicates() {
        // A duplicate at index 1 shifts the kept vertices by one.
        let bow = xy(&[(0.0, 0.0), (0.0, 0.0), (2.0, 1.0), (2.0, 0.0), (0.0, 1.5)]);
        assert_eq!(
            PolygonLight::new(bow),
            Err(Error::SelfIntersecting {
                edge: [1, 2],
                other: [3, 4]
            })
        );
    }

    #[test]
    fn touching_and_collinear_contours_are_accepted() {
        let outer = xy(&[(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)]);
        // A hole touching the outer boundary at a vertex of its edge.
        let hole = xy(&[(1.0, 1.0), (2.0, 0.0), (3.0, 1.0), (2.0, 2.0)])
            .into_iter()
            .rev()
            .collect::<Vec<_>>();
        assert!(Region::new(vec![outer.clone(), hole]).is_ok());
        // Two squares sharing an edge.
        let right = xy(&[(4.0, 0.0), (6.0, 0.0), (6.0, 4.0), (4.0, 4.0)]);
        assert!(Region::new(vec![outer, right]).is_ok());
    }

    #[test]
    fn crossing_and_misnested_contours_are_rejected() {
        let outer = xy(&[(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)]);
        let hole = |x: f64, y: f64| xy(&[(x, y), (x, y + 1.0), (x + 1.0, y + 1.0), (x + 1.0, y)]);
        // A hole sticking out through the right edge.
        assert!(matches!(
            Region::new(vec![outer.clone(), hole(3.5, 1.0)]),
            Err(Error::ContoursCross {
                contour: 0,
                other_contour: 1,
                ..
            })
        ));
        // A hole outside the outer boundary.
        let error = Region::new(vec![outer.clone(), hole(6.0, 1.0)]).unwrap_err();
        assert!(
            matches!(
                error,
                Error::Misnested {
                    contour: 1,
                    winding: 0,
                    ..
                }
            ),
            "{error:?}"
        );
        assert!(error.to_string().contains("not inside"), "{error}");
        // Two overlapping outer boundaries: winding 2 inside the small one.
        let small: Vec<DVec3> = hole(1.0, 1.0).into_iter().rev().collect();
        let error = Region::new(vec![outer.clone(), small]).unwrap_err();
        assert!(
            matches!(
                error,
                Error::Misnested {
                    contour: 1,
                    winding: 2,
                    ..
                }
            ),
            "{error:?}"
        );
        // A hole inside a hole.
        let big_hole: Vec<DVec3> = xy(&[(0.5, 0.5), (0.5, 3.5), (3.5, 3.5), (3.5, 0.5)]);
        let error = Region::new(vec![outer, big_hole, hole(1.0, 1.0)]).unwrap_err();
        assert!(matches!(error, Error::Misnested { .. }), "{error:?}");
    }
}
