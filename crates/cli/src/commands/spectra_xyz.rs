//! `sharp spectra xyz` (not yet implemented).

use std::process::ExitCode;

/// Arguments of `sharp spectra xyz`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs `sharp spectra xyz`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`sharp spectra xyz` is not implemented yet")
}
