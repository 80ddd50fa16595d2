//! The manifest a converted table carries: which bundle, which inputs (SHA-256 of every input
//! file), which options and which tool. A build system rebuilds when any of it changes, and
//! `--if-changed` skips the work when the manifest stored in the output equals the current one.

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::Path;

/// The bundle a table was converted with.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct BundleRef {
    /// The bundle path as given.
    pub path: String,
    /// The bundle's CRC-32 (as `sharp inspect` prints it).
    pub checksum: String,
    /// SHA-256 of the bundle file.
    pub sha256: String,
    /// Number of coefficients.
    pub m: usize,
    /// Wavelength grid.
    pub grid: String,
}

/// One input as given on the command line.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct InputRef {
    /// `material`, `light`, `rgb`, `spectral-texture`, `spectral-stack`, `rgb-texture`.
    pub role: String,
    /// The spec: a path, a name inside the bundle or the library, or an RGB triple.
    pub spec: String,
    /// SHA-256 of the file when the spec is a file (names are covered by the bundle checksum
    /// and the tool version).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub sha256: Option<String>,
}

/// Everything the output depends on.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// Always `sharp convert`.
    pub tool: String,
    /// Version of the tool.
    pub tool_version: String,
    /// The bundle.
    pub bundle: BundleRef,
    /// Inputs in command-line order.
    pub inputs: Vec<InputRef>,
    /// Options that change the output, as `name=value` strings in a fixed order.
    pub options: Vec<String>,
}

/// Lowercase hex SHA-256 of `bytes`.
pub fn sha256_hex(bytes: &[u8]) -> String {
    let d = Sha256::digest(bytes);
    d.iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 of a file.
pub fn sha256_file(path: &Path) -> Result<String, crate::ConvertError> {
    let bytes = sharp_io::read_bounded(path, sharp_io::InputKind::Texture).map_err(|e| {
        crate::ConvertError::Io {
            path: path.to_path_buf(),
            source: std::io::Error::other(e.message().to_string()),
        }
    })?;
    Ok(sha256_hex(&bytes))
}

impl InputRef {
    /// The reference for `spec`: hashed when it names an existing file.
    pub fn new(role: &str, spec: &str) -> Result<InputRef, crate::ConvertError> {
        let p = Path::new(spec);
        let sha256 = if p.is_file() {
            Some(sha256_file(p)?)
        } else {
            None
        };
        Ok(InputRef {
            role: role.to_string(),
            spec: spec.to_string(),
            sha256,
        })
    }
}
