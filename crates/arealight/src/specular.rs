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

use crate::error::{Error, Result};
use crate::exact;
use crate::fastmath;
use crate::lobe::{PhongTable, TableReport};
use crate::method::Method;
use crate::spherical::{Edge, SphericalPolygon};

/// Specular evaluator for one exponent and method.
#[derive(Debug, Clone)]
pub struct Specular {
    evaluator: Evaluator,
}

#[derive(Debug, Clone)]
enum Evaluator {
    Chebyshev(Box<PhongTable>),
    Exact(u32),
}

impl Specular {
    /// Precomputes what the method needs: the table for
    /// [`Method::Chebyshev`], the integer exponent for [`Method::Exact`].
    pub fn new(exponent: f64, method: Method) -> Result<Self> {
        let evaluator = match method {
            Method::Chebyshev { tolerance } => {
                Evaluator::Chebyshev(Box::new(PhongTable::new(exponent, tolerance)?))
            }
            Method::Exact => {
                if exponent.fract() != 0.0 {
                    return Err(Error::NonIntegerExponent { value: exponent });
                }
                Evaluator::Exact(exponent as u32)
            }
            // The sampling baselines approximate D and S themselves.
            Method::Points { .. } | Method::MonteCarlo { .. } => {
                return Err(Error::InvalidParameter {
                    what: "method",
                    reason: format!("{method} has no analytic specular evaluator"),
                })
            }
        };
        Ok(Self { evaluator })
    }

    /// The table's report, for the Chebyshev method.
    pub fn table_report(&self) -> Option<&TableReport> {
        match &self.evaluator {
            Evaluator::Chebyshev(table) => Some(table.report()),
            Evaluator::Exact(_) => None,
        }
    }

    /// S over `region`, already clipped to both hemispheres `N·u ≥ 0` and
    /// `w·u ≥ 0`, with `w = E_r` the unit mirror direction.
    pub fn evaluate(&self, region: &SphericalPolygon, w: DVec3) -> f64 {
        match &self.evaluator {
            Evaluator::Chebyshev(table) => pole_triangle_sum(table, region, w),
            Evaluator::Exact(n) => exact::specular(region, w, *n),
        }
    }
}

/// `S = (1/2π) Σ_i F_i G_i` (Tanaka–Takahashi 1991, eq. 18), clamped to
/// [0, 1] for rounding only.
fn pole_triangle_sum(table: &PhongTable, region: &SphericalPolygon, w: DVec3) -> f64 {
    let edges = &region.edges;
    let Some(first) = edges.iter().position(|e| !outside_cone(table, e, w)) else {
        // Every term is its azimuthal span, and the spans add up to 2π
        // times the winding number of the region around the pole.
        return if contains_pole(region, w) { 1.0 } else { 0.0 };
    };
    // The edges before the first one entering the cone are known to stay
    // outside it: their terms are their spans, without a second test.
    let outside: f64 = edges[..first].iter().map(|e| azimuth_span(e, w)).sum();
    let rest: f64 = edges[first..].iter().map(|e| edge_term(table, e, w)).sum();
    ((outside + rest) / TAU).clamp(0.0, 1.0)
}

/// True when the edge's great circle never enters the cone around `w`:
/// `cos α = |w − (w·ν) ν| ≤ cos θ_c`.
#[inline]
fn outside_cone(table: &PhongTable, e: &Edge, w: DVec3) -> bool {
    let sin_alpha = w.dot(e.normal);
    (w - sin_alpha * e.normal).length_squared() <= table.cos_cone() * table.cos_cone()
}

/// Whether the pole `w` lies inside the region, by the parity of the
/// crossings of the half great circle from `w` through a direction `d ⊥ w`
/// (down to `−w`, which lies outside: the region is in `w·u ≥ 0`).
/// Only called when every edge is farther than θ_c from `w`, so no
/// crossing is near the pole.
fn contains_pole(region: &SphericalPolygon, w: DVec3) -> bool {
    let d = w.any_orthonormal_vector();
    let m = w.cross(d);
    let crossings = region
        .edges
        .iter()
        .filter(|e| {
            let (sa, sb) = (m.dot(e.a), m.dot(e.b));
            if (sa >= 0.0) == (sb >= 0.0) {
                return false;
            }
            // a sb − b sa is a positive combination of a and b (on the arc)
            // when sa < 0, and its antipode otherwise.
            let x = e.a * sb - e.b * sa;
            let x = if sa < 0.0 { x } else { -x };
            d.dot(x) > 0.0
        })
        .count();
    crossings % 2 == 1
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
