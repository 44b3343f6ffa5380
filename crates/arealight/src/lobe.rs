//! The per-exponent Chebyshev table behind the specular factor S.
//!
//! # What is tabulated
//!
//! Tanaka–Takahashi 1991 split the lobe region into signed pole triangles
//! (eq. 15–18), integrate θ in closed form (eq. 20–21) and are left with
//! `H(n, α, β) = ∫_0^β (cos²φ / (tan²α + cos²φ))^{(n+1)/2} dφ` (eq. 22),
//! which they expand in Chebyshev polynomials (eq. 23–25). In φ the
//! integrand of H has a jump of width ~tan α at φ = π/2 (the edge passing
//! near the pole), which no fixed degree resolves. Written with the arc
//! length s along the edge instead of the azimuth φ (tan φ = tan s / sin α)
//! the same pole-triangle integral becomes
//!
//! ```text
//! G = (1/2π) (β − H) = (1/2π) K(α, s),   K(α, s) = sin α ∫_0^s q(cos α cos σ) dσ,
//! q(x) = (1 − x^{n+1}) / (1 − x²),
//! ```
//!
//! which is analytic in (α, s) for every n ≥ 0: the pole singularity is
//! gone. K is what this module tabulates, per exponent n.
//!
//! # Cone truncation (the error bound's first part)
//!
//! Outside the cone θ ≥ θ_c around E_r, with `cos^{n+1} θ_c = ε_c`, the lobe
//! holds mass `ε_c` (paper eq. 10), so there the integrand `q` is replaced
//! by `1 / (1 − x²)`, whose integral is the azimuth φ in closed form. This
//! changes S by at most `ε_c` whatever the polygon. The table is only
//! needed inside the cone.
//!
//! # Coordinates and fit
//!
//! The table is a uniform G × G grid of tensor Chebyshev patches of degree
//! [`DEGREE`] over normalised coordinates (X, Y) ∈ [0, 1]² of (α, |s|):
//!
//! * [`Coordinates::Angular`]: `X = tan(α/2) / tan(θ_c/2)` — rational in the
//!   sines and cosines the kernel already has, so evaluation needs no
//!   transcendental function. Used for integer n and for n ≥
//!   [`LOG_COORDINATES_BELOW`].
//! * [`Coordinates::Logarithmic`]: `X = sqrt(−ln cos α) / sqrt(−ln cos θ_c)`.
//!   For non-integer n, `x^{n+1}` is not analytic at x = 0 (the lobe's
//!   horizon), and for small n the cone reaches within `cos θ_c` of it;
//!   in these coordinates `x^{n+1} = ε_c^{X² + Y²}` is analytic
//!   everywhere and the cone is exactly the unit disc.
//!
//! The grid is the smallest in [`GRIDS`] whose measured maximum error,
//! over [`VERIFY_PER_PATCH`]² points per patch inside the cone (none of them
//! interpolation nodes), is at most half the target. Reference values of K
//! come from integrating the Chebyshev series of the integrand term by term
//! (paper eq. 24–25) on panels in Y.

use std::f64::consts::PI;
use std::sync::OnceLock;

use wide::f64x4;

use crate::chebyshev;
use crate::error::{Error, Result};
use crate::fastmath::fma;

/// Degree of each patch in each variable (8 coefficients: two 4-lane
/// vectors per row in [`PhongTable::evaluate`]).
pub const DEGREE: usize = 7;
const ORDER: usize = DEGREE + 1;

/// Monomial coefficients of one patch, `c[l][k]` for `X^k Y^l`: rows by
/// Y-power so that the inner loop runs over X-powers contiguously.
type Patch = [[f64; ORDER]; ORDER];

/// Grid sizes tried in turn, coarsest first. Steps of at most ~1.33×
/// rather than doubling: the patch error falls like G^−(DEGREE+1), so a
/// doubling overshoots the target by up to 2⁸, and a table larger than
/// needed costs cache misses at every look-up (at G = 8 one exponent's
/// table is 32 KiB, a core's whole L1 data cache on many machines).
pub const GRIDS: [usize; 19] = [
    1, 2, 3, 4, 5, 6, 7, 8, 10, 12, 14, 16, 20, 24, 32, 40, 48, 64, 80,
];

/// Verification points per patch and per dimension.
pub const VERIFY_PER_PATCH: usize = 12;

/// The first table of a kernel holds the error bound on S for regions with
/// up to this many edges entering the cone after clipping (a star light
/// clipped twice has at most 14 edges in all). Each such edge costs two
/// table look-ups, so a table for `m` edges has the target
/// `(1 − CONE_SHARE) · tolerance · π / m`; regions with more edges in the
/// cone are evaluated with a finer table (see [`PhongTables`]).
pub const EDGE_BUDGET: usize = 32;

/// Each finer table allows this many times more edges than the one before
/// (its target is that much tighter; the grid grows by about its
/// (DEGREE+1)-th root, ~1.19×).
pub const EDGE_BUDGET_STEP: usize = 4;

/// Finer tables a kernel may build, beyond the first: budgets up to
/// `EDGE_BUDGET · EDGE_BUDGET_STEP^FINER_LEVELS` = 131 072 edges.
pub const FINER_LEVELS: usize = 6;

/// Share of the tolerance spent on the cone truncation: `ε_c = CONE_SHARE · tol`.
pub const CONE_SHARE: f64 = 0.25;

/// Smallest supported tolerance: below it the table's target approaches
/// the rounding error of K in f64 (~1e-15 relative).
pub const MIN_TOLERANCE: f64 = 1e-10;

/// Largest supported tolerance.
pub const MAX_TOLERANCE: f64 = 0.1;

/// Non-integer exponents below this use [`Coordinates::Logarithmic`]: for
/// them the cone comes within `cos θ_c = ε_c^{1/(n+1)}` (< 0.2 at tolerance
/// 1e-6) of the lobe's horizon, where `x^{n+1}` is not analytic.
pub const LOG_COORDINATES_BELOW: f64 = 8.0;

/// Chebyshev nodes per integration panel for the reference values of K.
const PANEL_NODES: usize = 28;

/// Fewest integration panels over Y ∈ [0, 1].
const MIN_PANELS: usize = 8;

/// Verified error must be at most the target divided by this.
const SAFETY: f64 = 2.0;

/// Normalised coordinates of the table; see the module documentation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Coordinates {
    /// `X = tan(θ/2) / tan(θ_c/2)`.
    Angular {
        /// `tan(θ_c / 2)`.
        tan_half_cone: f64,
    },
    /// `X = sqrt(−ln cos θ) / sqrt(−ln cos θ_c)`.
    Logarithmic {
        /// `sqrt(−ln cos θ_c)`.
        root_log_cone: f64,
    },
}

/// An angle θ with the quantities the integrand needs, accurate near 0.
#[derive(Debug, Clone, Copy)]
struct Angle {
    sin: f64,
    cos: f64,
    /// `1 − cos θ`, without cancellation.
    versine: f64,
    /// `dθ/dX`.
    jacobian: f64,
}

impl Coordinates {
    fn angle(self, x: f64) -> Angle {
        match self {
            Coordinates::Angular { tan_half_cone } => {
                // θ = 2 atan(τ), τ = X tan(θ_c/2): all rational in τ.
                let tau = x * tan_half_cone;
                let d = 1.0 + tau * tau;
                Angle {
                    sin: 2.0 * tau / d,
                    cos: (1.0 - tau * tau) / d,
                    versine: 2.0 * tau * tau / d,
                    jacobian: 2.0 * tan_half_cone / d,
                }
            }
            Coordinates::Logarithmic { root_log_cone } => {
                // cos θ = exp(−ℓ²), ℓ = X sqrt(−ln cos θ_c).
                let l = x * root_log_cone;
                let cos = (-l * l).exp();
                let versine = -(-l * l).exp_m1();
                let sin = (versine * (1.0 + cos)).sqrt();
                // dθ/dℓ = 2ℓ e^{−ℓ²} / sin θ, → √2 as ℓ → 0.
                let dtheta_dl = if l < 1e-8 {
                    std::f64::consts::SQRT_2
                } else {
                    2.0 * l * cos / sin
                };
                Angle {
                    sin,
                    cos,
                    versine,
                    jacobian: dtheta_dl * root_log_cone,
                }
            }
        }
    }

    /// X of an angle in `[0, π/2]` given by its sine and cosine.
    #[inline]
    pub fn coordinate(self, sin: f64, cos: f64) -> f64 {
        match self {
            Coordinates::Angular { tan_half_cone } => sin / ((1.0 + cos) * tan_half_cone),
            Coordinates::Logarithmic { root_log_cone } => {
                // −ln cos θ, by ln_1p(−sin²)/2 where that is the accurate form.
                let s2 = sin * sin;
                let minus_log_cos = if s2 < 0.5 {
                    -0.5 * (-s2).ln_1p()
                } else {
                    -cos.ln()
                };
                minus_log_cos.max(0.0).sqrt() / root_log_cone
            }
        }
    }
}

/// How a table was made and how accurate it measured.
#[derive(Debug, Clone, PartialEq)]
pub struct TableReport {
    /// Phong exponent n.
    pub exponent: f64,
    /// Requested absolute tolerance on S.
    pub tolerance: f64,
    /// Coordinates of the grid.
    pub coordinates: Coordinates,
    /// Cone half-angle θ_c in radians (the interval of α and |s| is [0, θ_c]).
    pub cone_half_angle: f64,
    /// Lobe mass outside the cone, `ε_c = cos^{n+1} θ_c`.
    pub cone_truncation: f64,
    /// Patches per dimension.
    pub grid: usize,
    /// Degree per dimension of each patch.
    pub degree: usize,
    /// Edges entering the cone for which the bound on S holds: the target
    /// is `(1 − CONE_SHARE) · tolerance · π / edge_budget`.
    pub edge_budget: usize,
    /// Target maximum absolute error of K.
    pub target_error: f64,
    /// Measured maximum absolute error of K over the verification points.
    pub measured_error: f64,
    /// Number of verification points inside the cone.
    pub verification_points: usize,
}

impl TableReport {
    /// Bound on the absolute error of S for a region with `edges` edges:
    /// `ε_c + edges · 2 ε_K / 2π` with ε_K the measured table error.
    pub fn error_bound(&self, edges: usize) -> f64 {
        self.cone_truncation + edges as f64 * self.measured_error / PI
    }
}

/// The tables of one exponent and tolerance: the first, for up to
/// [`EDGE_BUDGET`] edges in the cone, built with the kernel; finer ones,
/// each for [`EDGE_BUDGET_STEP`] times more edges, built on first need and
/// kept (thread-safe: a kernel is shared across threads).
#[derive(Debug, Clone)]
pub struct PhongTables {
    base: PhongTable,
    /// `None` once a level proved unreachable.
    finer: [OnceLock<Option<Box<PhongTable>>>; FINER_LEVELS],
}

impl PhongTables {
    /// Builds the first table ([`PhongTable::new`]).
    pub fn new(n: f64, tolerance: f64) -> Result<Self> {
        Ok(Self {
            base: PhongTable::new(n, tolerance)?,
            finer: Default::default(),
        })
    }

    /// The first table, for up to [`EDGE_BUDGET`] edges in the cone.
    #[inline]
    pub fn base(&self) -> &PhongTable {
        &self.base
    }

    /// The finest table built so far that reached its target.
    pub fn finest(&self) -> &PhongTable {
        self.finer
            .iter()
            .rev()
            .find_map(|level| level.get().and_then(|t| t.as_deref()))
            .unwrap_or(&self.base)
    }

    /// The coarsest table whose error bound holds for `edges` edges in the
    /// cone, built on first use; `None` beyond the finest supported budget
    /// or when no grid reaches its target.
    pub fn for_edges(&self, edges: usize) -> Option<&PhongTable> {
        if edges <= EDGE_BUDGET {
            return Some(&self.base);
        }
        let (n, tolerance) = (self.base.report.exponent, self.base.report.tolerance);
        let mut budget = EDGE_BUDGET;
        for level in &self.finer {
            budget *= EDGE_BUDGET_STEP;
            if edges <= budget {
                return level
                    .get_or_init(|| {
                        PhongTable::for_edges(n, tolerance, budget)
                            .ok()
                            .map(Box::new)
                    })
                    .as_deref();
            }
        }
        None
    }
}

/// Tabulated `K(α, s)` for one exponent; see the module documentation.
#[derive(Debug, Clone)]
pub struct PhongTable {
    /// `cos θ_c = ε_c^{1/(n+1)}`: points with `E_r·u < cos θ_c` are outside the cone.
    cos_cone: f64,
    coordinates: Coordinates,
    grid: usize,
    /// Monomial coefficients per patch.
    patches: Vec<Patch>,
    report: TableReport,
}

impl PhongTable {
    /// Builds the table for exponent `n` (0 ≤ n) and absolute tolerance on
    /// S, for regions with up to [`EDGE_BUDGET`] edges entering the cone.
    pub fn new(n: f64, tolerance: f64) -> Result<Self> {
        Self::for_edges(n, tolerance, EDGE_BUDGET)
    }

    /// Builds the table for exponent `n`, absolute tolerance on S, and up
    /// to `edge_budget` edges entering the cone: the coarsest grid of
    /// [`GRIDS`] whose measured error is at most half the target. An
    /// [`Error::ToleranceUnreachable`] when even the finest grid is not.
    pub fn for_edges(n: f64, tolerance: f64, edge_budget: usize) -> Result<Self> {
        if !(MIN_TOLERANCE..=MAX_TOLERANCE).contains(&tolerance) {
            return Err(Error::InvalidTolerance {
                value: tolerance,
                min: MIN_TOLERANCE,
                max: MAX_TOLERANCE,
            });
        }
        let integrand = Integrand::new(n, tolerance);
        let target = (1.0 - CONE_SHARE) * tolerance * PI / edge_budget as f64;
        let mut best = f64::INFINITY;
        for &grid in &GRIDS {
            let table = Self::fit(&integrand, grid, tolerance, target, edge_budget);
            if table.report.measured_error <= target / SAFETY {
                return Ok(table);
            }
            best = best.min(table.report.measured_error);
        }
        Err(Error::ToleranceUnreachable {
            exponent: n,
            tolerance,
            edges: edge_budget,
            target,
            measured: best,
        })
    }

    /// How the table was made and its measured error.
    pub fn report(&self) -> &TableReport {
        &self.report
    }

    /// `cos θ_c`.
    #[inline]
    pub fn cos_cone(&self) -> f64 {
        self.cos_cone
    }

    /// The table's coordinates.
    #[inline]
    pub fn coordinates(&self) -> Coordinates {
        self.coordinates
    }

    /// Y of the cone's boundary on an edge whose foot has X = `x` and cosine
    /// `cos_alpha`: the arc position where `cos α cos s = cos θ_c`.
    #[inline]
    pub fn boundary_coordinate(&self, x: f64, cos_alpha: f64) -> f64 {
        match self.coordinates {
            Coordinates::Angular { tan_half_cone } => {
                let c = self.cos_cone;
                ((cos_alpha - c) / (cos_alpha + c)).max(0.0).sqrt() / tan_half_cone
            }
            // −ln cos α − ln cos s = −ln cos θ_c: the unit circle.
            Coordinates::Logarithmic { .. } => (1.0 - x * x).max(0.0).sqrt(),
        }
    }

    /// K at normalised coordinates `x`, `y` in [0, 1] (clamped).
    #[inline]
    pub fn evaluate(&self, x: f64, y: f64) -> f64 {
        let g = self.grid as f64;
        let (i, tx) = cell(x, g, self.grid);
        let (j, ty) = cell(y, g, self.grid);
        let c = &self.patches[i * self.grid + j];
        // Horner in Y for every X-power at once (independent lanes), then in X.
        // Horner in Y for all eight X-powers at once (two 4-lane vectors).
        let t = f64x4::splat(ty);
        let lanes = |row: &[f64; ORDER]| {
            [
                f64x4::new([row[0], row[1], row[2], row[3]]),
                f64x4::new([row[4], row[5], row[6], row[7]]),
            ]
        };
        let [mut lo, mut hi] = lanes(&c[ORDER - 1]);
        for row in c[..ORDER - 1].iter().rev() {
            let [r_lo, r_hi] = lanes(row);
            lo = lo.mul_add(t, r_lo);
            hi = hi.mul_add(t, r_hi);
        }
        // Σ_k b_k tx^k by Estrin's scheme (depth 3: look-ups sit on the
        // kernel's critical path).
        let (b, h) = (lo.to_array(), hi.to_array());
        let (t2, t4) = (tx * tx, tx * tx * tx * tx);
        let low = fma(fma(b[3], tx, b[2]), t2, fma(b[1], tx, b[0]));
        let high = fma(fma(h[3], tx, h[2]), t2, fma(h[1], tx, h[0]));
        fma(high, t4, low)
    }

    fn fit(
        integrand: &Integrand,
        grid: usize,
        tolerance: f64,
        target: f64,
        edge_budget: usize,
    ) -> Self {
        let coordinates = integrand.coordinates;
        let nodes = chebyshev::nodes(ORDER);
        let transform = chebyshev::Transform::new(ORDER);
        let node_xs = cell_points(grid, &nodes);
        // K on the tensor grid of all nodes: column by column in α.
        let values: Vec<Vec<f64>> = node_xs
            .iter()
            .map(|&x| integrand.column(x, grid).at_all(&node_xs))
            .collect();
        let patches = (0..grid * grid)
            .map(|p| fit_patch(&transform, &values, p / grid, p % grid))
            .collect();
        let mut table = Self {
            cos_cone: integrand.cos_cone,
            coordinates,
            grid,
            patches,
            report: TableReport {
                exponent: integrand.n,
                tolerance,
                coordinates,
                cone_half_angle: integrand.cos_cone.acos(),
                cone_truncation: integrand.cone_truncation,
                grid,
                degree: DEGREE,
                edge_budget,
                target_error: target,
                measured_error: f64::INFINITY,
                verification_points: 0,
            },
        };
        table.verify(integrand);
        table
    }

    /// Measures the maximum error against reference values of K at
    /// points strictly between the nodes, inside the cone.
    fn verify(&mut self, integrand: &Integrand) {
        let fractions: Vec<f64> = (0..VERIFY_PER_PATCH)
            .map(|v| (2.0 * (v as f64 + 0.5) / VERIFY_PER_PATCH as f64) - 1.0)
            .collect();
        let xs = cell_points(self.grid, &fractions);
        let (mut worst, mut count) = (0.0_f64, 0);
        for &x in &xs {
            let column = integrand.column(x, self.grid);
            for (&y, k) in xs.iter().zip(column.at_all(&xs)) {
                if integrand.in_cone(x, y) {
                    worst = worst.max((self.evaluate(x, y) - k).abs());
                    count += 1;
                }
            }
        }
        self.report.measured_error = worst;
        self.report.verification_points = count;
    }
}

/// Cell index and local coordinate in [−1, 1] of `x` ∈ [0, 1] on `n` cells.
#[inline]
fn cell(x: f64, g: f64, n: usize) -> (usize, f64) {
    let u = (x.clamp(0.0, 1.0) * g).min(g);
    let i = (u as usize).min(n - 1);
    (i, 2.0 * (u - i as f64) - 1.0)
}

/// Points `(i + (t+1)/2) / grid` for every cell i and local point t.
fn cell_points(grid: usize, local: &[f64]) -> Vec<f64> {
    (0..grid)
        .flat_map(|i| {
            local
                .iter()
                .map(move |t| (i as f64 + 0.5 * (t + 1.0)) / grid as f64)
        })
        .collect()
}

/// Tensor Chebyshev fit of patch (i, j) from the node values, in monomials.
fn fit_patch(transform: &chebyshev::Transform, values: &[Vec<f64>], i: usize, j: usize) -> Patch {
    // Along Y for each X node, then along X for each Y power.
    let rows: Vec<Vec<f64>> = (0..ORDER)
        .map(|k| {
            let along_y = &values[i * ORDER + k][j * ORDER..(j + 1) * ORDER];
            chebyshev::to_monomial(&transform.coefficients(along_y))
        })
        .collect();
    let mut out = [[0.0; ORDER]; ORDER];
    for (l, out_row) in out.iter_mut().enumerate() {
        let column: Vec<f64> = rows.iter().map(|r| r[l]).collect();
        let mono = chebyshev::to_monomial(&transform.coefficients(&column));
        out_row.copy_from_slice(&mono);
    }
    out
}

/// The integrand of K for one exponent, and reference values of K.
struct Integrand {
    n: f64,
    panel_nodes: Vec<f64>,
    panel_transform: chebyshev::Transform,
    coordinates: Coordinates,
    cos_cone: f64,
    cone_truncation: f64,
}

impl Integrand {
    fn new(n: f64, tolerance: f64) -> Self {
        // ε_c = cos^{n+1} θ_c (Tanaka–Takahashi 1991, eq. 10).
        let cone_truncation = CONE_SHARE * tolerance;
        let cos_cone = cone_truncation.powf(1.0 / (n + 1.0));
        let logarithmic = n.fract() != 0.0 && n < LOG_COORDINATES_BELOW;
        let coordinates = if logarithmic {
            Coordinates::Logarithmic {
                root_log_cone: (-cos_cone.ln()).sqrt(),
            }
        } else {
            let theta = cos_cone.acos();
            Coordinates::Angular {
                tan_half_cone: (0.5 * theta).tan(),
            }
        };
        Self {
            n,
            panel_nodes: chebyshev::nodes(PANEL_NODES),
            panel_transform: chebyshev::Transform::new(PANEL_NODES),
            coordinates,
            cos_cone,
            cone_truncation,
        }
    }

    /// `q(x) = (1 − x^{n+1}) / (1 − x²)` from `ω = 1 − x`, without cancellation.
    fn q(&self, omega: f64) -> f64 {
        if omega < f64::MIN_POSITIVE {
            return 0.5 * (self.n + 1.0);
        }
        -((self.n + 1.0) * (-omega).ln_1p()).exp_m1() / (omega * (2.0 - omega))
    }

    fn in_cone(&self, x: f64, y: f64) -> bool {
        let (a, s) = (self.coordinates.angle(x), self.coordinates.angle(y));
        a.cos * s.cos >= self.cos_cone
    }

    /// Reference K(α(x), s(Y)) as a function of Y, by Chebyshev panels.
    fn column(&self, x: f64, grid: usize) -> Column {
        let alpha = self.coordinates.angle(x);
        let panels = grid.max(MIN_PANELS);
        let nodes = &self.panel_nodes;
        let h = 0.5 / panels as f64;
        let mut base = 0.0;
        let mut series = Vec::with_capacity(panels);
        for p in 0..panels {
            let mid = (2 * p + 1) as f64 * h;
            let g: Vec<f64> = nodes
                .iter()
                .map(|&t| {
                    let s = self.coordinates.angle(mid + h * t);
                    // ω = 1 − cos α cos s = (1 − cos α) + cos α (1 − cos s).
                    let omega = alpha.versine + alpha.cos * s.versine;
                    self.q(omega) * s.jacobian
                })
                .collect();
            let anti: Vec<f64> = chebyshev::antiderivative(&self.panel_transform.coefficients(&g))
                .into_iter()
                .map(|a| a * h)
                .collect();
            let total = chebyshev::evaluate(&anti, 1.0);
            series.push((base, anti));
            base += total;
        }
        Column {
            sin_alpha: alpha.sin,
            panels,
            series,
        }
    }
}

/// The antiderivative of K's integrand along one column, panel by panel.
struct Column {
    sin_alpha: f64,
    panels: usize,
    series: Vec<(f64, Vec<f64>)>,
}

impl Column {
    fn at(&self, y: f64) -> f64 {
        let (p, t) = cell(y, self.panels as f64, self.panels);
        let (base, anti) = &self.series[p];
        self.sin_alpha * (base + chebyshev::evaluate(anti, t))
    }

    fn at_all(&self, ys: &[f64]) -> Vec<f64> {
        ys.iter().map(|&y| self.at(y)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrand_limits() {
        let f = Integrand::new(3.0, 1e-6);
        // q(1) = (n+1)/2, q(0) = 1.
        assert!((f.q(0.0) - 2.0).abs() < 1e-15);
        assert!((f.q(1e-300) - 2.0).abs() < 1e-12);
        assert!((f.q(1.0) - 1.0).abs() < 1e-15);
        // n = 3: q(x) = 1 + x².
        let x: f64 = 0.3;
        assert!((f.q(1.0 - x) - (1.0 + x * x)).abs() < 1e-15);
    }

    #[test]
    fn exponent_one_gives_k_equals_sin_alpha_times_s() {
        // n = 1: q ≡ 1, so K = sin α · s exactly.
        let f = Integrand::new(1.0, 1e-6);
        let col = f.column(0.6, 4);
        let a = f.coordinates.angle(0.6);
        for y in [0.0, 0.25, 0.7, 1.0] {
            let s = f.coordinates.angle(y);
            let exact = a.sin * s.sin.atan2(s.cos);
            assert!((col.at(y) - exact).abs() < 1e-14, "y = {y}");
        }
    }

    #[test]
    fn tables_meet_their_target() {
        for n in [0.0, 1.0, 2.5, 16.0, 1000.0, 1e5] {
            let t = PhongTable::new(n, 1e-6).unwrap();
            let r = t.report();
            assert!(r.measured_error <= r.target_error, "{r:?}");
            assert!(r.verification_points > 0);
        }
    }

    #[test]
    fn finer_tables_meet_their_tighter_targets() {
        // Measured (grid per budget, tolerance 1e-6): n = 16 needs 6, 7, 8,
        // 10 patches for 32, 128, 512, 2048 edges; every budget up to
        // 131 072 edges is reachable at tolerances ≥ 1e-8.
        let tables = PhongTables::new(16.0, 1e-6).unwrap();
        let mut grid = 0;
        for edges in [EDGE_BUDGET, 100, 2000] {
            let r = tables.for_edges(edges).unwrap().report();
            assert!(r.edge_budget >= edges, "{r:?}");
            assert!(r.measured_error <= r.target_error, "{r:?}");
            // The bound on S for the budget's edge count is the tolerance.
            assert!(r.error_bound(r.edge_budget) <= r.tolerance, "{r:?}");
            assert!(r.grid >= grid, "finer budgets never need coarser grids");
            grid = r.grid;
        }
        assert!(tables.finest().report().edge_budget >= 2000);
        assert!(tables.for_edges(usize::MAX).is_none());
    }

    #[test]
    fn tolerance_out_of_range_is_rejected() {
        assert!(matches!(
            PhongTable::new(4.0, 0.0),
            Err(Error::InvalidTolerance { .. })
        ));
        assert!(PhongTable::new(4.0, 0.5).is_err());
    }
}
