//! `sharp demo` (not yet implemented).

use std::process::ExitCode;

/// Arguments of `sharp demo`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs `sharp demo`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`sharp demo` is not implemented yet")
}
