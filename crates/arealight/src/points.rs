//! The point-light approximation: the paper's baseline.
//!
//! Tanaka–Takahashi 1991, §4.4 (Fig. 10) compare the analytic method with
//! the usual approximation of an area light by K point lights spread over
//! its area. Here a point at `x_k` standing for a cell of area `A_k` adds
//!
//! ```text
//! D_k = (A_k cos ψ_k / r_k²) max(0, N·u_k) / π
//! S_k = (A_k cos ψ_k / r_k²) ((n+1)/2π) max(0, E_r·u_k)^n     (N·u_k > 0)
//! ```
//!
//! with `u_k` the unit direction from P to `x_k`, `r_k` its distance and
//! ψ_k the angle between the light's normal and `−u_k`: the same model and
//! the same clipping as the exact terms, `A_k cos ψ_k / r_k²` being the
//! cell's solid angle to first order.
//!
//! # Placement
//!
//! * A parallelogram (the paper's rectangular lights) gets a regular grid
//!   of cells of equal area; the number of rows is the divisor of K whose
//!   cells are nearest to square (84 points on a 3 : 2 light are 7 × 12),
//!   or, when no divisor gives cells within 2 : 1, the nearest row count
//!   with rows of ⌊K/r⌋ or ⌈K/r⌉ cells.
//! * Any other polygon (such as the star of Fig. 7–8) is triangulated and
//!   the K points apportioned to the triangles in proportion to area by
//!   cumulative rounding (`k_t = round(K C_{t+1}) − round(K C_t)`, C the
//!   cumulative area fraction: the counts sum to K and each is within one
//!   of its share). A triangle with k points is cut into ⌊√k⌋ strips
//!   parallel to its longest edge, the strips' counts apportioned the same
//!   way (each gets at least one), and each strip into cells of equal area
//!   by lines through the opposite vertex. For k = j² this is the regular
//!   subdivision into j² congruent triangles' worth of cells.
//!
//! Each point sits at its cell's centroid and carries the cell's exact
//! area, so the cells tile the light and the total area is A. A sliver
//! triangle whose share rounds to zero points gets none; the other
//! points' areas are then scaled by `A / A_covered` so the approximation
//! still emits the light's full power.

use glam::DVec3;
use smallvec::SmallVec;

use crate::frame::ShadingPoint;
use crate::integrand::Integrand;
use crate::region::Region;
use crate::shading::Shading;
use crate::triangulate::{corners, Triangle, INLINE_TRIANGLES};

/// A quadrilateral whose diagonals' midpoints differ by less than this
/// fraction of its size is a parallelogram and gets a regular grid (the
/// bound absorbs coordinates read from text with ~15 digits).
pub const PARALLELOGRAM_TOLERANCE: f64 = 1e-9;

/// Largest cell aspect ratio (long : short side) accepted from an exact
/// factorisation `K = rows × columns` of a parallelogram's grid.
pub const MAX_GRID_ASPECT: f64 = 2.0;

/// One point light standing for one cell of the area light.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointLight {
    /// Position: the cell's centroid.
    pub position: DVec3,
    /// The cell's area `A_k`: the point's share of the light's power.
    pub area: f64,
}

/// The K point lights that approximate a polygonal light.
#[derive(Debug, Clone)]
pub struct PointLights {
    parts: SmallVec<[Part; INLINE_TRIANGLES]>,
    /// Multiplies every cell area (1 unless a sliver got no point).
    scale: f64,
}

/// A parallelogram (`taper` 0) or triangle (`taper` 1) parametrised as
/// `Q(s, t) = origin + s (1 − taper·t) u + t v` on the unit square, whose
/// area element `(1 − taper·t) |u × v|` does not depend on s.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Part {
    origin: DVec3,
    u: DVec3,
    v: DVec3,
    taper: f64,
    area: f64,
    /// Points in this part.
    count: usize,
    /// Strips `t ∈ [j/strips, (j+1)/strips]`.
    strips: usize,
}

impl PointLights {
    /// `count` point lights over `light` (at least one; `count = 0` gives
    /// none).
    pub fn new(light: &Region, count: u32) -> Self {
        let count = count as usize;
        if count == 0 {
            return Self {
                parts: SmallVec::new(),
                scale: 1.0,
            };
        }
        if let Some(grid) = parallelogram(light, count) {
            return Self {
                parts: SmallVec::from_elem(grid, 1),
                scale: 1.0,
            };
        }
        let triangles = light.triangles();
        let total: f64 = triangles.iter().map(Triangle::area).sum();
        let mut parts = SmallVec::new();
        let mut before = 0.0;
        for t in triangles {
            let area = t.area();
            let k = apportion(count, before / total, (before + area) / total);
            before += area;
            if k > 0 {
                parts.push(triangle_part(t, k));
            }
        }
        let covered: f64 = parts.iter().map(|p: &Part| p.area).sum();
        Self {
            parts,
            scale: if covered > 0.0 { total / covered } else { 1.0 },
        }
    }

    /// Number of point lights.
    #[cfg(test)]
    pub fn len(&self) -> usize {
        self.parts.iter().map(|p| p.count).sum()
    }

    /// The point lights, part by part and strip by strip; allocates nothing.
    pub fn iter(&self) -> impl Iterator<Item = PointLight> + '_ {
        let scale = self.scale;
        self.parts.iter().flat_map(move |part| part.points(scale))
    }
}

impl Part {
    /// Fraction of the part's area with `t' ≤ t`:
    /// `F(t) = (t − taper t²/2) / (1 − taper/2)`.
    fn cumulative(&self, t: f64) -> f64 {
        (t - 0.5 * self.taper * t * t) / (1.0 - 0.5 * self.taper)
    }

    /// Mean of t over the strip `[t0, t1]` under the area element:
    /// `∫ t (1 − κt) dt / ∫ (1 − κt) dt`.
    fn strip_centroid(&self, t0: f64, t1: f64) -> f64 {
        let k = self.taper;
        let moment = |t: f64| t * t / 2.0 - k * t * t * t / 3.0;
        let mass = |t: f64| t - k * t * t / 2.0;
        (moment(t1) - moment(t0)) / (mass(t1) - mass(t0))
    }

    fn points(&self, scale: f64) -> impl Iterator<Item = PointLight> + '_ {
        let strips = self.strips;
        (0..strips).flat_map(move |j| {
            // Strip j: its share of the points and its cells' common area.
            let (t0, t1) = (j as f64 / strips as f64, (j + 1) as f64 / strips as f64);
            let (f0, f1) = (self.cumulative(t0), self.cumulative(t1));
            let cells = apportion(self.count, f0, f1);
            let cell_area = scale * self.area * (f1 - f0) / cells as f64;
            let t = self.strip_centroid(t0, t1);
            let across = (1.0 - self.taper * t) * self.u;
            let row = self.origin + t * self.v;
            (0..cells).map(move |i| PointLight {
                position: row + ((i as f64 + 0.5) / cells as f64) * across,
                area: cell_area,
            })
        })
    }
}

/// Cumulative rounding: the points out of `count` that fall in the
/// fraction interval `[f0, f1)`. Summed over a partition of [0, 1] the
/// counts give exactly `count`, each within one of `count (f1 − f0)`, and
/// at least one whenever `count (f1 − f0) ≥ 1`.
fn apportion(count: usize, f0: f64, f1: f64) -> usize {
    let at = |f: f64| (count as f64 * f.clamp(0.0, 1.0)).round() as usize;
    at(f1).saturating_sub(at(f0))
}

/// A regular grid when the light is a parallelogram.
fn parallelogram(light: &Region, count: usize) -> Option<Part> {
    if !light.is_single() {
        return None;
    }
    let c = corners(light.outline(), light.normal());
    if c.len() != 4 {
        return None;
    }
    let size = (c[2] - c[0]).length().max((c[3] - c[1]).length());
    if (c[0] + c[2] - c[1] - c[3]).length() > PARALLELOGRAM_TOLERANCE * size {
        return None;
    }
    let (u, v) = (c[1] - c[0], c[3] - c[0]);
    let area = u.cross(v).length();
    Some(Part {
        origin: c[0],
        u,
        v,
        taper: 0.0,
        area,
        count,
        strips: grid_rows(count, u.length(), area / u.length()),
    })
}

/// Rows for `count` cells on a `width × height` parallelogram: the divisor
/// with the squarest cells if within [`MAX_GRID_ASPECT`], else the nearest
/// row count to square cells.
fn grid_rows(count: usize, width: f64, height: f64) -> usize {
    // Cells of `rows` rows are (width rows / count) × (height / rows).
    let log_aspect = |rows: usize| (width * (rows * rows) as f64 / (count as f64 * height)).ln();
    let best_divisor = (1..=count)
        .filter(|r| count.is_multiple_of(*r))
        .min_by(|&a, &b| log_aspect(a).abs().total_cmp(&log_aspect(b).abs()))
        .unwrap_or(1);
    // (The slack keeps an exact 2 : 1 cell, such as 9 × 27 on a 3 : 2 light.)
    if log_aspect(best_divisor).abs() <= MAX_GRID_ASPECT.ln() + 1e-12 {
        best_divisor
    } else {
        let ideal = (count as f64 * height / width).sqrt();
        (ideal.round() as usize).clamp(1, count)
    }
}

/// A triangle with `count` points, its strips parallel to its longest edge.
fn triangle_part(t: &Triangle, count: usize) -> Part {
    // Rotate so that a → b is the longest edge (the base of the strips).
    let edges = [(t.a, t.b, t.c), (t.b, t.c, t.a), (t.c, t.a, t.b)];
    let (a, b, c) = edges
        .into_iter()
        .max_by(|x, y| (x.1 - x.0).length().total_cmp(&(y.1 - y.0).length()))
        .unwrap_or((t.a, t.b, t.c));
    Part {
        origin: a,
        u: b - a,
        v: c - a,
        taper: 1.0,
        area: t.area(),
        count,
        // ⌊√k⌋ strips: the smallest (apex) strip holds 1/strips² of the
        // area, so each strip's share is at least one point.
        strips: (count as f64).sqrt().floor().max(1.0) as usize,
    }
}

/// D and S at `point` from `count` point lights over `light`
/// (Tanaka–Takahashi 1991, §4.4). Zero when P is not in front of the light.
pub fn shade(light: &Region, point: &ShadingPoint, exponent: f64, count: u32) -> Shading {
    let p = point.position();
    // h = n_L · (P − x) is the same for every x on the light's plane, and
    // cos ψ / r² = h / r³.
    let h = light.signed_distance(p);
    if h <= 0.0 {
        return Shading::default();
    }
    let integrand = Integrand::new(point, exponent);
    // Internal iteration (fold) compiles to plain nested loops.
    PointLights::new(light, count)
        .iter()
        .fold(Shading::default(), |sum, light_point| {
            let d = light_point.position - p;
            let inv_r = d.length_squared().sqrt().recip();
            let weight = light_point.area * h * inv_r * inv_r * inv_r;
            let f = integrand.at(d * inv_r);
            Shading {
                diffuse: sum.diffuse + weight * f.diffuse,
                specular: sum.specular + weight * f.specular,
            }
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PolygonLight;
    use std::f64::consts::TAU;

    fn rectangle(w: f64, h: f64) -> PolygonLight {
        PolygonLight::new(vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(w, 0.0, 0.0),
            DVec3::new(w, h, 0.0),
            DVec3::new(0.0, h, 0.0),
        ])
        .unwrap()
    }

    fn star() -> PolygonLight {
        let v: Vec<DVec3> = (0..10)
            .map(|i| {
                let r = if i % 2 == 0 { 1.0 } else { 0.4 };
                let phi = TAU * i as f64 / 10.0;
                DVec3::new(r * phi.cos(), r * phi.sin(), 0.0)
            })
            .collect();
        PolygonLight::new(v).unwrap()
    }

    fn check_cells(light: &PolygonLight, count: u32) {
        let set = PointLights::new(light.region(), count);
        let points: Vec<PointLight> = set.iter().collect();
        assert_eq!(points.len(), count as usize);
        assert_eq!(set.len(), count as usize);
        let total: f64 = points.iter().map(|p| p.area).sum();
        assert!(
            (total / light.area() - 1.0).abs() < 1e-12,
            "K = {count}: {total}"
        );
        // The area-weighted centroid of the cells is the light's centroid.
        let c: DVec3 = points.iter().map(|p| p.area * p.position).sum::<DVec3>() / total;
        let tris = crate::triangulate::triangulate(light.vertices(), light.normal());
        let exact: DVec3 = tris
            .iter()
            .map(|t| t.area() * (t.a + t.b + t.c) / 3.0)
            .sum::<DVec3>()
            / light.area();
        if set.scale == 1.0 {
            assert!((c - exact).length() < 1e-12, "K = {count}: {c} vs {exact}");
        }
        for p in &points {
            assert!(light.signed_distance(p.position).abs() < 1e-12);
            assert!(p.area > 0.0);
        }
    }

    #[test]
    fn paper_counts_on_a_flag_are_regular_grids() {
        // Tanaka–Takahashi 1991, §4.4: 84, 108 and 243 point lights.
        for (count, rows) in [(84, 7), (108, 9), (243, 9), (1, 1), (7, 2)] {
            let set = PointLights::new(rectangle(3.0, 2.0).region(), count);
            assert_eq!(set.parts.len(), 1);
            assert_eq!(set.parts[0].strips, rows, "K = {count}");
            check_cells(&rectangle(3.0, 2.0), count);
        }
    }

    #[test]
    fn cells_tile_the_star_for_every_count() {
        for count in [1, 2, 3, 5, 8, 9, 17, 84, 100, 243, 1000] {
            check_cells(&star(), count);
        }
        for count in [1, 2, 3, 4, 10, 99] {
            check_cells(&rectangle(1.0, 5.0), count);
        }
    }

    #[test]
    fn square_triangle_counts_give_congruent_cell_rows() {
        // A triangle with k = j² points has rows of 2(j − i) − 1 cells.
        let t = Triangle::new(DVec3::ZERO, DVec3::X, DVec3::Y);
        let part = triangle_part(&t, 16);
        assert_eq!(part.strips, 4);
        let counts: Vec<usize> = (0..4)
            .map(|j| {
                apportion(
                    16,
                    part.cumulative(j as f64 / 4.0),
                    part.cumulative((j + 1) as f64 / 4.0),
                )
            })
            .collect();
        assert_eq!(counts, vec![7, 5, 3, 1]);
    }

    #[test]
    fn one_point_on_a_far_small_light_is_the_point_source_limit() {
        // A light of area A at height h straight above: D ≈ A / (π h²).
        let light = rectangle(0.01, 0.01).translated(DVec3::new(-0.005, -0.005, 0.0));
        let flipped =
            PolygonLight::new(light.vertices().iter().rev().copied().collect::<Vec<_>>()).unwrap();
        let h = 50.0;
        let point = ShadingPoint::new(DVec3::new(0.0, 0.0, -h), DVec3::Z, DVec3::Z).unwrap();
        let s = shade(flipped.region(), &point, 0.0, 1);
        let expected = 1e-4 / (std::f64::consts::PI * h * h);
        assert!((s.diffuse / expected - 1.0).abs() < 1e-12);
        // n = 0 and E_r = N: S = (1/2π) ∫ dω = D/2 for a point overhead.
        assert!((s.specular / (0.5 * expected) - 1.0).abs() < 1e-12);
    }
}
