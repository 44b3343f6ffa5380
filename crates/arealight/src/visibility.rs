//! Exact visibility of a light from a shading point: the part of the light
//! that occluding triangles leave visible, as a region of the light's plane
//! (Tanaka & Takahashi 1997, "Fast analytic shading and shadowing for area
//! light sources", §3–4: the uncovered part of the light is integrated with
//! the same D and S; Nishita & Nakamae 1985 for the contour form).
//!
//! Per shading point P (normal N) and light region L:
//! 1. **Horizon.** Central projection from P keeps every point on its side of
//!    any plane through P, so the part of L above P's tangent plane is a
//!    straight cut of L in its own plane.
//! 2. **Shadow pyramid.** Apex P, base the convex hull of the cut L: the
//!    planes through P and each hull edge, the light's plane, and a near
//!    plane just short of P's parallel plane ([`NEAR_APEX`]).
//! 3. **Clip and project.** Each occluder is projected centrally from P onto
//!    L's plane. One wholly between the light's plane and the near plane
//!    whose shadow lies inside a wider hull (see [`Pyramid`]) is kept as it
//!    is; one reaching past either is first clipped in 3D to the wider
//!    pyramid, so nothing runs off to infinity. Triangles whose plane
//!    contains P project to a segment and are dropped. Every projected piece
//!    is turned counter-clockwise about L's normal, so the winding number
//!    counts layers and the shadow is `{w ≥ 1}`.
//! 4. **Boolean.** visible = cut L − ∪ shadows, by `i_overlay`'s exact
//!    integer boolean on a fixed grid per light (2^27 cells across half the
//!    hull: ~4e-9 of its size), given the shadow's boundary edges mapped
//!    into L's box first (`clamp_edges`: the winding number inside the box
//!    is unchanged, and what lies beside it collapses onto a few segments
//!    along its sides). On the grid the edges are snap-rounded first
//!    (`snap_round`: each split at every end and crossing whose cell it
//!    passes through), which keeps the boolean to one round where many
//!    edges fall on one line or cross at small angles. Vertices of the
//!    result are then put back in f64: input vertices exactly, new
//!    crossings by intersecting the two f64 source edges, so the region is
//!    accurate to rounding, not to the grid, except where edges cross at
//!    angles so small that the grid cannot tell where along them they
//!    cross, or bound shadows a few cells wide: there a vertex stays within
//!    a few cells of its edges (measured on randomised bundles of slivers
//!    within 1e-9 to 1e-4 rad of parallel: visible area too large by up to
//!    7e-7 of the light's, before crossings at under 6° were taken wherever
//!    they lie on both edges; see `CROSSING_REACH_CELLS`).
//!    Whether a light needs the boolean at all is read off the same edges:
//!    when none meets its hull, the hull is wholly inside the shadow or
//!    wholly outside, and the winding number at one point tells which.
//!
//! Edges, not triangles: for an indexed mesh (each [`Occluder`] knows its
//! neighbours), an edge shared by two unclipped candidates that traverse it
//! in opposite directions after orientation cancels in the winding number
//! and is not given to the boolean. What remains are silhouette (fold)
//! edges, boundary edges, edges next to culled triangles and clipped
//! triangles' whole outlines.
//!
//! For many points (a renderer), the occluders are prepared once as an
//! [`OccluderSet`] and each point passes the indices of its candidates
//! ([`CoplanarPyramid::visible_among`]); triangles that a batch of nearby
//! points all see as interior ([`crate::interior_occluders`]) skip steps 3
//! and 4 altogether.
//!
//! Lights are not occluders here: callers pass only the triangles that may
//! block light (a renderer leaves out the lights and the receiver's own
//! triangle).

use std::sync::OnceLock;

use glam::{DVec2, DVec3};
use i_overlay::core::edge_data::{EdgeDataMerge, OverlayEdgeData};
use i_overlay::core::edge_overlay::{EdgeOverlay, InputEdge};
use i_overlay::core::fill_rule::FillRule;
use i_overlay::core::overlay::ShapeType;
use i_overlay::core::overlay_rule::OverlayRule;
use i_overlay::i_float::int::point::IntPoint;
use i_overlay::segm::boolean::ShapeCountBoolean;
use rustc_hash::FxHashMap;
use smallvec::SmallVec;

use crate::error::{Error, Result};
use crate::frame::ShadingPoint;
use crate::geometry::newell_normal;
use crate::kernel::{diffuse, Kernel};
use crate::noding::{snap_round, GridEdge, SNAP_REACH_CELLS};
use crate::occluder_set::{with_marks, Marks, OccluderSet, SeenCorner, NO_NEIGHBOUR};
use crate::region::Region;
use crate::shading::Shading;

/// Points closer to P's plane parallel to the light than this fraction of
/// P's distance to the light are cut off the shadow pyramid. Projecting a
/// point at relative distance δ from that plane magnifies the rounding of
/// `x − P` by 1/δ; at 1e-9 the projected position stays accurate to ~1e-7
/// of the light's size. Only an occluder within 1e-9·d of P itself loses
/// the sliver inside that slab.
pub const NEAR_APEX: f64 = 1e-9;

/// A triangle with no corner farther than this fraction of P's height in
/// front of the light's plane lies in that plane (or beyond it): a surface
/// the light is set into (a ceiling around a ceiling light) must not
/// cover it, so such triangles are dropped.
pub const ON_LIGHT_PLANE: f64 = 1e-9;

/// A triangle whose plane passes within this fraction of its distance to P
/// (its largest vertex distance) contains P numerically: seen from P it is a
/// segment with no area, and it is dropped.
pub const PLANE_THROUGH_APEX: f64 = 1e-12;

/// Grid cells per half extent of the cut light's hull: coordinates stay
/// within ±2^27·(1 + margin), well inside i32's boolean range of ±2^30.
const GRID_HALF_CELLS: f64 = 134_217_728.0; // 2^27

/// The farthest, in grid cells, that an output vertex may lie from the
/// crossing of its two f64 source edges for the crossing to be taken
/// whether or not it lies on both segments (`recover`). Edges crossing at
/// θ ≥ 6° stay within their own bound below it; more nearly parallel ones
/// take their crossing, out to their own bound (some 6/sin θ cells), only
/// where it lies on both segments. Before that second test they gave up the
/// crossing for a point on one line, off the other by up to a few cells:
/// measured against the slab integration of `tests/visibility.rs` on 40
/// random bundles of slivers within 1e-9 to 1e-4 rad of parallel and the
/// slivers bench's two cases, visible areas off by up to 1.2e-8 (light of
/// area 4), and 6.2e-15 with it.
const CROSSING_REACH_CELLS: f64 = 64.0;

/// Projections are clamped to the hull's box enlarged by this fraction of
/// its half extent (they lie inside the hull up to rounding).
const BOX_MARGIN: f64 = 1e-6;

/// Occluders are clipped to the shadow pyramid widened by this factor
/// about its axis (see [`Pyramid`]): wide enough that a mesh finer than
/// the pyramid's cross-section is rarely clipped, narrow enough to keep
/// the boolean's grid fine (2^27 cells over 3× the hull: ~1e-8 of it).
const CLIP_WIDENING: f64 = 3.0;

/// A piece covers the light when every hull vertex is inside it or within
/// this fraction of the hull's size outside it. Pieces clipped to the shadow
/// pyramid project onto the hull's own outline up to rounding (~1e-16), so
/// an exact test would miss them; a sliver this thin changes D and S by
/// less than ~1e-12.
pub const COVER_TOLERANCE: f64 = 1e-12;

/// An occluding triangle, with the triangles across its edges when it is
/// part of an indexed mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Occluder {
    /// The corners, in either orientation.
    pub vertices: [DVec3; 3],
    /// `neighbours[k]`: index, in the same slice, of the triangle sharing
    /// edge `vertices[k] → vertices[(k + 1) % 3]` (the same two corner
    /// values, bit for bit), or `None` at a boundary, a non-manifold edge or
    /// when adjacency is unknown. A link counts only where both triangles
    /// name each other across that edge, run opposite ways. Adjacency only
    /// saves work: the visible region does not depend on it.
    pub neighbours: [Option<u32>; 3],
}

impl Occluder {
    /// A triangle without known neighbours.
    pub fn triangle(vertices: [DVec3; 3]) -> Self {
        Self {
            vertices,
            neighbours: [None; 3],
        }
    }
}

/// Builds occluders with adjacency from a triangle soup: corners with equal
/// coordinates (bit for bit, −0 = +0) are one vertex; an edge used by exactly
/// two triangles links them. Non-finite corners are an
/// [`Error::NonFinite`] naming the triangle's corner (index `3·t + k`).
pub fn weld_triangles(triangles: &[[DVec3; 3]]) -> Result<Vec<Occluder>> {
    let mut ids: FxHashMap<[u64; 3], u32> = FxHashMap::default();
    let mut corner_ids = Vec::with_capacity(triangles.len());
    for (t, triangle) in triangles.iter().enumerate() {
        let mut tri_ids = [0u32; 3];
        for (k, &v) in triangle.iter().enumerate() {
            if !v.is_finite() {
                return Err(Error::NonFinite {
                    what: "occluder corner",
                    index: 3 * t + k,
                    value: v.to_array(),
                });
            }
            let next = ids.len() as u32;
            tri_ids[k] = *ids.entry(corner_key(v)).or_insert(next);
        }
        corner_ids.push(tri_ids);
    }
    let neighbours = link_shared_edges(&corner_ids);
    Ok(triangles
        .iter()
        .zip(neighbours)
        .map(|(&vertices, neighbours)| Occluder {
            vertices,
            neighbours,
        })
        .collect())
}

/// The key under which corners weld: their bits, with −0 taken as +0.
pub(crate) fn corner_key(v: DVec3) -> [u64; 3] {
    (v + DVec3::ZERO).to_array().map(f64::to_bits)
}

/// For triangles given by the ids of their (welded) corners, the neighbour
/// across each edge `k` (corners `k` and `k + 1`): the other triangle when
/// exactly two triangles use that edge, in either direction; `None` when
/// one or more than two do, and across an edge whose ends share an id.
pub fn link_shared_edges(corner_ids: &[[u32; 3]]) -> Vec<[Option<u32>; 3]> {
    // Every use of an edge, keyed by its two ids (the lower first) and
    // sorted so that the uses of one edge lie together.
    let mut uses: Vec<(u64, u32, u8)> = Vec::with_capacity(3 * corner_ids.len());
    for (t, ids) in corner_ids.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (ids[k], ids[(k + 1) % 3]);
            if a != b {
                let key = (u64::from(a.min(b)) << 32) | u64::from(a.max(b));
                uses.push((key, t as u32, k as u8));
            }
        }
    }
    uses.sort_unstable_by_key(|&(key, _, _)| key);
    let mut neighbours = vec![[None; 3]; corner_ids.len()];
    for edge in uses.chunk_by(|x, y| x.0 == y.0) {
        if let [(_, t0, k0), (_, t1, k1)] = *edge {
            if t0 != t1 {
                neighbours[t0 as usize][k0 as usize] = Some(t1);
                neighbours[t1 as usize][k1 as usize] = Some(t0);
            }
        }
    }
    neighbours
}

/// How much of a light a point sees.
#[derive(Debug, Clone, PartialEq)]
pub enum Visibility {
    /// No occluder meets the shadow pyramid (or the light is not above P's
    /// horizon, where the kernel gives zero anyway): shade the whole light.
    Unoccluded,
    /// The occluders cover all of the light above P's horizon: D = S = 0.
    Covered,
    /// Part of the light is hidden: what is left, from the exact boolean
    /// (outer contours counter-clockwise seen from the light's front,
    /// holes clockwise, on the light's plane).
    Partial(Box<Region>),
}

impl Visibility {
    /// The region to integrate: the whole `light` when unoccluded, the
    /// visible part when partly hidden, `None` when covered.
    pub fn region<'a>(&'a self, light: &'a Region) -> Option<&'a Region> {
        match self {
            Visibility::Unoccluded => Some(light),
            Visibility::Covered => None,
            Visibility::Partial(region) => Some(region),
        }
    }

    /// Whether the exact boolean ran (the light is partly hidden).
    pub fn is_partial(&self) -> bool {
        matches!(self, Visibility::Partial(_))
    }
}

/// A visibility query's result and the work it did.
#[derive(Debug, Clone, PartialEq)]
pub struct VisibilityReport {
    /// What the point sees of the light.
    pub visibility: Visibility,
    /// Counts, for reports.
    pub stats: VisibilityStats,
}

impl Kernel {
    /// D and S at `point` from the part of `light` that `occluders` leave
    /// visible (triangles in either orientation; shared corners are welded
    /// by exact equality so that shared edges need no boolean). Errors:
    /// non-finite corners ([`Error::NonFinite`], index `3·t + k`).
    pub fn shade_occluded(
        &self,
        light: &(impl AsRef<Region> + ?Sized),
        point: &ShadingPoint,
        occluders: &[[DVec3; 3]],
    ) -> Result<Shading> {
        let occluders = weld_triangles(occluders)?;
        let visibility = visible_region(light, point, &occluders)?;
        Ok(self.shade_visibility(light, point, &visibility))
    }

    /// D and S over what `visibility` says `point` sees of `light`.
    pub fn shade_visibility(
        &self,
        light: &(impl AsRef<Region> + ?Sized),
        point: &ShadingPoint,
        visibility: &Visibility,
    ) -> Shading {
        match visibility.region(light.as_ref()) {
            Some(region) => self.shade(region, point),
            None => Shading::default(),
        }
    }
}

/// Lambert's D over what `visibility` says `point` sees of `light`, for
/// materials without a specular term.
pub fn diffuse_visibility(
    light: &(impl AsRef<Region> + ?Sized),
    point: &ShadingPoint,
    visibility: &Visibility,
) -> f64 {
    visibility
        .region(light.as_ref())
        .map_or(0.0, |region| diffuse(region, point))
}

/// Counts of the work one visibility query did, for reports.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct VisibilityStats {
    /// Occluders that met the shadow pyramid.
    pub candidates: u32,
    /// Edges given to the boolean (0 when no boolean was needed).
    pub boolean_edges: u32,
}

/// Whether the triangle's plane passes through `p` (within
/// [`PLANE_THROUGH_APEX`] of its farthest corner's distance): seen from
/// `p` it is a segment and hides nothing. True for non-finite input.
pub fn seen_edge_on(triangle: &[DVec3; 3], p: DVec3) -> bool {
    let seen = SeenTriangle::new(triangle, p);
    edge_on_within(seen.normal, seen.facing(triangle, p), seen.reach2)
}

/// Which side of the triangle's plane `p` lies on: n·(p − a) for the
/// normal n = (b − a) × (c − a), positive when `p` sees the corners run
/// counter-clockwise. Its sign is right whenever the f64 corners decide it
/// (see [`FACING_ROUNDING`]); 0 when `p` lies in the plane to working
/// precision.
pub fn facing_from(triangle: &[DVec3; 3], p: DVec3) -> f64 {
    SeenTriangle::new(triangle, p).facing(triangle, p)
}

/// Relative rounding of n·(P − a) computed from f64 corners, per unit of
/// the lengths it multiplies: the cross product n = (b − a) × (c − a) is
/// exact only to ~3ε·|b − a|·|c − a|, which for a sliver, or a triangle
/// whose plane passes near P with two corners close together, is far more
/// than ε·|n|; the triple product of the corners relative to P is exact to
/// ~7ε·|a − P|·|b − P|·|c − P|. 16ε (ε = 2^-53) bounds both.
pub const FACING_ROUNDING: f64 = 16.0 * f64::EPSILON / 2.0;

/// A triangle's normal and its largest squared corner distance from P.
struct SeenTriangle {
    normal: DVec3,
    /// |b − a|²·|c − a|².
    spread2: f64,
    reach2: f64,
}

impl SeenTriangle {
    fn new(triangle: &[DVec3; 3], p: DVec3) -> Self {
        let [a, b, c] = *triangle;
        Self {
            normal: (b - a).cross(c - a),
            spread2: (b - a).length_squared() * (c - a).length_squared(),
            reach2: (a - p)
                .length_squared()
                .max((b - p).length_squared())
                .max((c - p).length_squared()),
        }
    }

    fn facing(&self, triangle: &[DVec3; 3], p: DVec3) -> f64 {
        facing_with(triangle, self.normal, self.spread2, self.reach2, p)
    }
}

/// [`facing_from`] given the triangle's normal n = (b − a) × (c − a),
/// `spread2` = |b − a|²·|c − a|² and `reach2`, the largest squared
/// distance from P to a corner.
#[inline]
pub(crate) fn facing_with(
    triangle: &[DVec3; 3],
    normal: DVec3,
    spread2: f64,
    reach2: f64,
    p: DVec3,
) -> f64 {
    let a = triangle[0];
    let k2 = FACING_ROUNDING * FACING_ROUNDING;
    // The common case: n·(P − a) beyond the normal's rounding.
    let quick = normal.dot(p - a);
    let bound = k2 * spread2 * reach2;
    if bound.is_normal() && quick * quick > bound {
        return quick;
    }
    facing_near(triangle, p)
}

/// [`facing_with`]'s fallback: the triple product (P − a)·((b − P) ×
/// (c − P)), equal to n·(P − a) and exact when P is near the corners; 0
/// within its rounding (P in the plane to working precision). At extreme
/// scales, where the squared bound leaves the normal range, the product
/// as computed.
#[cold]
fn facing_near(triangle: &[DVec3; 3], p: DVec3) -> f64 {
    let [a, b, c] = *triangle;
    let (u, v, w) = (a - p, b - p, c - p);
    let triple = -u.dot(v.cross(w));
    let bound = FACING_ROUNDING
        * FACING_ROUNDING
        * u.length_squared()
        * v.length_squared()
        * w.length_squared();
    match bound.is_normal() && triple * triple <= bound {
        true => 0.0,
        false => triple,
    }
}

/// [`edge_on`] given `reach2`, the largest squared distance from P to a
/// corner.
fn edge_on_within(normal: DVec3, facing: f64, reach2: f64) -> bool {
    let bound = PLANE_THROUGH_APEX * PLANE_THROUGH_APEX * reach2 * normal.length_squared();
    if !bound.is_normal() {
        // Squares out of range (extreme scales): compare lengths instead.
        let reach = reach2.sqrt();
        return facing.abs() <= PLANE_THROUGH_APEX * reach * normal.length() || facing.is_nan();
    }
    facing * facing <= bound || facing.is_nan()
}

/// A half-space `normal·x + offset ≥ 0` (unit normal).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfSpace {
    /// Unit normal, pointing inside.
    pub normal: DVec3,
    /// Offset: minus the normal's dot product with any point of the plane.
    pub offset: f64,
}

impl HalfSpace {
    /// Signed distance of `x` from the plane, positive inside.
    pub fn distance(&self, x: DVec3) -> f64 {
        self.normal.dot(x) + self.offset
    }

    /// Cuts the convex `polygon` to its part inside (Sutherland–Hodgman;
    /// on the plane counts as inside), built in `scratch` and swapped in; a
    /// polygon wholly inside is left as it is, one wholly outside becomes
    /// empty.
    pub(crate) fn clip(&self, polygon: &mut Polygon3, scratch: &mut Polygon3) {
        if polygon.iter().all(|&x| self.distance(x) >= 0.0) {
            return;
        }
        scratch.clear();
        let n = polygon.len();
        for i in 0..n {
            let (a, b) = (polygon[i], polygon[(i + 1) % n]);
            let (da, db) = (self.distance(a), self.distance(b));
            if da >= 0.0 {
                scratch.push(a);
            }
            if (da >= 0.0) != (db >= 0.0) {
                scratch.push(crossing(a, da, b, db));
            }
        }
        std::mem::swap(polygon, scratch);
    }
}

/// Where the segment a b crosses a plane, given the corners' signed
/// distances da and db (of opposite signs). It is taken from the corner
/// that comes first in (x, y, z) order, so that two triangles that share
/// the edge, running it opposite ways, get the same point to the last bit:
/// their clipped shadows then share that corner exactly, and the two runs
/// of the shared piece cancel exactly in the boolean instead of leaving a
/// sliver between points an ulp apart.
fn crossing(a: DVec3, da: f64, b: DVec3, db: f64) -> DVec3 {
    let a_first =
        a.x.total_cmp(&b.x)
            .then(a.y.total_cmp(&b.y))
            .then(a.z.total_cmp(&b.z));
    match a_first.is_le() {
        true => a + (b - a) * (da / (da - db)),
        false => b + (a - b) * (db / (db - da)),
    }
}

/// A convex polygon in 3D being clipped: a triangle and the few corners
/// each plane can add, on the stack.
pub(crate) type Polygon3 = SmallVec<[DVec3; 8]>;

/// `triangle` cut to its part inside every one of `half_spaces`, in
/// `polygon` (`scratch` for the steps); `false`, with fewer than 3 corners
/// left, when nothing with area is left.
pub(crate) fn clip_to_all(
    half_spaces: &[HalfSpace],
    triangle: &[DVec3; 3],
    polygon: &mut Polygon3,
    scratch: &mut Polygon3,
) -> bool {
    polygon.clear();
    polygon.extend_from_slice(triangle);
    for h in half_spaces {
        h.clip(polygon, scratch);
        if polygon.len() < 3 {
            return false;
        }
    }
    true
}

/// The shadow pyramid of `point` and `light` (apex P, base the convex hull
/// of the light's part above P's horizon) as the half-spaces whose
/// intersection it is: what a candidate occluder must meet. Empty when P
/// sees none of the light. For acceleration structures: the exact test is
/// the clip inside [`visible_region`].
pub fn shadow_pyramid(
    light: &(impl AsRef<Region> + ?Sized),
    point: &ShadingPoint,
) -> Vec<HalfSpace> {
    pyramid_planes(&[light.as_ref()], point)
}

/// [`shadow_pyramid`] for a coplanar group of lights (as grouped by
/// [`coplanar_groups`]): apex P, base the convex hull of every light's part
/// above P's horizon, the volume [`visible_regions_coplanar`] clips to.
/// Empty when P sees none of them (or `lights` is empty).
pub fn shadow_pyramid_coplanar(lights: &[&Region], point: &ShadingPoint) -> Vec<HalfSpace> {
    pyramid_planes(lights, point)
}

fn pyramid_planes(lights: &[&Region], point: &ShadingPoint) -> Vec<HalfSpace> {
    match Prepared::new(lights, point) {
        Some(prepared) => prepared.half_spaces(),
        None => Vec::new(),
    }
}

/// The shadow pyramid of one point for a coplanar group of lights (as
/// grouped by [`coplanar_groups`]), built once for both the candidate
/// query ([`CoplanarPyramid::planes`], as [`shadow_pyramid_coplanar`]) and
/// the visibility step ([`CoplanarPyramid::visible`], as
/// [`visible_regions_coplanar`]).
pub struct CoplanarPyramid<'a> {
    lights: &'a [&'a Region],
    /// `None` when the point sees none of the lights.
    prepared: Option<Prepared>,
}

impl<'a> CoplanarPyramid<'a> {
    /// The pyramid of `point` for `lights`. Errors: [`Error::InvalidParameter`]
    /// naming a light that is not coplanar with the first.
    pub fn new(lights: &'a [&'a Region], point: &ShadingPoint) -> Result<Self> {
        check_coplanar(lights)?;
        Ok(Self {
            lights,
            prepared: Prepared::new(lights, point),
        })
    }

    /// The half-spaces whose intersection is the pyramid, what a candidate
    /// occluder must meet ([`shadow_pyramid_coplanar`]'s); empty when the
    /// point sees none of the lights.
    pub fn planes(&self) -> &[HalfSpace] {
        self.prepared.as_ref().map_or(&[], |p| &p.pyramid.planes)
    }

    /// What the point sees of each light past `occluders`
    /// ([`visible_regions_coplanar`], without building the pyramid
    /// again). Errors: as [`visible_region`].
    pub fn visible(&self, occluders: &[Occluder]) -> Result<CoplanarReport> {
        let set = OccluderSet::unshared(occluders)?;
        let all: Vec<u32> = (0..occluders.len() as u32).collect();
        self.visible_among(&set, &all, &[])
    }

    /// [`CoplanarPyramid::visible`] past the triangles `candidates` of a
    /// prepared `set` (what a renderer's candidate query found for this
    /// point), the set checked once rather than per point.
    ///
    /// `interior` lists triangles of the set that the caller knows are
    /// *interior* at this point, as [`crate::interior_occluders`] finds for a
    /// batch of points: each meets the pyramid with no clip, and shares
    /// each of its edges, run the other way, with a neighbour that is also
    /// an unclipped candidate (or interior) facing P the same way. Such a
    /// triangle adds nothing to the shadow's boundary, so it is not clipped
    /// or projected; it is listed only so that its neighbours among
    /// `candidates` can cancel their edges against it, and interior
    /// triangles with no neighbour among `candidates` need not be listed
    /// at all. The result equals that for `candidates` and the whole
    /// interior patch together as candidates.
    ///
    /// A triangle listed twice, or in both lists, counts once.
    ///
    /// Errors: [`Error::InvalidParameter`] for an index outside the set;
    /// [`Error::OpenShadowBoundary`] when the shadows' edges do not close
    /// up where a boolean is needed, which only an `interior` list that
    /// breaks the rule above can cause (an edge of a listed triangle that
    /// no candidate cancels): the boolean, which on open edges need not
    /// end, is then not run. That check is all the list gets: a list that
    /// breaks the rule can also give a wrong region with no error (for
    /// example one with no candidates at all, or whose open edges no light
    /// needs a boolean for, where the winding number decides).
    pub fn visible_among(
        &self,
        set: &OccluderSet,
        candidates: &[u32],
        interior: &[u32],
    ) -> Result<CoplanarReport> {
        set.check_indices(candidates, "candidate occluder")?;
        set.check_indices(interior, "interior occluder")?;
        match &self.prepared {
            Some(prepared) => prepared.visible(self.lights, set, candidates, interior),
            None => Ok(unoccluded(self.lights.len(), VisibilityStats::default())),
        }
    }
}

/// A convex volume containing the shadow pyramid of every point of
/// `points` for every light of the coplanar group `lights` (as grouped by
/// [`coplanar_groups`]): for a tile of shading points to query candidate
/// occluders once. It is bounded by the lights' plane, the plane parallel to
/// it through the highest point, and for each edge of the lights' convex
/// hull the plane through that edge that leaves every point on the hull's
/// side (the hull of the points and the lights lies in every such
/// half-space). Points on or behind the plane see nothing and are left out;
/// `None` when no point is in front (or there is no light).
pub fn shared_shadow_volume(lights: &[&Region], points: &[DVec3]) -> Option<Vec<HalfSpace>> {
    let first = lights.first()?;
    let n = first.normal();
    let o = *first.contours().next()?.first()?;
    let height = |x: DVec3| (x - o).dot(n);
    let front: SmallVec<[DVec3; 64]> = points
        .iter()
        .copied()
        .filter(|&p| height(p) > 0.0)
        .collect();
    let top = front
        .iter()
        .map(|&p| height(p))
        .fold(f64::NEG_INFINITY, f64::max);
    if front.is_empty() || !top.is_finite() {
        return None;
    }
    let (u, v) = orthonormal_basis(n);
    let flat: Vec<DVec2> = lights
        .iter()
        .flat_map(|l| l.contours().flatten())
        .map(|&x| DVec2::new((x - o).dot(u), (x - o).dot(v)))
        .collect();
    let hull = convex_hull(flat);
    let lift = |q: DVec2| o + q.x * u + q.y * v;
    let mut planes = vec![
        HalfSpace {
            normal: n,
            offset: -n.dot(o),
        },
        HalfSpace {
            normal: -n,
            offset: n.dot(o) + top,
        },
    ];
    for i in 0..hull.len() {
        let (a, b) = (lift(hull[i]), lift(hull[(i + 1) % hull.len()]));
        let e = (b - a).normalize();
        // In the plane ⟂ e: x outward from the hull, y > 0 the height; the
        // point of smallest angle atan2(y, x) ∈ (0, π), the largest
        // cot = x / y, bounds the others.
        let outward = e.cross(n);
        let cot = |p: DVec3| (p - a).dot(outward) / height(p);
        // Each point's cot once (the last of equal ones, as `max_by`).
        let (_, apex) = front
            .iter()
            .map(|&p| (cot(p), p))
            .max_by(|a, b| a.0.total_cmp(&b.0))?;
        // The plane through the edge and the apex (x, y), its normal
        // x·n − y·outward turned to the hull's side. Written out rather
        // than as e × (apex − a) and a sign test: for an apex next to the
        // lights' plane (y ~ 1e-16) that test reads rounding, and a wrong
        // turn left a sliver of a volume that missed the tile's occluders.
        let (x, y) = ((apex - a).dot(outward), height(apex));
        let m = (x * n - y * outward).normalize_or_zero();
        if m == DVec3::ZERO {
            continue;
        }
        planes.push(HalfSpace {
            normal: m,
            offset: -m.dot(a),
        });
    }
    Some(planes)
}

/// The part of `light` (a [`crate::PolygonLight`] or any [`Region`]) that
/// `point` sees past `occluders` (see the module notes for the steps).
/// Errors: a non-finite occluder corner ([`Error::NonFinite`], index
/// `3·t + k`) or a neighbour index out of range
/// ([`Error::InvalidParameter`]).
pub fn visible_region(
    light: &(impl AsRef<Region> + ?Sized),
    point: &ShadingPoint,
    occluders: &[Occluder],
) -> Result<Visibility> {
    Ok(visible_region_with_stats(light, point, occluders)?.visibility)
}

/// [`visible_region`] with counts of the work done.
pub fn visible_region_with_stats(
    light: &(impl AsRef<Region> + ?Sized),
    point: &ShadingPoint,
    occluders: &[Occluder],
) -> Result<VisibilityReport> {
    let light = light.as_ref();
    let set = OccluderSet::unshared(occluders)?;
    let mut group = visible_in_plane(&[light], point, &set)?;
    Ok(VisibilityReport {
        visibility: group.visibilities.pop().unwrap_or(Visibility::Unoccluded),
        stats: group.stats,
    })
}

/// Lights whose planes agree to this fraction of their group's size (unit
/// normals to this absolute difference, every vertex to this fraction of
/// the group's extent from the first light's plane) are coplanar: one
/// union of projected occluders serves them all. Tight, so that the
/// visible regions, lifted onto the first light's plane, lie on each
/// light's own plane to rounding.
pub const COPLANAR_TOLERANCE: f64 = 1e-12;

/// What a point sees of each light of a coplanar group, and the work done
/// once for the whole group.
#[derive(Debug, Clone, PartialEq)]
pub struct CoplanarReport {
    /// One per light, in the order given.
    pub visibilities: Vec<Visibility>,
    /// Candidates met by the group's shared pyramid; the shadow edges the
    /// group's booleans took (counted once, however many lights needed
    /// one).
    pub stats: VisibilityStats,
}

/// Groups lights that lie in one plane and face the same way (within
/// [`COPLANAR_TOLERANCE`]): indices into `lights`, each group in
/// increasing order, groups ordered by their first light. For
/// [`visible_regions_coplanar`], which computes the shadows cast on a
/// group's plane once for all its lights.
pub fn coplanar_groups(lights: &[&Region]) -> Vec<Vec<usize>> {
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for (i, light) in lights.iter().enumerate() {
        let home = groups.iter_mut().find(|g| coplanar(lights[g[0]], light));
        match home {
            Some(group) => group.push(i),
            None => groups.push(vec![i]),
        }
    }
    groups
}

/// Whether `b` lies in `a`'s plane and faces the same way (see
/// [`COPLANAR_TOLERANCE`]).
fn coplanar(a: &Region, b: &Region) -> bool {
    let n = a.normal();
    let Some(&o) = a.contours().next().and_then(|c| c.first()) else {
        return false;
    };
    if (b.normal() - n).length() > COPLANAR_TOLERANCE {
        return false;
    }
    let vertices = || a.contours().chain(b.contours()).flatten();
    let extent = vertices().map(|&x| (x - o).length()).fold(0.0, f64::max);
    b.contours()
        .flatten()
        .all(|&x| (x - o).dot(n).abs() <= COPLANAR_TOLERANCE * extent)
}

/// [`visible_region`] for several coplanar lights at once (as grouped by
/// [`coplanar_groups`]): the candidates are clipped and projected onto the
/// common plane once, and only the lights that a shadow reaches run a
/// boolean, each against the same shadow edges. Regions are put on the
/// first light's plane. Errors: as [`visible_region`], and
/// [`Error::InvalidParameter`] naming a light that is not coplanar with
/// the first.
pub fn visible_regions_coplanar(
    lights: &[&Region],
    point: &ShadingPoint,
    occluders: &[Occluder],
) -> Result<CoplanarReport> {
    let set = OccluderSet::unshared(occluders)?;
    check_coplanar(lights)?;
    visible_in_plane(lights, point, &set)
}

/// An [`Error::InvalidParameter`] naming the first light that is not
/// coplanar with light 0.
pub(crate) fn check_coplanar(lights: &[&Region]) -> Result<()> {
    match lights.iter().position(|l| !coplanar(lights[0], l)) {
        Some(i) => Err(Error::InvalidParameter {
            what: "coplanar lights",
            reason: format!(
                "light {i} is not in light 0's plane facing the same way (tolerance {COPLANAR_TOLERANCE:e})"
            ),
        }),
        None => Ok(()),
    }
}

/// Every light unoccluded.
fn unoccluded(lights: usize, stats: VisibilityStats) -> CoplanarReport {
    CoplanarReport {
        visibilities: vec![Visibility::Unoccluded; lights],
        stats,
    }
}

/// Steps 1 and 2 for a coplanar group at one point: the frame, each
/// light's horizon cut and the pyramid over all of them.
struct Prepared {
    frame: PlaneFrame,
    /// Each light's cut contours.
    cuts: Vec<Vec<Vec<DVec2>>>,
    pyramid: Pyramid,
}

impl Prepared {
    /// `None` when the point sees none of the lights.
    fn new(lights: &[&Region], point: &ShadingPoint) -> Option<Self> {
        let frame = lights.first().and_then(|l| PlaneFrame::new(l, point))?;
        let cuts: Vec<Vec<Vec<DVec2>>> =
            lights.iter().map(|l| frame.horizon_cut(l, point)).collect();
        let pyramid = Pyramid::new(&frame, cuts.iter().flatten())?;
        Some(Self {
            frame,
            cuts,
            pyramid,
        })
    }

    fn half_spaces(&self) -> Vec<HalfSpace> {
        self.pyramid.planes.to_vec()
    }
}

/// The shared steps for a coplanar group (validated by the callers).
fn visible_in_plane(
    lights: &[&Region],
    point: &ShadingPoint,
    set: &OccluderSet,
) -> Result<CoplanarReport> {
    let all: Vec<u32> = (0..set.len() as u32).collect();
    // Step 1 per light; the pyramid over all of them (step 2).
    match Prepared::new(lights, point) {
        Some(prepared) => prepared.visible(lights, set, &all, &[]),
        None => Ok(unoccluded(lights.len(), VisibilityStats::default())),
    }
}

impl Prepared {
    /// Steps 3 and 4 for the group's `lights` past the `candidates` of
    /// `set` (indices checked), with `interior` ones
    /// ([`CoplanarPyramid::visible_among`]).
    fn visible(
        &self,
        lights: &[&Region],
        set: &OccluderSet,
        candidates: &[u32],
        interior: &[u32],
    ) -> Result<CoplanarReport> {
        let Prepared {
            frame,
            cuts,
            pyramid,
        } = self;
        // Step 3, once; the shadows' boundary edges.
        let (shadows, edges) = with_marks(set, |marks| {
            for &t in interior {
                marks.set(t, INTERIOR);
            }
            let shadows = pyramid.shadows(frame, set, candidates, interior.len(), marks);
            let edges = match shadows.covers {
                true => Vec::new(),
                false => shadow_edges(&shadows, set, marks),
            };
            (shadows, edges)
        });
        let mut stats = VisibilityStats {
            candidates: shadows.candidates,
            boolean_edges: 0,
        };
        if !shadows.covers && shadows.whole.is_empty() && shadows.clipped.is_empty() {
            return Ok(unoccluded(lights.len(), stats));
        }
        // Each light's cut hull (one light's is the pyramid's), and which
        // lights a shadow reaches: `None` for those that need a boolean.
        let own_hulls: Vec<Vec<DVec2>> = match lights.len() {
            1 => Vec::new(),
            _ => cuts
                .iter()
                .map(|cut| convex_hull(cut.iter().flatten().copied().collect()))
                .collect(),
        };
        let hulls: SmallVec<[&[DVec2]; 8]> = match lights.len() {
            1 => smallvec::smallvec![&pyramid.hull[..]],
            _ => own_hulls.iter().map(Vec::as_slice).collect(),
        };
        let decided: Vec<Option<Visibility>> = hulls
            .iter()
            .map(|hull| reach(&shadows, &edges, hull, lights.len() > 1))
            .collect();
        let needing = decided.iter().filter(|d| d.is_none()).count();
        if needing == 0 {
            return Ok(CoplanarReport {
                visibilities: decided.into_iter().flatten().collect(),
                stats,
            });
        }
        // What the boolean needs: edges that close up on its grid.
        if let Some(at) = open_end(&Grid::new(pyramid), &edges) {
            return Err(Error::OpenShadowBoundary {
                at: frame.lift(at).to_array(),
            });
        }
        // Step 4, per light that needs it: cut L − ∪ shadows, with the
        // shadows' edges first mapped into L's box (the winding number
        // inside the box is unchanged, and what lies outside collapses onto
        // its sides).
        stats.boolean_edges = edges.len() as u32;
        // For several lights, into the group's box first: each light then
        // maps only what lies near the group. (Taking the shadows' union in
        // that box once, for each light to subtract, saves about 1 % but
        // puts the union's vertices on the grid where it merges collinear
        // edges, off the f64 edges by up to a grid cell.)
        let edges = match lights.len() {
            1 => edges,
            _ => {
                let (lo, hi) = bounding_box(&pyramid.hull);
                clamp_edges(&edges, lo, hi)
            }
        };
        let visibilities = decided
            .into_iter()
            .zip(cuts.iter().zip(&hulls))
            .map(|(decided, (cut, hull))| match decided {
                Some(visibility) => visibility,
                None => {
                    // The cut light's box is its hull's.
                    let (lo, hi) = bounding_box(hull);
                    let inside = clamp_edges(&edges, lo, hi);
                    boolean_visibility(frame, subtract(pyramid, cut, &inside))
                }
            })
            .collect();
        Ok(CoplanarReport {
            visibilities,
            stats,
        })
    }
}

/// Whether the shadows leave the light of (cut) hull `hull` unoccluded or
/// covered without a boolean; `None` when one is needed. `check_cover`:
/// whether to look for a piece that covers this hull (the pieces were
/// only checked against the group's hull).
///
/// The shadow is `{w ≥ 1}` for the winding number w of its boundary
/// `edges`: when no edge meets the hull, the hull lies wholly inside the
/// shadow or wholly outside it, and w at one of its points tells which.
fn reach(
    shadows: &Shadows,
    edges: &[Segment2],
    hull: &[DVec2],
    check_cover: bool,
) -> Option<Visibility> {
    if hull.len() < 3 {
        return Some(Visibility::Unoccluded);
    }
    if shadows.covers {
        return Some(Visibility::Covered);
    }
    let (lo, hi) = bounding_box(hull);
    let tolerance = COVER_TOLERANCE * (hi - lo).max_element();
    if check_cover && covered(shadows, hull, tolerance) {
        return Some(Visibility::Covered);
    }
    let meets = |e: &Segment2| {
        let (elo, ehi) = (e.a.min(e.b), e.a.max(e.b));
        // Boxes apart: the segment and the convex hull are apart.
        !(ehi.cmplt(lo).any() || elo.cmpgt(hi).any() || separated(&[e.a, e.b], hull))
    };
    if edges.iter().any(meets) {
        return None;
    }
    let inner = hull.iter().copied().sum::<DVec2>() / hull.len() as f64;
    match winding_number(edges, inner) {
        0 => Some(Visibility::Unoccluded),
        _ => Some(Visibility::Covered),
    }
}

/// Whether one convex piece contains the whole hull (within `tolerance`,
/// see [`COVER_TOLERANCE`]).
fn covered(shadows: &Shadows, hull: &[DVec2], tolerance: f64) -> bool {
    let (lo, hi) = bounding_box(hull);
    let spans = |(plo, phi): (DVec2, DVec2)| {
        plo.cmple(lo + 2.0 * tolerance).all() && phi.cmpge(hi - 2.0 * tolerance).all()
    };
    shadows
        .whole
        .iter()
        .any(|piece| spans(piece.bounding_box()) && contains_all(&piece.shadow, hull, tolerance))
        || shadows.clipped.iter().any(|piece| {
            spans((piece.lo, piece.hi)) && contains_all(&piece.outline, hull, tolerance)
        })
}

/// The winding number of the directed `edges` (a sum of closed cycles)
/// about `q`: signed crossings of the ray from `q` towards +x, each edge
/// taken as half-open in y so that a vertex on the ray counts once.
fn winding_number(edges: &[Segment2], q: DVec2) -> i32 {
    let mut w = 0;
    for e in edges {
        let (a, b) = (e.a, e.b);
        let side = (b - a).perp_dot(q - a);
        if a.y <= q.y && b.y > q.y && side > 0.0 {
            w += 1;
        } else if b.y <= q.y && a.y > q.y && side < 0.0 {
            w -= 1;
        }
    }
    w
}

/// The boolean's contours lifted back to 3D, `Covered` when nothing with
/// positive area is left.
fn boolean_visibility(frame: &PlaneFrame, visible: Vec<Vec<DVec2>>) -> Visibility {
    let contours: Vec<Vec<DVec3>> = visible
        .into_iter()
        .map(|c| c.into_iter().map(|q| frame.lift(q)).collect())
        .collect();
    let area: f64 = contours
        .iter()
        .map(|c| 0.5 * newell_normal(c).dot(frame.n))
        .sum();
    // Nothing left, or only slivers whose rounding leaves no positive area.
    if contours.is_empty() || area.is_nan() || area <= 0.0 {
        return Visibility::Covered;
    }
    Visibility::Partial(Box::new(Region::from_trusted(frame.n, contours)))
}

/// The points' bounding box (lowest, highest corner).
pub(crate) fn bounding_box(points: &[DVec2]) -> (DVec2, DVec2) {
    let hi = points.iter().fold(DVec2::NEG_INFINITY, |m, &q| m.max(q));
    let lo = points.iter().fold(DVec2::INFINITY, |m, &q| m.min(q));
    (lo, hi)
}

/// Finite corners and neighbours in range: the checks every visibility
/// entry point makes, also when a fast path skips the rest.
pub(crate) fn check_occluders(occluders: &[Occluder]) -> Result<()> {
    for (t, occluder) in occluders.iter().enumerate() {
        if let Some(k) = occluder.vertices.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                what: "occluder corner",
                index: 3 * t + k,
                value: occluder.vertices[k].to_array(),
            });
        }
        if let Some(&Some(j)) = occluder
            .neighbours
            .iter()
            .find(|j| j.is_some_and(|j| j as usize >= occluders.len()))
        {
            return Err(Error::InvalidParameter {
                what: "occluder neighbour",
                reason: format!(
                    "triangle {t} names neighbour {j}, but there are only {} occluders",
                    occluders.len()
                ),
            });
        }
    }
    Ok(())
}

/// An orthonormal frame (o; u, v) of the light's plane with u × v = n, and
/// P's place relative to it.
struct PlaneFrame {
    o: DVec3,
    u: DVec3,
    v: DVec3,
    n: DVec3,
    p: DVec3,
    /// d_P: P's height above the light's plane (positive).
    height: f64,
    /// P's foot on the plane, in plane coordinates.
    p_flat: DVec2,
}

impl PlaneFrame {
    /// `None` when P is on or behind the light's plane (nothing is seen).
    fn new(light: &Region, point: &ShadingPoint) -> Option<Self> {
        let n = light.normal();
        let o = *light.contours().next()?.first()?;
        let p = point.position();
        let height = (p - o).dot(n);
        if height.is_nan() || height <= 0.0 {
            return None;
        }
        let (u, v) = orthonormal_basis(n);
        let d = p - o;
        Some(Self {
            o,
            u,
            v,
            n,
            p,
            height,
            p_flat: DVec2::new(d.dot(u), d.dot(v)),
        })
    }

    fn flatten(&self, x: DVec3) -> DVec2 {
        let d = x - self.o;
        DVec2::new(d.dot(self.u), d.dot(self.v))
    }

    fn lift(&self, q: DVec2) -> DVec3 {
        self.o + q.x * self.u + q.y * self.v
    }

    /// Height of x above the light's plane.
    fn height_of(&self, x: DVec3) -> f64 {
        (x - self.o).dot(self.n)
    }

    /// Central projection from P onto the light's plane, in plane
    /// coordinates: P + (x − P)·d_P/(d_P − d_x). Needs d_x < d_P.
    fn project(&self, x: DVec3) -> DVec2 {
        self.project_at(x, self.height_of(x))
    }

    /// [`PlaneFrame::project`] given d_x, x's height above the plane.
    fn project_at(&self, x: DVec3, height: f64) -> DVec2 {
        let t = self.height / (self.height - height);
        let w = x - self.p;
        self.p_flat + t * DVec2::new(w.dot(self.u), w.dot(self.v))
    }

    /// Each contour cut to the half-plane above P's tangent plane (step 1):
    /// h(q) = (o + q_x u + q_y v − P)·N > 0, Sutherland–Hodgman per contour.
    fn horizon_cut(&self, light: &Region, point: &ShadingPoint) -> Vec<Vec<DVec2>> {
        let normal = point.normal();
        let h0 = (self.o - self.p).dot(normal);
        let gradient = DVec2::new(self.u.dot(normal), self.v.dot(normal));
        light
            .contours()
            .map(|contour| {
                let flat: Vec<DVec2> = contour.iter().map(|&x| self.flatten(x)).collect();
                clip_polygon_2d(&flat, |q| h0 + gradient.dot(q))
            })
            .filter(|c| c.len() >= 3)
            .collect()
    }
}

/// An orthonormal (u, v) with u × v = n, for unit n (Duff et al. 2017,
/// "Building an orthonormal basis, revisited").
pub(crate) fn orthonormal_basis(n: DVec3) -> (DVec3, DVec3) {
    let sign = 1.0f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    let u = DVec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
    let v = DVec3::new(b, sign + n.y * n.y * a, -n.y);
    (u, v)
}

/// Keeps the part of a closed 2D polygon where `f ≥ 0` (Sutherland–Hodgman).
fn clip_polygon_2d(polygon: &[DVec2], f: impl Fn(DVec2) -> f64) -> Vec<DVec2> {
    let mut out = Vec::with_capacity(polygon.len() + 2);
    let n = polygon.len();
    for i in 0..n {
        let (a, b) = (polygon[i], polygon[(i + 1) % n]);
        let (fa, fb) = (f(a), f(b));
        if fa >= 0.0 {
            out.push(a);
        }
        if (fa >= 0.0) != (fb >= 0.0) {
            out.push(a + (b - a) * (fa / (fa - fb)));
        }
    }
    out
}

/// The planes through P and each edge of the convex `polygon` (plane
/// coordinates), facing its inside `centre`.
fn side_planes(frame: &PlaneFrame, polygon: &[DVec2], centre: DVec2) -> SmallVec<[HalfSpace; 12]> {
    let centre = frame.lift(centre) - frame.p;
    let mut planes = SmallVec::new();
    for i in 0..polygon.len() {
        let a = frame.lift(polygon[i]) - frame.p;
        let b = frame.lift(polygon[(i + 1) % polygon.len()]) - frame.p;
        let mut m = a.cross(b);
        if m.dot(centre) < 0.0 {
            m = -m;
        }
        let m = m.normalize_or_zero();
        if m != DVec3::ZERO {
            planes.push(HalfSpace {
                normal: m,
                offset: -m.dot(frame.p),
            });
        }
    }
    planes
}

/// The shadow pyramid over the cut light's convex hull (step 2).
///
/// Occluders that miss it are dropped; those that meet it are clipped to a
/// wider pyramid, over the hull scaled by [`CLIP_WIDENING`] about its
/// centre (and to the light's and the near plane). Clipping to the wider
/// one still keeps every projection bounded, but leaves whole the
/// triangles that only straddle the real pyramid's sides, so their shared
/// edges cancel and only silhouettes reach the boolean; what they project
/// outside the light, the boolean's difference removes.
///
/// A triangle between the light's plane and the near plane is inside the
/// wider pyramid exactly when its shadow is inside the wider hull, so the
/// common case is decided in the plane, on the projected corners, with one
/// signed distance per hull edge serving both hulls.
struct Pyramid {
    planes: SmallVec<[HalfSpace; 12]>,
    /// The wider pyramid's planes, built when a piece is first clipped
    /// (most points clip none).
    clip_planes: OnceLock<SmallVec<[HalfSpace; 12]>>,
    /// The wider hull and the centre it is widened about, and the caps,
    /// to build `clip_planes` from.
    wide: Vec<DVec2>,
    centre: DVec2,
    caps: [HalfSpace; 2],
    /// The hull, counter-clockwise about n, in plane coordinates.
    hull: Vec<DVec2>,
    /// Per hull edge: its start, its direction, and how far (in units of
    /// `direction.perp_dot`) the wider hull's edge lies outside it.
    edges: SmallVec<[HullEdge; 12]>,
    /// Largest side of the hull's box.
    hull_size: f64,
    /// The widened hull's box: every projection lies in it.
    lo: DVec2,
    hi: DVec2,
}

/// One edge of the pyramid's hull, for the in-plane tests.
#[derive(Clone, Copy)]
struct HullEdge {
    start: DVec2,
    direction: DVec2,
    /// direction.perp_dot(q − start) ≥ −widening: q inside the wider hull's
    /// edge.
    widening: f64,
}

/// Where the shadow of a triangle between the caps lies, from its corners.
fn place(corners: &[SeenCorner; 3]) -> Placement {
    if !corners.iter().all(|c| c.wide) {
        Placement::Beyond
    } else if corners.iter().any(|c| c.inside) {
        Placement::Inside
    } else {
        Placement::Near
    }
}

/// Where a triangle's shadow lies against the pyramid's hull.
enum Placement {
    /// Some corner strictly inside the hull (the triangle meets the
    /// pyramid and, convex, cannot cover the hull).
    Inside,
    /// Every corner inside the wider hull, none strictly inside the hull.
    Near,
    /// Some corner outside the wider hull: the triangle is clipped in 3D.
    Beyond,
}

/// The projected shadows of the occluders (step 3).
struct Shadows {
    /// Unclipped candidates: projected corners in the order used.
    whole: Vec<WholePiece>,
    /// Candidates clipped to the pyramid.
    clipped: Vec<Piece>,
    /// The pyramid's apex P, for the interior occluders' facing.
    apex: DVec3,
    candidates: u32,
    /// One convex piece contains the whole hull.
    covers: bool,
}

// The marks of a query (see `occluder_set::Marks`): 0 for a triangle that
// is no unclipped candidate, else one of these.
/// An unclipped candidate whose shadow runs counter-clockwise as given.
const KEPT: u8 = 1;
/// An unclipped candidate turned over to run counter-clockwise.
const KEPT_REVERSED: u8 = 2;
/// Interior ([`CoplanarPyramid::visible_among`]): an unclipped candidate
/// with no piece of its own.
const INTERIOR: u8 = 3;

impl Drop for Shadows {
    /// Gives the pieces' buffer back to this thread's [`Buffers`].
    fn drop(&mut self) {
        let mut whole = std::mem::take(&mut self.whole);
        whole.clear();
        let _ = BUFFERS.try_with(|buffers| {
            if let Ok(mut buffers) = buffers.try_borrow_mut() {
                buffers.whole = whole;
            }
        });
    }
}

/// An unclipped triangle's shadow, counter-clockwise about n.
struct WholePiece {
    occluder: u32,
    /// Whether `shadow` runs the triangle's corners in reverse order
    /// (c, b, a).
    reversed: bool,
    shadow: [DVec2; 3],
}

impl WholePiece {
    fn bounding_box(&self) -> (DVec2, DVec2) {
        bounding_box(&self.shadow)
    }
}

/// A clipped occluder's projection, counter-clockwise about n.
struct Piece {
    outline: SmallVec<[DVec2; 8]>,
    /// The outline's bounding box.
    lo: DVec2,
    hi: DVec2,
}

impl Pyramid {
    fn new<'c>(frame: &PlaneFrame, cut: impl Iterator<Item = &'c Vec<DVec2>>) -> Option<Self> {
        let hull = convex_hull(cut.flatten().copied().collect());
        if hull.len() < 3 {
            return None;
        }
        let centre = hull_centre(&hull);
        let wide: Vec<DVec2> = hull
            .iter()
            .map(|&q| centre + CLIP_WIDENING * (q - centre))
            .collect();
        // The light's plane (keep P's side) and the near plane.
        let c0 = -frame.n.dot(frame.o);
        let caps = [
            HalfSpace {
                normal: frame.n,
                offset: c0,
            },
            HalfSpace {
                normal: -frame.n,
                offset: -c0 + frame.height * (1.0 - NEAR_APEX),
            },
        ];
        let mut planes = side_planes(frame, &hull, centre);
        planes.extend(caps);
        let edges = (0..hull.len())
            .map(|i| {
                let (start, end) = (hull[i], hull[(i + 1) % hull.len()]);
                let direction = end - start;
                HullEdge {
                    start,
                    direction,
                    widening: widening(start, direction, centre),
                }
            })
            .collect();
        let lo = wide.iter().copied().fold(DVec2::INFINITY, DVec2::min);
        let hi = wide.iter().copied().fold(DVec2::NEG_INFINITY, DVec2::max);
        let (hull_lo, hull_hi) = bounding_box(&hull);
        Some(Self {
            planes,
            clip_planes: OnceLock::new(),
            wide,
            centre,
            caps,
            edges,
            hull_size: (hull_hi - hull_lo).max_element(),
            hull,
            lo,
            hi,
        })
    }

    /// Clips every candidate to the pyramid and projects what is left,
    /// marking the unclipped ones (`interior` more are marked already:
    /// unclipped candidates known to add no edge).
    fn shadows(
        &self,
        frame: &PlaneFrame,
        set: &OccluderSet,
        candidates: &[u32],
        interior: usize,
        marks: &mut Marks,
    ) -> Shadows {
        let mut shadows = Shadows {
            whole: BUFFERS.with(|b| std::mem::take(&mut b.borrow_mut().whole)),
            clipped: Vec::new(),
            apex: frame.p,
            candidates: interior as u32,
            covers: false,
        };
        let near = frame.height * (1.0 - NEAR_APEX);
        for &t in candidates {
            // Listed already (twice among the candidates, or also as
            // interior): one copy is all the union needs, and a second
            // would cancel its shared edges a second time, leaving the
            // boundary open. Only unclipped pieces are marked; a clipped
            // one gives its whole outline, which closes up by itself.
            if marks.get(t) != 0 {
                continue;
            }
            // By reference: a copy of the corners on the stack costs more
            // than the tests below (measured).
            let vertices = set.vertices(t);
            // Each corner's height, distance and shadow, found once per
            // point for all the triangles that share it.
            let ids = set.corner_ids(t);
            let seen: [SeenCorner; 3] = std::array::from_fn(|k| {
                marks.corner(ids[k], || self.see(frame, vertices[k], near))
            });
            // Seen from P, the triangle runs counter-clockwise iff
            // n_t·(P − a) > 0; so does its projection about the light's n.
            // Its sign decides how the shadow is turned, so it is taken
            // robustly: near P a corner pair can leave n_t's rounding far
            // above n_t·(P − a) for a triangle that still casts a large
            // shadow (see facing_with).
            let normal = set.normal(t);
            let reach2 = seen[0].reach2.max(seen[1].reach2).max(seen[2].reach2);
            let facing = facing_with(vertices, normal, set.spread2(t), reach2, frame.p);
            if edge_on_within(normal, facing, reach2) {
                continue;
            }
            let front = seen[0].height.max(seen[1].height).max(seen[2].height);
            if front <= ON_LIGHT_PLANE * frame.height {
                continue;
            }
            // The common case: between the caps, so its shadow is bounded
            // and decides the rest in the plane.
            if seen.iter().all(|c| c.between) {
                // Counter-clockwise: the corners turned over when P sees
                // the triangle's back.
                let mut shadow = seen.map(|c| c.shadow);
                if facing < 0.0 {
                    shadow.swap(0, 2);
                }
                match place(&seen) {
                    Placement::Inside => {}
                    Placement::Near => {
                        if separated(&shadow, &self.hull) {
                            continue;
                        }
                        let tolerance = COVER_TOLERANCE * self.hull_size;
                        if contains_all(&shadow, &self.hull, tolerance) {
                            shadows.covers = true;
                            return shadows;
                        }
                    }
                    Placement::Beyond => {
                        if self.clip_piece(frame, vertices, facing, &mut shadows) {
                            return shadows;
                        }
                        continue;
                    }
                }
                shadows.candidates += 1;
                marks.set(t, if facing < 0.0 { KEPT_REVERSED } else { KEPT });
                shadows.whole.push(WholePiece {
                    occluder: t,
                    reversed: facing < 0.0,
                    shadow,
                });
                continue;
            }
            if self.clip_piece(frame, vertices, facing, &mut shadows) {
                return shadows;
            }
        }
        shadows
    }

    /// A projected point held to the wider hull's box (it lies inside up
    /// to rounding).
    fn clamp(&self, q: DVec2) -> DVec2 {
        let margin = (self.hi - self.lo).max_element() * BOX_MARGIN;
        q.clamp(self.lo - margin, self.hi + margin)
    }

    /// Corner x seen from P: its height, squared distance and, between the
    /// caps, its shadow and where that lies against the two hulls (one
    /// signed distance per hull edge serves both).
    fn see(&self, frame: &PlaneFrame, x: DVec3, near: f64) -> SeenCorner {
        let height = frame.height_of(x);
        let mut seen = SeenCorner {
            height,
            reach2: (x - frame.p).length_squared(),
            between: (0.0..=near).contains(&height),
            ..SeenCorner::default()
        };
        if seen.between {
            seen.shadow = self.clamp(frame.project_at(x, height));
            seen.wide = true;
            seen.inside = true;
            for edge in &self.edges {
                let s = edge.direction.perp_dot(seen.shadow - edge.start);
                seen.wide &= s >= -edge.widening;
                seen.inside &= s > 0.0;
            }
        }
        seen
    }

    /// The triangle clipped in 3D and projected, pushed as a clipped piece
    /// unless it misses the hull; `true` when it covers the hull.
    fn clip_piece(
        &self,
        frame: &PlaneFrame,
        vertices: &[DVec3; 3],
        facing: f64,
        shadows: &mut Shadows,
    ) -> bool {
        let Some(inside) = self.classify(vertices) else {
            return false;
        };
        let Some(mut polygon) = self.clip(frame, vertices) else {
            return false;
        };
        if facing < 0.0 {
            polygon.reverse();
        }
        let outline: SmallVec<[DVec2; 8]> = polygon
            .iter()
            .map(|&x| self.clamp(frame.project(x)))
            .collect();
        // A corner strictly inside the pyramid projects inside the hull:
        // the piece meets the hull and, convex, cannot contain it.
        if !inside {
            // A piece beside the hull changes nothing inside it: leave it
            // out (its neighbours then give their shared edges).
            if separated(&outline, &self.hull) {
                return false;
            }
            if contains_all(&outline, &self.hull, COVER_TOLERANCE * self.hull_size) {
                shadows.covers = true;
                return true;
            }
        }
        shadows.candidates += 1;
        let (lo, hi) = bounding_box(&outline);
        shadows.clipped.push(Piece { outline, lo, hi });
        false
    }

    /// `None` when the triangle misses the pyramid (all its corners
    /// outside one plane); else whether some corner is strictly inside
    /// every plane.
    fn classify(&self, vertices: &[DVec3; 3]) -> Option<bool> {
        let mut inside = [true; 3];
        for plane in &self.planes {
            let d = vertices.map(|x| plane.distance(x));
            if d.iter().all(|&d| d < 0.0) {
                return None;
            }
            for k in 0..3 {
                inside[k] &= d[k] > 0.0;
            }
        }
        Some(inside.iter().any(|&i| i))
    }

    /// The triangle clipped to every plane of the wider pyramid
    /// (Sutherland–Hodgman in 3D); `None` when nothing is left.
    fn clip(&self, frame: &PlaneFrame, triangle: &[DVec3; 3]) -> Option<Polygon3> {
        let clip_planes = self.clip_planes.get_or_init(|| {
            let mut planes = side_planes(frame, &self.wide, self.centre);
            planes.extend(self.caps);
            planes
        });
        let (mut polygon, mut scratch) = (Polygon3::new(), Polygon3::new());
        clip_to_all(clip_planes, triangle, &mut polygon, &mut scratch).then_some(polygon)
    }
}

/// The centre a pyramid's hull is widened about ([`CLIP_WIDENING`]): the
/// mean of its vertices. The interior test of a batch of points
/// (`crate::interior`) widens the same hull about the same centre, so both
/// take it from here.
pub(crate) fn hull_centre(hull: &[DVec2]) -> DVec2 {
    hull.iter().copied().sum::<DVec2>() / hull.len() as f64
}

/// How far, in units of `direction.perp_dot`, the wider hull's edge lies
/// outside the hull's edge from `start` along `direction`: the wider edge
/// passes through centre + w·(start − centre), for w = [`CLIP_WIDENING`].
/// Shared with the interior test, which must reach the same verdicts.
pub(crate) fn widening(start: DVec2, direction: DVec2, centre: DVec2) -> f64 {
    (CLIP_WIDENING - 1.0) * direction.perp_dot(centre - start)
}

/// The 2D convex hull, counter-clockwise (Andrew's monotone chain);
/// collinear points dropped.
pub(crate) fn convex_hull(mut points: Vec<DVec2>) -> Vec<DVec2> {
    points.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    points.dedup();
    if points.len() < 3 {
        return points;
    }
    let cross = |o: DVec2, a: DVec2, b: DVec2| (a - o).perp_dot(b - o);
    let mut hull: Vec<DVec2> = Vec::with_capacity(points.len() + 1);
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &DVec2>> = if pass == 0 {
            Box::new(points.iter())
        } else {
            Box::new(points.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// Whether two convex counter-clockwise polygons are strictly apart: some
/// edge of one has every vertex of the other strictly on its outer side.
fn separated(a: &[DVec2], b: &[DVec2]) -> bool {
    let apart = |p: &[DVec2], q: &[DVec2]| {
        (0..p.len()).any(|i| {
            let (u, v) = (p[i], p[(i + 1) % p.len()]);
            q.iter().all(|&x| (v - u).perp_dot(x - u) < 0.0)
        })
    };
    apart(a, b) || apart(b, a)
}

/// Whether every hull vertex is inside the convex counter-clockwise
/// outline or within `tolerance` outside it.
fn contains_all(outline: &[DVec2], hull: &[DVec2], tolerance: f64) -> bool {
    let n = outline.len();
    hull.iter().all(|&q| {
        (0..n).all(|i| {
            let edge = outline[(i + 1) % n] - outline[i];
            edge.perp_dot(q - outline[i]) >= -tolerance * edge.length()
        })
    })
}

/// A directed edge for the boolean, in plane coordinates.
#[derive(Debug, Clone, Copy)]
struct Segment2 {
    a: DVec2,
    b: DVec2,
}

/// The shadows' boundary as directed edges: unclipped triangles give each
/// edge unless the neighbour across it is an unclipped candidate turned the
/// same way that runs it the other way (the two cancel); clipped pieces
/// give their outlines.
fn shadow_edges(shadows: &Shadows, set: &OccluderSet, marks: &Marks) -> Vec<Segment2> {
    let mut edges = Vec::new();
    for piece in &shadows.whole {
        for i in 0..3 {
            // Which edge of the triangle this is: reversed corners
            // [c, b, a] run its edges 1, 0, 2 backwards.
            let k = match piece.reversed {
                false => i,
                true => [1, 0, 2][i],
            };
            if !cancels(shadows, set, marks, piece, k) {
                edges.push(Segment2 {
                    a: piece.shadow[i],
                    b: piece.shadow[(i + 1) % 3],
                });
            }
        }
    }
    for piece in &shadows.clipped {
        let m = piece.outline.len();
        edges.extend((0..m).map(|i| Segment2 {
            a: piece.outline[i],
            b: piece.outline[(i + 1) % m],
        }));
    }
    edges
}

/// Whether edge `k` of the unclipped `piece` cancels: the neighbour that
/// runs it the other way is an unclipped candidate (or interior) turned the
/// same way from P.
fn cancels(
    shadows: &Shadows,
    set: &OccluderSet,
    marks: &Marks,
    piece: &WholePiece,
    k: usize,
) -> bool {
    let j = set.across(piece.occluder, k);
    if j == NO_NEIGHBOUR {
        return false;
    }
    match marks.get(j) {
        // An interior neighbour: an unclipped candidate; its turn from P.
        INTERIOR => {
            let facing = set.normal(j).dot(shadows.apex - set.vertices(j)[0]);
            (facing < 0.0) == piece.reversed
        }
        KEPT => !piece.reversed,
        KEPT_REVERSED => piece.reversed,
        _ => false,
    }
}

/// Source edge of a boolean output edge, to put its vertices back in f64.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct SourceEdge(u32);

impl OverlayEdgeData for SourceEdge {
    type Store = ();

    fn merge(ctx: EdgeDataMerge<ShapeCountBoolean, Self>, _: &mut Self::Store) -> Self {
        // Overlapping edges lie on one line: either names it.
        ctx.lhs_data
    }
}

/// The integer grid of the boolean.
struct Grid {
    centre: DVec2,
    scale: f64,
}

impl Grid {
    fn new(pyramid: &Pyramid) -> Self {
        let centre = 0.5 * (pyramid.lo + pyramid.hi);
        let half = 0.5 * (pyramid.hi - pyramid.lo).max_element();
        // A power of two, so that dyadic coordinates snap exactly.
        let scale = (GRID_HALF_CELLS / half).log2().floor().exp2();
        Self { centre, scale }
    }

    fn snap(&self, q: DVec2) -> IntPoint<i32> {
        let s = ((q - self.centre) * self.scale).round();
        IntPoint::new(s.x as i32, s.y as i32)
    }

    fn unsnap(&self, p: IntPoint<i32>) -> DVec2 {
        DVec2::new(p.x as f64, p.y as f64) / self.scale + self.centre
    }
}

/// A grid point where the directed `edges`, snapped to `grid`, do not
/// close up (more edges leave it than arrive), back in plane coordinates;
/// `None` when they are a sum of cycles, as the boolean needs. The
/// shadows' edges always are, unless an `interior` list leaves an edge
/// uncancelled ([`CoplanarPyramid::visible_among`]): the boolean is then
/// not run, since on open edges it may not end.
///
/// First in O(edges): Σ h(b) − h(a) over the edges, for a hash h of the
/// grid points, telescopes to 0 when every point has as many edges leaving
/// as arriving; when one does not, the sum is Σ excess(q)·h(q), which is 0
/// only by a coincidence of 64-bit hashes. Only then are the ends sorted
/// to find the point.
fn open_end(grid: &Grid, edges: &[Segment2]) -> Option<DVec2> {
    let hash = |q: IntPoint<i32>| {
        let key = (u64::from(q.x as u32) << 32) | u64::from(q.y as u32);
        crate::montecarlo::splitmix64(key)
    };
    let sum = edges.iter().fold(0u64, |sum, e| {
        sum.wrapping_add(hash(grid.snap(e.b)))
            .wrapping_sub(hash(grid.snap(e.a)))
    });
    if sum == 0 {
        return None;
    }
    let mut ends: Vec<(IntPoint<i32>, i32)> = edges
        .iter()
        .flat_map(|e| [(grid.snap(e.a), 1), (grid.snap(e.b), -1)])
        .collect();
    ends.sort_unstable_by_key(|&(q, _)| (q.x, q.y));
    ends.chunk_by(|x, y| x.0 == y.0)
        .find(|run| run.iter().map(|&(_, d)| d).sum::<i32>() != 0)
        .map(|run| grid.unsnap(run[0].0))
}

/// cut L − ∪ shadows (step 4), as contours in plane coordinates.
fn subtract(pyramid: &Pyramid, cut: &[Vec<DVec2>], shadow_edges: &[Segment2]) -> Vec<Vec<DVec2>> {
    overlay(pyramid, cut, shadow_edges, OverlayRule::Difference)
}

/// Per-thread buffers of the visibility step, kept between points.
#[derive(Default)]
struct Buffers {
    /// Step 3's unclipped pieces (empty between points).
    whole: Vec<WholePiece>,
    /// [`clamp_edges`]'s piece ends per side.
    ends: [Vec<(f64, i32)>; 4],
}

thread_local! {
    static BUFFERS: std::cell::RefCell<Buffers> = std::cell::RefCell::new(Buffers::default());
}

/// How far, relative to the box's size and coordinates, a vertex must lie
/// beside one side's open stretch for [`clamp_edges`] to leave out the
/// ends there: far enough past the rounding of the pieces' midpoints
/// (~1e-16) that the pieces next to it land on that side on every edge.
const BESIDE_MARGIN: f64 = 1e-9;

/// The directed `edges` (a sum of closed cycles) mapped into the box
/// [lo, hi] by its nearest-point map r, which clamps each coordinate: the
/// segment from x to r(x) never enters the box, so the winding number about
/// every point inside the box is unchanged. Each edge is split where it
/// crosses the box's four lines, so that r is affine on each piece; pieces
/// inside are kept, pieces beside a side land on that side, pieces beyond a
/// corner land on the corner and vanish. What lands on each side is a chain
/// along it, given by its ends: each piece adds +1 where it starts and −1
/// where it ends, and the net count between consecutive ends is how many
/// times that stretch is run (negative: backwards). So each side gives a
/// few segments however many edges lie beyond it.
///
/// The edges are closed, so at a vertex beside one side's open stretch
/// (beyond that line only, between the other two, by [`BESIDE_MARGIN`])
/// one piece ends and another starts, both on that side at the vertex's
/// image (the same bits, from the same vertex): those two ends cancel,
/// and are left out. Only the ends where the edges cross the box's lines,
/// and those at corners, remain: an edge with both ends beside one side
/// adds nothing.
fn clamp_edges(edges: &[Segment2], lo: DVec2, hi: DVec2) -> Vec<Segment2> {
    BUFFERS.with(|buffers| {
        let buffers = &mut *buffers.borrow_mut();
        clamp_edges_with(edges, lo, hi, &mut buffers.ends, true)
    })
}

/// [`clamp_edges`] with the sides' piece ends in `ends` (cleared first);
/// `skipping`: whether to leave out the ends that cancel at vertices beside
/// a side.
fn clamp_edges_with(
    edges: &[Segment2],
    lo: DVec2,
    hi: DVec2,
    ends: &mut [Vec<(f64, i32)>; 4],
    skipping: bool,
) -> Vec<Segment2> {
    let mut kept = Vec::with_capacity(edges.len());
    // Per side (x = lo.x, x = hi.x, y = lo.y, y = hi.y): the ends of the
    // pieces landing on it, as (position along the other coordinate, ±1).
    ends.iter_mut().for_each(Vec::clear);
    // Which of the box's four lines a point is beyond, as bits: left,
    // below, right, above (the sides 0, 2, 1, 3 below).
    let beyond = |q: DVec2| q.cmplt(lo).bitmask() | q.cmpgt(hi).bitmask() << 2;
    const SIDE_OF_BIT: [usize; 4] = [0, 2, 1, 3];
    // The side whose open stretch q lies beside, if any (`bits`:
    // beyond(q)), by the margin: then so does the piece of each edge next
    // to q, on every edge's own rounding, and their ends there cancel.
    let margin = BESIDE_MARGIN * lo.abs().max(hi.abs()).max(hi - lo).max_element();
    let (inner_lo, inner_hi) = (lo + margin, hi - margin);
    let (outer_lo, outer_hi) = (lo - margin, hi + margin);
    let between_y = |q: DVec2| q.y > inner_lo.y && q.y < inner_hi.y;
    let between_x = |q: DVec2| q.x > inner_lo.x && q.x < inner_hi.x;
    let beside = |q: DVec2, bits: u32| -> Option<usize> {
        if !skipping {
            return None;
        }
        let side = match bits {
            0b0001 => q.x < outer_lo.x && between_y(q),
            0b0100 => q.x > outer_hi.x && between_y(q),
            0b0010 => q.y < outer_lo.y && between_x(q),
            0b1000 => q.y > outer_hi.y && between_x(q),
            _ => false,
        };
        side.then(|| SIDE_OF_BIT[bits.trailing_zeros() as usize])
    };
    // What the ends left out add up to, per side: 0 when they do cancel.
    let mut left_out = [0i32; 4];
    // A piece on `side` from p to q, each end left out when it is a vertex
    // beside that side (`skip`). A piece of no length still gives its ends:
    // one may be the partner of an end left out elsewhere.
    let mut land = |side: usize, p: DVec2, q: DVec2, skip: [bool; 2]| {
        let along = if side < 2 { 1 } else { 0 };
        for (x, sign, skip) in [(p, 1, skip[0]), (q, -1, skip[1])] {
            match skip {
                true => left_out[side] += sign,
                false => ends[side].push((x.clamp(lo, hi)[along], sign)),
            }
        }
    };
    for e in edges {
        let (ca, cb) = (beyond(e.a), beyond(e.b));
        if ca | cb == 0 {
            kept.push(*e);
            continue;
        }
        let (sa, sb) = (beside(e.a, ca), beside(e.b, cb));
        // Both ends beyond one line: so is the whole edge, and its image
        // runs along that side from r(a) to r(b) (clamping is monotone).
        if ca & cb != 0 {
            let side = SIDE_OF_BIT[(ca & cb).trailing_zeros() as usize];
            land(side, e.a, e.b, [sa == Some(side), sb == Some(side)]);
            continue;
        }
        let d = e.b - e.a;
        // The split points, each put exactly on the line it crosses so that
        // the pieces' images meet exactly.
        let mut cuts: SmallVec<[(f64, DVec2); 6]> = SmallVec::new();
        cuts.push((0.0, e.a));
        for (axis, line) in [(0, lo.x), (0, hi.x), (1, lo.y), (1, hi.y)] {
            let t = (line - e.a[axis]) / d[axis];
            if t > 0.0 && t < 1.0 {
                let mut at = e.a + d * t;
                at[axis] = line;
                cuts.push((t, at));
            }
        }
        cuts.push((1.0, e.b));
        cuts.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
        let last = cuts.len() - 2;
        for (i, w) in cuts.windows(2).enumerate() {
            let ((t0, p), (t1, q)) = (w[0], w[1]);
            let mid = e.a + d * (0.5 * (t0 + t1));
            let side = match (mid.x < lo.x, mid.x > hi.x, mid.y < lo.y, mid.y > hi.y) {
                (false, false, false, false) => {
                    kept.push(Segment2 { a: p, b: q });
                    continue;
                }
                (true, false, false, false) => 0,
                (false, true, false, false) => 1,
                (false, false, true, false) => 2,
                (false, false, false, true) => 3,
                // Beyond a corner: the piece lands on it.
                _ => continue,
            };
            let skip = [i == 0 && sa == Some(side), i == last && sb == Some(side)];
            land(side, p, q, skip);
        }
    }
    // Edges that do not close up exactly in f64 (they close on the
    // boolean's grid) could leave an end out without its partner, and the
    // chains open: then again with every end.
    if left_out.iter().any(|&sum| sum != 0) {
        return clamp_edges_with(edges, lo, hi, ends, false);
    }
    for (side, ends) in ends.iter_mut().enumerate() {
        let point = |s: f64| match side {
            0 => DVec2::new(lo.x, s),
            1 => DVec2::new(hi.x, s),
            2 => DVec2::new(s, lo.y),
            _ => DVec2::new(s, hi.y),
        };
        for (from, to, count) in net_chain(ends) {
            let (a, b) = match count > 0 {
                true => (point(from), point(to)),
                false => (point(to), point(from)),
            };
            kept.extend((0..count.unsigned_abs()).map(|_| Segment2 { a, b }));
        }
    }
    kept
}

/// The chain on a line whose pieces have the ends `ends` (+1 where a piece
/// starts, −1 where it ends), as maximal intervals (from < to) with the net
/// number of times they are run forwards (negative: backwards), non-zero
/// only. Sorts `ends`.
fn net_chain(ends: &mut [(f64, i32)]) -> Vec<(f64, f64, i32)> {
    ends.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    let mut out: Vec<(f64, f64, i32)> = Vec::new();
    // The count over an interval is minus the sum of the ends before it:
    // a piece forwards from s to t runs (s, t) once, one backwards from t
    // to s runs it −1 times; either way it ends +1 at s, −1 at t.
    let mut count = 0;
    let mut i = 0;
    while i < ends.len() {
        let at = ends[i].0;
        while i < ends.len() && ends[i].0 == at {
            count += ends[i].1;
            i += 1;
        }
        if count != 0 && i < ends.len() {
            let next = ends[i].0;
            match out.last_mut() {
                Some(last) if last.1 == at && last.2 == count => last.1 = next,
                _ => out.push((at, next, count)),
            }
        }
    }
    out
}

/// `rule` applied to the region of the contours `cut` (subject) and the
/// region `{w ≥ 1}` of the edges `shadow_edges` (clip), non-zero fill, on
/// the pyramid's grid; output vertices back in f64.
fn overlay(
    pyramid: &Pyramid,
    cut: &[Vec<DVec2>],
    shadow_edges: &[Segment2],
    rule: OverlayRule,
) -> Vec<Vec<DVec2>> {
    let grid = Grid::new(pyramid);
    let light_edges = cut.iter().flat_map(|c| {
        (0..c.len()).map(move |i| Segment2 {
            a: c[i],
            b: c[(i + 1) % c.len()],
        })
    });
    let sources: Vec<Segment2> = light_edges.chain(shadow_edges.iter().copied()).collect();
    let subjects = sources.len() - shadow_edges.len();
    let snapped: Vec<GridEdge<SourceEdge>> = sources
        .iter()
        .enumerate()
        .map(|(i, segment)| GridEdge {
            a: grid.snap(segment.a),
            b: grid.snap(segment.b),
            data: SourceEdge(i as u32),
        })
        .collect();
    let is_subject = |source: SourceEdge| (source.0 as usize) < subjects;
    let mut overlay = EdgeOverlay::<i32, SourceEdge>::new(snapped.len() + 16);
    overlay.options.preserve_output_collinear = false;
    // Snap-rounded first, or the boolean may take many rounds.
    snap_round(&snapped, |piece| {
        let shape = match is_subject(piece.data) {
            true => ShapeType::Subject,
            false => ShapeType::Clip,
        };
        overlay.add_edge(
            InputEdge {
                a: piece.a,
                b: piece.b,
                data: piece.data,
            },
            shape,
        );
    });
    let shapes = overlay.build_vector_shapes(rule, FillRule::NonZero);
    shapes
        .iter()
        .flatten()
        .map(|path| {
            (0..path.len())
                .map(|k| {
                    let edge = path[k];
                    let before = path[(k + path.len() - 1) % path.len()];
                    recover(&grid, &sources, edge.a, before.data, edge.data)
                })
                .collect()
        })
        .collect()
}

/// A vertex of the boolean's output back in f64: an end of the f64 source
/// edges meeting there that snapped to it, else their crossing (when it
/// lies as near as the grid can have moved it), else the grid point moved
/// onto the first source line when it lies within snap rounding's reach
/// of it ([`SNAP_REACH_CELLS`] + 1 cells).
fn recover(
    grid: &Grid,
    sources: &[Segment2],
    at: IntPoint<i32>,
    before: SourceEdge,
    after: SourceEdge,
) -> DVec2 {
    let (s, t) = (sources[before.0 as usize], sources[after.0 as usize]);
    if let Some(q) = [s.a, s.b, t.a, t.b]
        .into_iter()
        .find(|&q| grid.snap(q) == at)
    {
        return q;
    }
    let snapped = grid.unsnap(at);
    let (d1, d2) = (s.b - s.a, t.b - t.a);
    let det = d1.perp_dot(d2);
    let lengths = d1.length() * d2.length();
    if det.abs() > 1e-12 * lengths {
        let crossing = s.a + d1 * ((t.a - s.a).perp_dot(d2) / det);
        // How far the grid may have put the crossing: its edges may each
        // run up to SNAP_REACH_CELLS off their source lines (snap
        // rounding, and the rounding of their ends), which moves their
        // crossing by that over sin θ; capped, since nearly parallel lines
        // also meet at points that are not their crossing (a hot pixel
        // both pass through).
        let sin = det.abs() / lengths;
        let reach = 2.0 + 2.0 * (SNAP_REACH_CELLS as f64 + 1.0) / sin;
        let distance = (crossing - snapped).length() * grid.scale;
        // Past CROSSING_REACH_CELLS, only a crossing that lies on both
        // segments (to within that reach along them) is the vertex: lines
        // nearly parallel for a long way may share a hot pixel far from
        // where they cross, but where both segments do reach their
        // crossing, the boundary turns from one to the other there.
        let on = |e: Segment2| {
            let d = e.b - e.a;
            let slack = reach / (grid.scale * d.length());
            (-slack..=1.0 + slack).contains(&((crossing - e.a).dot(d) / d.length_squared()))
        };
        if distance <= reach.min(CROSSING_REACH_CELLS) || (distance <= reach && on(s) && on(t)) {
            return crossing;
        }
    }
    // The boundary runs on along s through a hot pixel (or a crossing too
    // far to trust): the point of s's line nearest the grid point, which
    // is nearer the true vertex when that lies on s.
    if d1.length_squared() > 0.0 {
        let on_s = s.a + d1 * ((snapped - s.a).dot(d1) / d1.length_squared());
        if (on_s - snapped).length() * grid.scale <= SNAP_REACH_CELLS as f64 + 1.0 {
            return on_s;
        }
    }
    snapped
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PolygonLight;

    fn square_light() -> Vec<DVec3> {
        // Unit square at height 2 facing down: counter-clockwise from below.
        vec![
            DVec3::new(-0.5, -0.5, 2.0),
            DVec3::new(-0.5, 0.5, 2.0),
            DVec3::new(0.5, 0.5, 2.0),
            DVec3::new(0.5, -0.5, 2.0),
        ]
    }

    fn query(occluders: &[Occluder], point: &ShadingPoint) -> (Visibility, VisibilityStats) {
        let light = PolygonLight::new(square_light()).unwrap();
        let r = visible_region_with_stats(&light, point, occluders).unwrap();
        (r.visibility, r.stats)
    }

    fn quad(lo: DVec2, hi: DVec2, z: f64) -> [[DVec3; 3]; 2] {
        let a = DVec3::new(lo.x, lo.y, z);
        let b = DVec3::new(hi.x, lo.y, z);
        let c = DVec3::new(hi.x, hi.y, z);
        let d = DVec3::new(lo.x, hi.y, z);
        [[a, b, c], [a, c, d]]
    }

    fn up_point(p: DVec3) -> ShadingPoint {
        ShadingPoint::new(p, DVec3::Z, DVec3::Z).unwrap()
    }

    fn area(v: &Visibility) -> f64 {
        match v {
            Visibility::Unoccluded => 1.0,
            Visibility::Covered => 0.0,
            Visibility::Partial(region) => region.area(),
        }
    }

    #[test]
    fn basis_is_right_handed() {
        for n in [DVec3::Z, -DVec3::Z, DVec3::new(0.3, -0.4, 0.5).normalize()] {
            let (u, v) = orthonormal_basis(n);
            assert!((u.cross(v) - n).length() < 1e-15);
            assert!(u.dot(n).abs() < 1e-15 && (u.length() - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn edges_shared_by_exactly_two_triangles_link_them() {
        // Corner ids of small random meshes, with repeats, degenerate
        // triangles and edges used once, twice or three times, against a
        // count over every pair of edge slots.
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = |m: u64| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state % m) as u32
        };
        for _ in 0..200 {
            let n = 1 + next(12) as usize;
            let ids: Vec<[u32; 3]> = (0..n).map(|_| [next(6), next(6), next(6)]).collect();
            let edge = |t: usize, k: usize| {
                let (a, b) = (ids[t][k], ids[t][(k + 1) % 3]);
                (a.min(b), a.max(b))
            };
            let linked = link_shared_edges(&ids);
            for (t, links) in linked.iter().enumerate() {
                for (k, &link) in links.iter().enumerate() {
                    let e = edge(t, k);
                    let others: Vec<(usize, usize)> = (0..n)
                        .flat_map(|u| (0..3).map(move |j| (u, j)))
                        .filter(|&(u, j)| (u, j) != (t, k) && edge(u, j) == e)
                        .collect();
                    let expected = match others[..] {
                        [(u, _)] if e.0 != e.1 && u != t => Some(u as u32),
                        _ => None,
                    };
                    assert_eq!(link, expected, "{ids:?}, triangle {t}, edge {k}");
                }
            }
        }
    }

    /// The visible area of the square [−1, 1]² at z = 2 (emitting down)
    /// from the origin past `triangles`, welded and as a soup.
    fn near_apex_areas(triangles: &[[DVec3; 3]]) -> [f64; 2] {
        let light = PolygonLight::new(vec![
            DVec3::new(-1.0, -1.0, 2.0),
            DVec3::new(-1.0, 1.0, 2.0),
            DVec3::new(1.0, 1.0, 2.0),
            DVec3::new(1.0, -1.0, 2.0),
        ])
        .unwrap();
        let point = up_point(DVec3::ZERO);
        let welded = weld_triangles(triangles).unwrap();
        let soup: Vec<Occluder> = triangles.iter().map(|&t| Occluder::triangle(t)).collect();
        [welded, soup].map(|o| match visible_region(&light, &point, &o).unwrap() {
            Visibility::Unoccluded => 4.0,
            v => area(&v),
        })
    }

    /// The corners within 1e-8 of the origin slid 10^5 times farther along
    /// their rays from it: the same central projection, well conditioned.
    fn slid(triangles: &[[DVec3; 3]]) -> Vec<[DVec3; 3]> {
        let slide = |x: DVec3| if x.length() < 1e-8 { x * 1e5 } else { x };
        triangles.iter().map(|t| t.map(slide)).collect()
    }

    #[test]
    fn a_triangle_whose_plane_passes_near_p_turns_its_shadow_the_right_way() {
        // Found by an independent Monte Carlo check. Two corners 2e-9 from
        // P: n_t = (b − a) × (c − a) of the reversed copy rounds to ~1e-16
        // of its length, far above n_t·(P − a) ~ 1e-18, and gave both
        // copies one sign; their shadows, turned opposite ways, cancelled.
        let s = 2e-9;
        let t = [
            DVec3::new(s, 0.0, s),
            DVec3::new(0.0, s, s),
            DVec3::new(0.3, 0.3, 1.0),
        ];
        let reversed = [t[2], t[1], t[0]];
        // Its shadow: the triangle (2, 0), (0, 2), (0.6, 0.6) on the light,
        // inside it up to the corner cut off by x = 1 and y = 1.
        let [expected, _] = near_apex_areas(&slid(&[t]));
        assert!(expected < 4.0 - 0.1, "{expected}");
        // Corners at the near plane's depth project to ~1e-7 of the
        // light's size (NEAR_APEX); before the fix the pair gave 4.
        for triangles in [vec![t], vec![t, reversed], vec![reversed]] {
            for got in near_apex_areas(&triangles) {
                assert!((got - expected).abs() < 1e-7, "{got} against {expected}");
            }
        }
    }

    #[test]
    fn a_mesh_fold_next_to_p_keeps_its_shadow() {
        // Found by the same check: two welded triangles sharing corners
        // 2.1e-9 above P; one of them alone lost its shadow as well.
        let v = [
            DVec3::new(1e-9, 1e-9, 2.1e-9),
            DVec3::new(-2e-9, 1e-9, 2.1e-9),
            DVec3::new(-0.3, -0.6, 0.6),
            DVec3::new(0.4, 0.6, 0.4),
        ];
        let mesh = [[v[1], v[0], v[3]], [v[2], v[1], v[0]]];
        for tris in [&mesh[..], &mesh[1..]] {
            let [_, expected] = near_apex_areas(&slid(tris));
            assert!(expected < 4.0 - 0.1, "{expected}");
            for got in near_apex_areas(tris) {
                assert!((got - expected).abs() < 1e-7, "{got} against {expected}");
            }
        }
    }

    #[test]
    fn parallel_square_inside_leaves_a_square_annulus() {
        // Occluder [-0.1, 0.2]² at height 1 seen from the origin projects
        // (×2) onto [-0.2, 0.4]² on the light: visible 1 − 0.36.
        let tris = quad(DVec2::new(-0.1, -0.1), DVec2::new(0.2, 0.2), 1.0);
        let occluders = weld_triangles(&tris).unwrap();
        let (v, stats) = query(&occluders, &up_point(DVec3::ZERO));
        assert!((area(&v) - 0.64).abs() < 1e-14, "{}", area(&v));
        // The shared diagonal cancels: only the four outline edges remain.
        assert_eq!(stats.boolean_edges, 4);
        let Visibility::Partial(region) = v else {
            panic!("expected a partial region");
        };
        assert_eq!(region.contours().len(), 2);
    }

    #[test]
    fn partial_overlap_matches_closed_form() {
        // Projects onto [0.2, 1.0] × [-0.3, 0.6] ∩ light = [0.2, 0.5] × [-0.3, 0.5].
        let tris = quad(DVec2::new(0.1, -0.15), DVec2::new(0.5, 0.3), 1.0);
        let occluders = weld_triangles(&tris).unwrap();
        let (v, _) = query(&occluders, &up_point(DVec3::ZERO));
        assert!((area(&v) - (1.0 - 0.3 * 0.8)).abs() < 1e-14, "{}", area(&v));
    }

    #[test]
    fn orientation_and_adjacency_do_not_change_the_area() {
        // A fan of triangles, some reversed, with and without adjacency.
        let centre = DVec3::new(0.05, 0.02, 1.2);
        let ring: Vec<DVec3> = (0..12)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / 12.0;
                DVec3::new(0.25 * a.cos(), 0.2 * a.sin(), 1.0 + 0.1 * (3.0 * a).sin())
            })
            .collect();
        let fan: Vec<[DVec3; 3]> = (0..12)
            .map(|i| {
                let t = [centre, ring[i], ring[(i + 1) % 12]];
                if i % 3 == 0 {
                    [t[0], t[2], t[1]]
                } else {
                    t
                }
            })
            .collect();
        let point = up_point(DVec3::new(0.1, -0.05, 0.0));
        let welded = weld_triangles(&fan).unwrap();
        let soup: Vec<Occluder> = fan.iter().map(|&t| Occluder::triangle(t)).collect();
        let (a, sa) = query(&welded, &point);
        let (b, sb) = query(&soup, &point);
        assert!((area(&a) - area(&b)).abs() < 1e-13);
        assert!(sa.boolean_edges < sb.boolean_edges);
        assert!(area(&a) > 0.3 && area(&a) < 0.99);
    }

    #[test]
    fn covering_occluder_is_covered_without_a_boolean() {
        let big = [[
            DVec3::new(-2.0, -2.0, 1.0),
            DVec3::new(3.0, -2.0, 1.0),
            DVec3::new(-2.0, 3.0, 1.0),
        ]];
        let (v, stats) = query(&weld_triangles(&big).unwrap(), &up_point(DVec3::ZERO));
        assert_eq!(v, Visibility::Covered);
        assert_eq!(stats.boolean_edges, 0);
        // Two triangles that only cover it together: the boolean leaves nothing.
        let tris = quad(DVec2::splat(-1.0), DVec2::splat(1.0), 1.0);
        let (v, stats) = query(&weld_triangles(&tris).unwrap(), &up_point(DVec3::ZERO));
        assert_eq!(v, Visibility::Covered);
        assert!(stats.boolean_edges > 0);
    }

    #[test]
    fn occluders_behind_p_or_beyond_the_light_are_ignored() {
        let behind = quad(DVec2::splat(-1.0), DVec2::splat(1.0), -1.0);
        let beyond = quad(DVec2::splat(-1.0), DVec2::splat(1.0), 3.0);
        // A ceiling in the light's own plane, around it.
        let around = quad(DVec2::splat(-1.0), DVec2::splat(1.0), 2.0);
        for tris in [behind, beyond, around] {
            let (v, stats) = query(&weld_triangles(&tris).unwrap(), &up_point(DVec3::ZERO));
            assert_eq!(v, Visibility::Unoccluded);
            assert_eq!(stats.candidates, 0);
        }
    }

    #[test]
    fn triangle_crossing_the_light_plane_keeps_its_near_part() {
        // A wall x = 0.25, z ∈ [1, 3], crossing the light's plane z = 2.
        let wall = [
            [
                DVec3::new(0.25, -2.0, 1.0),
                DVec3::new(0.25, 2.0, 1.0),
                DVec3::new(0.25, 2.0, 3.0),
            ],
            [
                DVec3::new(0.25, -2.0, 1.0),
                DVec3::new(0.25, 2.0, 3.0),
                DVec3::new(0.25, -2.0, 3.0),
            ],
        ];
        let (v, _) = query(&weld_triangles(&wall).unwrap(), &up_point(DVec3::ZERO));
        // The ray from the origin to (x, y, 2), x > 0.25, meets x = 0.25 at
        // height 0.5/x ∈ [1, 2): every light point with x > 0.25 is hidden.
        assert!((area(&v) - 0.75).abs() < 1e-14, "{}", area(&v));
    }

    #[test]
    fn horizon_cut_is_a_straight_cut() {
        // N = −x keeps the half x < 0 of the light.
        let p = ShadingPoint::new(DVec3::ZERO, -DVec3::X, DVec3::Z).unwrap();
        let tris = quad(DVec2::new(-0.1, -0.1), DVec2::new(0.1, 0.1), 1.0);
        let (v, _) = query(&weld_triangles(&tris).unwrap(), &p);
        // Visible: x ∈ [-0.5, 0] minus the shadow [-0.2, 0] × [-0.2, 0.2].
        assert!((area(&v) - (0.5 - 0.08)).abs() < 1e-14, "{}", area(&v));
    }

    #[test]
    fn occluder_through_p_is_dropped_and_touching_one_is_finite() {
        // A triangle in a plane through P: a segment seen from P.
        let through = [[
            DVec3::new(-1.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 0.0, 1.5),
        ]];
        let (v, stats) = query(&weld_triangles(&through).unwrap(), &up_point(DVec3::ZERO));
        assert_eq!(v, Visibility::Unoccluded);
        assert_eq!(stats.candidates, 0);
        // A tilted triangle with a corner just above P.
        let touching = [[
            DVec3::new(0.0, 0.0, 1e-12),
            DVec3::new(0.5, 0.1, 1.0),
            DVec3::new(-0.2, 0.5, 1.0),
        ]];
        let (v, _) = query(&weld_triangles(&touching).unwrap(), &up_point(DVec3::ZERO));
        let a = area(&v);
        assert!(a.is_finite() && (0.0..=1.0).contains(&a), "{a}");
    }

    #[test]
    fn bad_occluders_are_rejected() {
        let nan = [[DVec3::ZERO, DVec3::X, DVec3::new(0.0, f64::NAN, 0.0)]];
        assert!(matches!(
            weld_triangles(&nan),
            Err(Error::NonFinite { index: 2, .. })
        ));
        let mut occluder = Occluder::triangle([DVec3::ZERO, DVec3::X, DVec3::Y]);
        occluder.neighbours[1] = Some(5);
        let light = PolygonLight::new(square_light()).unwrap();
        assert!(matches!(
            visible_region(&light, &up_point(DVec3::ZERO), &[occluder]),
            Err(Error::InvalidParameter { .. })
        ));
    }

    /// Winding number about q of the closed polygons, straight from their
    /// vertices (the angle sum), for checking the edge form.
    fn winding_by_angles(edges: &[Segment2], q: DVec2) -> f64 {
        edges
            .iter()
            .map(|e| (e.a - q).angle_to(e.b - q))
            .sum::<f64>()
            / std::f64::consts::TAU
    }

    #[test]
    fn edges_that_do_not_close_up_are_found_at_their_open_end() {
        let grid = Grid {
            centre: DVec2::ZERO,
            scale: 1024.0,
        };
        let square =
            [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)].map(|(x, y)| DVec2::new(x, y));
        let ring = |points: &[DVec2]| -> Vec<Segment2> {
            (0..points.len())
                .map(|i| Segment2 {
                    a: points[i],
                    b: points[(i + 1) % points.len()],
                })
                .collect()
        };
        // Closed: one square, two squares run opposite ways (they cancel),
        // and a square with one corner a hair off, which snaps back.
        let mut both = ring(&square);
        both.extend(ring(&[square[0], square[3], square[2], square[1]]));
        let mut hair = ring(&square);
        hair[1].a.x += 1e-9;
        hair[0].b.x -= 1e-9;
        for closed in [ring(&square), both, hair] {
            assert_eq!(open_end(&grid, &closed), None);
        }
        // Open: an edge left out leaves its two ends open.
        let open = ring(&square)[1..].to_vec();
        let at = open_end(&grid, &open).unwrap();
        assert!(at == square[0] || at == square[1], "{at:?}");
        // An edge run twice, the other way: still open at its ends.
        let mut twice = ring(&square);
        twice.push(Segment2 {
            a: square[1],
            b: square[0],
        });
        twice.push(twice[4]);
        assert!(open_end(&grid, &twice).is_some());
    }

    /// One to three closed random polygons (`corners` corners each, about
    /// centres within 3 of the origin) as one edge soup, their corners
    /// rounded to multiples of `lattice` when given.
    fn random_rings(
        rng: &mut rand_pcg::Pcg64Mcg,
        corners: std::ops::Range<usize>,
        lattice: Option<f64>,
    ) -> Vec<Segment2> {
        use rand::Rng;
        let mut edges = Vec::new();
        for _ in 0..rng.gen_range(1..4) {
            let m = rng.gen_range(corners.clone());
            let centre = DVec2::new(rng.gen_range(-3.0..3.0), rng.gen_range(-3.0..3.0));
            let ring: Vec<DVec2> = (0..m)
                .map(|_| {
                    let q = centre + DVec2::new(rng.gen_range(-2.5..2.5), rng.gen_range(-2.5..2.5));
                    lattice.map_or(q, |step| (q / step).round() * step)
                })
                .collect();
            edges.extend((0..m).map(|i| Segment2 {
                a: ring[i],
                b: ring[(i + 1) % m],
            }));
        }
        edges
    }

    #[test]
    fn clamping_edges_to_a_box_keeps_the_winding_inside_it() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
        let (lo, hi) = (DVec2::new(-1.0, -0.5), DVec2::new(1.5, 1.0));
        for _ in 0..200 {
            // A few random polygons, some wholly outside, some across the
            // box, either orientation, as one edge soup.
            let edges = random_rings(&mut rng, 3..9, None);
            let clamped = clamp_edges(&edges, lo, hi);
            for e in &clamped {
                for q in [e.a, e.b] {
                    assert!(
                        q.cmpge(lo - 1e-12).all() && q.cmple(hi + 1e-12).all(),
                        "{q} outside"
                    );
                }
            }
            for _ in 0..50 {
                let q = DVec2::new(rng.gen_range(lo.x..hi.x), rng.gen_range(lo.y..hi.y));
                let before = winding_by_angles(&edges, q);
                assert!((before - before.round()).abs() < 1e-9);
                assert_eq!(winding_number(&clamped, q), before.round() as i32);
                let after = winding_by_angles(&clamped, q);
                assert!(
                    (after - before).abs() < 1e-9,
                    "{before} {after} {:?}",
                    clamped.len()
                );
            }
        }
    }

    #[test]
    fn ends_left_out_beside_the_sides_change_no_clamped_edge() {
        // Closed random polygons, their corners on a lattice of step 0.25
        // that holds the box's lines (so many lie on them or on its
        // corners) or anywhere, wholly or partly beside the sides: leaving
        // out the ends that cancel gives the same edges as keeping them,
        // bit for bit, and the winding number inside is kept.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(11);
        let (lo, hi) = (DVec2::new(-1.0, -0.5), DVec2::new(1.5, 1.0));
        let mut ends = Default::default();
        let mut left_out = 0;
        for case in 0..400 {
            let lattice = (case % 2 == 0).then_some(0.25);
            let edges = random_rings(&mut rng, 3..12, lattice);
            let all = clamp_edges_with(&edges, lo, hi, &mut ends, false);
            let skipped = clamp_edges_with(&edges, lo, hi, &mut ends, true);
            assert_eq!(
                segment_bits(all.clone()),
                segment_bits(skipped),
                "case {case}"
            );
            // How many corners lie beside the left side, where the skipping
            // pass leaves ends out: to know that it does.
            let beside = |q: DVec2| (q.x < lo.x && q.y > lo.y && q.y < hi.y) as usize;
            left_out += edges.iter().map(|e| beside(e.a)).sum::<usize>();
            for _ in 0..20 {
                let q = DVec2::new(rng.gen_range(lo.x..hi.x), rng.gen_range(lo.y..hi.y));
                let before = winding_by_angles(&edges, q).round() as i32;
                assert_eq!(winding_number(&all, q), before, "case {case}");
            }
        }
        assert!(left_out > 100, "{left_out}");
    }

    #[test]
    fn edges_that_leave_an_end_without_its_partner_are_clamped_with_every_end() {
        // A square beside the left side whose last edge ends inside the
        // box instead of at its first corner: that corner's end on the
        // side has no partner, so leaving it out would open the side's
        // chain. Clamping then keeps every end.
        let (lo, hi) = (DVec2::new(-1.0, -1.0), DVec2::new(1.0, 1.0));
        let corners = [
            DVec2::new(-3.0, -0.5),
            DVec2::new(-2.0, -0.5),
            DVec2::new(-2.0, 0.5),
            DVec2::new(-3.0, 0.5),
        ];
        let mut edges: Vec<Segment2> = (0..4)
            .map(|i| Segment2 {
                a: corners[i],
                b: corners[(i + 1) % 4],
            })
            .collect();
        edges[3].b = DVec2::new(-0.5, -0.5);
        let mut ends = Default::default();
        let all = clamp_edges_with(&edges, lo, hi, &mut ends, false);
        let skipping = clamp_edges_with(&edges, lo, hi, &mut ends, true);
        assert_eq!(segment_bits(all), segment_bits(skipping));
    }

    /// The segments' coordinates as bits, sorted; −0 as 0 (which of the
    /// two a side's chain starts at depends on the ends that lie there).
    fn segment_bits(mut edges: Vec<Segment2>) -> Vec<[u64; 4]> {
        let key = |e: &Segment2| [e.a.x, e.a.y, e.b.x, e.b.y].map(|x| (x + 0.0).to_bits());
        edges.sort_by_key(key);
        edges.iter().map(key).collect()
    }

    #[test]
    fn a_chain_on_a_line_adds_up() {
        // Forward over [0, 2], back over [1, 3], forward again over [1, 2].
        let ends = |pieces: &[(f64, f64)]| -> Vec<(f64, i32)> {
            pieces
                .iter()
                .flat_map(|&(s, t)| [(s, 1), (t, -1)])
                .collect()
        };
        let net = net_chain(&mut ends(&[(0.0, 2.0), (3.0, 1.0), (1.0, 2.0)]));
        assert_eq!(net, vec![(0.0, 2.0, 1), (2.0, 3.0, -1)]);
        // Runs that cancel leave nothing.
        assert!(net_chain(&mut ends(&[(0.0, 1.0), (1.0, 0.0)])).is_empty());
    }
}
