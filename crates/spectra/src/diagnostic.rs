//! Diagnostics: one problem found in an input, with where it is and how bad it is.

use std::fmt;
use std::path::PathBuf;

/// How bad a [`Diagnostic`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Severity {
    /// The input was used, but something was assumed or repaired (and the message says what).
    Warning,
    /// The input cannot be used; no output is written.
    Error,
}

impl fmt::Display for Severity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Severity::Warning => "warning",
            Severity::Error => "error",
        })
    }
}

/// One problem in an input file, in the compiler-like form `file:line:col: error: message`.
///
/// `line` and `column` are 1-based; `column` counts characters (not bytes) from the start of
/// the line. Either may be absent when the problem is not tied to one place (for example, a
/// spectrum that does not cover the target grid is reported at the line of its name, without a
/// column; an empty file has no line).
///
/// ```
/// use sharp_spectra::{Diagnostic, Severity};
/// let d = Diagnostic::error("non-numeric cell 'abc'").at(3, 7).in_file("a.csv");
/// assert_eq!(d.to_string(), "a.csv:3:7: error: non-numeric cell 'abc'");
/// assert_eq!(d.severity, Severity::Error);
/// ```
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Diagnostic {
    /// Warning or error.
    pub severity: Severity,
    /// The input file, when known.
    pub file: Option<PathBuf>,
    /// 1-based line number, when the problem has one.
    pub line: Option<usize>,
    /// 1-based column (in characters), when the problem has one.
    pub column: Option<usize>,
    /// What is wrong, in words a user can act on.
    pub message: String,
}

impl Diagnostic {
    /// An error with no location yet.
    pub fn error(message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Error,
            file: None,
            line: None,
            column: None,
            message: message.into(),
        }
    }

    /// A warning with no location yet.
    pub fn warning(message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(message)
        }
    }

    /// The same diagnostic located at `line`, `column` (both 1-based).
    pub fn at(mut self, line: usize, column: usize) -> Self {
        self.line = Some(line);
        self.column = Some(column);
        self
    }

    /// The same diagnostic located at `line` (1-based), with no column.
    pub fn at_line(mut self, line: usize) -> Self {
        self.line = Some(line);
        self.column = None;
        self
    }

    /// The same diagnostic in `file` (keeps an existing file).
    pub fn in_file(mut self, file: impl Into<PathBuf>) -> Self {
        if self.file.is_none() {
            self.file = Some(file.into());
        }
        self
    }

    /// True for [`Severity::Error`].
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// The same diagnostic as an error (how `--strict` treats every warning).
    pub fn into_error(mut self) -> Self {
        self.severity = Severity::Error;
        self
    }
}

impl fmt::Display for Diagnostic {
    /// `file:line:col: severity: message`, leaving out the parts that are unknown.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // One line per diagnostic: a control character (a newline) in a file name or in a
        // name quoted from a file is escaped, so it cannot start a line of its own.
        let mut prefix = String::new();
        if let Some(file) = &self.file {
            prefix.push_str(&sharp_io::escape_for_terminal(&file.display().to_string()));
        }
        if let Some(line) = self.line {
            if !prefix.is_empty() || self.file.is_some() {
                prefix.push(':');
            }
            prefix.push_str(&line.to_string());
            if let Some(col) = self.column {
                prefix.push(':');
                prefix.push_str(&col.to_string());
            }
        }
        let message = sharp_io::escape_for_terminal(&self.message);
        if prefix.is_empty() {
            write!(f, "{}: {message}", self.severity)
        } else {
            write!(f, "{prefix}: {}: {message}", self.severity)
        }
    }
}

/// Several diagnostics, displayed one per line (the error type of ingest and load).
pub(crate) fn join(diags: &[Diagnostic]) -> String {
    diags
        .iter()
        .map(|d| d.to_string())
        .collect::<Vec<_>>()
        .join("\n")
}

/// Drops repeated diagnostics (same place, same message), keeping the first of each.
///
/// A wide CSV shares its wavelength column between all its spectra, so a bad wavelength
/// would otherwise be reported once per column.
pub(crate) fn dedup(diags: Vec<Diagnostic>) -> Vec<Diagnostic> {
    let mut seen = std::collections::HashSet::new();
    diags
        .into_iter()
        .filter(|d| seen.insert(d.clone()))
        .collect()
}
