//! Triangle meshes: positions, optional smooth normals, one material.

use rustc_hash::FxHashMap;
use std::path::Path;

use glam::{DAffine3, DMat3, DVec3};
use smallvec::SmallVec;

use crate::error::GeometryError;

/// A triangle whose doubled area `|e₁ × e₂|` is below this fraction of its
/// longest edge squared is a sliver or a point: its plane is undefined (its
/// normal is rounding noise), so it cannot be shaded. Relative, so that the
/// test does not depend on the scene's units.
pub const DEGENERATE_TRIANGLE_TOLERANCE: f64 = 1e-10;

/// Corners closer than this fraction of the mesh's bounding-box diagonal
/// are one vertex for shadowing. Patch tessellations evaluate a shared
/// boundary from each patch and meet to rounding (~1e-16 relative); OBJ
/// files repeat a position per normal or texture seam exactly. 1e-9 welds
/// both and stays far below any feature a scene models.
pub const WELD_TOLERANCE: f64 = 1e-9;

/// The mesh's triangles with coincident corners welded, and which triangle
/// lies across each edge: what exact shadows need to give the boolean only
/// silhouette and boundary edges.
#[derive(Debug, Clone, PartialEq)]
pub struct Adjacency {
    /// Per position of the mesh, the welded position (the first position
    /// within [`WELD_TOLERANCE`] of it): triangles that share an edge share
    /// these values bit for bit.
    pub welded: Vec<DVec3>,
    /// `neighbours[t][k]`: the triangle across edge `k` (corners `k` and
    /// `k + 1`) of triangle `t`, when exactly one other triangle has it.
    pub neighbours: Vec<[Option<u32>; 3]>,
}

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

    /// Welds coincident corners (within [`WELD_TOLERANCE`] of the bounding
    /// box's diagonal) and links triangles across shared edges. A triangle
    /// two of whose corners weld into one is a [`GeometryError::Unweldable`]
    /// naming it. `origin` names the file or object in errors.
    pub fn adjacency(&self, origin: &Path) -> Result<Adjacency, GeometryError> {
        let lo = self
            .positions
            .iter()
            .copied()
            .fold(DVec3::INFINITY, DVec3::min);
        let hi = self
            .positions
            .iter()
            .copied()
            .fold(DVec3::NEG_INFINITY, DVec3::max);
        let tolerance = WELD_TOLERANCE * (hi - lo).length();
        let (ids, welded) = weld(&self.positions, tolerance);
        let mut corners = Vec::with_capacity(self.triangles.len());
        for (t, triangle) in self.triangles.iter().enumerate() {
            let corner = triangle.map(|i| ids[i as usize]);
            if (0..3).any(|k| corner[k] == corner[(k + 1) % 3]) {
                return Err(GeometryError::Unweldable {
                    path: origin.to_path_buf(),
                    index: t,
                    tolerance,
                });
            }
            corners.push(corner);
        }
        let neighbours = arealight::link_shared_edges(&corners);
        Ok(Adjacency { welded, neighbours })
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

/// Welded ids and positions: each position maps to the first earlier one
/// within `tolerance` (a hash grid of cells `tolerance` wide, searched in
/// the 27 cells around the position).
fn weld(positions: &[DVec3], tolerance: f64) -> (Vec<u32>, Vec<DVec3>) {
    let cell = |p: DVec3| -> [i64; 3] {
        if tolerance > 0.0 {
            (p / tolerance).floor().to_array().map(|c| c as i64)
        } else {
            p.to_array().map(|c| c.to_bits() as i64)
        }
    };
    let mut grid: FxHashMap<[i64; 3], SmallVec<[u32; 2]>> = FxHashMap::default();
    let mut ids = Vec::with_capacity(positions.len());
    let mut welded = Vec::with_capacity(positions.len());
    for (i, &p) in positions.iter().enumerate() {
        let c = cell(p);
        let mut found = None;
        'search: for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let key = [c[0] + dx, c[1] + dy, c[2] + dz];
                    if let Some(list) = grid.get(&key) {
                        if let Some(&j) = list
                            .iter()
                            .find(|&&j| (positions[j as usize] - p).length() <= tolerance)
                        {
                            found = Some(j);
                            break 'search;
                        }
                    }
                }
            }
        }
        let id = match found {
            Some(j) => ids[j as usize],
            None => {
                grid.entry(c).or_default().push(i as u32);
                i as u32
            }
        };
        ids.push(id);
        welded.push(positions[id as usize]);
    }
    (ids, welded)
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
    fn adjacency_welds_repeated_corners_and_links_shared_edges() {
        // Two triangles of a square, the shared diagonal's corners repeated
        // (as an OBJ seam would) and one nudged by rounding.
        let mesh = Mesh {
            name: "square".into(),
            positions: vec![
                DVec3::ZERO,
                DVec3::X,
                DVec3::new(1.0, 1.0, 0.0),
                DVec3::new(1.0, 1.0, 1e-14),
                DVec3::Y,
                DVec3::ZERO,
            ],
            normals: None,
            triangles: vec![[0, 1, 2], [5, 3, 4]],
            material: 0,
        };
        let adjacency = mesh.adjacency(Path::new("square")).unwrap();
        assert_eq!(adjacency.neighbours[0], [None, None, Some(1)]);
        assert_eq!(adjacency.neighbours[1], [Some(0), None, None]);
        assert_eq!(adjacency.welded[3], adjacency.welded[2]);
        assert_eq!(adjacency.welded[5], adjacency.welded[0]);
    }

    #[test]
    fn a_triangle_collapsed_by_the_weld_is_named() {
        let mut mesh = triangle();
        mesh.positions.push(DVec3::new(1000.0, 0.0, 0.0));
        mesh.positions[2] = DVec3::new(0.0, 1e-8, 0.0);
        mesh.normals = None;
        assert!(matches!(
            mesh.adjacency(Path::new("t")),
            Err(GeometryError::Unweldable { index: 0, .. })
        ));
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
