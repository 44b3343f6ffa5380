//! The result of shading one point: the paper's two dimensionless factors.

/// The two dimensionless factors of the paper's model (`docs/model.md`,
/// Tanaka–Takahashi 1991, eq. 9–12): the reflected radiance is
/// `I_r = k_d R_d L · D + k_s R_s L · S`.
///
/// The analytic methods give both in [0, 1]. The sampling baselines
/// ([`crate::Method::Points`], [`crate::Method::MonteCarlo`]) give
/// approximations that are not clamped (a Monte Carlo estimate is unbiased
/// only unclamped), so a single value may exceed 1.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Shading {
    /// D = (1/π) ∫_{Ω⁺} (N·u) dω, in [0, 1].
    pub diffuse: f64,
    /// S = ((n+1)/2π) ∫_{Ω⁺} max(0, E_r·u)^n dω, in [0, 1].
    pub specular: f64,
}
