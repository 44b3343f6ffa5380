//! Snap rounding of the boolean's edges on its grid, before the boolean
//! runs: every edge is split at each *hot pixel* it passes through, the
//! grid points of the edges' ends and of their crossings (Hobby 1999;
//! Guibas & Marimont 1998).
//!
//! `i_overlay` rounds each crossing it finds to the grid, then looks for
//! crossings again among the pieces, widening its snapping radius every
//! round until none is left. Where several edges run within a cell of one
//! line, or cross at small angles, each round's rounding makes new
//! near-crossings among them, and the rounds multiply the pieces:
//! measured, one call with 483 edges whose ends shared 72 grid points went
//! through 22 rounds and 650,000 pieces (2.6 s); 135 edges of a fan of thin
//! triangles through nearly one point, 640,000 pieces (9 s); a bundle of
//! 630 nearly parallel crossing edges, over four minutes.
//!
//! Snap rounding ends that: once each edge runs through the centre of
//! every hot pixel (the half-open unit square about a hot grid point, the
//! points that round to it) it meets, two
//! pieces either share their ends, overlap along one line, or are apart
//! (the theorem of snap rounding), so the boolean finds every crossing at
//! a grid point in its first round and merges what overlaps. On the grid
//! each piece lies within half a diagonal (√2/2 cell) of its source edge;
//! the result's vertices are then put back on the f64 source edges (`recover`
//! in the visibility module), which allows for [`SNAP_REACH_CELLS`].

use i_overlay::i_float::int::point::IntPoint;
use smallvec::SmallVec;
use std::cell::OnceCell;

/// How far, in grid cells, snap rounding may move a piece off its source
/// edge, as `recover` allows for it: √2/2 cell at most, so 2 leaves a
/// margin for the rounding of the f64 ends to the grid.
pub(crate) const SNAP_REACH_CELLS: i64 = 2;

/// A directed edge between two grid points, carrying `data`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GridEdge<D> {
    /// Where the edge starts.
    pub a: IntPoint<i32>,
    /// Where it ends.
    pub b: IntPoint<i32>,
    /// What the edge came from; every piece of a split edge keeps it.
    pub data: D,
}

/// The hot pixels an edge meets, with their distances along it.
type Met = SmallVec<[(i64, IntPoint<i32>); 4]>;

/// The hot pixels of a set of edges, sorted by x then y, so that an edge
/// looks only at the ones in the band of x it spans; where that band holds
/// more than `band_limit` of them, it looks through a k-d tree instead
/// (filed on first need), only at the ones in the boxes it passes near.
struct HotPixels {
    by_x: SmallVec<[u64; 256]>,
    tree: OnceCell<HotPixelTree>,
    band_limit: usize,
}

/// An edge whose band of x holds more hot pixels than this finds the ones
/// it meets through a [`HotPixelTree`] instead of testing each in the band:
/// a long edge across a dense shadow or through a pencil's crossings
/// otherwise tests thousands. A short edge's band is cheaper to scan than
/// the tree is to descend. Measured on random soups of 120 to 1400 edges
/// (223 to 4597 hot pixels), against scanning every band: always through
/// the tree, up to 2.3× the time; through it past 256 in a band, up to
/// 1.7×; past 1024, 0.87–1.06× (noise). The slivers bench's dense soup
/// and pencils are where the tree pays.
const BAND_SCAN_LIMIT: usize = 1024;

/// Hot pixels per leaf of a [`HotPixelTree`].
const TREE_LEAF: usize = 8;

/// Hot pixels filed in a k-d tree: each node holds the pixels
/// `points[start..end]` and their bounding box, and a split node's two
/// halves (split at the median along the box's longer side) follow as
/// nodes `left` and `left + 1`.
struct HotPixelTree {
    points: Vec<IntPoint<i32>>,
    nodes: Vec<TreeNode>,
}

/// One node of a [`HotPixelTree`].
#[derive(Clone, Copy)]
struct TreeNode {
    lo: IntPoint<i32>,
    hi: IntPoint<i32>,
    start: u32,
    end: u32,
    /// The first of the two halves; 0 for a leaf (the root is no one's).
    left: u32,
}

/// A grid point as a key that sorts by x, then y.
fn key(p: IntPoint<i32>) -> u64 {
    let biased = |v: i32| u64::from((v as u32) ^ 0x8000_0000);
    (biased(p.x) << 32) | biased(p.y)
}

/// The grid point of a key.
fn point(key: u64) -> IntPoint<i32> {
    let unbiased = |v: u64| ((v as u32) ^ 0x8000_0000) as i32;
    IntPoint::new(unbiased(key >> 32), unbiased(key))
}

/// (b − a) × (c − a), exactly.
fn orient(a: IntPoint<i32>, b: IntPoint<i32>, c: IntPoint<i32>) -> i128 {
    let (ux, uy) = (
        i128::from(b.x) - i128::from(a.x),
        i128::from(b.y) - i128::from(a.y),
    );
    let (vx, vy) = (
        i128::from(c.x) - i128::from(a.x),
        i128::from(c.y) - i128::from(a.y),
    );
    ux * vy - uy * vx
}

/// n / d rounded to the nearest integer (d > 0), exactly.
fn div_round(n: i128, d: i128) -> i128 {
    debug_assert!(d > 0);
    (2 * n + d).div_euclid(2 * d)
}

/// The grid point nearest the crossing of `e` and `f` when they cross
/// properly (each has its ends strictly on either side of the other's
/// line); `None` otherwise (apart, touching, or on one line: ends that lie
/// on the other edge are hot pixels already).
fn crossing<D>(e: &GridEdge<D>, f: &GridEdge<D>) -> Option<IntPoint<i32>> {
    let (d1, d2) = (orient(f.a, f.b, e.a), orient(f.a, f.b, e.b));
    if (d1 > 0) == (d2 > 0) || d1 == 0 || d2 == 0 {
        return None;
    }
    let (d3, d4) = (orient(e.a, e.b, f.a), orient(e.a, e.b, f.b));
    if (d3 > 0) == (d4 > 0) || d3 == 0 || d4 == 0 {
        return None;
    }
    // e.a + (e.b − e.a)·d1/(d1 − d2), with d1/(d1 − d2) in (0, 1).
    let (n, d) = match d1 > 0 {
        true => (d1, d1 - d2),
        false => (-d1, d2 - d1),
    };
    let along = |from: i32, to: i32| {
        let offset = div_round((i128::from(to) - i128::from(from)) * n, d);
        // Between the edge's own ends, so it fits.
        (i128::from(from) + offset) as i32
    };
    Some(IntPoint::new(along(e.a.x, e.b.x), along(e.a.y, e.b.y)))
}

/// Every proper crossing's grid point, by a sweep in x over the edges'
/// boxes: only edges whose boxes overlap are tested.
fn crossings<D>(edges: &[GridEdge<D>], out: &mut SmallVec<[u64; 256]>) {
    let span = |e: &GridEdge<D>| (e.a.x.min(e.b.x), e.a.x.max(e.b.x));
    let mut order: SmallVec<[u32; 256]> = (0..edges.len() as u32).collect();
    order.sort_unstable_by_key(|&i| span(&edges[i as usize]).0);
    let mut active: SmallVec<[u32; 64]> = SmallVec::new();
    for &i in &order {
        let e = &edges[i as usize];
        let (x_lo, _) = span(e);
        let (y_lo, y_hi) = (e.a.y.min(e.b.y), e.a.y.max(e.b.y));
        active.retain(|j| span(&edges[*j as usize]).1 >= x_lo);
        for &j in &active {
            let f = &edges[j as usize];
            if f.a.y.max(f.b.y) < y_lo || f.a.y.min(f.b.y) > y_hi {
                continue;
            }
            if let Some(q) = crossing(e, f) {
                out.push(key(q));
            }
        }
        active.push(i);
    }
}

impl HotPixels {
    /// The ends of `edges` and the grid points of their crossings.
    fn of<D>(edges: &[GridEdge<D>]) -> Self {
        let mut by_x: SmallVec<[u64; 256]> =
            edges.iter().flat_map(|e| [key(e.a), key(e.b)]).collect();
        crossings(edges, &mut by_x);
        by_x.sort_unstable();
        by_x.dedup();
        Self {
            by_x,
            tree: OnceCell::new(),
            band_limit: BAND_SCAN_LIMIT,
        }
    }

    /// The hot pixels whose pixel the edge a → b meets ([`meets_square`]),
    /// strictly between its ends along it (so not `a` or `b`), each with
    /// its distance along it (in units of |b − a|²), in order from `a`.
    fn met(&self, a: IntPoint<i32>, b: IntPoint<i32>) -> Met {
        let mut found = SmallVec::new();
        let mut test = |p: IntPoint<i32>| {
            if let Some(t) = strictly_met(a, b, p) {
                found.push((t, p));
            }
        };
        // The band of x of the edge's box widened by one cell.
        let (x_lo, x_hi) = (a.x.min(b.x) - 1, a.x.max(b.x) + 1);
        let (y_lo, y_hi) = (a.y.min(b.y) - 1, a.y.max(b.y) + 1);
        let start = self
            .by_x
            .partition_point(|&k| k < key(IntPoint::new(x_lo, i32::MIN)));
        // The band's end is looked for only when all that follows its start
        // could make it too long to scan.
        let long = self.by_x.len() - start > self.band_limit && {
            let end = self
                .by_x
                .partition_point(|&k| k <= key(IntPoint::new(x_hi, i32::MAX)));
            end - start > self.band_limit
        };
        match long {
            true => self
                .tree
                .get_or_init(|| HotPixelTree::of(&self.by_x))
                .near(a, b, test),
            false => self.by_x[start..]
                .iter()
                .map(|&k| point(k))
                .take_while(|p| p.x <= x_hi)
                .filter(|p| (y_lo..=y_hi).contains(&p.y))
                .for_each(&mut test),
        }
        found.sort_unstable_by_key(|&(t, p)| (t, key(p)));
        found
    }
}

/// For hot pixel `p` whose pixel the edge a → b meets ([`meets_square`])
/// strictly between its ends along it, its distance along it (in units of
/// |b − a|²); `None` otherwise.
fn strictly_met(a: IntPoint<i32>, b: IntPoint<i32>, p: IntPoint<i32>) -> Option<i64> {
    let d = (i64::from(b.x - a.x), i64::from(b.y - a.y));
    let w = (i64::from(p.x - a.x), i64::from(p.y - a.y));
    let t = w.0 * d.0 + w.1 * d.1;
    let length2 = d.0 * d.0 + d.1 * d.1;
    (t > 0 && t < length2 && meets_square(a, b, p)).then_some(t)
}

impl HotPixelTree {
    /// Files the hot pixels of `by_x` (not empty).
    fn of(by_x: &[u64]) -> Self {
        debug_assert!(!by_x.is_empty());
        let mut tree = Self {
            points: by_x.iter().map(|&k| point(k)).collect(),
            nodes: Vec::with_capacity(2 * by_x.len() / TREE_LEAF + 1),
        };
        tree.nodes.push(tree.node(0, by_x.len()));
        // Split the nodes in the order they were made: each split appends
        // its two halves.
        let mut next = 0;
        while next < tree.nodes.len() {
            let node = tree.nodes[next];
            let (start, end) = (node.start as usize, node.end as usize);
            if end - start > TREE_LEAF {
                let mid = start + (end - start) / 2;
                let along_x = node.hi.x - node.lo.x >= node.hi.y - node.lo.y;
                let run = &mut tree.points[start..end];
                match along_x {
                    true => run.select_nth_unstable_by_key(mid - start, |p| (p.x, p.y)),
                    false => run.select_nth_unstable_by_key(mid - start, |p| (p.y, p.x)),
                };
                tree.nodes[next].left = tree.nodes.len() as u32;
                let (left, right) = (tree.node(start, mid), tree.node(mid, end));
                tree.nodes.extend([left, right]);
            }
            next += 1;
        }
        tree
    }

    /// A leaf over `points[start..end]` with their bounding box.
    fn node(&self, start: usize, end: usize) -> TreeNode {
        let run = &self.points[start..end];
        let (lo, hi) = run.iter().fold(
            (
                IntPoint::new(i32::MAX, i32::MAX),
                IntPoint::new(i32::MIN, i32::MIN),
            ),
            |(lo, hi), p| {
                (
                    IntPoint::new(lo.x.min(p.x), lo.y.min(p.y)),
                    IntPoint::new(hi.x.max(p.x), hi.y.max(p.y)),
                )
            },
        );
        TreeNode {
            lo,
            hi,
            start: start as u32,
            end: end as u32,
            left: 0,
        }
    }

    /// Every hot pixel in the leaves whose boxes, widened by one cell,
    /// the edge a → b meets: a pixel whose square (half a cell about it)
    /// the edge meets is among them.
    fn near(&self, a: IntPoint<i32>, b: IntPoint<i32>, mut visit: impl FnMut(IntPoint<i32>)) {
        let mut stack: SmallVec<[u32; 64]> = smallvec::smallvec![0];
        while let Some(k) = stack.pop() {
            let node = &self.nodes[k as usize];
            let widened = (
                IntPoint::new(node.lo.x - 1, node.lo.y - 1),
                IntPoint::new(node.hi.x + 1, node.hi.y + 1),
            );
            if !segment_meets_box(a, b, widened.0, widened.1) {
                continue;
            }
            match node.left {
                0 => self.points[node.start as usize..node.end as usize]
                    .iter()
                    .copied()
                    .for_each(&mut visit),
                left => stack.extend([left, left + 1]),
            }
        }
    }
}

/// Whether the segment a → b meets the closed box [lo, hi], exactly: their
/// boxes overlap and the box's corners are not all strictly on one side of
/// the segment's line (the separating axes of a segment and a box).
fn segment_meets_box(
    a: IntPoint<i32>,
    b: IntPoint<i32>,
    lo: IntPoint<i32>,
    hi: IntPoint<i32>,
) -> bool {
    corner_sides(a, b, lo, hi)
        .is_some_and(|sides| !(sides.iter().all(|&s| s > 0) || sides.iter().all(|&s| s < 0)))
}

/// The sides of the segment a → b's line on which the corners of the box
/// [lo, hi] lie (the signs of [`orient`]: lower left, lower right, upper
/// right, upper left); `None` when the segment's box and this one are apart.
fn corner_sides(
    a: IntPoint<i32>,
    b: IntPoint<i32>,
    lo: IntPoint<i32>,
    hi: IntPoint<i32>,
) -> Option<[i128; 4]> {
    if a.x.max(b.x) < lo.x || a.x.min(b.x) > hi.x || a.y.max(b.y) < lo.y || a.y.min(b.y) > hi.y {
        return None;
    }
    Some(
        [
            IntPoint::new(lo.x, lo.y),
            IntPoint::new(hi.x, lo.y),
            IntPoint::new(hi.x, hi.y),
            IntPoint::new(lo.x, hi.y),
        ]
        .map(|c| orient(a, b, c).signum()),
    )
}

/// Whether the segment a → b meets the pixel of `p`, the half-open unit
/// square [p − ½, p + ½)² (in doubled coordinates, its corners 2p ± (1, 1)):
/// their boxes overlap and the square's corners are not all strictly on
/// one side of the segment's line, nor all but its lower-left one, which
/// the line then only touches.
fn meets_square(a: IntPoint<i32>, b: IntPoint<i32>, p: IntPoint<i32>) -> bool {
    // Doubled, the grid's coordinates (within ±2^28) still fit i32.
    let double = |x: i32, y: i32| IntPoint::new(2 * x, 2 * y);
    let (a2, b2) = (double(a.x, a.y), double(b.x, b.y));
    let (px, py) = (2 * p.x, 2 * p.y);
    let corners = (IntPoint::new(px - 1, py - 1), IntPoint::new(px + 1, py + 1));
    let Some(sides) = corner_sides(a2, b2, corners.0, corners.1) else {
        return false;
    };
    let (above, below) = (
        sides.iter().filter(|&&s| s > 0).count(),
        sides.iter().filter(|&&s| s < 0).count(),
    );
    match (above, below) {
        (4, _) | (_, 4) => false,
        // Through one corner only: the pixel is half-open, [p − ½, p + ½)²
        // (a crossing rounds half up), so it holds only its lower-left
        // corner. Counting all four pixels at a corner routes the edge
        // round two it does not enter, and such pieces can still cross.
        (3, 0) | (0, 3) => sides[0] == 0,
        _ => true,
    }
}

/// `edges` snap-rounded: each split at every hot pixel (an end or a
/// crossing's grid point) whose pixel it meets, given to `emit` in
/// order: a split edge as a chain through those points in order along it,
/// each piece keeping the edge's data; an edge through no other hot pixel
/// as it is. A split edge and its reverse get the same chain run
/// backwards, so they still cancel: the points are ordered along the edge
/// taken from its lower end (by x, then y), also where two lie level.
///
/// Copies of one edge (either way round; mapping shadows into a light's
/// box gives a side's segment once per layer of shadow beyond it) are
/// rounded once.
pub(crate) fn snap_round<D: Copy>(edges: &[GridEdge<D>], mut emit: impl FnMut(GridEdge<D>)) {
    // Each distinct edge from its lower end, and which one each edge is.
    let mut keyed: Vec<(u64, u64, u32)> = edges
        .iter()
        .enumerate()
        .map(|(i, e)| {
            let (ka, kb) = (key(e.a), key(e.b));
            (ka.min(kb), ka.max(kb), i as u32)
        })
        .collect();
    keyed.sort_unstable();
    let mut distinct: Vec<GridEdge<()>> = Vec::new();
    let mut which = vec![0u32; edges.len()];
    for (k, &(lo, hi, i)) in keyed.iter().enumerate() {
        if k == 0 || (keyed[k - 1].0, keyed[k - 1].1) != (lo, hi) {
            distinct.push(GridEdge {
                a: point(lo),
                b: point(hi),
                data: (),
            });
        }
        which[i as usize] = distinct.len() as u32 - 1;
    }
    let hot = HotPixels::of(&distinct);
    let met: Vec<Met> = distinct
        .iter()
        .map(|e| match e.a == e.b {
            true => SmallVec::new(),
            false => hot.met(e.a, e.b),
        })
        .collect();
    for (edge, &d) in edges.iter().zip(&which) {
        let through = &met[d as usize];
        let forwards = key(edge.a) <= key(edge.b);
        let mut from = edge.a;
        let mut step = |to: IntPoint<i32>| {
            emit(GridEdge {
                a: from,
                b: to,
                data: edge.data,
            });
            from = to;
        };
        match forwards {
            true => through.iter().for_each(|&(_, to)| step(to)),
            false => through.iter().rev().for_each(|&(_, to)| step(to)),
        }
        emit(GridEdge { a: from, ..*edge });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_pcg::Pcg64Mcg;

    type Cells = ((i32, i32), (i32, i32));

    /// Edges numbered by their place in the list.
    fn edges(list: &[Cells]) -> Vec<GridEdge<usize>> {
        list.iter()
            .enumerate()
            .map(|(i, &(a, b))| GridEdge {
                a: IntPoint::new(a.0, a.1),
                b: IntPoint::new(b.0, b.1),
                data: i,
            })
            .collect()
    }

    fn split(input: &[GridEdge<usize>]) -> Vec<GridEdge<usize>> {
        let mut out = Vec::new();
        snap_round(input, |piece| out.push(piece));
        out
    }

    /// The pieces that came from edge `i`, as cell pairs.
    fn chain(out: &[GridEdge<usize>], i: usize) -> Vec<Cells> {
        out.iter()
            .filter(|e| e.data == i)
            .map(|e| ((e.a.x, e.a.y), (e.b.x, e.b.y)))
            .collect()
    }

    #[test]
    fn an_edge_is_split_at_the_hot_pixels_it_meets_and_only_there() {
        // Edge 0 runs along y = 0. Hot pixels on it: the end (30, 0) of
        // edge 1, and the crossings with edges 4 (at (75, 0) exactly) and
        // 5 (at x = 41.36…, rounded to (41, 0)). An end one cell beside it
        // (edge 2) or past its end (edge 3) is not met.
        let input = edges(&[
            ((0, 0), (100, 0)),
            ((30, 0), (30, 50)),
            ((60, 1), (60, 50)),
            ((-1, 0), (-1, 9)),
            ((70, -5), (80, 5)),
            ((40, -5), (43, 6)),
        ]);
        let out = split(&input);
        assert_eq!(
            chain(&out, 0),
            [
                ((0, 0), (30, 0)),
                ((30, 0), (41, 0)),
                ((41, 0), (75, 0)),
                ((75, 0), (100, 0))
            ]
        );
        // The crossing edges run through their crossing's pixel too.
        assert_eq!(chain(&out, 4), [((70, -5), (75, 0)), ((75, 0), (80, 5))]);
        assert_eq!(chain(&out, 5), [((40, -5), (41, 0)), ((41, 0), (43, 6))]);
        // The others meet no hot pixel but their own ends.
        for (i, e) in input.iter().enumerate().take(4).skip(1) {
            assert_eq!(chain(&out, i), [((e.a.x, e.a.y), (e.b.x, e.b.y))]);
        }
    }

    /// Whether pieces p and q cross properly (each has its ends strictly
    /// on either side of the other's line).
    fn cross_properly(p: &GridEdge<usize>, q: &GridEdge<usize>) -> bool {
        let opposite = |x: i128, y: i128| (x > 0 && y < 0) || (x < 0 && y > 0);
        opposite(orient(q.a, q.b, p.a), orient(q.a, q.b, p.b))
            && opposite(orient(p.a, p.b, q.a), orient(p.a, p.b, q.b))
    }

    /// A pencil of long edges through nearly one point, at angles a few
    /// 1e-7 rad apart, with their ends and the point jittered by a few
    /// cells: the shadows of a fan of thin triangles whose crossings the
    /// boolean's own rounds kept re-rounding (a fan of 45 such triangles
    /// took 9 s; a bundle of 210, over four minutes).
    fn pencil(rng: &mut Pcg64Mcg, count: usize) -> Vec<GridEdge<usize>> {
        let centre = (rng.gen_range(-1e6..1e6_f64), rng.gen_range(-1e6..1e6_f64));
        let base = rng.gen_range(0.0..std::f64::consts::PI);
        (0..count)
            .map(|i| {
                let angle = base + 3e-7 * rng.gen_range(-1.0..1.0);
                let (sin, cos) = angle.sin_cos();
                let reach = |rng: &mut Pcg64Mcg| rng.gen_range(2e7..3e8_f64);
                let jitter = |rng: &mut Pcg64Mcg| rng.gen_range(-3.0..3.0_f64);
                let (r0, r1) = (reach(rng), reach(rng));
                let at = |r: f64, rng: &mut Pcg64Mcg| {
                    IntPoint::new(
                        (centre.0 + r * cos + jitter(rng)).round() as i32,
                        (centre.1 + r * sin + jitter(rng)).round() as i32,
                    )
                };
                GridEdge {
                    a: at(-r0, rng),
                    b: at(r1, rng),
                    data: i,
                }
            })
            .collect()
    }

    #[test]
    fn snap_rounded_pieces_never_cross_and_stay_near_their_edges() {
        // The theorem of snap rounding, checked on pencils: two pieces
        // share ends, overlap along one line or are apart; and each piece
        // lies within √2/2 cell of its edge's line.
        let mut rng = Pcg64Mcg::seed_from_u64(17);
        for _ in 0..20 {
            let input = pencil(&mut rng, 30);
            let out = split(&input);
            for (i, p) in out.iter().enumerate() {
                for q in &out[i + 1..] {
                    assert!(!cross_properly(p, q), "{p:?} crosses {q:?}");
                }
                let e = &input[p.data];
                let length2 = {
                    let (dx, dy) = (i128::from(e.b.x - e.a.x), i128::from(e.b.y - e.a.y));
                    dx * dx + dy * dy
                };
                for end in [p.a, p.b] {
                    // (distance to the line)² ≤ 1/2 cell², in integers.
                    let c = orient(e.a, e.b, end);
                    assert!(2 * c * c <= length2, "{end:?} is off {e:?}");
                }
            }
            for (i, e) in input.iter().enumerate() {
                let pieces = chain(&out, i);
                assert_eq!(pieces.first().unwrap().0, (e.a.x, e.a.y));
                assert_eq!(pieces.last().unwrap().1, (e.b.x, e.b.y));
                assert!(pieces.windows(2).all(|w| w[0].1 == w[1].0));
            }
        }
    }

    /// The hot pixels of `edges`, once always scanned by band and once
    /// always looked up in the tree.
    fn both_ways(edges: &[GridEdge<usize>]) -> (HotPixels, HotPixels) {
        let scanned = HotPixels {
            band_limit: usize::MAX,
            ..HotPixels::of(edges)
        };
        let filed = HotPixels {
            band_limit: 0,
            ..HotPixels::of(edges)
        };
        (scanned, filed)
    }

    #[test]
    fn the_tree_finds_the_same_hot_pixels_as_the_scan() {
        // Small grids (edges through pixel corners, along node boxes,
        // vertical and horizontal), a wide flat box (one row of pixels),
        // pencils of nearly parallel edges across a huge grid, and edges
        // that reach past the hot pixels' box.
        let mut rng = Pcg64Mcg::seed_from_u64(41);
        let mut checked = 0;
        for case in 0..600 {
            let list: Vec<GridEdge<usize>> = match case % 3 {
                0 | 1 => {
                    let (w, h) = match case % 3 {
                        0 => (rng.gen_range(2..40), rng.gen_range(2..40)),
                        _ => (rng.gen_range(1000..100_000), rng.gen_range(1..4)),
                    };
                    let count = rng.gen_range(1..60);
                    (0..count)
                        .map(|i| {
                            let mut at = || IntPoint::new(rng.gen_range(0..w), rng.gen_range(0..h));
                            let mut e = GridEdge {
                                a: at(),
                                b: at(),
                                data: i,
                            };
                            match i % 5 {
                                0 => e.b.x = e.a.x,
                                1 => e.b.y = e.a.y,
                                _ => {}
                            }
                            e
                        })
                        .collect()
                }
                _ => {
                    let count = rng.gen_range(2..40);
                    pencil(&mut rng, count)
                }
            };
            let (scanned, filed) = both_ways(&list);
            let (lo, hi) = scanned.by_x.iter().map(|&k| point(k)).fold(
                ((i32::MAX, i32::MAX), (i32::MIN, i32::MIN)),
                |(lo, hi), p| {
                    (
                        (lo.0.min(p.x), lo.1.min(p.y)),
                        (hi.0.max(p.x), hi.1.max(p.y)),
                    )
                },
            );
            // The edges themselves, and others between random points of
            // the box widened by a few cells (or by a quarter for pencils).
            let pad = |span: i32| 3.max(span / 4);
            let (px, py) = (pad(hi.0 - lo.0), pad(hi.1 - lo.1));
            let mut probes: Vec<(IntPoint<i32>, IntPoint<i32>)> =
                list.iter().map(|e| (e.a, e.b)).collect();
            for _ in 0..40 {
                let mut at = || {
                    IntPoint::new(
                        rng.gen_range(lo.0 - px..=hi.0 + px),
                        rng.gen_range(lo.1 - py..=hi.1 + py),
                    )
                };
                probes.push((at(), at()));
            }
            for (a, b) in probes {
                if a == b {
                    continue;
                }
                let (s, f) = (scanned.met(a, b), filed.met(a, b));
                assert_eq!(s, f, "case {case}: edge {a:?} → {b:?}");
                checked += usize::from(!s.is_empty());
            }
        }
        // Most probes meet some hot pixel, so the comparison means something.
        assert!(checked > 5000, "only {checked} probes met a hot pixel");
    }

    #[test]
    fn snap_rounded_pieces_on_small_grids_never_cross() {
        // Edges between the points of 6 × 6 and 20 × 20 grids: many pass
        // exactly through pixel corners, cross at half-integer points, run
        // along one line or share ends.
        let mut rng = Pcg64Mcg::seed_from_u64(23);
        for case in 0..1000 {
            let size = if case % 2 == 0 { 6 } else { 20 };
            let count = rng.gen_range(2..20);
            let list: Vec<Cells> = (0..count)
                .map(|_| {
                    let mut at = || (rng.gen_range(0..size), rng.gen_range(0..size));
                    (at(), at())
                })
                .collect();
            let out = split(&edges(&list));
            for (i, p) in out.iter().enumerate() {
                for q in &out[i + 1..] {
                    assert!(!cross_properly(p, q), "case {case}: {p:?} crosses {q:?}");
                }
            }
        }
    }

    #[test]
    fn copies_of_an_edge_either_way_are_rounded_alike() {
        let input = edges(&[
            ((0, 0), (100, 3)),
            ((100, 3), (0, 0)),
            ((0, 0), (100, 3)),
            ((50, -20), (52, 30)),
        ]);
        let out = split(&input);
        let forward = chain(&out, 0);
        assert_eq!(forward.len(), 2);
        assert_eq!(chain(&out, 2), forward);
        let mut backward: Vec<Cells> = chain(&out, 1).iter().map(|&(a, b)| (b, a)).collect();
        backward.reverse();
        assert_eq!(backward, forward);
    }

    #[test]
    fn a_run_of_nearly_collinear_edges_becomes_shared_pieces() {
        // Measured: five of these edges lie within 0.7 cells of one line
        // (shadows of soup edges in one plane through the apex); the
        // boolean went through 17 rounds on them without the split.
        let input = edges(&[
            ((21534142, -9705277), (23984272, 1956364)),
            ((23984272, 1956364), (-549990, 6920149)),
            ((23501851, 2053967), (20539697, 2653272)),
            ((26471125, 1453222), (20640221, 2632934)),
            ((20640221, 2632934), (26881490, -9705277)),
            ((37634105, -805278), (7080864, 5376271)),
            ((37634105, -805278), (17229785, 3322935)),
        ]);
        let out = split(&input);
        // Each edge became a chain from its start to its end.
        for (i, e) in input.iter().enumerate() {
            let pieces = chain(&out, i);
            assert_eq!(pieces.first().unwrap().0, (e.a.x, e.a.y));
            assert_eq!(pieces.last().unwrap().1, (e.b.x, e.b.y));
            assert!(pieces.windows(2).all(|w| w[0].1 == w[1].0));
        }
        // Pieces along the run now meet at shared ends: no end lies beside
        // the inside of a piece (within half a cell), so overlapping pieces
        // have the same ends.
        let ends: Vec<IntPoint<i32>> = out.iter().flat_map(|e| [e.a, e.b]).collect();
        for piece in &out {
            let d = (
                f64::from(piece.b.x - piece.a.x),
                f64::from(piece.b.y - piece.a.y),
            );
            let length2 = d.0 * d.0 + d.1 * d.1;
            for p in &ends {
                let w = (f64::from(p.x - piece.a.x), f64::from(p.y - piece.a.y));
                let t = (w.0 * d.0 + w.1 * d.1) / length2;
                let c = d.0 * w.1 - d.1 * w.0;
                let beside = c * c <= 0.25 * length2;
                assert!(
                    !(t > 0.0 && t < 1.0 && beside),
                    "{p:?} lies beside the inside of {piece:?}"
                );
            }
        }
        assert!(out.len() > input.len());
    }

    /// Edge 0 of `list` and its reverse, edge 1, split into the same
    /// `pieces` pieces, the reverse's run backwards.
    fn assert_reverse_runs_backwards(list: &[Cells], pieces: usize) {
        let out = split(&edges(list));
        let forward = chain(&out, 0);
        let mut backward: Vec<Cells> = chain(&out, 1).iter().map(|&(a, b)| (b, a)).collect();
        backward.reverse();
        assert_eq!(forward.len(), pieces);
        assert_eq!(forward, backward);
    }

    #[test]
    fn an_edge_and_its_reverse_are_split_alike() {
        // The edge passes (400, 2.8) and (700, 4.9): through the pixels
        // of the ends (400, 3) and (700, 5).
        assert_reverse_runs_backwards(
            &[
                ((0, 0), (1000, 7)),
                ((1000, 7), (0, 0)),
                ((400, 3), (400, 90)),
                ((700, 5), (700, -90)),
            ],
            3,
        );
    }

    #[test]
    fn an_edge_through_a_pixel_corner_takes_only_the_pixel_that_holds_it() {
        // The diagonal runs through (50.5, −50.5), the upper-right corner
        // of (50, −51)'s pixel and the lower-left one of (51, −50)'s: only
        // the second holds it, both ways round.
        assert_reverse_runs_backwards(
            &[
                ((0, 0), (100, -100)),
                ((100, -100), (0, 0)),
                ((50, -51), (50, -90)),
                ((51, -50), (90, -50)),
            ],
            2,
        );
        let out = split(&edges(&[
            ((0, 0), (100, -100)),
            ((50, -51), (50, -90)),
            ((51, -50), (90, -50)),
        ]));
        assert_eq!(
            chain(&out, 0),
            [((0, 0), (51, -50)), ((51, -50), (100, -100))]
        );
    }

    #[test]
    fn diagonals_crossing_at_a_pixel_corner_meet_at_its_pixel() {
        // They cross at (2.5, 3.5), which rounds (half up) to (3, 4), the
        // end of edge 0: edge 1 runs through it, and no pieces cross.
        let input = edges(&[((2, 3), (3, 4)), ((3, 3), (2, 4))]);
        let out = split(&input);
        assert_eq!(chain(&out, 0), [((2, 3), (3, 4))]);
        assert_eq!(chain(&out, 1), [((3, 3), (3, 4)), ((3, 4), (2, 4))]);
        for (i, p) in out.iter().enumerate() {
            for q in &out[i + 1..] {
                assert!(!cross_properly(p, q), "{p:?} crosses {q:?}");
            }
        }
    }

    #[test]
    fn degenerate_and_lone_edges_pass_through() {
        let input = edges(&[((5, 5), (5, 5)), ((0, 0), (10, 0))]);
        assert_eq!(split(&input), input);
    }
}
