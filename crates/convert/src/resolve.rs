//! Turning input specs into spectra on the bundle's grid. A spec is, in this order: the name
//! of a light or material inside the bundle, a file any `sharp_spectra` reader reads, or a
//! library name (an illuminant such as `D65`, a reflectance set such as `colorchecker24`).

use crate::ConvertError;
use crate::entry::Role;
use sharp_bundle::Bundle;
use sharp_spectra::ingest::IngestOptions;
use sharp_spectra::{Diagnostic, SampledSpectrum, SpectrumKind, check_light, library, load};
use std::path::Path;

/// A spectrum an input spec resolved to.
pub struct Resolved {
    /// Output name.
    pub name: String,
    /// `bundle`, `file:PATH` or `library:NAME`.
    pub source: String,
    /// Values on the bundle grid (for bundle names: the embedded spectrum, if any).
    pub spectrum: Option<Vec<f64>>,
    /// Coefficients from the bundle's table, for bundle names.
    pub bundle_coefficients: Option<Vec<f64>>,
}

fn diagnostics_text(ds: &[Diagnostic]) -> String {
    ds.iter()
        .map(|d| d.to_string())
        .collect::<Vec<_>>()
        .join("\n")
}

/// Resolves one spec of `role`. Warnings (resampling, clamping, ...) are appended to
/// `warnings`; under `strict` the spectra reader already turned them into errors. A light
/// that is zero or not finite on the bundle's grid is refused with the message every command
/// gives ([`sharp_spectra::check_light`]).
pub fn resolve(
    bundle: &Bundle,
    role: Role,
    spec: &str,
    strict: bool,
    warnings: &mut Vec<String>,
) -> Result<Vec<Resolved>, ConvertError> {
    let resolved = resolve_spec(bundle, role, spec, strict, warnings)?;
    if role == Role::Light {
        for r in &resolved {
            if let Some(values) = &r.spectrum {
                let light = SampledSpectrum::new(r.name.clone(), bundle.grid(), values.clone());
                check_light(&light).map_err(|message| ConvertError::Input {
                    spec: spec.to_string(),
                    message,
                })?;
            }
        }
    }
    Ok(resolved)
}

fn resolve_spec(
    bundle: &Bundle,
    role: Role,
    spec: &str,
    strict: bool,
    warnings: &mut Vec<String>,
) -> Result<Vec<Resolved>, ConvertError> {
    let grid = bundle.grid();
    let table = match role {
        Role::Light => bundle.lights(),
        Role::Material => bundle.materials(),
    };
    if let Some(i) = table.iter().position(|e| e.name == spec) {
        let spectrum = bundle.spectra().map(|s| match role {
            Role::Light => s.lights[i].clone(),
            Role::Material => s.materials[i].clone(),
        });
        return Ok(vec![Resolved {
            name: spec.to_string(),
            source: "bundle".into(),
            spectrum,
            bundle_coefficients: Some(table[i].coeffs.clone()),
        }]);
    }
    let kind = match role {
        Role::Light => SpectrumKind::Illuminant,
        Role::Material => SpectrumKind::Reflectance,
    };
    let opts = IngestOptions {
        strict,
        ..IngestOptions::for_kind(kind)
    };
    let path = Path::new(spec);
    if path.is_file() {
        let report = load::load_file(path, &grid, &opts);
        if report.has_errors() {
            return Err(ConvertError::Input {
                spec: spec.to_string(),
                message: format!("cannot be read:\n{}", diagnostics_text(&report.diagnostics)),
            });
        }
        warnings.extend(report.diagnostics.iter().map(|d| d.to_string()));
        if report.spectra.is_empty() {
            return Err(ConvertError::Input {
                spec: spec.to_string(),
                message: "the file holds no spectra".into(),
            });
        }
        return Ok(report
            .spectra
            .into_iter()
            .map(|s| Resolved {
                name: s.name,
                source: format!("file:{spec}"),
                spectrum: Some(s.values),
                bundle_coefficients: None,
            })
            .collect());
    }
    let lib = |e: library::LibraryError| ConvertError::Input {
        spec: spec.to_string(),
        message: e.to_string(),
    };
    match role {
        Role::Light => {
            if let Some(name) = library::canonical_illuminant_name(spec) {
                let (s, w) = library::illuminant_with_warnings(name, &grid, strict).map_err(lib)?;
                warnings.extend(w.iter().map(|d| format!("{name}: {d}")));
                return Ok(vec![Resolved {
                    name: name.to_string(),
                    source: format!("library:{name}"),
                    spectrum: Some(s.values),
                    bundle_coefficients: None,
                }]);
            }
        }
        Role::Material => {
            if let Some(name) = library::canonical_reflectance_set_name(spec) {
                let (set, w) =
                    library::reflectances_with_warnings(name, &grid, strict).map_err(lib)?;
                warnings.extend(w.iter().map(|d| format!("{name}: {d}")));
                return Ok(set
                    .spectra
                    .into_iter()
                    .map(|s| Resolved {
                        name: s.name,
                        source: format!("library:{name}"),
                        spectrum: Some(s.values),
                        bundle_coefficients: None,
                    })
                    .collect());
            }
        }
    }
    let known: Vec<&str> = table.iter().map(|e| e.name.as_str()).take(8).collect();
    let library_names = match role {
        Role::Light => library::illuminant_names(),
        Role::Material => library::reflectance_set_names(),
    };
    Err(ConvertError::Input {
        spec: spec.to_string(),
        message: format!(
            "not a {} of the bundle ({}{}), not a file, and not a library {} ({})",
            role.name(),
            known.join(", "),
            if table.len() > known.len() {
                ", ..."
            } else {
                ""
            },
            if role == Role::Light {
                "illuminant"
            } else {
                "reflectance set"
            },
            library_names.join(", ")
        ),
    })
}
