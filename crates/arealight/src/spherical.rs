//! The light projected onto the unit sphere around the shading point, and
//! clipping it to a hemisphere (Tanaka–Takahashi 1991, §3.2, eq. 14: the
//! integrands have no 1/r², so integrating over the projected region equals
//! integrating over the light).
//!
//! Orientation: a light seen from its front has vertices running
//! counter-clockwise seen from P (from inside the sphere). The inward
//! normal of edge `u_i → u_{i+1}`'s great circle is then
//! `ν_i = (u_{i+1} × u_i) / |u_{i+1} × u_i|`, pointing toward the region.

use glam::DVec3;
use smallvec::SmallVec;

use crate::fastmath;
use crate::geometry::normalize_scaled;

/// Inline capacity: lights up to this many vertices (after clipping) are
/// handled without heap allocation.
pub const INLINE_VERTICES: usize = 12;

/// An edge whose end points have `|u_i × u_{i+1}|` below this subtends an
/// angle under ~1e-14 rad. Its contribution to D is at most that angle/2π
/// and to S at most that angle × (n+1)/4π, so it is dropped rather than
/// given an ill-defined great-circle normal.
pub const MIN_EDGE_SINE: f64 = 1e-14;

/// Unit vectors of a spherical polygon.
pub type Vertices = SmallVec<[DVec3; INLINE_VERTICES]>;

/// One great-circle edge `u_a → u_b` of a spherical polygon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    /// Start vertex (unit).
    pub a: DVec3,
    /// End vertex (unit).
    pub b: DVec3,
    /// Unit inward normal ν of the edge's great-circle plane.
    pub normal: DVec3,
    /// Angle Θ subtended by the edge at the centre, in `(0, π)`.
    pub angle: f64,
}

/// A spherical polygon with its edges' great-circle data, kept consistent:
/// the edges are always those of the vertices (the fields are private and
/// every constructor builds both).
#[derive(Debug, Clone, Default)]
pub struct SphericalPolygon {
    /// The vertices (unit vectors), counter-clockwise seen from the centre.
    vertices: Vertices,
    /// The non-degenerate edges.
    edges: SmallVec<[Edge; INLINE_VERTICES]>,
}

impl SphericalPolygon {
    /// The vertices (unit vectors), counter-clockwise seen from the centre
    /// for a region, clockwise for a hole.
    #[inline]
    pub fn vertices(&self) -> &[DVec3] {
        &self.vertices
    }

    /// The non-degenerate edges, in order.
    #[inline]
    pub fn edges(&self) -> &[Edge] {
        &self.edges
    }

    /// Builds the edge data of the polygon with these unit vertices.
    #[inline]
    pub fn from_unit_vertices(vertices: Vertices) -> Self {
        let mut polygon = Self {
            vertices,
            edges: SmallVec::new(),
        };
        polygon.build_edges();
        polygon
    }

    /// Replaces this polygon by `vertices` clipped to `m · u ≥ 0`, reusing
    /// its storage (the hot path fills one polygon on the stack in place).
    #[inline]
    pub fn set_clipped(&mut self, vertices: &[DVec3], m: DVec3) {
        self.vertices.clear();
        self.edges.clear();
        clip_into(vertices, m, None, &mut self.vertices);
        self.build_edges();
    }

    /// As [`Self::set_clipped`], for `vertices` already clipped to the
    /// hemisphere `earlier · u ≥ 0`: an edge lying on that hemisphere's
    /// boundary circle is cut exactly at `±(m × earlier)/|m × earlier|`, the
    /// corner where the two circles meet. Interpolating along such an edge
    /// instead loses ~1e-16/|chord| of accuracy, which is 1e-7 rad when P
    /// lies 1e-9 from the light and both circles cut the light near P.
    #[inline]
    pub fn set_clipped_after(&mut self, vertices: &[DVec3], m: DVec3, earlier: DVec3) {
        self.vertices.clear();
        self.edges.clear();
        clip_into(vertices, m, Some(earlier), &mut self.vertices);
        self.build_edges();
    }

    /// Replaces this polygon by the planar `polygon` projected onto the
    /// unit sphere around `centre` (eq. 14) and clipped to `m · u ≥ 0`.
    /// The common case, every vertex already in the hemisphere, skips the
    /// clipper and its copy: the result is the same, as clipping keeps a
    /// polygon that lies wholly inside unchanged.
    #[inline]
    pub fn set_projected_clipped(&mut self, polygon: &[DVec3], centre: DVec3, m: DVec3) {
        debug_assert!(polygon.len() >= 3, "a contour has at least 3 vertices");
        debug_assert!((m.length() - 1.0).abs() < 1e-12, "unit clipping normal");
        self.vertices.clear();
        self.edges.clear();
        let mut inside = true;
        for &v in polygon {
            let u = project_point(v, centre);
            inside &= m.dot(u) >= 0.0;
            self.vertices.push(u);
        }
        if inside {
            self.build_edges();
        } else {
            let omega = std::mem::take(&mut self.vertices);
            self.set_clipped(&omega, m);
        }
    }

    #[inline]
    fn build_edges(&mut self) {
        let m = self.vertices.len();
        if m < 3 {
            return;
        }
        for i in 0..m {
            let j = if i + 1 == m { 0 } else { i + 1 };
            if let Some(edge) = Edge::new(self.vertices[i], self.vertices[j]) {
                self.edges.push(edge);
            }
        }
    }

    /// Projects a planar polygon onto the unit sphere around `centre`.
    #[inline]
    pub fn project(polygon: &[DVec3], centre: DVec3) -> Vertices {
        polygon.iter().map(|&v| project_point(v, centre)).collect()
    }

    /// True when no edge survived (empty or degenerate region).
    pub fn is_empty(&self) -> bool {
        self.edges.is_empty()
    }
}

/// `(v − centre)/|v − centre|`, overflow- and underflow-safe; the zero
/// vector when `v = centre` (its edges then have no length and are dropped).
#[inline]
fn project_point(v: DVec3, centre: DVec3) -> DVec3 {
    normalize_scaled(v - centre).unwrap_or(DVec3::ZERO)
}

impl Edge {
    /// The edge `a → b`, or `None` when it subtends a negligible angle.
    #[inline]
    pub fn new(a: DVec3, b: DVec3) -> Option<Self> {
        let c = b.cross(a);
        let sine = c.length();
        if sine < MIN_EDGE_SINE {
            return None;
        }
        Some(Self {
            a,
            b,
            normal: c * sine.recip(),
            angle: fastmath::atan2(sine, a.dot(b)),
        })
    }
}

/// Clips a spherical polygon to the hemisphere `m · u ≥ 0` (Sutherland–
/// Hodgman). Great-circle arcs are the central projections of the chords
/// between their end points, so clipping the chords by the plane through
/// the centre and re-normalising is exact.
#[inline]
pub fn clip_to_hemisphere(vertices: &[DVec3], m: DVec3) -> Vertices {
    let mut out = Vertices::new();
    clip_into(vertices, m, None, &mut out);
    out
}

/// A vertex within this distance (in radians) of a clipping circle lies on
/// it: vertices made by clipping are on it to rounding (~1e-16 divided by
/// the chord they were interpolated on), original ones may be exactly on it.
pub const ON_CIRCLE: f64 = 1e-10;

/// Two clipping circles whose planes' normals make an angle below this
/// (sine) have no well-defined corner; the crossing is interpolated.
const MIN_CORNER_SINE: f64 = 1e-6;

#[inline]
fn clip_into(vertices: &[DVec3], m: DVec3, earlier: Option<DVec3>, out: &mut Vertices) {
    let count = vertices.len();
    for i in 0..count {
        let (a, b) = (vertices[i], vertices[(i + 1) % count]);
        let (da, db) = (m.dot(a), m.dot(b));
        if da >= 0.0 {
            out.push(a);
        }
        // Strictly opposite sides only: a vertex on the plane is kept once.
        if (da > 0.0 && db < 0.0) || (da < 0.0 && db > 0.0) {
            out.push(crossing(a, b, da, db, m, earlier));
        }
    }
}

/// Where the arc `a → b` crosses the plane `m · u = 0`.
#[inline]
fn crossing(a: DVec3, b: DVec3, da: f64, db: f64, m: DVec3, earlier: Option<DVec3>) -> DVec3 {
    if let Some(g) = earlier {
        let axis = m.cross(g);
        let on_circle = g.dot(a).abs() <= ON_CIRCLE && g.dot(b).abs() <= ON_CIRCLE;
        // Nearly coincident circles have no well-defined corner: interpolate.
        if on_circle && axis.length_squared() > MIN_CORNER_SINE * MIN_CORNER_SINE {
            // The arc lies on the circle g · u = 0: the two circles' corner,
            // on the arc's side (arcs are shorter than π).
            let corner = axis.normalize();
            return if corner.dot(a + b) >= 0.0 {
                corner
            } else {
                -corner
            };
        }
    }
    let t = da / (da - db);
    // The chord stays ≥ |sin| away from the centre for edges < π.
    (a + t * (b - a)).normalize()
}

/// True when every vertex lies in the closed hemisphere `m · u ≥ 0`.
pub fn inside_hemisphere(vertices: &[DVec3], m: DVec3) -> bool {
    vertices.iter().all(|&u| m.dot(u) >= 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad_above() -> Vertices {
        // Square at z = 1 facing down toward the origin: counter-clockwise
        // around its front normal −z.
        let corners = [
            DVec3::new(1.0, 0.0, 1.0),
            DVec3::new(0.0, -1.0, 1.0),
            DVec3::new(-1.0, 0.0, 1.0),
            DVec3::new(0.0, 1.0, 1.0),
        ];
        SphericalPolygon::project(&corners, DVec3::ZERO)
    }

    #[test]
    fn inward_normals_point_into_the_region() {
        let poly = SphericalPolygon::from_unit_vertices(quad_above());
        assert_eq!(poly.edges().len(), 4);
        for e in poly.edges() {
            assert!(e.normal.dot(DVec3::Z) > 0.0);
        }
    }

    #[test]
    fn clipping_halves_a_symmetric_quad() {
        // The diamond's half x ≥ 0 is the triangle of its three vertices there.
        let clipped = clip_to_hemisphere(&quad_above(), DVec3::X);
        assert_eq!(clipped.len(), 3);
        assert!(clipped
            .iter()
            .all(|u| u.x >= -1e-16 && (u.length() - 1.0).abs() < 1e-15));
        let none = clip_to_hemisphere(&quad_above(), -DVec3::Z);
        assert!(none.is_empty());
        assert!(inside_hemisphere(&quad_above(), DVec3::Z));
    }

    #[test]
    fn second_clip_cuts_an_edge_on_the_first_circle_at_the_corner() {
        // Planes x = −0.3 z and y = −0.3 z cut the diamond; they meet at
        // (−0.3, −0.3, 1), inside it.
        let n = DVec3::new(1.0, 0.0, 0.3).normalize();
        let w = DVec3::new(0.0, 1.0, 0.3).normalize();
        let mut lit = SphericalPolygon::default();
        lit.set_clipped(&quad_above(), n);
        let mut lobe = SphericalPolygon::default();
        lobe.set_clipped_after(lit.vertices(), w, n);
        let corner = w.cross(n).normalize();
        let corner = if corner.z > 0.0 { corner } else { -corner };
        let nearest = lobe
            .vertices()
            .iter()
            .map(|u| (*u - corner).length())
            .fold(f64::INFINITY, f64::min);
        assert!(nearest < 1e-15, "corner missed by {nearest:e}");
        // Coincident circles fall back to interpolation: no NaN.
        let mut same = SphericalPolygon::default();
        same.set_clipped_after(lit.vertices(), n, n);
        assert!(same.vertices().iter().all(|u| u.is_finite()));
    }

    #[test]
    fn degenerate_edges_are_dropped() {
        let mut v = quad_above();
        let dup = v[1];
        v.insert(1, dup);
        let poly = SphericalPolygon::from_unit_vertices(v);
        assert_eq!(poly.edges().len(), 4);
    }
}
