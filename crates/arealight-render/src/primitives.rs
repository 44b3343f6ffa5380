//! Built-in primitives (quad, box, planar polygon) and polygon triangulation.

use glam::{DVec2, DVec3};

use arealight::internals::newell_normal;

/// Vertices and triangles of a primitive, before a material is attached.
#[derive(Debug, Clone, PartialEq)]
pub struct Triangulated {
    /// Vertex positions.
    pub positions: Vec<DVec3>,
    /// Triangles as indices into `positions`, counter-clockwise seen from
    /// the front.
    pub triangles: Vec<[u32; 3]>,
}

/// The parallelogram `origin, origin + u, origin + u + v, origin + v`;
/// its front normal is `u × v`.
pub fn quad(origin: DVec3, u: DVec3, v: DVec3) -> Triangulated {
    Triangulated {
        positions: vec![origin, origin + u, origin + u + v, origin + v],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    }
}

/// The axis-aligned box between corners `min` and `max`, faces outward.
pub fn cuboid(min: DVec3, max: DVec3) -> Triangulated {
    let corner = |i: u32| {
        DVec3::new(
            if i & 1 == 0 { min.x } else { max.x },
            if i & 2 == 0 { min.y } else { max.y },
            if i & 4 == 0 { min.z } else { max.z },
        )
    };
    // Each face as corner indices (bit 0 = x, bit 1 = y, bit 2 = z),
    // counter-clockwise seen from outside.
    const FACES: [[u32; 4]; 6] = [
        [0, 4, 6, 2], // −x
        [1, 3, 7, 5], // +x
        [0, 1, 5, 4], // −y
        [2, 6, 7, 3], // +y
        [0, 2, 3, 1], // −z
        [4, 5, 7, 6], // +z
    ];
    Triangulated {
        positions: (0..8).map(corner).collect(),
        triangles: FACES
            .iter()
            .flat_map(|[a, b, c, d]| [[*a, *b, *c], [*a, *c, *d]])
            .collect(),
    }
}

/// Why a polygon could not be triangulated.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TriangulationError {
    /// Fewer than three vertices.
    #[error("a polygon needs at least 3 vertices, got {0}")]
    TooFewVertices(usize),
    /// The vertices enclose no area.
    #[error("the polygon has zero area")]
    ZeroArea,
    /// No ear could be cut: the outline crosses itself.
    #[error("the polygon's outline crosses itself")]
    SelfIntersecting,
}

/// Triangulates a simple planar polygon (convex or not) by ear clipping.
/// The triangles keep the polygon's orientation (counter-clockwise seen
/// from the side its Newell normal points to).
pub fn triangulate_polygon(vertices: &[DVec3]) -> Result<Vec<[u32; 3]>, TriangulationError> {
    if vertices.len() < 3 {
        return Err(TriangulationError::TooFewVertices(vertices.len()));
    }
    let normal = newell_normal(vertices);
    if normal.length_squared() == 0.0 || !normal.is_finite() {
        return Err(TriangulationError::ZeroArea);
    }
    let flat = project_counter_clockwise(vertices, normal);
    let triangles = ear_clip(&flat)?;
    // A simple polygon is covered exactly once: the triangles' areas add
    // up to the polygon's. A self-intersecting outline leaves a mismatch.
    let covered: f64 = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| flat[i as usize]);
            cross(a, b, c)
        })
        .sum();
    let enclosed: f64 = (0..flat.len())
        .map(|i| flat[i].perp_dot(flat[(i + 1) % flat.len()]))
        .sum();
    if (covered - enclosed).abs() > AREA_MISMATCH_TOLERANCE * enclosed.abs() {
        return Err(TriangulationError::SelfIntersecting);
    }
    Ok(triangles)
}

/// Relative difference between the triangles' total area and the polygon's
/// signed area beyond which the outline must cross itself (rounding in
/// these sums is ~1e-15 relative).
const AREA_MISMATCH_TOLERANCE: f64 = 1e-9;

/// Projects onto the plane of the two axes other than the normal's dominant
/// one, so that the polygon runs counter-clockwise in 2-D.
fn project_counter_clockwise(vertices: &[DVec3], normal: DVec3) -> Vec<DVec2> {
    let a = normal.abs();
    let (drop, sign) = if a.x >= a.y && a.x >= a.z {
        (0, normal.x)
    } else if a.y >= a.z {
        (1, normal.y)
    } else {
        (2, normal.z)
    };
    // Keep the two remaining axes in cyclic order (x→y→z→x) so that the
    // 2-D orientation equals the 3-D one seen from +axis; flip for −axis.
    let (i, j) = ((drop + 1) % 3, (drop + 2) % 3);
    vertices
        .iter()
        .map(|v| {
            let p = DVec2::new(v[i], v[j]);
            if sign < 0.0 {
                DVec2::new(p.x, -p.y)
            } else {
                p
            }
        })
        .collect()
}

fn cross(o: DVec2, a: DVec2, b: DVec2) -> f64 {
    (a - o).perp_dot(b - o)
}

/// Standard ear clipping on a counter-clockwise 2-D polygon, O(m³).
fn ear_clip(points: &[DVec2]) -> Result<Vec<[u32; 3]>, TriangulationError> {
    let scale = points
        .iter()
        .fold(0.0_f64, |s, p| s.max(p.abs().max_element()));
    // An ear whose doubled area is below this (relative to the polygon's
    // size squared) is a collinear vertex: removed without a triangle.
    let collinear = 1e-14 * scale * scale;
    let mut remaining: Vec<usize> = (0..points.len()).collect();
    let mut triangles = Vec::with_capacity(points.len().saturating_sub(2));
    while remaining.len() > 3 {
        let m = remaining.len();
        let corner = |k: usize| {
            let (a, b, c) = (
                remaining[(k + m - 1) % m],
                remaining[k],
                remaining[(k + 1) % m],
            );
            (a, b, c, cross(points[a], points[b], points[c]))
        };
        let ear = (0..m).find(|&k| {
            let (a, b, c, area) = corner(k);
            area > collinear
                && remaining.iter().all(|&q| {
                    q == a
                        || q == b
                        || q == c
                        || !inside_triangle(points[q], points[a], points[b], points[c])
                })
        });
        match ear {
            Some(k) => {
                let (a, b, c, _) = corner(k);
                triangles.push([a as u32, b as u32, c as u32]);
                remaining.remove(k);
            }
            None => match (0..m).find(|&k| corner(k).3.abs() <= collinear) {
                Some(k) => {
                    remaining.remove(k);
                }
                None => return Err(TriangulationError::SelfIntersecting),
            },
        }
    }
    let (a, b, c) = (remaining[0], remaining[1], remaining[2]);
    if cross(points[a], points[b], points[c]) > collinear {
        triangles.push([a as u32, b as u32, c as u32]);
    }
    if triangles.is_empty() {
        return Err(TriangulationError::ZeroArea);
    }
    Ok(triangles)
}

/// Closed test: points on an edge count as inside (so reflex vertices
/// touching an ear's edge block it).
fn inside_triangle(p: DVec2, a: DVec2, b: DVec2, c: DVec2) -> bool {
    cross(a, b, p) >= 0.0 && cross(b, c, p) >= 0.0 && cross(c, a, p) >= 0.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn area(vertices: &[DVec3], triangles: &[[u32; 3]]) -> DVec3 {
        triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| vertices[i as usize]);
                0.5 * (b - a).cross(c - a)
            })
            .sum()
    }

    fn star(points: usize, outer: f64, inner: f64) -> Vec<DVec3> {
        (0..2 * points)
            .map(|k| {
                let r = if k % 2 == 0 { outer } else { inner };
                let a = k as f64 * PI / points as f64;
                // In the x–z plane, counter-clockwise seen from −y.
                DVec3::new(r * a.cos(), 3.0, -r * a.sin())
            })
            .collect()
    }

    #[test]
    fn star_triangulation_covers_its_area_with_its_orientation() {
        let v = star(5, 1.0, 0.4);
        let triangles = triangulate_polygon(&v).unwrap();
        assert_eq!(triangles.len(), v.len() - 2);
        let expected = 0.5 * newell_normal(&v);
        let got = area(&v, &triangles);
        assert!((got - expected).length() < 1e-12, "{got} vs {expected}");
        // Every triangle faces the same way as the polygon.
        for t in &triangles {
            let [a, b, c] = t.map(|i| v[i as usize]);
            assert!((b - a).cross(c - a).dot(expected) > 0.0);
        }
    }

    #[test]
    fn collinear_vertex_is_skipped() {
        let v = [
            DVec3::ZERO,
            DVec3::new(0.5, 0.0, 0.0),
            DVec3::X,
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::Y,
        ];
        let triangles = triangulate_polygon(&v).unwrap();
        assert!((area(&v, &triangles) - DVec3::new(0.0, 0.0, 1.0)).length() < 1e-15);
    }

    #[test]
    fn box_has_outward_faces_and_unit_volume() {
        let b = cuboid(DVec3::ZERO, DVec3::ONE);
        // Divergence theorem: volume = (1/3) Σ centroid · area-vector.
        let volume: f64 = b
            .triangles
            .iter()
            .map(|t| {
                let [p, q, r] = t.map(|i| b.positions[i as usize]);
                (p + q + r).dot((q - p).cross(r - p)) / 18.0
            })
            .sum();
        assert!((volume - 1.0).abs() < 1e-12);
    }

    #[test]
    fn bad_polygons_are_rejected() {
        assert_eq!(
            triangulate_polygon(&[DVec3::ZERO, DVec3::X]),
            Err(TriangulationError::TooFewVertices(2))
        );
        assert_eq!(
            triangulate_polygon(&[DVec3::ZERO, DVec3::X, DVec3::X * 2.0]),
            Err(TriangulationError::ZeroArea)
        );
        // A bow tie: its outline crosses itself.
        let bow = [
            DVec3::ZERO,
            DVec3::new(2.0, 1.0, 0.0),
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(0.0, 2.0, 0.0),
        ];
        assert_eq!(
            triangulate_polygon(&bow),
            Err(TriangulationError::SelfIntersecting)
        );
    }
}
