//! `arealight`: exact area-light shading from the command line.

mod bench;
mod paper;
mod query;
mod render;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Exact shading of objects lit by polygonal area lights
/// (Tanaka & Takahashi 1991), and a renderer built on it.
#[derive(Debug, Parser)]
#[command(name = "arealight", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Evaluate D and S for JSON-lines queries read from standard input.
    Query(query::Args),
    /// Render a scene file to PNG or OpenEXR.
    Render(render::Args),
    /// Render the paper's figures into a directory.
    Paper(paper::Args),
    /// Compare the analytic method against point-light and Monte Carlo baselines.
    Bench(bench::Args),
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Query(args) => query::run(args),
        Command::Render(args) => render::run(args),
        Command::Paper(args) => paper::run(args),
        Command::Bench(args) => bench::run(args),
    };
    match result {
        Ok(code) => code,
        Err(error) => {
            eprintln!("error: {error:#}");
            ExitCode::FAILURE
        }
    }
}
