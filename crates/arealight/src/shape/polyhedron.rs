//! Convex polyhedral lights by their silhouette (Tanaka–Takahashi 1991,
//! §4.5: a Lambertian polyhedron of uniform radiance is seen from P as the
//! region inside its silhouette).
//!
//! From P outside a convex polyhedron, the faces facing P project onto the
//! unit sphere without overlap and tile the region inside the silhouette:
//! the loop of edges between a face facing P and one facing away. D and S
//! over that one loop equal the sum over the front faces (their shared
//! edges cancel), at the cost of the silhouette's edges only.

use glam::DVec3;
use smallvec::SmallVec;

use crate::error::{Error, Result};
use crate::geometry::newell_normal;
use crate::region::PLANARITY_TOLERANCE;

use super::Outline;

/// A vertex farther than this fraction of the diameter outside a face's
/// plane makes the polyhedron non-convex: text files with 6–7 digits stay
/// ~1e-7 inside, as for the planarity tolerance of regions.
pub const CONVEXITY_TOLERANCE: f64 = 1e-6;

/// A closed convex polyhedron emitting outward from every face.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvexPolyhedron {
    vertices: Vec<DVec3>,
    faces: Vec<Face>,
    /// Vertex indices of all faces, face after face, counter-clockwise seen
    /// from outside.
    corners: Vec<u32>,
    /// For corner c of face f (the edge from it to the next corner), the
    /// face across that edge.
    across: Vec<u32>,
}

/// One face: its corners' range and its outward plane `normal·x = offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Face {
    pub start: u32,
    pub len: u32,
    pub normal: DVec3,
    pub offset: f64,
}

/// One edge of the silhouette, as vertex indices, in the direction of the
/// front face it bounds.
#[derive(Debug, Clone, Copy)]
struct SilhouetteEdge {
    from: u32,
    to: u32,
}

impl ConvexPolyhedron {
    /// Validates a closed convex polyhedron given as vertices and faces
    /// (vertex indices, counter-clockwise seen from outside): finite
    /// coordinates, faces of ≥ 3 vertices with indices in range, planar
    /// faces, every edge shared by exactly two faces in opposite
    /// directions, positive volume and every vertex inside every face's
    /// plane. Errors name the face, edge or vertex.
    pub fn new(vertices: Vec<DVec3>, faces: &[Vec<usize>]) -> Result<Self> {
        if let Some(i) = vertices.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                what: "mesh vertex",
                index: i,
                value: vertices[i].to_array(),
            });
        }
        let diameter = bounding_diameter(&vertices);
        let mut corners = Vec::new();
        let mut built = Vec::with_capacity(faces.len());
        for (f, face) in faces.iter().enumerate() {
            built.push(check_face(&vertices, f, face, diameter)?);
            corners.extend(face.iter().map(|&i| i as u32));
            let last = built.len() - 1;
            built[last].start = (corners.len() - face.len()) as u32;
        }
        if built.len() < 4 {
            return Err(invalid(format!(
                "a closed polyhedron needs at least 4 faces, got {}",
                built.len()
            )));
        }
        let across = match_edges(&built, &corners)?;
        let solid = Self {
            vertices,
            faces: built,
            corners,
            across,
        };
        solid.check_convex(diameter)?;
        Ok(solid)
    }

    /// The axis-aligned box `[min, max]` as six quadrilateral faces.
    pub fn cuboid(min: DVec3, max: DVec3) -> Result<Self> {
        if !(min.cmplt(max).all()) {
            return Err(Error::InvalidParameter {
                what: "max",
                reason: format!(
                    "must exceed min in every coordinate (min {:?}, max {:?})",
                    min.to_array(),
                    max.to_array()
                ),
            });
        }
        Self::new(cuboid_vertices(min, max).to_vec(), &cuboid_faces())
    }

    /// The same polyhedron with every vertex mapped by `map` (an affine
    /// transform that keeps orientation, such as a scene object transform),
    /// validated again.
    pub fn transformed(&self, map: impl Fn(DVec3) -> DVec3) -> Result<Self> {
        let vertices = self.vertices.iter().map(|&v| map(v)).collect();
        Self::new(vertices, &self.face_lists())
    }

    /// The vertices.
    pub fn vertices(&self) -> &[DVec3] {
        &self.vertices
    }

    /// The faces as vertex-index lists, counter-clockwise from outside.
    pub fn face_lists(&self) -> Vec<Vec<usize>> {
        self.faces
            .iter()
            .map(|f| self.face_corners(f).iter().map(|&i| i as usize).collect())
            .collect()
    }

    /// Number of faces.
    pub fn face_count(&self) -> usize {
        self.faces.len()
    }

    /// The vertices of face `f`, counter-clockwise from outside.
    pub fn face(&self, f: usize) -> impl ExactSizeIterator<Item = DVec3> + '_ {
        self.face_corners(&self.faces[f])
            .iter()
            .map(|&i| self.vertices[i as usize])
    }

    /// Signed distance of `p` from face `f`'s plane, positive outside.
    pub fn face_distance(&self, f: usize, p: DVec3) -> f64 {
        let face = &self.faces[f];
        face.normal.dot(p) - face.offset
    }

    /// The outward unit normal of face `f`.
    pub(crate) fn face_normal(&self, f: usize) -> DVec3 {
        self.faces[f].normal
    }

    fn face_corners(&self, f: &Face) -> &[u32] {
        &self.corners[f.start as usize..(f.start + f.len) as usize]
    }

    /// The silhouette seen from `p`, projected from P onto the plane of the
    /// face P lies farthest in front of; `None` when P is inside or on the
    /// surface (no face in front).
    pub(crate) fn outline(&self, p: DVec3) -> Option<Outline> {
        let front: SmallVec<[bool; 32]> = self
            .faces
            .iter()
            .map(|f| f.normal.dot(p) - f.offset > 0.0)
            .collect();
        let (plane, depth) = self
            .faces
            .iter()
            .filter(|f| f.normal.dot(p) - f.offset > 0.0)
            .map(|f| (f, f.normal.dot(p) - f.offset))
            .fold(None, |best: Option<(&Face, f64)>, c| match best {
                Some(b) if b.1 >= c.1 => Some(b),
                _ => Some(c),
            })?;
        let project = |x: DVec3| p + (x - p) * (depth / (p - x).dot(plane.normal));
        let mut edges: SmallVec<[SilhouetteEdge; 32]> = SmallVec::new();
        for (f, face) in self.faces.iter().enumerate() {
            if !front[f] {
                continue;
            }
            let corners = self.face_corners(face);
            for (i, &from) in corners.iter().enumerate() {
                let across = self.across[face.start as usize + i] as usize;
                if !front[across] {
                    let to = corners[(i + 1) % corners.len()];
                    edges.push(SilhouetteEdge { from, to });
                }
            }
        }
        let contours = match chain(&mut edges) {
            Some(order) => vec![order
                .iter()
                .map(|&v| project(self.vertices[v as usize]))
                .collect()],
            // A pinched silhouette (P on the planes of several faces at
            // once): the front faces tile the same region.
            None => self
                .faces
                .iter()
                .zip(&front)
                .filter(|(_, &is_front)| is_front)
                .map(|(face, _)| {
                    self.face_corners(face)
                        .iter()
                        .map(|&v| project(self.vertices[v as usize]))
                        .collect()
                })
                .collect(),
        };
        Some(Outline {
            normal: plane.normal,
            contours,
        })
    }

    fn check_convex(&self, diameter: f64) -> Result<()> {
        // Outward orientation: the volume Σ (offset · area)/3 is positive.
        let volume: f64 = self
            .faces
            .iter()
            .map(|f| {
                let pts: SmallVec<[DVec3; 8]> = self
                    .face_corners(f)
                    .iter()
                    .map(|&i| self.vertices[i as usize])
                    .collect();
                f.offset * 0.5 * newell_normal(&pts).length() / 3.0
            })
            .sum();
        if volume.is_nan() || volume <= 0.0 {
            return Err(invalid(format!(
                "faces must run counter-clockwise seen from outside (volume {volume:e})"
            )));
        }
        for (f, face) in self.faces.iter().enumerate() {
            for (v, &x) in self.vertices.iter().enumerate() {
                let outside = face.normal.dot(x) - face.offset;
                if outside > CONVEXITY_TOLERANCE * diameter {
                    return Err(invalid(format!(
                        "not convex: vertex {v} lies {outside:.3e} outside the plane of face {f} \
                         (meshes must be convex)"
                    )));
                }
            }
        }
        Ok(())
    }
}

/// Orders the silhouette edges into one loop of vertex indices; `None`
/// unless they form exactly one simple loop.
fn chain(edges: &mut [SilhouetteEdge]) -> Option<SmallVec<[u32; 32]>> {
    if edges.len() < 3 {
        return None;
    }
    edges.sort_unstable_by_key(|e| e.from);
    if edges.windows(2).any(|w| w[0].from == w[1].from) {
        return None;
    }
    let mut order = SmallVec::new();
    let mut at = edges[0];
    for _ in 0..edges.len() {
        order.push(at.from);
        let next = edges.binary_search_by_key(&at.to, |e| e.from).ok()?;
        at = edges[next];
    }
    (at.from == edges[0].from).then_some(order)
}

pub(super) fn invalid(reason: String) -> Error {
    Error::InvalidParameter {
        what: "mesh",
        reason,
    }
}

pub(super) fn bounding_diameter(vertices: &[DVec3]) -> f64 {
    let lo = vertices.iter().copied().fold(DVec3::INFINITY, DVec3::min);
    let hi = vertices
        .iter()
        .copied()
        .fold(DVec3::NEG_INFINITY, DVec3::max);
    (hi - lo).max_element().max(0.0)
}

pub(super) fn check_face(
    vertices: &[DVec3],
    f: usize,
    face: &[usize],
    diameter: f64,
) -> Result<Face> {
    if face.len() < 3 {
        return Err(invalid(format!(
            "face {f} has {} vertices (needs at least 3)",
            face.len()
        )));
    }
    if let Some(&i) = face.iter().find(|&&i| i >= vertices.len()) {
        return Err(invalid(format!(
            "face {f} uses vertex {i}, but there are only {}",
            vertices.len()
        )));
    }
    let pts: SmallVec<[DVec3; 8]> = face.iter().map(|&i| vertices[i]).collect();
    let twice_area = newell_normal(&pts);
    let length = twice_area.length();
    if length.is_nan() || length <= 1e-14 * diameter * diameter {
        return Err(invalid(format!("face {f} has zero area")));
    }
    let normal = twice_area.normalize();
    let centroid = pts.iter().copied().sum::<DVec3>() / pts.len() as f64;
    for (k, &x) in pts.iter().enumerate() {
        let off = (x - centroid).dot(normal).abs();
        if off > PLANARITY_TOLERANCE * diameter {
            return Err(invalid(format!(
                "face {f} is not planar: its vertex {} is {off:.3e} off its plane",
                face[k]
            )));
        }
    }
    Ok(Face {
        start: 0,
        len: face.len() as u32,
        normal,
        offset: normal.dot(centroid),
    })
}

/// For every corner (edge to the next corner), the face across it; each
/// directed edge must appear once and its reverse once.
pub(super) fn match_edges(faces: &[Face], corners: &[u32]) -> Result<Vec<u32>> {
    let mut directed: Vec<(u32, u32, u32, u32)> = Vec::with_capacity(corners.len());
    for (f, face) in faces.iter().enumerate() {
        let c = &corners[face.start as usize..(face.start + face.len) as usize];
        for i in 0..c.len() {
            let (a, b) = (c[i], c[(i + 1) % c.len()]);
            if a == b {
                return Err(invalid(format!("face {f} repeats vertex {a}")));
            }
            directed.push((a, b, f as u32, face.start + i as u32));
        }
    }
    directed.sort_unstable();
    if let Some(w) = directed
        .windows(2)
        .find(|w| w[0].0 == w[1].0 && w[0].1 == w[1].1)
    {
        return Err(invalid(format!(
            "edge {}→{} is used in the same direction by faces {} and {} \
             (inconsistent orientation or a non-manifold edge)",
            w[0].0, w[0].1, w[0].2, w[1].2
        )));
    }
    let mut across = vec![0; corners.len()];
    for &(a, b, f, corner) in &directed {
        match directed.binary_search_by(|e| (e.0, e.1).cmp(&(b, a))) {
            Ok(j) => across[corner as usize] = directed[j].2,
            Err(_) => {
                return Err(invalid(format!(
                    "not closed: edge {a}→{b} of face {f} has no face on its other side"
                )))
            }
        }
    }
    Ok(across)
}

fn cuboid_vertices(min: DVec3, max: DVec3) -> [DVec3; 8] {
    std::array::from_fn(|i| {
        DVec3::new(
            if i & 1 == 0 { min.x } else { max.x },
            if i & 2 == 0 { min.y } else { max.y },
            if i & 4 == 0 { min.z } else { max.z },
        )
    })
}

/// The six faces of [`cuboid_vertices`], counter-clockwise from outside.
fn cuboid_faces() -> Vec<Vec<usize>> {
    vec![
        vec![0, 4, 6, 2], // x = min
        vec![1, 3, 7, 5], // x = max
        vec![0, 1, 5, 4], // y = min
        vec![2, 6, 7, 3], // y = max
        vec![0, 2, 3, 1], // z = min
        vec![4, 5, 7, 6], // z = max
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cuboid_is_valid_and_outward() {
        let b = ConvexPolyhedron::cuboid(DVec3::ZERO, DVec3::new(1.0, 2.0, 3.0)).unwrap();
        assert_eq!(b.face_count(), 6);
        assert!(b.face_distance(5, DVec3::new(0.5, 0.5, 4.0)) > 0.0);
        // From a corner direction three faces face P: a 6-edge silhouette.
        let o = b.outline(DVec3::new(3.0, 4.0, 5.0)).unwrap();
        assert_eq!(o.contours.len(), 1);
        assert_eq!(o.contours[0].len(), 6);
        assert!(b.outline(DVec3::new(0.5, 0.5, 0.5)).is_none());
    }

    #[test]
    fn bad_meshes_are_named() {
        let v = cuboid_vertices(DVec3::ZERO, DVec3::ONE).to_vec();
        let mut faces = cuboid_faces();
        faces.pop();
        let err = ConvexPolyhedron::new(v.clone(), &faces).unwrap_err();
        assert!(err.to_string().contains("not closed"), "{err}");
        let mut faces = cuboid_faces();
        faces[2].reverse();
        let err = ConvexPolyhedron::new(v.clone(), &faces).unwrap_err();
        assert!(err.to_string().contains("same direction"), "{err}");
        let mut faces = cuboid_faces();
        faces[0][1] = 9;
        let err = ConvexPolyhedron::new(v.clone(), &faces).unwrap_err();
        assert!(err.to_string().contains("face 0 uses vertex 9"), "{err}");
        let inward: Vec<Vec<usize>> = cuboid_faces()
            .into_iter()
            .map(|mut f| {
                f.reverse();
                f
            })
            .collect();
        let err = ConvexPolyhedron::new(v.clone(), &inward).unwrap_err();
        assert!(err.to_string().contains("counter-clockwise"), "{err}");
        // A dent: vertex 7 pushed inside makes faces non-planar or the
        // solid non-convex.
        let mut dented = v.clone();
        dented[7] = DVec3::splat(0.6);
        assert!(ConvexPolyhedron::new(dented, &cuboid_faces()).is_err());
        assert!(ConvexPolyhedron::cuboid(DVec3::ONE, DVec3::ZERO).is_err());
    }
}
