//! Chebyshev series on `[-1, 1]`: interpolation at first-kind nodes,
//! evaluation, term-by-term integration and conversion to monomials.
//!
//! Tanaka–Takahashi 1991, eq. (23)–(25): the integrand of H is expanded in
//! Chebyshev polynomials and each term is integrated in closed form.

use std::f64::consts::PI;

/// The `count` Chebyshev points of the first kind, `t_j = cos(π (j + ½) / count)`.
pub fn nodes(count: usize) -> Vec<f64> {
    (0..count)
        .map(|j| (PI * (j as f64 + 0.5) / count as f64).cos())
        .collect()
}

/// Coefficients `a_k` of the interpolant `Σ a_k T_k(t)` through the values
/// `f_j` at [`nodes`]`(f.len())` (discrete cosine transform, O(N²)).
#[cfg(test)]
pub fn coefficients(values: &[f64]) -> Vec<f64> {
    Transform::new(values.len()).coefficients(values)
}

/// The discrete cosine transform from values at [`nodes`]`(count)` to
/// Chebyshev coefficients, with its cosines computed once.
#[derive(Debug, Clone)]
pub struct Transform {
    count: usize,
    /// `cos(π k (j + ½) / count)`, row k.
    cosines: Vec<f64>,
}

impl Transform {
    /// The transform for `count` nodes.
    pub fn new(count: usize) -> Self {
        let cosines = (0..count * count)
            .map(|i| {
                let (k, j) = (i / count, i % count);
                (PI * k as f64 * (j as f64 + 0.5) / count as f64).cos()
            })
            .collect();
        Self { count, cosines }
    }

    /// Coefficients of the interpolant through `values` (length `count`).
    pub fn coefficients(&self, values: &[f64]) -> Vec<f64> {
        assert_eq!(values.len(), self.count, "one value per node");
        let scale = 2.0 / self.count as f64;
        let mut a: Vec<f64> = self
            .cosines
            .chunks_exact(self.count.max(1))
            .map(|row| scale * row.iter().zip(values).map(|(c, f)| c * f).sum::<f64>())
            .collect();
        if let Some(a0) = a.first_mut() {
            *a0 *= 0.5;
        }
        a
    }
}

/// `Σ a_k T_k(t)` by Clenshaw's recurrence.
pub fn evaluate(a: &[f64], t: f64) -> f64 {
    let (mut b1, mut b2) = (0.0, 0.0);
    for &ak in a.iter().skip(1).rev() {
        let b0 = ak + 2.0 * t * b1 - b2;
        b2 = b1;
        b1 = b0;
    }
    a.first().copied().unwrap_or(0.0) + t * b1 - b2
}

/// Coefficients of the antiderivative `F(t) = ∫_{-1}^t Σ a_k T_k`, one degree
/// higher, from `∫T_0 = T_1`, `∫T_1 = T_2/4`,
/// `∫T_k = T_{k+1}/(2(k+1)) − T_{k−1}/(2(k−1))` (Tanaka–Takahashi 1991, eq. 24–25).
pub fn antiderivative(a: &[f64]) -> Vec<f64> {
    let m = a.len();
    let at = |k: usize| a.get(k).copied().unwrap_or(0.0);
    let mut big = vec![0.0; m + 1];
    for (k, bk) in big.iter_mut().enumerate().skip(1) {
        *bk = if k == 1 {
            at(0) - 0.5 * at(2)
        } else {
            (at(k - 1) - at(k + 1)) / (2.0 * k as f64)
        };
    }
    // F(−1) = 0: T_k(−1) = (−1)^k.
    big[0] = -big
        .iter()
        .enumerate()
        .skip(1)
        .map(|(k, b)| if k % 2 == 0 { *b } else { -b })
        .sum::<f64>();
    big
}

/// Monomial coefficients `c_j` with `Σ a_k T_k(t) = Σ c_j t^j`, via
/// `T_{k+1} = 2t T_k − T_{k−1}`. Well conditioned for the low degrees
/// (≤ 12) used in tables; the tables' error checks run on the result.
pub fn to_monomial(a: &[f64]) -> Vec<f64> {
    let m = a.len();
    let mut out = vec![0.0; m];
    // Power-basis coefficients of T_{k−1} and T_k.
    let mut t_prev = vec![0.0; m];
    let mut t_cur = vec![0.0; m];
    if m == 0 {
        return out;
    }
    t_cur[0] = 1.0;
    for (k, &ak) in a.iter().enumerate() {
        for (o, t) in out.iter_mut().zip(&t_cur) {
            *o += ak * t;
        }
        // T_1 = t T_0; T_{k+1} = 2t T_k − T_{k−1} for k ≥ 1.
        let factor = if k == 0 { 1.0 } else { 2.0 };
        let mut next = vec![0.0; m];
        for j in 0..m {
            if j + 1 < m {
                next[j + 1] += factor * t_cur[j];
            }
            next[j] -= if k == 0 { 0.0 } else { t_prev[j] };
        }
        t_prev = std::mem::replace(&mut t_cur, next);
    }
    out
}

/// `Σ c_j t^j` by Horner's rule.
#[cfg(test)]
pub fn horner(c: &[f64], t: f64) -> f64 {
    // Plain multiply-add: `mul_add` is a library call without the FMA target feature.
    c.iter().rev().fold(0.0, |acc, &cj| acc * t + cj)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn interpolate(f: impl Fn(f64) -> f64, count: usize) -> Vec<f64> {
        coefficients(&nodes(count).iter().map(|&t| f(t)).collect::<Vec<_>>())
    }

    #[test]
    fn interpolates_polynomials_exactly() {
        let f = |t: f64| 3.0 - 2.0 * t + 0.5 * t * t * t;
        let a = interpolate(f, 6);
        for t in [-1.0, -0.3, 0.2, 0.9] {
            assert!((evaluate(&a, t) - f(t)).abs() < 1e-14);
        }
        let c = to_monomial(&a);
        // Rounding of the O(N²) transform, amplified by T_k's leading 2^{k−1}.
        assert!((c[0] - 3.0).abs() < 1e-13 && (c[1] + 2.0).abs() < 1e-13);
        assert!(c[2].abs() < 1e-13 && (c[3] - 0.5).abs() < 1e-13);
        assert!((horner(&c, 0.7) - f(0.7)).abs() < 1e-14);
    }

    #[test]
    fn exponential_converges_spectrally() {
        let a = interpolate(f64::exp, 16);
        let worst = (0..=100)
            .map(|i| -1.0 + 0.02 * i as f64)
            .map(|t| (evaluate(&a, t) - t.exp()).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-14, "{worst}");
    }

    #[test]
    fn antiderivative_integrates_term_by_term() {
        // Tanaka–Takahashi 1991, eq. (24)–(25).
        let a = interpolate(|t| (2.0 * t).cos(), 20);
        let big = antiderivative(&a);
        for t in [-1.0_f64, -0.5, 0.0, 0.4, 1.0] {
            let exact = ((2.0 * t).sin() - (-2.0f64).sin()) / 2.0;
            assert!((evaluate(&big, t) - exact).abs() < 1e-14, "t = {t}");
        }
    }
}
