//! Display encoding: linear RGB to 8-bit sRGB.

use std::sync::OnceLock;

/// The sRGB transfer function (IEC 61966-2-1:1999, §5.2) of a linear value
/// in [0, 1].
pub fn srgb_encode(linear: f64) -> f64 {
    // The linear segment below 0.0031308 avoids the power law's infinite
    // slope at zero.
    if linear <= 0.003_130_8 {
        12.92 * linear
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    }
}

/// The inverse of [`srgb_encode`] on [0, 1].
pub fn srgb_decode(encoded: f64) -> f64 {
    if encoded <= 0.04045 {
        encoded / 12.92
    } else {
        ((encoded + 0.055) / 1.055).powf(2.4)
    }
}

/// `round(255 · srgb_encode(v))` for `v` clamped to [0, 1] (NaN as 0), by
/// binary search in the linear values where the code steps up, instead of
/// a power per channel per pixel.
pub fn srgb_encode_u8(linear: f64) -> u8 {
    static STEPS: OnceLock<[f64; 255]> = OnceLock::new();
    // Code k starts where 255 · encode(v) reaches k − 0.5.
    let steps =
        STEPS.get_or_init(|| std::array::from_fn(|k| srgb_decode((k as f64 + 0.5) / 255.0)));
    // NaN fails every comparison: partition_point gives 0.
    steps.partition_point(|&step| step <= linear) as u8
}

/// Relative luminance Y of linear sRGB (Rec. 709 primaries, D65; ITU-R
/// BT.709-6, item 3.3).
pub fn luminance([r, g, b]: [f64; 3]) -> f64 {
    0.2126 * r + 0.7152 * g + 0.0722 * b
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The direct formula the table stands for.
    fn direct(v: f64) -> u8 {
        (srgb_encode(v.clamp(0.0, 1.0)) * 255.0).round() as u8
    }

    #[test]
    fn table_matches_the_formula() {
        let mut checked = 0;
        for i in 0..=200_000 {
            let v = i as f64 / 200_000.0;
            // Off the code boundaries, where either side is a rounding.
            let code = 255.0 * srgb_encode(v);
            if (code - code.floor() - 0.5).abs() < 1e-9 {
                continue;
            }
            assert_eq!(srgb_encode_u8(v), direct(v), "at {v}");
            checked += 1;
        }
        assert!(checked > 199_000);
    }

    #[test]
    fn srgb_end_points_and_mid_grey() {
        assert_eq!(srgb_encode_u8(0.0), 0);
        assert_eq!(srgb_encode_u8(1.0), 255);
        assert_eq!(srgb_encode_u8(7.0), 255);
        assert_eq!(srgb_encode_u8(-1.0), 0);
        assert_eq!(srgb_encode_u8(f64::NAN), 0);
        // 18 % grey encodes to 118 (0.4614 × 255 = 117.7).
        assert_eq!(srgb_encode_u8(0.18), 118);
    }

    #[test]
    fn srgb_is_continuous_at_the_knee_and_inverts() {
        assert!(
            (12.92 * 0.003_130_8 - (1.055 * 0.003_130_8f64.powf(1.0 / 2.4) - 0.055)).abs() < 1e-6
        );
        for v in [0.0, 0.001, 0.2, 0.5, 0.9, 1.0] {
            assert!((srgb_decode(srgb_encode(v)) - v).abs() < 1e-12, "{v}");
        }
    }

    #[test]
    fn white_has_unit_luminance() {
        assert!((luminance([1.0, 1.0, 1.0]) - 1.0).abs() < 1e-15);
    }
}
