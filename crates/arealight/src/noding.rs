//! Edges on the boolean's grid split at every other edge's end that lies
//! within [`NEAR_END_CELLS`] of them, before the boolean runs.
//!
//! `i_overlay` rounds each crossing it finds to the grid, then looks for
//! crossings again among the pieces, widening its snapping radius every
//! round until none is left. Where several edges run within a cell of one
//! line, each round's rounding makes new near-crossings among them, and the
//! rounds multiply the pieces: one call with 483 edges, whose ends shared
//! 72 grid points, went through 22 rounds and 650,000 pieces (2.6 s), and
//! one with 1,282 edges took 51 s (both from a randomised check with soups
//! of triangles that share corners). The shadows of occluder edges that lie
//! in one plane through the apex make such runs too: they fall on one line,
//! and the grid puts their ends up to a cell to either side of it.
//!
//! Splitting each edge at the ends that lie that close turns such a run
//! into pieces between the same grid points, which the boolean merges
//! exactly in its first round. It is the vertex part of snap rounding's
//! "hot pixels" (Hobby 1999). On the grid the region moves by at most
//! [`NEAR_END_CELLS`] cells; the result's vertices are then put back on
//! the f64 source edges as before (`recover` in the visibility module),
//! which allows for that move.

use i_overlay::i_float::int::point::IntPoint;
use smallvec::SmallVec;

/// How close, in grid cells, an end must be to an edge for the edge to be
/// split there. Rounding a crossing to the grid moves it by up to √2/2 of
/// a cell, so ends within one cell are the ones the boolean's rounds trip
/// over; two cells leaves a margin. It bounds how far the split moves an
/// edge, so it must stay a few cells (the grid is ~4e-9 of the light).
pub(crate) const NEAR_END_CELLS: i64 = 2;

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

/// The ends of a set of edges, sorted by x then y, so that an edge looks
/// only at the ends in the band of x it spans.
struct Ends {
    by_x: SmallVec<[u64; 256]>,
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

impl Ends {
    fn of<D>(edges: &[GridEdge<D>]) -> Self {
        let mut by_x: SmallVec<[u64; 256]> =
            edges.iter().flat_map(|e| [key(e.a), key(e.b)]).collect();
        by_x.sort_unstable();
        by_x.dedup();
        Self { by_x }
    }

    /// The ends strictly between `a` and `b` along the edge and within
    /// [`NEAR_END_CELLS`] of its line, each with its distance along it (in
    /// units of |b − a|²), in order from `a`.
    fn near(&self, a: IntPoint<i32>, b: IntPoint<i32>) -> SmallVec<[(i64, IntPoint<i32>); 4]> {
        let d = (i64::from(b.x - a.x), i64::from(b.y - a.y));
        let length2 = d.0 * d.0 + d.1 * d.1;
        let reach = NEAR_END_CELLS as i32;
        let (x_lo, x_hi) = (a.x.min(b.x) - reach, a.x.max(b.x) + reach);
        let (y_lo, y_hi) = (a.y.min(b.y) - reach, a.y.max(b.y) + reach);
        let start = self
            .by_x
            .partition_point(|&k| k < key(IntPoint::new(x_lo, i32::MIN)));
        let mut found = SmallVec::new();
        for p in self.by_x[start..].iter().map(|&k| point(k)) {
            if p.x > x_hi {
                break;
            }
            if p.y < y_lo || p.y > y_hi || p == a || p == b {
                continue;
            }
            // t = (p − a)·d along the edge, c = d × (p − a) across it:
            // inside when 0 < t < |d|² and c² ≤ reach²·|d|².
            let w = (i64::from(p.x - a.x), i64::from(p.y - a.y));
            let t = w.0 * d.0 + w.1 * d.1;
            if t <= 0 || t >= length2 {
                continue;
            }
            let c = i128::from(d.0 * w.1 - d.1 * w.0);
            if c * c <= i128::from(NEAR_END_CELLS.pow(2)) * i128::from(length2) {
                found.push((t, p));
            }
        }
        found.sort_unstable_by_key(|&(t, p)| (t, key(p)));
        found
    }
}

/// `edges`, each split at every other end within [`NEAR_END_CELLS`] of
/// it, given to `emit` in order: a split edge as a chain through those ends
/// in order along it, each piece keeping the edge's data; an edge near no
/// end as it is. A split edge and its reverse get the same chain run
/// backwards, so they still cancel: the ends are ordered along the edge
/// taken from its lower end (by x, then y), also where two lie level.
pub(crate) fn split_at_near_ends<D: Copy>(
    edges: &[GridEdge<D>],
    mut emit: impl FnMut(GridEdge<D>),
) {
    let ends = Ends::of(edges);
    for edge in edges {
        if edge.a == edge.b {
            emit(*edge);
            continue;
        }
        let near = match key(edge.a) < key(edge.b) {
            true => ends.near(edge.a, edge.b),
            false => {
                let mut backwards = ends.near(edge.b, edge.a);
                backwards.reverse();
                backwards
            }
        };
        let mut from = edge.a;
        for (_, to) in near {
            emit(GridEdge {
                a: from,
                b: to,
                data: edge.data,
            });
            from = to;
        }
        emit(GridEdge { a: from, ..*edge });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        split_at_near_ends(input, |piece| out.push(piece));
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
    fn an_edge_is_split_at_ends_beside_it_and_only_there() {
        // The edge runs along y = 0; ends 1 and 2 cells beside it split
        // it, one 3 cells off and ones past its ends do not.
        let input = edges(&[
            ((0, 0), (100, 0)),
            ((30, 1), (30, 50)),
            ((60, -2), (60, -50)),
            ((80, 3), (80, 50)),
            ((-1, 0), (-1, 9)),
            ((101, 1), (101, 9)),
        ]);
        let out = split(&input);
        assert_eq!(
            chain(&out, 0),
            [((0, 0), (30, 1)), ((30, 1), (60, -2)), ((60, -2), (100, 0))]
        );
        // The others are near no end but their own, and keep their place.
        assert_eq!(&out[3..], &input[1..]);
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

    /// Edge 0 of `list` and its reverse, edge 1, split into the same three
    /// pieces, the reverse's run backwards.
    fn assert_reverse_runs_backwards(list: &[Cells]) {
        let out = split(&edges(list));
        let forward = chain(&out, 0);
        let mut backward: Vec<Cells> = chain(&out, 1).iter().map(|&(a, b)| (b, a)).collect();
        backward.reverse();
        assert_eq!(forward.len(), 3);
        assert_eq!(forward, backward);
    }

    #[test]
    fn an_edge_and_its_reverse_are_split_alike() {
        assert_reverse_runs_backwards(&[
            ((0, 0), (1000, 7)),
            ((1000, 7), (0, 0)),
            ((400, 4), (400, 90)),
            ((700, 4), (700, -90)),
        ]);
    }

    #[test]
    fn ends_level_along_an_edge_are_taken_in_the_same_order_both_ways() {
        // (50, 1) and (50, −1) lie at the same distance along the edge:
        // the reverse must still run the same chain backwards.
        assert_reverse_runs_backwards(&[
            ((0, 0), (100, 0)),
            ((100, 0), (0, 0)),
            ((50, 1), (50, 90)),
            ((50, -1), (50, -90)),
        ]);
    }

    #[test]
    fn degenerate_and_lone_edges_pass_through() {
        let input = edges(&[((5, 5), (5, 5)), ((0, 0), (10, 0))]);
        assert_eq!(split(&input), input);
    }
}
