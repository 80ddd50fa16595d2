//! Refusing an output that would destroy an input, before any work starts.

use crate::error::{Error, ErrorKind};
use std::path::{Path, PathBuf};

/// Errors if any output is one of the inputs, so that `sharp spectra import a.csv --out a.csv`
/// fails at once with the input untouched. An output and an input are the same when they have
///
/// - the same path (made absolute, `.` components removed),
/// - the same canonical path (symlinks and `..` resolved), or
/// - the same device and inode (a hard link, or a symlink to the input);
///
/// and an output that is an existing **directory** must not contain an input (directory
/// outputs are filled with files whose names are not known yet). Two outputs that are the same
/// file are refused too. Inputs that do not exist (library names such as `D65`) only compare
/// by path. Call this at the start of every command that writes, with every output path and
/// every input path.
///
/// ```
/// # fn main() {
/// let dir = tempfile::tempdir().unwrap();
/// let a = dir.path().join("a.csv");
/// std::fs::write(&a, "x").unwrap();
/// let b = dir.path().join("b.csv");
/// assert!(sharp_io::check_outputs(&[&b], &[&a]).is_ok());
/// let err = sharp_io::check_outputs(&[&a], &[&a]).unwrap_err();
/// assert!(err.to_string().contains("is also an input"));
/// // The directory holding an input is not a valid output directory.
/// assert!(sharp_io::check_outputs(&[dir.path()], &[&a]).is_err());
/// # }
/// ```
pub fn check_outputs<O: AsRef<Path>, I: AsRef<Path>>(
    outputs: &[O],
    inputs: &[I],
) -> Result<(), Error> {
    let inputs: Vec<Resolved> = inputs.iter().map(|p| Resolved::new(p.as_ref())).collect();
    let outputs: Vec<Resolved> = outputs.iter().map(|p| Resolved::new(p.as_ref())).collect();
    for (k, o) in outputs.iter().enumerate() {
        for i in &inputs {
            if let Some(how) = o.same_as(i) {
                return Err(Error::new(
                    &o.path,
                    ErrorKind::SameFile,
                    format!(
                        "is also an input ({}{how}); writing it would destroy the input, choose another output",
                        crate::escape_for_terminal(&i.path.to_string_lossy())
                    ),
                ));
            }
            if o.is_dir
                && let (Some(od), Some(ic)) = (&o.canonical, &i.canonical)
                && ic.starts_with(od)
            {
                return Err(Error::new(
                    &o.path,
                    ErrorKind::SameFile,
                    format!(
                        "output directory contains the input {}; choose another output directory",
                        crate::escape_for_terminal(&i.path.to_string_lossy())
                    ),
                ));
            }
        }
        for other in &outputs[..k] {
            if let Some(how) = o.same_as(other) {
                return Err(Error::new(
                    &o.path,
                    ErrorKind::SameFile,
                    format!(
                        "is named twice as an output (also as {}{how})",
                        crate::escape_for_terminal(&other.path.to_string_lossy())
                    ),
                ));
            }
        }
    }
    Ok(())
}

struct Resolved {
    path: PathBuf,
    absolute: Option<PathBuf>,
    /// Canonical path of the file, or of its parent joined with its name when the file does
    /// not exist yet.
    canonical: Option<PathBuf>,
    dev_ino: Option<(u64, u64)>,
    is_dir: bool,
}

impl Resolved {
    fn new(p: &Path) -> Resolved {
        let meta = std::fs::metadata(p).ok();
        let canonical = std::fs::canonicalize(p).ok().or_else(|| {
            let name = p.file_name()?;
            let parent = match p.parent() {
                Some(d) if !d.as_os_str().is_empty() => d,
                _ => Path::new("."),
            };
            Some(std::fs::canonicalize(parent).ok()?.join(name))
        });
        Resolved {
            path: p.to_path_buf(),
            absolute: std::path::absolute(p).ok(),
            canonical,
            dev_ino: meta.as_ref().and_then(dev_ino),
            is_dir: meta.as_ref().is_some_and(|m| m.is_dir()),
        }
    }

    /// How `self` and `other` are the same file, if they are.
    fn same_as(&self, other: &Resolved) -> Option<&'static str> {
        if self.path == other.path || (self.absolute.is_some() && self.absolute == other.absolute) {
            return Some("");
        }
        if self.canonical.is_some() && self.canonical == other.canonical {
            return Some(", through a symbolic link or '..'");
        }
        if self.dev_ino.is_some() && self.dev_ino == other.dev_ino {
            return Some(", the same file through a hard link");
        }
        None
    }
}

#[cfg(unix)]
fn dev_ino(m: &std::fs::Metadata) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    Some((m.dev(), m.ino()))
}

#[cfg(not(unix))]
fn dev_ino(_: &std::fs::Metadata) -> Option<(u64, u64)> {
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(unix)]
    #[test]
    fn hard_links_symlinks_and_dot_paths_are_the_same_file() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.csv");
        std::fs::write(&a, "x").unwrap();
        let hard = dir.path().join("hard.csv");
        std::fs::hard_link(&a, &hard).unwrap();
        let soft = dir.path().join("soft.csv");
        std::os::unix::fs::symlink(&a, &soft).unwrap();
        let dotted = dir.path().join(".").join("a.csv");
        let sub = dir.path().join("sub");
        std::fs::create_dir(&sub).unwrap();
        let up = sub.join("..").join("a.csv");
        for o in [&hard, &soft, &dotted, &up] {
            let e = check_outputs(&[o], &[&a]).unwrap_err();
            assert_eq!(e.kind(), ErrorKind::SameFile, "{}", o.display());
        }
        assert!(check_outputs(&[&sub], &[&a]).is_ok());
        assert!(check_outputs(&[&dir.path().join("new.csv")], &[&a]).is_ok());
        let b = dir.path().join("b.csv");
        assert!(check_outputs(&[&b, &b], &[&a]).is_err());
    }
}
