//! Triangle meshes: positions, optional smooth normals, one material.

use std::path::Path;

use glam::{DAffine3, DMat3, DVec3};

use crate::error::GeometryError;

/// A triangle whose doubled area `|e₁ × e₂|` is below this fraction of its
/// longest edge squared is a sliver or a point: its plane is undefined (its
/// normal is rounding noise), so it cannot be shaded. Relative, so that the
/// test does not depend on the scene's units.
pub const DEGENERATE_TRIANGLE_TOLERANCE: f64 = 1e-10;

/// A triangle mesh with one material.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// Name for messages (object name, OBJ group, or file).
    pub name: String,
    /// Vertex positions.
    pub positions: Vec<DVec3>,
    /// Unit vertex normals for smooth shading, one per position; `None` for
    /// flat shading with the geometric normal.
    pub normals: Option<Vec<DVec3>>,
    /// Triangles as indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
    /// Index into [`crate::Scene::materials`].
    pub material: usize,
}

/// Whether a triangle is too thin to have a plane (see
/// [`DEGENERATE_TRIANGLE_TOLERANCE`]).
pub fn is_degenerate(a: DVec3, b: DVec3, c: DVec3) -> bool {
    let longest_squared = (b - a)
        .length_squared()
        .max((c - b).length_squared())
        .max((a - c).length_squared());
    let doubled_area = (b - a).cross(c - a).length();
    // Written so that NaN coordinates count as degenerate.
    let has_area = doubled_area > DEGENERATE_TRIANGLE_TOLERANCE * longest_squared;
    !has_area
}

impl Mesh {
    /// Checks that the mesh can be ray cast and shaded: at least one
    /// triangle, finite positions and normals, indices in range, no
    /// degenerate triangle. `origin` names the file or object in errors.
    pub fn validate(&self, origin: &Path) -> Result<(), GeometryError> {
        let path = origin.to_path_buf();
        if self.triangles.is_empty() {
            return Err(GeometryError::Empty { path });
        }
        if let Some(index) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(GeometryError::NonFinite {
                path,
                what: "vertex",
                index,
                value: self.positions[index].to_array(),
            });
        }
        if let Some(normals) = &self.normals {
            if let Some(index) = normals.iter().position(|n| !n.is_finite()) {
                return Err(GeometryError::NonFinite {
                    path,
                    what: "normal",
                    index,
                    value: normals[index].to_array(),
                });
            }
        }
        for (index, triangle) in self.triangles.iter().enumerate() {
            if triangle.iter().any(|&i| i as usize >= self.positions.len()) {
                return Err(GeometryError::Parse {
                    path,
                    line: None,
                    message: format!("triangle {index} refers to a vertex that does not exist"),
                });
            }
            let [a, b, c] = self.corners(index);
            if is_degenerate(a, b, c) {
                return Err(GeometryError::Degenerate {
                    path,
                    index,
                    vertices: [a.to_array(), b.to_array(), c.to_array()],
                });
            }
        }
        Ok(())
    }

    /// The three corners of triangle `index`.
    pub fn corners(&self, index: usize) -> [DVec3; 3] {
        self.triangles[index].map(|i| self.positions[i as usize])
    }

    /// Applies an affine transform to positions, and its inverse transpose
    /// to normals (renormalised).
    pub fn transform(&mut self, transform: &DAffine3) {
        for p in &mut self.positions {
            *p = transform.transform_point3(*p);
        }
        if let Some(normals) = &mut self.normals {
            let normal_matrix: DMat3 = transform.matrix3.inverse().transpose();
            for n in normals.iter_mut() {
                *n = (normal_matrix * *n).normalize_or_zero();
            }
        }
        // A mirroring transform turns every triangle inside out.
        if transform.matrix3.determinant() < 0.0 {
            for t in &mut self.triangles {
                t.swap(1, 2);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn triangle() -> Mesh {
        Mesh {
            name: "t".into(),
            positions: vec![DVec3::ZERO, DVec3::X, DVec3::Y],
            normals: Some(vec![DVec3::Z; 3]),
            triangles: vec![[0, 1, 2]],
            material: 0,
        }
    }

    #[test]
    fn valid_triangle_passes() {
        assert_eq!(triangle().validate(Path::new("t")), Ok(()));
    }

    #[test]
    fn nan_vertex_and_degenerate_triangle_are_named() {
        let mut nan = triangle();
        nan.positions[1].y = f64::NAN;
        assert!(matches!(
            nan.validate(Path::new("t")),
            Err(GeometryError::NonFinite {
                what: "vertex",
                index: 1,
                ..
            })
        ));
        let mut flat = triangle();
        flat.positions[2] = DVec3::new(2.0, 0.0, 0.0);
        assert!(matches!(
            flat.validate(Path::new("t")),
            Err(GeometryError::Degenerate { index: 0, .. })
        ));
        let mut out_of_range = triangle();
        out_of_range.triangles[0][2] = 7;
        assert!(out_of_range.validate(Path::new("t")).is_err());
    }

    #[test]
    fn transform_moves_points_and_keeps_normals_perpendicular() {
        let mut mesh = triangle();
        let t = DAffine3::from_scale_rotation_translation(
            DVec3::new(2.0, 1.0, 1.0),
            glam::DQuat::from_rotation_x(0.3),
            DVec3::new(1.0, 2.0, 3.0),
        );
        mesh.transform(&t);
        let [a, b, c] = mesh.corners(0);
        let geometric = (b - a).cross(c - a).normalize();
        let n = mesh.normals.as_ref().unwrap()[0];
        assert!((geometric - n).length() < 1e-12);
        assert!((a - DVec3::new(1.0, 2.0, 3.0)).length() < 1e-12);
    }
}
