//! `sharp fit` (not yet implemented).

use std::process::ExitCode;

/// Arguments of `sharp fit`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs `sharp fit`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`sharp fit` is not implemented yet")
}
