//! Mesh lights that are not convex, or not closed (Tanaka–Takahashi 1991,
//! §4.5; exact by the visibility machinery of Tanaka & Takahashi 1997).
//!
//! Seen from P, the front faces of a non-convex polyhedron overlap, so
//! their sum would count some directions twice. Per front face f, the part
//! of f that P sees past the mesh's other faces is exact: every direction
//! of the light is then counted once, on the face it meets first. So each
//! front face is one piece, in its own plane (beyond it lies only what is
//! behind f), with the mesh's other faces as occluders besides the scene's.
//! An open mesh emits from the front (counter-clockwise) side of each face,
//! and its faces block one another from either side. Closed convex meshes
//! are [`super::ConvexPolyhedron`]s, shaded by their silhouette.
//!
//! Cost: per point and front face, a visibility query over the other faces
//! (quadratic in the face count): meant for lamp shades and fixtures of
//! tens to hundreds of faces.

use glam::DVec3;

use super::polyhedron::{bounding_diameter, check_face, invalid, match_edges};
use crate::error::{Error, Result};
use crate::region::Region;
use crate::triangulate::triangulate;
use crate::visibility::{weld_triangles, Occluder};

/// A polyhedral mesh light: closed (emitting outward, possibly non-convex)
/// or open (each face emitting from its front).
#[derive(Debug, Clone, PartialEq)]
pub struct MeshLight {
    vertices: Vec<DVec3>,
    /// Per face: its vertices (counter-clockwise seen from the emitting
    /// side) and unit normal.
    faces: Vec<MeshFace>,
    /// Every face's triangles, welded, for self-occlusion.
    occluders: Vec<Occluder>,
    /// The face of each triangle in `occluders`.
    owner: Vec<u32>,
    /// The faces as given (vertex indices).
    face_lists: Vec<Vec<usize>>,
    closed: bool,
}

#[derive(Debug, Clone, PartialEq)]
struct MeshFace {
    vertices: Vec<DVec3>,
    normal: DVec3,
    offset: f64,
}

impl MeshLight {
    /// Validates a mesh light given as vertices and faces (vertex indices,
    /// counter-clockwise seen from the emitting side): finite coordinates,
    /// faces of ≥ 3 vertices with indices in range, planar, simple and of
    /// non-zero area. With `closed`, also a valid polyhedron: every edge
    /// shared by exactly two faces in opposite directions, positive volume
    /// (faces outward). Errors name the face, edge or vertex. (A closed
    /// mesh's faces are assumed not to cross one another.)
    pub fn new(vertices: Vec<DVec3>, faces: &[Vec<usize>], closed: bool) -> Result<Self> {
        if let Some(i) = vertices.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                what: "mesh vertex",
                index: i,
                value: vertices[i].to_array(),
            });
        }
        if faces.is_empty() {
            return Err(invalid("a mesh light needs at least one face".into()));
        }
        let diameter = bounding_diameter(&vertices);
        let mut checked = Vec::with_capacity(faces.len());
        let mut corners = Vec::new();
        for (f, face) in faces.iter().enumerate() {
            let mut c = check_face(&vertices, f, face, diameter)?;
            c.start = corners.len() as u32;
            corners.extend(face.iter().map(|&i| i as u32));
            checked.push(c);
        }
        if closed {
            match_edges(&checked, &corners)?;
            let volume: f64 = faces
                .iter()
                .map(|face| {
                    let p: Vec<DVec3> = face.iter().map(|&i| vertices[i]).collect();
                    (1..p.len() - 1)
                        .map(|k| p[0].dot(p[k].cross(p[k + 1])) / 6.0)
                        .sum::<f64>()
                })
                .sum();
            if volume.is_nan() || volume <= 0.0 {
                return Err(invalid(format!(
                    "faces must run counter-clockwise seen from outside (volume {volume:e})"
                )));
            }
        }
        let mut mesh_faces = Vec::with_capacity(faces.len());
        let mut triangles = Vec::new();
        let mut owner = Vec::new();
        for (f, (face, c)) in faces.iter().zip(&checked).enumerate() {
            let points: Vec<DVec3> = face.iter().map(|&i| vertices[i]).collect();
            if points.len() > 3 {
                Region::new(vec![points.clone()]).map_err(|e| {
                    invalid(format!("face {f} is not a simple planar polygon: {e}"))
                })?;
            }
            for t in triangulate(&points, c.normal) {
                triangles.push([t.a, t.b, t.c]);
                owner.push(f as u32);
            }
            mesh_faces.push(MeshFace {
                vertices: points,
                normal: c.normal,
                offset: c.offset,
            });
        }
        let occluders = weld_triangles(&triangles)?;
        Ok(Self {
            vertices,
            faces: mesh_faces,
            occluders,
            owner,
            face_lists: faces.to_vec(),
            closed,
        })
    }

    /// The same mesh with every vertex mapped by `map` (an affine
    /// transform keeping orientation), validated again.
    pub fn transformed(&self, map: impl Fn(DVec3) -> DVec3) -> Result<Self> {
        let vertices = self.vertices.iter().map(|&v| map(v)).collect();
        Self::new(vertices, &self.face_lists, self.closed)
    }

    /// The faces as vertex-index lists, counter-clockwise seen from their
    /// emitting side.
    pub fn face_lists(&self) -> &[Vec<usize>] {
        &self.face_lists
    }

    /// Whether the mesh was declared (and validated) closed.
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// The vertices.
    pub fn vertices(&self) -> &[DVec3] {
        &self.vertices
    }

    /// Number of faces.
    pub fn face_count(&self) -> usize {
        self.faces.len()
    }

    /// The vertices of face `f`, counter-clockwise seen from its emitting
    /// side.
    pub fn face(&self, f: usize) -> &[DVec3] {
        &self.faces[f].vertices
    }

    /// Signed distance of `p` from face `f`'s plane, positive on its
    /// emitting side.
    pub fn face_distance(&self, f: usize, p: DVec3) -> f64 {
        self.faces[f].normal.dot(p) - self.faces[f].offset
    }

    /// The unit normal of face `f`'s emitting side.
    pub fn face_normal(&self, f: usize) -> DVec3 {
        self.faces[f].normal
    }

    /// Every face's triangles, counter-clockwise seen from the emitting
    /// side (for display and ray casting).
    pub fn triangles(&self) -> impl ExactSizeIterator<Item = [DVec3; 3]> + '_ {
        self.occluders.iter().map(|o| o.vertices)
    }

    /// The faces `p` lies in front of, each as a region in its own plane.
    pub(crate) fn front_faces(&self, p: DVec3) -> impl Iterator<Item = (usize, Region)> + '_ {
        (0..self.faces.len())
            .filter(move |&f| self.face_distance(f, p) > 0.0)
            .map(|f| {
                let face = &self.faces[f];
                (
                    f,
                    Region::from_trusted(face.normal, vec![face.vertices.clone()]),
                )
            })
    }

    /// `scene` followed by the mesh's triangles other than face `f`'s (with
    /// their adjacency, renumbered; links into face f cut), into `out`.
    pub(crate) fn occluders_for_face(&self, f: usize, scene: &[Occluder], out: &mut Vec<Occluder>) {
        out.clear();
        out.extend_from_slice(scene);
        let base = scene.len() as u32;
        // New index of each mesh triangle (None for face f's).
        let mut index = Vec::with_capacity(self.occluders.len());
        let mut next = base;
        for &o in &self.owner {
            if o as usize == f {
                index.push(None);
            } else {
                index.push(Some(next));
                next += 1;
            }
        }
        for (t, occluder) in self.occluders.iter().enumerate() {
            if index[t].is_some() {
                out.push(Occluder {
                    vertices: occluder.vertices,
                    neighbours: occluder
                        .neighbours
                        .map(|n| n.and_then(|n| index[n as usize])),
                });
            }
        }
    }

    /// The first crossing of the ray with any face (from either side),
    /// and whether it is a face's emitting side.
    pub(crate) fn first_hit(&self, o: DVec3, u: DVec3) -> Option<(f64, bool)> {
        let mut best: Option<(f64, bool)> = None;
        for (t, occluder) in self.occluders.iter().enumerate() {
            if let Some(distance) = ray_triangle(o, u, occluder.vertices) {
                if best.is_none_or(|b| distance < b.0) {
                    let front = self.faces[self.owner[t] as usize].normal.dot(u) < 0.0;
                    best = Some((distance, front));
                }
            }
        }
        best
    }
}

/// Ray–triangle distance (Möller–Trumbore), either side; `None` on a miss.
fn ray_triangle(o: DVec3, u: DVec3, [a, b, c]: [DVec3; 3]) -> Option<f64> {
    let (e1, e2) = (b - a, c - a);
    let h = u.cross(e2);
    let det = e1.dot(h);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let s = o - a;
    let v1 = s.dot(h) / det;
    if !(0.0..=1.0).contains(&v1) {
        return None;
    }
    let q = s.cross(e1);
    let v2 = u.dot(q) / det;
    if v2 < 0.0 || v1 + v2 > 1.0 {
        return None;
    }
    let t = e2.dot(q) / det;
    (t > 0.0).then_some(t)
}
