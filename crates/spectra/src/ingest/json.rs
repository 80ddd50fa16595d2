//! JSON spectra. Schema (also in `docs/INGEST.md`):
//!
//! ```json
//! {"spectra": [{"name": "red tile", "kind": "reflectance",
//!               "wavelengths_nm": [400, 410, 420], "values": [0.05, 0.06, 0.08]}]}
//! ```
//!
//! or a single spectrum object, or a bare array of spectrum objects. `kind` is optional
//! (`"reflectance"` or `"illuminant"`); when given it must match what was asked for. Unknown
//! keys are reported as warnings (a misspelt `"value"` would otherwise vanish silently).
//!
//! The parser is a small hand-written one rather than `serde_json`, because every number's
//! line and column must survive into the diagnostics ("line 12, column 30: negative value"),
//! which `serde_json::Value` does not keep. It accepts exactly RFC 8259 JSON, plus the
//! non-standard `NaN` / `Infinity` that Python's `json.dumps` writes, so that those are
//! reported as "not finite" rather than as a syntax error.

use super::{Pos, RawSample, RawSpectrum};
use crate::{Diagnostic, SpectrumKind};

/// Nesting deeper than this is rejected (instead of overflowing the stack).
const MAX_DEPTH: usize = 64;

#[derive(Debug)]
enum Value {
    Null,
    Bool,
    /// A number, or `None` for NaN / Infinity / a literal that overflows.
    Number(Option<f64>),
    String(String),
    Array(Vec<(Value, Pos)>),
    Object(Vec<(String, Pos, Value, Pos)>),
}

impl Value {
    fn type_name(&self) -> &'static str {
        match self {
            Value::Null => "null",
            Value::Bool => "a boolean",
            Value::Number(_) => "a number",
            Value::String(_) => "a string",
            Value::Array(_) => "an array",
            Value::Object(_) => "an object",
        }
    }
}

struct Parser<'a> {
    chars: Vec<char>,
    i: usize,
    line: usize,
    col: usize,
    _text: &'a str,
}

type PResult<T> = Result<T, Diagnostic>;

impl<'a> Parser<'a> {
    fn new(text: &'a str) -> Self {
        Parser {
            chars: text.chars().collect(),
            i: 0,
            line: 1,
            col: 1,
            _text: text,
        }
    }

    fn pos(&self) -> Pos {
        Pos::new(self.line, self.col)
    }

    fn peek(&self) -> Option<char> {
        self.chars.get(self.i).copied()
    }

    fn bump(&mut self) -> Option<char> {
        let c = self.peek()?;
        self.i += 1;
        if c == '\n' {
            self.line += 1;
            self.col = 1;
        } else {
            self.col += 1;
        }
        Some(c)
    }

    fn err(&self, msg: impl Into<String>) -> Diagnostic {
        Diagnostic::error(format!("JSON syntax: {}", msg.into())).at(self.line, self.col)
    }

    fn ws(&mut self) {
        while matches!(self.peek(), Some(' ' | '\t' | '\n' | '\r')) {
            self.bump();
        }
    }

    fn found(&self) -> String {
        match self.peek() {
            Some(c) => format!("'{c}'"),
            None => "end of file".into(),
        }
    }

    fn value(&mut self, depth: usize) -> PResult<(Value, Pos)> {
        self.ws();
        let at = self.pos();
        if depth > MAX_DEPTH {
            return Err(self.err(format!("nesting deeper than {MAX_DEPTH} levels")));
        }
        let v = match self.peek() {
            Some('{') => self.object(depth)?,
            Some('[') => self.array(depth)?,
            Some('"') => Value::String(self.string()?),
            Some('t') => self.literal("true", Value::Bool)?,
            Some('f') => self.literal("false", Value::Bool)?,
            Some('n') => self.literal("null", Value::Null)?,
            Some('N') => self.literal("NaN", Value::Number(None))?,
            Some('I') => self.literal("Infinity", Value::Number(None))?,
            Some(c) if c == '-' || c.is_ascii_digit() => self.number()?,
            _ => return Err(self.err(format!("expected a value, found {}", self.found()))),
        };
        Ok((v, at))
    }

    fn literal(&mut self, word: &str, v: Value) -> PResult<Value> {
        for expected in word.chars() {
            if self.peek() != Some(expected) {
                return Err(self.err(format!("expected '{word}', found {}", self.found())));
            }
            self.bump();
        }
        Ok(v)
    }

    fn number(&mut self) -> PResult<Value> {
        let mut s = String::new();
        if self.peek() == Some('-') {
            s.push('-');
            self.bump();
            if self.peek() == Some('I') {
                return self.literal("Infinity", Value::Number(None));
            }
        }
        while let Some(c) = self.peek() {
            if c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '+' | '-') {
                s.push(c);
                self.bump();
            } else {
                break;
            }
        }
        if !valid_json_number(&s) {
            return Err(self.err(format!("'{s}' is not a JSON number")));
        }
        let v: f64 = s
            .parse()
            .map_err(|_| self.err(format!("'{s}' is not a number")))?;
        Ok(Value::Number(if v.is_finite() { Some(v) } else { None }))
    }

    fn string(&mut self) -> PResult<String> {
        let start = self.pos();
        self.bump(); // opening quote
        let mut s = String::new();
        loop {
            match self.bump() {
                None => {
                    return Err(Diagnostic::error("JSON syntax: unterminated string")
                        .at(start.line, start.col));
                }
                Some('"') => return Ok(s),
                Some('\\') => match self.bump() {
                    Some('"') => s.push('"'),
                    Some('\\') => s.push('\\'),
                    Some('/') => s.push('/'),
                    Some('b') => s.push('\u{8}'),
                    Some('f') => s.push('\u{c}'),
                    Some('n') => s.push('\n'),
                    Some('r') => s.push('\r'),
                    Some('t') => s.push('\t'),
                    Some('u') => {
                        let mut code = 0u32;
                        for _ in 0..4 {
                            let d = self.bump().and_then(|c| c.to_digit(16));
                            match d {
                                Some(d) => code = code * 16 + d,
                                None => {
                                    return Err(
                                        self.err("bad \\u escape: four hex digits expected")
                                    );
                                }
                            }
                        }
                        // Surrogate pairs are joined; a lone half is an error (no text is
                        // changed silently, and a lone surrogate is not a character).
                        if (0xD800..0xDC00).contains(&code) && self.peek() == Some('\\') {
                            let save = (self.i, self.line, self.col);
                            self.bump();
                            if self.bump() == Some('u') {
                                let mut lo = 0u32;
                                let mut ok = true;
                                for _ in 0..4 {
                                    match self.bump().and_then(|c| c.to_digit(16)) {
                                        Some(d) => lo = lo * 16 + d,
                                        None => ok = false,
                                    }
                                }
                                if ok && (0xDC00..0xE000).contains(&lo) {
                                    code = 0x10000 + ((code - 0xD800) << 10) + (lo - 0xDC00);
                                } else {
                                    (self.i, self.line, self.col) = save;
                                }
                            } else {
                                (self.i, self.line, self.col) = save;
                            }
                        }
                        match char::from_u32(code) {
                            Some(c) => s.push(c),
                            None => {
                                return Err(self.err(format!(
                                    "\\u{code:04x} is a lone UTF-16 surrogate, not a character"
                                )));
                            }
                        }
                    }
                    _ => return Err(self.err("bad escape in string")),
                },
                Some(c) if (c as u32) < 0x20 => return Err(self.err("control character in string")),
                Some(c) => s.push(c),
            }
        }
    }

    fn array(&mut self, depth: usize) -> PResult<Value> {
        self.bump();
        let mut items = Vec::new();
        self.ws();
        if self.peek() == Some(']') {
            self.bump();
            return Ok(Value::Array(items));
        }
        loop {
            items.push(self.value(depth + 1)?);
            self.ws();
            match self.peek() {
                Some(',') => {
                    self.bump();
                }
                Some(']') => {
                    self.bump();
                    return Ok(Value::Array(items));
                }
                _ => {
                    return Err(self.err(format!(
                        "expected ',' or ']' in array, found {}",
                        self.found()
                    )));
                }
            }
        }
    }

    fn object(&mut self, depth: usize) -> PResult<Value> {
        self.bump();
        let mut members = Vec::new();
        // Where each key was first seen: a repeated key is an error, not "the last one wins"
        // (which would silently drop a spectrum or its values).
        let mut seen: std::collections::HashMap<String, Pos> = std::collections::HashMap::new();
        self.ws();
        if self.peek() == Some('}') {
            self.bump();
            return Ok(Value::Object(members));
        }
        loop {
            self.ws();
            let key_at = self.pos();
            if self.peek() != Some('"') {
                return Err(self.err(format!("expected a quoted key, found {}", self.found())));
            }
            let key = self.string()?;
            if let Some(first) = seen.get(&key) {
                let shown: String = key.chars().take(40).collect();
                return Err(Diagnostic::error(format!(
                    "duplicate key \"{}\" in one object (first at line {}, column {}); JSON keys must be unique",
                    shown.escape_debug(),
                    first.line,
                    first.col
                ))
                .at(key_at.line, key_at.col));
            }
            seen.insert(key.clone(), key_at);
            self.ws();
            if self.peek() != Some(':') {
                return Err(self.err(format!(
                    "expected ':' after key \"{key}\", found {}",
                    self.found()
                )));
            }
            self.bump();
            let (v, at) = self.value(depth + 1)?;
            members.push((key, key_at, v, at));
            self.ws();
            match self.peek() {
                Some(',') => {
                    self.bump();
                }
                Some('}') => {
                    self.bump();
                    return Ok(Value::Object(members));
                }
                _ => {
                    return Err(self.err(format!(
                        "expected ',' or '}}' in object, found {}",
                        self.found()
                    )));
                }
            }
        }
    }
}

/// RFC 8259 number grammar: `-? (0 | [1-9][0-9]*) (. [0-9]+)? ([eE] [+-]? [0-9]+)?`.
fn valid_json_number(s: &str) -> bool {
    let b = s.as_bytes();
    let mut i = 0;
    let digits = |i: &mut usize| {
        let st = *i;
        while *i < b.len() && b[*i].is_ascii_digit() {
            *i += 1;
        }
        *i - st
    };
    if i < b.len() && b[i] == b'-' {
        i += 1;
    }
    if i < b.len() && b[i] == b'0' {
        i += 1;
    } else if digits(&mut i) == 0 {
        return false;
    }
    if i < b.len() && b[i] == b'.' {
        i += 1;
        if digits(&mut i) == 0 {
            return false;
        }
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        i += 1;
        if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
            i += 1;
        }
        if digits(&mut i) == 0 {
            return false;
        }
    }
    i == b.len()
}

fn at(d: Diagnostic, p: Pos) -> Diagnostic {
    d.at(p.line, p.col)
}

/// Parses JSON text into raw spectra; `kind` is what the caller asked for.
pub(crate) fn parse(
    text: &str,
    kind: SpectrumKind,
    diags: &mut Vec<Diagnostic>,
) -> Vec<RawSpectrum> {
    let mut p = Parser::new(text);
    let (root, root_at) = match p.value(0) {
        Ok(v) => v,
        Err(d) => {
            diags.push(d);
            return Vec::new();
        }
    };
    p.ws();
    if p.peek().is_some() {
        diags.push(p.err(format!(
            "unexpected {} after the end of the document",
            p.found()
        )));
        return Vec::new();
    }
    let items: Vec<(Value, Pos)> = match root {
        Value::Array(items) => items,
        Value::Object(members) if members.iter().any(|m| m.0 == "spectra") => {
            let mut list = None;
            for (key, key_at, v, v_at) in members {
                if key == "spectra" {
                    list = Some((v, v_at));
                } else {
                    diags.push(at(
                        Diagnostic::warning(format!("unknown key \"{key}\" ignored")),
                        key_at,
                    ));
                }
            }
            match list {
                Some((Value::Array(items), _)) => items,
                Some((other, v_at)) => {
                    diags.push(at(
                        Diagnostic::error(format!(
                            "\"spectra\" must be an array, found {}",
                            other.type_name()
                        )),
                        v_at,
                    ));
                    return Vec::new();
                }
                None => Vec::new(),
            }
        }
        obj @ Value::Object(_) => vec![(obj, root_at)],
        other => {
            diags.push(at(
                Diagnostic::error(format!(
                    "expected an object {{\"spectra\": [...]}}, a spectrum object or an array, found {}",
                    other.type_name()
                )),
                root_at,
            ));
            return Vec::new();
        }
    };
    items
        .into_iter()
        .enumerate()
        .filter_map(|(i, (v, v_at))| spectrum(i, v, v_at, kind, diags))
        .collect()
}

fn spectrum(
    index: usize,
    v: Value,
    v_at: Pos,
    kind: SpectrumKind,
    diags: &mut Vec<Diagnostic>,
) -> Option<RawSpectrum> {
    let Value::Object(members) = v else {
        diags.push(at(
            Diagnostic::error(format!(
                "spectra[{index}] must be an object, found {}",
                v.type_name()
            )),
            v_at,
        ));
        return None;
    };
    let mut name: Option<(String, Pos)> = None;
    let mut wls: Option<(Vec<(Value, Pos)>, Pos)> = None;
    let mut vals: Option<(Vec<(Value, Pos)>, Pos)> = None;
    let mut ok = true;
    for (key, key_at, val, val_at) in members {
        match (key.as_str(), val) {
            ("name", Value::String(s)) => name = Some((s, val_at)),
            ("kind", Value::String(s)) => {
                let given = match s.to_ascii_lowercase().as_str() {
                    "reflectance" => Some(SpectrumKind::Reflectance),
                    "illuminant" => Some(SpectrumKind::Illuminant),
                    _ => None,
                };
                match given {
                    None => {
                        diags.push(at(
                            Diagnostic::error(format!(
                                "kind \"{s}\" is neither \"reflectance\" nor \"illuminant\""
                            )),
                            val_at,
                        ));
                        ok = false;
                    }
                    Some(k) if k != kind => {
                        let flag = if k == SpectrumKind::Illuminant {
                            "illuminant"
                        } else {
                            "reflectance"
                        };
                        diags.push(at(
                            Diagnostic::error(format!(
                                "spectrum is marked kind \"{s}\" but {} were asked for (pass --kind {flag})",
                                if kind == SpectrumKind::Illuminant { "illuminants" } else { "reflectances" }
                            )),
                            val_at,
                        ));
                        ok = false;
                    }
                    Some(_) => {}
                }
            }
            ("wavelengths_nm", Value::Array(a)) => wls = Some((a, val_at)),
            ("values", Value::Array(a)) => vals = Some((a, val_at)),
            (k @ ("name" | "kind" | "wavelengths_nm" | "values"), other) => {
                let want = if k == "name" || k == "kind" {
                    "a string"
                } else {
                    "an array of numbers"
                };
                diags.push(at(
                    Diagnostic::error(format!(
                        "\"{k}\" must be {want}, found {}",
                        other.type_name()
                    )),
                    val_at,
                ));
                ok = false;
            }
            (_, _) => diags.push(at(
                Diagnostic::warning(format!("unknown key \"{key}\" ignored")),
                key_at,
            )),
        }
    }
    let missing = |what: &str, diags: &mut Vec<Diagnostic>| {
        diags.push(at(
            Diagnostic::error(format!("spectra[{index}] has no \"{what}\"")),
            v_at,
        ));
    };
    if name.is_none() {
        missing("name", diags);
    }
    if wls.is_none() {
        missing("wavelengths_nm", diags);
    }
    if vals.is_none() {
        missing("values", diags);
    }
    let ((name, name_at), (wls, _), (vals, vals_at)) = (name?, wls?, vals?);
    if wls.len() != vals.len() {
        diags.push(at(
            Diagnostic::error(format!(
                "'{name}': \"values\" has {} entries but \"wavelengths_nm\" has {}",
                vals.len(),
                wls.len()
            )),
            vals_at,
        ));
        return None;
    }
    let mut samples = Vec::with_capacity(wls.len());
    for ((w, w_at), (x, x_at)) in wls.into_iter().zip(vals) {
        let nm = number(w, w_at, &format!("wavelength of '{name}'"), diags);
        let value = number(x, x_at, &format!("value of '{name}'"), diags);
        match (nm, value) {
            (Some(nm), Some(value)) => samples.push(RawSample {
                nm,
                nm_at: w_at,
                value,
                value_at: x_at,
            }),
            _ => ok = false,
        }
    }
    if !ok {
        return None;
    }
    Some(RawSpectrum {
        name,
        name_at,
        samples,
    })
}

fn number(v: Value, p: Pos, what: &str, diags: &mut Vec<Diagnostic>) -> Option<f64> {
    match v {
        Value::Number(Some(x)) => Some(x),
        Value::Number(None) => {
            diags.push(at(
                Diagnostic::error(format!(
                    "{what} is not finite; NaN and infinity are not allowed"
                )),
                p,
            ));
            None
        }
        other => {
            diags.push(at(
                Diagnostic::error(format!(
                    "{what} must be a number, found {}",
                    other.type_name()
                )),
                p,
            ));
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_numbers() {
        for ok in ["0", "-1", "1.5", "1e5", "1E-5", "-0.0e+1"] {
            assert!(valid_json_number(ok), "{ok}");
        }
        for bad in ["01", "1.", ".5", "+1", "1e", "--1", "1-2", ""] {
            assert!(!valid_json_number(bad), "{bad}");
        }
    }

    #[test]
    fn positions_survive() {
        let mut d = Vec::new();
        let s = parse(
            "{\"spectra\": [\n {\"name\": \"a\",\n  \"wavelengths_nm\": [400, 500],\n  \"values\": [0.1, 0.2]}]}",
            SpectrumKind::Reflectance,
            &mut d,
        );
        assert!(d.is_empty(), "{d:?}");
        assert_eq!(s[0].name_at, Pos::new(2, 11));
        assert_eq!(s[0].samples[1].value_at, Pos::new(4, 19));
    }

    #[test]
    fn surrogate_pairs_join_and_lone_halves_are_errors() {
        let doc = |name: &str| {
            format!(
                "{{\"spectra\": [{{\"name\": \"{name}\", \"wavelengths_nm\": [400, 500], \"values\": [0.1, 0.2]}}]}}"
            )
        };
        let mut d = Vec::new();
        let s = parse(&doc("\\ud83c\\udf08"), SpectrumKind::Reflectance, &mut d);
        assert!(d.is_empty(), "{d:?}");
        assert_eq!(s[0].name, "\u{1f308}");
        for lone in ["\\ud800", "\\udc00", "\\ud800x", "\\ud800\\u0041"] {
            let mut d = Vec::new();
            parse(&doc(lone), SpectrumKind::Reflectance, &mut d);
            assert!(
                d.iter()
                    .any(|x| x.message.contains("lone UTF-16 surrogate")),
                "{lone}: {d:?}"
            );
        }
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_crash() {
        let mut d = Vec::new();
        parse(&"[".repeat(100_000), SpectrumKind::Reflectance, &mut d);
        assert!(d[0].message.contains("nesting"));
    }
}
