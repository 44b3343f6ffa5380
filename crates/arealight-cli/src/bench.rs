//! `arealight bench` (not yet available).

use std::process::ExitCode;

/// Arguments of `arealight bench`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the subcommand.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`arealight bench` is not available in this build")
}
