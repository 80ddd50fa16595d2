//! `sharp render` (not yet implemented).

use std::process::ExitCode;

/// Arguments of `sharp render`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs `sharp render`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`sharp render` is not implemented yet")
}
