//! Shadows: which part of each light a shading point sees.
//!
//! * [`ShadowMode::Exact`]: the visible part of the light, by the kernel's
//!   exact visibility step ([`arealight::visible_region`]): candidate occluders
//!   from a BVH query against the shadow pyramid, clipped, projected and
//!   subtracted from the light by an exact boolean; D and S over what is
//!   left. No noise.
//! * [`ShadowMode::Rays`]: the usual baseline, N stratified solid-angle
//!   samples per light with a shadow ray each (as `mc:N`).
//! * [`ShadowMode::Ratio`]: the ratio estimator of Heitz, Hill & McGuire
//!   2018: the analytic unshadowed D and S times the shadow-ray estimate of
//!   the visible fraction, each weighted by its own integrand.
//!
//! What casts shadows: every triangle of every mesh (quads, boxes,
//! polygons, OBJ meshes, tessellated Bézier patches). Lights do not
//! occlude: they are not in the shadow BVH. A shading point never shadows
//! itself through its own triangle, and triangles whose plane passes
//! through it (its flat neighbours) are seen edge-on and dropped. A closed,
//! consistently oriented part of a welded mesh bounds a solid: for a point
//! outside its box only the triangles whose outward side faces the point
//! are candidates (a segment entering the solid crosses one of them); open
//! meshes (Newell's teapot) keep both sides. Smooth
//! (interpolated-normal) surfaces are shadowed as their flat triangles
//! are: near the terminator of a coarse tessellation, neighbouring
//! triangles can hide light that the shading normal still sees, which
//! darkens the terminator slightly along the triangle edges.

use std::fmt;
use std::str::FromStr;
use std::time::Duration;

use arealight::{seen_edge_on, HalfSpace, Occluder, OccluderSet};
use glam::{DVec3, UVec2, Vec3A};
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::cwbvh::node::{extract_byte64, CwBvhNode};
use obvhs::cwbvh::CwBvh;
use obvhs::ray::Ray;
use obvhs::triangle::Triangle;
use obvhs::BvhBuildParams;

use crate::error::RenderError;
use crate::scene::Scene;
use crate::watertight::WatertightRay;

/// How shadows are computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ShadowMode {
    /// No shadows: every light reaches every point (the paper's model).
    None,
    /// Exact, noise-free: the visible part of each light, integrated.
    #[default]
    Exact,
    /// N stratified solid-angle samples per light and point, each with a
    /// shadow ray (Monte Carlo for D, S and visibility together).
    Rays {
        /// N ≥ 1.
        samples: u32,
        /// Seed of the per-point generators (as for `mc:N:SEED`).
        seed: u64,
    },
    /// Heitz, Hill & McGuire 2018: analytic unshadowed D and S times the
    /// ratio of shadowed to unshadowed estimates from N samples.
    Ratio {
        /// N ≥ 1.
        samples: u32,
        /// Seed of the per-point generators.
        seed: u64,
    },
}

impl ShadowMode {
    /// Whether occluders are needed at all.
    pub fn casts(&self) -> bool {
        !matches!(self, ShadowMode::None)
    }
}

impl fmt::Display for ShadowMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ShadowMode::None => write!(f, "none"),
            ShadowMode::Exact => write!(f, "exact"),
            ShadowMode::Rays { samples, seed: 0 } => write!(f, "rays:{samples}"),
            ShadowMode::Rays { samples, seed } => write!(f, "rays:{samples}:{seed}"),
            ShadowMode::Ratio { samples, seed: 0 } => write!(f, "ratio:{samples}"),
            ShadowMode::Ratio { samples, seed } => write!(f, "ratio:{samples}:{seed}"),
        }
    }
}

impl FromStr for ShadowMode {
    type Err = String;

    /// `"exact"`, `"none"`, `"rays:N[:SEED]"` or `"ratio:N[:SEED]"` with
    /// N ≥ 1 (seed 0 when not given).
    fn from_str(text: &str) -> Result<Self, String> {
        let parameters = |rest: &str, mode: &str| -> Result<(u32, u64), String> {
            let (n, seed) = match rest.split_once(':') {
                Some((n, seed)) => (n, Some(seed)),
                None => (rest, None),
            };
            let samples = match n.parse::<u32>() {
                Ok(0) => Err(format!(
                    "`{text}`: the number of shadow rays must be at least 1"
                )),
                Ok(n) => Ok(n),
                Err(_) => Err(format!(
                    "`{text}`: the number of shadow rays N in `{mode}:N` must be a positive integer"
                )),
            }?;
            let seed = match seed {
                None => 0,
                Some(seed) => seed.parse::<u64>().map_err(|_| {
                    format!("`{text}`: the seed in `{mode}:N:SEED` must be a non-negative integer")
                })?,
            };
            Ok((samples, seed))
        };
        match text.split_once(':') {
            None if text == "exact" => Ok(ShadowMode::Exact),
            None if text == "none" => Ok(ShadowMode::None),
            Some(("rays", rest)) => {
                let (samples, seed) = parameters(rest, "rays")?;
                Ok(ShadowMode::Rays { samples, seed })
            }
            Some(("ratio", rest)) => {
                let (samples, seed) = parameters(rest, "ratio")?;
                Ok(ShadowMode::Ratio { samples, seed })
            }
            _ => Err(format!(
                "unknown shadow mode `{text}`: expected \"exact\", \"none\", \"rays:N\" or \"ratio:N\""
            )),
        }
    }
}

/// One triangle that casts shadows.
#[derive(Debug, Clone, Copy)]
struct Caster {
    /// Welded corners (shared edges agree bit for bit).
    corners: [DVec3; 3],
    /// Casters across each edge (global ids).
    neighbours: [Option<u32>; 3],
    /// The solid it bounds, an index into `ShadowCasters::solids`.
    solid: Option<u32>,
}

/// A connected part of a welded mesh that is closed (every edge shared by
/// exactly two of its triangles, running it opposite ways) and so bounds a
/// solid. Seen from a point outside it, a segment that meets the solid
/// first crosses a triangle whose outward side faces the point: only those
/// can hide light, and the others are culled.
#[derive(Debug, Clone, Copy)]
struct Solid {
    /// Its box, enlarged by [`SOLID_BOX_MARGIN`]: a point outside it is
    /// outside the solid.
    lo: DVec3,
    hi: DVec3,
    /// +1 when the triangles' corner order (right-handed) points out of
    /// the solid (positive enclosed volume), −1 when it points in.
    outward: f64,
}

/// Boxes of solids are enlarged by this fraction of their diagonal, so that
/// a point on a face (a floor under a box) does not count as outside.
const SOLID_BOX_MARGIN: f64 = 1e-9;

/// A closed part whose enclosed volume is below this fraction of its box's
/// diagonal cubed is flat or inside out in places: no culling.
const MIN_SOLID_VOLUME: f64 = 1e-9;

/// Every mesh triangle that casts shadows, with adjacency, and a BVH over
/// them for pyramid and shadow-ray queries.
#[derive(Debug, Clone)]
pub struct ShadowCasters {
    casters: Vec<Caster>,
    /// The same triangles, prepared once for the visibility step (indexed
    /// by global id).
    set: OccluderSet,
    /// First global id of each mesh's triangles.
    first: Vec<u32>,
    bvh: Option<CwBvh>,
    /// f32 corners in BVH primitive order.
    primitives: Vec<[Vec3A; 3]>,
    /// Global id of each BVH primitive.
    ids: Vec<u32>,
    /// f32 corners by global id (the same values as `primitives`), for
    /// filtering a list of ids with the BVH's own leaf test.
    by_id: Vec<[Vec3A; 3]>,
    /// Padding of the f32 pyramid test: rounding of `m·x` at the scene's size.
    pad: f32,
    /// Shadow rays start this far along their direction (scene-relative).
    ray_start: f32,
    /// The same in f64: how near P a coincident triangle's plane passes
    /// ([`COINCIDENT_ANGLE`]).
    coincident: f64,
    /// The closed parts of the meshes.
    solids: Vec<Solid>,
    /// Each caster's solid by global id ([`NO_SOLID`] for none): the
    /// per-candidate culling test reads this first, not the whole caster.
    solid_of: Vec<u32>,
}

/// A caster that bounds no solid, in [`ShadowCasters::solid_of`].
const NO_SOLID: u32 = u32::MAX;

/// Ids per run of a [`Chunked`] list.
const CHUNK: usize = 16;

/// A tile's candidate ids, in BVH order (so neighbouring ids lie close),
/// with the f32 bounding box of each run of 16 (`CHUNK`) of them.
#[derive(Debug, Clone, Default)]
pub struct Chunked {
    ids: Vec<u32>,
    /// What [`ShadowCasters::candidates_among`] gives for each id: the id
    /// itself, or its index in a tile's own set.
    tags: Vec<u32>,
    boxes: Vec<(Vec3A, Vec3A)>,
}

impl Chunked {
    /// The ids.
    pub fn ids(&self) -> &[u32] {
        &self.ids
    }
}

/// Marks a caster that is not in the list being renumbered.
const NOT_LISTED: u32 = u32::MAX;

thread_local! {
    /// Per-thread map from caster id to its position in a candidate list
    /// (all [`NOT_LISTED`] between calls).
    static LOCAL_INDEX: std::cell::RefCell<Vec<u32>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Padding of the BVH's plane tests, relative to the scene's extent: f32
/// boxes and plane products carry ~1e-7 relative error; the exact clip
/// follows, so padding only costs a few extra candidates.
const PLANE_PAD: f64 = 1e-5;

/// Shadow rays ignore hits closer than this fraction of the scene's extent
/// (f32 rounding of the hit point on its own surface).
const RAY_START: f64 = 1e-6;

/// Relative rounding of an f32 hit distance near a shadow ray's end (f32
/// carries ~6e-8; the hit point's own rounding adds as much again): hits
/// within this fraction of the end are placed again in f64
/// ([`ShadowCasters::occluded`]), so that a triangle lying in the light's
/// plane (a ceiling the light is set into) does not block it, and one just
/// in front of the light does.
const RAY_END_ROUNDING: f64 = 1e-5;

/// The same for the f32 rounding of the coordinates themselves, relative to
/// their magnitude at the ray's ends: it moves a triangle's f32 plane, and
/// the ray's f32 origin, by ~6e-8 of the coordinates whatever the ray's
/// length, which far from the origin (a wall point beside a ceiling light,
/// thousands of ray lengths away) exceeds [`RAY_END_ROUNDING`] of the ray.
/// The window placed again in f64 is the wider of the two.
const RAY_END_COORD_ROUNDING: f64 = 1e-5;

/// A triangle parallel to the receiver's, to this angle (radians), whose
/// plane passes within [`RAY_START`] of the scene's extent of P is a
/// coincident surface (a face duplicated, two boxes sharing a face): the
/// f32 hit point lies a hair in front of it or behind it by rounding, and
/// behind it, it would hide the whole light. It is passed over, as shadow
/// rays pass over hits closer than their start. Duplicates share their
/// plane to rounding (~1e-16); a smooth surface's neighbouring triangles
/// meet at far larger angles than this unless tessellated beyond any use.
const COINCIDENT_ANGLE: f64 = 1e-6;

impl ShadowCasters {
    /// Welds every mesh (see [`crate::mesh::Mesh::adjacency`]) and builds
    /// the BVH over all their triangles. A mesh that cannot be welded is a
    /// [`RenderError::Weld`].
    pub fn build(scene: &Scene) -> Result<Self, RenderError> {
        let mut casters = Vec::with_capacity(scene.triangle_count());
        let mut first = Vec::with_capacity(scene.meshes.len());
        for mesh in &scene.meshes {
            let base = casters.len() as u32;
            first.push(base);
            let adjacency = mesh
                .adjacency(std::path::Path::new(&mesh.name))
                .map_err(|error| RenderError::Weld {
                    mesh: mesh.name.clone(),
                    error: Box::new(error),
                })?;
            for (t, triangle) in mesh.triangles.iter().enumerate() {
                casters.push(Caster {
                    corners: triangle.map(|i| adjacency.welded[i as usize]),
                    neighbours: adjacency.neighbours[t].map(|n| n.map(|n| n + base)),
                    solid: None,
                });
            }
        }
        let lo = casters
            .iter()
            .flat_map(|c| c.corners)
            .fold(DVec3::INFINITY, DVec3::min);
        let hi = casters
            .iter()
            .flat_map(|c| c.corners)
            .fold(DVec3::NEG_INFINITY, DVec3::max);
        let extent = if casters.is_empty() {
            1.0
        } else {
            (hi - lo).length().max(lo.abs().max(hi.abs()).max_element())
        };
        let to_f32 = |v: DVec3| Vec3A::new(v.x as f32, v.y as f32, v.z as f32);
        let triangles: Vec<Triangle> = casters
            .iter()
            .map(|c| {
                let [v0, v1, v2] = c.corners.map(to_f32);
                Triangle { v0, v1, v2 }
            })
            .collect();
        let (bvh, primitives, ids) = if triangles.is_empty() {
            (None, Vec::new(), Vec::new())
        } else {
            let bvh = build_cwbvh_from_tris(
                &triangles,
                BvhBuildParams::fast_build(),
                &mut Duration::default(),
            );
            let ids: Vec<u32> = bvh.primitive_indices.clone();
            let primitives = ids
                .iter()
                .map(|&i| {
                    let t = &triangles[i as usize];
                    [t.v0, t.v1, t.v2]
                })
                .collect();
            (Some(bvh), primitives, ids)
        };
        let solids = find_solids(&mut casters);
        let solid_of = casters
            .iter()
            .map(|c| c.solid.unwrap_or(NO_SOLID))
            .collect();
        let occluders: Vec<Occluder> = casters
            .iter()
            .map(|c| Occluder {
                vertices: c.corners,
                neighbours: c.neighbours,
            })
            .collect();
        let set = OccluderSet::new(&occluders).map_err(RenderError::Occluders)?;
        let by_id = triangles.iter().map(|t| [t.v0, t.v1, t.v2]).collect();
        Ok(Self {
            set,
            solids,
            solid_of,
            by_id,
            casters,
            first,
            bvh,
            primitives,
            ids,
            pad: (PLANE_PAD * extent) as f32,
            ray_start: (RAY_START * extent) as f32,
            coincident: RAY_START * extent,
        })
    }

    /// Global id of triangle `triangle` of mesh `mesh`.
    pub fn id(&self, mesh: usize, triangle: usize) -> u32 {
        self.first[mesh] + triangle as u32
    }

    /// Appends to `out` the ids of every triangle that may meet the convex
    /// volume `planes` (conservative: f32 boxes, padded planes), except
    /// `skip`, the triangles seen edge-on from `apex` (the receiver's flat
    /// neighbours, which hide nothing) and the back faces of closed mesh
    /// parts culled for it, in the BVH's order (the same for every call).
    pub fn candidates(
        &self,
        planes: &[HalfSpace],
        apex: DVec3,
        skip: Option<u32>,
        out: &mut Vec<u32>,
    ) {
        out.clear();
        self.query(planes, |id| {
            if Some(id) != skip && !self.hides_nothing_from(id, apex, skip) {
                out.push(id);
            }
        });
    }

    /// [`ShadowCasters::candidates`] taken from `among` (ids in BVH order,
    /// found by [`ShadowCasters::volume_candidates`] for a volume that
    /// contains `planes`'s, less triangles seen edge-on from every point of
    /// the tile) instead of a BVH query: the same leaf test on each, so the
    /// same ids in the same order, except that triangles seen edge-on from
    /// `apex` are left in. The visibility step drops those with the same
    /// test on every candidate, so the visible region is the same and each
    /// candidate is tested once.
    ///
    /// A run of ids whose box lies outside one plane is skipped, and one
    /// whose box lies inside every plane is taken without testing each:
    /// f32 rounding is monotone, so the box's verdict is each triangle's.
    pub fn candidates_among(
        &self,
        planes: &[HalfSpace],
        apex: DVec3,
        skip: Option<u32>,
        among: &Chunked,
        out: &mut Vec<u32>,
    ) {
        out.clear();
        let planes = self.padded(planes);
        let keep = |id: u32| Some(id) != skip && !self.passed_over(id, apex, skip);
        let runs = among.ids.chunks(CHUNK).zip(among.tags.chunks(CHUNK));
        for ((run, tags), &(lo, hi)) in runs.zip(&among.boxes) {
            let pairs = run.iter().copied().zip(tags.iter().copied());
            let (mut inside, mut outside) = (true, false);
            for &(m, d) in &planes {
                // The box's corners farthest and nearest along m.
                let far = Vec3A::select(m.cmpgt(Vec3A::ZERO), hi, lo);
                let near = Vec3A::select(m.cmpgt(Vec3A::ZERO), lo, hi);
                outside |= m.dot(far) + d < 0.0;
                inside &= m.dot(near) + d >= 0.0;
            }
            match (outside, inside) {
                (true, _) => {}
                (false, true) => out.extend(pairs.filter(|&(id, _)| keep(id)).map(|(_, tag)| tag)),
                (false, false) => out.extend(
                    pairs
                        .filter(|&(id, _)| !misses(&planes, &self.by_id[id as usize]) && keep(id))
                        .map(|(_, tag)| tag),
                ),
            }
        }
    }

    /// `ids` (in BVH order) with the f32 box of each run of 16,
    /// tagged with themselves (see [`Chunked`]).
    pub fn chunked(&self, ids: Vec<u32>) -> Chunked {
        let tags = ids.clone();
        self.chunked_as(ids, tags)
    }

    /// [`ShadowCasters::chunked`] with `tags[i]` given for `ids[i]`.
    pub fn chunked_as(&self, ids: Vec<u32>, tags: Vec<u32>) -> Chunked {
        let boxes = ids
            .chunks(CHUNK)
            .map(|run| {
                run.iter()
                    .flat_map(|&id| self.by_id[id as usize])
                    .fold((Vec3A::INFINITY, Vec3A::NEG_INFINITY), |(lo, hi), x| {
                        (lo.min(x), hi.max(x))
                    })
            })
            .collect();
        Chunked { ids, tags, boxes }
    }

    /// The ids of every triangle that may meet the convex volume `planes`
    /// (as [`ShadowCasters::candidates`], with no apex or receiver to
    /// leave out: for a volume shared by a tile of points), in the BVH's
    /// order.
    pub fn volume_candidates(&self, planes: &[HalfSpace], out: &mut Vec<u32>) {
        out.clear();
        self.query(planes, |id| out.push(id));
    }

    /// Whether every triangle of `ids` is `skip` or seen edge-on from
    /// `apex` or a back face culled for it: then a point whose shadow
    /// pyramid lies in the volume that found `ids` has no candidate at all.
    pub fn hide_nothing(&self, ids: &[u32], apex: DVec3, skip: Option<u32>) -> bool {
        ids.iter()
            .all(|&id| Some(id) == skip || self.hides_nothing_from(id, apex, skip))
    }

    /// Whether caster `id` is seen edge-on from `apex`, or is a back face
    /// of a solid that `apex` is outside of (see [`Solid`]).
    fn hides_nothing_from(&self, id: u32, apex: DVec3, receiver: Option<u32>) -> bool {
        seen_edge_on(&self.casters[id as usize].corners, apex)
            || self.passed_over(id, apex, receiver)
    }

    /// Whether caster `id` is culled for `apex` or coincident with the
    /// `receiver` there: left out of P's candidates.
    fn passed_over(&self, id: u32, apex: DVec3, receiver: Option<u32>) -> bool {
        self.culled(id, apex, receiver) || receiver.is_some_and(|r| self.coincident(id, apex, r))
    }

    /// Whether caster `id` is coincident with the `receiver`'s triangle at
    /// `apex` ([`COINCIDENT_ANGLE`]): its plane passes within the rays'
    /// start of `apex` and is parallel to the receiver's.
    fn coincident(&self, id: u32, apex: DVec3, receiver: u32) -> bool {
        let n = self.set.normal(id);
        // |n·(P − a)| ≤ δ·|n|, squared to spare the root.
        let d = n.dot(apex - self.set.vertices(id)[0]);
        if d * d > self.coincident * self.coincident * n.length_squared() {
            return false;
        }
        // |n × n_r| ≤ angle·|n|·|n_r|: parallel, facing either way.
        let m = self.set.normal(receiver);
        let sine2 = COINCIDENT_ANGLE * COINCIDENT_ANGLE;
        n.cross(m).length_squared() <= sine2 * n.length_squared() * m.length_squared()
    }

    /// Whether caster `id` is a back face of a solid that `apex` is outside
    /// of (see [`Solid`]), on another solid than the `receiver`'s.
    ///
    /// A point on a solid's own surface is never outside it in this sense:
    /// a segment from it into the solid enters through the receiver's own
    /// triangle, which is skipped, so the back faces it then meets must
    /// stay. With interpolated normals such segments reach the light (the
    /// horizon is the shading normal's, not the face's), and the f32 hit
    /// point can lie just outside the solid's box.
    fn culled(&self, id: u32, apex: DVec3, receiver: Option<u32>) -> bool {
        let index = self.solid_of[id as usize];
        if index == NO_SOLID || receiver.is_some_and(|r| self.solid_of[r as usize] == index) {
            return false;
        }
        let solid = &self.solids[index as usize];
        let inside_box = apex.cmpge(solid.lo).all() && apex.cmple(solid.hi).all();
        !inside_box && solid.outward * self.set.facing(id, apex) < 0.0
    }

    /// Splits a tile's candidate `ids` (in BVH order) into the band, which
    /// each point of the tile filters and projects, and the rim: the
    /// candidates interior for every point ([`arealight::interior_occluders`]
    /// for the light group `lights`) next to a band triangle, both as
    /// positions in `ids` (indices into `tile`, the set of `ids`). Back
    /// faces of solids, which points outside the solid cull, are never
    /// interior.
    pub fn split_interior(
        &self,
        lights: &[&arealight::Region],
        points: &[arealight::ShadingPoint],
        ids: &[u32],
        tile: &OccluderSet,
    ) -> (Vec<u32>, Vec<u32>) {
        let all: Vec<u32> = (0..ids.len() as u32).collect();
        let Ok(mut interior) = arealight::interior_occluders(lights, points, tile, &all) else {
            return (all, Vec::new());
        };
        let Some(probe) = points.first().map(|p| p.position()) else {
            return (all, Vec::new());
        };
        for (t, &id) in ids.iter().enumerate() {
            let caster = &self.casters[id as usize];
            if let (true, Some(solid)) = (interior[t], caster.solid) {
                // Interior triangles face every point of the tile one way.
                let [a, b, c] = caster.corners;
                let outward = self.solids[solid as usize].outward;
                interior[t] = outward * (b - a).cross(c - a).dot(probe - a) > 0.0;
            }
        }
        // The rim: interior triangles with a band neighbour (every
        // neighbour of an interior triangle is in the list).
        let rim: Vec<u32> = self.with_positions(ids, |local| {
            let inner =
                |j: u32| local[j as usize] != NOT_LISTED && interior[local[j as usize] as usize];
            (0..ids.len())
                .filter(|&t| {
                    interior[t]
                        && self.casters[ids[t] as usize]
                            .neighbours
                            .iter()
                            .any(|n| n.is_some_and(|j| !inner(j)))
                })
                .map(|t| t as u32)
                .collect()
        });
        let band = (0..ids.len())
            .filter(|&t| !interior[t])
            .map(|t| t as u32)
            .collect();
        (band, rim)
    }

    /// The scene's triangles as an [`OccluderSet`], indexed by global id.
    pub fn set(&self) -> &OccluderSet {
        &self.set
    }

    /// Whether caster `id` is seen edge-on from every point of `points`
    /// (it hides nothing from any of them).
    pub fn edge_on_from_all(&self, id: u32, points: &[DVec3]) -> bool {
        let corners = &self.casters[id as usize].corners;
        points.iter().all(|&p| seen_edge_on(corners, p))
    }

    /// Calls `found` with the id of every triangle not wholly outside one
    /// of the padded `planes`, in BVH order.
    fn query(&self, planes: &[HalfSpace], mut found: impl FnMut(u32)) {
        let Some(bvh) = &self.bvh else {
            return;
        };
        let planes = self.padded(planes);
        let outside = |lo: Vec3A, hi: Vec3A| {
            planes.iter().any(|&(m, c)| {
                // The box corner farthest along m.
                let far = Vec3A::select(m.cmpgt(Vec3A::ZERO), hi, lo);
                m.dot(far) + c < 0.0
            })
        };
        let mut state = bvh.new_traversal(Vec3A::ONE);
        let mut node: &CwBvhNode;
        obvhs::traverse!(
            bvh,
            node,
            state,
            child_mask(node, state.oct_inv4, &outside),
            {
                let primitive = state.primitive_id as usize;
                if !misses(&planes, &self.primitives[primitive]) {
                    found(self.ids[primitive]);
                }
            }
        );
    }

    /// The planes in f32, each moved out by the padding.
    fn padded(&self, planes: &[HalfSpace]) -> PaddedPlanes {
        planes
            .iter()
            .map(|p| {
                let n = p.normal;
                (
                    Vec3A::new(n.x as f32, n.y as f32, n.z as f32),
                    p.offset as f32 + self.pad,
                )
            })
            .collect()
    }

    /// The occluders for the candidate ids (distinct), their
    /// neighbours renumbered into the list.
    pub fn occluders(&self, ids: &[u32], out: &mut Vec<Occluder>) {
        out.clear();
        self.with_positions(ids, |local| {
            out.extend(ids.iter().map(|&id| {
                let caster = &self.casters[id as usize];
                let renumber =
                    |n: Option<u32>| n.map(|n| local[n as usize]).filter(|&i| i != NOT_LISTED);
                Occluder {
                    vertices: caster.corners,
                    neighbours: caster.neighbours.map(renumber),
                }
            }));
        });
    }

    /// Runs `f` with this thread's map from caster id to its position in
    /// `ids` (distinct), [`NOT_LISTED`] for the casters not in it; the map
    /// is all [`NOT_LISTED`] again afterwards.
    fn with_positions<R>(&self, ids: &[u32], f: impl FnOnce(&[u32]) -> R) -> R {
        LOCAL_INDEX.with(|local| {
            let local = &mut *local.borrow_mut();
            if local.len() < self.casters.len() {
                local.resize(self.casters.len(), NOT_LISTED);
            }
            for (i, &id) in ids.iter().enumerate() {
                local[id as usize] = i as u32;
            }
            let result = f(local);
            for &id in ids {
                local[id as usize] = NOT_LISTED;
            }
            result
        })
    }

    /// Whether any caster other than `skip` blocks the segment from
    /// `origin` along the unit `direction` to distance `distance` (to a
    /// light's surface). A triangle blocks it only in front of the end by
    /// more than [`arealight::ON_LIGHT_PLANE`] of `distance`, as exact
    /// shadows drop what lies on a light's plane: a hit within
    /// [`RAY_END_ROUNDING`] of the end, or [`RAY_END_COORD_ROUNDING`] of
    /// the ends' coordinates, where the f32 distance cannot tell, is placed
    /// again in f64 on the triangle's own plane.
    pub fn occluded(
        &self,
        origin: DVec3,
        direction: DVec3,
        distance: f64,
        skip: Option<u32>,
    ) -> bool {
        let Some(bvh) = &self.bvh else {
            return false;
        };
        let to_f32 = |v: DVec3| Vec3A::new(v.x as f32, v.y as f32, v.z as f32);
        let (o, d) = (to_f32(origin), to_f32(direction));
        // The end's window: rounding of the distance or of the coordinates.
        let end = origin + distance * direction;
        let magnitude = origin.abs().max(end.abs()).max_element();
        let window = (RAY_END_ROUNDING * distance).max(RAY_END_COORD_ROUNDING * magnitude);
        let t_max = (distance + window) as f32;
        let t_sure = (distance - window) as f32;
        // In front of the end, placed in f64 on the triangle's plane.
        let in_front = |id: u32| {
            let [a, b, c] = self.casters[id as usize].corners;
            let normal = (b - a).cross(c - a);
            let t = normal.dot(a - origin) / normal.dot(direction);
            t < distance * (1.0 - arealight::ON_LIGHT_PLANE)
        };
        let ray = Ray::new(o, d, 0.0, t_max);
        let test = WatertightRay::new(o, d);
        let mut state = bvh.new_traversal(d);
        let mut node: &CwBvhNode;
        let mut hit = false;
        obvhs::traverse!(
            bvh,
            node,
            state,
            node.intersect_ray(&ray, state.oct_inv4),
            {
                let primitive = state.primitive_id as usize;
                let id = self.ids[primitive];
                if Some(id) != skip {
                    let [a, b, c] = self.primitives[primitive];
                    if let Some(h) = test.intersect(a, b, c, t_max) {
                        if h.t > self.ray_start && (h.t < t_sure || in_front(id)) {
                            hit = true;
                            break;
                        }
                    }
                }
            }
        );
        hit
    }
}

/// Planes `m·x + c ≥ 0` in f32, padded ([`ShadowCasters::padded`]).
type PaddedPlanes = smallvec::SmallVec<[(Vec3A, f32); 12]>;

/// The leaf test of the pyramid queries: whether the triangle's corners
/// all lie outside one of the padded `planes`.
#[inline]
fn misses(planes: &PaddedPlanes, [a, b, c]: &[Vec3A; 3]) -> bool {
    planes
        .iter()
        .any(|&(m, d)| m.dot(*a) + d < 0.0 && m.dot(*b) + d < 0.0 && m.dot(*c) + d < 0.0)
}

/// Marks the casters that bound solids (closed, consistently oriented
/// connected parts, see [`Solid`]) and returns the solids.
fn find_solids(casters: &mut [Caster]) -> Vec<Solid> {
    let mut solids = Vec::new();
    let mut seen = vec![false; casters.len()];
    for start in 0..casters.len() {
        if seen[start] {
            continue;
        }
        // The connected part of `start`, by its links.
        let mut part = vec![start as u32];
        seen[start] = true;
        let mut next = 0;
        while next < part.len() {
            let t = part[next] as usize;
            next += 1;
            for j in casters[t].neighbours.into_iter().flatten() {
                if !std::mem::replace(&mut seen[j as usize], true) {
                    part.push(j);
                }
            }
        }
        if let Some(solid) = solid_of(casters, &part) {
            let index = solids.len() as u32;
            solids.push(solid);
            for &t in &part {
                casters[t as usize].solid = Some(index);
            }
        }
    }
    solids
}

/// The solid that the connected `part` bounds, `None` when it is open, not
/// consistently oriented or encloses (almost) no volume.
fn solid_of(casters: &[Caster], part: &[u32]) -> Option<Solid> {
    let runs_back = |t: &Caster, k: usize, j: u32| {
        let (a, b) = (t.corners[k], t.corners[(k + 1) % 3]);
        let other = &casters[j as usize].corners;
        (0..3).any(|e| other[e] == b && other[(e + 1) % 3] == a)
    };
    for &t in part {
        let caster = &casters[t as usize];
        for k in 0..3 {
            match caster.neighbours[k] {
                Some(j) if runs_back(caster, k, j) => {}
                _ => return None,
            }
        }
    }
    let corners = || part.iter().flat_map(|&t| casters[t as usize].corners);
    let lo = corners().fold(DVec3::INFINITY, DVec3::min);
    let hi = corners().fold(DVec3::NEG_INFINITY, DVec3::max);
    // Enclosed volume (divergence theorem), about the box's centre.
    let o = 0.5 * (lo + hi);
    let volume: f64 = part
        .iter()
        .map(|&t| {
            let [a, b, c] = casters[t as usize].corners.map(|x| x - o);
            a.dot(b.cross(c)) / 6.0
        })
        .sum();
    let diagonal = (hi - lo).length();
    let enough = volume.abs() > MIN_SOLID_VOLUME * diagonal.powi(3);
    if !enough || !volume.is_finite() {
        return None;
    }
    let margin = DVec3::splat(SOLID_BOX_MARGIN * diagonal);
    Some(Solid {
        lo: lo - margin,
        hi: hi + margin,
        outward: volume.signum(),
    })
}

/// The node's child mask for the children whose boxes are not wholly
/// outside (modelled on obvhs's `CwBvhNode::intersect_aabb`).
#[inline]
fn child_mask(node: &CwBvhNode, oct_inv4: u32, outside: &impl Fn(Vec3A, Vec3A) -> bool) -> u32 {
    let (child_bits8, bit_index8) = node.get_child_and_index_bits(oct_inv4);
    let mut hit_mask = 0;
    for child in 0..8 {
        let child_bits = extract_byte64(child_bits8, child);
        if child_bits == 0 {
            continue;
        }
        let aabb = node.child_aabb(child);
        if !outside(aabb.min, aabb.max) {
            hit_mask |= child_bits << extract_byte64(bit_index8, child);
        }
    }
    hit_mask
}

#[cfg(test)]
mod tests {
    use super::*;

    fn casters(triangles: &[[DVec3; 3]]) -> Vec<Caster> {
        arealight::weld_triangles(triangles)
            .unwrap()
            .into_iter()
            .map(|o| Caster {
                corners: o.vertices,
                neighbours: o.neighbours,
                solid: None,
            })
            .collect()
    }

    /// The unit cube's 12 triangles, counter-clockwise seen from outside
    /// (`inward` reverses them), and an open lid-less copy.
    fn cube(inward: bool) -> Vec<[DVec3; 3]> {
        let v = |i: u32| DVec3::new(f64::from(i & 1), f64::from((i >> 1) & 1), f64::from(i >> 2));
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .map(|t| {
                let t = t.map(v);
                if inward {
                    [t[0], t[2], t[1]]
                } else {
                    t
                }
            })
            .collect()
    }

    #[test]
    fn closed_meshes_are_solids_and_open_ones_are_not() {
        for inward in [false, true] {
            let mut closed = casters(&cube(inward));
            let solids = find_solids(&mut closed);
            assert_eq!(solids.len(), 1);
            assert_eq!(solids[0].outward, if inward { -1.0 } else { 1.0 });
            assert!(closed.iter().all(|c| c.solid == Some(0)));
        }
        // Without its top (z = 1, triangles 2 and 3): open.
        let mut open = cube(false);
        open.drain(2..4);
        let mut open = casters(&open);
        assert!(find_solids(&mut open).is_empty());
        // One triangle turned the other way: not consistently oriented.
        let mut flipped = cube(false);
        flipped[5].swap(1, 2);
        assert!(find_solids(&mut casters(&flipped)).is_empty());
    }

    /// A light at height 2 above `shift` set into a ceiling (a quad in its
    /// plane), and small plates 2e-6 and 2e-4 below it (1e-6 and 1e-4 of
    /// the distance from the floor), x = −0.2 and 0.2 from the middle.
    fn ceiling_with_plates(shift: DVec3) -> ShadowCasters {
        let at = |x: f64, y: f64, z: f64| {
            let v = shift + DVec3::new(x, y, z);
            format!("[{}, {}, {}]", v.x, v.y, v.z)
        };
        let plate = |x: f64, below: f64| {
            format!(
                "[[objects]]\ntype = \"quad\"\nmaterial = \"grey\"\norigin = {}\n\
                 edge_u = [0.1, 0.0, 0.0]\nedge_v = [0.0, 0.0, -0.1]\n",
                at(x - 0.05, 2.0 - below, 0.05)
            )
        };
        let text = format!(
            "[camera]\nposition = {}\nlook_at = {}\nup = [0.0, 1.0, 0.0]\n\
             vertical_fov = 50.0\nresolution = [4, 4]\n\n[materials.grey]\ndiffuse = [0.5, 0.5, 0.5]\n\n\
             [[objects]]\ntype = \"quad\"\nmaterial = \"grey\"\norigin = {}\n\
             edge_u = [4.0, 0.0, 0.0]\nedge_v = [0.0, 0.0, -4.0]\n\n{}\n{}\n\
             [[lights]]\ntype = \"quad\"\nradiance = [1.0, 1.0, 1.0]\norigin = {}\n\
             edge_u = [1.0, 0.0, 0.0]\nedge_v = [0.0, 0.0, 1.0]\n",
            at(0.0, 1.0, 3.0),
            at(0.0, 1.0, 0.0),
            at(-2.0, 2.0, 2.0),
            plate(-0.2, 2e-6),
            plate(0.2, 2e-4),
            at(-0.5, 2.0, -0.5)
        );
        let scene = Scene::from_toml_str(&text, ".", "ceiling.toml").unwrap();
        ShadowCasters::build(&scene).unwrap()
    }

    /// Whether the rays up from height `start` under the two plates and
    /// between them reach the light's plane at height 2.
    fn rays_up(casters: &ShadowCasters, shift: DVec3, start: f64) -> [bool; 3] {
        [-0.2, 0.2, 0.0].map(|x| {
            let origin = shift + DVec3::new(x, start, 0.0);
            casters.occluded(origin, DVec3::Y, 2.0 - start, None)
        })
    }

    #[test]
    fn shadow_rays_stop_at_the_lights_plane_as_exact_shadows_do() {
        // Each plate blocks the ray to the light above it; the ceiling,
        // in the light's plane, blocks neither that nor the ray between.
        let casters = ceiling_with_plates(DVec3::ZERO);
        assert_eq!(rays_up(&casters, DVec3::ZERO, 0.0), [true, true, false]);
    }

    #[test]
    fn shadow_rays_far_from_the_origin_stop_at_the_lights_plane_too() {
        // The same, 3000 to 12,000 times the ray's length from the origin:
        // there f32 rounds the corners by ~1e-4 of the ray's length, so the
        // ceiling's f32 hit lies off the light's plane by that much, and
        // the plate 1e-6 below it shares its f32 plane.
        // Rays start at several heights, so that their ends and starts round
        // differently.
        for shift in [
            DVec3::new(0.0, 6000.3, 0.0),
            DVec3::new(-24_000.7, 12_000.1, 9000.0),
        ] {
            let casters = ceiling_with_plates(shift);
            for start in [0.0, 0.37, 0.6180339887, 1.1] {
                let seen = rays_up(&casters, shift, start);
                assert_eq!(seen, [true, true, false], "at {shift}, from {start}");
            }
        }
    }

    #[test]
    fn modes_parse_and_print() {
        for text in ["exact", "none", "rays:16", "ratio:4", "rays:8:3"] {
            let mode: ShadowMode = text.parse().unwrap();
            assert_eq!(mode.to_string(), text);
        }
        assert_eq!(
            "rays:64".parse::<ShadowMode>(),
            Ok(ShadowMode::Rays {
                samples: 64,
                seed: 0
            })
        );
    }

    #[test]
    fn bad_modes_are_explained() {
        let zero = "rays:0".parse::<ShadowMode>().unwrap_err();
        assert!(zero.contains("at least 1"), "{zero}");
        let unknown = "soft".parse::<ShadowMode>().unwrap_err();
        assert!(unknown.contains("unknown shadow mode `soft`"), "{unknown}");
        assert!("rays:x".parse::<ShadowMode>().is_err());
        assert!("ratio:-3".parse::<ShadowMode>().is_err());
        assert!("exact:3".parse::<ShadowMode>().is_err());
    }
}
