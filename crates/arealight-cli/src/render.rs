//! `arealight render` (not yet available).

use std::process::ExitCode;

/// Arguments of `arealight render`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the subcommand.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`arealight render` is not available in this build")
}
