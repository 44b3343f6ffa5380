//! Interior occluders of a batch of nearby shading points: triangles that
//! add nothing to the shadow's boundary for any point of the batch, so that
//! each point clips and projects only the others.
//!
//! For a point P, an unclipped candidate whose every edge is shared, run
//! the other way, with another unclipped candidate facing P the same way
//! has all its edges cancelled in the winding number (see
//! [`crate::visibility`], "Edges, not triangles"): in a finely tessellated
//! occluder seen whole, most triangles are like that. Whether one is, for
//! every point of a batch at once, follows from two facts:
//! * facing: n_t·(P − a) is affine in P, so its sign over the points' box
//!   is its sign at the box's eight corners;
//! * where its shadow lies: for a fixed corner X, the shadow P ↦ q_P(X) on
//!   the light's plane is a central projection of P from X, which maps the
//!   box (all of it in front of X's plane parallel to the light) onto the
//!   convex hull of its corners' images. So X is inside every point's
//!   pyramid when those eight images are inside the lights' convex hull,
//!   and X lies between the light's plane and every point's near plane;
//!   and inside every point's wider hull (the hull scaled by 3 about its
//!   centre, within which a point keeps a triangle whole) when they are
//!   inside that one.
//!
//! A point keeps a candidate whole (unclipped) when every corner's shadow
//! is inside its wider hull and some corner's is inside its hull (the
//! triangle then meets its pyramid and cannot cover the hull). So a
//! triangle straddling the pyramids' sides is interior too when its
//! corners are in the wider hulls and one is inside every pyramid: each
//! point finds it among its candidates, keeps it whole, and cancels all its
//! edges. Every point computes the same hull, from the same light vertices
//! in the same plane coordinates (the lights wholly above every horizon
//! leave the horizon cut unchanged), and so the same wider hull as here.
//!
//! Every test keeps a margin ([`INTERIOR_MARGIN`]) so that the per-point
//! tests, with their own rounding, reach the same verdicts.

use glam::{DVec2, DVec3};

use crate::error::Result;
use crate::frame::ShadingPoint;
use crate::occluder_set::{with_marks, OccluderSet, NO_NEIGHBOUR};
use crate::region::Region;
use crate::visibility::{
    bounding_box, check_coplanar, convex_hull, hull_centre, orthonormal_basis, widening,
    FACING_ROUNDING, NEAR_APEX,
};

/// Relative margin of the batch tests: a corner must be inside every
/// point's pyramid, and a triangle's plane away from every point, by this
/// fraction of the distances involved, so that rounding in the per-point
/// tests (~1e-15 relative) cannot turn a verdict. A triangle within the
/// margin of a boundary is simply not interior: it is treated point by
/// point, which is always exact.
pub const INTERIOR_MARGIN: f64 = 1e-7;

/// Which of the triangles `candidates` of `set` are interior for every
/// point of `points` and the coplanar group `lights` (as grouped by
/// [`crate::coplanar_groups`]), in the order of `candidates`: each such
/// triangle lies, with a margin, between the light's plane and every
/// point's near plane, has a corner inside every point's shadow pyramid
/// and every corner's shadow inside every point's wider hull (so that each
/// point keeps it whole, unclipped), faces every point the same way, and
/// shares each edge (run the other way) with a neighbour among
/// `candidates` that does the same and faces the points the same way.
/// Pass them as `interior` to [`crate::CoplanarPyramid::visible_among`],
/// and the others as candidates.
/// None is interior when some point's horizon cuts a light (its pyramid is
/// then not the lights' hull) or no point is in front of the lights' plane.
///
/// Culling is the caller's: a triangle it drops at some point (a back face
/// of a solid) must not be passed as interior, nor its neighbours.
/// Errors: [`crate::Error::InvalidParameter`] for lights that are not
/// coplanar or an index outside the set.
pub fn interior_occluders(
    lights: &[&Region],
    points: &[ShadingPoint],
    set: &OccluderSet,
    candidates: &[u32],
) -> Result<Vec<bool>> {
    check_coplanar(lights)?;
    set.check_indices(candidates, "candidate occluder")?;
    let Some(batch) = Batch::new(lights, points) else {
        return Ok(vec![false; candidates.len()]);
    };
    Ok(with_marks(set, |marks| {
        // Each corner's verdict against every point's pyramid, found once
        // for the triangles sharing it.
        let mut corners: Vec<Option<Reach>> = vec![None; set.vertex_count()];
        // Mark each candidate kept whole by every point and facing every
        // point one way: 1 facing them positively, 2 negatively.
        for &t in candidates {
            let Some(front) = batch.facing(set.vertices(t), set.normal(t), set.spread2(t)) else {
                continue;
            };
            let ids = set.corner_ids(t);
            let reach =
                set.vertices(t).iter().zip(ids).map(|(&x, id)| {
                    *corners[id as usize].get_or_insert_with(|| batch.corner_reach(x))
                });
            let (mut wide, mut inside) = (true, false);
            for r in reach {
                wide &= r != Reach::Beyond;
                inside |= r == Reach::Inside;
            }
            if wide && inside {
                marks.set(t, if front { 1 } else { 2 });
            }
        }
        candidates
            .iter()
            .map(|&t| {
                let mark = marks.get(t);
                mark != 0
                    && (0..3).all(|k| {
                        let j = set.across(t, k);
                        j != NO_NEIGHBOUR && marks.get(j) == mark
                    })
            })
            .collect()
    }))
}

/// The batch seen from the lights' plane.
struct Batch {
    o: DVec3,
    u: DVec3,
    v: DVec3,
    n: DVec3,
    /// The lights' convex hull's edges, counter-clockwise about n.
    edges: Vec<HullEdge>,
    /// The corners of the points' bounding box.
    corners: [DVec3; 8],
    /// Their heights above the lights' plane (all positive).
    heights: [f64; 8],
    /// The lowest of those heights.
    lowest: f64,
}

/// One edge of the lights' hull, with the margin a shadow must keep from
/// it.
struct HullEdge {
    start: DVec2,
    direction: DVec2,
    /// [`INTERIOR_MARGIN`] × the hull's size × |direction|.
    margin: f64,
    /// How far (in units of `direction.perp_dot`) each point's wider hull
    /// lies outside this edge ([`crate::visibility::widening`]): computed
    /// as each point computes it, from the same hull.
    widening: f64,
}

impl Batch {
    /// `None` when no triangle can be interior for these points.
    fn new(lights: &[&Region], points: &[ShadingPoint]) -> Option<Self> {
        let first = lights.first()?;
        let n = first.normal();
        let o = *first.contours().next()?.first()?;
        let (u, v) = orthonormal_basis(n);
        let vertices: Vec<DVec3> = lights
            .iter()
            .flat_map(|l| l.contours().flatten().copied())
            .collect();
        // Every light wholly above every point's horizon, with a margin:
        // then each point's pyramid is over the lights' whole hull.
        let above = |p: &ShadingPoint| {
            vertices.iter().all(|&x| {
                let d = x - p.position();
                d.dot(p.normal()) > INTERIOR_MARGIN * d.length()
            })
        };
        if points.is_empty() || !points.iter().all(above) {
            return None;
        }
        let flat = |x: DVec3| DVec2::new((x - o).dot(u), (x - o).dot(v));
        let hull = convex_hull(vertices.iter().map(|&x| flat(x)).collect());
        if hull.len() < 3 {
            return None;
        }
        let (lo, hi) = bounding_box(&hull);
        let (plo, phi) = points
            .iter()
            .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.position()), hi.max(p.position()))
            });
        let corners: [DVec3; 8] = std::array::from_fn(|k| {
            DVec3::new(
                if k & 1 == 0 { plo.x } else { phi.x },
                if k & 2 == 0 { plo.y } else { phi.y },
                if k & 4 == 0 { plo.z } else { phi.z },
            )
        });
        let heights = corners.map(|c| (c - o).dot(n));
        let lowest = heights.iter().copied().fold(f64::INFINITY, f64::min);
        if lowest.is_nan() || lowest <= 0.0 || !corners.iter().all(|c| c.is_finite()) {
            return None;
        }
        let size = (hi - lo).max_element();
        let centre = hull_centre(&hull);
        let edges = (0..hull.len())
            .map(|i| {
                let (start, end) = (hull[i], hull[(i + 1) % hull.len()]);
                let direction = end - start;
                HullEdge {
                    start,
                    direction,
                    margin: INTERIOR_MARGIN * size * direction.length(),
                    widening: widening(start, direction, centre),
                }
            })
            .collect();
        Some(Self {
            o,
            u,
            v,
            n,
            edges,
            corners,
            heights,
            lowest,
        })
    }

    /// Some(facing sign) when the triangle (of `normal` (b − a) × (c − a))
    /// faces every point the same way, with the margin; else `None`. It is
    /// interior-shaped when, besides, [`Batch::corner_inside`] holds for
    /// each of its corners.
    fn facing(&self, vertices: &[DVec3; 3], normal: DVec3, spread2: f64) -> Option<bool> {
        let a = vertices[0];
        // Facing: its sign at the box's corners, away from zero by the
        // margin of the farthest corner's distance, plus the rounding of
        // n_t itself (FACING_ROUNDING · |b − a|·|c − a| per unit distance).
        // The farthest corner's distance (one root: it is monotone).
        let reach = self
            .corners
            .iter()
            .map(|&x| (x - a).length_squared())
            .fold(0.0, f64::max)
            .sqrt();
        let bound = (INTERIOR_MARGIN * normal.length() + FACING_ROUNDING * spread2.sqrt()) * reach;
        let facing = self.corners.map(|x| normal.dot(x - a));
        let front = match () {
            _ if facing.iter().all(|&f| f > bound) => true,
            _ if facing.iter().all(|&f| f < -bound) => false,
            _ => return None,
        };
        Some(front)
    }

    /// Where corner `x`'s shadow lies for every point of the batch, with
    /// the margin: inside every point's pyramid, inside every point's wider
    /// hull (each point keeps a triangle with such corners whole), or
    /// neither for some point.
    fn corner_reach(&self, x: DVec3) -> Reach {
        // Between the light's plane and every near plane (d_x < d_P·(1 − δ)).
        let h = (x - self.o).dot(self.n);
        let near = self.lowest * (1.0 - NEAR_APEX - INTERIOR_MARGIN);
        if h.is_nan() || h <= INTERIOR_MARGIN * self.lowest || h >= near {
            return Reach::Beyond;
        }
        // The shadow of x from each box corner C on the plane:
        // C + (x − C)·d_C/(d_C − d_x), against each hull edge with the
        // margin.
        let (mut inside, mut wide) = (true, true);
        for (&corner, d) in self.corners.iter().zip(self.heights) {
            let shadow = corner + (x - corner) * (d / (d - h)) - self.o;
            let q = DVec2::new(shadow.dot(self.u), shadow.dot(self.v));
            for e in &self.edges {
                let s = e.direction.perp_dot(q - e.start);
                inside &= s > e.margin;
                wide &= s > e.margin - e.widening;
            }
            if !wide {
                return Reach::Beyond;
            }
        }
        match inside {
            true => Reach::Inside,
            false => Reach::Wide,
        }
    }
}

/// Where a corner's shadow lies for every point of a batch
/// ([`Batch::corner_reach`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Reach {
    /// Inside every point's pyramid.
    Inside,
    /// Inside every point's wider hull, not known to be inside every
    /// pyramid.
    Wide,
    /// Outside some point's wider hull, or not between the caps.
    Beyond,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::visibility::{weld_triangles, Occluder};
    use crate::CoplanarPyramid;

    /// A square light at height 4 facing down, and a finely split square
    /// occluder at height 2 inside every pyramid of a small batch.
    fn set_up(split: usize) -> (Region, Vec<Occluder>, Vec<ShadingPoint>) {
        set_up_square(split, DVec2::new(-0.3, -0.2), 0.6)
    }

    /// [`set_up`] with the occluder's lower corner and side given.
    fn set_up_square(
        split: usize,
        corner: DVec2,
        side: f64,
    ) -> (Region, Vec<Occluder>, Vec<ShadingPoint>) {
        let light = Region::new(vec![vec![
            DVec3::new(-1.0, -1.0, 4.0),
            DVec3::new(-1.0, 1.0, 4.0),
            DVec3::new(1.0, 1.0, 4.0),
            DVec3::new(1.0, -1.0, 4.0),
        ]])
        .unwrap();
        let mut triangles = Vec::new();
        let at = |i: usize, j: usize| {
            DVec3::new(
                corner.x + side * i as f64 / split as f64,
                corner.y + side * j as f64 / split as f64,
                2.0,
            )
        };
        for i in 0..split {
            for j in 0..split {
                triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        let occluders = weld_triangles(&triangles).unwrap();
        let points = (0..16)
            .map(|k| {
                let p = DVec3::new(0.01 * (k % 4) as f64, 0.01 * (k / 4) as f64, 0.0);
                ShadingPoint::new(p, DVec3::Z, DVec3::Z).unwrap()
            })
            .collect();
        (light, occluders, points)
    }

    fn interior_of(light: &Region, points: &[ShadingPoint], occluders: &[Occluder]) -> Vec<bool> {
        let set = OccluderSet::new(occluders).unwrap();
        let all: Vec<u32> = (0..occluders.len() as u32).collect();
        interior_occluders(&[light], points, &set, &all).unwrap()
    }

    #[test]
    fn interior_triangles_are_those_inside_the_outline() {
        let (light, occluders, points) = set_up(6);
        let interior = interior_of(&light, &points, &occluders);
        // The triangles along the square's outline have a missing
        // neighbour; every other one is interior.
        let boundary = occluders
            .iter()
            .filter(|o| o.neighbours.iter().any(Option::is_none))
            .count();
        let count = interior.iter().filter(|&&i| i).count();
        assert_eq!(count, occluders.len() - boundary);
        assert!(count > 0);
    }

    #[test]
    fn triangles_straddling_the_pyramids_sides_are_interior() {
        // The batch's points lie in [0, 0.03]² at height 0, so at height 2
        // every point's pyramid holds [−0.485, 0.5]² and none reaches past
        // [−0.5, 0.515]². The occluder [−0.2, 1.4]² runs past them; its
        // shadow reaches 2.8 on the light's plane, inside every point's
        // wider hull (3× the light's [−1, 1]²). Split into cells of 0.4, so
        // that a triangle from x = 0.2 to 0.6 can have every neighbour
        // with a corner inside every pyramid.
        let (light, occluders, points) = set_up_square(4, DVec2::new(-0.2, -0.2), 1.6);
        let interior = interior_of(&light, &points, &occluders);
        let within =
            |x: &DVec3, lo: f64, hi: f64| (lo..=hi).contains(&x.x) && (lo..=hi).contains(&x.y);
        let mut straddling = 0;
        for (o, _) in occluders.iter().zip(&interior).filter(|(_, &i)| i) {
            // A corner inside every pyramid.
            assert!(o.vertices.iter().any(|x| within(x, -0.485, 0.5)), "{o:?}");
            // Some corner outside every pyramid.
            if o.vertices.iter().any(|x| !within(x, -0.5, 0.515)) {
                straddling += 1;
            }
        }
        assert!(straddling > 0, "no straddling triangle is interior");
        // Skipping them changes nothing, at every point.
        assert_skipping_changes_nothing(&light, &points, &occluders, &interior);
    }

    #[test]
    fn corners_are_placed_against_every_points_pyramid_and_wider_hull() {
        // From the batch's points, in [0, 0.03]² at height 0, a corner at
        // height 2 casts its shadow at 2x − P on the light's plane: inside
        // every pyramid (the light's [−1, 1]²) for x in (−0.485, 0.5), inside
        // every wider hull ([−3, 3]², 3× about the light's centre) for x in
        // (−1.485, 1.5).
        let (light, _, points) = set_up(2);
        let lights = [&light];
        let batch = Batch::new(&lights, &points).unwrap();
        let at = |x: f64, y: f64, z: f64| batch.corner_reach(DVec3::new(x, y, z));
        for (x, reach) in [
            (0.0, Reach::Inside),
            (0.49, Reach::Inside),
            (-0.48, Reach::Inside),
            (0.51, Reach::Wide),
            (-0.49, Reach::Wide),
            (1.49, Reach::Wide),
            (-1.48, Reach::Wide),
            (1.51, Reach::Beyond),
            (-1.49, Reach::Beyond),
        ] {
            assert_eq!(at(x, 0.0, 2.0), reach, "x = {x}");
            assert_eq!(at(0.0, x, 2.0), reach, "y = {x}");
        }
        // Not between the light's plane and every point's near plane.
        assert_eq!(at(0.0, 0.0, 4.0), Reach::Beyond);
        assert_eq!(at(0.0, 0.0, -0.1), Reach::Beyond);
    }

    /// The visibility of `occluders` at each of `points` equals that with
    /// the `interior` ones passed as interior, or only their rim; returns
    /// how many are interior and how many of those are on the rim.
    fn assert_skipping_changes_nothing(
        light: &Region,
        points: &[ShadingPoint],
        occluders: &[Occluder],
        interior: &[bool],
    ) -> (usize, usize) {
        let set = OccluderSet::new(occluders).unwrap();
        let all: Vec<u32> = (0..occluders.len() as u32).collect();
        let (inner, band): (Vec<u32>, Vec<u32>) = all.iter().partition(|&&t| interior[t as usize]);
        let rim: Vec<u32> = inner
            .iter()
            .copied()
            .filter(|&t| (0..3).any(|k| !interior[set.across(t, k) as usize]))
            .collect();
        assert!(!rim.is_empty());
        let lights = [light];
        for point in points {
            let pyramid = CoplanarPyramid::new(&lights, point).unwrap();
            let whole = pyramid.visible(occluders).unwrap();
            let skipped = pyramid.visible_among(&set, &band, &inner).unwrap();
            assert_eq!(whole.visibilities, skipped.visibilities);
            assert_eq!(whole.stats, skipped.stats);
            assert!(matches!(
                whole.visibilities[0],
                crate::Visibility::Partial(_)
            ));
            let rim_only = pyramid.visible_among(&set, &band, &rim).unwrap();
            assert_eq!(whole.visibilities, rim_only.visibilities);
        }
        (inner.len(), rim.len())
    }

    #[test]
    fn skipping_interior_triangles_changes_nothing() {
        let (light, occluders, points) = set_up(6);
        let interior = interior_of(&light, &points, &occluders);
        let (inner, rim) = assert_skipping_changes_nothing(&light, &points, &occluders, &interior);
        // Interior triangles with no band neighbour need not be listed.
        assert!(rim < inner);
    }

    #[test]
    fn a_triangle_listed_twice_counts_once() {
        // Twice among the candidates, or among the candidates and as
        // interior. A second copy used to cancel its shared edges twice
        // and leave the boundary open.
        let (light, occluders, points) = set_up(6);
        let interior = interior_of(&light, &points, &occluders);
        let set = OccluderSet::new(&occluders).unwrap();
        let all: Vec<u32> = (0..occluders.len() as u32).collect();
        // One triangle of the outline again: it gives its outline edge
        // twice, its neighbours along the outline theirs once.
        let edge = all
            .iter()
            .find(|&&t| occluders[t as usize].neighbours.iter().any(Option::is_none));
        let twice: Vec<u32> = all.iter().chain(edge).copied().collect();
        let (inner, band): (Vec<u32>, Vec<u32>) = all.iter().partition(|&&t| interior[t as usize]);
        let both: Vec<u32> = band.iter().chain(&inner[..3]).copied().collect();
        let lights = [&light];
        for point in &points {
            let pyramid = CoplanarPyramid::new(&lights, point).unwrap();
            let once = pyramid.visible(&occluders).unwrap().visibilities;
            let repeated = pyramid.visible_among(&set, &twice, &[]).unwrap();
            assert_eq!(repeated.visibilities, once);
            let overlapping = pyramid.visible_among(&set, &both, &inner).unwrap();
            assert_eq!(overlapping.visibilities, once);
        }
    }

    #[test]
    fn an_interior_list_that_leaves_an_edge_open_is_refused() {
        // Lists that break visible_among's rule, so that the shadows'
        // edges do not close up. The alternate one used to send the
        // boolean into a loop that exhausted memory; now each is an error.
        let (light, occluders, points) = set_up(6);
        let set = OccluderSet::new(&occluders).unwrap();
        let all: Vec<u32> = (0..occluders.len() as u32).collect();
        let middle = (occluders.len() / 2) as u32;
        let gap = set.across(middle, 0);
        let cases: [(&str, Vec<u32>, Vec<u32>); 3] = [
            (
                "a neighbour left out of both lists",
                all.iter()
                    .copied()
                    .filter(|t| *t != middle && *t != gap)
                    .collect(),
                vec![middle],
            ),
            ("a boundary triangle", all[1..].to_vec(), vec![0]),
            (
                "every other triangle",
                all.iter().copied().filter(|t| t % 2 == 1).collect(),
                all.iter().copied().filter(|t| t % 2 == 0).collect(),
            ),
        ];
        let lights = [&light];
        let pyramid = CoplanarPyramid::new(&lights, &points[0]).unwrap();
        for (what, candidates, interior) in cases {
            let result = pyramid.visible_among(&set, &candidates, &interior);
            assert!(
                matches!(result, Err(crate::Error::OpenShadowBoundary { .. })),
                "{what}: {result:?}"
            );
        }
    }

    #[test]
    fn a_cut_horizon_or_a_far_point_leaves_nothing_interior() {
        let (light, occluders, mut points) = set_up(4);
        // A point tilted so that its horizon cuts the light.
        let tilted = DVec3::new(1.0, 0.0, 0.1).normalize();
        points.push(ShadingPoint::new(DVec3::ZERO, tilted, DVec3::Z).unwrap());
        assert!(interior_of(&light, &points, &occluders).iter().all(|&i| !i));
        // A point far to the side: the occluder is outside its pyramid.
        let (light, occluders, mut points) = set_up(4);
        points.push(ShadingPoint::new(DVec3::new(5.0, 0.0, 0.0), DVec3::Z, DVec3::Z).unwrap());
        assert!(interior_of(&light, &points, &occluders).iter().all(|&i| !i));
    }
}
