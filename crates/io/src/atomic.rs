//! The one atomic writer of the workspace.
//!
//! A reader of the target sees the previous file (or none) or the complete new one, whenever
//! the process is killed; and the writer is safe in a directory an attacker can write to:
//!
//! 1. **What may be replaced.** The target must be absent or a regular file. A directory,
//!    FIFO, character or block device (`/dev/null` as root), socket or dangling symlink is
//!    refused with [`ErrorKind::NotRegularFile`] and left alone. A symlink *to a regular
//!    file* is accepted because the user named that path: the link itself is replaced by the
//!    new regular file and **the file it pointed to is not modified** (rename never writes
//!    through a link). The permission bits of a replaced regular file are kept.
//! 2. **The temporary file** is `.NAME.sharp-tmp-PID-RANDOM` in the target's directory (so the
//!    rename never crosses filesystems), `RANDOM` 64 unpredictable bits, created with
//!    `O_CREAT | O_EXCL` (`create_new`): an existing file or a planted symlink at that name
//!    makes the creation fail and another name is tried; nothing is ever opened through a
//!    symlink. It is removed on every error path (and if the write callback panics).
//! 3. **Durability.** The data is `fsync`ed before the rename and the directory after it.
//! 4. **Stale temporaries.** Before writing, temporaries beside the target whose PID is not a
//!    running process (a killed earlier write) are removed, for both the current name and the
//!    legacy `.NAME.tmp-PID` of older versions; see [`remove_stale_temporaries`].
//!
//! ```
//! # fn main() -> Result<(), sharp_io::Error> {
//! use std::io::Write;
//! let dir = tempfile::tempdir().unwrap();
//! let out = dir.path().join("image.bin");
//! // Stream a large output without building it in memory first.
//! sharp_io::write_atomic_with(&out, |w| {
//!     for row in 0..4u8 {
//!         w.write_all(&[row; 16])?;
//!     }
//!     Ok(())
//! })?;
//! assert_eq!(std::fs::metadata(&out).unwrap().len(), 64);
//! # Ok(()) }
//! ```

use crate::bounded::describe_type;
use crate::error::{Error, ErrorKind};
use std::ffi::OsStr;
use std::fs::{File, Metadata, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The marker between the target's name and the PID in a temporary file's name.
pub const TEMP_MARKER: &str = ".sharp-tmp-";

/// Bytes of the target's name kept in the temporary's name, so that `.`, the marker, the PID
/// and the random part fit in the 255-byte name limit of common filesystems.
const MAX_NAME_IN_TEMP: usize = 200;

/// Writes `bytes` to `path` atomically (rules in the [module docs](self)).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Writes the output that `write` produces into `path` atomically (rules in the
/// [module docs](self)). `write` gets a buffered writer on the temporary file (it also
/// implements `Seek`, as some image encoders need); it is not called at all when the target
/// is refused. An error from `write` leaves the target untouched and removes the temporary.
pub fn write_atomic_with<F>(path: &Path, write: F) -> Result<(), Error>
where
    F: FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
{
    let (dir, name) = split(path)?;
    let existing = check_target(path)?;
    remove_stale_temporaries(path);
    let (file, tmp) = create_temporary(&dir, name)?;
    let mut guard = TempGuard(Some(tmp.clone()));
    if let Some(meta) = &existing {
        // Keep the mode of the file being replaced (best effort: the owner may differ).
        let _ = file.set_permissions(meta.permissions());
    }
    let mut w = BufWriter::with_capacity(1 << 16, file);
    write(&mut w).map_err(|e| Error::os(path, "write failed", e))?;
    let file = w
        .into_inner()
        .map_err(|e| Error::os(path, "write failed", e.into_error()))?;
    file.sync_all()
        .map_err(|e| Error::os(path, "cannot flush to disk", e))?;
    drop(file);
    // The target may have been swapped for a directory or a device while writing: check again
    // right before the rename (which itself never writes through a link or into a device).
    check_target(path)?;
    std::fs::rename(&tmp, path).map_err(|e| Error::os(path, "cannot move output into place", e))?;
    guard.0 = None;
    sync_dir(&dir, path)
}

/// Checks, without writing the target, that `path` could be written: its directory exists
/// and accepts a new file (an exclusive temporary is created and removed), and the target is
/// absent, a regular file, or a symlink to one. A long job calls this on every output before
/// it starts, so that it does not compute for an hour to fail at the end.
pub fn check_writable(path: &Path) -> Result<(), Error> {
    let (dir, name) = split(path)?;
    check_target(path)?;
    let (file, tmp) = create_temporary(&dir, name)?;
    drop(file);
    std::fs::remove_file(&tmp).map_err(|e| Error::os(&tmp, "cannot remove probe file", e))
}

/// Removes the temporaries that killed writes of `path` left beside it:
/// `.NAME.sharp-tmp-PID-RANDOM` and the legacy `.NAME.tmp-PID`, when `PID` is not a running
/// process (checked through `/proc`; where `/proc` is absent nothing is removed). Entries
/// that are not regular files or symlinks are left alone; a symlink is removed as a link.
/// Returns how many were removed; errors are ignored (cleanup must never fail a write).
///
/// A process in another PID namespace sharing the directory looks dead: do not share output
/// directories between containers with separate PID namespaces.
pub fn remove_stale_temporaries(path: &Path) -> usize {
    let Ok((dir, name)) = split(path) else {
        return 0;
    };
    if !Path::new("/proc/self").exists() {
        return 0;
    }
    let current = format!(".{}{TEMP_MARKER}", temp_name_part(name));
    let legacy = format!(".{}.tmp-", name.to_string_lossy());
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return 0;
    };
    let own = std::process::id();
    let mut removed = 0;
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(n) = file_name.to_str() else {
            continue;
        };
        let pid = if let Some(rest) = n.strip_prefix(&current) {
            // PID-RANDOM, RANDOM 16 hex digits.
            match rest.split_once('-') {
                Some((pid, rnd))
                    if rnd.len() == 16 && rnd.bytes().all(|b| b.is_ascii_hexdigit()) =>
                {
                    pid.parse::<u32>().ok()
                }
                _ => None,
            }
        } else if let Some(rest) = n.strip_prefix(&legacy) {
            rest.parse::<u32>().ok()
        } else {
            None
        };
        let Some(pid) = pid else { continue };
        if pid == own || Path::new("/proc").join(pid.to_string()).exists() {
            continue;
        }
        let p = entry.path();
        let Ok(meta) = std::fs::symlink_metadata(&p) else {
            continue;
        };
        if (meta.is_file() || meta.file_type().is_symlink()) && std::fs::remove_file(&p).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// The directory (`.` for a bare name) and the file name of `path`.
fn split(path: &Path) -> Result<(PathBuf, &OsStr), Error> {
    let name = path.file_name().ok_or_else(|| {
        Error::new(
            path,
            ErrorKind::InvalidPath,
            "not a file path (no file name)",
        )
    })?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok((dir, name))
}

/// `Some(metadata of the file the new output replaces)`, `None` when absent, or the refusal.
fn check_target(path: &Path) -> Result<Option<Metadata>, Error> {
    let meta = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(Error::os(path, "cannot examine the output path", e)),
    };
    if meta.is_file() {
        return Ok(Some(meta));
    }
    if meta.file_type().is_symlink() {
        return match std::fs::metadata(path) {
            Ok(t) if t.is_file() => Ok(Some(t)),
            Ok(t) => Err(Error::new(
                path,
                ErrorKind::NotRegularFile,
                format!(
                    "is a symbolic link to {}; refusing to replace it (outputs must be regular files)",
                    describe_type(&t.file_type())
                ),
            )),
            Err(_) => Err(Error::new(
                path,
                ErrorKind::NotRegularFile,
                "is a dangling symbolic link; refusing to replace it (remove it or choose another output)",
            )),
        };
    }
    Err(Error::new(
        path,
        ErrorKind::NotRegularFile,
        format!(
            "is {}, not a regular file; refusing to replace it (outputs must be regular files)",
            describe_type(&meta.file_type())
        ),
    ))
}

fn temp_name_part(name: &OsStr) -> String {
    let s = name.to_string_lossy();
    let mut end = s.len().min(MAX_NAME_IN_TEMP);
    while !s.is_char_boundary(end) {
        end -= 1;
    }
    s[..end].to_string()
}

/// 64 bits nobody else can predict: std's `RandomState` keys come from the OS random source.
fn random_u64() -> u64 {
    use std::hash::{BuildHasher, Hasher};
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let mut h = std::collections::hash_map::RandomState::new().build_hasher();
    h.write_u64(COUNTER.fetch_add(1, Ordering::Relaxed));
    if let Ok(t) = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH) {
        h.write_u128(t.as_nanos());
    }
    h.finish()
}

fn create_temporary(dir: &Path, name: &OsStr) -> Result<(File, PathBuf), Error> {
    let stem = temp_name_part(name);
    let pid = std::process::id();
    let mut last = None;
    for _ in 0..64 {
        let tmp = dir.join(format!(".{stem}{TEMP_MARKER}{pid}-{:016x}", random_u64()));
        let mut opts = OpenOptions::new();
        opts.write(true).create_new(true);
        match opts.open(&tmp) {
            Ok(f) => return Ok((f, tmp)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => last = Some((tmp, e)),
            Err(e) => return Err(Error::os(&tmp, "cannot create temporary file", e)),
        }
    }
    let (tmp, e) = last.expect("at least one attempt");
    Err(Error::os(&tmp, "cannot create temporary file", e))
}

fn sync_dir(dir: &Path, path: &Path) -> Result<(), Error> {
    let d = File::open(dir).map_err(|e| Error::os(dir, "cannot open directory to sync it", e))?;
    match d.sync_all() {
        Ok(()) => Ok(()),
        // Some filesystems cannot sync a directory; the file itself is complete and in place.
        Err(e)
            if matches!(
                e.kind(),
                std::io::ErrorKind::InvalidInput | std::io::ErrorKind::Unsupported
            ) =>
        {
            Ok(())
        }
        Err(e) => Err(Error::os(
            path,
            "written, but its directory could not be synced",
            e,
        )),
    }
}

/// Removes the temporary file unless disarmed (after the rename).
struct TempGuard(Option<PathBuf>);

impl Drop for TempGuard {
    fn drop(&mut self) {
        if let Some(p) = self.0.take() {
            let _ = std::fs::remove_file(p);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn leftovers(dir: &Path) -> Vec<String> {
        std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains("tmp"))
            .collect()
    }

    #[test]
    fn writes_replaces_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert!(leftovers(dir.path()).is_empty());
    }

    #[cfg(unix)]
    #[test]
    fn a_symlink_is_replaced_as_a_link_and_its_target_is_unchanged() {
        let dir = tempfile::tempdir().unwrap();
        let victim = dir.path().join("victim");
        std::fs::write(&victim, b"precious").unwrap();
        let link = dir.path().join("out.txt");
        std::os::unix::fs::symlink(&victim, &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
        assert!(std::fs::symlink_metadata(&link).unwrap().is_file());
        assert_eq!(std::fs::read(&link).unwrap(), b"new");
    }

    #[cfg(unix)]
    #[test]
    fn a_dangling_symlink_or_directory_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let link = dir.path().join("out.txt");
        std::os::unix::fs::symlink(dir.path().join("nowhere"), &link).unwrap();
        let e = write_atomic(&link, b"x").unwrap_err();
        assert_eq!(e.kind(), ErrorKind::NotRegularFile);
        assert!(!dir.path().join("nowhere").exists());
        let e = write_atomic(dir.path(), b"x").unwrap_err();
        assert!(matches!(
            e.kind(),
            ErrorKind::NotRegularFile | ErrorKind::InvalidPath
        ));
        assert_eq!(leftovers(dir.path()), Vec::<String>::new());
    }

    #[test]
    fn a_failing_callback_leaves_the_target_and_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        std::fs::write(&p, b"old").unwrap();
        let e = write_atomic_with(&p, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("encoder failed"))
        })
        .unwrap_err();
        assert!(e.to_string().contains("encoder failed"), "{e}");
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert!(leftovers(dir.path()).is_empty());
    }

    #[test]
    fn stale_temporaries_of_dead_processes_are_removed() {
        if !Path::new("/proc/self").exists() {
            return;
        }
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("b.sharp");
        // PID 0 is never a process visible in /proc; our own PID is alive.
        let dead = dir.path().join(".b.sharp.sharp-tmp-0-0123456789abcdef");
        let legacy = dir.path().join(".b.sharp.tmp-0");
        let alive = dir.path().join(format!(
            ".b.sharp.sharp-tmp-{}-0123456789abcdef",
            std::process::id()
        ));
        let other = dir.path().join(".c.sharp.sharp-tmp-0-0123456789abcdef");
        for f in [&dead, &legacy, &alive, &other] {
            std::fs::write(f, b"x").unwrap();
        }
        write_atomic(&p, b"y").unwrap();
        assert!(!dead.exists() && !legacy.exists());
        assert!(alive.exists() && other.exists());
    }

    #[test]
    fn check_writable_probes_without_writing() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("later.exr");
        check_writable(&p).unwrap();
        assert!(!p.exists());
        assert!(leftovers(dir.path()).is_empty());
        assert!(check_writable(&dir.path().join("missing/x.exr")).is_err());
        assert!(check_writable(Path::new("/dev/null")).is_err());
    }

    #[test]
    fn long_names_still_make_a_valid_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("n".repeat(250));
        write_atomic(&p, b"ok").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"ok");
    }
}
