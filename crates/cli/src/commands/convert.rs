//! `sharp convert` (not yet implemented).

use std::process::ExitCode;

/// Arguments of `sharp convert`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs `sharp convert`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`sharp convert` is not implemented yet")
}

/// Arguments of `sharp bench convert`.
#[derive(clap::Args)]
pub struct BenchArgs {}

/// Runs `sharp bench convert`.
pub fn run_bench(_args: BenchArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`sharp bench convert` is not implemented yet")
}
