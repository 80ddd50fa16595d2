//! Bytes and files: encoding, decoding, bounded reads and atomic writes (through `sharp-io`,
//! the workspace's one writer).

use crate::bundle::Bundle;
use crate::error::BundleError;
use crate::layout::MAGIC;
use sharp_io::{BoundedReader, InputKind};
use std::path::Path;

impl Bundle {
    /// The bundle in format v1.0. The same bundle always gives the same bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        crate::encode::encode(self)
    }

    /// Parses and validates a bundle; errors name `<memory>` as the file.
    pub fn from_bytes(bytes: &[u8]) -> Result<Bundle, BundleError> {
        Bundle::from_bytes_named(bytes, "<memory>")
    }

    /// Parses and validates a bundle; errors name `file`.
    pub fn from_bytes_named(bytes: &[u8], file: &str) -> Result<Bundle, BundleError> {
        crate::decode::decode(bytes).map_err(|error| BundleError::Decode {
            file: sharp_io::escape_for_terminal(file).into_owned(),
            error,
        })
    }

    /// Reads and validates the bundle at `path`.
    ///
    /// The file must be a regular file of at most the bundle limit of `sharp-io`
    /// ([`InputKind::Bundle`], 1 GiB unless `SHARP_MAX_INPUT_BYTES` says otherwise); its
    /// first 8 bytes are checked against the magic before the rest is read, so a large file
    /// of another kind is refused after reading 8 bytes.
    pub fn read(path: &Path) -> Result<Bundle, BundleError> {
        let name = path.display().to_string();
        let mut r = BoundedReader::open(path, InputKind::Bundle)?;
        let head = r.prefix(MAGIC.len())?;
        if head != MAGIC {
            // The decoder names the problem (not a bundle, or truncated inside the magic).
            return Bundle::from_bytes_named(head, &name);
        }
        let bytes = r.finish()?;
        Bundle::from_bytes_named(&bytes, &name)
    }

    /// Writes the bundle to `path` with [`sharp_io::write_atomic`]: an exclusive temporary
    /// in the same directory, written, flushed to disk and renamed over `path`, so a reader
    /// sees the old file (or none) or the complete new one, even if the process is killed.
    /// Refuses a `path` that is not a regular file (directory, FIFO, device).
    pub fn write_atomic(&self, path: &Path) -> Result<(), BundleError> {
        Ok(sharp_io::write_atomic(path, &self.to_bytes())?)
    }
}
