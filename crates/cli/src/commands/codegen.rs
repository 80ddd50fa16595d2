//! `sharp codegen` (not yet implemented).

use std::process::ExitCode;

/// Arguments of `sharp codegen`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs `sharp codegen`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`sharp codegen` is not implemented yet")
}
