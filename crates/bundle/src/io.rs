//! Bytes and files: encoding, decoding, and atomic writes.

use crate::bundle::Bundle;
use crate::error::BundleError;
use std::io::Write;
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
            file: file.to_string(),
            error,
        })
    }

    /// Reads and validates the bundle at `path`.
    pub fn read(path: &Path) -> Result<Bundle, BundleError> {
        let bytes = std::fs::read(path).map_err(|error| BundleError::Io {
            path: path.to_path_buf(),
            error,
        })?;
        Bundle::from_bytes_named(&bytes, &path.display().to_string())
    }

    /// Writes the bundle to `path` atomically: a temporary file in the same directory is
    /// written, flushed to disk and renamed over `path`, so a reader sees the old file (or
    /// none) or the complete new one, even if the process is killed.
    pub fn write_atomic(&self, path: &Path) -> Result<(), BundleError> {
        write_atomic(path, &self.to_bytes())
    }
}

/// Atomic write of `bytes` to `path` (temporary file, fsync, rename, fsync of the directory).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), BundleError> {
    let io = |p: &Path| {
        let p = p.to_path_buf();
        move |error| BundleError::Io { path: p, error }
    };
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let name = path.file_name().ok_or_else(|| BundleError::Io {
        path: path.to_path_buf(),
        error: std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file path"),
    })?;
    let tmp = dir.join(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp).map_err(io(&tmp))?;
        f.write_all(bytes).map_err(io(&tmp))?;
        f.sync_all().map_err(io(&tmp))?;
        drop(f);
        std::fs::rename(&tmp, path).map_err(io(path))?;
        // Make the rename itself durable; not every filesystem supports syncing a directory,
        // and the file is already complete, so a failure here is not an error.
        if let Ok(d) = std::fs::File::open(dir) {
            let _ = d.sync_all();
        }
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
