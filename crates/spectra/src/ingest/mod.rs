//! Reading spectral data files: CSV (wide or long), JSON and CGATS.17, with validation.
//!
//! [`read_path`] picks the format from the file extension (`.csv`, `.json`,
//! `.cgats`/`.cgt`/`.ti3`/`.it8`) and, for anything else (`.txt`, no extension), from the
//! content: a leading `{` or `[` is JSON, a `CGATS`/`CTI3` first line or a
//! `BEGIN_DATA_FORMAT` keyword is CGATS, everything else is CSV. Each parser turns text into
//! located raw spectra; the checks that apply to every format (wavelength order and range,
//! finite and non-negative values, percent versus fraction, unique names) live here, so the
//! three formats report the same problems in the same words.
//!
//! Every problem is a [`Diagnostic`] with file, line and column. Reading never stops at the
//! first error: all problems in a file are collected, so `sharp spectra check` can list them.

pub mod cgats;
pub mod csv;
pub mod json;

use crate::diagnostic::{dedup, join};
use crate::{Diagnostic, MAX_WAVELENGTH_NM, MIN_WAVELENGTH_NM, SpectrumKind, TabulatedSpectrum};
use std::path::{Path, PathBuf};

/// Reflectances at or above this (after scaling) are clamped to 0 with a warning; below it,
/// a negative reflectance is an error. Spectrophotometers report small negative values for
/// very dark samples as measurement noise; anything larger is a broken file.
pub const NEGATIVE_REFLECTANCE_TOLERANCE: f64 = -0.01;

/// A reflectance above this under [`Scale::Auto`] suggests the file holds percent.
pub const PERCENT_SUSPICION_THRESHOLD: f64 = 1.5;

/// How the values of a file are scaled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Scale {
    /// Values are fractions (reflectance 0..1); used as they are, even when the file declares
    /// another full scale; a reflectance above [`PERCENT_SUSPICION_THRESHOLD`] still warns.
    Fraction,
    /// Values are percent; divided by 100.
    Percent,
    /// Values are used as they are, never divided on a guess; a warning (suggesting
    /// `--percent`) when a reflectance exceeds [`PERCENT_SUSPICION_THRESHOLD`]. The one
    /// exception is a file that declares its own full scale (CGATS `SPECTRAL_NORM "100"`, as
    /// ArgyllCMS writes): its values are divided by that declared value.
    #[default]
    Auto,
}

/// The file formats [`read_path`] understands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Comma-, semicolon-, tab- or whitespace-separated values, wide or long.
    Csv,
    /// JSON, schema in `docs/INGEST.md`.
    Json,
    /// CGATS.17 (ANSI CGATS.17 / ISO 28178) text as written by spectrophotometers.
    Cgats,
}

/// Options for reading spectral files.
#[derive(Clone, Debug, PartialEq)]
pub struct IngestOptions {
    /// What the file's spectra are (decides the negative-value rule and the percent warning).
    pub kind: SpectrumKind,
    /// Percent or fraction.
    pub scale: Scale,
    /// Treat every warning as an error (no constant extension, no clamping, no guessing).
    pub strict: bool,
    /// Force a format instead of sniffing it.
    pub format: Option<Format>,
}

impl Default for IngestOptions {
    /// Reflectances, [`Scale::Auto`], not strict, sniffed format.
    fn default() -> Self {
        IngestOptions {
            kind: SpectrumKind::Reflectance,
            scale: Scale::Auto,
            strict: false,
            format: None,
        }
    }
}

impl IngestOptions {
    /// Default options for spectra of `kind`.
    pub fn for_kind(kind: SpectrumKind) -> Self {
        IngestOptions {
            kind,
            ..IngestOptions::default()
        }
    }
}

/// Where a spectrum came from: its file and the line and column of its name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SourceLocation {
    /// The file.
    pub file: PathBuf,
    /// 1-based line of the spectrum's name (header cell, row, or JSON `name`).
    pub line: usize,
    /// 1-based column of the name.
    pub column: usize,
    /// `(line, column)` of each source wavelength, in order (empty for library data).
    pub wavelength_at: Vec<(u32, u32)>,
}

/// The spectra of a file that read without errors, and the warnings found on the way.
#[derive(Clone, Debug, PartialEq)]
pub struct Ingested {
    /// The spectra, in file order, values already scaled to fractions where asked.
    pub spectra: Vec<TabulatedSpectrum>,
    /// Warnings (clamped noise, suspected percent, ...).
    pub warnings: Vec<Diagnostic>,
    /// `locations[i]` is where `spectra[i]` is named in the file.
    pub locations: Vec<SourceLocation>,
    /// The format the file was read as.
    pub format: Format,
}

/// A file that could not be read: every problem found (errors and warnings), in file order.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}", join(.diagnostics))]
pub struct IngestError {
    /// All diagnostics; at least one is an error.
    pub diagnostics: Vec<Diagnostic>,
}

impl IngestError {
    /// Only the errors.
    pub fn errors(&self) -> impl Iterator<Item = &Diagnostic> {
        self.diagnostics.iter().filter(|d| d.is_error())
    }
}

/// Reads the spectra of a file, choosing the format by extension, then content.
///
/// ```no_run
/// use sharp_spectra::ingest::{read_path, IngestOptions};
/// let got = read_path("measurements.csv".as_ref(), &IngestOptions::default()).unwrap();
/// for w in &got.warnings { eprintln!("{w}"); }
/// println!("{} spectra", got.spectra.len());
/// ```
pub fn read_path(path: &Path, opts: &IngestOptions) -> Result<Ingested, IngestError> {
    read_path_with_limit(path, opts, sharp_io::InputKind::Spectra.limit())
}

/// [`read_path`] with an explicit size limit in bytes instead of the spectra-file limit of
/// `sharp-io` (256 MiB, or `SHARP_MAX_INPUT_BYTES`). The file must be a regular file: a
/// device such as `/dev/zero`, a FIFO or a directory is refused before anything is read.
pub fn read_path_with_limit(
    path: &Path,
    opts: &IngestOptions,
    limit: u64,
) -> Result<Ingested, IngestError> {
    let bytes = sharp_io::BoundedReader::open_with_limit(path, sharp_io::InputKind::Spectra, limit)
        .and_then(|r| r.finish());
    match bytes {
        // Plain UTF-8 (the usual case) becomes the text without a copy: reading a file then
        // costs its size once, not twice.
        Ok(bytes)
            if !bytes.starts_with(&[0xEF, 0xBB, 0xBF])
                && !bytes.starts_with(&[0xFF, 0xFE])
                && !bytes.starts_with(&[0xFE, 0xFF]) =>
        {
            match String::from_utf8(bytes) {
                Ok(text) => read_text(text, Vec::new(), path, opts),
                Err(e) => read_bytes(e.as_bytes(), path, opts),
            }
        }
        Ok(bytes) => read_bytes(&bytes, path, opts),
        Err(e) => Err(IngestError {
            diagnostics: vec![Diagnostic::error(e.message().to_string()).in_file(path)],
        }),
    }
}

/// Reads spectra from the bytes of a file; `path` names the file in diagnostics and its
/// extension helps choose the format. Never panics, whatever the bytes.
pub fn read_bytes(
    bytes: &[u8],
    path: &Path,
    opts: &IngestOptions,
) -> Result<Ingested, IngestError> {
    let mut diags = Vec::new();
    let text = decode(bytes, &mut diags);
    read_text(text, diags, path, opts)
}

/// The format-independent part of reading: `text` is the decoded file, `diags` the problems
/// of its decoding.
fn read_text(
    text: String,
    mut diags: Vec<Diagnostic>,
    path: &Path,
    opts: &IngestOptions,
) -> Result<Ingested, IngestError> {
    let format = opts.format.unwrap_or_else(|| sniff_format(path, &text));
    let mut declared_norm = None;
    let parsed = if diags.iter().any(|d| d.is_error()) {
        Vec::new()
    } else if text.trim().is_empty() {
        diags.push(Diagnostic::error("file is empty: no spectra").at(1, 1));
        Vec::new()
    } else {
        let parsed = match format {
            Format::Csv => csv::parse(&text, path, &mut diags),
            Format::Json => json::parse(&text, opts.kind, &mut diags),
            Format::Cgats => {
                let (spectra, norm) = cgats::parse(&text, &mut diags);
                declared_norm = norm;
                spectra
            }
        };
        if parsed.is_empty() && !diags.iter().any(|d| d.is_error()) {
            diags.push(Diagnostic::error("no spectra found in the file").at(1, 1));
        }
        parsed
    };
    // The text is not needed any more: free it before the validated copies are made.
    drop(text);
    let spectra = validate(parsed, opts, declared_norm, &mut diags);
    let mut diags: Vec<Diagnostic> = dedup(diags).into_iter().map(|d| d.in_file(path)).collect();
    if opts.strict {
        diags = diags.into_iter().map(Diagnostic::into_error).collect();
    }
    if diags.iter().any(|d| d.is_error()) {
        return Err(IngestError { diagnostics: diags });
    }
    let locations = spectra
        .iter()
        .map(|(_, at, wl)| SourceLocation {
            file: path.to_path_buf(),
            line: at.line,
            column: at.col,
            wavelength_at: wl.clone(),
        })
        .collect();
    Ok(Ingested {
        spectra: spectra.into_iter().map(|(s, _, _)| s).collect(),
        warnings: diags,
        locations,
        format,
    })
}

/// The format of a file: by extension, then by content.
pub fn sniff_format(path: &Path, text: &str) -> Format {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    match ext.as_str() {
        "csv" | "tsv" => return Format::Csv,
        "json" => return Format::Json,
        "cgats" | "cgt" | "ti1" | "ti2" | "ti3" | "it8" => return Format::Cgats,
        _ => {}
    }
    let trimmed = text.trim_start();
    if trimmed.starts_with('{') || trimmed.starts_with('[') {
        return Format::Json;
    }
    let first = trimmed
        .lines()
        .next()
        .unwrap_or("")
        .trim()
        .to_ascii_uppercase();
    if first.starts_with("CGATS")
        || first.starts_with("CTI")
        || first.starts_with("IT8")
        || text.lines().any(|l| l.trim() == "BEGIN_DATA_FORMAT")
    {
        return Format::Cgats;
    }
    Format::Csv
}

/// Bytes to text: UTF-8 (a BOM removed) or UTF-16 with a BOM. Anything else is an error
/// naming the first bad byte: guessing a legacy encoding could silently change a name.
fn decode(bytes: &[u8], diags: &mut Vec<Diagnostic>) -> String {
    let utf16 = |rest: &[u8], le: bool| {
        let units: Vec<u16> = rest
            .chunks(2)
            .map(|c| {
                let (a, b) = (c[0], *c.get(1).unwrap_or(&0));
                if le {
                    u16::from_le_bytes([a, b])
                } else {
                    u16::from_be_bytes([a, b])
                }
            })
            .collect();
        String::from_utf16_lossy(&units)
    };
    if let Some(rest) = bytes.strip_prefix(&[0xFF, 0xFE]) {
        return utf16(rest, true);
    }
    if let Some(rest) = bytes.strip_prefix(&[0xFE, 0xFF]) {
        return utf16(rest, false);
    }
    let bytes = bytes.strip_prefix(&[0xEF, 0xBB, 0xBF]).unwrap_or(bytes);
    match std::str::from_utf8(bytes) {
        Ok(s) => s.to_string(),
        Err(e) => {
            let good = &bytes[..e.valid_up_to()];
            let line = 1 + good.iter().filter(|&&b| b == b'\n').count();
            let line_start = good.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            let col = 1 + String::from_utf8_lossy(&good[line_start..]).chars().count();
            diags.push(
                Diagnostic::error(format!(
                    "file is not UTF-8 text (byte 0x{:02X}); save it as UTF-8",
                    bytes[e.valid_up_to()]
                ))
                .at(line, col),
            );
            String::new()
        }
    }
}

/// A 1-based line and column.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub(crate) struct Pos {
    pub line: usize,
    pub col: usize,
}

impl Pos {
    pub(crate) fn new(line: usize, col: usize) -> Self {
        Pos { line, col }
    }
}

/// One value of a raw spectrum with the places its wavelength and value were read from.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RawSample {
    pub nm: f64,
    pub nm_at: Pos,
    pub value: f64,
    pub value_at: Pos,
}

/// A spectrum as a parser found it, before the shared checks.
#[derive(Clone, Debug)]
pub(crate) struct RawSpectrum {
    pub name: String,
    pub name_at: Pos,
    pub samples: Vec<RawSample>,
}

/// Why a cell is not a usable number.
#[derive(Debug, PartialEq)]
pub(crate) enum NumberError {
    Empty,
    NotNumber,
    NotFinite,
}

/// Parses a decimal number. `NaN`, `inf` and overflowing values are [`NumberError::NotFinite`]
/// (Rust's parser would accept them). With `decimal_comma`, a single `,` is a decimal point
/// (semicolon-separated files from European locales write `0,25`).
pub(crate) fn parse_number(text: &str, decimal_comma: bool) -> Result<f64, NumberError> {
    let t = text.trim();
    if t.is_empty() {
        return Err(NumberError::Empty);
    }
    let lower = t.to_ascii_lowercase();
    let unsigned = lower.trim_start_matches(['+', '-']);
    if matches!(
        unsigned,
        "nan" | "inf" | "infinity" | "1.#inf" | "1.#qnan" | "1.#ind"
    ) {
        return Err(NumberError::NotFinite);
    }
    // Only plain decimal notation: digits, one point, optional exponent. This rejects
    // things Rust's parser would take ("infinity" is handled above) and things it would not
    // explain well.
    let replaced;
    let t = if decimal_comma && t.matches(',').count() == 1 && !t.contains('.') {
        replaced = t.replace(',', ".");
        replaced.as_str()
    } else {
        t
    };
    if !t
        .chars()
        .all(|c| c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E'))
    {
        return Err(NumberError::NotNumber);
    }
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(NumberError::NotFinite),
        Err(_) => Err(NumberError::NotNumber),
    }
}

/// A diagnostic for a cell that is not a usable number; `what` says which cell it is.
pub(crate) fn number_diagnostic(err: NumberError, text: &str, what: &str, at: Pos) -> Diagnostic {
    let shown: String = text.trim().chars().take(40).collect();
    let msg = match err {
        NumberError::Empty => format!("empty cell ({what})"),
        NumberError::NotNumber => format!("non-numeric cell '{shown}' ({what})"),
        NumberError::NotFinite => {
            format!("value '{shown}' is not finite ({what}); NaN and infinity are not allowed")
        }
    };
    Diagnostic::error(msg).at(at.line, at.col)
}

/// Parses a wavelength given as a header or field name: `380`, `380nm`, `380 nm`, `nm380`,
/// `SPECTRAL_NM380`, `SPECTRAL_NM_380`, `SPECTRAL_380`, `R380`.
pub(crate) fn parse_wavelength_label(label: &str) -> Option<f64> {
    let upper = label.trim().to_ascii_uppercase();
    let mut s = upper.as_str();
    for prefix in [
        "SPECTRAL_NM_",
        "SPECTRAL_NM",
        "SPECTRAL_",
        "NM_",
        "NM",
        "R_",
        "R",
    ] {
        if let Some(rest) = s.strip_prefix(prefix) {
            s = rest;
            break;
        }
    }
    let s = s.strip_suffix("NM").unwrap_or(s).trim();
    parse_number(s, false).ok()
}

/// A spectrum that passed [`validate`], with where its name and its wavelengths are.
type Validated = (TabulatedSpectrum, Pos, Vec<(u32, u32)>);

/// The checks every format shares. Returns the spectra that passed, with the location of
/// their names; pushes every problem to `diags`. `declared_norm` is a full-scale value the
/// file itself declares (CGATS `SPECTRAL_NORM`, 100 for percent), honoured under
/// [`Scale::Auto`] because it is the file's statement, not a guess.
fn validate(
    raw: Vec<RawSpectrum>,
    opts: &IngestOptions,
    declared_norm: Option<f64>,
    diags: &mut Vec<Diagnostic>,
) -> Vec<Validated> {
    let mut out = Vec::new();
    let mut seen: std::collections::HashMap<String, Pos> = std::collections::HashMap::new();
    let factor = match (opts.scale, declared_norm) {
        (Scale::Percent, _) => 0.01,
        (Scale::Auto, Some(norm)) => 1.0 / norm,
        _ => 1.0,
    };
    // Largest reflectance in the file, for one percent warning per file rather than one
    // per spectrum.
    let mut file_max: Option<(f64, Pos, String)> = None;
    let mut percent_but_small = true;
    let mut any_value = false;
    for spec in raw {
        let mut ok = true;
        let name_at = spec.name_at;
        if spec.name.trim().is_empty() {
            diags.push(Diagnostic::error("empty spectrum name").at(name_at.line, name_at.col));
            ok = false;
        } else if let Some(first) = seen.get(&spec.name) {
            diags.push(
                Diagnostic::error(format!(
                    "duplicate spectrum name '{}' (first at line {}, column {})",
                    spec.name, first.line, first.col
                ))
                .at(name_at.line, name_at.col),
            );
            ok = false;
        } else {
            seen.insert(spec.name.clone(), name_at);
        }
        if spec.samples.len() < 2 {
            // Point at the lone sample when there is one: that is where data is missing.
            let at = spec.samples.first().map_or(name_at, |s| s.nm_at);
            diags.push(
                Diagnostic::error(format!(
                    "spectrum '{}' has {} usable sample(s); at least 2 are needed",
                    spec.name,
                    spec.samples.len()
                ))
                .at(at.line, at.col),
            );
            ok = false;
        }
        let mut wavelengths = Vec::with_capacity(spec.samples.len());
        let mut values = Vec::with_capacity(spec.samples.len());
        let mut clamped = 0usize;
        let mut first_clamped: Option<(f64, Pos)> = None;
        let mut prev: Option<(f64, Pos)> = None;
        for s in &spec.samples {
            let at = s.nm_at;
            if !(MIN_WAVELENGTH_NM..=MAX_WAVELENGTH_NM).contains(&s.nm) {
                diags.push(
                    Diagnostic::error(format!(
                        "wavelength {} nm is outside {MIN_WAVELENGTH_NM}-{MAX_WAVELENGTH_NM} nm (are the wavelengths in nm?)",
                        s.nm
                    ))
                    .at(at.line, at.col),
                );
                ok = false;
            }
            if let Some((p, p_at)) = prev {
                if s.nm == p {
                    diags.push(
                        Diagnostic::error(format!(
                            "duplicate wavelength {} nm (also at line {}, column {})",
                            s.nm, p_at.line, p_at.col
                        ))
                        .at(at.line, at.col),
                    );
                    ok = false;
                } else if s.nm < p {
                    diags.push(
                        Diagnostic::error(format!(
                            "wavelengths are not increasing: {} nm comes after {} nm (line {}, column {})",
                            s.nm, p, p_at.line, p_at.col
                        ))
                        .at(at.line, at.col),
                    );
                    ok = false;
                }
            }
            prev = Some((s.nm, at));
            let mut v = s.value * factor;
            let vat = s.value_at;
            any_value = true;
            if s.value > 1.0 {
                percent_but_small = false;
            }
            if v < 0.0 {
                match opts.kind {
                    SpectrumKind::Illuminant => {
                        diags.push(
                            Diagnostic::error(format!(
                                "negative value {} in illuminant '{}' at {} nm: a light's power is never negative",
                                s.value, spec.name, s.nm
                            ))
                            .at(vat.line, vat.col),
                        );
                        ok = false;
                    }
                    SpectrumKind::Reflectance if v >= NEGATIVE_REFLECTANCE_TOLERANCE => {
                        clamped += 1;
                        if first_clamped.is_none() {
                            first_clamped = Some((s.value, vat));
                        }
                        v = 0.0;
                    }
                    SpectrumKind::Reflectance => {
                        diags.push(
                            Diagnostic::error(format!(
                                "negative reflectance {} in '{}' at {} nm (below the noise tolerance {})",
                                s.value, spec.name, s.nm, NEGATIVE_REFLECTANCE_TOLERANCE
                            ))
                            .at(vat.line, vat.col),
                        );
                        ok = false;
                    }
                }
            }
            if opts.kind == SpectrumKind::Reflectance && file_max.as_ref().is_none_or(|m| v > m.0) {
                file_max = Some((v, vat, spec.name.clone()));
            }
            wavelengths.push(s.nm);
            values.push(v);
        }
        if let Some((v, at)) = first_clamped {
            diags.push(
                Diagnostic::warning(format!(
                    "{clamped} small negative reflectance(s) in '{}' (first: {v}) clamped to 0 as measurement noise",
                    spec.name
                ))
                .at(at.line, at.col),
            );
        }
        if ok {
            let wl_at = spec
                .samples
                .iter()
                .map(|s| (s.nm_at.line as u32, s.nm_at.col as u32))
                .collect();
            out.push((
                TabulatedSpectrum {
                    name: spec.name,
                    wavelengths_nm: wavelengths,
                    values,
                },
                name_at,
                wl_at,
            ));
        }
    }
    if opts.kind == SpectrumKind::Reflectance {
        if let (Scale::Auto | Scale::Fraction, Some((v, at, name))) = (opts.scale, &file_max)
            && *v > PERCENT_SUSPICION_THRESHOLD
        {
            diags.push(
                Diagnostic::warning(format!(
                    "reflectance {v} in '{name}' exceeds {PERCENT_SUSPICION_THRESHOLD}: values were kept as fractions; \
                     if the file holds percent, pass --percent"
                ))
                .at(at.line, at.col),
            );
        } else if let (Scale::Auto | Scale::Fraction, Some((v, at, name))) = (opts.scale, &file_max)
            && *v > 1.0
        {
            // Above the perfect diffuser: fluorescent samples (or a white standard brighter
            // than the reference) do this; accepted, but a basis fitted on it should know.
            diags.push(
                Diagnostic::warning(format!(
                    "reflectance {v} in '{name}' exceeds 1 (fluorescent-looking, or measured against a darker white standard): accepted as is"
                ))
                .at(at.line, at.col),
            );
        }
        if opts.scale == Scale::Percent && any_value && percent_but_small {
            diags.push(
                Diagnostic::warning(
                    "--percent given but no value exceeds 1, so every reflectance is at most 0.01 after dividing by 100; are the values fractions?",
                )
                .at_line(1),
            );
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_reject_nan_inf_and_words() {
        assert_eq!(parse_number(" 0.25 ", false), Ok(0.25));
        assert_eq!(parse_number("1e-3", false), Ok(1e-3));
        assert_eq!(parse_number("NaN", false), Err(NumberError::NotFinite));
        assert_eq!(parse_number("-inf", false), Err(NumberError::NotFinite));
        assert_eq!(parse_number("1e400", false), Err(NumberError::NotFinite));
        assert_eq!(parse_number("abc", false), Err(NumberError::NotNumber));
        assert_eq!(parse_number("", false), Err(NumberError::Empty));
        assert_eq!(parse_number("0,25", false), Err(NumberError::NotNumber));
        assert_eq!(parse_number("0,25", true), Ok(0.25));
    }

    #[test]
    fn wavelength_labels() {
        for l in [
            "380",
            "380nm",
            "380 nm",
            "nm380",
            "SPECTRAL_NM380",
            "SPECTRAL_NM_380",
            "SPECTRAL_380",
            "R380",
        ] {
            assert_eq!(parse_wavelength_label(l), Some(380.0), "{l}");
        }
        assert_eq!(parse_wavelength_label("SAMPLE_ID"), None);
    }

    #[test]
    fn sniffing() {
        assert_eq!(
            sniff_format(Path::new("a.txt"), " {\"spectra\": []}"),
            Format::Json
        );
        assert_eq!(
            sniff_format(Path::new("a.txt"), "CGATS.17\n"),
            Format::Cgats
        );
        assert_eq!(
            sniff_format(Path::new("a"), "X\nBEGIN_DATA_FORMAT\n"),
            Format::Cgats
        );
        assert_eq!(
            sniff_format(Path::new("a.txt"), "nm,a\n400,1\n"),
            Format::Csv
        );
        assert_eq!(sniff_format(Path::new("a.json"), "nm,a"), Format::Json);
    }
}
