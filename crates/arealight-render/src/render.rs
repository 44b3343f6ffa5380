//! Primary visibility, shading with the exact kernel, and the film.
//!
//! For every pixel the camera casts one ray per sub-pixel sample (a
//! per-pixel scrambled Sobol' pattern, [`crate::sampling`]); at a surface hit the radiance toward the camera is
//! `Σ_lights L · (k_d R_d D + k_s R_s S)` (Tanaka–Takahashi 1991, eq. 9–11)
//! with D and S from [`arealight::Kernel`]; a hit on a light's front face
//! shows its radiance. The paper's model has no shadows (§4.6 leaves them
//! to future work); [`RenderSettings::shadows`] adds them
//! ([`crate::shadow`]): exact (D and S over the visible part of each light),
//! or shadow-ray baselines, for polygon and shape lights alike
//! (the `shape_shadow` module for the shapes). Each pixel is computed on its own and sums in a
//! fixed order, so the image does not depend on the number of threads.
//! With exact shadows the pixels go by 8 × 8 tiles whose points first share
//! a conservative candidate query: it spares points the queries that would
//! find nothing, and the others filter its list with their own pyramids
//! (the same leaf test, so the same candidates in the same order) instead
//! of querying the BVH; every pixel is still what [`Renderer::pixel`]
//! gives. Coplanar polygon lights share one shadow projection per point.

use std::rc::Rc;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use arealight::{
    coplanar_groups, shade_with_visibility, shared_shadow_volume, CoplanarPyramid, Kernel, Method,
    Region, Shading, ShadingPoint, Visibility,
};
use glam::{DVec3, Vec3A};
use rayon::prelude::*;
use smallvec::SmallVec;

use crate::accel::{Accel, Hit, Surface};
use crate::camera::Resolution;
use crate::error::RenderError;
use crate::light::Light;
use crate::material::Material;
use crate::sampling::PixelPattern;
use crate::scene::Scene;
use crate::shadow::{Chunked, ShadowCasters, ShadowMode};

/// Largest accepted samples per pixel.
pub const MAX_SPP: u32 = 4096;

/// How to render a scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderSettings {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Samples per pixel, on the per-pixel scrambled Sobol' pattern
    /// ([`crate::sampling`]).
    pub spp: u32,
    /// Worker threads; 0 uses every core.
    pub threads: usize,
    /// Method (and, for Chebyshev, tolerance) for the specular factor S.
    pub method: Method,
    /// Exposure in stops, applied when writing 8-bit images.
    pub exposure: f64,
    /// How shadows are computed.
    pub shadows: ShadowMode,
}

impl RenderSettings {
    /// The scene's own resolution and suggestions, the default method, all cores.
    pub fn for_scene(scene: &Scene) -> Self {
        Self {
            width: scene.resolution.width,
            height: scene.resolution.height,
            spp: scene.defaults.spp.unwrap_or(1),
            threads: 0,
            method: Method::default(),
            exposure: scene.defaults.exposure.unwrap_or(0.0),
            shadows: scene.defaults.shadows.unwrap_or_default(),
        }
    }

    fn validate(&self) -> Result<(), RenderError> {
        Resolution::new(self.width, self.height).map_err(|e| RenderError::Setting {
            setting: "width/height",
            reason: e.to_string(),
        })?;
        if !(1..=MAX_SPP).contains(&self.spp) {
            return Err(RenderError::Setting {
                setting: "spp",
                reason: format!(
                    "samples per pixel must be in 1..={MAX_SPP}, got {}",
                    self.spp
                ),
            });
        }
        if !self.exposure.is_finite() {
            return Err(RenderError::Setting {
                setting: "exposure",
                reason: format!("exposure must be finite, got {}", self.exposure),
            });
        }
        Ok(())
    }
}

/// Linear RGB radiance split into the model's terms.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Radiance {
    /// `Σ L k_d R_d D`.
    pub diffuse: DVec3,
    /// `Σ L k_s R_s S`.
    pub specular: DVec3,
    /// Radiance of a light seen directly.
    pub emission: DVec3,
}

impl Radiance {
    /// The total: diffuse + specular + emission.
    pub fn total(&self) -> DVec3 {
        self.diffuse + self.specular + self.emission
    }
}

/// A shading point found by a camera ray.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// The point P.
    pub position: DVec3,
    /// Unit shading normal N, on the viewer's side.
    pub normal: DVec3,
    /// Unit geometric normal of the triangle, on the viewer's side.
    pub geometric_normal: DVec3,
    /// Index into [`Scene::meshes`].
    pub mesh: usize,
    /// Index into [`Scene::materials`].
    pub material: usize,
    /// Index of the triangle in its mesh (it does not shadow the point).
    pub triangle: usize,
}

/// What a camera ray sees first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Visible {
    /// Nothing.
    Background,
    /// A light polygon; `front` when its emitting face is toward the camera.
    Light {
        /// Index into [`Scene::lights`].
        light: usize,
        /// Whether the emitting face is seen.
        front: bool,
    },
    /// A shape light; `front` when its emitting side is toward the camera.
    ShapeLight {
        /// Index into [`Scene::shape_lights`].
        light: usize,
        /// Whether the emitting side is seen.
        front: bool,
    },
    /// A surface.
    Surface(SurfacePoint),
}

/// A rendered image: linear RGB in f32, row by row from the top.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Total radiance per pixel.
    pub radiance: Vec<[f32; 3]>,
    /// The diffuse term per pixel.
    pub diffuse: Vec<[f32; 3]>,
    /// The specular term per pixel.
    pub specular: Vec<[f32; 3]>,
    /// Directly seen light per pixel.
    pub emission: Vec<[f32; 3]>,
}

impl Image {
    /// Index of pixel `(x, y)` in the buffers.
    pub fn index(&self, x: u32, y: u32) -> usize {
        y as usize * self.width as usize + x as usize
    }
}

/// Counts from one render.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RenderStats {
    /// Camera rays cast.
    pub rays: u64,
    /// Rays that hit a surface (shading points).
    pub shading_points: u64,
    /// Kernel evaluations (shading points × lights).
    pub evaluations: u64,
    /// Exact shadows: point–light pairs whose visible part needed the
    /// boolean (the light partly hidden; for a shape light, some piece).
    pub booleans: u64,
    /// Exact shadows: point–light pairs with the light wholly hidden.
    pub covered: u64,
}

impl RenderStats {
    /// Adds `other`'s counts to these.
    fn add(&mut self, other: &RenderStats) {
        self.rays += other.rays;
        self.shading_points += other.shading_points;
        self.evaluations += other.evaluations;
        self.booleans += other.booleans;
        self.covered += other.covered;
    }
}

/// An image and the counts that produced it.
#[derive(Debug, Clone, PartialEq)]
pub struct Rendering {
    /// The image.
    pub image: Image,
    /// Work done.
    pub stats: RenderStats,
}

/// One pixel's mean radiance and the work it took.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelValue {
    /// Mean over the pixel's samples.
    pub radiance: Radiance,
    /// Rays, shading points and kernel evaluations for this pixel.
    pub stats: RenderStats,
}

/// Rows finished so far, for progress display.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Progress {
    /// Rows done.
    pub rows_done: usize,
    /// Rows in the image.
    pub rows_total: usize,
}

/// A scene prepared for rendering: BVH, one kernel per distinct exponent.
#[derive(Debug)]
pub struct Renderer<'s> {
    scene: &'s Scene,
    settings: RenderSettings,
    accel: Accel,
    kernels: Vec<Kernel>,
    /// For each material, its kernel in `kernels` (`None` when `k_s = 0`
    /// and the method is analytic).
    material_kernel: Vec<Option<usize>>,
    /// Occluders, when the shadow mode needs them.
    casters: Option<ShadowCasters>,
    /// The polygon lights grouped by plane ([`coplanar_groups`]): exact
    /// shadows project the occluders once per group and point.
    light_groups: Vec<Vec<usize>>,
}

/// Side, in pixels, of the square tiles whose shading points share one
/// conservative candidate query per light group (exact shadows).
const TILE: u32 = 8;

/// Side, in pixels, of the quarters of a tile that each find their own
/// interior triangles in the tile's list: interior for a quarter leaves
/// each point fewer triangles to project, for less than a query per 4 × 4
/// tile costs. Measured (cachegrind, shadowed Fig. 9 at 512 × 384, one
/// thread): 17.38 G instructions, against 18.08 G with one interior test
/// per 8 × 8 tile and 17.72 G with 4 × 4 tiles, a query and a test each.
const QUARTER: u32 = TILE / 2;

/// A tile whose shared volume meets more triangles than this does not
/// first check whether its points are fully lit (with so many, some point
/// is almost surely shadowed): each filters the list with its own pyramid.
const TILE_LIST_LIMIT: usize = 64;

/// What a tile's shared query found for one light group.
#[derive(Debug, Clone)]
enum TileGroup {
    /// Every triangle that can meet the shadow pyramid of any point of the
    /// tile: a point for which each is its own triangle or seen edge-on is
    /// fully lit, with no query of its own.
    Few(Rc<Chunked>),
    /// Too many to check first: every point filters `band` with its own
    /// pyramid (the list it would find on its own, less the triangles
    /// interior for the whole quarter of the tile it lies in, see
    /// [`arealight::interior_occluders`]), then lists `rim`, the interior
    /// ones next to the band, for its band triangles to cancel their shared
    /// edges against.
    Many {
        /// The candidates each point filters and projects, tagged with
        /// their index in `set`.
        band: Chunked,
        /// The tile's candidates as a set of their own (their data
        /// together in memory), in BVH order; shared by its quarters.
        set: Rc<arealight::OccluderSet>,
        /// Interior candidates next to a band triangle, as indices in
        /// `set`.
        rim: Vec<u32>,
    },
}

/// The shared candidate queries of one quarter of a tile, per light group.
#[derive(Debug, Clone)]
struct TileShadows {
    groups: Vec<TileGroup>,
}

/// What a tile already knows for one of its camera samples.
#[derive(Debug, Clone, Copy)]
struct TileSample<'t> {
    /// The shared queries of the sample's quarter of the tile.
    shadows: &'t TileShadows,
    /// The sample's shading point, made for the shared queries (`None`:
    /// not made, or the point cannot be shaded).
    point: Option<ShadingPoint>,
}

/// How one light reached one point, for the counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Reach {
    /// Wholly, or not measured.
    Unshadowed,
    /// Partly hidden: the boolean ran.
    Partial,
    /// Wholly hidden.
    Covered,
}

/// Per-thread buffers of the exact-shadow query.
#[derive(Default)]
struct Scratch {
    ids: Vec<u32>,
}

/// Shading of each polygon light at one point.
type LightShadings = SmallVec<[(Shading, Reach); 8]>;

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::default();
}

/// Renders `scene`; `progress` is called after every row, from any thread.
pub fn render(
    scene: &Scene,
    settings: &RenderSettings,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<Rendering, RenderError> {
    Renderer::new(scene, settings)?.render(progress)
}

impl<'s> Renderer<'s> {
    /// Builds the BVH and one kernel per distinct exponent. With an analytic
    /// method a material with `k_s = 0` needs no specular factor and gets no
    /// kernel (D by Lambert's closed form); the sampling baselines
    /// approximate D too, so there every material gets one.
    pub fn new(scene: &'s Scene, settings: &RenderSettings) -> Result<Self, RenderError> {
        settings.validate()?;
        let mut kernels: Vec<Kernel> = Vec::new();
        let mut material_kernel = Vec::with_capacity(scene.materials.len());
        for m in &scene.materials {
            if m.ks == 0.0 && !settings.method.is_sampled() {
                material_kernel.push(None);
                continue;
            }
            let n = m.exponent;
            let index = match kernels
                .iter()
                .position(|k| k.exponent().to_bits() == n.to_bits())
            {
                Some(i) => i,
                None => {
                    let kernel =
                        Kernel::new(n, settings.method).map_err(|error| RenderError::Kernel {
                            material: m.name.clone(),
                            error,
                        })?;
                    kernels.push(kernel);
                    kernels.len() - 1
                }
            };
            material_kernel.push(Some(index));
        }
        // The camera rays' BVH and the shadow casters (welding, adjacency,
        // their own BVH) are independent: built side by side unless the
        // settings ask for one thread.
        let casters = || match settings.shadows.casts() {
            true => ShadowCasters::build(scene).map(Some),
            false => Ok(None),
        };
        let (accel, casters) = match settings.threads {
            1 => (Accel::build(scene), casters()),
            _ => rayon::join(|| Accel::build(scene), casters),
        };
        Ok(Self {
            scene,
            settings: *settings,
            accel,
            kernels,
            material_kernel,
            casters: casters?,
            light_groups: coplanar_groups(
                &scene
                    .lights
                    .iter()
                    .map(|l| l.polygon.region())
                    .collect::<Vec<_>>(),
            ),
        })
    }

    /// The acceleration structure.
    pub fn accel(&self) -> &Accel {
        &self.accel
    }

    /// What the camera ray through film point `(x, y)` (in pixels,
    /// continuous) sees.
    pub fn trace(&self, x: f64, y: f64) -> Visible {
        let camera = &self.scene.camera;
        let direction = camera
            .direction(x, y, self.settings.width, self.settings.height)
            .normalize();
        let origin = camera.position();
        let to_f32 = |v: DVec3| Vec3A::new(v.x as f32, v.y as f32, v.z as f32);
        match self.accel.intersect(to_f32(origin), to_f32(direction)) {
            None => Visible::Background,
            Some(hit) => self.resolve(hit, origin),
        }
    }

    fn resolve(&self, hit: Hit, eye: DVec3) -> Visible {
        match hit.surface {
            Surface::Light { light } => {
                let polygon = &self.scene.lights[light as usize].polygon;
                Visible::Light {
                    light: light as usize,
                    front: polygon.signed_distance(eye) > 0.0,
                }
            }
            Surface::ShapeLight { light, triangle } => Visible::ShapeLight {
                light: light as usize,
                front: self.scene.shape_lights[light as usize]
                    .display
                    .front(triangle as usize, eye),
            },
            Surface::Mesh { mesh, triangle } => {
                let m = &self.scene.meshes[mesh as usize];
                let index = m.triangles[triangle as usize];
                let [a, b, c] = index.map(|i| m.positions[i as usize]);
                let w = hit.barycentric.map(f64::from);
                // P by barycentric interpolation on the f64 vertices.
                let position = w[0] * a + w[1] * b + w[2] * c;
                let view = eye - position;
                let mut geometric = (b - a).cross(c - a).normalize();
                if geometric.dot(view) < 0.0 {
                    geometric = -geometric;
                }
                let normal = match &m.normals {
                    Some(n) => {
                        let [na, nb, nc] = index.map(|i| n[i as usize]);
                        let s = (w[0] * na + w[1] * nb + w[2] * nc).normalize_or_zero();
                        match s.dot(geometric) {
                            d if d > 0.0 => s,
                            d if d < 0.0 => -s,
                            _ => geometric,
                        }
                    }
                    None => geometric,
                };
                Visible::Surface(SurfacePoint {
                    position,
                    normal,
                    geometric_normal: geometric,
                    mesh: mesh as usize,
                    material: m.material,
                    triangle: triangle as usize,
                })
            }
        }
    }

    /// The kernel's view of `point`, seen from the camera; `None` when it
    /// cannot be shaded (a zero normal).
    fn shading_point(&self, point: &SurfacePoint) -> Option<ShadingPoint> {
        let view = self.scene.camera.position() - point.position;
        ShadingPoint::new(point.position, point.normal, view).ok()
    }

    /// Radiance toward the camera from `point`: Σ over lights of
    /// `L (k_d R_d D + k_s R_s S)` (Tanaka–Takahashi 1991, eq. 9–11).
    pub fn shade(&self, point: &SurfacePoint) -> Radiance {
        self.shade_counted(point, &mut RenderStats::default(), None)
    }

    /// [`Renderer::shade`], counting the exact-shadow cases in `stats`;
    /// `tile`, what the point's tile knows of it, when known.
    fn shade_counted(
        &self,
        point: &SurfacePoint,
        stats: &mut RenderStats,
        tile: Option<TileSample<'_>>,
    ) -> Radiance {
        let material = &self.scene.materials[point.material];
        let kernel = self.material_kernel[point.material].map(|k| &self.kernels[k]);
        let made = tile.and_then(|t| t.point);
        let Some(shading_point) = made.or_else(|| self.shading_point(point)) else {
            log::debug!("unshadeable point {:?}", point.position);
            return Radiance::default();
        };
        let receiver = self
            .casters
            .as_ref()
            .map(|c| c.id(point.mesh, point.triangle));
        let mut radiance = Radiance::default();
        let shared = tile.map(|t| t.shadows);
        let shadings = self.polygon_shadings(kernel, material, &shading_point, receiver, shared);
        for (light, (s, reach)) in self.scene.lights.iter().zip(shadings) {
            match reach {
                Reach::Unshadowed => {}
                Reach::Partial => stats.booleans += 1,
                Reach::Covered => stats.covered += 1,
            }
            radiance.diffuse += light.radiance * (material.kd * s.diffuse) * material.diffuse;
            radiance.specular += light.radiance * (material.ks * s.specular) * material.specular;
        }
        // Shape lights (Tanaka–Takahashi 1991, §4.5): the outline P sees,
        // or its visible pieces (crate::shape_shadow).
        let query = crate::shape_shadow::ShapeShadowQuery {
            kernel,
            exponent: material.exponent,
            casters: self.casters.as_ref(),
            mode: self.settings.shadows,
            receiver,
        };
        for lamp in &self.scene.shape_lights {
            let (s, reach) = query.shade(lamp, &shading_point);
            stats.booleans += u64::from(reach.partial);
            stats.covered += u64::from(reach.covered);
            radiance.diffuse += lamp.radiance * (material.kd * s.diffuse) * material.diffuse;
            radiance.specular += lamp.radiance * (material.ks * s.specular) * material.specular;
        }
        radiance
    }

    /// The radiance toward the camera along the ray through film point
    /// `(x, y)` (in pixels, continuous; `(0, 0)` the image's top-left
    /// corner).
    pub fn radiance(&self, x: f64, y: f64) -> Radiance {
        self.sample(x, y, &mut RenderStats::default())
    }

    /// [`Renderer::radiance`], counting the work in `stats`.
    fn sample(&self, x: f64, y: f64, stats: &mut RenderStats) -> Radiance {
        self.shade_visible(self.trace(x, y), stats, None)
    }

    /// The radiance toward the camera from what a camera ray saw, counting
    /// the ray and the work in `stats`.
    fn shade_visible(
        &self,
        seen: Visible,
        stats: &mut RenderStats,
        tile: Option<TileSample<'_>>,
    ) -> Radiance {
        stats.rays += 1;
        match seen {
            Visible::Background => Radiance::default(),
            Visible::Light { light, front } => Radiance {
                emission: if front {
                    self.scene.lights[light].radiance
                } else {
                    DVec3::ZERO
                },
                ..Radiance::default()
            },
            Visible::ShapeLight { light, front } => Radiance {
                emission: if front {
                    self.scene.shape_lights[light].radiance
                } else {
                    DVec3::ZERO
                },
                ..Radiance::default()
            },
            Visible::Surface(point) => {
                stats.shading_points += 1;
                stats.evaluations +=
                    (self.scene.lights.len() + self.scene.shape_lights.len()) as u64;
                self.shade_counted(&point, stats, tile)
            }
        }
    }

    /// D and S of light `light` (an index into [`Scene::lights`]) at
    /// `point`, with the settings' shadow mode and method; `None` when the
    /// point cannot be shaded (a zero normal).
    pub fn light_factors(&self, point: &SurfacePoint, light: usize) -> Option<Shading> {
        let material = &self.scene.materials[point.material];
        let kernel = self.material_kernel[point.material].map(|k| &self.kernels[k]);
        let shading_point = self.shading_point(point)?;
        let receiver = self
            .casters
            .as_ref()
            .map(|c| c.id(point.mesh, point.triangle));
        let shadings = self.polygon_shadings(kernel, material, &shading_point, receiver, None);
        shadings.get(light).map(|s| s.0)
    }

    /// D and S of every polygon light at `point` (in [`Scene::lights`]'s
    /// order), with the scene's shadow mode. Exact shadows go by coplanar
    /// group: one candidate query, clip and projection for all the lights
    /// of a plane; `tile` lets a point that its tile's shared query shows
    /// fully lit skip its own.
    fn polygon_shadings(
        &self,
        kernel: Option<&Kernel>,
        material: &Material,
        point: &ShadingPoint,
        receiver: Option<u32>,
        tile: Option<&TileShadows>,
    ) -> LightShadings {
        let lights = &self.scene.lights;
        let (ShadowMode::Exact, Some(casters)) = (self.settings.shadows, &self.casters) else {
            return lights
                .iter()
                .map(|light| self.light_shading(kernel, material, light, point, receiver))
                .collect();
        };
        let unshadowed = |region: &Region| match kernel {
            Some(kernel) => kernel.shade(region, point),
            None => Shading {
                diffuse: arealight::diffuse(region, point),
                specular: 0.0,
            },
        };
        let mut out: LightShadings =
            SmallVec::from_elem((Shading::default(), Reach::Unshadowed), lights.len());
        for (g, group) in self.light_groups.iter().enumerate() {
            let among = tile.map(|t| match &t.groups[g] {
                TileGroup::Few(ids) => (&**ids, &[][..], casters.set()),
                TileGroup::Many { band, rim, set } => (band, rim.as_slice(), &**set),
            });
            let lit = tile.is_some_and(|t| match &t.groups[g] {
                TileGroup::Few(ids) if ids.ids().is_empty() => true,
                TileGroup::Few(ids) => casters.hide_nothing(ids.ids(), point.position(), receiver),
                TileGroup::Many { .. } => false,
            });
            let visibilities = match lit {
                true => None,
                false => self.group_visibility(casters, group, point, receiver, among),
            };
            for (k, &l) in group.iter().enumerate() {
                let region = lights[l].polygon.region();
                out[l] = match visibilities.as_ref().map(|v| &v[k]) {
                    None | Some(Visibility::Unoccluded) => (unshadowed(region), Reach::Unshadowed),
                    Some(Visibility::Covered) => (Shading::default(), Reach::Covered),
                    Some(Visibility::Partial(visible)) => (unshadowed(visible), Reach::Partial),
                };
            }
        }
        out
    }

    /// What `point` sees of each light of the coplanar `group`; `None`
    /// when no occluder meets the group's shadow pyramid. `among`: the
    /// candidates of the point's tile for the group, filtered instead of
    /// a BVH query when known, and the interior rim of the point's quarter
    /// of the tile (see [`TileGroup::Many`]).
    fn group_visibility(
        &self,
        casters: &ShadowCasters,
        group: &[usize],
        point: &ShadingPoint,
        receiver: Option<u32>,
        among: Option<(&Chunked, &[u32], &arealight::OccluderSet)>,
    ) -> Option<Vec<Visibility>> {
        let regions: SmallVec<[&Region; 8]> = group
            .iter()
            .map(|&l| self.scene.lights[l].polygon.region())
            .collect();
        let rimmed = among.is_some_and(|(_, rim, _)| !rim.is_empty());
        let found = SCRATCH.with(|scratch| {
            let scratch = &mut *scratch.borrow_mut();
            let pyramid = match CoplanarPyramid::new(&regions, point) {
                Ok(pyramid) => pyramid,
                Err(error) => {
                    // The groups are coplanar by construction
                    // (`coplanar_groups`): this cannot happen.
                    log::error!("shadow pyramid failed: {error}");
                    return Ok(None);
                }
            };
            let planes = pyramid.planes();
            if planes.is_empty() {
                return Ok(None);
            }
            let apex = point.position();
            match among {
                Some((band, _, _)) => {
                    casters.candidates_among(planes, apex, receiver, band, &mut scratch.ids)
                }
                None => casters.candidates(planes, apex, receiver, &mut scratch.ids),
            }
            let (rim, set) = among.map_or((&[][..], casters.set()), |(_, rim, set)| (rim, set));
            if scratch.ids.is_empty() && rim.is_empty() {
                return Ok(None);
            }
            let report = pyramid.visible_among(set, &scratch.ids, rim)?;
            Ok(Some(report.visibilities))
        });
        match found {
            Ok(visibilities) => visibilities,
            // The tile's interior rim left an edge open at this point: it
            // is never trusted there; the point's own query is.
            Err(error @ arealight::Error::OpenShadowBoundary { .. }) if rimmed => {
                log::warn!("tile's interior occluders not used at {point:?}: {error}");
                self.group_visibility(casters, group, point, receiver, None)
            }
            Err(error) => {
                // The ids are the set's own, and the groups are coplanar:
                // this cannot happen.
                log::error!("shadow query failed: {error}");
                None
            }
        }
    }

    /// The shared candidate queries of a tile whose camera rays found the
    /// shading points `made` (`None` where a ray saw no surface, or one
    /// that cannot be shaded), the ray `i` in quarter `quarters[i]`: one
    /// per quarter.
    fn tile_shadows(
        &self,
        casters: &ShadowCasters,
        made: &[Option<ShadingPoint>],
        quarters: &[usize],
    ) -> [TileShadows; 4] {
        let surface: Vec<(usize, ShadingPoint)> = made
            .iter()
            .zip(quarters)
            .filter_map(|(point, &quarter)| point.map(|s| (quarter, s)))
            .collect();
        let points: Vec<DVec3> = surface.iter().map(|(_, s)| s.position()).collect();
        let in_quarter = |quarter: usize| -> Vec<ShadingPoint> {
            surface
                .iter()
                .filter(|(q, _)| *q == quarter)
                .map(|(_, s)| *s)
                .collect()
        };
        // Only a tile with a long list needs its quarters' points.
        let mut quarter_points: Option<[Vec<ShadingPoint>; 4]> = None;
        let mut groups: [Vec<TileGroup>; 4] = Default::default();
        for group in &self.light_groups {
            let regions: SmallVec<[&Region; 8]> = group
                .iter()
                .map(|&l| self.scene.lights[l].polygon.region())
                .collect();
            let ids = self.tile_list(casters, &regions, &points);
            // A long list as a set of its own (a set of the set's own ids
            // cannot fail), each quarter with its own interior triangles;
            // a short one shared by the quarters as it is.
            let subset = match ids.len() > TILE_LIST_LIMIT {
                true => casters.set().subset(&ids).ok(),
                false => None,
            };
            let Some(set) = subset.map(Rc::new) else {
                let list = Rc::new(casters.chunked(ids));
                for quarter in &mut groups {
                    quarter.push(TileGroup::Few(Rc::clone(&list)));
                }
                continue;
            };
            let quarter_points =
                quarter_points.get_or_insert_with(|| std::array::from_fn(in_quarter));
            for (quarter, surface) in quarter_points.iter().enumerate() {
                let (band, rim) = casters.split_interior(&regions, surface, &ids, &set);
                let band_ids = band.iter().map(|&i| ids[i as usize]).collect();
                groups[quarter].push(TileGroup::Many {
                    band: casters.chunked_as(band_ids, band),
                    set: Rc::clone(&set),
                    rim,
                });
            }
        }
        groups.map(|groups| TileShadows { groups })
    }

    /// Every caster that may meet the shadow pyramid of any of `points`
    /// for the coplanar `lights` (one conservative query), less those seen
    /// edge-on from all of them: the tile's own flat surfaces, which every
    /// point drops. Empty when no point is in front of the lights.
    fn tile_list(&self, casters: &ShadowCasters, lights: &[&Region], points: &[DVec3]) -> Vec<u32> {
        let mut ids = Vec::new();
        if let Some(volume) = shared_shadow_volume(lights, points) {
            casters.volume_candidates(&volume, &mut ids);
            ids.retain(|&id| !casters.edge_on_from_all(id, points));
        }
        ids
    }

    /// D and S of shape light `light` (an index into
    /// [`Scene::shape_lights`]) at `point`, with the settings' shadow mode
    /// and method; `None` when the point cannot be shaded (a zero normal).
    pub fn shape_light_factors(&self, point: &SurfacePoint, light: usize) -> Option<Shading> {
        let material = &self.scene.materials[point.material];
        let shading_point = self.shading_point(point)?;
        let query = crate::shape_shadow::ShapeShadowQuery {
            kernel: self.material_kernel[point.material].map(|k| &self.kernels[k]),
            exponent: material.exponent,
            casters: self.casters.as_ref(),
            mode: self.settings.shadows,
            receiver: self
                .casters
                .as_ref()
                .map(|c| c.id(point.mesh, point.triangle)),
        };
        Some(
            query
                .shade(&self.scene.shape_lights[light], &shading_point)
                .0,
        )
    }

    /// D and S of one light at one point, with the scene's shadow mode.
    fn light_shading(
        &self,
        kernel: Option<&Kernel>,
        material: &Material,
        light: &Light,
        point: &ShadingPoint,
        receiver: Option<u32>,
    ) -> (Shading, Reach) {
        let unshadowed = |region: &arealight::Region| match kernel {
            Some(kernel) => kernel.shade(region, point),
            None => Shading {
                diffuse: arealight::diffuse(region, point),
                specular: 0.0,
            },
        };
        let region = light.polygon.region();
        let Some(casters) = &self.casters else {
            return (unshadowed(region), Reach::Unshadowed);
        };
        match self.settings.shadows {
            ShadowMode::None => (unshadowed(region), Reach::Unshadowed),
            // Exact shadows go by coplanar group (polygon_shadings).
            ShadowMode::Exact => (unshadowed(region), Reach::Unshadowed),
            ShadowMode::Rays { samples, seed } | ShadowMode::Ratio { samples, seed } => {
                let p = point.position();
                let d_p = region.signed_distance(p);
                let n_l = region.normal();
                let sampled =
                    shade_with_visibility(region, point, material.exponent, samples, seed, |u| {
                        // Distance along u to the light's plane.
                        let distance = d_p / -n_l.dot(u);
                        !casters.occluded(p, u, distance, receiver)
                    });
                let shading = match self.settings.shadows {
                    // Heitz, Hill & McGuire 2018: the exact unshadowed
                    // factor times the sampled visible fraction of it.
                    ShadowMode::Ratio { .. } => sampled.ratio_estimate(unshadowed(region)),
                    _ => sampled.shadowed,
                };
                (shading, Reach::Unshadowed)
            }
        }
    }

    /// The mean radiance over the pixel's samples, and the work done.
    pub fn pixel(&self, x: u32, y: u32) -> PixelValue {
        let pattern = PixelPattern::new(x, y, self.settings.spp);
        let seen = pattern
            .offsets()
            .map(|offset| self.trace(f64::from(x) + offset.x, f64::from(y) + offset.y));
        self.pixel_from(seen.map(|v| (v, None)))
    }

    /// The mean radiance over what a pixel's camera rays saw (in its
    /// pattern's order), each with what its tile knows of it when known,
    /// and the work done.
    fn pixel_from<'t>(
        &self,
        seen: impl Iterator<Item = (Visible, Option<TileSample<'t>>)>,
    ) -> PixelValue {
        let mut sum = Radiance::default();
        let mut stats = RenderStats::default();
        let mut count = 0u32;
        for (visible, tile) in seen {
            let sample = self.shade_visible(visible, &mut stats, tile);
            sum.diffuse += sample.diffuse;
            sum.specular += sample.specular;
            sum.emission += sample.emission;
            count += 1;
        }
        let k = 1.0 / f64::from(count);
        let mean = Radiance {
            diffuse: sum.diffuse * k,
            specular: sum.specular * k,
            emission: sum.emission * k,
        };
        PixelValue {
            radiance: mean,
            stats,
        }
    }

    /// Casts the camera rays of one pixel (its samples) and shades
    /// nothing: the counts, with `shading_points` the rays that hit a
    /// surface and no kernel evaluations.
    pub fn cast_pixel(&self, x: u32, y: u32) -> RenderStats {
        let pattern = PixelPattern::new(x, y, self.settings.spp);
        let mut stats = RenderStats::default();
        for offset in pattern.offsets() {
            stats.rays += 1;
            let seen = self.trace(f64::from(x) + offset.x, f64::from(y) + offset.y);
            stats.shading_points += u64::from(matches!(seen, Visible::Surface(_)));
        }
        stats
    }

    /// Renders the whole image, in parallel over rows.
    ///
    /// With exact shadows the pixels go by square tiles (8 × 8): a
    /// tile's shading points first share one conservative candidate query
    /// per light group, and the points it shows fully lit skip their own;
    /// every other point is shaded as [`Renderer::pixel`] shades it, so the
    /// image is the same either way.
    pub fn render(&self, progress: &(dyn Fn(Progress) + Sync)) -> Result<Rendering, RenderError> {
        let (rows, stats) = self.in_pool(|| match (self.settings.shadows, &self.casters) {
            (ShadowMode::Exact, Some(casters)) => self.tiles(progress, casters),
            _ => self.rows(progress, |x, y| {
                let PixelValue { radiance, stats } = self.pixel(x, y);
                (radiance, stats)
            }),
        })?;
        let (width, height) = (self.settings.width, self.settings.height);
        let to_f32 = |v: DVec3| [v.x as f32, v.y as f32, v.z as f32];
        let pixels = rows.iter().flatten();
        let image = Image {
            width,
            height,
            radiance: pixels.clone().map(|p| to_f32(p.total())).collect(),
            diffuse: pixels.clone().map(|p| to_f32(p.diffuse)).collect(),
            specular: pixels.clone().map(|p| to_f32(p.specular)).collect(),
            emission: pixels.map(|p| to_f32(p.emission)).collect(),
        };
        Ok(Rendering { image, stats })
    }

    /// Casts every pixel's camera rays through the same loop as
    /// [`Renderer::render`] (rows in parallel, the same samples) and
    /// shades nothing: the visibility cost every method shares.
    pub fn cast(&self, progress: &(dyn Fn(Progress) + Sync)) -> Result<RenderStats, RenderError> {
        let (_, stats) =
            self.in_pool(|| self.rows(progress, |x, y| ((), self.cast_pixel(x, y))))?;
        Ok(stats)
    }

    /// Runs `job` on the settings' thread count (0: rayon's global pool).
    fn in_pool<R: Send>(&self, job: impl FnOnce() -> R + Send) -> Result<R, RenderError> {
        match self.settings.threads {
            0 => Ok(job()),
            threads => {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .map_err(|e| RenderError::Threads {
                        threads,
                        reason: e.to_string(),
                    })?;
                Ok(pool.install(job))
            }
        }
    }

    /// The exact-shadow render loop: bands of [`TILE`] rows, and the tiles
    /// of each band, in parallel (a shadow's penumbra crowds into a few
    /// bands: tiles keep both cores busy); a tile traces all its camera
    /// rays, makes its shared queries, then shades its pixels. `progress`
    /// after every band; the pixels row by row from the top and the summed
    /// counts.
    fn tiles(
        &self,
        progress: &(dyn Fn(Progress) + Sync),
        casters: &ShadowCasters,
    ) -> (Vec<Vec<Radiance>>, RenderStats) {
        let (width, height) = (self.settings.width, self.settings.height);
        let done = AtomicUsize::new(0);
        let bands: Vec<(Vec<Vec<Radiance>>, RenderStats)> = (0..height.div_ceil(TILE))
            .into_par_iter()
            .map(|band| {
                let (y0, y1) = (band * TILE, (band * TILE + TILE).min(height));
                let tiles: Vec<(Vec<Radiance>, RenderStats)> = (0..width.div_ceil(TILE))
                    .into_par_iter()
                    .map(|column| {
                        let (x0, x1) = (column * TILE, (column * TILE + TILE).min(width));
                        self.tile(casters, x0..x1, y0..y1)
                    })
                    .collect();
                let mut rows = vec![Vec::with_capacity(width as usize); (y1 - y0) as usize];
                let mut stats = RenderStats::default();
                for (pixels, tile_stats) in tiles {
                    stats.add(&tile_stats);
                    // The tile's pixels row by row: one run per row.
                    let run = pixels.len() / rows.len();
                    for (row, values) in rows.iter_mut().zip(pixels.chunks(run)) {
                        row.extend_from_slice(values);
                    }
                }
                let rows_done = done.fetch_add(rows.len(), Ordering::Relaxed) + rows.len();
                progress(Progress {
                    rows_done,
                    rows_total: height as usize,
                });
                (rows, stats)
            })
            .collect();
        let mut stats = RenderStats::default();
        let mut rows = Vec::with_capacity(height as usize);
        for (band, band_stats) in bands {
            stats.add(&band_stats);
            rows.extend(band);
        }
        (rows, stats)
    }

    /// One tile of the exact-shadow render, the pixels `xs` × `ys`: it
    /// traces all its camera rays, makes its shared queries, then shades
    /// its pixels; their values row by row, and the summed counts.
    fn tile(
        &self,
        casters: &ShadowCasters,
        xs: std::ops::Range<u32>,
        ys: std::ops::Range<u32>,
    ) -> (Vec<Radiance>, RenderStats) {
        let spp = self.settings.spp;
        let pixels = || {
            let xs = xs.clone();
            ys.clone()
                .flat_map(move |y| xs.clone().map(move |x| (x, y)))
        };
        let quarter = |x: u32, y: u32| {
            usize::from(x - xs.start >= QUARTER) + 2 * usize::from(y - ys.start >= QUARTER)
        };
        let (mut seen, mut quarters) = (Vec::new(), Vec::new());
        for (x, y) in pixels() {
            let pattern = PixelPattern::new(x, y, spp);
            seen.extend(
                pattern
                    .offsets()
                    .map(|offset| self.trace(f64::from(x) + offset.x, f64::from(y) + offset.y)),
            );
            quarters.resize(seen.len(), quarter(x, y));
        }
        // Each surface's shading point, made once for the shared queries
        // and the shading.
        let made: Vec<Option<ShadingPoint>> = seen
            .iter()
            .map(|v| match v {
                Visible::Surface(p) => self.shading_point(p),
                _ => None,
            })
            .collect();
        let tile = self.tile_shadows(casters, &made, &quarters);
        let mut samples = seen.iter().copied().zip(made.iter().copied());
        let mut stats = RenderStats::default();
        let values =
            pixels()
                .map(|(x, y)| {
                    let count = PixelPattern::new(x, y, spp).len() as usize;
                    let shadows = &tile[quarter(x, y)];
                    let value =
                        self.pixel_from(samples.by_ref().take(count).map(|(visible, point)| {
                            (visible, Some(TileSample { shadows, point }))
                        }));
                    stats.add(&value.stats);
                    value.radiance
                })
                .collect();
        (values, stats)
    }

    /// The render loop: `pixel` for every pixel, rows in parallel, each
    /// row left to right, `progress` after every row; the pixels row by
    /// row from the top and the summed counts.
    fn rows<T: Send>(
        &self,
        progress: &(dyn Fn(Progress) + Sync),
        pixel: impl Fn(u32, u32) -> (T, RenderStats) + Sync,
    ) -> (Vec<Vec<T>>, RenderStats) {
        let (width, height) = (self.settings.width, self.settings.height);
        let done = AtomicUsize::new(0);
        let rays = AtomicU64::new(0);
        let points = AtomicU64::new(0);
        let evaluations = AtomicU64::new(0);
        let booleans = AtomicU64::new(0);
        let covered = AtomicU64::new(0);
        let rows: Vec<Vec<T>> = (0..height)
            .into_par_iter()
            .map(|y| {
                let mut row_stats = RenderStats::default();
                let row = (0..width)
                    .map(|x| {
                        let (value, stats) = pixel(x, y);
                        row_stats.rays += stats.rays;
                        row_stats.shading_points += stats.shading_points;
                        row_stats.evaluations += stats.evaluations;
                        row_stats.booleans += stats.booleans;
                        row_stats.covered += stats.covered;
                        value
                    })
                    .collect();
                rays.fetch_add(row_stats.rays, Ordering::Relaxed);
                points.fetch_add(row_stats.shading_points, Ordering::Relaxed);
                evaluations.fetch_add(row_stats.evaluations, Ordering::Relaxed);
                booleans.fetch_add(row_stats.booleans, Ordering::Relaxed);
                covered.fetch_add(row_stats.covered, Ordering::Relaxed);
                let rows_done = done.fetch_add(1, Ordering::Relaxed) + 1;
                progress(Progress {
                    rows_done,
                    rows_total: height as usize,
                });
                row
            })
            .collect();
        let stats = RenderStats {
            rays: rays.into_inner(),
            shading_points: points.into_inner(),
            evaluations: evaluations.into_inner(),
            booleans: booleans.into_inner(),
            covered: covered.into_inner(),
        };
        (rows, stats)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A floor, a small square occluder (two triangles) halfway up and a
    /// unit square light above it.
    const PENUMBRA: &str = r#"[camera]
position = [0.0, 3.0, 3.0]
look_at = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
vertical_fov = 50.0
resolution = [8, 8]

[materials.grey]
diffuse = [0.5, 0.5, 0.5]

[[objects]]
type = "quad"
material = "grey"
origin = [-2.0, 0.0, 2.0]
edge_u = [4.0, 0.0, 0.0]
edge_v = [0.0, 0.0, -4.0]

[[objects]]
type = "quad"
material = "grey"
origin = [-0.1, 1.0, 0.1]
edge_u = [0.2, 0.0, 0.0]
edge_v = [0.0, 0.0, -0.2]

[[lights]]
type = "quad"
radiance = [1.0, 1.0, 1.0]
origin = [-0.5, 2.0, -0.5]
edge_u = [1.0, 0.0, 0.0]
edge_v = [0.0, 0.0, 1.0]
"#;

    #[test]
    fn a_rim_that_leaves_the_boundary_open_falls_back_to_the_points_own_query() {
        let scene = Scene::from_toml_str(PENUMBRA, ".", "penumbra.toml").unwrap();
        let mut settings = RenderSettings::for_scene(&scene);
        settings.shadows = ShadowMode::Exact;
        let renderer = Renderer::new(&scene, &settings).unwrap();
        let casters = renderer.casters.as_ref().unwrap();
        let group = &renderer.light_groups[0];
        // Under the occluder, whose shadow from P on the light's plane
        // (2X − P) is a hole in the light's middle, so a boolean is needed.
        let point = ShadingPoint::new(DVec3::ZERO, DVec3::Y, DVec3::Y).unwrap();
        // A broken tile list: the occluder's first triangle as interior
        // rim, though its neighbour is the only candidate, so that nothing
        // runs its two outer edges: the boundary is open.
        let ids = vec![casters.id(1, 0), casters.id(1, 1)];
        let set = casters.set().subset(&ids).unwrap();
        let band = casters.chunked_as(vec![ids[1]], vec![1]);
        let rim = vec![0];
        let regions = [scene.lights[group[0]].polygon.region()];
        let pyramid = CoplanarPyramid::new(&regions, &point).unwrap();
        assert!(matches!(
            pyramid.visible_among(&set, &[1], &rim),
            Err(arealight::Error::OpenShadowBoundary { .. })
        ));
        // The renderer drops the list and queries the point on its own.
        let own = renderer.group_visibility(casters, group, &point, None, None);
        let fallen_back =
            renderer.group_visibility(casters, group, &point, None, Some((&band, &rim, &set)));
        assert_eq!(fallen_back, own);
        let own = own.expect("the occluder meets the pyramid");
        let visible = own[0].region(regions[0]).expect("partly visible");
        // Visible: the light less the 0.4 × 0.4 square hole.
        assert!(own[0].is_partial());
        assert!((visible.area() - 0.84).abs() < 1e-12, "{}", visible.area());
    }
}
