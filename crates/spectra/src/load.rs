//! Loading spectra for a computation: read files (or library names), resample them onto one
//! grid, and check that names are unique across everything loaded.
//!
//! Diagnostics from resampling (a grid not covered, a hole) are located at the line and
//! column where the spectrum is named in its file. With `strict`, every warning is an error.

use crate::diagnostic::join;
use crate::ingest::{self, Format, IngestOptions, SourceLocation};
use crate::resample::{self, ResampleOptions};
use crate::{Diagnostic, Grid, SampledSpectrum, SpectrumKind, SpectrumSet, library};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Loading failed: every problem found, errors and warnings, in input order.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}", join(.diagnostics))]
pub struct LoadError {
    /// All diagnostics; at least one is an error.
    pub diagnostics: Vec<Diagnostic>,
}

/// The spacing of a file's source wavelengths.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Spacing {
    /// Every step equal (nm).
    Uniform(f64),
    /// Steps between `min` and `max` nm.
    Irregular {
        /// Smallest step (nm).
        min: f64,
        /// Largest step (nm).
        max: f64,
    },
}

/// What a file holds, for `sharp spectra check`'s summary line.
#[derive(Clone, Debug, PartialEq)]
pub struct FileSummary {
    /// Format it was read as.
    pub format: Format,
    /// Number of spectra.
    pub spectra: usize,
    /// Shortest source wavelength over all spectra (nm).
    pub min_nm: f64,
    /// Longest source wavelength over all spectra (nm).
    pub max_nm: f64,
    /// Source spacing over all spectra.
    pub spacing: Spacing,
}

/// One file read and resampled, whether or not it had errors.
#[derive(Clone, Debug, PartialEq)]
pub struct FileReport {
    /// The file.
    pub path: PathBuf,
    /// Its spectra on the grid (only those without errors).
    pub spectra: Vec<SampledSpectrum>,
    /// Where each of `spectra` is named.
    pub locations: Vec<SourceLocation>,
    /// Every problem, in file order (with `strict`, warnings already turned into errors).
    pub diagnostics: Vec<Diagnostic>,
    /// Present when the file read without ingest errors.
    pub summary: Option<FileSummary>,
}

impl FileReport {
    /// True when any diagnostic is an error.
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(|d| d.is_error())
    }
}

/// Reads `path` and brings its spectra onto `grid`, collecting every problem.
pub fn load_file(path: &Path, grid: &Grid, opts: &IngestOptions) -> FileReport {
    let mut report = FileReport {
        path: path.to_path_buf(),
        spectra: Vec::new(),
        locations: Vec::new(),
        diagnostics: Vec::new(),
        summary: None,
    };
    let got = match ingest::read_path(path, opts) {
        Ok(got) => got,
        Err(e) => {
            report.diagnostics = e.diagnostics;
            return report;
        }
    };
    report.summary = Some(summarise(&got));
    report.diagnostics.extend(got.warnings);
    let ropts = ResampleOptions {
        strict: opts.strict,
        ..ResampleOptions::default()
    };
    for (spec, at) in got.spectra.iter().zip(got.locations) {
        let locate = |d: Diagnostic| d.at(at.line, at.column).in_file(path);
        match resample::to_grid(spec, grid, &ropts) {
            Ok((s, warnings)) => {
                report.diagnostics.extend(warnings.into_iter().map(|w| {
                    let w = locate(w);
                    if opts.strict { w.into_error() } else { w }
                }));
                report.spectra.push(s);
                report.locations.push(at);
            }
            Err(e) => {
                // A hole is reported where the data resumes, the line a user must look at.
                let resumes = match &e {
                    resample::ResampleError::Hole { to, .. } => spec
                        .wavelengths_nm
                        .iter()
                        .position(|w| w == to)
                        .and_then(|i| at.wavelength_at.get(i)),
                    _ => None,
                };
                match resumes {
                    Some(&(line, col)) => report.diagnostics.push(
                        e.to_diagnostic()
                            .at(line as usize, col as usize)
                            .in_file(path),
                    ),
                    None => report.diagnostics.push(locate(e.to_diagnostic())),
                }
            }
        }
    }
    report
}

fn summarise(got: &ingest::Ingested) -> FileSummary {
    let mut min_nm = f64::INFINITY;
    let mut max_nm = f64::NEG_INFINITY;
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for s in &got.spectra {
        let w = &s.wavelengths_nm;
        min_nm = min_nm.min(w[0]);
        max_nm = max_nm.max(w[w.len() - 1]);
        for d in w.windows(2) {
            lo = lo.min(d[1] - d[0]);
            hi = hi.max(d[1] - d[0]);
        }
    }
    let spacing = if hi - lo <= 1e-6 {
        Spacing::Uniform((lo * 1e6).round() / 1e6)
    } else {
        Spacing::Irregular { min: lo, max: hi }
    };
    FileSummary {
        format: got.format,
        spectra: got.spectra.len(),
        min_nm,
        max_nm,
        spacing,
    }
}

/// Reads every file, brings every spectrum onto `grid`, and checks that names are unique
/// across all files. Returns the set (in file order) and the warnings, or every problem.
pub fn load_set(
    paths: &[PathBuf],
    grid: &Grid,
    opts: &IngestOptions,
) -> Result<(SpectrumSet, Vec<Diagnostic>), LoadError> {
    let reports: Vec<FileReport> = paths.iter().map(|p| load_file(p, grid, opts)).collect();
    merge(reports, grid, opts.kind)
}

/// Merges file reports into one set, adding an error for every name seen before.
fn merge(
    reports: Vec<FileReport>,
    grid: &Grid,
    kind: SpectrumKind,
) -> Result<(SpectrumSet, Vec<Diagnostic>), LoadError> {
    let duplicates = duplicate_names(&reports);
    let mut set = SpectrumSet::new(*grid, kind);
    let mut diagnostics = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for r in reports {
        diagnostics.extend(r.diagnostics);
        for s in r.spectra {
            if seen.insert(s.name.clone()) {
                set.spectra.push(s);
            }
        }
    }
    diagnostics.extend(duplicates);
    if diagnostics.iter().any(|d| d.is_error()) {
        return Err(LoadError { diagnostics });
    }
    Ok((set, diagnostics))
}

/// An error for every spectrum whose name was already used by an earlier spectrum of an
/// earlier report (names within one file are checked by ingest).
pub fn duplicate_names(reports: &[FileReport]) -> Vec<Diagnostic> {
    let mut seen: HashMap<&str, &SourceLocation> = HashMap::new();
    let mut out = Vec::new();
    let place = |l: &SourceLocation| {
        if l.line == 0 {
            l.file.display().to_string()
        } else {
            format!("{}:{}:{}", l.file.display(), l.line, l.column)
        }
    };
    for r in reports {
        for (s, at) in r.spectra.iter().zip(&r.locations) {
            if let Some(first) = seen.get(s.name.as_str()) {
                let d = Diagnostic::error(format!(
                    "duplicate spectrum name '{}': already read from {}",
                    s.name,
                    place(first)
                ));
                let d = if at.line == 0 {
                    d
                } else {
                    d.at(at.line, at.column)
                };
                out.push(d.in_file(&at.file));
            } else {
                seen.insert(&s.name, at);
            }
        }
    }
    out
}

/// A library entry as a "file report"; its locations have line 0 (it is not a file).
fn library_report(
    name: &str,
    spectra: Vec<SampledSpectrum>,
    warnings: Vec<Diagnostic>,
    strict: bool,
) -> FileReport {
    let path = PathBuf::from(format!("library:{name}"));
    let locations = spectra
        .iter()
        .map(|_| SourceLocation {
            file: path.clone(),
            line: 0,
            column: 0,
            wavelength_at: Vec::new(),
        })
        .collect();
    let diagnostics = warnings
        .into_iter()
        .map(|w| {
            let w = w.in_file(&path);
            if strict { w.into_error() } else { w }
        })
        .collect();
    FileReport {
        path,
        spectra,
        locations,
        diagnostics,
        summary: None,
    }
}

fn library_failure(spec: &str, e: library::LibraryError) -> FileReport {
    FileReport {
        path: PathBuf::from(spec),
        spectra: Vec::new(),
        locations: Vec::new(),
        diagnostics: vec![Diagnostic::error(e.to_string())],
        summary: None,
    }
}

/// Lights for a computation: each spec is a bundled illuminant name (`D65`, `F2`, `LED-B1`,
/// ..., case-insensitive) or a file path. A name that is both resolves to the library; write
/// `./D65` for the file. Files are read as illuminants whatever `opts.kind` says.
pub fn resolve_lights(
    specs: &[String],
    grid: &Grid,
    opts: &IngestOptions,
) -> Result<(SpectrumSet, Vec<Diagnostic>), LoadError> {
    let opts = IngestOptions {
        kind: SpectrumKind::Illuminant,
        ..opts.clone()
    };
    let mut reports = Vec::new();
    for spec in specs {
        if let Some(name) = library::canonical_illuminant_name(spec) {
            match library::illuminant_with_warnings(name, grid, opts.strict) {
                Ok((s, w)) => reports.push(library_report(name, vec![s], w, opts.strict)),
                Err(e) => reports.push(library_failure(spec, e)),
            }
        } else if Path::new(spec).is_file() {
            reports.push(load_file(Path::new(spec), grid, &opts));
        } else {
            reports.push(unresolved(spec, "illuminant", &library::illuminant_names()));
        }
    }
    merge(reports, grid, SpectrumKind::Illuminant)
}

/// Materials for a computation: each spec is a bundled reflectance set (`colorchecker24`,
/// `munsell1269`, `cie224-r99`, `cie13.3-tcs`, `cornell-box`; case-insensitive) or a file
/// path. Files are read as reflectances whatever `opts.kind` says.
pub fn resolve_materials(
    specs: &[String],
    grid: &Grid,
    opts: &IngestOptions,
) -> Result<(SpectrumSet, Vec<Diagnostic>), LoadError> {
    let opts = IngestOptions {
        kind: SpectrumKind::Reflectance,
        ..opts.clone()
    };
    let mut reports = Vec::new();
    for spec in specs {
        if let Some(name) = library::canonical_reflectance_set_name(spec) {
            match library::reflectances_with_warnings(name, grid, opts.strict) {
                Ok((set, w)) => reports.push(library_report(name, set.spectra, w, opts.strict)),
                Err(e) => reports.push(library_failure(spec, e)),
            }
        } else if Path::new(spec).is_file() {
            reports.push(load_file(Path::new(spec), grid, &opts));
        } else {
            reports.push(unresolved(
                spec,
                "reflectance set",
                &library::reflectance_set_names(),
            ));
        }
    }
    merge(reports, grid, SpectrumKind::Reflectance)
}

fn unresolved(spec: &str, what: &str, known: &[&str]) -> FileReport {
    FileReport {
        path: PathBuf::from(spec),
        spectra: Vec::new(),
        locations: Vec::new(),
        diagnostics: vec![
            Diagnostic::error(format!(
                "'{spec}' is neither a bundled {what} ({}) nor an existing file",
                known.join(", ")
            ))
            .in_file(spec),
        ],
        summary: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wide CSV with one flat spectrum at 400-700 nm every 20 nm.
    fn flat(name: &str, v: f64) -> String {
        let mut t = format!("nm,{name}\n");
        for w in (400..=700).step_by(20) {
            t.push_str(&format!("{w},{v}\n"));
        }
        t
    }

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn lights_resolve_by_name_or_file() {
        let dir = tempfile::tempdir().unwrap();
        let lamp = write(dir.path(), "lamp.csv", &flat("my lamp", 1.0));
        let g = Grid::default();
        let specs = vec![
            "d65".to_string(),
            lamp.to_string_lossy().into_owned(),
            "F2".to_string(),
        ];
        let (set, warnings) = resolve_lights(&specs, &g, &IngestOptions::default()).unwrap();
        assert!(warnings.is_empty(), "{warnings:?}");
        assert_eq!(set.names(), ["D65", "my lamp", "F2"]);
        assert_eq!(set.kind, SpectrumKind::Illuminant);
        let e = resolve_lights(&["D66".to_string()], &g, &IngestOptions::default()).unwrap_err();
        assert!(
            e.to_string()
                .contains("'D66' is neither a bundled illuminant"),
            "{e}"
        );
    }

    #[test]
    fn materials_resolve_and_names_stay_unique() {
        let dir = tempfile::tempdir().unwrap();
        let g = Grid::default();
        let (set, _) = resolve_materials(
            &["ColorChecker24".into(), "cornell-box".into()],
            &g,
            &IngestOptions::default(),
        )
        .unwrap();
        assert_eq!(set.len(), 27);
        let clash = write(dir.path(), "clash.csv", &flat("blue sky", 0.1));
        let e = resolve_materials(
            &[
                "colorchecker24".into(),
                clash.to_string_lossy().into_owned(),
            ],
            &g,
            &IngestOptions::default(),
        )
        .unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("clash.csv:1:2: error: duplicate spectrum name 'blue sky': already read from library:colorchecker24"), "{msg}");
    }

    #[test]
    fn load_set_reports_every_file() {
        let dir = tempfile::tempdir().unwrap();
        let good = write(dir.path(), "good.csv", &flat("a", 0.1));
        let bad = write(dir.path(), "bad.csv", "nm,b\n400,x\n700,0.2\n");
        let narrow = write(
            dir.path(),
            "narrow.csv",
            "nm,c\n450,0.1\n460,0.2\n470,0.2\n",
        );
        let g = Grid::default();
        let e = load_set(
            &[good.clone(), bad.clone(), narrow.clone()],
            &g,
            &IngestOptions::default(),
        )
        .unwrap_err();
        let lines: Vec<String> = e.diagnostics.iter().map(|d| d.to_string()).collect();
        assert!(
            lines.iter().any(|l| l.starts_with(&format!(
                "{}:2:2: error: non-numeric cell 'x'",
                bad.display()
            ))),
            "{lines:?}"
        );
        assert!(
            lines.iter().any(|l| l.starts_with(&format!(
                "{}:1:2: warning: spectrum 'c' covers 450-470 nm",
                narrow.display()
            ))),
            "{lines:?}"
        );
        let (set, warnings) = load_set(&[good, narrow], &g, &IngestOptions::default()).unwrap();
        assert_eq!(set.names(), ["a", "c"]);
        assert_eq!(warnings.len(), 1);
    }
}
