//! `arealight bench`: the paper's comparison (Tanaka–Takahashi 1991,
//! §4.4, Fig. 10) and beyond.
//!
//! For each case (Fig. 9; Fig. 8 at n = 64; Fig. 8 at n = 1000) it renders
//! an exact-mode reference, then the Chebyshev method, point lights for
//! K = 84, 108, 243 and more until their maximum error matches the
//! analytic image's, and Monte Carlo for growing N until its RMSE does (or
//! a row-time limit is hit). Each row's time is the median of several
//! renders in this process; errors are RMSE and maximum absolute error of
//! the linear radiance against the reference. Writes bench.json,
//! bench.csv, bench.md and bench.png (error against time) to `--out`.

mod cases;
mod measure;
mod plan;
mod plot;
mod report;
mod run;
mod shadows;
mod speedup;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Context};
use arealight::Method;

use cases::Case;
use plan::Plan;
use report::{write_atomic, Report};

/// Arguments of `arealight bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Directory for bench.json, bench.csv, bench.md and bench.png
    /// (created if missing).
    #[arg(long, default_value = "bench-out")]
    pub out: PathBuf,
    /// A small, fast run (48x36 pixels, three rows per baseline, two renders
    /// per row) that checks the bench works; its times mean little.
    #[arg(long)]
    pub quick: bool,
    /// Run only these cases: fig9, fig8-n64, fig8-n1000 (repeatable).
    #[arg(long)]
    pub only: Vec<String>,
    /// Image width in pixels (default 192; 48 with --quick).
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height in pixels (default: width × 3/4).
    #[arg(long)]
    pub height: Option<u32>,
    /// Timed renders per row, at least; the median is reported (default 3,
    /// and more until 0.5 s of rendering, at most 31; 2 with --quick).
    #[arg(long)]
    pub repeats: Option<u32>,
    /// Worker threads (default: every core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Absolute error bound on S for the Chebyshev method.
    #[arg(long, default_value_t = arealight::DEFAULT_TOLERANCE, allow_hyphen_values = true)]
    pub tolerance: f64,
    /// Do not extend a baseline past a row when the next one would take
    /// longer than this many times the Chebyshev render...
    #[arg(long, default_value_t = plan::DEFAULT_MAX_ROW_RATIO, allow_hyphen_values = true)]
    pub max_row_ratio: f64,
    /// ... or longer than this many seconds, whichever is smaller.
    #[arg(long, default_value_t = plan::DEFAULT_MAX_ROW_SECONDS, allow_hyphen_values = true)]
    pub max_row_seconds: f64,
    /// Run the shadow case instead: shadowed Fig. 9 with exact shadows
    /// against rays:N and ratio:N at equal error (writes shadows.json and
    /// shadows.md).
    #[arg(long)]
    pub shadows: bool,
}

impl Args {
    /// The measuring plan these arguments ask for, checked.
    fn plan(&self) -> anyhow::Result<Plan> {
        let (default_width, default_height) = if self.quick {
            plan::QUICK_SIZE
        } else {
            plan::DEFAULT_SIZE
        };
        let (width, height) = match (self.width, self.height) {
            (Some(w), Some(h)) => (w, h),
            (Some(w), None) => (w, (w as f64 * 0.75).round().max(1.0) as u32),
            (None, Some(h)) => ((h as f64 / 0.75).round().max(1.0) as u32, h),
            (None, None) => (default_width, default_height),
        };
        if width == 0 || height == 0 {
            bail!("image size {width}x{height} has no pixels (--width and --height must be at least 1)");
        }
        let repeats = self.repeats.unwrap_or(if self.quick {
            plan::QUICK_REPEATS
        } else {
            plan::DEFAULT_REPEATS
        });
        if repeats == 0 {
            bail!("--repeats must be at least 1");
        }
        if self.threads == Some(0) {
            bail!("--threads must be at least 1 (omit it to use every core)");
        }
        for (name, value) in [
            ("--max-row-ratio", self.max_row_ratio),
            ("--max-row-seconds", self.max_row_seconds),
        ] {
            if value.is_nan() || value <= 0.0 {
                bail!("{name} must be positive, got {value}");
            }
        }
        let method = Method::Chebyshev {
            tolerance: self.tolerance,
        };
        method
            .validate()
            .with_context(|| format!("--tolerance {}", self.tolerance))?;
        Ok(Plan {
            width,
            height,
            spp: 1,
            threads: self.threads.unwrap_or(0),
            repeats,
            min_timed_seconds: if self.quick {
                0.0
            } else {
                plan::DEFAULT_MIN_TIMED_SECONDS
            },
            tolerance: self.tolerance,
            max_row_ratio: self.max_row_ratio,
            max_row_seconds: self.max_row_seconds,
            quick: self.quick,
        })
    }

    fn cases(&self) -> anyhow::Result<Vec<Case>> {
        if self.only.is_empty() {
            return Ok(Case::ALL.to_vec());
        }
        self.only.iter().map(|name| Case::parse(name)).collect()
    }
}

/// The command line, with the program called `arealight`.
fn command_line() -> String {
    let mut words: Vec<String> = std::env::args().skip(1).collect();
    words.insert(0, "arealight".into());
    words.join(" ")
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    // Check everything that can fail cheaply before the long measurement.
    let plan = args.plan()?;
    let cases = args.cases()?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    tempfile::tempfile_in(&args.out)
        .with_context(|| format!("cannot write in {}", args.out.display()))?;
    if args.shadows {
        let report = shadows::run(&plan).context("bench shadow case")?;
        let markdown = shadows::markdown(&report);
        report::say(&markdown);
        let json = serde_json::to_string_pretty(&report).context("serialising the report")?;
        write_atomic(
            &args.out.join("shadows.json"),
            format!("{json}\n").as_bytes(),
        )?;
        write_atomic(&args.out.join("shadows.md"), markdown.as_bytes())?;
        report::say(&format!(
            "Wrote shadows.json and shadows.md to {}",
            args.out.display()
        ));
        return Ok(ExitCode::SUCCESS);
    }
    plot::register_font()?;
    let load_average = std::fs::read_to_string("/proc/loadavg")
        .ok()
        .map(|l| l.split_whitespace().take(3).collect::<Vec<_>>().join(" "));
    let started = Instant::now();
    let mut results = Vec::new();
    for case in cases {
        results.push(
            run::run_case(case, &plan).with_context(|| format!("bench case {}", case.name()))?,
        );
    }
    let goals = Report::goals(&results);
    let report = Report {
        command: command_line(),
        plan,
        cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
        load_average,
        total_s: started.elapsed().as_secs_f64(),
        cases: results,
        goals,
    };
    report::say(&report::summary(&report));
    write_outputs(&report, &args.out)?;
    report::say(&format!(
        "Wrote bench.json, bench.csv, bench.md and bench.png to {}",
        args.out.display()
    ));
    Ok(ExitCode::SUCCESS)
}

fn write_outputs(report: &Report, out: &std::path::Path) -> anyhow::Result<()> {
    let json = serde_json::to_string_pretty(report).context("serialising the report")?;
    let png = plot::png(report)?;
    write_atomic(&out.join("bench.json"), format!("{json}\n").as_bytes())?;
    write_atomic(&out.join("bench.csv"), report::csv(report).as_bytes())?;
    write_atomic(&out.join("bench.md"), report::markdown(report).as_bytes())?;
    write_atomic(&out.join("bench.png"), &png)?;
    Ok(())
}
