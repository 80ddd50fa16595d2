//! Where a fit's inputs came from, identified by content: the `inputs` of a bundle's report.
//!
//! One rule: a file is identified by the SHA-256 of its bytes; data that has no file of its
//! own (bundled library data, a scene's spectra, a caller's in-memory set) by the SHA-256 of
//! its sampled values on the fit's grid (little-endian f64, spectrum after spectrum), which
//! changes exactly when the data does.

use crate::error::PipelineError;
use sha2::{Digest, Sha256};
use sharp_model::InputFile;
use sharp_spectra::{Grid, SpectrumKind, SpectrumSet, library};

/// Lowercase hex of a digest.
fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 of the sampled values of `set`.
fn values_sha256(set: &SpectrumSet) -> String {
    let mut h = Sha256::new();
    for s in &set.spectra {
        for v in &s.values {
            h.update(v.to_le_bytes());
        }
    }
    hex(&h.finalize())
}

/// An in-memory set, labelled `label` (for example `scene:cornell_box light`).
pub fn hash_set(label: &str, set: &SpectrumSet) -> InputFile {
    InputFile {
        path: label.to_string(),
        sha256: values_sha256(set),
    }
}

/// Inputs named as on the command line: a bundled library name becomes `library:<name>`
/// hashed by its values on `grid`; anything else is a file hashed by its bytes.
pub fn hash_specs(
    specs: &[String],
    grid: &Grid,
    kind: SpectrumKind,
) -> Result<Vec<InputFile>, PipelineError> {
    let mut out = Vec::with_capacity(specs.len());
    for spec in specs {
        let canonical = match kind {
            SpectrumKind::Illuminant => library::canonical_illuminant_name(spec),
            SpectrumKind::Reflectance => library::canonical_reflectance_set_name(spec),
        };
        let Some(name) = canonical else {
            out.push(hash_file(spec)?);
            continue;
        };
        let set = match kind {
            SpectrumKind::Illuminant => {
                let mut set = SpectrumSet::new(*grid, kind);
                set.spectra.push(
                    library::illuminant(name, grid)
                        .map_err(|e| PipelineError::Invalid(e.to_string()))?,
                );
                set
            }
            SpectrumKind::Reflectance => library::reflectances(name, grid)
                .map_err(|e| PipelineError::Invalid(e.to_string()))?,
        };
        out.push(hash_set(&format!("library:{name}"), &set));
    }
    Ok(out)
}

/// A file by the SHA-256 of its bytes (streamed, so a large input is not held in memory).
pub fn hash_file(path: &str) -> Result<InputFile, PipelineError> {
    let io = |source| PipelineError::Io {
        path: path.to_string(),
        source,
    };
    let mut file = std::fs::File::open(path).map_err(io)?;
    let mut h = Sha256::new();
    std::io::copy(&mut file, &mut h).map_err(io)?;
    Ok(InputFile {
        path: path.to_string(),
        sha256: hex(&h.finalize()),
    })
}
