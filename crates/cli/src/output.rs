//! Writing outputs and printing file-provided text: thin wrappers over `sharp-io`, the one
//! atomic writer of the workspace.
//!
//! Every command that writes calls, in this order:
//!
//! 1. [`check_outputs`] with all its outputs and all its input paths, before any work, so an
//!    output that is an input (same path, hard link, symlink, containing directory) is refused
//!    with the input untouched;
//! 2. for long jobs, [`check_writable`] on each output, so the job fails before it computes;
//! 3. [`write_atomic`] (bytes) or [`write_atomic_with`] (streaming callback) for each output.

use anyhow::Result;
use std::path::Path;

/// Writes to standard output like `print!`, but a failed write (a full disk, a closed
/// descriptor) is an error naming standard output, returned with `?` from the caller, instead
/// of a panic. A reader that went away ends the process through SIGPIPE (see `main`).
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::output::write_stdout(format_args!($($arg)*), false)?
    };
}

/// [`out!`] with a newline, like `println!`.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::output::write_stdout(format_args!($($arg)*), true)?
    };
}

/// What [`out!`] and [`outln!`] call: writes `args` (and a newline) to locked standard output
/// and flushes it.
pub fn write_stdout(args: std::fmt::Arguments<'_>, newline: bool) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    out.write_fmt(args)
        .and_then(|()| {
            if newline {
                out.write_all(b"\n")
            } else {
                Ok(())
            }
        })
        .and_then(|()| out.flush())
        .map_err(|e| anyhow::anyhow!("standard output: {e}"))
}

pub use sharp_io::escape_for_terminal;

/// Writes `bytes` to `path` atomically with [`sharp_io::write_atomic`]: an exclusive,
/// unpredictably named temporary beside the target, fsync, rename, fsync of the directory;
/// anything but a regular file (or a symlink to one, replaced as a link) is refused.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    Ok(sharp_io::write_atomic(path, bytes)?)
}

/// Streams an output into `path` atomically ([`sharp_io::write_atomic_with`]): the callback
/// writes into a buffered, seekable writer on the temporary file.
pub fn write_atomic_with<F>(path: &Path, write: F) -> Result<()>
where
    F: FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
{
    Ok(sharp_io::write_atomic_with(path, write)?)
}

/// Refuses outputs that are inputs ([`sharp_io::check_outputs`]). Inputs that are not files
/// (library names) are compared by path only, which never refuses a real output.
pub fn check_outputs<O: AsRef<Path>, I: AsRef<Path>>(outputs: &[O], inputs: &[I]) -> Result<()> {
    Ok(sharp_io::check_outputs(outputs, inputs)?)
}

/// Checks that `path` could be written ([`sharp_io::check_writable`]).
pub fn check_writable(path: &Path) -> Result<()> {
    Ok(sharp_io::check_writable(path)?)
}

/// Parses `--exposure`: a finite number of stops in -64..=64 (2^64 already turns the faintest
/// f32 pixel white).
pub fn parse_exposure(s: &str) -> std::result::Result<f32, String> {
    let v: f32 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number of stops"))?;
    if v.is_finite() && v.abs() <= 64.0 {
        Ok(v)
    } else {
        Err(format!("{s} stops: expected a finite number in -64..=64"))
    }
}

/// The message of `e` and of each cause not already quoted in it, joined by `: ` (a library
/// error often repeats its source's text, which `{:#}` would print twice), with control
/// characters escaped as in [`escape_lines`].
pub fn error_text(e: &anyhow::Error) -> String {
    let mut text = e.to_string();
    for cause in e.chain().skip(1) {
        let c = cause.to_string();
        if !text.contains(&c) {
            text.push_str(": ");
            text.push_str(&c);
        }
    }
    escape_lines(&text)
}

/// Prints a warning to standard error in the one format every command uses; control
/// characters in the message are escaped (messages quote names from files).
pub fn warn(message: impl std::fmt::Display) {
    eprintln!("warning: {}", escape_lines(&message.to_string()));
}

/// `text` with every line passed through [`escape_for_terminal`] (newlines kept): for
/// multi-line output that quotes strings from files (`sharp inspect`, error tables).
pub fn escape_lines(text: &str) -> String {
    let lines: Vec<_> = text.split('\n').map(escape_for_terminal).collect();
    lines.join("\n")
}
