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

use glam::{DVec2, DVec3};
use rustc_hash::FxHashMap;

use crate::error::{Error, Result};
use crate::visibility::{check_occluders, corner_key, facing_with, Occluder};

/// No neighbour across an edge (or one that runs it the same way).
pub(crate) const NO_NEIGHBOUR: u32 = u32::MAX;

/// Occluding triangles, validated once ([`OccluderSet::new`]), for
/// [`crate::CoplanarPyramid::visible_among`] and
/// [`crate::interior_occluders`].
#[derive(Debug, Clone, Default)]
pub struct OccluderSet {
    vertices: Vec<[DVec3; 3]>,
    normals: Vec<DVec3>,
    /// |b − a|²·|c − a|², for the rounding of n·(P − a)
    /// ([`crate::visibility::FACING_ROUNDING`]).
    spreads: Vec<f64>,
    across: Vec<[u32; 3]>,
    /// Per triangle, the ids of its corners: equal corners (bit for bit)
    /// share one, so that a query projects each once.
    corner_ids: Vec<[u32; 3]>,
    vertex_count: usize,
}

impl OccluderSet {
    /// The set of `occluders`. Errors: as [`crate::visible_region`] (a
    /// non-finite corner, a neighbour index out of range).
    pub fn new(occluders: &[Occluder]) -> Result<Self> {
        let mut set = Self::unshared(occluders)?;
        // One id per distinct corner (−0 = +0).
        let mut ids: FxHashMap<[u64; 3], u32> = FxHashMap::default();
        for (triangle, corner_ids) in set.vertices.iter().zip(&mut set.corner_ids) {
            for (&x, id) in triangle.iter().zip(corner_ids) {
                let next = ids.len() as u32;
                *id = *ids.entry(corner_key(x)).or_insert(next);
            }
        }
        set.vertex_count = ids.len();
        Ok(set)
    }

    /// [`OccluderSet::new`] without looking for shared corners (each
    /// triangle's are its own): for a set used by one query.
    pub(crate) fn unshared(occluders: &[Occluder]) -> Result<Self> {
        check_occluders(occluders)?;
        let vertices: Vec<[DVec3; 3]> = occluders.iter().map(|o| o.vertices).collect();
        let normals = vertices
            .iter()
            .map(|&[a, b, c]| (b - a).cross(c - a))
            .collect();
        let spreads = vertices
            .iter()
            .map(|&[a, b, c]| (b - a).length_squared() * (c - a).length_squared())
            .collect();
        let linked: Vec<[u32; 3]> = occluders
            .iter()
            .map(|o| {
                std::array::from_fn(|k| match o.neighbours[k] {
                    Some(j) if runs_opposite(&o.vertices, k, &vertices[j as usize]) => j,
                    _ => NO_NEIGHBOUR,
                })
            })
            .collect();
        let across = reciprocal_links(&vertices, &linked);
        let corner_ids = (0..occluders.len() as u32)
            .map(|t| [3 * t, 3 * t + 1, 3 * t + 2])
            .collect();
        Ok(Self {
            vertex_count: 3 * occluders.len(),
            vertices,
            normals,
            spreads,
            across,
            corner_ids,
        })
    }

    /// The triangles `ids` of this set as a set of their own, triangle
    /// `ids[i]` at index `i` (neighbours outside `ids` dropped): for many
    /// queries over the same few triangles, whose data then lie together
    /// in memory. Errors: [`Error::InvalidParameter`] for an index outside
    /// the set.
    pub fn subset(&self, ids: &[u32]) -> Result<OccluderSet> {
        self.check_indices(ids, "subset occluder")?;
        Ok(with_renumbering(self, |numbers| {
            self.subset_with(ids, numbers)
        }))
    }

    /// [`OccluderSet::subset`] with `numbers` blank (all [`NO_NEIGHBOUR`])
    /// for this set; they are left as they were found.
    fn subset_with(&self, ids: &[u32], numbers: &mut Renumbering) -> OccluderSet {
        let Renumbering { local, corner } = numbers;
        // Each listed triangle's position, and each corner's new id in
        // order of first use.
        for (i, &t) in ids.iter().enumerate() {
            local[t as usize] = i as u32;
        }
        let mut vertex_count = 0;
        let corner_ids = ids
            .iter()
            .map(|&t| {
                self.corner_ids[t as usize].map(|v| {
                    if corner[v as usize] == NO_NEIGHBOUR {
                        corner[v as usize] = vertex_count;
                        vertex_count += 1;
                    }
                    corner[v as usize]
                })
            })
            .collect();
        let across = ids
            .iter()
            .map(|&t| {
                self.across[t as usize].map(|j| match j {
                    NO_NEIGHBOUR => NO_NEIGHBOUR,
                    j => local[j as usize],
                })
            })
            .collect();
        // Blank again only what was written.
        for &t in ids {
            local[t as usize] = NO_NEIGHBOUR;
            for v in self.corner_ids[t as usize] {
                corner[v as usize] = NO_NEIGHBOUR;
            }
        }
        OccluderSet {
            vertices: ids.iter().map(|&t| self.vertices[t as usize]).collect(),
            normals: ids.iter().map(|&t| self.normals[t as usize]).collect(),
            spreads: ids.iter().map(|&t| self.spreads[t as usize]).collect(),
            across,
            corner_ids,
            vertex_count: vertex_count as usize,
        }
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

    /// [`crate::facing_from`] for triangle `t`, from its stored normal and
    /// spread: which side of its plane `p` lies on.
    pub fn facing(&self, t: u32, p: DVec3) -> f64 {
        let vertices = self.vertices(t);
        let reach2 = vertices
            .iter()
            .map(|&x| (x - p).length_squared())
            .fold(0.0, f64::max);
        facing_with(vertices, self.normal(t), self.spread2(t), reach2, p)
    }

    /// The ids of triangle `t`'s corners (below
    /// [`OccluderSet::vertex_count`]).
    pub(crate) fn corner_ids(&self, t: u32) -> [u32; 3] {
        self.corner_ids[t as usize]
    }

    /// The number of distinct corners.
    pub(crate) fn vertex_count(&self) -> usize {
        self.vertex_count
    }

    /// Triangle `t`'s normal (b − a) × (c − a), not normalised.
    pub fn normal(&self, t: u32) -> DVec3 {
        self.normals[t as usize]
    }

    /// Triangle `t`'s |b − a|²·|c − a|².
    pub(crate) fn spread2(&self, t: u32) -> f64 {
        self.spreads[t as usize]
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

/// The links of `linked` that the neighbour returns: t's edge k (p → q)
/// keeps neighbour j only if j names t across its own edge q → p. An edge
/// cancels against its neighbour's only if both cancel, or the shadow's
/// boundary would not close up: three triangles on one edge, or a link
/// given one way only, leave it unlinked (its edges are then given by
/// both triangles, which is always right).
fn reciprocal_links(vertices: &[[DVec3; 3]], linked: &[[u32; 3]]) -> Vec<[u32; 3]> {
    let returned = |t: usize, k: usize, j: u32| {
        let (p, q) = (vertices[t][k], vertices[t][(k + 1) % 3]);
        let (other, links) = (&vertices[j as usize], &linked[j as usize]);
        (0..3).any(|e| links[e] == t as u32 && other[e] == q && other[(e + 1) % 3] == p)
    };
    linked
        .iter()
        .enumerate()
        .map(|(t, links)| {
            std::array::from_fn(|k| match links[k] {
                j if j != NO_NEIGHBOUR && returned(t, k, j) => j,
                _ => NO_NEIGHBOUR,
            })
        })
        .collect()
}

/// A per-thread table of one small mark per triangle of a set, valid for
/// one query: entries stamped with another generation read as 0.
#[derive(Default)]
pub(crate) struct Marks {
    generation: u32,
    stamps: Vec<u32>,
    marks: Vec<u8>,
    /// The same for the set's corners: what the query found of each.
    vertex_stamps: Vec<u32>,
    vertices: Vec<SeenCorner>,
}

/// What one query found of one corner x, seen from its apex P.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct SeenCorner {
    /// d_x, the height above the light's plane.
    pub(crate) height: f64,
    /// |x − P|².
    pub(crate) reach2: f64,
    /// The shadow on the light's plane (when `between`).
    pub(crate) shadow: DVec2,
    /// Between the light's plane and the near plane.
    pub(crate) between: bool,
    /// Inside the wider hull (when `between`).
    pub(crate) wide: bool,
    /// Strictly inside the hull (when `between`).
    pub(crate) inside: bool,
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

    /// Corner `v` as this query sees it, found by `see` on first use.
    #[inline]
    pub(crate) fn corner(&mut self, v: u32, see: impl FnOnce() -> SeenCorner) -> SeenCorner {
        let v = v as usize;
        if self.vertex_stamps[v] != self.generation {
            self.vertex_stamps[v] = self.generation;
            self.vertices[v] = see();
        }
        self.vertices[v]
    }

    /// A fresh query over `len` triangles and `corners` corners.
    fn begin(&mut self, len: usize, corners: usize) {
        if self.stamps.len() < len {
            self.stamps.resize(len, 0);
            self.marks.resize(len, 0);
        }
        if self.vertex_stamps.len() < corners {
            self.vertex_stamps.resize(corners, 0);
            self.vertices.resize(corners, SeenCorner::default());
        }
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            // Wrapped: no stamp may match a new generation by chance.
            self.stamps.fill(0);
            self.vertex_stamps.fill(0);
            self.generation = 1;
        }
    }
}

thread_local! {
    static MARKS: RefCell<Marks> = RefCell::new(Marks::default());
    static RENUMBERING: RefCell<Renumbering> = RefCell::new(Renumbering::default());
}

/// Per-thread maps from a set's triangles and corners to their numbers in
/// a subset, blank ([`NO_NEIGHBOUR`]) between uses: a subset of a few
/// hundred triangles of a large scene then costs what it lists, not the
/// scene's size.
#[derive(Default)]
struct Renumbering {
    local: Vec<u32>,
    corner: Vec<u32>,
}

/// Runs `f` with this thread's blank maps, long enough for `set` (fresh
/// ones if this thread's are in use).
fn with_renumbering<R>(set: &OccluderSet, f: impl FnOnce(&mut Renumbering) -> R) -> R {
    let fit = |numbers: &mut Renumbering| {
        if numbers.local.len() < set.len() {
            numbers.local.resize(set.len(), NO_NEIGHBOUR);
        }
        if numbers.corner.len() < set.vertex_count {
            numbers.corner.resize(set.vertex_count, NO_NEIGHBOUR);
        }
    };
    RENUMBERING.with(|cell| match cell.try_borrow_mut() {
        Ok(mut numbers) => {
            fit(&mut numbers);
            f(&mut numbers)
        }
        Err(_) => {
            let mut fresh = Renumbering::default();
            fit(&mut fresh);
            f(&mut fresh)
        }
    })
}

/// Runs `f` with this thread's marks, fresh for `set`.
pub(crate) fn with_marks<R>(set: &OccluderSet, f: impl FnOnce(&mut Marks) -> R) -> R {
    MARKS.with(|marks| {
        let marks = &mut *marks.borrow_mut();
        marks.begin(set.len(), set.vertex_count());
        f(marks)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::visibility::weld_triangles;

    #[test]
    fn a_link_counts_only_where_the_neighbour_returns_it() {
        // Three triangles on the edge a b: t and m run a → b, j runs b → a;
        // t and m both name j, and j names t. Were m's link kept, m's edge
        // and j's would cancel against t's and each other's unevenly, and
        // the shadow's edges would not close up.
        let (a, b) = (DVec3::ZERO, DVec3::Y);
        let t = Occluder {
            vertices: [a, b, DVec3::new(-1.0, 0.5, 0.0)],
            neighbours: [Some(2), None, None],
        };
        let m = Occluder {
            vertices: [a, b, DVec3::new(-1.0, 0.5, 0.5)],
            neighbours: [Some(2), None, None],
        };
        let j = Occluder {
            vertices: [b, a, DVec3::new(1.0, 0.5, 0.0)],
            neighbours: [Some(0), None, None],
        };
        let set = OccluderSet::new(&[t, m, j]).unwrap();
        assert_eq!(set.across(0, 0), 2);
        assert_eq!(set.across(2, 0), 0);
        assert_eq!(set.across(1, 0), NO_NEIGHBOUR);
        // A link given one way only is dropped.
        let lone = Occluder {
            neighbours: [None; 3],
            ..j
        };
        let t = Occluder {
            neighbours: [Some(1), None, None],
            ..t
        };
        let set = OccluderSet::new(&[t, lone]).unwrap();
        assert_eq!(set.across(0, 0), NO_NEIGHBOUR);
    }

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
        // A subset keeps its own links and shared corners only.
        let set =
            OccluderSet::new(&weld_triangles(&[[a, b, c], [c, b, d], [d, b, a]]).unwrap()).unwrap();
        let sub = set.subset(&[1, 0]).unwrap();
        assert_eq!(sub.vertices(0), set.vertices(1));
        assert_eq!(sub.across(1, 1), 0);
        assert_eq!(sub.vertex_count(), 4);
        // The same thread's maps again: nothing left of the last subset.
        let alone = set.subset(&[1]).unwrap();
        assert!((0..3).all(|k| alone.across(0, k) == NO_NEIGHBOUR));
        assert_eq!(alone.vertex_count(), 3);
        assert_eq!(alone.corner_ids(0), [0, 1, 2]);
        RENUMBERING.with(|cell| {
            let numbers = cell.borrow();
            assert!(numbers.local.iter().all(|&i| i == NO_NEIGHBOUR));
            assert!(numbers.corner.iter().all(|&i| i == NO_NEIGHBOUR));
        });
    }

    #[test]
    fn marks_last_one_query() {
        let (a, b, c, d) = (DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::ONE);
        let set = OccluderSet::new(&weld_triangles(&[[a, b, c], [c, b, d]]).unwrap()).unwrap();
        // Shared corners share an id.
        assert_eq!(set.vertex_count(), 4);
        assert_eq!(set.corner_ids(0)[1], set.corner_ids(1)[1]);
        let seen = |h| {
            move || SeenCorner {
                height: h,
                ..SeenCorner::default()
            }
        };
        with_marks(&set, |m| {
            m.set(1, 7);
            assert_eq!(m.get(1), 7);
            assert_eq!(m.corner(3, seen(1.0)).height, 1.0);
            // Found once per query.
            assert_eq!(m.corner(3, seen(2.0)).height, 1.0);
        });
        with_marks(&set, |m| {
            assert_eq!(m.get(1), 0);
            assert_eq!(m.corner(3, seen(2.0)).height, 2.0);
        });
    }
}
