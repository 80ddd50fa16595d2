//! `sharp bench fit|render|convert`: benchmarks that report ratios measured in one run.

use std::process::ExitCode;

/// `sharp bench` subcommands.
#[derive(clap::Subcommand)]
pub enum BenchCommand {
    /// Fit benchmarks (not yet implemented).
    Fit {},
}

/// Runs a `sharp bench` subcommand.
pub fn run(_cmd: BenchCommand) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`sharp bench` is not implemented yet")
}
