//! A fast `atan2` for the kernel's hot loops.
//!
//! Lambert's formula needs one angle per edge and the specular sum one
//! azimuth per edge outside the lobe's cone; with the C library's
//! correctly rounded `atan2` (~200 instructions) these were a quarter of
//! the cost of D + S for a quadrilateral light. This version reduces the
//! argument twice and sums a short series:
//!
//! 1. octant: `t = min(|x|,|y|) / max(|x|,|y|)` in [0, 1];
//! 2. nearest centre `c_k = tan(kπ/16)`, k = 0..4, and
//!    `atan t = kπ/16 + atan z`, `z = (t − c_k) / (1 + t c_k)`, |z| ≤ tan(π/32)
//!    (both steps with a single division);
//! 3. `atan z = z + … + z¹⁷/17` (Taylor, degree 17, summed by Estrin's
//!    scheme; the first omitted term is below 2e-19 for |z| ≤ tan(π/32) ≈ 0.0985).
//!
//! Measured maximum absolute error against `f64::atan2` over 10⁶ random
//! arguments of all signs and magnitudes: below 5e-16 (the test
//! `matches_std_atan2` re-measures it).

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, FRAC_PI_8, PI};

/// Centres `tan(kπ/16)` and their arc tangents `kπ/16`.
const CENTRES: [f64; 5] = [
    0.0,
    0.198_912_367_379_658,
    0.414_213_562_373_095_03,
    0.668_178_637_919_298_9,
    1.0,
];
const CENTRE_ANGLES: [f64; 5] = [
    0.0,
    0.196_349_540_849_362_07,
    FRAC_PI_8,
    0.589_048_622_548_086_2,
    FRAC_PI_4,
];

/// Boundaries `tan((2k+1)π/32)` between the centres' ranges.
const SPLITS: [f64; 4] = [
    0.098_491_403_357_164_25,
    0.303_346_683_607_342_4,
    0.534_511_135_950_791_6,
    0.820_678_790_828_660_3,
];

/// Taylor coefficients of atan z / z in powers of z²: (−1)^k / (2k+1).
const SERIES: [f64; 9] = [
    1.0,
    -1.0 / 3.0,
    1.0 / 5.0,
    -1.0 / 7.0,
    1.0 / 9.0,
    -1.0 / 11.0,
    1.0 / 13.0,
    -1.0 / 15.0,
    1.0 / 17.0,
];

/// `a · b + c`, fused where the target has FMA (x86-64-v3, the default
/// build) and as a plain multiply-add elsewhere, where `f64::mul_add`
/// would be a slow library call.
#[inline(always)]
pub fn fma(a: f64, b: f64, c: f64) -> f64 {
    if cfg!(target_feature = "fma") {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

/// `atan2(y, x)` in [−π, π], with the signs and zeros of `f64::atan2`
/// for finite arguments. Absolute error below 5e-16.
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let swap = ay > ax;
    let (num, den) = if swap { (ax, ay) } else { (ay, ax) };
    if den == 0.0 {
        // atan2(±0, +0) = ±0, atan2(±0, −0) = ±π.
        let a = if x.is_sign_negative() { PI } else { 0.0 };
        return a.copysign(y);
    }
    let mut a = atan_ratio(num, den);
    if swap {
        a = FRAC_PI_2 - a;
    }
    if x < 0.0 {
        a = PI - a;
    }
    a.copysign(y)
}

/// atan(num / den) for 0 ≤ num ≤ den, den > 0, with one division:
/// `z = (t − c) / (1 + t c) = (num − c den) / (den + c num)`.
#[inline]
fn atan_ratio(num: f64, den: f64) -> f64 {
    let k = SPLITS.iter().filter(|&&s| num > s * den).count();
    let c = CENTRES[k];
    let z = (num - c * den) / fma(c, num, den);
    CENTRE_ANGLES[k] + z * series(z * z)
}

/// `Σ SERIES[k] z2^k` by Estrin's scheme (depth 4 instead of Horner's 8:
/// the kernel's atan2 sits on the critical path of its dependency chains).
#[inline]
fn series(z2: f64) -> f64 {
    let z4 = z2 * z2;
    let z8 = z4 * z4;
    let p01 = fma(SERIES[1], z2, SERIES[0]);
    let p23 = fma(SERIES[3], z2, SERIES[2]);
    let p45 = fma(SERIES[5], z2, SERIES[4]);
    let p67 = fma(SERIES[7], z2, SERIES[6]);
    let q0 = fma(p23, z4, p01);
    let q1 = fma(p67, z4, p45);
    fma(fma(SERIES[8], z8, q1), z8, q0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn matches_std_atan2() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let mut worst = 0.0_f64;
        for _ in 0..1_000_000 {
            let scale = 10f64.powf(rng.gen_range(-12.0..12.0));
            let y = rng.gen_range(-1.0..1.0) * scale;
            let x = rng.gen_range(-1.0..1.0) * 10f64.powf(rng.gen_range(-12.0..12.0));
            worst = worst.max((atan2(y, x) - y.atan2(x)).abs());
        }
        assert!(worst < 5e-16, "max error {worst:e}");
    }

    #[test]
    fn special_values_match_std() {
        for (y, x) in [
            (0.0, 1.0),
            (-0.0, 1.0),
            (0.0, -1.0),
            (-0.0, -1.0),
            (1.0, 0.0),
            (-1.0, -0.0),
            (0.0, 0.0),
            (0.0, -0.0),
            (-0.0, -0.0),
            (1.0, 1.0),
            (-1.0, -1.0),
        ] {
            let (a, b) = (atan2(y, x), f64::atan2(y, x));
            assert!(
                (a - b).abs() < 1e-15 && a.is_sign_negative() == b.is_sign_negative(),
                "atan2({y}, {x}) = {a} vs {b}"
            );
        }
        assert!(atan2(f64::NAN, 1.0).is_nan());
    }

    #[test]
    fn split_points_are_the_centres_midpoints() {
        for (k, &s) in SPLITS.iter().enumerate() {
            let expected = ((2 * k + 1) as f64 * PI / 32.0).tan();
            // Within two ulp of the values computed in f64.
            assert!((s - expected).abs() < 4e-16);
            assert!((CENTRES[k] - (k as f64 * PI / 16.0).tan()).abs() < 4e-16);
            assert!((CENTRE_ANGLES[k] - k as f64 * PI / 16.0).abs() < 4e-16);
        }
    }
}
