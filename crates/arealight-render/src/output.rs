//! Output files: 8-bit sRGB PNG and linear f32 OpenEXR images, and any
//! other bytes, all written atomically (a temporary file in the target
//! directory, renamed over the target only once complete, so a failure
//! never leaves a partial file).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::{OutputError, OutputErrorCause};
use crate::render::Image;

/// The file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    /// 8-bit sRGB PNG (exposure applied, clamped).
    Png,
    /// Linear f32 OpenEXR.
    Exr,
}

impl ImageFormat {
    /// The format named by `path`'s extension (`.png`, `.exr`, any case).
    pub fn from_path(path: &Path) -> Result<Self, OutputError> {
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        match extension.as_str() {
            "png" => Ok(Self::Png),
            "exr" => Ok(Self::Exr),
            _ => Err(OutputError {
                path: path.to_path_buf(),
                cause: OutputErrorCause::UnknownFormat(extension),
            }),
        }
    }
}

/// Which channels an OpenEXR file holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExrLayers {
    /// `R, G, B`: the total radiance.
    Radiance,
    /// Also `diffuse.{R,G,B}`, `specular.{R,G,B}` and `emission.{R,G,B}`.
    WithComponents,
}

/// How to write an image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputOptions {
    /// Exposure in stops for PNG: values are multiplied by 2^exposure.
    pub exposure: f64,
    /// Channels for OpenEXR.
    pub layers: ExrLayers,
}

/// Writes `image` in the format `path`'s extension names.
pub fn write_image(path: &Path, image: &Image, options: &OutputOptions) -> Result<(), OutputError> {
    match ImageFormat::from_path(path)? {
        ImageFormat::Png => write_png(path, image, options.exposure),
        ImageFormat::Exr => write_exr(path, image, options.layers),
    }
}

/// The sRGB transfer function (IEC 61966-2-1) of a linear value in [0, 1].
pub fn srgb_encode(linear: f32) -> f32 {
    let x = linear.clamp(0.0, 1.0);
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// The 8-bit sRGB code of a linear value scaled by `gain` (NaN → 0).
fn to_8bit(linear: f32, gain: f32) -> u8 {
    let v = linear * gain;
    let v = if v.is_nan() { 0.0 } else { v };
    (srgb_encode(v) * 255.0 + 0.5) as u8
}

/// The 8-bit sRGB RGB bytes of `image` at `exposure` stops.
pub fn srgb_bytes(image: &Image, exposure: f64) -> Vec<u8> {
    let gain = exposure.exp2() as f32;
    image
        .radiance
        .iter()
        .flat_map(|p| p.map(|c| to_8bit(c, gain)))
        .collect()
}

/// 8-bit sRGB RGB pixels, row by row from the top: what a PNG holds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SrgbImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `3 × width × height` bytes, R, G, B per pixel.
    pub rgb: Vec<u8>,
}

/// Writes an 8-bit sRGB PNG (values × 2^exposure, clamped to [0, 1]).
pub fn write_png(path: &Path, image: &Image, exposure: f64) -> Result<(), OutputError> {
    write_srgb_png(
        path,
        &SrgbImage {
            width: image.width,
            height: image.height,
            rgb: srgb_bytes(image, exposure),
        },
    )
}

/// Writes 8-bit sRGB pixels as a PNG, atomically: the one PNG encoder of
/// rendered images and of the bench's plot.
pub fn write_srgb_png(path: &Path, image: &SrgbImage) -> Result<(), OutputError> {
    let expected = 3 * image.width as usize * image.height as usize;
    if image.rgb.len() != expected {
        return Err(OutputError {
            path: path.to_path_buf(),
            cause: OutputErrorCause::Png(format!(
                "{} bytes for a {}x{} RGB image, expected {expected}",
                image.rgb.len(),
                image.width,
                image.height
            )),
        });
    }
    atomic_write(path, |file| {
        let mut encoder = png::Encoder::new(BufWriter::new(file), image.width, image.height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        let png_error = |e: png::EncodingError| OutputErrorCause::Png(e.to_string());
        let mut writer = encoder.write_header().map_err(png_error)?;
        writer.write_image_data(&image.rgb).map_err(png_error)?;
        writer.finish().map_err(png_error)
    })
}

/// Writes `bytes` to `path` atomically (see [`atomic_write`]).
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    atomic_write(path, |file| {
        file.write_all(bytes).map_err(OutputErrorCause::Io)
    })
}

/// Writes a linear f32 OpenEXR (scene radiance, no exposure).
pub fn write_exr(path: &Path, image: &Image, layers: ExrLayers) -> Result<(), OutputError> {
    use exr::prelude::*;
    let size = (image.width as usize, image.height as usize);
    let channel = |name: &str, buffer: &[[f32; 3]], c: usize| {
        AnyChannel::new(
            name,
            FlatSamples::F32(buffer.iter().map(|p| p[c]).collect()),
        )
    };
    let mut channels: Vec<AnyChannel<FlatSamples>> = Vec::new();
    let mut group = |prefix: &str, buffer: &[[f32; 3]]| {
        for (c, name) in ["R", "G", "B"].iter().enumerate() {
            channels.push(channel(&format!("{prefix}{name}"), buffer, c));
        }
    };
    group("", &image.radiance);
    match layers {
        ExrLayers::Radiance => {}
        ExrLayers::WithComponents => {
            group("diffuse.", &image.diffuse);
            group("specular.", &image.specular);
            group("emission.", &image.emission);
        }
    }
    let layer = Layer::new(
        size,
        LayerAttributes::named("radiance"),
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(channels.into()),
    );
    let exr_image = exr::image::Image::from_layer(layer);
    atomic_write(path, |file| {
        let mut writer = BufWriter::new(file);
        exr_image
            .write()
            .to_buffered(&mut writer)
            .map_err(|e| OutputErrorCause::Exr(e.to_string()))?;
        writer.flush().map_err(OutputErrorCause::Io)
    })
}

/// Runs `write` on a temporary file next to `path`, then renames it to
/// `path`. On any error the temporary file is removed and `path` is untouched.
pub fn atomic_write(
    path: &Path,
    write: impl FnOnce(&mut File) -> Result<(), OutputErrorCause>,
) -> Result<(), OutputError> {
    let fail = |cause| OutputError {
        path: path.to_path_buf(),
        cause,
    };
    let directory = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !directory.is_dir() {
        return Err(fail(OutputErrorCause::MissingDirectory(directory)));
    }
    let mut builder = tempfile::Builder::new();
    builder.prefix(".arealight-").suffix(".partial");
    // Temporary files are private by default; the image is an ordinary
    // file (read-write for all, less the umask).
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let mut temporary = builder
        .tempfile_in(&directory)
        .map_err(|e| fail(OutputErrorCause::Io(e)))?;
    write(temporary.as_file_mut()).map_err(fail)?;
    temporary
        .as_file()
        .sync_all()
        .map_err(|e| fail(OutputErrorCause::Io(e)))?;
    temporary
        .persist(path)
        .map_err(|e| fail(OutputErrorCause::Io(e.error)))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image() -> Image {
        let px = |v: f32| [v, v * 0.5, 0.0];
        Image {
            width: 2,
            height: 1,
            radiance: vec![px(0.25), px(4.0)],
            diffuse: vec![px(0.2), px(1.0)],
            specular: vec![px(0.05), px(3.0)],
            emission: vec![[0.0; 3]; 2],
        }
    }

    #[test]
    fn srgb_matches_the_standard_at_known_points() {
        assert_eq!(srgb_encode(0.0), 0.0);
        assert!((srgb_encode(1.0) - 1.0).abs() < 1e-6);
        // 18% grey encodes to ≈ 0.4613.
        assert!((srgb_encode(0.18) - 0.461_356).abs() < 1e-4);
        // The linear segment.
        assert!((srgb_encode(0.002) - 0.025_84).abs() < 1e-6);
    }

    #[test]
    fn exposure_scales_before_clamping() {
        let bytes = srgb_bytes(&image(), 1.0);
        // 0.25 × 2 = 0.5 → 188; 4 × 2 clamps to 255.
        assert_eq!(bytes[0], 188);
        assert_eq!(bytes[3], 255);
    }

    #[test]
    fn png_and_exr_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let png_path = dir.path().join("a.png");
        write_png(&png_path, &image(), 0.0).unwrap();
        let decoder = png::Decoder::new(File::open(&png_path).unwrap());
        let mut reader = decoder.read_info().unwrap();
        let mut buffer = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buffer).unwrap();
        assert_eq!((info.width, info.height), (2, 1));
        assert_eq!(&buffer[..6], &srgb_bytes(&image(), 0.0)[..]);

        let exr_path = dir.path().join("a.exr");
        write_exr(&exr_path, &image(), ExrLayers::WithComponents).unwrap();
        let read = exr::prelude::read_all_flat_layers_from_file(&exr_path).unwrap();
        let channels = &read.layer_data[0].channel_data.list;
        let find = |name: &str| {
            channels
                .iter()
                .find(|c| c.name.to_string() == name)
                .map(|c| c.sample_data.values_as_f32().collect::<Vec<_>>())
                .unwrap()
        };
        assert_eq!(find("R"), vec![0.25, 4.0]);
        assert_eq!(find("specular.G"), vec![0.025, 1.5]);
        // An ordinary file, readable by others (umask 022 or 002 here).
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(&exr_path).unwrap().permissions().mode();
            assert_eq!(mode & 0o044, 0o044, "mode {mode:o}");
        }
        // No temporary files are left behind.
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
    }

    #[test]
    fn missing_directory_and_unknown_format_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("no/such/dir/a.png");
        let e = write_png(&missing, &image(), 0.0).unwrap_err();
        assert!(
            matches!(e.cause, OutputErrorCause::MissingDirectory(_)),
            "{e}"
        );
        assert!(ImageFormat::from_path(Path::new("a.jpg")).is_err());
        assert_eq!(
            ImageFormat::from_path(Path::new("A.EXR")).unwrap(),
            ImageFormat::Exr
        );
    }

    #[test]
    fn bytes_and_wrongly_sized_pixels() {
        let dir = tempfile::tempdir().unwrap();
        let text = dir.path().join("a.csv");
        write_bytes(&text, b"a,b\n").unwrap();
        assert_eq!(std::fs::read(&text).unwrap(), b"a,b\n");
        let short = SrgbImage {
            width: 2,
            height: 2,
            rgb: vec![0; 11],
        };
        let e = write_srgb_png(&dir.path().join("b.png"), &short).unwrap_err();
        assert!(e.to_string().contains("expected 12"), "{e}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn failed_write_leaves_no_file() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("x.png");
        let result = atomic_write(&target, |file| {
            file.write_all(b"half").map_err(OutputErrorCause::Io)?;
            Err(OutputErrorCause::Png("simulated failure".into()))
        });
        assert!(result.is_err());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
