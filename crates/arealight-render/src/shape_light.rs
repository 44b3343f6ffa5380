//! Scene lights of the kernel's shapes (Tanaka–Takahashi 1991, §4.5):
//! boxes and convex meshes, spheres, disks and cylinders, shaded through
//! [`arealight::ShapeLight`]. Camera rays see them through a display
//! tessellation, which plays no part in the shading.

use std::f64::consts::{PI, TAU};

use arealight::ShapeLight;
use glam::DVec3;

/// Segments around a curved light's display tessellation (camera rays
/// only: the shading uses the kernel's per-point polygon).
pub const DISPLAY_SEGMENTS: u32 = 96;

/// A shape light of constant radiance.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeLamp {
    /// Name for messages.
    pub name: String,
    /// The validated shape.
    pub shape: ShapeLight,
    /// Radiance L (linear RGB).
    pub radiance: DVec3,
    /// Whether camera rays see the light (its emitting side shows L).
    pub visible: bool,
    /// Triangles for camera rays, counter-clockwise seen from the emitting
    /// side.
    pub display: DisplayMesh,
}

/// Triangles that stand for a shape light in ray casting.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DisplayMesh {
    /// Vertex positions.
    pub positions: Vec<DVec3>,
    /// Vertex indices, counter-clockwise seen from the emitting side.
    pub triangles: Vec<[u32; 3]>,
}

impl DisplayMesh {
    /// True when `eye` sees the emitting side of triangle `t`.
    pub fn front(&self, t: usize, eye: DVec3) -> bool {
        let [a, b, c] = self.triangles[t].map(|i| self.positions[i as usize]);
        (b - a).cross(c - a).dot(eye - a) > 0.0
    }

    /// The display tessellation of `shape`.
    pub fn of(shape: &ShapeLight) -> Self {
        let mut mesh = Self::default();
        match shape {
            ShapeLight::Polyhedron(solid) => {
                for f in 0..solid.face_count() {
                    let face: Vec<DVec3> = solid.face(f).collect();
                    mesh.fan(&face);
                }
            }
            ShapeLight::Mesh(m) => {
                for triangle in m.triangles() {
                    mesh.fan(&triangle);
                }
            }
            ShapeLight::Sphere(s) => mesh.sphere(s.center(), s.radius()),
            ShapeLight::Disk(d) => {
                let ring = circle(d.center(), d.normal(), d.radius());
                mesh.fan(&ring);
            }
            ShapeLight::Cylinder(c) => {
                let axis = (c.p1() - c.p0()).normalize();
                let top = circle(c.p1(), axis, c.radius());
                let bottom = circle(c.p0(), axis, c.radius());
                mesh.tube(&bottom, &top);
                if c.caps() {
                    mesh.fan(&top);
                    mesh.fan(&circle(c.p0(), -axis, c.radius()));
                }
            }
        }
        mesh
    }

    /// A convex polygon (counter-clockwise from its front) as a fan.
    fn fan(&mut self, polygon: &[DVec3]) {
        let base = self.positions.len() as u32;
        self.positions.extend_from_slice(polygon);
        for i in 1..polygon.len() as u32 - 1 {
            self.triangles.push([base, base + i, base + i + 1]);
        }
    }

    /// Quads between two rings of equal size, facing outward.
    fn tube(&mut self, bottom: &[DVec3], top: &[DVec3]) {
        let base = self.positions.len() as u32;
        let k = bottom.len() as u32;
        self.positions.extend_from_slice(bottom);
        self.positions.extend_from_slice(top);
        for i in 0..k {
            let j = (i + 1) % k;
            let (b0, b1, t0, t1) = (base + i, base + j, base + k + i, base + k + j);
            self.triangles.push([b0, b1, t1]);
            self.triangles.push([b0, t1, t0]);
        }
    }

    /// A latitude–longitude sphere, facing outward.
    fn sphere(&mut self, center: DVec3, radius: f64) {
        let (rings, around) = (DISPLAY_SEGMENTS / 2, DISPLAY_SEGMENTS);
        let base = self.positions.len() as u32;
        for i in 0..=rings {
            let theta = PI * i as f64 / rings as f64;
            for j in 0..around {
                let phi = TAU * j as f64 / around as f64;
                let u = DVec3::new(
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    theta.cos(),
                );
                self.positions.push(center + radius * u);
            }
        }
        let at = |i: u32, j: u32| base + i * around + j % around;
        for i in 0..rings {
            for j in 0..around {
                let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                if i > 0 {
                    self.triangles.push([a, b, d]);
                }
                if i + 1 < rings {
                    self.triangles.push([b, c, d]);
                }
            }
        }
    }
}

/// [`DISPLAY_SEGMENTS`] points on a circle, counter-clockwise about `normal`.
fn circle(center: DVec3, normal: DVec3, radius: f64) -> Vec<DVec3> {
    let (e1, e2) = normal.any_orthonormal_pair();
    let e2 = if e1.cross(e2).dot(normal) < 0.0 {
        -e2
    } else {
        e2
    };
    (0..DISPLAY_SEGMENTS)
        .map(|i| {
            let phi = TAU * i as f64 / DISPLAY_SEGMENTS as f64;
            center + radius * (phi.cos() * e1 + phi.sin() * e2)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use arealight::{CylinderLight, Resolution, SphereLight};

    #[test]
    fn closed_shapes_face_outward() {
        let shapes = [
            ShapeLight::Sphere(SphereLight::new(DVec3::ONE, 0.5, Resolution::default()).unwrap()),
            ShapeLight::Cylinder(
                CylinderLight::new(DVec3::ZERO, DVec3::X, 0.2, true, Resolution::default())
                    .unwrap(),
            ),
        ];
        for shape in &shapes {
            let mesh = DisplayMesh::of(shape);
            // Every triangle faces away from the shape's centroid, and the
            // enclosed volume is positive.
            let centroid =
                mesh.positions.iter().copied().sum::<DVec3>() / mesh.positions.len() as f64;
            let volume: f64 = mesh
                .triangles
                .iter()
                .map(|t| {
                    let [a, b, c] = t.map(|i| mesh.positions[i as usize] - centroid);
                    a.dot(b.cross(c)) / 6.0
                })
                .sum();
            assert!(volume > 0.0);
            for t in 0..mesh.triangles.len() {
                assert!(!mesh.front(t, centroid), "triangle {t} faces inward");
            }
        }
    }
}
