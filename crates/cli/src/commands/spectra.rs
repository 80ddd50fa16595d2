//! `sharp spectra import|check|xyz`.

use std::process::ExitCode;

/// `sharp spectra` subcommands.
#[derive(clap::Subcommand)]
pub enum SpectraCommand {
    /// XYZ, xy and Lab of every spectrum in a file.
    Xyz(super::spectra_xyz::Args),
}

/// Runs a `sharp spectra` subcommand.
pub fn run(cmd: SpectraCommand) -> anyhow::Result<ExitCode> {
    match cmd {
        SpectraCommand::Xyz(a) => super::spectra_xyz::run(a),
    }
}
