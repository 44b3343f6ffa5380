//! `arealight paper`: renders the paper's figures (built into the binary).

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use arealight_render::paper::{self, PaperScene};
use arealight_render::ExrLayers;

use crate::render::{render_to_files, Output, SettingsArgs};

/// Arguments of `arealight paper`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Directory for the images (created if missing): NAME.png for each figure.
    #[arg(long)]
    pub out: PathBuf,
    /// Also write NAME.exr (linear, with diffuse/specular/emission layers).
    #[arg(long)]
    pub exr: bool,
    /// Render only these scenes (e.g. --only fig5a --only fig9).
    #[arg(long)]
    pub only: Vec<String>,
    /// List the figures and exit.
    #[arg(long)]
    pub list: bool,
    #[command(flatten)]
    pub settings: SettingsArgs,
}

fn selected(only: &[String]) -> anyhow::Result<Vec<&'static PaperScene>> {
    if only.is_empty() {
        return Ok(paper::scenes().iter().collect());
    }
    only.iter()
        .map(|name| match paper::find(name) {
            Some(scene) => Ok(scene),
            None => {
                let names: Vec<_> = paper::scenes().iter().map(|s| s.name).collect();
                bail!(
                    "no paper scene {name:?}; the scenes are {}",
                    names.join(", ")
                )
            }
        })
        .collect()
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let scenes = selected(&args.only)?;
    if args.list {
        for s in &scenes {
            println!("{:10} {:16} {}", s.name, s.figure, s.shows);
        }
        return Ok(ExitCode::SUCCESS);
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let mut total = Duration::ZERO;
    for s in &scenes {
        let started = Instant::now();
        let scene = s.load()?;
        let load = started.elapsed();
        let settings = args.settings.settings(&scene)?;
        let label = format!("{} {}", s.figure, s.name);
        let png = args.out.join(format!("{}.png", s.name));
        let mut outputs = vec![Output {
            path: png.clone(),
            layers: ExrLayers::Radiance,
        }];
        if args.exr {
            outputs.push(Output {
                path: args.out.join(format!("{}.exr", s.name)),
                layers: ExrLayers::WithComponents,
            });
        }
        let timing = render_to_files(&scene, &settings, &outputs, &label, load)?;
        total += timing.total();
        println!(
            "{}",
            timing.summary(
                &format!("{label} -> {}", png.display()),
                &settings,
                scene.lights.len() + scene.shape_lights.len()
            )
        );
    }
    println!("{} figures in {:.3} s", scenes.len(), total.as_secs_f64());
    Ok(ExitCode::SUCCESS)
}
