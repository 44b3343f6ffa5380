//! The integrands of D and S for one incident direction.
//!
//! The paper's model (Tanaka–Takahashi 1991, eq. 9–11; `docs/model.md`):
//!
//! ```text
//! D = (1/π)       ∫_Ω [N·u > 0] (N·u) dω
//! S = ((n+1)/2π)  ∫_Ω [N·u > 0] max(0, E_r·u)^n dω
//! ```
//!
//! The sampling baselines evaluate these integrands at single directions:
//! light from below the horizon (N·u ≤ 0) contributes to neither term, and
//! the lobe is zero beyond E_r's hemisphere.

use std::f64::consts::{FRAC_1_PI, TAU};

use glam::DVec3;

use crate::frame::ShadingPoint;
use crate::shading::Shading;

/// The two integrands at one shading point, for one Phong exponent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Integrand {
    normal: DVec3,
    mirror: DVec3,
    power: Power,
    /// `(n + 1) / 2π`, the lobe's normalisation (paper eq. 9).
    lobe_scale: f64,
}

/// `x^n`: by repeated squaring for integer n (a few multiplications, within
/// ~log₂n ulp), else by `powf`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Power {
    Integer(i32),
    Real(f64),
}

impl Power {
    fn new(exponent: f64) -> Self {
        if exponent.fract() == 0.0 && exponent.abs() <= f64::from(i32::MAX) {
            Power::Integer(exponent as i32)
        } else {
            Power::Real(exponent)
        }
    }

    #[inline]
    fn of(self, x: f64) -> f64 {
        match self {
            Power::Integer(n) => x.powi(n),
            Power::Real(n) => x.powf(n),
        }
    }
}

impl Integrand {
    /// The integrands at `point` for Phong exponent `exponent`.
    pub fn new(point: &ShadingPoint, exponent: f64) -> Self {
        Self {
            normal: point.normal(),
            mirror: point.mirror(),
            power: Power::new(exponent),
            lobe_scale: (exponent + 1.0) / TAU,
        }
    }

    /// `[N·u > 0] (N·u)/π` and `[N·u > 0] ((n+1)/2π) max(0, E_r·u)^n` for
    /// the unit direction `u`.
    #[inline]
    pub fn at(&self, u: DVec3) -> Shading {
        let cos_n = self.normal.dot(u);
        if cos_n <= 0.0 {
            return Shading::default();
        }
        let cos_r = self.mirror.dot(u);
        let lobe = if cos_r > 0.0 {
            self.lobe_scale * self.power.of(cos_r)
        } else {
            0.0
        };
        Shading {
            diffuse: cos_n * FRAC_1_PI,
            specular: lobe,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn below_horizon_gives_zero_and_peak_gives_normalisation() {
        let p = ShadingPoint::new(DVec3::ZERO, DVec3::Z, DVec3::Z).unwrap();
        let f = Integrand::new(&p, 8.0);
        assert_eq!(f.at(-DVec3::Z), Shading::default());
        let peak = f.at(DVec3::Z);
        assert!((peak.diffuse - FRAC_1_PI).abs() < 1e-16);
        assert!((peak.specular - 9.0 / TAU).abs() < 1e-15);
        // Above the horizon but outside the lobe's hemisphere.
        let q = ShadingPoint::new(DVec3::ZERO, DVec3::Z, DVec3::new(1.0, 0.0, 0.2)).unwrap();
        let g = Integrand::new(&q, 8.0);
        assert_eq!(g.at(DVec3::new(0.9, 0.0, 0.1).normalize()).specular, 0.0);
    }

    #[test]
    fn integer_and_real_powers_agree() {
        for n in [0.0, 1.0, 16.0, 1000.0, 2.5] {
            for x in [0.5, 0.9, 0.999] {
                let (fast, slow) = (Power::new(n).of(x), f64::powf(x, n));
                assert!(
                    (fast / slow - 1.0).abs() < 1e-13,
                    "{x}^{n}: {fast} vs {slow}"
                );
            }
        }
    }
}
