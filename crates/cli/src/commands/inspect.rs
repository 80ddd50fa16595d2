//! `sharp inspect` (not yet implemented).

use std::process::ExitCode;

/// Arguments of `sharp inspect`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs `sharp inspect`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`sharp inspect` is not implemented yet")
}
