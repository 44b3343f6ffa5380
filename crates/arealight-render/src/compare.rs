//! Error metrics between two renderings of the same view.
//!
//! Used to compare an approximate image (the paper's point lights, Monte
//! Carlo, or the Chebyshev method) against a reference (exact mode), on the
//! linear total radiance ([`Image::radiance`]) of every pixel and RGB
//! channel:
//!
//! ```text
//! RMSE    = sqrt( (1 / 3P) Σ_pixels Σ_channels (a − r)² )
//! max abs = max_pixels max_channels |a − r|
//! peak    = max_pixels max_channels r          (the reference's brightest value)
//! ```
//!
//! Sums run in f64 over the images' f32 values, so the metrics resolve
//! differences down to the f32 rounding of the radiance itself (about
//! 6e-8 of each value).

use thiserror::Error;

use crate::render::Image;

/// Which of the two compared images a problem is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Which {
    /// The reference image.
    Reference,
    /// The image compared with it.
    Test,
}

impl std::fmt::Display for Which {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Which::Reference => write!(f, "reference"),
            Which::Test => write!(f, "test"),
        }
    }
}

/// Why two images cannot be compared.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CompareError {
    /// The images differ in size.
    #[error("image sizes differ: reference {reference_width}x{reference_height}, test {test_width}x{test_height}")]
    SizeMismatch {
        /// Reference width.
        reference_width: u32,
        /// Reference height.
        reference_height: u32,
        /// Test width.
        test_width: u32,
        /// Test height.
        test_height: u32,
    },
    /// A buffer's length does not match its image's size.
    #[error("{which} image has {len} radiance values for {width}x{height} pixels")]
    BadBuffer {
        /// The image.
        which: Which,
        /// Values in its radiance buffer.
        len: usize,
        /// Its width.
        width: u32,
        /// Its height.
        height: u32,
    },
    /// The images have no pixels.
    #[error("images have no pixels")]
    Empty,
    /// A radiance value is NaN or infinite.
    #[error(
        "{which} image has a non-finite radiance {value} at pixel ({x}, {y}), channel {channel}"
    )]
    NonFinite {
        /// The image.
        which: Which,
        /// Column.
        x: u32,
        /// Row from the top.
        y: u32,
        /// 0, 1, 2 for R, G, B.
        channel: usize,
        /// The value.
        value: f32,
    },
}

/// A pixel position.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Pixel {
    /// Column.
    pub x: u32,
    /// Row from the top.
    pub y: u32,
}

/// How far an image is from a reference, on linear radiance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorMetrics {
    /// Root mean square difference over all pixels and channels.
    pub rmse: f64,
    /// Largest absolute difference over all pixels and channels.
    pub max_abs: f64,
    /// Where the largest difference is.
    pub max_abs_at: Pixel,
    /// Largest value of the reference over all pixels and channels.
    pub reference_peak: f64,
}

/// The brightest value of `image` over all pixels and channels (0 for an
/// image that is black or empty; non-finite values are skipped).
pub fn peak(image: &Image) -> f64 {
    image
        .radiance
        .iter()
        .flatten()
        .map(|&v| f64::from(v))
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
}

/// Compares `test` with `reference`, pixel by pixel (see the module docs).
pub fn compare(reference: &Image, test: &Image) -> Result<ErrorMetrics, CompareError> {
    // Step 1: the same size, consistent buffers, at least one pixel.
    if (reference.width, reference.height) != (test.width, test.height) {
        return Err(CompareError::SizeMismatch {
            reference_width: reference.width,
            reference_height: reference.height,
            test_width: test.width,
            test_height: test.height,
        });
    }
    check_buffer(reference, Which::Reference)?;
    check_buffer(test, Which::Test)?;
    if reference.radiance.is_empty() {
        return Err(CompareError::Empty);
    }
    // Step 2: Σ (a − r)², max |a − r| and max r, in f64.
    let mut sum_sq = 0.0;
    let mut max_abs = 0.0;
    let mut max_at = 0;
    let mut peak = 0.0_f64;
    for (i, (r, a)) in reference.radiance.iter().zip(&test.radiance).enumerate() {
        for channel in 0..3 {
            let rv = finite(reference, Which::Reference, i, channel, r[channel])?;
            let av = finite(test, Which::Test, i, channel, a[channel])?;
            let d = (av - rv).abs();
            sum_sq += d * d;
            if d > max_abs {
                max_abs = d;
                max_at = i;
            }
            peak = peak.max(rv);
        }
    }
    let count = 3.0 * reference.radiance.len() as f64;
    Ok(ErrorMetrics {
        rmse: (sum_sq / count).sqrt(),
        max_abs,
        max_abs_at: pixel_of(reference, max_at),
        reference_peak: peak,
    })
}

fn check_buffer(image: &Image, which: Which) -> Result<(), CompareError> {
    let pixels = image.width as usize * image.height as usize;
    if image.radiance.len() != pixels {
        return Err(CompareError::BadBuffer {
            which,
            len: image.radiance.len(),
            width: image.width,
            height: image.height,
        });
    }
    Ok(())
}

fn pixel_of(image: &Image, index: usize) -> Pixel {
    let width = image.width.max(1) as usize;
    Pixel {
        x: (index % width) as u32,
        y: (index / width) as u32,
    }
}

fn finite(
    image: &Image,
    which: Which,
    index: usize,
    channel: usize,
    value: f32,
) -> Result<f64, CompareError> {
    if value.is_finite() {
        return Ok(f64::from(value));
    }
    let Pixel { x, y } = pixel_of(image, index);
    Err(CompareError::NonFinite {
        which,
        x,
        y,
        channel,
        value,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(width: u32, height: u32, radiance: Vec<[f32; 3]>) -> Image {
        let black = vec![[0.0; 3]; radiance.len()];
        Image {
            width,
            height,
            radiance,
            diffuse: black.clone(),
            specular: black.clone(),
            emission: black,
        }
    }

    #[test]
    fn identical_images_have_zero_error() {
        let a = image(2, 1, vec![[1.0, 2.0, 3.0], [0.5, 0.25, 4.0]]);
        let m = compare(&a, &a).unwrap();
        assert_eq!(m.rmse, 0.0);
        assert_eq!(m.max_abs, 0.0);
        assert_eq!(m.reference_peak, 4.0);
        assert_eq!(peak(&a), 4.0);
    }

    #[test]
    fn metrics_match_a_hand_computation() {
        // Differences: pixel 0 (0.5, 0, 0), pixel 1 (0, −1, 0), pixel 2 zero.
        let r = image(3, 1, vec![[1.0, 1.0, 1.0], [2.0, 2.0, 2.0], [0.0; 3]]);
        let a = image(3, 1, vec![[1.5, 1.0, 1.0], [2.0, 1.0, 2.0], [0.0; 3]]);
        let m = compare(&r, &a).unwrap();
        let expected_rmse = ((0.25_f64 + 1.0) / 9.0).sqrt();
        assert!((m.rmse - expected_rmse).abs() < 1e-15, "{}", m.rmse);
        assert_eq!(m.max_abs, 1.0);
        assert_eq!(m.max_abs_at, Pixel { x: 1, y: 0 });
        assert_eq!(m.reference_peak, 2.0);
        // Symmetric in the difference, but the peak is the reference's.
        let swapped = compare(&a, &r).unwrap();
        assert_eq!(swapped.rmse, m.rmse);
        assert_eq!(swapped.reference_peak, 2.0);
    }

    #[test]
    fn the_largest_error_is_located() {
        let mut values = vec![[0.0; 3]; 12];
        let r = image(4, 3, values.clone());
        values[2 * 4 + 1] = [0.0, 0.0, -3.0];
        let m = compare(&r, &image(4, 3, values)).unwrap();
        assert_eq!(m.max_abs_at, Pixel { x: 1, y: 2 });
        assert_eq!(m.max_abs, 3.0);
    }

    #[test]
    fn bad_inputs_are_errors() {
        let a = image(2, 1, vec![[0.0; 3]; 2]);
        let b = image(1, 2, vec![[0.0; 3]; 2]);
        assert!(matches!(
            compare(&a, &b),
            Err(CompareError::SizeMismatch { .. })
        ));
        let short = image(2, 1, vec![[0.0; 3]]);
        assert!(matches!(
            compare(&a, &short),
            Err(CompareError::BadBuffer {
                which: Which::Test,
                ..
            })
        ));
        let nan = image(2, 1, vec![[0.0; 3], [0.0, f32::NAN, 0.0]]);
        let err = compare(&a, &nan).unwrap_err();
        assert!(
            matches!(
                err,
                CompareError::NonFinite {
                    which: Which::Test,
                    x: 1,
                    y: 0,
                    channel: 1,
                    ..
                }
            ),
            "{err:?}"
        );
        assert!(err.to_string().contains("pixel (1, 0), channel 1"), "{err}");
        let empty = image(0, 0, vec![]);
        assert_eq!(compare(&empty, &empty), Err(CompareError::Empty));
    }
}
