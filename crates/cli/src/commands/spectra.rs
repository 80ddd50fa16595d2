//! `sharp spectra import|check|xyz` (not yet implemented).

use std::process::ExitCode;

/// `sharp spectra` subcommands.
#[derive(clap::Subcommand)]
pub enum SpectraCommand {
    /// Validate, resample and write spectra as one wide CSV.
    Import {},
}

/// Runs a `sharp spectra` subcommand.
pub fn run(_cmd: SpectraCommand) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`sharp spectra` is not implemented yet")
}
