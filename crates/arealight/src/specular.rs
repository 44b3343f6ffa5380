//! The specular factor `S = ((n+1)/2π) ∫_{Ω⁺} max(0, E_r·u)^n dω`.
//!
//! Tanaka–Takahashi 1991, §3.2, eq. (13)–(25). With the mirror direction
//! `w = E_r` as the pole, the region is split into signed pole triangles
//! `(w, u_i, u_{i+1})` (eq. 15–16), θ is integrated in closed form (eq. 21)
//! and S is the signed sum of the triangles' terms (eq. 18):
//!
//! ```text
//! S = (1/2π) Σ_i sign(w·ν_i) (K̃(α_i, s_{i+1}) − K̃(α_i, s_i))
//! ```
//!
//! where α_i is the angle from the pole to the closest point R_i of edge
//! i's great circle (`sin α_i = |w·ν_i|`), s the arc position along the
//! edge measured from R_i, and K̃ the edge integral of [`crate::lobe`]:
//! the tabulated K inside the cone θ < θ_c, and the azimuth φ in closed
//! form beyond it. An edge whose great circle never enters the cone
//! contributes its signed azimuthal span, `β_B − β_A` of eq. (21) with
//! H = 0.

use std::f64::consts::TAU;

use glam::DVec3;

use crate::fastmath;
use crate::lobe::PhongTable;
use crate::spherical::{Edge, SphericalPolygon};

/// `S = (1/2π) Σ_i F_i G_i` (Tanaka–Takahashi 1991, eq. 18) over one
/// contour, already clipped to both hemispheres `N·u ≥ 0` and `w·u ≥ 0`,
/// unclamped: negative for a hole (clockwise). A region's S is the clamped
/// sum of its contours'.
// No #[inline]: inlined into the kernel's contour loop it measured 25 %
// slower on the kernel bench.
pub fn pole_triangle_sum(table: &PhongTable, region: &SphericalPolygon, w: DVec3) -> f64 {
    debug_assert!((w.length() - 1.0).abs() < 1e-12, "unit pole");
    let edges = region.edges();
    let Some(first) = edges.iter().position(|e| !outside_cone(table, e, w)) else {
        // Every term is its azimuthal span, and the spans add up to 2π
        // times the winding number of the contour around the pole.
        return f64::from(winding_number(region, w));
    };
    // The edges before the first one entering the cone are known to stay
    // outside it: their terms are their spans, without a second test.
    let outside: f64 = edges[..first].iter().map(|e| azimuth_span(e, w)).sum();
    let rest: f64 = edges[first..].iter().map(|e| edge_term(table, e, w)).sum();
    (outside + rest) / TAU
}

/// Number of the edges of `region` whose great circle enters the cone
/// around `w`: the edges whose terms use table look-ups (two each).
pub fn edges_in_cone(table: &PhongTable, region: &SphericalPolygon, w: DVec3) -> usize {
    region
        .edges()
        .iter()
        .filter(|e| !outside_cone(table, e, w))
        .count()
}

/// True when the edge's great circle never enters the cone around `w`:
/// `cos α = |w − (w·ν) ν| ≤ cos θ_c`.
#[inline]
fn outside_cone(table: &PhongTable, e: &Edge, w: DVec3) -> bool {
    let sin_alpha = w.dot(e.normal);
    (w - sin_alpha * e.normal).length_squared() <= table.cos_cone() * table.cos_cone()
}

/// Signed winding number of the contour around the pole `w`: the signed
/// crossings of the half great circle from `w` through a direction `d ⊥ w`
/// (down to `−w`, which lies outside: the contour is in `w·u ≥ 0`), +1 for
/// a contour counter-clockwise seen from the centre, −1 for a hole. Only
/// called when every edge is farther than θ_c from `w`, so no crossing is
/// near the pole.
fn winding_number(region: &SphericalPolygon, w: DVec3) -> i32 {
    let d = w.any_orthonormal_vector();
    let m = w.cross(d);
    region
        .edges()
        .iter()
        .map(|e| {
            let (sa, sb) = (m.dot(e.a), m.dot(e.b));
            if (sa >= 0.0) == (sb >= 0.0) {
                return 0;
            }
            // a sb − b sa is a positive combination of a and b (on the arc)
            // when sa < 0, and its antipode otherwise.
            let x = e.a * sb - e.b * sa;
            let x = if sa < 0.0 { x } else { -x };
            if d.dot(x) <= 0.0 {
                0
            } else if sa >= 0.0 {
                // From the m side to the −m side: decreasing azimuth about
                // w, the counter-clockwise sense seen from the centre.
                1
            } else {
                -1
            }
        })
        .sum()
}

/// The foot R of an edge's great circle: the point closest to the pole.
struct Foot {
    /// `sin α = w·ν`, signed: the sign F_i of the pole triangle.
    sin_alpha: f64,
    cos_alpha: f64,
    /// Unit R and the unit tangent T along the edge's direction at R.
    r: DVec3,
    t: DVec3,
    /// Table coordinate of α.
    x: f64,
}

/// `2π F_i G_i` for one edge (eq. 21, with θ integrated in closed form).
fn edge_term(table: &PhongTable, e: &Edge, w: DVec3) -> f64 {
    // w = cos α R + sin α ν.
    let sin_alpha = w.dot(e.normal);
    let r = w - sin_alpha * e.normal;
    let cos_alpha = r.length();
    if cos_alpha <= table.cos_cone() {
        // The great circle stays outside the cone: H = 0 in eq. (21).
        return azimuth_span(e, w);
    }
    let r = r * cos_alpha.recip();
    let foot = Foot {
        sin_alpha,
        cos_alpha,
        r,
        t: r.cross(e.normal),
        x: table.coordinates().coordinate(sin_alpha.abs(), cos_alpha),
    };
    let (a, b) = (ArcPoint::new(&foot, e.a), ArcPoint::new(&foot, e.b));
    let inside = |p: &ArcPoint| foot.cos_alpha * p.cos_s >= table.cos_cone();
    let k = match (inside(&a), inside(&b)) {
        (true, true) => table_integral(table, &foot, &b) - table_integral(table, &foot, &a),
        // Both beyond the cone on one side of R: the K(s_c) and φ(s_c)
        // terms cancel and only the azimuthal span is left.
        (false, false) if a.sign == b.sign => return azimuth_span(e, w),
        (in_a, in_b) => {
            let boundary = ConeBoundary::new(table, &foot);
            let k_at = |p: &ArcPoint, inside: bool| {
                if inside {
                    table_integral(table, &foot, p)
                } else {
                    boundary.beyond(&foot, p)
                }
            };
            k_at(&b, in_b) - k_at(&a, in_a)
        }
    };
    sin_alpha.signum() * k
}

/// An edge end point in the foot's frame: `cos s`, `|sin s|` and the sign of s.
struct ArcPoint {
    cos_s: f64,
    sin_s: f64,
    sign: f64,
}

impl ArcPoint {
    #[inline]
    fn new(foot: &Foot, u: DVec3) -> Self {
        let sin_s = u.dot(foot.t);
        Self {
            cos_s: u.dot(foot.r),
            sin_s: sin_s.abs(),
            sign: sin_s.signum(),
        }
    }
}

/// K(α, s) from the table, for a point inside the cone (odd in s).
#[inline]
fn table_integral(table: &PhongTable, foot: &Foot, p: &ArcPoint) -> f64 {
    let y = table.coordinates().coordinate(p.sin_s, p.cos_s);
    p.sign * table.evaluate(foot.x, y)
}

/// K and φ at the cone's boundary on one edge, `cos s_c = cos θ_c / cos α`.
struct ConeBoundary {
    k_c: f64,
    phi_c: f64,
}

impl ConeBoundary {
    #[inline]
    fn new(table: &PhongTable, foot: &Foot) -> Self {
        let c = table.cos_cone();
        let y_c = table.boundary_coordinate(foot.x, foot.cos_alpha);
        let sin_s_c = ((foot.cos_alpha - c) * (foot.cos_alpha + c))
            .max(0.0)
            .sqrt();
        Self {
            k_c: table.evaluate(foot.x, y_c),
            phi_c: fastmath::atan2(sin_s_c, foot.sin_alpha.abs() * c),
        }
    }

    /// K̃ beyond the cone: `K(s_c) + φ(s) − φ(s_c)` with
    /// `φ(s) = atan2(sin s, sin α cos s)`, odd in s.
    #[inline]
    fn beyond(&self, foot: &Foot, p: &ArcPoint) -> f64 {
        let phi = fastmath::atan2(p.sin_s, foot.sin_alpha.abs() * p.cos_s);
        p.sign * (self.k_c + phi - self.phi_c)
    }
}

/// Signed azimuth from `a` to `b` around the pole `w`: the pole
/// triangle's angle at the pole, positive for our counter-clockwise order.
#[inline]
fn azimuth_span(e: &Edge, w: DVec3) -> f64 {
    let (wa, wb) = (w.dot(e.a), w.dot(e.b));
    let sine = w.dot(e.b.cross(e.a));
    fastmath::atan2(sine, e.a.dot(e.b) - wa * wb)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// For an edge that stays outside the cone the azimuth form must agree
    /// with the arc-length form `sign(sin α) (φ(s_b) − φ(s_a))`.
    #[test]
    fn winding_number_is_signed() {
        // A small square around w = z, counter-clockwise seen from the
        // centre (decreasing azimuth), and the same reversed (a hole).
        let w = DVec3::Z;
        let square: Vec<DVec3> = (0..4)
            .map(|k| {
                let phi = -std::f64::consts::FRAC_PI_2 * k as f64 + 0.3;
                DVec3::new(0.5 * phi.cos(), 0.5 * phi.sin(), 1.0).normalize()
            })
            .collect();
        let ccw = SphericalPolygon::from_unit_vertices(square.iter().copied().collect());
        let cw = SphericalPolygon::from_unit_vertices(square.iter().rev().copied().collect());
        assert_eq!(winding_number(&ccw, w), 1);
        assert_eq!(winding_number(&cw, w), -1);
        // Beside the square, not around w: zero.
        let off = SphericalPolygon::from_unit_vertices(
            square
                .iter()
                .map(|u| (*u + DVec3::X * 3.0).normalize())
                .collect(),
        );
        assert_eq!(winding_number(&off, w), 0);
    }

    #[test]
    fn azimuth_span_matches_arc_length_form() {
        let w = DVec3::Z;
        let cases = [
            (DVec3::new(1.0, 0.2, 0.3), DVec3::new(-0.4, 1.0, 0.1)),
            (DVec3::new(0.3, -1.0, 0.5), DVec3::new(1.0, 0.4, 0.2)),
            (DVec3::new(-1.0, -0.1, 0.05), DVec3::new(0.2, -1.0, 0.6)),
        ];
        for (a, b) in cases {
            for (a, b) in [(a, b), (b, a)] {
                let e = Edge::new(a.normalize(), b.normalize()).unwrap();
                let sin_alpha = w.dot(e.normal);
                let r = (w - sin_alpha * e.normal).normalize();
                let t = r.cross(e.normal);
                let phi = |u: DVec3| u.dot(t).atan2(sin_alpha.abs() * u.dot(r));
                let arc = sin_alpha.signum() * (phi(e.b) - phi(e.a));
                assert!(
                    (arc - azimuth_span(&e, w)).abs() < 1e-14,
                    "{arc} vs {}",
                    azimuth_span(&e, w)
                );
            }
        }
    }
}
