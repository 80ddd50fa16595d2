//! Why a bundle could not be built, read or written.

use std::path::PathBuf;

/// What is wrong with the bytes of a bundle. Every variant names the place (section, offset)
/// so that a user can tell a truncated download from a file of another program.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DecodeError {
    /// The file does not start with the `.sharp` magic bytes.
    #[error(
        "not a .sharp bundle (the first 8 bytes are {found}, expected 89 53 48 41 52 50 0d 0a)"
    )]
    BadMagic {
        /// The first bytes found, in hex.
        found: String,
    },
    /// The format major version is not one this reader understands.
    #[error(
        "format version {major}.{minor} is not supported (this reader reads {supported}.x); re-fit the bundle or update sharp"
    )]
    UnsupportedVersion {
        /// Major version in the file.
        major: u16,
        /// Minor version in the file.
        minor: u16,
        /// Major version this reader supports.
        supported: u16,
    },
    /// The file ends before a structure it declares.
    #[error("truncated: {what} needs bytes up to offset {needed} but the file has {len} bytes")]
    Truncated {
        /// What was being read.
        what: String,
        /// End offset it needed.
        needed: u64,
        /// Actual length.
        len: u64,
    },
    /// The CRC-32 stored in the last four bytes does not match the content.
    #[error(
        "checksum mismatch: stored CRC-32 {stored:08x}, computed {computed:08x} (the file is corrupted)"
    )]
    ChecksumMismatch {
        /// CRC-32 in the file.
        stored: u32,
        /// CRC-32 of the bytes before it.
        computed: u32,
    },
    /// The structure is well-formed bytes but its contents contradict each other or the format.
    #[error("{section}: {problem}")]
    Inconsistent {
        /// Section tag (or `header`, `table`).
        section: String,
        /// What is wrong.
        problem: String,
    },
    /// A NaN or infinity where only finite numbers are allowed.
    #[error("{section}: {what} is not finite ({value})")]
    NonFinite {
        /// Section tag.
        section: String,
        /// Which number.
        what: String,
        /// The value found.
        value: f64,
    },
}

/// Any failure of the bundle crate.
#[derive(Debug, thiserror::Error)]
pub enum BundleError {
    /// The bytes of a bundle are invalid; `file` is the path or `<memory>`.
    #[error("{file}: {error}")]
    Decode {
        /// Path of the file (or `<memory>` for bytes not read from a file).
        file: String,
        /// What is wrong.
        error: DecodeError,
    },
    /// Reading or writing a file failed.
    #[error("{}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system error (not chained as a `source`, so that `{:#}` does not
        /// print it twice).
        error: std::io::Error,
    },
    /// Reading or writing a file was refused or failed in `sharp-io`: not a regular file,
    /// larger than its limit, an output that is an input, ... The message names the file.
    #[error("{0}")]
    File(#[from] sharp_io::Error),
    /// The inputs of [`crate::Bundle::from_fit`] (or [`crate::Bundle::new`]) do not make a
    /// valid bundle.
    #[error("cannot build bundle: {0}")]
    Build(String),
    /// A spectrum or coefficient vector has the wrong length.
    #[error("expected {expected} values ({what}), got {got}")]
    Length {
        /// What was passed.
        what: String,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
}

impl BundleError {
    /// The decode error, if this is one (lets callers match on the kind of corruption).
    pub fn decode_error(&self) -> Option<&DecodeError> {
        match self {
            BundleError::Decode { error, .. } => Some(error),
            _ => None,
        }
    }
}
