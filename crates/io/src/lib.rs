//! File input and output for a build pipeline that runs unattended on assets from many people:
//! every output is written as if an attacker chose its name and path, and every input is read
//! as if an attacker chose its size.
//!
//! One idea per module:
//!
//! - [`atomic`]: **the** writer of the workspace. [`write_atomic`] (bytes) and
//!   [`write_atomic_with`] (a streaming callback, for large EXR/PNG outputs) create a
//!   temporary file *exclusively* (`O_CREAT | O_EXCL`, so a planted symlink is never followed)
//!   under an unpredictable name `.NAME.sharp-tmp-PID-RANDOM` in the target's directory, write
//!   it, `fsync` it, rename it over the target and `fsync` the directory. They refuse to
//!   replace anything that is not a regular file (directories, FIFOs, devices, sockets,
//!   dangling symlinks), and remove stale temporaries of dead processes beside the target.
//!   [`check_writable`] is the cheap precheck a long job runs before it starts.
//! - [`bounded`]: [`read_bounded`] reads a regular file of at most a per-kind limit
//!   ([`InputKind`]), refusing devices, FIFOs and oversize files *before* reading; the limit
//!   is raised with the environment variable [`LIMIT_ENV`] (`SHARP_MAX_INPUT_BYTES`).
//!   [`BoundedReader`] checks a magic prefix before reading the rest.
//! - [`same_file`]: [`check_outputs`] refuses, before any work starts, an output that is an
//!   input (same path, same canonical path, same device and inode through a hard link or a
//!   symlink) or an output directory that contains an input.
//! - [`terminal`]: [`escape_for_terminal`], for printing strings that came from files.
//!
//! Every error is an [`Error`] whose message names the file and the problem.
//!
//! ```
//! use sharp_io::{InputKind, check_outputs, read_bounded, write_atomic};
//! # fn main() -> Result<(), sharp_io::Error> {
//! let dir = tempfile::tempdir().unwrap();
//! let input = dir.path().join("in.csv");
//! let output = dir.path().join("out.csv");
//! write_atomic(&input, b"nm,a\n400,0.5\n")?;
//! // At the start of a command: no output may be one of the inputs.
//! check_outputs(&[&output], &[&input])?;
//! assert!(check_outputs(&[&input], &[&input]).is_err());
//! let bytes = read_bounded(&input, InputKind::Spectra)?;
//! write_atomic(&output, &bytes)?;
//! assert_eq!(std::fs::read(&output).unwrap(), bytes);
//! // Devices are neither read nor replaced.
//! assert!(read_bounded("/dev/zero".as_ref(), InputKind::Spectra).is_err());
//! # Ok(()) }
//! ```

pub mod atomic;
pub mod bounded;
mod error;
pub mod same_file;
pub mod terminal;

pub use atomic::{check_writable, remove_stale_temporaries, write_atomic, write_atomic_with};
pub use bounded::{BoundedReader, InputKind, LIMIT_ENV, read_bounded, read_to_string_bounded};
pub use error::{Error, ErrorKind};
pub use same_file::check_outputs;
pub use terminal::escape_for_terminal;
