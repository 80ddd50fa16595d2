//! Why a conversion failed. Every message names the input (file, spec or texture) at fault.

use std::path::PathBuf;

/// A conversion error; nothing is written when one occurs.
#[derive(Debug, thiserror::Error)]
pub enum ConvertError {
    /// An input spec (file, bundle name or library name) could not be resolved or read; the
    /// message carries file, line and column when the spectra reader provided them.
    #[error("{spec}: {message}")]
    Input {
        /// The spec as given on the command line.
        spec: String,
        /// What is wrong.
        message: String,
    },
    /// A file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A texture is malformed (no wavelength channels, mixed sizes, NaN pixels, ...).
    #[error("{}: {message}", path.display())]
    Texture {
        /// The texture file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Two outputs would share a name.
    #[error(
        "duplicate {role} name '{name}' (from {first} and {second}): output names must be unique"
    )]
    DuplicateName {
        /// `light` or `material`.
        role: &'static str,
        /// The name.
        name: String,
        /// Where the first came from.
        first: String,
        /// Where the second came from.
        second: String,
    },
    /// `--strict` and at least one warning.
    #[error("--strict: {}", .0.join("; "))]
    Strict(Vec<String>),
    /// An RGB input needs something this conversion was not given (e.g. its encoding).
    #[error("{0}")]
    Rgb(String),
}
