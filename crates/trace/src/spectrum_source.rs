//! Where scene spectra come from: a name in the bundled library (illuminants such as `D65`,
//! reflectance sets such as `cornell-box`) or a spectral data file next to the scene file.

use crate::TraceError;
use sharp_spectra::ingest::{IngestOptions, read_path};
use sharp_spectra::resample::{ResampleOptions, to_grid};
use sharp_spectra::{Diagnostic, Grid, SpectrumKind};
use std::path::{Path, PathBuf};

/// A named spectrum on the grid.
#[derive(Clone, Debug)]
pub struct NamedSpectrum {
    /// Name (library name or the name in the file).
    pub name: String,
    /// Values on the grid.
    pub values: Vec<f64>,
}

/// The file `spec` names (relative to `base_dir`) when there is one; `None` for a library name.
pub fn file_of(spec: &str, base_dir: &Path) -> Option<PathBuf> {
    let path = base_dir.join(spec);
    path.is_file().then_some(path)
}

/// Resolves `spec` as a file (relative to `base_dir`) if such a file exists, else as a library
/// name. Returns every spectrum of the file or set, and the warnings met.
pub fn resolve(
    spec: &str,
    kind: SpectrumKind,
    base_dir: &Path,
    grid: &Grid,
) -> Result<(Vec<NamedSpectrum>, Vec<Diagnostic>), TraceError> {
    if let Some(path) = file_of(spec, base_dir) {
        return read_file(&path, kind, grid);
    }
    match kind {
        SpectrumKind::Illuminant => sharp_spectra::library::illuminant(spec, grid)
            .map(|s| {
                (
                    vec![NamedSpectrum {
                        name: s.name,
                        values: s.values,
                    }],
                    Vec::new(),
                )
            })
            .map_err(|e| {
                TraceError::Scene(format!(
                    "light '{spec}': not a file next to the scene and {e}"
                ))
            }),
        SpectrumKind::Reflectance => sharp_spectra::library::reflectances(spec, grid)
            .map(|set| {
                let v = set
                    .spectra
                    .into_iter()
                    .map(|s| NamedSpectrum {
                        name: s.name,
                        values: s.values,
                    })
                    .collect();
                (v, Vec::new())
            })
            .map_err(|e| {
                TraceError::Scene(format!(
                    "reflectances '{spec}': not a file next to the scene and {e}"
                ))
            }),
    }
}

fn read_file(
    path: &Path,
    kind: SpectrumKind,
    grid: &Grid,
) -> Result<(Vec<NamedSpectrum>, Vec<Diagnostic>), TraceError> {
    let got = read_path(path, &IngestOptions::for_kind(kind))
        .map_err(|e| TraceError::Scene(e.to_string()))?;
    let mut warnings = got.warnings;
    let mut out = Vec::new();
    for t in &got.spectra {
        let (s, w) = to_grid(t, grid, &ResampleOptions::default())
            .map_err(|e| TraceError::Scene(format!("{}: {e}", path.display())))?;
        warnings.extend(
            w.into_iter()
                .map(|d| if d.file.is_none() { d.in_file(path) } else { d }),
        );
        out.push(NamedSpectrum {
            name: s.name,
            values: s.values,
        });
    }
    Ok((out, warnings))
}
