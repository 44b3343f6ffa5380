//! Watertight ray–triangle intersection (Woop, Benthin & Wald, "Watertight
//! Ray/Triangle Intersection", JCGT 2(1), 2013).
//!
//! The ray is turned into a shear transform that maps its direction to +z;
//! the triangle's 2-D edge functions U, V, W at the origin decide the hit,
//! and edges shared by two triangles are evaluated identically from both,
//! so no ray slips through a shared edge or vertex. Edge functions that
//! come out exactly zero in f32 are recomputed in f64 (the paper's
//! fallback), which makes the sign test exact for f32 input.

use glam::Vec3A;

/// A ray prepared for the watertight test (the paper's per-ray setup).
#[derive(Debug, Clone, Copy)]
pub struct WatertightRay {
    origin: Vec3A,
    kx: usize,
    ky: usize,
    kz: usize,
    sx: f32,
    sy: f32,
    sz: f32,
}

/// A hit: distance along the (unnormalised) direction and barycentric
/// weights of the triangle's three vertices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriangleHit {
    /// Ray parameter t (in units of the direction's length).
    pub t: f32,
    /// Weights of vertices a, b, c (sum to 1).
    pub barycentric: [f32; 3],
}

impl WatertightRay {
    /// Prepares a ray with origin `origin` and non-zero direction `direction`.
    pub fn new(origin: Vec3A, direction: Vec3A) -> Self {
        // 1. kz: the dimension where the direction is largest; kx, ky the
        //    other two, swapped to preserve winding when d[kz] < 0.
        let kz = direction.abs().max_position();
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        if direction[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        // 2. The shear that maps the direction to (0, 0, 1).
        Self {
            origin,
            kx,
            ky,
            kz,
            sx: direction[kx] / direction[kz],
            sy: direction[ky] / direction[kz],
            sz: 1.0 / direction[kz],
        }
    }

    /// Intersects triangle `(a, b, c)` (either facing) within `(0, t_max)`.
    #[inline]
    pub fn intersect(&self, a: Vec3A, b: Vec3A, c: Vec3A, t_max: f32) -> Option<TriangleHit> {
        let (kx, ky, kz) = (self.kx, self.ky, self.kz);
        // 3. Vertices relative to the origin, sheared.
        let (a, b, c) = (a - self.origin, b - self.origin, c - self.origin);
        let (ax, ay) = (a[kx] - self.sx * a[kz], a[ky] - self.sy * a[kz]);
        let (bx, by) = (b[kx] - self.sx * b[kz], b[ky] - self.sy * b[kz]);
        let (cx, cy) = (c[kx] - self.sx * c[kz], c[ky] - self.sy * c[kz]);
        // 4. Edge functions U (edge bc), V (edge ca), W (edge ab).
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        if u == 0.0 || v == 0.0 || w == 0.0 {
            let d =
                |p: f32, q: f32, r: f32, s: f32| (p as f64 * q as f64 - r as f64 * s as f64) as f32;
            u = d(cx, by, cy, bx);
            v = d(ax, cy, ay, cx);
            w = d(bx, ay, by, ax);
        }
        // 5. Inside test on the signs (both orientations accepted).
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + v + w;
        if det == 0.0 {
            return None;
        }
        // 6. Scaled hit distance, compared before the division.
        let (az, bz, cz) = (self.sz * a[kz], self.sz * b[kz], self.sz * c[kz]);
        let t_scaled = u * az + v * bz + w * cz;
        let in_range = if det > 0.0 {
            t_scaled > 0.0 && t_scaled < t_max * det
        } else {
            t_scaled < 0.0 && t_scaled > t_max * det
        };
        if !in_range {
            return None;
        }
        let inv = 1.0 / det;
        Some(TriangleHit {
            t: t_scaled * inv,
            barycentric: [u * inv, v * inv, w * inv],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::vec3a;

    #[test]
    fn hits_inside_with_correct_distance_and_weights() {
        let ray = WatertightRay::new(vec3a(0.25, 0.25, 2.0), vec3a(0.0, 0.0, -2.0));
        let hit = ray
            .intersect(
                vec3a(0.0, 0.0, 0.0),
                vec3a(1.0, 0.0, 0.0),
                vec3a(0.0, 1.0, 0.0),
                f32::INFINITY,
            )
            .unwrap();
        assert!((hit.t - 1.0).abs() < 1e-6);
        let [wa, wb, wc] = hit.barycentric;
        assert!((wa - 0.5).abs() < 1e-6 && (wb - 0.25).abs() < 1e-6 && (wc - 0.25).abs() < 1e-6);
        // Reversed winding hits too.
        assert!(ray
            .intersect(
                vec3a(0.0, 0.0, 0.0),
                vec3a(0.0, 1.0, 0.0),
                vec3a(1.0, 0.0, 0.0),
                f32::INFINITY
            )
            .is_some());
        // Behind the origin, or beyond t_max: no hit.
        assert!(ray
            .intersect(
                vec3a(0.0, 0.0, 3.0),
                vec3a(1.0, 0.0, 3.0),
                vec3a(0.0, 1.0, 3.0),
                f32::INFINITY
            )
            .is_none());
        assert!(ray
            .intersect(
                vec3a(0.0, 0.0, 0.0),
                vec3a(1.0, 0.0, 0.0),
                vec3a(0.0, 1.0, 0.0),
                0.5
            )
            .is_none());
    }

    /// Rays through points on the shared diagonal of a quad made of two
    /// triangles must hit at least one of them (watertightness).
    #[test]
    fn shared_edges_leak_no_rays() {
        let (p0, p1, p2, p3) = (
            vec3a(-1.3, -0.7, 0.1),
            vec3a(1.1, -0.9, -0.2),
            vec3a(0.9, 1.2, 0.3),
            vec3a(-1.0, 1.05, 0.0),
        );
        let origin = vec3a(0.01, 0.02, 5.0);
        let mut misses = 0;
        for i in 1..2000 {
            let s = i as f32 / 2000.0;
            let target = p0 + (p2 - p0) * s;
            let ray = WatertightRay::new(origin, target - origin);
            let first = ray.intersect(p0, p1, p2, f32::INFINITY);
            let second = ray.intersect(p0, p2, p3, f32::INFINITY);
            if first.is_none() && second.is_none() {
                misses += 1;
            }
        }
        assert_eq!(misses, 0);
    }
}
