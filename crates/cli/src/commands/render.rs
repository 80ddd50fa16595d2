//! `sharp render` (not yet implemented).

use std::process::ExitCode;

/// Arguments of `sharp render`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs `sharp render`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`sharp render` is not implemented yet")
}

/// Arguments of `sharp bench render`.
#[derive(clap::Args)]
pub struct BenchArgs {}

/// Runs `sharp bench render`.
pub fn run_bench(_args: BenchArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`sharp bench render` is not implemented yet")
}
