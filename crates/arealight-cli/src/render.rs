//! `arealight render`: a scene file to a PNG or OpenEXR image.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use arealight::Method;
use arealight_render::{
    render, write_image, ExrLayers, ImageFormat, OutputOptions, Progress, RenderSettings,
    RenderStats, Scene, ShadowMode,
};
use indicatif::{ProgressBar, ProgressStyle};

/// Settings shared by `render` and `paper`; each overrides the scene's own.
#[derive(Debug, Clone, clap::Args)]
pub struct SettingsArgs {
    /// Image width in pixels (height follows the scene's aspect unless given).
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height in pixels (width follows the scene's aspect unless given).
    #[arg(long)]
    pub height: Option<u32>,
    /// Samples per pixel on a fixed stratified pattern (k² gives a k×k grid).
    #[arg(long)]
    pub spp: Option<u32>,
    /// Worker threads (default: all cores). The image does not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Shading method: "auto" (default: the exact recurrence for integer exponents up to 16,
    /// the Chebyshev table otherwise), "auto:TOL", "chebyshev", "chebyshev:TOL", "exact",
    /// "points:K" or "mc:N[:SEED]".
    #[arg(long)]
    pub method: Option<String>,
    /// Absolute error bound on S for the auto and Chebyshev methods.
    #[arg(long, allow_hyphen_values = true)]
    pub tolerance: Option<f64>,
    /// Exposure in stops for PNG output (values × 2^exposure).
    #[arg(long, allow_hyphen_values = true)]
    pub exposure: Option<f64>,
    /// Shadows: "exact", "none", "rays:N" or "ratio:N" (default: the
    /// scene's `[render] shadows`, else "exact").
    #[arg(long)]
    pub shadows: Option<String>,
}

impl SettingsArgs {
    /// The scene's settings with these overrides applied and checked.
    pub fn settings(&self, scene: &Scene) -> anyhow::Result<RenderSettings> {
        let mut s = RenderSettings::for_scene(scene);
        let (w, h) = (
            scene.resolution.width as f64,
            scene.resolution.height as f64,
        );
        match (self.width, self.height) {
            (Some(width), Some(height)) => (s.width, s.height) = (width, height),
            (Some(width), None) => {
                (s.width, s.height) = (width, ((width as f64) * h / w).round().max(1.0) as u32)
            }
            (None, Some(height)) => {
                (s.width, s.height) = (((height as f64) * w / h).round().max(1.0) as u32, height)
            }
            (None, None) => {}
        }
        if s.width == 0 || s.height == 0 {
            bail!(
                "image size {}x{} has no pixels (--width and --height must be at least 1)",
                s.width,
                s.height
            );
        }
        if let Some(spp) = self.spp {
            s.spp = spp;
        }
        if let Some(threads) = self.threads {
            if threads == 0 {
                bail!("--threads must be at least 1 (omit it to use every core)");
            }
            s.threads = threads;
        }
        if let Some(exposure) = self.exposure {
            s.exposure = exposure;
        }
        s.method = self.method()?;
        if let Some(text) = &self.shadows {
            s.shadows = text
                .parse::<ShadowMode>()
                .map_err(anyhow::Error::msg)
                .with_context(|| format!("--shadows {text:?}"))?;
        }
        Ok(s)
    }

    fn method(&self) -> anyhow::Result<Method> {
        let method = match &self.method {
            Some(text) => text
                .parse::<Method>()
                .with_context(|| format!("--method {text:?}"))?,
            None => Method::default(),
        };
        let method = match (method, self.tolerance) {
            (Method::Chebyshev { .. }, Some(tolerance)) => Method::Chebyshev { tolerance },
            (Method::Auto { .. }, Some(tolerance)) => Method::Auto { tolerance },
            (other, Some(_)) => {
                bail!("--tolerance applies to the auto and chebyshev methods only, not to {other}")
            }
            (method, None) => method,
        };
        // Check the tolerance now, rather than per material.
        method
            .validate()
            .with_context(|| format!("--method/--tolerance ({method})"))?;
        Ok(method)
    }
}

/// Arguments of `arealight render`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scene file (TOML; format in scenes/README.md).
    pub scene: PathBuf,
    /// Output image: .png (8-bit sRGB) or .exr (linear f32).
    #[arg(short, long)]
    pub output: PathBuf,
    /// For .exr: also write diffuse.*, specular.* and emission.* channels.
    #[arg(long)]
    pub layers: bool,
    #[command(flatten)]
    pub settings: SettingsArgs,
}

/// Times and counts of one rendered image.
#[derive(Debug, Clone, Copy)]
pub struct Timing {
    /// Reading and validating the scene.
    pub load: Duration,
    /// BVH, kernels and pixels.
    pub render: Duration,
    /// Encoding and writing the file.
    pub write: Duration,
    /// Work done.
    pub stats: RenderStats,
}

impl Timing {
    /// Wall time from loading to the written file.
    pub fn total(&self) -> Duration {
        self.load + self.render + self.write
    }

    /// Kernel evaluations per second of render time.
    pub fn evaluations_per_second(&self) -> f64 {
        self.stats.evaluations as f64 / self.render.as_secs_f64().max(1e-9)
    }

    /// The one-line summary.
    pub fn summary(&self, label: &str, settings: &RenderSettings, lights: usize) -> String {
        format!(
            "{label}: {}x{}, {} spp, {} light{}: {:.3} s (load {:.3} s, render {:.3} s, write {:.3} s), \
             {} shading evaluations, {:.2} M evaluations/s",
            settings.width,
            settings.height,
            settings.spp,
            lights,
            if lights == 1 { "" } else { "s" },
            self.total().as_secs_f64(),
            self.load.as_secs_f64(),
            self.render.as_secs_f64(),
            self.write.as_secs_f64(),
            self.stats.evaluations,
            self.evaluations_per_second() / 1e6,
        ) + &self.shadow_summary(settings)
    }

    /// The shadow mode, and for exact shadows how many point–light pairs
    /// needed the boolean (partly hidden) or were wholly hidden.
    fn shadow_summary(&self, settings: &RenderSettings) -> String {
        let pairs = self.stats.evaluations.max(1) as f64;
        match settings.shadows {
            ShadowMode::Exact => format!(
                ", shadows exact: boolean for {} pairs ({:.1} %), {} wholly hidden ({:.1} %)",
                self.stats.booleans,
                100.0 * self.stats.booleans as f64 / pairs,
                self.stats.covered,
                100.0 * self.stats.covered as f64 / pairs,
            ),
            mode => format!(", shadows {mode}"),
        }
    }
}

/// A progress bar over rows on a terminal; hidden when stderr is not one.
pub fn progress_bar(rows: u32, label: &str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(rows as u64);
    let style = ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} rows ({eta})")
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ");
    bar.set_style(style);
    bar.set_prefix(label.to_string());
    bar
}

/// One file to write from a rendered image.
#[derive(Debug, Clone)]
pub struct Output {
    /// Path; the extension picks the format.
    pub path: PathBuf,
    /// Channels, for OpenEXR.
    pub layers: ExrLayers,
}

/// Renders `scene` with `settings` and writes every output, timing each step.
pub fn render_to_files(
    scene: &Scene,
    settings: &RenderSettings,
    outputs: &[Output],
    label: &str,
    load: Duration,
) -> anyhow::Result<Timing> {
    let bar = progress_bar(settings.height, label);
    let started = Instant::now();
    let rendering = render(scene, settings, &|p: Progress| {
        bar.set_position(p.rows_done as u64)
    })?;
    let render_time = started.elapsed();
    bar.finish_and_clear();
    let started = Instant::now();
    for output in outputs {
        let options = OutputOptions {
            exposure: settings.exposure,
            layers: output.layers,
        };
        write_image(&output.path, &rendering.image, &options)?;
    }
    Ok(Timing {
        load,
        render: render_time,
        write: started.elapsed(),
        stats: rendering.stats,
    })
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    // Check the output path before the work, so a typo costs nothing.
    let format = ImageFormat::from_path(&args.output)?;
    if args.layers && format != ImageFormat::Exr {
        bail!(
            "--layers needs an .exr output ({} is PNG)",
            args.output.display()
        );
    }
    if let Some(dir) = args.output.parent().filter(|d| !d.as_os_str().is_empty()) {
        if !dir.is_dir() {
            bail!(
                "cannot write {}: directory {} does not exist",
                args.output.display(),
                dir.display()
            );
        }
    }
    let started = Instant::now();
    let scene = Scene::load(&args.scene)?;
    let load = started.elapsed();
    let settings = args.settings.settings(&scene)?;
    let layers = if args.layers {
        ExrLayers::WithComponents
    } else {
        ExrLayers::Radiance
    };
    let label = args.scene.display().to_string();
    let output = Output {
        path: args.output.clone(),
        layers,
    };
    let timing = render_to_files(&scene, &settings, &[output], &label, load)?;
    println!(
        "{}",
        timing.summary(
            &format!("{} -> {}", label, args.output.display()),
            &settings,
            scene.lights.len()
        )
    );
    Ok(ExitCode::SUCCESS)
}
