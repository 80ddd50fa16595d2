//! CGATS.17 text (ANSI CGATS.17, ISO 28178), as written by spectrophotometers (X-Rite
//! i1Profiler, ArgyllCMS `.ti3`, Barbieri, Konica Minolta).
//!
//! ```text
//! CGATS.17
//! ORIGINATOR "i1Profiler"
//! NUMBER_OF_FIELDS 4
//! BEGIN_DATA_FORMAT
//! SAMPLE_ID SAMPLE_NAME SPECTRAL_NM380 SPECTRAL_NM390
//! END_DATA_FORMAT
//! NUMBER_OF_SETS 2
//! BEGIN_DATA
//! 1 "A1" 0.0521 0.0534
//! 2 "A2" 0.1120 0.1187
//! END_DATA
//! ```
//!
//! Spectral fields are recognised as `SPECTRAL_NM380`, `SPECTRAL_NM_380`, `SPECTRAL_380`
//! (ArgyllCMS) or `nm380`, case-insensitive. The name of a sample is its `SAMPLE_NAME`, else
//! its `SAMPLE_ID`, else `sample N`. Other fields (XYZ, Lab, device values) and keywords are
//! read past. `NUMBER_OF_FIELDS` and `NUMBER_OF_SETS`, when present, must match the data:
//! a mismatch means a truncated or hand-edited file. A file may hold several tables; every
//! table with spectral fields contributes spectra. Tokens are separated by whitespace,
//! strings are double-quoted, `#` starts a comment.

use super::{Pos, RawSample, RawSpectrum, number_diagnostic, parse_number, parse_wavelength_label};
use crate::Diagnostic;

#[derive(Debug, Clone)]
struct Token {
    text: String,
    quoted: bool,
    at: Pos,
}

/// Splits one line into tokens; `line` is 1-based.
fn tokens(text: &str, line: usize, diags: &mut Vec<Diagnostic>) -> Vec<Token> {
    let mut out = Vec::new();
    let chars: Vec<char> = text.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        if c == '#' {
            break;
        }
        // Columns count tokens (fields), as a spreadsheet counts columns.
        let at = Pos::new(line, out.len() + 1);
        if c == '"' {
            let mut s = String::new();
            i += 1;
            let mut closed = false;
            while i < chars.len() {
                if chars[i] == '"' {
                    if chars.get(i + 1) == Some(&'"') {
                        s.push('"');
                        i += 2;
                        continue;
                    }
                    closed = true;
                    i += 1;
                    break;
                }
                s.push(chars[i]);
                i += 1;
            }
            if !closed {
                diags.push(Diagnostic::error("unterminated quoted string").at(at.line, at.col));
            }
            out.push(Token {
                text: s,
                quoted: true,
                at,
            });
        } else {
            let st = i;
            while i < chars.len() && !chars[i].is_whitespace() {
                i += 1;
            }
            out.push(Token {
                text: chars[st..i].iter().collect(),
                quoted: false,
                at,
            });
        }
    }
    out
}

fn is_kw(t: &Token, kw: &str) -> bool {
    !t.quoted && t.text.eq_ignore_ascii_case(kw)
}

/// One `BEGIN_DATA_FORMAT ... END_DATA` table.
#[derive(Default)]
struct Table {
    fields: Vec<Token>,
    number_of_fields: Option<(usize, Pos)>,
    number_of_sets: Option<(usize, Pos)>,
    begin_data: Option<Pos>,
    rows: Vec<(usize, Vec<Token>)>,
}

enum State {
    Header,
    Format,
    Data,
}

/// Parses CGATS text into raw spectra, and the `SPECTRAL_NORM` the file declares (ArgyllCMS
/// writes `SPECTRAL_NORM "100"` for percent values).
pub(crate) fn parse(text: &str, diags: &mut Vec<Diagnostic>) -> (Vec<RawSpectrum>, Option<f64>) {
    let mut norm = None;
    let out = parse_tables(text, &mut norm, diags);
    (out, norm)
}

fn parse_tables(
    text: &str,
    norm: &mut Option<f64>,
    diags: &mut Vec<Diagnostic>,
) -> Vec<RawSpectrum> {
    let mut state = State::Header;
    let mut table = Table::default();
    let mut out = Vec::new();
    let mut saw_format = false;
    let mut first_format_line = 1;
    let mut saw_spectral = false;
    for (li, raw_line) in text.lines().enumerate() {
        let line = li + 1;
        let toks = tokens(raw_line, line, diags);
        if toks.is_empty() {
            continue;
        }
        match state {
            State::Header => {
                let kw = &toks[0];
                let count = |diags: &mut Vec<Diagnostic>| -> Option<(usize, Pos)> {
                    match toks.get(1).map(|t| (t.text.trim().parse::<usize>(), t.at)) {
                        Some((Ok(n), at)) => Some((n, at)),
                        _ => {
                            diags.push(
                                Diagnostic::error(format!("{} needs a whole number", kw.text))
                                    .at(kw.at.line, kw.at.col),
                            );
                            None
                        }
                    }
                };
                if is_kw(kw, "SPECTRAL_NORM") {
                    match toks.get(1).map(|t| parse_number(&t.text, false)) {
                        Some(Ok(v)) if v > 0.0 => *norm = Some(v),
                        _ => diags.push(
                            Diagnostic::error("SPECTRAL_NORM needs a positive number")
                                .at(kw.at.line, kw.at.col),
                        ),
                    }
                } else if is_kw(kw, "NUMBER_OF_FIELDS") {
                    table.number_of_fields = count(diags);
                } else if is_kw(kw, "NUMBER_OF_SETS") {
                    table.number_of_sets = count(diags);
                } else if is_kw(kw, "BEGIN_DATA_FORMAT") {
                    if !saw_format {
                        first_format_line = line;
                    }
                    saw_format = true;
                    state = State::Format;
                    let rest: Vec<Token> = toks[1..].to_vec();
                    if let Some(end) = rest.iter().position(|t| is_kw(t, "END_DATA_FORMAT")) {
                        table.fields.extend(rest[..end].iter().cloned());
                        state = State::Header;
                    } else {
                        table.fields.extend(rest);
                    }
                } else if is_kw(kw, "BEGIN_DATA") {
                    if table.fields.is_empty() {
                        diags.push(
                            Diagnostic::error(
                                "BEGIN_DATA before any BEGIN_DATA_FORMAT: the fields are not named",
                            )
                            .at(kw.at.line, kw.at.col),
                        );
                    }
                    table.begin_data = Some(kw.at);
                    state = State::Data;
                } else if is_kw(kw, "END_DATA") || is_kw(kw, "END_DATA_FORMAT") {
                    diags.push(
                        Diagnostic::error(format!("{} without a matching BEGIN", kw.text))
                            .at(kw.at.line, kw.at.col),
                    );
                }
            }
            State::Format => {
                if let Some(end) = toks.iter().position(|t| is_kw(t, "END_DATA_FORMAT")) {
                    table.fields.extend(toks[..end].iter().cloned());
                    state = State::Header;
                } else if toks.iter().any(|t| is_kw(t, "BEGIN_DATA")) {
                    diags.push(
                        Diagnostic::error(
                            "BEGIN_DATA inside BEGIN_DATA_FORMAT: END_DATA_FORMAT is missing",
                        )
                        .at_line(line),
                    );
                    return out;
                } else {
                    table.fields.extend(toks);
                }
            }
            State::Data => {
                if is_kw(&toks[0], "END_DATA") {
                    let t = std::mem::take(&mut table);
                    saw_spectral |= finish_table(t, line, &mut out, diags);
                    state = State::Header;
                } else {
                    table.rows.push((line, toks));
                }
            }
        }
    }
    match state {
        State::Format => {
            diags.push(Diagnostic::error("BEGIN_DATA_FORMAT without END_DATA_FORMAT").at_line(1))
        }
        State::Data => {
            let at = table.begin_data.unwrap_or_default();
            diags.push(
                Diagnostic::error("BEGIN_DATA without END_DATA: the file is truncated")
                    .at(at.line, at.col),
            );
        }
        State::Header => {}
    }
    if !saw_format {
        diags.push(
            Diagnostic::error("no BEGIN_DATA_FORMAT: not a CGATS file with named fields").at(1, 1),
        );
    } else if !saw_spectral && !diags.iter().any(|d| d.is_error()) {
        diags.push(
            Diagnostic::error(
                "no spectral fields (SPECTRAL_NM380, SPECTRAL_380 or nm380 style) in BEGIN_DATA_FORMAT",
            )
            .at_line(first_format_line),
        );
    }
    out
}

/// Turns a finished table into spectra; returns whether it had spectral fields.
fn finish_table(
    t: Table,
    end_line: usize,
    out: &mut Vec<RawSpectrum>,
    diags: &mut Vec<Diagnostic>,
) -> bool {
    if let Some((n, at)) = t.number_of_fields
        && n != t.fields.len()
    {
        diags.push(
            Diagnostic::error(format!(
                "NUMBER_OF_FIELDS is {n} but BEGIN_DATA_FORMAT names {} fields",
                t.fields.len()
            ))
            .at(at.line, at.col),
        );
    }
    if let Some((n, at)) = t.number_of_sets
        && n != t.rows.len()
    {
        diags.push(
            Diagnostic::error(format!(
                "NUMBER_OF_SETS is {n} but the data (up to END_DATA at line {end_line}) has {} sets",
                t.rows.len()
            ))
            .at(at.line, at.col),
        );
    }
    let spectral: Vec<(usize, f64, Pos)> = t
        .fields
        .iter()
        .enumerate()
        .filter_map(|(i, f)| parse_wavelength_label(&f.text).map(|nm| (i, nm, f.at)))
        .collect();
    if spectral.is_empty() {
        return false;
    }
    let find = |name: &str| {
        t.fields
            .iter()
            .position(|f| f.text.eq_ignore_ascii_case(name))
    };
    let name_field = find("SAMPLE_NAME").or_else(|| find("SAMPLE_ID"));
    for (k, (line, row)) in t.rows.iter().enumerate() {
        if row.len() != t.fields.len() {
            let col = row
                .get(t.fields.len())
                .or(row.last())
                .map(|x| x.at.col)
                .unwrap_or(1);
            diags.push(
                Diagnostic::error(format!(
                    "set has {} value(s) but BEGIN_DATA_FORMAT names {} fields (ragged row)",
                    row.len(),
                    t.fields.len()
                ))
                .at(*line, col),
            );
            continue;
        }
        let (name, name_at) = match name_field {
            Some(i) => (row[i].text.clone(), row[i].at),
            None => (format!("sample {}", k + 1), row[0].at),
        };
        let mut spec = RawSpectrum {
            name,
            name_at,
            samples: Vec::new(),
        };
        for &(i, nm, nm_at) in &spectral {
            let tok = &row[i];
            match parse_number(&tok.text, true) {
                Ok(value) => spec.samples.push(RawSample {
                    nm,
                    nm_at,
                    value,
                    value_at: tok.at,
                }),
                Err(e) => diags.push(number_diagnostic(
                    e,
                    &tok.text,
                    &format!("'{}' at {nm} nm", spec.name),
                    tok.at,
                )),
            }
        }
        out.push(spec);
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_a_small_file() {
        let text = "CGATS.17\nORIGINATOR \"x y\"\nNUMBER_OF_FIELDS 4\nBEGIN_DATA_FORMAT\nSAMPLE_ID SAMPLE_NAME SPECTRAL_NM400 SPECTRAL_NM410\nEND_DATA_FORMAT\nNUMBER_OF_SETS 2\nBEGIN_DATA\n1 \"A 1\" 0.1 0.2\n2 \"A 2\" 0.3 0.4\nEND_DATA\n";
        let mut d = Vec::new();
        let (s, _) = parse(text, &mut d);
        assert!(d.is_empty(), "{d:?}");
        assert_eq!(s.len(), 2);
        assert_eq!(s[1].name, "A 2");
        assert_eq!(s[1].samples[1].value, 0.4);
        assert_eq!(s[1].samples[1].value_at, Pos::new(10, 4));
    }

    #[test]
    fn counts_must_match() {
        let text = "CGATS.17\nNUMBER_OF_FIELDS 3\nBEGIN_DATA_FORMAT\nSAMPLE_ID nm400 nm410\nEND_DATA_FORMAT\nNUMBER_OF_SETS 3\nBEGIN_DATA\n1 0.1 0.2\n2 0.3\nEND_DATA\n";
        let mut d = Vec::new();
        parse(text, &mut d);
        let msgs: Vec<String> = d.iter().map(|x| x.to_string()).collect();
        assert!(
            msgs.iter()
                .any(|m| m.starts_with("6:2: error: NUMBER_OF_SETS is 3")),
            "{msgs:?}"
        );
        assert!(
            msgs.iter()
                .any(|m| m.starts_with("9:2: error: set has 2 value(s)")),
            "{msgs:?}"
        );
    }
}
