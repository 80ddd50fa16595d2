//! `sharp fit` (not yet implemented).

use std::process::ExitCode;

/// Arguments of `sharp fit`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs `sharp fit`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`sharp fit` is not implemented yet")
}

/// Arguments of `sharp bench fit`.
#[derive(clap::Args)]
pub struct BenchArgs {}

/// Runs `sharp bench fit`.
pub fn run_bench(_args: BenchArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`sharp bench fit` is not implemented yet")
}
