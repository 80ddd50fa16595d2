//! The one error type: a path, what kind of problem, and a message naming it.

use std::fmt;
use std::path::{Path, PathBuf};

/// What went wrong, for callers that react differently (tests, exit codes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// The path exists but is not a regular file (directory, FIFO, device, socket, dangling
    /// or non-file symlink): it is neither read nor replaced.
    NotRegularFile,
    /// An input is larger than its limit.
    TooLarge,
    /// An output is one of the inputs (or a directory containing one).
    SameFile,
    /// The operating system refused (permissions, missing directory, disk full, ...).
    Os,
    /// The path has no file name (`/`, `..`, empty).
    InvalidPath,
    /// The file's bytes are not what was expected (not UTF-8 where text is needed).
    InvalidData,
}

/// An I/O failure, naming the file and the problem. `Display` prints `PATH: problem`.
#[derive(Debug)]
pub struct Error {
    path: PathBuf,
    kind: ErrorKind,
    message: String,
    source: Option<std::io::Error>,
}

impl Error {
    pub(crate) fn new(path: &Path, kind: ErrorKind, message: impl Into<String>) -> Error {
        Error {
            path: path.to_path_buf(),
            kind,
            message: message.into(),
            source: None,
        }
    }

    pub(crate) fn os(path: &Path, what: &str, e: std::io::Error) -> Error {
        Error {
            path: path.to_path_buf(),
            kind: ErrorKind::Os,
            message: format!("{what}: {e}"),
            source: Some(e),
        }
    }

    /// The file the error is about.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The kind of problem.
    pub fn kind(&self) -> ErrorKind {
        self.kind
    }

    /// The problem without the path.
    pub fn message(&self) -> &str {
        &self.message
    }

    /// The operating-system error behind an [`ErrorKind::Os`] error.
    pub fn os_error(&self) -> Option<&std::io::Error> {
        self.source.as_ref()
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {}",
            crate::escape_for_terminal(&self.path.to_string_lossy()),
            self.message
        )
    }
}

// The OS error is already part of the message; not chaining it as a `source` keeps `{:#}`
// (anyhow) from printing it twice.
impl std::error::Error for Error {}

impl From<Error> for std::io::Error {
    fn from(e: Error) -> std::io::Error {
        let kind = match (&e.source, e.kind) {
            (Some(s), _) => s.kind(),
            (None, ErrorKind::NotRegularFile | ErrorKind::SameFile | ErrorKind::InvalidPath) => {
                std::io::ErrorKind::InvalidInput
            }
            (None, ErrorKind::TooLarge) => std::io::ErrorKind::FileTooLarge,
            (None, _) => std::io::ErrorKind::InvalidData,
        };
        std::io::Error::new(kind, e.to_string())
    }
}
