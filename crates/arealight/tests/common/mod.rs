//! Test support shared by the kernel's integration tests:
//!
//! * an independent reference integrator for D and S, written without the
//!   library's clipping, projection or closed forms: it integrates over the
//!   light's *area* (dω = cos ψ dA / r², front side only), clips the
//!   light's fan triangles (fanned from the foot of P on the light's plane)
//!   in 3D against the planes `N·(x−P) = 0` and `E_r·(x−P) = 0`, and
//!   integrates each convex piece in polar coordinates around that foot by
//!   nested adaptive double-exponential quadrature;
//! * random configurations for proptest: convex quads, five-pointed stars,
//!   polygons with collinear and duplicate vertices, shading points whose
//!   horizon or lobe hemisphere cuts the light.
#![allow(dead_code)]

use std::f64::consts::{PI, TAU};

use arealight::{Kernel, Method, PolygonLight, Shading, ShadingPoint};
use glam::{DQuat, DVec3};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use quadrature::double_exponential;

// ---------------------------------------------------------------------------
// Shading points
// ---------------------------------------------------------------------------

/// A shading point from a position, normal and view direction that the
/// test knows to be valid.
pub fn point(p: DVec3, n: DVec3, view: DVec3) -> ShadingPoint {
    ShadingPoint::new(p, n, view).unwrap()
}

/// A view direction whose mirror direction about `n` is `mirror`:
/// `E = 2 (N·E_r) N − E_r`.
pub fn view_for_mirror(n: DVec3, mirror: DVec3) -> DVec3 {
    let n = n.normalize();
    2.0 * n.dot(mirror) * n - mirror
}

// ---------------------------------------------------------------------------
// Reference integrator
// ---------------------------------------------------------------------------

/// Absolute error targeted by each inner (θ) integral of the reference;
/// the double-exponential rule's own error estimate is trusted there (the
/// integrand is analytic on the whole interval).
const INNER_TOLERANCE: f64 = 1e-14;
/// Absolute error targeted by each outer (φ) integral. Its integrand, the
/// inner integral, is smooth but can vary sharply near the ends of its
/// interval, where the rule's own estimate proved optimistic (errors up to
/// 1e-9 against the exact recurrence), so it is checked by halving instead
/// ([`checked`]). Measured on 300 random configurations against a run with
/// ten times tighter tolerances: S and D agree to 1e-12.
const OUTER_TOLERANCE: f64 = 1e-13;
/// Bisection depth of the adaptive quadratures: 2^8 parts at most.
const MAX_DEPTH: u32 = 8;
/// Relative size below which a fan triangle, an edge or a vertex offset is
/// treated as degenerate: such pieces carry no area worth integrating.
const DEGENERATE: f64 = 1e-14;

/// The integrand of the reference: which of the paper's two factors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Factor {
    /// D = (1/π) ∫ max(0, N·u) dω (Tanaka–Takahashi 1991, eq. 11).
    Diffuse,
    /// S = ((n+1)/2π) ∫ max(0, E_r·u)^n dω (Tanaka–Takahashi 1991, eq. 9).
    Specular {
        /// The Phong exponent n ≥ 0 (need not be an integer).
        exponent: f64,
    },
}

/// A shading configuration: a light (vertices counter-clockwise seen from
/// its front) and a shading point with normal and view direction (not
/// necessarily unit).
#[derive(Debug, Clone, PartialEq)]
pub struct Config3 {
    /// The light's vertices.
    pub light: Vec<DVec3>,
    /// The shading point P.
    pub position: DVec3,
    /// Surface normal N.
    pub normal: DVec3,
    /// From P toward the viewer, E.
    pub view: DVec3,
}

impl Config3 {
    /// The validated library objects for this configuration.
    pub fn build(&self) -> (PolygonLight, ShadingPoint) {
        let light = PolygonLight::new(self.light.clone()).expect("valid light");
        let point = ShadingPoint::new(self.position, self.normal, self.view).expect("valid point");
        (light, point)
    }

    /// D and S by the library with the given exponent and method.
    pub fn shade(&self, exponent: f64, method: Method) -> Shading {
        let (light, point) = self.build();
        Kernel::new(exponent, method)
            .expect("valid kernel")
            .shade(&light, &point)
    }

    /// The reference value of D.
    pub fn reference_diffuse(&self) -> f64 {
        reference(self, Factor::Diffuse)
    }

    /// The reference value of S for exponent n.
    pub fn reference_specular(&self, exponent: f64) -> f64 {
        reference(self, Factor::Specular { exponent })
    }

    /// The configuration with every point mapped by `f` and every
    /// direction by `g`.
    pub fn mapped(&self, f: impl Fn(DVec3) -> DVec3, g: impl Fn(DVec3) -> DVec3) -> Self {
        Self {
            light: self.light.iter().map(|&v| f(v)).collect(),
            position: f(self.position),
            normal: g(self.normal),
            view: g(self.view),
        }
    }
}

/// Unit vector without overflow or underflow.
fn unit(v: DVec3) -> DVec3 {
    (v / v.abs().max_element()).normalize()
}

/// The reference value of D or S for `config`.
pub fn reference(config: &Config3, factor: Factor) -> f64 {
    let p = config.position;
    let normal = unit(config.normal);
    let view = unit(config.view);
    let mirror = unit(2.0 * normal.dot(view) * normal - view);
    let Some(plane) = LightPlane::new(&config.light, p) else {
        return 0.0;
    };
    // The half-spaces m·(x − P) ≥ 0 the integrand is non-zero in.
    let mut half_spaces = vec![normal];
    let (scale, axis, exponent) = match factor {
        Factor::Diffuse => (1.0 / PI, normal, 1.0),
        Factor::Specular { exponent } => {
            half_spaces.push(mirror);
            ((exponent + 1.0) / TAU, mirror, exponent)
        }
    };
    let integrand = |u: DVec3| axis.dot(u).max(0.0).powf(exponent);
    let mut total = 0.0;
    for (sign, triangle) in plane.fan(&config.light) {
        let mut piece = triangle;
        for &m in &half_spaces {
            piece = clip(&piece, p, m);
        }
        if piece.len() >= 3 {
            total += sign * plane.integrate_convex(&piece, &integrand);
        }
    }
    scale * total
}

/// The light's plane seen from P: front normal, height of P above it and
/// an orthonormal frame around the foot F of P.
struct LightPlane {
    /// Unit front normal (right-hand rule of the vertex order).
    normal: DVec3,
    /// Height h > 0 of P in front of the plane.
    height: f64,
    /// Foot of P on the plane, F = P − h n.
    foot: DVec3,
    /// In-plane unit axes.
    e1: DVec3,
    e2: DVec3,
    /// Largest distance of a vertex from F, for degeneracy thresholds.
    size: f64,
}

impl LightPlane {
    /// None when P is not strictly in front of the light.
    fn new(vertices: &[DVec3], p: DVec3) -> Option<Self> {
        let origin = vertices[0];
        let mut twice_area = DVec3::ZERO;
        for i in 0..vertices.len() {
            let a = vertices[i] - origin;
            let b = vertices[(i + 1) % vertices.len()] - origin;
            twice_area += a.cross(b);
        }
        let normal = unit(twice_area);
        let centroid = vertices.iter().copied().sum::<DVec3>() / vertices.len() as f64;
        let height = normal.dot(p - centroid);
        if height <= 0.0 {
            return None;
        }
        let (e1, e2) = normal.any_orthonormal_pair();
        let foot = p - height * normal;
        let size = vertices
            .iter()
            .map(|&v| (v - foot).length())
            .fold(0.0, f64::max);
        Some(Self {
            normal,
            height,
            foot,
            e1,
            e2,
            size,
        })
    }

    /// Signed triangles fanned from the foot F of P, each returned
    /// counter-clockwise about the front normal with its sign: the signed
    /// sum of integrals over them is the integral over the polygon, convex
    /// or not, wherever F lies. Fanning from F keeps the clipping accurate
    /// when P is very close to the light's plane: the clipping planes pass
    /// through P, so their cuts of the triangles' sides from F lie close to
    /// F and are computed from short steps (see [`clip`]); a corner where
    /// two cuts meet near P is then resolved to rounding relative to its
    /// distance from P, not to the light's size.
    fn fan(&self, vertices: &[DVec3]) -> Vec<(f64, Vec<DVec3>)> {
        let c = self.foot;
        let mut out = Vec::new();
        for i in 0..vertices.len() {
            let (a, b) = (vertices[i], vertices[(i + 1) % vertices.len()]);
            let orientation = self.normal.dot((a - c).cross(b - c));
            if orientation.abs() <= DEGENERATE * self.size * self.size {
                continue;
            }
            if orientation > 0.0 {
                out.push((1.0, vec![c, a, b]));
            } else {
                out.push((-1.0, vec![c, b, a]));
            }
        }
        out
    }

    /// In-plane coordinates of `x` relative to the foot F.
    fn local(&self, x: DVec3) -> [f64; 2] {
        let d = x - self.foot;
        [d.dot(self.e1), d.dot(self.e2)]
    }

    /// ∫ f(u) dω over a convex piece of the light (counter-clockwise about
    /// the front normal), in polar coordinates (ρ, φ) around the foot F:
    /// with ρ = h tan θ, `dω = h ρ dρ dφ / (h² + ρ²)^{3/2} = sin θ dθ dφ`,
    /// and `u = −cos θ n + sin θ (cos φ e1 + sin φ e2)`. The φ range is
    /// split at every vertex, so that within each part the ray from F
    /// enters and leaves the piece through fixed edges and the integrand
    /// is smooth.
    fn integrate_convex(&self, piece: &[DVec3], f: &dyn Fn(DVec3) -> f64) -> f64 {
        let q: Vec<[f64; 2]> = piece.iter().map(|&x| self.local(x)).collect();
        let scale = q.iter().map(|v| v[0].hypot(v[1])).fold(0.0, f64::max);
        let tiny = DEGENERATE * scale.max(self.size);
        let edges = Edges2::new(&q);
        if edges.is_empty() {
            return 0.0;
        }
        let ray_integral = |phi: f64| {
            let d = [phi.cos(), phi.sin()];
            let Some((rho_in, rho_out)) = edges.ray_interval(d) else {
                return 0.0;
            };
            let (theta_in, theta_out) = (rho_in.atan2(self.height), rho_out.atan2(self.height));
            let dir = phi.cos() * self.e1 + phi.sin() * self.e2;
            let g = |theta: f64| {
                let u = -theta.cos() * self.normal + theta.sin() * dir;
                f(u) * theta.sin()
            };
            adaptive(&g, theta_in, theta_out, INNER_TOLERANCE, MAX_DEPTH)
        };
        let cuts = azimuth_cuts(&q, &edges, tiny);
        cuts.windows(2)
            .map(|w| checked(&ray_integral, w[0], w[1], OUTER_TOLERANCE, MAX_DEPTH))
            .sum()
    }
}

/// Edges of a convex planar polygon (counter-clockwise), for ray clipping.
struct Edges2 {
    /// (start q_j, direction q_{j+1} − q_j) of each non-degenerate edge.
    edges: Vec<([f64; 2], [f64; 2])>,
}

fn cross2(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

impl Edges2 {
    fn new(q: &[[f64; 2]]) -> Self {
        let scale = q.iter().map(|v| v[0].hypot(v[1])).fold(0.0, f64::max);
        let edges = (0..q.len())
            .filter_map(|j| {
                let (a, b) = (q[j], q[(j + 1) % q.len()]);
                let e = [b[0] - a[0], b[1] - a[1]];
                (e[0].hypot(e[1]) > DEGENERATE * scale).then_some((a, e))
            })
            .collect();
        Self { edges }
    }

    fn is_empty(&self) -> bool {
        self.edges.len() < 3
    }

    /// The interval of ρ ≥ 0 where `ρ d` lies inside the polygon (the
    /// inside of edge (a, e) is `cross(e, x − a) ≥ 0`), or None.
    fn ray_interval(&self, d: [f64; 2]) -> Option<(f64, f64)> {
        let (mut lo, mut hi) = (0.0_f64, f64::INFINITY);
        for &(a, e) in &self.edges {
            // cross(e, ρ d − a) = ρ cross(e, d) − cross(e, a) ≥ 0.
            let (slope, offset) = (cross2(e, d), cross2(e, a));
            if slope > 0.0 {
                lo = lo.max(offset / slope);
            } else if slope < 0.0 {
                hi = hi.min(offset / slope);
            } else if offset > 0.0 {
                return None;
            }
        }
        (lo < hi && hi.is_finite()).then_some((lo, hi))
    }

    /// True when the origin (the foot F) is inside, at least `tiny` from
    /// every edge's line.
    fn contains_origin(&self, tiny: f64) -> bool {
        self.edges
            .iter()
            .all(|&(a, e)| -cross2(e, a) > tiny * e[0].hypot(e[1]))
    }
}

/// The azimuths, sorted, at which to split the φ integral: every vertex's
/// direction seen from F, over the full turn when F is inside the piece,
/// otherwise over the piece's angular span (less than a half turn, measured
/// around the direction of its centroid so it does not wrap).
fn azimuth_cuts(q: &[[f64; 2]], edges: &Edges2, tiny: f64) -> Vec<f64> {
    let far: Vec<[f64; 2]> = q
        .iter()
        .copied()
        .filter(|v| v[0].hypot(v[1]) > tiny)
        .collect();
    if edges.contains_origin(tiny) {
        let mut cuts: Vec<f64> = far.iter().map(|v| v[1].atan2(v[0])).collect();
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        let first = cuts[0];
        cuts.push(first + TAU);
        return cuts;
    }
    let n = q.len() as f64;
    let g = [
        q.iter().map(|v| v[0]).sum::<f64>() / n,
        q.iter().map(|v| v[1]).sum::<f64>() / n,
    ];
    let g_angle = g[1].atan2(g[0]);
    let mut cuts: Vec<f64> = far
        .iter()
        .map(|v| g_angle + cross2(g, *v).atan2(g[0] * v[0] + g[1] * v[1]))
        .collect();
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    cuts
}

/// Sutherland–Hodgman: the part of a convex planar polygon where
/// `m·(x − p) ≥ 0`.
fn clip(polygon: &[DVec3], p: DVec3, m: DVec3) -> Vec<DVec3> {
    let mut out = Vec::with_capacity(polygon.len() + 1);
    for i in 0..polygon.len() {
        let (a, b) = (polygon[i], polygon[(i + 1) % polygon.len()]);
        let (da, db) = (m.dot(a - p), m.dot(b - p));
        if da >= 0.0 {
            out.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            // From the end nearer the plane: the rounding of the step is
            // then relative to the (short) distance travelled, which keeps
            // the cut accurate when the plane passes very close to a vertex
            // (P almost on the light's plane puts the cut near the fan's
            // centre).
            out.push(if da.abs() <= db.abs() {
                a + da / (da - db) * (b - a)
            } else {
                b + db / (db - da) * (a - b)
            });
        }
    }
    out
}

/// Adaptive double-exponential quadrature: bisects until each part's
/// error estimate is below its share of the tolerance.
pub fn adaptive(f: &dyn Fn(f64) -> f64, a: f64, b: f64, tolerance: f64, depth: u32) -> f64 {
    if b <= a {
        return 0.0;
    }
    let out = double_exponential::integrate(f, a, b, tolerance);
    if out.error_estimate <= tolerance || depth == 0 {
        return out.integral;
    }
    let mid = 0.5 * (a + b);
    adaptive(f, a, mid, 0.5 * tolerance, depth - 1)
        + adaptive(f, mid, b, 0.5 * tolerance, depth - 1)
}

/// Adaptive quadrature that does not trust a single rule's own error
/// estimate: an interval is accepted when the double-exponential result on
/// it and the sum of the results on its two halves agree to the tolerance.
pub fn checked(f: &dyn Fn(f64) -> f64, a: f64, b: f64, tolerance: f64, depth: u32) -> f64 {
    let whole = double_exponential::integrate(f, a, b, tolerance).integral;
    checked_from(f, a, b, whole, tolerance, depth)
}

fn checked_from(
    f: &dyn Fn(f64) -> f64,
    a: f64,
    b: f64,
    whole: f64,
    tolerance: f64,
    depth: u32,
) -> f64 {
    if b <= a {
        return 0.0;
    }
    let mid = 0.5 * (a + b);
    let left = double_exponential::integrate(f, a, mid, 0.5 * tolerance).integral;
    let right = double_exponential::integrate(f, mid, b, 0.5 * tolerance).integral;
    if (left + right - whole).abs() <= tolerance || depth == 0 {
        return left + right;
    }
    checked_from(f, a, mid, left, 0.5 * tolerance, depth - 1)
        + checked_from(f, mid, b, right, 0.5 * tolerance, depth - 1)
}

// ---------------------------------------------------------------------------
// Closed forms
// ---------------------------------------------------------------------------

/// A rectangle [x0, x1] × [y0, y1] at height h above P = 0, facing down
/// (counter-clockwise seen from below), with N = z and E_r = z.
pub fn ceiling(x0: f64, x1: f64, y0: f64, y1: f64, h: f64) -> Config3 {
    Config3 {
        light: vec![
            DVec3::new(x0, y0, h),
            DVec3::new(x0, y1, h),
            DVec3::new(x1, y1, h),
            DVec3::new(x1, y0, h),
        ],
        position: DVec3::ZERO,
        normal: DVec3::Z,
        view: DVec3::Z,
    }
}

/// D of the rectangle [0, a] × [0, b] at height h with one corner above P
/// (the classical differential-area-to-parallel-rectangle form factor):
/// `(1/2π) [X/√(1+X²) atan(Y/√(1+X²)) + Y/√(1+Y²) atan(X/√(1+Y²))]`.
pub fn corner_form_factor(a: f64, b: f64, h: f64) -> f64 {
    let (x, y) = (a / h, b / h);
    let (sx, sy) = ((1.0 + x * x).sqrt(), (1.0 + y * y).sqrt());
    (x / sx * (y / sx).atan() + y / sy * (x / sy).atan()) / TAU
}

/// Solid angle of the same corner rectangle: `atan(ab / (h √(a²+b²+h²)))`.
pub fn corner_solid_angle(a: f64, b: f64, h: f64) -> f64 {
    (a * b / (h * (a * a + b * b + h * h).sqrt())).atan()
}

/// Either corner quantity over [x0, x1] × [y0, y1] by inclusion–exclusion
/// of signed corner rectangles (signed extents give signed values).
pub fn rectangle(f: fn(f64, f64, f64) -> f64, x0: f64, x1: f64, y0: f64, y1: f64, h: f64) -> f64 {
    let g = |x: f64, y: f64| x.signum() * y.signum() * f(x.abs(), y.abs(), h);
    g(x1, y1) - g(x0, y1) - g(x1, y0) + g(x0, y0)
}

// ---------------------------------------------------------------------------
// Random configurations
// ---------------------------------------------------------------------------

/// A fixed-seed proptest configuration with `cases` cases and no failure
/// files, so every run tests the same configurations.
pub fn seeded(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(0x5eed_a7ea_11c7),
        failure_persistence: None,
        ..Config::default()
    }
}

/// A uniformly distributed unit vector.
pub fn unit_vector() -> impl Strategy<Value = DVec3> {
    (-1.0..=1.0f64, 0.0..TAU).prop_map(|(z, phi)| {
        let r = (1.0 - z * z).max(0.0).sqrt();
        DVec3::new(r * phi.cos(), r * phi.sin(), z)
    })
}

/// A rotation, uniform enough for invariance tests.
pub fn rotation() -> impl Strategy<Value = DQuat> {
    (unit_vector(), 0.0..TAU).prop_map(|(axis, angle)| DQuat::from_axis_angle(axis, angle))
}

/// A convex quad: four points at sorted angles on an ellipse.
pub fn convex_quad() -> impl Strategy<Value = Vec<[f64; 2]>> {
    (
        0.3..1.5f64,
        0.3..1.5f64,
        0.0..TAU,
        prop::array::uniform4(-0.5..0.5f64),
    )
        .prop_map(|(rx, ry, turn, jitter)| {
            (0..4)
                .map(|k| {
                    let a = turn + k as f64 * PI / 2.0 + jitter[k];
                    [rx * a.cos(), ry * a.sin()]
                })
                .collect()
        })
}

/// A triangle with vertices at sorted angles on a circle.
pub fn triangle() -> impl Strategy<Value = Vec<[f64; 2]>> {
    (0.3..1.5f64, 0.0..TAU, prop::array::uniform3(-0.6..0.6f64)).prop_map(|(r, turn, jitter)| {
        (0..3)
            .map(|k| {
                let a = turn + k as f64 * TAU / 3.0 + jitter[k];
                [r * a.cos(), r * a.sin()]
            })
            .collect()
    })
}

/// A regular five-pointed star (non-convex, ten vertices, centred on the
/// origin so that the vertex centroid is its centre).
pub fn star() -> impl Strategy<Value = Vec<[f64; 2]>> {
    (0.4..1.5f64, 0.3..0.6f64, 0.0..TAU)
        .prop_map(|(outer, ratio, turn)| star_2d(outer, ratio, turn))
}

/// The star with circumradius `outer`, inner radius `ratio · outer`.
pub fn star_2d(outer: f64, ratio: f64, turn: f64) -> Vec<[f64; 2]> {
    (0..10)
        .map(|k| {
            let r = if k % 2 == 0 { outer } else { ratio * outer };
            let a = turn + k as f64 * TAU / 10.0;
            [r * a.cos(), r * a.sin()]
        })
        .collect()
}

/// A convex quad with collinear vertices (edge midpoints) inserted and
/// some vertices repeated, and sometimes the first vertex repeated at
/// the end.
pub fn messy_quad() -> impl Strategy<Value = Vec<[f64; 2]>> {
    (convex_quad(), 0usize..4, 0usize..4, any::<bool>()).prop_map(|(quad, mid, dup, close)| {
        let mut out = Vec::new();
        for (k, &v) in quad.iter().enumerate() {
            out.push(v);
            if k == dup {
                out.push(v);
            }
            if k == mid {
                let w = quad[(k + 1) % 4];
                out.push([0.5 * (v[0] + w[0]), 0.5 * (v[1] + w[1])]);
                out.push([0.25 * v[0] + 0.75 * w[0], 0.25 * v[1] + 0.75 * w[1]]);
            }
        }
        if close {
            out.push(quad[0]);
        }
        out
    })
}

/// Any of the light shapes, in the light's own plane (counter-clockwise).
pub fn shape() -> impl Strategy<Value = Vec<[f64; 2]>> {
    prop_oneof![convex_quad(), star(), messy_quad(), triangle()]
}

/// Places a planar shape: centred at `centre`, front normal `normal`.
pub fn place(shape: &[[f64; 2]], centre: DVec3, normal: DVec3) -> Vec<DVec3> {
    let (e1, e2) = normal.any_orthonormal_pair();
    shape
        .iter()
        .map(|v| centre + v[0] * e1 + v[1] * e2)
        .collect()
}

/// How the shading point's normal and view are chosen.
#[derive(Debug, Clone, Copy)]
pub struct Aim {
    /// Height of P in front of the light's plane (negative: behind).
    pub height: f64,
    /// Lateral offset of P from the light's centre, in the light's plane.
    pub offset: [f64; 2],
    /// N = normalize(toward the light + tilt · random): large tilts make
    /// the horizon cut the light.
    pub tilt: f64,
    /// When true the lobe axis E_r is aimed at a point near the light (the
    /// view is its mirror image); otherwise the view is random around N.
    pub aim_lobe: bool,
    /// Spread of the lobe aim / view around their centres.
    pub spread: f64,
}

/// Random aims: P mostly in front at heights 0.05 .. 2.5, one in ten behind.
pub fn aim() -> impl Strategy<Value = Aim> {
    (
        0.05..2.5f64,
        prop::bool::weighted(0.1),
        prop::array::uniform2(-1.5..1.5f64),
        0.0..2.5f64,
        prop::bool::weighted(0.7),
        0.0..1.2f64,
    )
        .prop_map(|(h, behind, offset, tilt, aim_lobe, spread)| Aim {
            height: if behind { -h } else { h },
            offset,
            tilt,
            aim_lobe,
            spread,
        })
}

/// A random configuration: any shape, anywhere, any orientation.
pub fn config() -> impl Strategy<Value = Config3> {
    (
        shape(),
        unit_vector(),
        prop::array::uniform3(-3.0..3.0f64),
        aim(),
        unit_vector(),
        unit_vector(),
        prop::array::uniform2(-1.0..1.0f64),
    )
        .prop_map(|(shape, light_normal, centre, aim, r1, r2, target)| {
            make_config(
                &shape,
                light_normal,
                DVec3::from(centre),
                aim,
                r1,
                r2,
                target,
            )
        })
}

/// A configuration built from its random ingredients.
pub fn make_config(
    shape: &[[f64; 2]],
    light_normal: DVec3,
    centre: DVec3,
    aim: Aim,
    r1: DVec3,
    r2: DVec3,
    target: [f64; 2],
) -> Config3 {
    let light = place(shape, centre, light_normal);
    let (e1, e2) = light_normal.any_orthonormal_pair();
    let position = centre + aim.height * light_normal + aim.offset[0] * e1 + aim.offset[1] * e2;
    let toward = (centre - position).normalize();
    let normal = (toward + aim.tilt * r1).normalize_or(toward);
    let view = if aim.aim_lobe {
        // Aim E_r at a point of the light's plane near its centre; the
        // view is the mirror image of E_r about N.
        let spot = centre + target[0] * e1 + target[1] * e2;
        let lobe = ((spot - position).normalize() + 0.2 * aim.spread * r2).normalize_or(toward);
        2.0 * normal.dot(lobe) * normal - lobe
    } else {
        (normal + aim.spread * r2).normalize_or(normal)
    };
    Config3 {
        light,
        position,
        normal,
        view,
    }
}

/// Log-uniform integer exponent in [0, max]: `floor(exp(U(0, ln(max+1)))) − 1`.
pub fn log_uniform_exponent(max: f64) -> impl Strategy<Value = u32> {
    (0.0..=(max + 1.0).ln()).prop_map(move |x| (x.exp().floor() - 1.0).clamp(0.0, max) as u32)
}

// ---------------------------------------------------------------------------
// Tolerances
// ---------------------------------------------------------------------------

/// Agreement required between the kernel's analytic values (D, and S in
/// exact mode) and the reference integrator.
pub const AGREEMENT: f64 = 1e-9;

/// Error bound of the reference integrator itself, for tests that compare
/// an approximate method with it: measured ≤ 2.5e-11 on 300 random
/// configurations with non-integer exponents (against a run with ten times
/// tighter quadrature tolerances).
pub const REFERENCE_ERROR: f64 = 1e-10;

/// Rounding error of the exact recurrence, for tests that compare an
/// approximate method with it (its unit tests measure ≤ 3e-13 up to n = 1e5).
pub const EXACT_ROUNDING: f64 = 1e-12;
