//! `sharp convert` (not yet implemented).

use std::process::ExitCode;

/// Arguments of `sharp convert`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs `sharp convert`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`sharp convert` is not implemented yet")
}
