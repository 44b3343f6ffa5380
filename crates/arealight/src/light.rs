//! Planar polygonal lights: validation and the front-face convention.
//!
//! A light is a simple planar polygon (convex or not) that emits from its
//! front face only, with constant radiance (a perfectly diffuse emitter,
//! Tanaka–Takahashi 1991, §2, eq. 3). The front face is the one from which
//! the vertices run counter-clockwise (right-hand rule: the front normal is
//! the normalised Newell normal). Validation is [`Region::new`]'s.

use glam::DVec3;

use crate::error::Result;
use crate::region::Region;
use crate::triangulate::{triangulate, Triangle};

/// A validated planar polygonal light: a one-contour [`Region`] with its
/// triangulation.
///
/// This is the one place an outline is validated and triangulated: the
/// renderer, the scene loader and the sampling baselines use its checks
/// and its triangles.
#[derive(Debug, Clone, PartialEq)]
pub struct PolygonLight {
    region: Region,
}

impl PolygonLight {
    /// Validates a polygon: finite coordinates, at least 3 distinct
    /// vertices, non-zero area, planar within a relative 1e-6 of its size,
    /// and simple — an outline whose edges cross is
    /// [`crate::Error::SelfIntersecting`], naming both edges by their
    /// vertices' indices. Consecutive duplicate vertices (and a closing copy
    /// of the first) are removed; collinear vertices are kept.
    pub fn new(vertices: impl Into<Vec<DVec3>>) -> Result<Self> {
        let region = Region::new(vec![vertices.into()])?;
        let triangles = triangulate(region.outline(), region.normal());
        Ok(Self {
            region: region.with_triangles(triangles),
        })
    }

    /// The light as a region of its plane (one contour).
    pub fn region(&self) -> &Region {
        &self.region
    }

    /// The vertices, counter-clockwise seen from the front.
    pub fn vertices(&self) -> &[DVec3] {
        self.region.outline()
    }

    /// Unit normal of the emitting (front) face.
    pub fn normal(&self) -> DVec3 {
        self.region.normal()
    }

    /// Area of the polygon.
    pub fn area(&self) -> f64 {
        self.region.area()
    }

    /// The polygon cut into triangles of its plane (ear clipping), each
    /// counter-clockwise about the front normal; their areas sum to the area.
    pub fn triangles(&self) -> &[Triangle] {
        self.region.triangles()
    }

    /// Signed distance of `point` from the light's plane, positive in front.
    pub fn signed_distance(&self, point: DVec3) -> f64 {
        self.region.signed_distance(point)
    }

    /// The same polygon moved by `offset`.
    pub fn translated(&self, offset: DVec3) -> Self {
        let region = self.region.translated(offset);
        let triangles = triangulate(region.outline(), region.normal());
        Self {
            region: region.with_triangles(triangles),
        }
    }
}

impl AsRef<Region> for PolygonLight {
    fn as_ref(&self) -> &Region {
        &self.region
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Error;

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
