//! Display encoding: linear RGB to 8-bit sRGB.

/// The sRGB transfer function (IEC 61966-2-1:1999, §5.2) of a linear
/// value, clamped to [0, 1], quantised to 8 bits with rounding.
pub fn srgb_encode_u8(linear: f64) -> u8 {
    // The linear segment below 0.0031308 avoids the power law's infinite
    // slope at zero; NaN maps to 0 with the clamp's negative branch.
    let v = if linear.is_nan() { 0.0 } else { linear.clamp(0.0, 1.0) };
    let encoded = if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    };
    (encoded * 255.0).round() as u8
}

/// Relative luminance Y of linear sRGB (Rec. 709 primaries, D65; ITU-R
/// BT.709-6, item 3.3).
pub fn luminance([r, g, b]: [f64; 3]) -> f64 {
    0.2126 * r + 0.7152 * g + 0.0722 * b
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn srgb_is_continuous_at_the_knee() {
        let below = 12.92 * 0.003_130_8;
        let above = 1.055 * 0.003_130_8f64.powf(1.0 / 2.4) - 0.055;
        assert!((below - above).abs() < 1e-6);
    }

    #[test]
    fn white_has_unit_luminance() {
        assert!((luminance([1.0, 1.0, 1.0]) - 1.0).abs() < 1e-15);
    }
}
