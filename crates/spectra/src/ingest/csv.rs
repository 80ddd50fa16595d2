//! Delimited text: wide CSV (first column wavelengths, one column per named spectrum) and
//! long CSV (one row per spectrum: first column the name, wavelengths as column headers).
//!
//! The delimiter is sniffed from the first non-comment line: `;` if it has at least as many
//! semicolons as commas, else `,`, else a tab, else runs of spaces. With `;`, tab or spaces,
//! a single `,` inside a number is a decimal comma (`0,25`), as European spreadsheets write.
//! Fields may be double-quoted (RFC 4180: `""` is a quote, quoted fields may hold the
//! delimiter or a newline). Blank lines and lines starting with `#` are skipped; trailing
//! empty fields (a trailing delimiter, as spreadsheets write) are ignored.
//!
//! Wide or long is decided by the first data row: if its first cell is a number, the first
//! column holds wavelengths (wide); if it is text and every other header cell is a wavelength
//! (`380`, `380nm`, `nm380`, ...), each row is a spectrum (long). A wide file whose first line
//! is all numbers has no header; its spectra are named after the file.

use super::{Pos, RawSample, RawSpectrum, number_diagnostic, parse_number, parse_wavelength_label};
use crate::Diagnostic;
use std::path::Path;

/// What separates fields.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Delimiter {
    /// `,`
    Comma,
    /// `;`
    Semicolon,
    /// a tab
    Tab,
    /// one or more spaces or tabs
    Whitespace,
}

impl Delimiter {
    fn char(self) -> Option<char> {
        match self {
            Delimiter::Comma => Some(','),
            Delimiter::Semicolon => Some(';'),
            Delimiter::Tab => Some('\t'),
            Delimiter::Whitespace => None,
        }
    }
}

/// One field of a record, with where its content starts.
#[derive(Clone, Debug)]
pub(crate) struct Field {
    pub text: String,
    pub quoted: bool,
    pub at: Pos,
}

/// One record (usually one line).
#[derive(Clone, Debug)]
pub(crate) struct Record {
    pub fields: Vec<Field>,
    pub line: usize,
}

/// Chooses the delimiter from the first line that is neither blank nor a comment.
pub fn sniff_delimiter(text: &str) -> Delimiter {
    let line = text
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'))
        .unwrap_or("");
    let (mut commas, mut semis, mut tabs, mut in_q) = (0, 0, 0, false);
    for c in line.chars() {
        match c {
            '"' => in_q = !in_q,
            ',' if !in_q => commas += 1,
            ';' if !in_q => semis += 1,
            '\t' if !in_q => tabs += 1,
            _ => {}
        }
    }
    if semis > 0 && semis >= commas {
        Delimiter::Semicolon
    } else if commas > 0 {
        Delimiter::Comma
    } else if tabs > 0 {
        Delimiter::Tab
    } else {
        Delimiter::Whitespace
    }
}

/// Splits text into records, tracking the line and column of every field.
#[cfg(test)]
pub(crate) fn split_records(
    text: &str,
    delim: Delimiter,
    diags: &mut Vec<Diagnostic>,
) -> Vec<Record> {
    let mut records = Records::new(text, delim);
    let out: Vec<Record> = records.by_ref().collect();
    diags.append(&mut records.diags);
    out
}

/// Most fields one record (line) may have: a spreadsheet has at most 16384 columns.
pub const MAX_FIELDS_PER_RECORD: usize = 100_000;

/// Diagnostics kept per file: past this many, parsing stops with one more error saying so,
/// so that a file of millions of bad rows costs neither memory nor a screenful per row.
pub const MAX_DIAGNOSTICS: usize = 1000;

/// True (after pushing the "stopping" error) once `diags` holds [`MAX_DIAGNOSTICS`].
fn too_many(diags: &mut Vec<Diagnostic>, line: usize) -> bool {
    if diags.len() < MAX_DIAGNOSTICS {
        return false;
    }
    diags.push(
        Diagnostic::error(format!(
            "more than {MAX_DIAGNOSTICS} problems: stopping here (fix the ones above first)"
        ))
        .at(line, 1),
    );
    true
}

/// The records of a text, one at a time: a parser keeps only the record it is looking at, so
/// reading a file takes memory for the text and the numbers kept, not for every field of every
/// line (which cost about 30 bytes per input byte). Comment lines, blank lines and trailing
/// empty fields are dropped. Problems of the quoting are collected in `diags`.
pub(crate) struct Records<'a> {
    chars: std::iter::Peekable<std::str::Chars<'a>>,
    delim: Option<char>,
    line: usize,
    col: usize,
    done: bool,
    /// Quoting problems found so far, in file order.
    pub diags: Vec<Diagnostic>,
}

impl<'a> Records<'a> {
    pub(crate) fn new(text: &'a str, delim: Delimiter) -> Self {
        Records {
            chars: text.chars().peekable(),
            delim: delim.char(),
            line: 1,
            col: 0,
            done: false,
            diags: Vec::new(),
        }
    }

    /// The next record as split, before comment and trailing-field filtering.
    fn next_raw(&mut self) -> Option<Record> {
        if self.done {
            return None;
        }
        let d = self.delim;
        let mut fields: Vec<Field> = Vec::new();
        let mut field = Field {
            text: String::new(),
            quoted: false,
            at: Pos::new(self.line, 1),
        };
        let mut field_started = false; // saw a non-blank character or a quote in this field
        let record_line = self.line;
        let (mut in_quotes, mut after_quote, mut reported_after_quote) = (false, false, false);

        // Columns in diagnostics count fields (as a spreadsheet counts columns), not characters.
        let finish_field = |fields: &mut Vec<Field>, field: &mut Field, next_at: Pos| {
            let mut f = std::mem::replace(
                field,
                Field {
                    text: String::new(),
                    quoted: false,
                    at: next_at,
                },
            );
            f.at.col = fields.len() + 1;
            if !f.quoted {
                f.text = f.text.trim().to_string();
            }
            fields.push(f);
        };

        while let Some(c) = self.chars.next() {
            self.col += 1;
            let (line, col) = (self.line, self.col);
            if in_quotes {
                match c {
                    '"' if self.chars.peek() == Some(&'"') => {
                        self.chars.next();
                        self.col += 1;
                        field.text.push('"');
                    }
                    '"' => {
                        in_quotes = false;
                        after_quote = true;
                    }
                    '\r' => {}
                    '\n' => {
                        field.text.push('\n');
                        self.line += 1;
                        self.col = 0;
                    }
                    _ => field.text.push(c),
                }
                continue;
            }
            let is_sep = match d {
                Some(dc) => c == dc,
                None => c == ' ' || c == '\t',
            };
            if c == '\r' {
                continue;
            }
            if c == '\n' {
                self.line += 1;
                self.col = 0;
                if field_started || !fields.is_empty() {
                    finish_field(&mut fields, &mut field, Pos::new(line + 1, 1));
                    return Some(Record {
                        fields,
                        line: record_line,
                    });
                }
                return Some(Record {
                    fields: Vec::new(),
                    line: record_line,
                });
            }
            if is_sep {
                if d.is_none() && !field_started {
                    // Runs of spaces are one separator; leading spaces separate nothing.
                    field.at = Pos::new(line, col + 1);
                    continue;
                }
                finish_field(&mut fields, &mut field, Pos::new(line, col + 1));
                if fields.len() > MAX_FIELDS_PER_RECORD {
                    // One line of 100 MB of commas would otherwise hold 100 million fields.
                    self.diags.push(
                        Diagnostic::error(format!(
                            "line has more than {MAX_FIELDS_PER_RECORD} fields; the rest of the file is not read"
                        ))
                        .at(record_line, MAX_FIELDS_PER_RECORD + 1),
                    );
                    self.done = true;
                    return None;
                }
                field_started = false;
                after_quote = false;
                reported_after_quote = false;
                continue;
            }
            if c == '"' && !field_started {
                in_quotes = true;
                field.quoted = true;
                field.at = Pos::new(line, col);
                field_started = true;
                continue;
            }
            if after_quote {
                if !c.is_whitespace() && !reported_after_quote {
                    self.diags.push(
                        Diagnostic::error(format!(
                            "unexpected '{c}' after the closing quote of a field"
                        ))
                        .at(line, fields.len() + 1),
                    );
                    reported_after_quote = true;
                }
                continue;
            }
            if !field_started && !c.is_whitespace() {
                field.at = Pos::new(line, col);
                field_started = true;
            }
            field.text.push(c);
        }
        self.done = true;
        if in_quotes {
            self.diags.push(
                Diagnostic::error("unterminated quoted field: the closing '\"' is missing")
                    .at(field.at.line, fields.len() + 1),
            );
        }
        if field_started || !fields.is_empty() {
            finish_field(&mut fields, &mut field, Pos::new(self.line, self.col + 1));
            return Some(Record {
                fields,
                line: record_line,
            });
        }
        None
    }
}

impl Iterator for Records<'_> {
    type Item = Record;

    fn next(&mut self) -> Option<Record> {
        loop {
            let mut r = self.next_raw()?;
            let Some(first) = r.fields.first() else {
                continue;
            };
            if !first.quoted && first.text.starts_with('#') {
                continue;
            }
            while r
                .fields
                .last()
                .is_some_and(|f| !f.quoted && f.text.is_empty())
            {
                r.fields.pop();
            }
            if !r.fields.is_empty() {
                return Some(r);
            }
        }
    }
}

/// Parses wide or long CSV text into raw spectra.
pub(crate) fn parse(text: &str, path: &Path, diags: &mut Vec<Diagnostic>) -> Vec<RawSpectrum> {
    let delim = sniff_delimiter(text);
    let decimal_comma = delim != Delimiter::Comma;
    let start = diags.len();
    let mut records = Records::new(text, delim);
    let out = parse_records(&mut records, path, decimal_comma, diags);
    // Quoting problems first, as when the whole text was split before parsing.
    let split: Vec<Diagnostic> = std::mem::take(&mut records.diags);
    diags.splice(start..start, split);
    out
}

fn parse_records(
    records: &mut Records,
    path: &Path,
    decimal_comma: bool,
    diags: &mut Vec<Diagnostic>,
) -> Vec<RawSpectrum> {
    let Some(header) = records.next() else {
        return Vec::new();
    };
    let num = |f: &Field| parse_number(&f.text, decimal_comma).is_ok();
    if header.fields.iter().all(num) {
        return parse_wide(
            std::iter::once(header).chain(records),
            None,
            path,
            decimal_comma,
            diags,
        );
    }
    let second = records.next();
    // Long if the first data row starts with a name and most header cells are wavelengths
    // (most, not all, so that one mistyped header such as `44O` is reported as such).
    let wavelength_headers = header.fields[1..]
        .iter()
        .filter(|f| parse_wavelength_label(&f.text).is_some())
        .count();
    let long = second.as_ref().is_some_and(|r| !num(&r.fields[0]))
        && wavelength_headers >= 2
        && 2 * wavelength_headers > header.fields.len() - 1;
    let rows = second.into_iter().chain(records);
    if long {
        parse_long(&header, rows, decimal_comma, diags)
    } else {
        parse_wide(rows, Some(&header), path, decimal_comma, diags)
    }
}

fn ragged(r: &Record, expected: usize) -> Diagnostic {
    let col = r
        .fields
        .get(expected)
        .or(r.fields.last())
        .map(|f| f.at.col)
        .unwrap_or(1);
    Diagnostic::error(format!(
        "row has {} field(s) but the header has {expected} (ragged row)",
        r.fields.len()
    ))
    .at(r.line, col)
}

/// Wide: `rows` are data rows; `header` is `None` for a file without a header line.
fn parse_wide(
    rows: impl Iterator<Item = Record>,
    header: Option<&Record>,
    path: &Path,
    decimal_comma: bool,
    diags: &mut Vec<Diagnostic>,
) -> Vec<RawSpectrum> {
    let mut rows = rows.peekable();
    let mut spectra: Vec<RawSpectrum> = match header {
        Some(h) => h.fields[1..]
            .iter()
            .map(|f| RawSpectrum {
                name: f.text.clone(),
                name_at: f.at,
                samples: Vec::new(),
            })
            .collect(),
        None => {
            let Some(first) = rows.peek() else {
                return Vec::new();
            };
            let stem = path
                .file_stem()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_else(|| "spectrum".into());
            let n = first.fields.len().saturating_sub(1);
            diags.push(
                Diagnostic::warning(format!(
                    "no header line: the first column is taken as wavelengths and the spectra are named after the file ('{stem}'{})",
                    if n > 1 { format!(", '{stem}-2', ...") } else { String::new() }
                ))
                .at(first.line, 1),
            );
            (1..=n)
                .map(|i| RawSpectrum {
                    name: if n == 1 {
                        stem.clone()
                    } else {
                        format!("{stem}-{i}")
                    },
                    name_at: first.fields[i].at,
                    samples: Vec::new(),
                })
                .collect()
        }
    };
    let width = spectra.len() + 1;
    if width < 2 {
        let line = header.map(|h| h.line).unwrap_or(1);
        diags.push(
            Diagnostic::error(
                "only one column: a wide CSV needs a wavelength column and at least one spectrum column",
            )
            .at(line, 1),
        );
        return Vec::new();
    }
    for r in rows {
        if too_many(diags, r.line) {
            break;
        }
        if r.fields.len() != width {
            diags.push(ragged(&r, width));
            continue;
        }
        let wl = &r.fields[0];
        let nm = match parse_number(&wl.text, decimal_comma) {
            Ok(v) => v,
            Err(e) => {
                diags.push(number_diagnostic(
                    e,
                    &wl.text,
                    "wavelength in nm, first column",
                    wl.at,
                ));
                continue;
            }
        };
        for (spec, f) in spectra.iter_mut().zip(&r.fields[1..]) {
            match parse_number(&f.text, decimal_comma) {
                Ok(value) => spec.samples.push(RawSample {
                    nm,
                    nm_at: wl.at,
                    value,
                    value_at: f.at,
                }),
                Err(e) => diags.push(number_diagnostic(
                    e,
                    &f.text,
                    &format!("'{}' at {nm} nm", spec.name),
                    f.at,
                )),
            }
        }
    }
    spectra
}

/// Long: the header holds wavelengths, every following row is `name, value, value, ...`.
fn parse_long(
    header: &Record,
    rows: impl Iterator<Item = Record>,
    decimal_comma: bool,
    diags: &mut Vec<Diagnostic>,
) -> Vec<RawSpectrum> {
    let mut wavelengths: Vec<Option<(f64, Pos)>> = Vec::new();
    for f in &header.fields[1..] {
        let nm = parse_wavelength_label(&f.text);
        if nm.is_none() {
            let shown: String = f.text.chars().take(40).collect();
            diags.push(
                Diagnostic::error(format!(
                    "column header '{shown}' is not a wavelength (a long CSV has wavelengths in nm as headers)"
                ))
                .at(f.at.line, f.at.col),
            );
        }
        wavelengths.push(nm.map(|nm| (nm, f.at)));
    }
    let width = header.fields.len();
    let mut out = Vec::new();
    for r in rows {
        if too_many(diags, r.line) {
            break;
        }
        if r.fields.len() != width {
            diags.push(ragged(&r, width));
            continue;
        }
        let name = &r.fields[0];
        let mut spec = RawSpectrum {
            name: name.text.clone(),
            name_at: name.at,
            samples: Vec::new(),
        };
        for (wl, f) in wavelengths.iter().zip(&r.fields[1..]) {
            let Some((nm, nm_at)) = *wl else { continue };
            match parse_number(&f.text, decimal_comma) {
                Ok(value) => spec.samples.push(RawSample {
                    nm,
                    nm_at,
                    value,
                    value_at: f.at,
                }),
                Err(e) => diags.push(number_diagnostic(
                    e,
                    &f.text,
                    &format!("'{}' at {nm} nm", spec.name),
                    f.at,
                )),
            }
        }
        out.push(spec);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn split(t: &str, d: Delimiter) -> Vec<Vec<String>> {
        let mut diags = Vec::new();
        let r = split_records(t, d, &mut diags);
        assert!(diags.is_empty(), "{diags:?}");
        r.into_iter()
            .map(|r| r.fields.into_iter().map(|f| f.text).collect())
            .collect()
    }

    #[test]
    fn quoted_fields_and_line_endings() {
        let r = split(
            "nm,\"a, \"\"b\"\"\",c\r\n400,1,2\r\n\r\n# note\n405,3,4,\n",
            Delimiter::Comma,
        );
        assert_eq!(
            r,
            vec![
                vec!["nm", "a, \"b\"", "c"],
                vec!["400", "1", "2"],
                vec!["405", "3", "4"]
            ]
        );
    }

    #[test]
    fn columns_are_located() {
        let mut diags = Vec::new();
        let r = split_records("nm; x\n400;  0,5\n", Delimiter::Semicolon, &mut diags);
        assert_eq!(r[1].fields[1].at, Pos::new(2, 2));
        assert_eq!(r[0].fields[1].at, Pos::new(1, 2));
    }

    #[test]
    fn whitespace_separated() {
        let r = split("  nm   a\tb\n400 1 2\n", Delimiter::Whitespace);
        assert_eq!(r, vec![vec!["nm", "a", "b"], vec!["400", "1", "2"]]);
    }

    #[test]
    fn unterminated_quote_is_reported() {
        let mut diags = Vec::new();
        split_records("nm,\"abc\n400,1\n", Delimiter::Comma, &mut diags);
        assert_eq!(diags.len(), 1);
        assert_eq!((diags[0].line, diags[0].column), (Some(1), Some(2)));
    }

    #[test]
    fn a_line_of_only_commas_is_one_error_not_an_allocation_per_comma() {
        let text = ",".repeat(3 * MAX_FIELDS_PER_RECORD);
        let mut diags = Vec::new();
        let r = split_records(&text, Delimiter::Comma, &mut diags);
        assert!(r.is_empty());
        assert_eq!(diags.len(), 1);
        assert!(
            diags[0].message.contains("more than 100000 fields"),
            "{diags:?}"
        );
    }

    #[test]
    fn sniffs_delimiters() {
        assert_eq!(sniff_delimiter("nm;a;b\n"), Delimiter::Semicolon);
        assert_eq!(sniff_delimiter("# x;y\nnm,a,b\n"), Delimiter::Comma);
        assert_eq!(sniff_delimiter("nm\ta\n"), Delimiter::Tab);
        assert_eq!(sniff_delimiter("nm a\n"), Delimiter::Whitespace);
        assert_eq!(sniff_delimiter("\"a;b\",c\n"), Delimiter::Comma);
    }
}
