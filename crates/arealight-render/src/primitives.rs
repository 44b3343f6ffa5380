//! Built-in shapes: the outlines of quads, stars and boxes, made here
//! once for objects and lights alike, and the triangles of their meshes.
//!
//! Outlines run counter-clockwise seen from the front. Convex outlines
//! (quads, box faces) become meshes by a fan from their first vertex;
//! any other planar polygon is validated and triangulated by the kernel
//! ([`arealight::PolygonLight`]), so an object and a light of the same
//! outline have the same triangles.

use std::f64::consts::PI;

use arealight::PolygonLight;
use glam::DVec3;

/// Vertices and triangles of a primitive, before a material is attached.
#[derive(Debug, Clone, PartialEq)]
pub struct Triangulated {
    /// Vertex positions.
    pub positions: Vec<DVec3>,
    /// Triangles as indices into `positions`, counter-clockwise seen from
    /// the front.
    pub triangles: Vec<[u32; 3]>,
}

/// The parallelogram `origin, origin + u, origin + u + v, origin + v`:
/// counter-clockwise seen from the side `u × v` points to.
pub fn quad_outline(origin: DVec3, u: DVec3, v: DVec3) -> [DVec3; 4] {
    [origin, origin + u, origin + u + v, origin + v]
}

/// Where a star's corners are: its centre, the plane it lies in, and its
/// radii.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StarShape {
    /// Centre of the star.
    pub center: DVec3,
    /// Unit normal of the front face.
    pub normal: DVec3,
    /// Unit vector in the plane toward the first tip (orthogonal to
    /// `normal`).
    pub toward: DVec3,
    /// Number of tips (at least 2).
    pub points: u32,
    /// Radius of the tips.
    pub outer_radius: f64,
    /// Radius of the inner corners (`0 < inner_radius < outer_radius`).
    pub inner_radius: f64,
}

/// A star polygon: `points` tips on the outer circle alternating with
/// inner corners, the first tip toward `toward`, counter-clockwise seen
/// from the front (`toward, normal × toward, normal` is right-handed).
pub fn star_outline(star: &StarShape) -> Vec<DVec3> {
    debug_assert!(star.points >= 2);
    debug_assert!((star.normal.length() - 1.0).abs() < 1e-9);
    debug_assert!(star.normal.dot(star.toward).abs() < 1e-9);
    let (a, b) = (star.toward, star.normal.cross(star.toward));
    let n = star.points as usize;
    (0..2 * n)
        .map(|k| {
            let r = if k % 2 == 0 {
                star.outer_radius
            } else {
                star.inner_radius
            };
            let angle = k as f64 * PI / n as f64;
            star.center + r * (angle.cos() * a + angle.sin() * b)
        })
        .collect()
}

/// The six faces of the axis-aligned box between `min` and `max`, each
/// counter-clockwise seen from outside.
pub fn box_outlines(min: DVec3, max: DVec3) -> [[DVec3; 4]; 6] {
    let corner = |i: u32| {
        DVec3::new(
            if i & 1 == 0 { min.x } else { max.x },
            if i & 2 == 0 { min.y } else { max.y },
            if i & 4 == 0 { min.z } else { max.z },
        )
    };
    // Each face as corner indices (bit 0 = x, bit 1 = y, bit 2 = z).
    const FACES: [[u32; 4]; 6] = [
        [0, 4, 6, 2], // −x
        [1, 3, 7, 5], // +x
        [0, 1, 5, 4], // −y
        [2, 6, 7, 3], // +y
        [0, 2, 3, 1], // −z
        [4, 5, 7, 6], // +z
    ];
    FACES.map(|face| face.map(corner))
}

/// Convex outlines as one mesh, each fanned from its first vertex.
pub fn convex_mesh<const N: usize>(outlines: &[[DVec3; N]]) -> Triangulated {
    let mut mesh = Triangulated {
        positions: Vec::with_capacity(N * outlines.len()),
        triangles: Vec::with_capacity(N.saturating_sub(2) * outlines.len()),
    };
    for outline in outlines {
        let first = mesh.positions.len() as u32;
        mesh.positions.extend_from_slice(outline);
        for k in 1..N.saturating_sub(1) as u32 {
            mesh.triangles.push([first, first + k, first + k + 1]);
        }
    }
    mesh
}

/// The parallelogram of [`quad_outline`] as two triangles; its front
/// normal is `u × v`.
pub fn quad(origin: DVec3, u: DVec3, v: DVec3) -> Triangulated {
    convex_mesh(&[quad_outline(origin, u, v)])
}

/// The box between `min` and `max`, faces outward.
pub fn cuboid(min: DVec3, max: DVec3) -> Triangulated {
    convex_mesh(&box_outlines(min, max))
}

/// A validated polygon's triangles, from the kernel's triangulation
/// ([`PolygonLight::triangles`]), three vertices per triangle.
pub fn polygon_mesh(polygon: &PolygonLight) -> Triangulated {
    let triangles = polygon.triangles();
    Triangulated {
        positions: triangles.iter().flat_map(|t| [t.a, t.b, t.c]).collect(),
        triangles: (0..triangles.len() as u32)
            .map(|i| [3 * i, 3 * i + 1, 3 * i + 2])
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vector_area(mesh: &Triangulated) -> DVec3 {
        mesh.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
                0.5 * (b - a).cross(c - a)
            })
            .sum()
    }

    /// Twice the vector area of a closed outline (the shoelace formula in
    /// 3-D), independent of any triangulation.
    fn outline_area(outline: &[DVec3]) -> DVec3 {
        let m = outline.len();
        (0..m)
            .map(|i| 0.5 * outline[i].cross(outline[(i + 1) % m]))
            .sum()
    }

    #[test]
    fn quad_faces_u_cross_v() {
        let (u, v) = (DVec3::new(2.0, 0.0, 0.0), DVec3::new(0.0, 0.0, -3.0));
        let mesh = quad(DVec3::ONE, u, v);
        assert_eq!(mesh.triangles.len(), 2);
        assert!((vector_area(&mesh) - u.cross(v)).length() < 1e-12);
    }

    #[test]
    fn box_has_outward_faces_and_its_volume() {
        let b = cuboid(DVec3::ZERO, DVec3::new(1.0, 2.0, 3.0));
        assert_eq!(b.triangles.len(), 12);
        // Divergence theorem: volume = (1/3) Σ centroid · area-vector.
        let volume: f64 = b
            .triangles
            .iter()
            .map(|t| {
                let [p, q, r] = t.map(|i| b.positions[i as usize]);
                (p + q + r).dot((q - p).cross(r - p)) / 18.0
            })
            .sum();
        assert!((volume - 6.0).abs() < 1e-12, "{volume}");
    }

    #[test]
    fn star_is_counter_clockwise_about_its_normal_with_its_area() {
        let star = StarShape {
            center: DVec3::new(0.0, 3.0, 0.0),
            normal: DVec3::NEG_Y,
            toward: DVec3::X,
            points: 5,
            outer_radius: 1.0,
            inner_radius: 0.4,
        };
        let outline = star_outline(&star);
        assert_eq!(outline.len(), 10);
        assert!((outline[0] - DVec3::new(1.0, 3.0, 0.0)).length() < 1e-15);
        // 2n triangles (centre, corner k, corner k+1), each of area
        // ½ r_o r_i sin(π/n).
        let expected = 10.0 * 0.5 * 0.4 * (PI / 5.0).sin();
        let area = outline_area(&outline);
        assert!((area.dot(star.normal) - expected).abs() < 1e-12, "{area}");
        // The kernel's triangles cover the same vector area.
        let mesh = polygon_mesh(&PolygonLight::new(outline).unwrap());
        assert!((vector_area(&mesh) - area).length() < 1e-12);
    }
}
