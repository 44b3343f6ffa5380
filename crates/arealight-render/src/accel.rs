//! Ray casting: an `obvhs` compressed wide BVH over every triangle of the
//! scene's meshes and visible lights, with the watertight triangle test.

use std::time::Duration;

use glam::Vec3A;
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::{Ray, RayHit};
use obvhs::triangle::Triangle;
use obvhs::BvhBuildParams;

use crate::scene::Scene;
use crate::watertight::WatertightRay;

/// What a triangle belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Surface {
    /// Triangle `triangle` of mesh `mesh`.
    Mesh {
        /// Index into [`Scene::meshes`].
        mesh: u32,
        /// Index into that mesh's triangles.
        triangle: u32,
    },
    /// Part of the emitting polygon of light `light`.
    Light {
        /// Index into [`Scene::lights`].
        light: u32,
    },
    /// Triangle `triangle` of the display mesh of shape light `light`.
    ShapeLight {
        /// Index into [`Scene::shape_lights`].
        light: u32,
        /// Index into its display mesh's triangles.
        triangle: u32,
    },
}

/// The closest hit along a ray.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Distance along the unit direction.
    pub t: f32,
    /// Barycentric weights of the triangle's vertices (in its mesh's order).
    pub barycentric: [f32; 3],
    /// The surface hit.
    pub surface: Surface,
}

#[derive(Debug, Clone, Copy)]
struct Record {
    a: Vec3A,
    b: Vec3A,
    c: Vec3A,
    surface: Surface,
}

/// The scene's triangles in BVH order, and the BVH.
#[derive(Debug, Clone)]
pub struct Accel {
    bvh: Option<CwBvh>,
    records: Vec<Record>,
}

fn to_f32(v: glam::DVec3) -> Vec3A {
    Vec3A::new(v.x as f32, v.y as f32, v.z as f32)
}

impl Accel {
    /// Builds the BVH over all mesh triangles and the triangles of visible
    /// lights.
    pub fn build(scene: &Scene) -> Self {
        let mut records = Vec::with_capacity(scene.triangle_count());
        for (m, mesh) in scene.meshes.iter().enumerate() {
            for (t, tri) in mesh.triangles.iter().enumerate() {
                let [a, b, c] = tri.map(|i| to_f32(mesh.positions[i as usize]));
                let surface = Surface::Mesh {
                    mesh: m as u32,
                    triangle: t as u32,
                };
                records.push(Record { a, b, c, surface });
            }
        }
        for (l, light) in scene.lights.iter().enumerate().filter(|(_, l)| l.visible) {
            // The kernel's triangulation of the outline.
            for tri in light.polygon.triangles() {
                let [a, b, c] = [tri.a, tri.b, tri.c].map(to_f32);
                let surface = Surface::Light { light: l as u32 };
                records.push(Record { a, b, c, surface });
            }
        }
        for (l, lamp) in scene
            .shape_lights
            .iter()
            .enumerate()
            .filter(|(_, l)| l.visible)
        {
            let mesh = &lamp.display;
            for (t, tri) in mesh.triangles.iter().enumerate() {
                let [a, b, c] = tri.map(|i| to_f32(mesh.positions[i as usize]));
                let surface = Surface::ShapeLight {
                    light: l as u32,
                    triangle: t as u32,
                };
                records.push(Record { a, b, c, surface });
            }
        }
        if records.is_empty() {
            return Self { bvh: None, records };
        }
        let triangles: Vec<Triangle> = records
            .iter()
            .map(|r| Triangle {
                v0: r.a,
                v1: r.b,
                v2: r.c,
            })
            .collect();
        let bvh = build_cwbvh_from_tris(
            &triangles,
            BvhBuildParams::fast_build(),
            &mut Duration::default(),
        );
        // Reorder so that the traversal's primitive ids index `records`.
        let records = bvh
            .primitive_indices
            .iter()
            .map(|&i| records[i as usize])
            .collect();
        Self {
            bvh: Some(bvh),
            records,
        }
    }

    /// Number of triangles in the BVH.
    pub fn triangle_count(&self) -> usize {
        self.records.len()
    }

    /// The closest hit of the ray `origin + t · direction`, t > 0
    /// (`direction` must be unit length for `t` to be a distance).
    pub fn intersect(&self, origin: Vec3A, direction: Vec3A) -> Option<Hit> {
        let bvh = self.bvh.as_ref()?;
        let test = WatertightRay::new(origin, direction);
        let mut best: Option<Hit> = None;
        let mut ray_hit = RayHit::none();
        bvh.ray_traverse(Ray::new_inf(origin, direction), &mut ray_hit, |ray, id| {
            let r = &self.records[id];
            match test.intersect(r.a, r.b, r.c, ray.tmax) {
                Some(hit) => {
                    best = Some(Hit {
                        t: hit.t,
                        barycentric: hit.barycentric,
                        surface: r.surface,
                    });
                    hit.t
                }
                None => f32::INFINITY,
            }
        });
        best
    }
}
