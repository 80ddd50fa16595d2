//! `sharp eval` (not yet implemented).

use std::process::ExitCode;

/// Arguments of `sharp eval`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs `sharp eval`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`sharp eval` is not implemented yet")
}
