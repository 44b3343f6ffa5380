//! Occluders checked and prepared once for many visibility queries: a
//! renderer builds one set for its scene and passes, per shading point,
//! only the indices of the candidates.
//!
//! Per triangle the set keeps its corners, its normal (b − a) × (c − a),
//! and, per edge, the neighbour that runs that edge the other way: when
//! both face P the same way their shared edge cancels in the winding
//! number (see [`crate::visibility`], "Edges, not triangles"). A query
//! marks which candidates it kept in a per-thread table stamped with a
//! generation, so that nothing the size of the set is cleared or allocated
//! per query.

use std::cell::RefCell;

use glam::DVec3;

use crate::error::{Error, Result};
use crate::visibility::{check_occluders, Occluder};

/// No neighbour across an edge (or one that runs it the same way).
pub(crate) const NO_NEIGHBOUR: u32 = u32::MAX;

/// Occluding triangles, validated once ([`OccluderSet::new`]), for
/// [`crate::CoplanarPyramid::visible_among`] and
/// [`crate::interior_occluders`].
#[derive(Debug, Clone, Default)]
pub struct OccluderSet {
    vertices: Vec<[DVec3; 3]>,
    normals: Vec<DVec3>,
    across: Vec<[u32; 3]>,
}

impl OccluderSet {
    /// The set of `occluders`. Errors: as [`crate::visible_region`] (a
    /// non-finite corner, a neighbour index out of range).
    pub fn new(occluders: &[Occluder]) -> Result<Self> {
        check_occluders(occluders)?;
        let vertices: Vec<[DVec3; 3]> = occluders.iter().map(|o| o.vertices).collect();
        let normals = vertices
            .iter()
            .map(|&[a, b, c]| (b - a).cross(c - a))
            .collect();
        let across = occluders
            .iter()
            .map(|o| {
                std::array::from_fn(|k| match o.neighbours[k] {
                    Some(j) if runs_opposite(&o.vertices, k, &vertices[j as usize]) => j,
                    _ => NO_NEIGHBOUR,
                })
            })
            .collect();
        Ok(Self {
            vertices,
            normals,
            across,
        })
    }

    /// The number of triangles.
    pub fn len(&self) -> usize {
        self.vertices.len()
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }

    /// Triangle `t`'s corners.
    pub fn vertices(&self, t: u32) -> &[DVec3; 3] {
        &self.vertices[t as usize]
    }

    /// Triangle `t`'s normal (b − a) × (c − a), not normalised.
    pub(crate) fn normal(&self, t: u32) -> DVec3 {
        self.normals[t as usize]
    }

    /// The neighbour across edge `k` of triangle `t` running it the other
    /// way, or [`NO_NEIGHBOUR`].
    pub(crate) fn across(&self, t: u32, k: usize) -> u32 {
        self.across[t as usize][k]
    }

    /// An [`Error::InvalidParameter`] when an index of `ids` (named `what`)
    /// is not in the set.
    pub(crate) fn check_indices(&self, ids: &[u32], what: &'static str) -> Result<()> {
        match ids.iter().find(|&&t| t as usize >= self.len()) {
            Some(&t) => Err(Error::InvalidParameter {
                what,
                reason: format!("index {t}, but the set has {} occluders", self.len()),
            }),
            None => Ok(()),
        }
    }
}

/// Whether `other` runs edge `k` of `vertices` the other way (the same two
/// corner values, bit for bit).
pub(crate) fn runs_opposite(vertices: &[DVec3; 3], k: usize, other: &[DVec3; 3]) -> bool {
    let (p, q) = (vertices[k], vertices[(k + 1) % 3]);
    (0..3).any(|e| other[e] == q && other[(e + 1) % 3] == p)
}

/// A per-thread table of one small mark per triangle of a set, valid for
/// one query: entries stamped with another generation read as 0.
#[derive(Default)]
pub(crate) struct Marks {
    generation: u32,
    stamps: Vec<u32>,
    marks: Vec<u8>,
}

impl Marks {
    /// The mark of `t` in this query (0 when unset).
    #[inline]
    pub(crate) fn get(&self, t: u32) -> u8 {
        match self.stamps[t as usize] == self.generation {
            true => self.marks[t as usize],
            false => 0,
        }
    }

    /// Sets the mark of `t` for this query.
    #[inline]
    pub(crate) fn set(&mut self, t: u32, mark: u8) {
        self.stamps[t as usize] = self.generation;
        self.marks[t as usize] = mark;
    }

    /// A fresh query over `len` triangles.
    fn begin(&mut self, len: usize) {
        if self.stamps.len() < len {
            self.stamps.resize(len, 0);
            self.marks.resize(len, 0);
        }
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            // Wrapped: no stamp may match a new generation by chance.
            self.stamps.fill(0);
            self.generation = 1;
        }
    }
}

thread_local! {
    static MARKS: RefCell<Marks> = RefCell::new(Marks::default());
}

/// Runs `f` with this thread's marks, fresh for a set of `len` triangles.
pub(crate) fn with_marks<R>(len: usize, f: impl FnOnce(&mut Marks) -> R) -> R {
    MARKS.with(|marks| {
        let marks = &mut *marks.borrow_mut();
        marks.begin(len);
        f(marks)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::visibility::weld_triangles;

    #[test]
    fn neighbours_that_run_an_edge_the_same_way_are_not_kept() {
        let (a, b, c, d) = (DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::ONE);
        // Consistent: b → c in the first, c → b in the second.
        let set = OccluderSet::new(&weld_triangles(&[[a, b, c], [c, b, d]]).unwrap()).unwrap();
        assert_eq!(set.across(0, 1), 1);
        // The second turned over: both run b → c.
        let set = OccluderSet::new(&weld_triangles(&[[a, b, c], [b, c, d]]).unwrap()).unwrap();
        assert_eq!(set.across(0, 1), NO_NEIGHBOUR);
        assert!(set.check_indices(&[0, 1], "ids").is_ok());
        assert!(set.check_indices(&[2], "ids").is_err());
    }

    #[test]
    fn marks_last_one_query() {
        with_marks(4, |m| {
            m.set(2, 7);
            assert_eq!(m.get(2), 7);
        });
        with_marks(4, |m| assert_eq!(m.get(2), 0));
    }
}
