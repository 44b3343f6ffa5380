//! Surface materials: the paper's reflection model.

use glam::DVec3;

/// A material of the paper's model (Tanaka–Takahashi 1991, eq. 9–11):
/// `I_r = k_d R_d L · D + k_s R_s L · S`, with `k_d + k_s = 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Name (the scene's table key, or `file:newmtl` for MTL materials).
    pub name: String,
    /// Diffuse reflectance R_d (linear RGB).
    pub diffuse: DVec3,
    /// Specular reflectance R_s (linear RGB).
    pub specular: DVec3,
    /// Diffuse fraction k_d.
    pub kd: f64,
    /// Specular fraction k_s = 1 − k_d.
    pub ks: f64,
    /// Phong exponent n ≥ 0.
    pub exponent: f64,
}
