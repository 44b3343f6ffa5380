//! Triangulation of a planar polygon, or of a region with holes.
//!
//! The sampling baselines (point lights, Tanaka–Takahashi 1991 §4.4, and
//! Monte Carlo after Arvo 1995) work on triangles, so a light — convex or
//! not, such as the star of the paper's Fig. 7–8 — is first cut into
//! triangles of its own plane. The triangulation does not depend on the
//! shading point; it costs O(m³) for m vertices (a few hundred flops for a
//! ten-vertex star) and allocates nothing for lights of up to
//! [`INLINE_VERTICES`] vertices.
//!
//! A region of several contours (outer boundaries and holes) is cut by the
//! `earcutr` crate (Mapbox's earcut: ear clipping with holes bridged to
//! their outer boundary), one outer boundary with its holes at a time.
//!
//! Robustness: collinear vertices (which [`crate::PolygonLight`] keeps) and
//! vertices that become collinear while clipping are removed before they
//! can form zero-area ears; a vertex lying on a candidate diagonal blocks
//! that ear; and if rounding leaves no valid ear, the most convex vertex is
//! clipped anyway, so the loop always ends with m − 2 triangles or fewer.

use glam::{DVec2, DVec3};
use smallvec::SmallVec;

use crate::geometry::plane_basis;
use crate::spherical::INLINE_VERTICES;

/// Inline capacity for the triangles of a light: a polygon with
/// [`INLINE_VERTICES`] vertices has at most that many minus two.
pub const INLINE_TRIANGLES: usize = INLINE_VERTICES - 2;

/// Three consecutive vertices whose turn `|(b − a) × (c − b)|` is below this
/// fraction of the polygon's diameter² are collinear: a vertex there adds
/// no area (a triangle of this relative area is ~1e-12 of the light's), and
/// an ear through it would be a zero-area sliver with an undefined normal.
pub const COLLINEAR_TOLERANCE: f64 = 1e-12;

/// A planar triangle of a light, counter-clockwise about the light's front
/// normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Triangle {
    /// First vertex.
    pub a: DVec3,
    /// Second vertex.
    pub b: DVec3,
    /// Third vertex.
    pub c: DVec3,
}

/// The triangles of one light.
pub type Triangles = SmallVec<[Triangle; INLINE_TRIANGLES]>;

/// Vertex positions in the light's plane.
type Plane2 = SmallVec<[DVec2; INLINE_VERTICES]>;

/// Indices into the light's vertices.
type Indices = SmallVec<[usize; INLINE_VERTICES]>;

impl Triangle {
    /// The triangle `a, b, c`.
    pub fn new(a: DVec3, b: DVec3, c: DVec3) -> Self {
        Self { a, b, c }
    }

    /// Twice the vector area, `(b − a) × (c − a)`: along the front normal.
    pub fn twice_area_vector(&self) -> DVec3 {
        (self.b - self.a).cross(self.c - self.a)
    }

    /// Area of the triangle.
    pub fn area(&self) -> f64 {
        0.5 * self.twice_area_vector().length()
    }

    /// The point with barycentric weights `(1 − β − γ, β, γ)`.
    #[inline]
    pub fn point(&self, beta: f64, gamma: f64) -> DVec3 {
        self.a + beta * (self.b - self.a) + gamma * (self.c - self.a)
    }
}

/// The polygon's vertices with collinear ones removed: its corners,
/// counter-clockwise about `normal`.
pub fn corners(vertices: &[DVec3], normal: DVec3) -> SmallVec<[DVec3; INLINE_VERTICES]> {
    let plane = to_plane(vertices, normal);
    let mut kept: Indices = (0..plane.len()).collect();
    remove_collinear(&plane, &mut kept, tolerance(&plane));
    kept.iter().map(|&i| vertices[i]).collect()
}

/// Cuts a simple planar polygon, counter-clockwise about its unit front
/// `normal`, into triangles of its plane by ear clipping; their areas sum
/// to the polygon's area and each runs counter-clockwise about `normal`.
pub fn triangulate(vertices: &[DVec3], normal: DVec3) -> Triangles {
    let plane = to_plane(vertices, normal);
    let eps = tolerance(&plane);
    let mut ring: Indices = (0..plane.len()).collect();
    let mut triangles = Triangles::new();
    remove_collinear(&plane, &mut ring, eps);
    while ring.len() >= 3 {
        // Step 1: an ear (convex, no other vertex in or on it), or the most
        // convex vertex when rounding leaves none.
        let ear = find_ear(&plane, &ring, eps).unwrap_or_else(|| most_convex(&plane, &ring));
        let m = ring.len();
        let (prev, next) = ((ear + m - 1) % m, (ear + 1) % m);
        triangles.push(Triangle::new(
            vertices[ring[prev]],
            vertices[ring[ear]],
            vertices[ring[next]],
        ));
        // Step 2: clip it; its neighbours may now be collinear.
        ring.remove(ear);
        remove_collinear(&plane, &mut ring, eps);
    }
    triangles
}

/// Cuts a region — outer boundaries counter-clockwise about the unit
/// `normal`, holes clockwise, as validated by [`crate::Region::new`] — into
/// triangles of its plane, each counter-clockwise about `normal`; their
/// areas sum to the net area. Each hole goes with the smallest outer
/// boundary around it; each outer boundary with its holes is cut by
/// `earcutr`. Zero-area triangles are dropped.
pub fn triangulate_with_holes(contours: &[Vec<DVec3>], normal: DVec3) -> Triangles {
    let origin = contours[0][0];
    let (e1, e2) = plane_basis(normal);
    let flat = |c: &[DVec3]| -> Vec<DVec2> {
        c.iter()
            .map(|&v| DVec2::new((v - origin).dot(e1), (v - origin).dot(e2)))
            .collect()
    };
    let plane: Vec<Vec<DVec2>> = contours.iter().map(|c| flat(c)).collect();
    let signed_area = |p: &[DVec2]| {
        0.5 * (0..p.len())
            .map(|i| p[i].perp_dot(p[(i + 1) % p.len()]))
            .sum::<f64>()
    };
    let areas: Vec<f64> = plane.iter().map(|p| signed_area(p)).collect();
    let outers: Vec<usize> = (0..plane.len()).filter(|&c| areas[c] > 0.0).collect();
    // Each hole to the smallest outer boundary holding a point just inside
    // the region beside the hole's longest edge.
    let mut holes_of: Vec<Vec<usize>> = vec![Vec::new(); plane.len()];
    for hole in (0..plane.len()).filter(|&c| areas[c] < 0.0) {
        let probe = beside_longest_edge(&plane[hole]);
        let owner = outers
            .iter()
            .copied()
            .filter(|&o| contains(&plane[o], probe))
            .min_by(|&a, &b| areas[a].total_cmp(&areas[b]));
        if let Some(owner) = owner {
            holes_of[owner].push(hole);
        }
    }
    let mut triangles = Triangles::new();
    for &outer in &outers {
        let mut coordinates: Vec<f64> = Vec::new();
        let mut points: Vec<DVec3> = Vec::new();
        let mut starts: Vec<usize> = Vec::new();
        for (k, &c) in std::iter::once(&outer).chain(&holes_of[outer]).enumerate() {
            if k > 0 {
                starts.push(points.len());
            }
            points.extend_from_slice(&contours[c]);
            coordinates.extend(plane[c].iter().flat_map(|p| [p.x, p.y]));
        }
        // earcut fails only on malformed input (odd coordinate counts,
        // out-of-range hole starts), which this construction cannot make.
        let indices = earcutr::earcut(&coordinates, &starts, 2).unwrap_or_default();
        let at = |i: usize| DVec2::new(coordinates[2 * i], coordinates[2 * i + 1]);
        for t in indices.chunks_exact(3) {
            let twice = turn(at(t[0]), at(t[1]), at(t[2]));
            if twice > 0.0 {
                triangles.push(Triangle::new(points[t[0]], points[t[1]], points[t[2]]));
            } else if twice < 0.0 {
                triangles.push(Triangle::new(points[t[0]], points[t[2]], points[t[1]]));
            }
        }
    }
    triangles
}

/// A point just left of the midpoint of the longest edge: inside the
/// region for a hole (clockwise) as for an outer boundary.
fn beside_longest_edge(p: &[DVec2]) -> DVec2 {
    let m = p.len();
    let length = |i: usize| (p[(i + 1) % m] - p[i]).length_squared();
    let i = (0..m)
        .max_by(|&i, &j| length(i).total_cmp(&length(j)))
        .unwrap_or(0);
    let (a, b) = (p[i], p[(i + 1) % m]);
    0.5 * (a + b) + 1e-6 * (b - a).perp()
}

/// Point-in-polygon by crossings (the polygon is simple).
fn contains(polygon: &[DVec2], q: DVec2) -> bool {
    let m = polygon.len();
    let mut inside = false;
    for i in 0..m {
        let (a, b) = (polygon[i], polygon[(i + 1) % m]);
        if (a.y > q.y) != (b.y > q.y) {
            let x = a.x + (q.y - a.y) / (b.y - a.y) * (b.x - a.x);
            if x > q.x {
                inside = !inside;
            }
        }
    }
    inside
}

/// 2-D coordinates in the polygon's plane (see [`plane_basis`]), so that
/// counter-clockwise about the normal stays counter-clockwise.
fn to_plane(vertices: &[DVec3], normal: DVec3) -> Plane2 {
    let (e1, e2) = plane_basis(normal);
    let origin = vertices[0];
    vertices
        .iter()
        .map(|&v| {
            let d = v - origin;
            DVec2::new(d.dot(e1), d.dot(e2))
        })
        .collect()
}

/// Absolute collinearity tolerance: [`COLLINEAR_TOLERANCE`] × diameter².
fn tolerance(plane: &[DVec2]) -> f64 {
    let lo = plane.iter().copied().fold(DVec2::INFINITY, DVec2::min);
    let hi = plane.iter().copied().fold(DVec2::NEG_INFINITY, DVec2::max);
    let diameter = (hi - lo).max_element();
    COLLINEAR_TOLERANCE * diameter * diameter
}

/// `(b − a) × (c − b)`: positive for a left (convex) turn at b.
#[inline]
fn turn(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    (b - a).perp_dot(c - b)
}

/// The turn at position `i` of the ring.
fn turn_at(plane: &[DVec2], ring: &[usize], i: usize) -> f64 {
    let m = ring.len();
    let (a, b, c) = (ring[(i + m - 1) % m], ring[i], ring[(i + 1) % m]);
    turn(plane[a], plane[b], plane[c])
}

/// Drops vertices whose turn is within `eps` of zero (straight runs and
/// zero-area spikes), until none is left or fewer than three remain.
fn remove_collinear(plane: &[DVec2], ring: &mut Indices, eps: f64) {
    let mut i = 0;
    while ring.len() >= 3 && i < ring.len() {
        if turn_at(plane, ring, i).abs() <= eps {
            ring.remove(i);
            // The previous vertex's turn changed: look at it again.
            i = i.saturating_sub(1);
        } else {
            i += 1;
        }
    }
    if ring.len() < 3 {
        ring.clear();
    }
}

/// The first ring position that is an ear: a convex vertex whose triangle
/// with its neighbours contains no other vertex, not even on its boundary.
fn find_ear(plane: &[DVec2], ring: &[usize], eps: f64) -> Option<usize> {
    let m = ring.len();
    (0..m).find(|&i| {
        let (prev, next) = ((i + m - 1) % m, (i + 1) % m);
        let (a, b, c) = (plane[ring[prev]], plane[ring[i]], plane[ring[next]]);
        turn(a, b, c) > eps
            && (0..m)
                .filter(|&j| j != prev && j != i && j != next)
                .map(|j| plane[ring[j]])
                // A vertex at a corner's position (a touching polygon) does
                // not block; one inside or on an edge does.
                .filter(|&p| p != a && p != b && p != c)
                .all(|p| !in_closed_triangle(p, a, b, c, eps))
    })
}

/// The ring position with the largest (most convex) turn.
fn most_convex(plane: &[DVec2], ring: &[usize]) -> usize {
    (0..ring.len())
        .map(|i| (i, turn_at(plane, ring, i)))
        .fold((0, f64::NEG_INFINITY), |best, (i, t)| {
            if t > best.1 {
                (i, t)
            } else {
                best
            }
        })
        .0
}

/// True when `p` is inside or within `eps` of the counter-clockwise
/// triangle `a, b, c`.
fn in_closed_triangle(p: DVec2, a: DVec2, b: DVec2, c: DVec2, eps: f64) -> bool {
    (b - a).perp_dot(p - a) >= -eps
        && (c - b).perp_dot(p - b) >= -eps
        && (a - c).perp_dot(p - c) >= -eps
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PolygonLight;
    use std::f64::consts::TAU;

    fn triangulate(light: &PolygonLight) -> Triangles {
        super::triangulate(light.vertices(), light.normal())
    }

    fn corners(light: &PolygonLight) -> SmallVec<[DVec3; INLINE_VERTICES]> {
        super::corners(light.vertices(), light.normal())
    }

    fn to_plane(light: &PolygonLight) -> Plane2 {
        super::to_plane(light.vertices(), light.normal())
    }

    fn star(points: usize, outer: f64, inner: f64) -> PolygonLight {
        // Counter-clockwise about +z.
        let v: Vec<DVec3> = (0..2 * points)
            .map(|i| {
                let r = if i % 2 == 0 { outer } else { inner };
                let phi = TAU * i as f64 / (2 * points) as f64;
                DVec3::new(r * phi.cos(), r * phi.sin(), 0.0)
            })
            .collect();
        PolygonLight::new(v).unwrap()
    }

    fn check_tiling(light: &PolygonLight, triangles: &[Triangle]) {
        let n = light.normal();
        let sum: f64 = triangles.iter().map(Triangle::area).sum();
        assert!(
            (sum - light.area()).abs() <= 1e-12 * light.area(),
            "areas {sum} vs {}",
            light.area()
        );
        for t in triangles {
            assert!(
                t.twice_area_vector().dot(n) > 0.0,
                "triangle {t:?} is reversed"
            );
        }
        // Every probe point inside the polygon is in exactly one triangle,
        // every point outside in none (probes off a lattice of irrational
        // steps, so none lies on an edge).
        let plane = to_plane(light);
        let project = |t: &Triangle| -> [DVec2; 3] {
            let e1 = n.any_orthonormal_vector();
            let e2 = n.cross(e1);
            let o = light.vertices()[0];
            [t.a, t.b, t.c].map(|v| DVec2::new((v - o).dot(e1), (v - o).dot(e2)))
        };
        let flat: Vec<[DVec2; 3]> = triangles.iter().map(project).collect();
        let lo = plane.iter().copied().fold(DVec2::INFINITY, DVec2::min);
        let hi = plane.iter().copied().fold(DVec2::NEG_INFINITY, DVec2::max);
        for i in 0..1600 {
            let f = DVec2::new(
                (0.123_456_7 + i as f64 * 0.618_033_988_749_895).fract(),
                (0.271_828_1 + i as f64 * 0.754_877_666_246_693).fract(),
            );
            let p = lo + f * (hi - lo);
            let covering = flat
                .iter()
                .filter(|[a, b, c]| in_closed_triangle(p, *a, *b, *c, 0.0))
                .count();
            let inside = usize::from(winding_contains(&plane, p));
            assert_eq!(covering, inside, "probe {p} covered {covering} times");
        }
    }

    /// Crossing-number point-in-polygon test, independent of the clipper.
    fn winding_contains(polygon: &[DVec2], p: DVec2) -> bool {
        let m = polygon.len();
        let mut inside = false;
        for i in 0..m {
            let (a, b) = (polygon[i], polygon[(i + 1) % m]);
            if (a.y > p.y) != (b.y > p.y) {
                let x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
                if x > p.x {
                    inside = !inside;
                }
            }
        }
        inside
    }

    #[test]
    fn square_gives_two_triangles() {
        let light = PolygonLight::new(vec![
            DVec3::new(0.0, 0.0, 1.0),
            DVec3::new(1.0, 0.0, 1.0),
            DVec3::new(1.0, 1.0, 1.0),
            DVec3::new(0.0, 1.0, 1.0),
        ])
        .unwrap();
        let t = triangulate(&light);
        assert_eq!(t.len(), 2);
        check_tiling(&light, &t);
    }

    #[test]
    fn star_tiles_exactly_with_m_minus_2_triangles() {
        let light = star(5, 1.0, 0.38);
        let t = triangulate(&light);
        assert_eq!(t.len(), 8);
        check_tiling(&light, &t);
    }

    #[test]
    fn collinear_vertices_add_no_triangles() {
        // A square with extra vertices along two edges: still two triangles.
        let light = PolygonLight::new(vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(0.25, 0.0, 0.0),
            DVec3::new(0.5, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.0, 0.5, 0.0),
        ])
        .unwrap();
        assert_eq!(corners(&light).len(), 4);
        let t = triangulate(&light);
        assert_eq!(t.len(), 2);
        check_tiling(&light, &t);
    }

    #[test]
    fn comb_with_collinear_teeth_tiles() {
        // A comb: the tips of its teeth are collinear, so naive ear tests
        // see vertices on candidate diagonals.
        let xy = [
            (0.0, 0.0),
            (7.0, 0.0),
            (7.0, 2.0),
            (6.0, 2.0),
            (6.0, 1.0),
            (5.0, 1.0),
            (5.0, 2.0),
            (4.0, 2.0),
            (4.0, 1.0),
            (3.0, 1.0),
            (3.0, 2.0),
            (2.0, 2.0),
            (2.0, 1.0),
            (1.0, 1.0),
            (1.0, 2.0),
            (0.0, 2.0),
        ];
        let v: Vec<DVec3> = xy.iter().map(|&(x, y)| DVec3::new(x, y, 0.0)).collect();
        let light = PolygonLight::new(v).unwrap();
        let t = triangulate(&light);
        check_tiling(&light, &t);
    }

    #[test]
    fn tilted_far_light_tiles() {
        let light = star(6, 1.0, 0.5);
        let tilted = PolygonLight::new(
            light
                .vertices()
                .iter()
                .map(|v| DVec3::new(v.x, v.y * 0.6, v.y * 0.8) + DVec3::splat(1e4))
                .collect::<Vec<_>>(),
        )
        .unwrap();
        check_tiling(&tilted, &triangulate(&tilted));
    }

    proptest::proptest! {
        #[test]
        fn random_star_shaped_polygons_tile(
            radii in proptest::collection::vec(0.05f64..1.0, 3..16),
            jitter in proptest::collection::vec(-0.4f64..0.4, 16),
        ) {
            // Radial polygons (star-shaped about the origin, so simple),
            // with irregular angles and radii.
            let m = radii.len();
            let v: Vec<DVec3> = radii
                .iter()
                .enumerate()
                .map(|(i, &r)| {
                    let phi = TAU * (i as f64 + jitter[i]) / m as f64;
                    DVec3::new(r * phi.cos(), r * phi.sin(), 0.0)
                })
                .collect();
            if let Ok(light) = PolygonLight::new(v) {
                check_tiling(&light, &triangulate(&light));
            }
        }
    }
}
