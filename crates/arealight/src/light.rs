//! Planar polygonal lights: validation and the front-face convention.
//!
//! A light is a simple planar polygon (convex or not) that emits from its
//! front face only, with constant radiance (a perfectly diffuse emitter,
//! Tanaka–Takahashi 1991, §2, eq. 3). The front face is the one from which
//! the vertices run counter-clockwise (right-hand rule: the front normal is
//! the normalised Newell normal).

use glam::DVec3;

use crate::error::{Error, Result};
use crate::geometry::newell_normal;
use crate::triangulate::{triangulate, Triangle, Triangles};

/// Largest distance of a vertex from the polygon's plane, relative to the
/// polygon's diameter, that is still accepted as planar. Lights read from
/// text files with 6–7 significant digits deviate by ~1e-7; anything much
/// larger is a modelling error the kernel cannot integrate exactly.
pub const PLANARITY_TOLERANCE: f64 = 1e-6;

/// Two consecutive vertices closer than this (relative to the diameter) are
/// one vertex: such an edge subtends no angle and is dropped.
pub const DUPLICATE_TOLERANCE: f64 = 1e-12;

/// A polygon whose Newell area is below this fraction of its diameter²
/// is collinear and has no area to emit from.
const ZERO_AREA_TOLERANCE: f64 = 1e-14;

/// A validated planar polygonal light.
#[derive(Debug, Clone, PartialEq)]
pub struct PolygonLight {
    vertices: Vec<DVec3>,
    normal: DVec3,
    area: f64,
    /// Ear-clipping triangulation, made once here for the sampling methods.
    triangles: Triangles,
}

impl PolygonLight {
    /// Validates a polygon: finite coordinates, at least 3 distinct vertices,
    /// non-zero area, planar within [`PLANARITY_TOLERANCE`]. Consecutive
    /// duplicate vertices (and a closing copy of the first) are removed;
    /// collinear vertices are kept.
    pub fn new(vertices: impl Into<Vec<DVec3>>) -> Result<Self> {
        let given: Vec<DVec3> = vertices.into();
        check_finite(&given)?;
        let diameter = diameter(&given);
        let vertices = without_duplicates(&given, diameter * DUPLICATE_TOLERANCE);
        if vertices.len() < 3 || diameter == 0.0 {
            return Err(Error::TooFewVertices {
                distinct: vertices.len(),
            });
        }
        let twice_area = newell_normal(&vertices);
        if twice_area.length() <= ZERO_AREA_TOLERANCE * diameter * diameter {
            return Err(Error::ZeroArea);
        }
        let normal = twice_area.normalize();
        check_planar(&vertices, normal, diameter)?;
        let mut light = Self {
            area: 0.5 * twice_area.length(),
            vertices,
            normal,
            triangles: Triangles::new(),
        };
        light.triangles = triangulate(&light);
        Ok(light)
    }

    /// The vertices, counter-clockwise seen from the front.
    pub fn vertices(&self) -> &[DVec3] {
        &self.vertices
    }

    /// Unit normal of the emitting (front) face.
    pub fn normal(&self) -> DVec3 {
        self.normal
    }

    /// Area of the polygon.
    pub fn area(&self) -> f64 {
        self.area
    }

    /// The polygon cut into triangles of its plane (ear clipping), each
    /// counter-clockwise about the front normal; their areas sum to the area.
    pub fn triangles(&self) -> &[Triangle] {
        &self.triangles
    }

    /// Signed distance of `point` from the light's plane, positive in front.
    pub fn signed_distance(&self, point: DVec3) -> f64 {
        (point - self.vertices[0]).dot(self.normal)
    }

    /// The same polygon moved by `offset`.
    pub fn translated(&self, offset: DVec3) -> Self {
        let mut light = Self {
            vertices: self.vertices.iter().map(|&v| v + offset).collect(),
            ..self.clone()
        };
        light.triangles = triangulate(&light);
        light
    }
}

fn check_finite(vertices: &[DVec3]) -> Result<()> {
    match vertices.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(Error::NonFinite {
            what: "light vertex",
            index,
            value: vertices[index].to_array(),
        }),
        None => Ok(()),
    }
}

/// Largest extent of the bounding box: a cheap proxy for the diameter.
fn diameter(vertices: &[DVec3]) -> f64 {
    let lo = vertices.iter().copied().fold(DVec3::INFINITY, DVec3::min);
    let hi = vertices
        .iter()
        .copied()
        .fold(DVec3::NEG_INFINITY, DVec3::max);
    if vertices.is_empty() {
        0.0
    } else {
        (hi - lo).max_element()
    }
}

fn without_duplicates(vertices: &[DVec3], epsilon: f64) -> Vec<DVec3> {
    let mut kept: Vec<DVec3> = Vec::with_capacity(vertices.len());
    for &v in vertices {
        if kept
            .last()
            .is_none_or(|&last| (v - last).length() > epsilon)
        {
            kept.push(v);
        }
    }
    while kept.len() > 1 && (kept[0] - kept[kept.len() - 1]).length() <= epsilon {
        kept.pop();
    }
    kept
}

fn check_planar(vertices: &[DVec3], normal: DVec3, diameter: f64) -> Result<()> {
    let centroid = vertices.iter().copied().sum::<DVec3>() / vertices.len() as f64;
    let (index, deviation) = vertices
        .iter()
        .map(|&v| ((v - centroid).dot(normal)).abs() / diameter)
        .enumerate()
        .fold(
            (0, 0.0),
            |best, (i, d)| if d > best.1 { (i, d) } else { best },
        );
    if deviation > PLANARITY_TOLERANCE {
        return Err(Error::NonPlanar {
            index,
            deviation,
            tolerance: PLANARITY_TOLERANCE,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Vec<DVec3> {
        vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ]
    }

    #[test]
    fn square_is_valid_with_up_normal() {
        let light = PolygonLight::new(square()).unwrap();
        assert!((light.normal() - DVec3::Z).length() < 1e-15);
        assert!((light.area() - 1.0).abs() < 1e-15);
        assert!(light.signed_distance(DVec3::new(0.5, 0.5, 2.0)) > 0.0);
    }

    #[test]
    fn duplicates_and_closing_vertex_are_dropped() {
        let mut v = square();
        v.insert(2, v[1]);
        v.push(v[0]);
        let light = PolygonLight::new(v).unwrap();
        assert_eq!(light.vertices().len(), 4);
    }

    #[test]
    fn collinear_vertices_are_kept() {
        let mut v = square();
        v.insert(1, DVec3::new(0.5, 0.0, 0.0));
        assert_eq!(PolygonLight::new(v).unwrap().vertices().len(), 5);
    }

    #[test]
    fn bad_polygons_are_rejected() {
        let two = vec![DVec3::ZERO, DVec3::X, DVec3::X];
        assert!(matches!(
            PolygonLight::new(two),
            Err(Error::TooFewVertices { distinct: 2 })
        ));
        let line = vec![DVec3::ZERO, DVec3::X, DVec3::X * 2.0];
        assert_eq!(PolygonLight::new(line), Err(Error::ZeroArea));
        let mut bent = square();
        bent[2].z = 0.01;
        assert!(matches!(
            PolygonLight::new(bent),
            Err(Error::NonPlanar { .. })
        ));
        let mut nan = square();
        nan[3].y = f64::NAN;
        assert!(matches!(
            PolygonLight::new(nan),
            Err(Error::NonFinite { index: 3, .. })
        ));
    }
}
