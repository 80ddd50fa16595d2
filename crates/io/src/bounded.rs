//! Reading inputs of bounded size: a regular file, at most a limit that depends on what the
//! file is, refused *before* it is read when it is larger.
//!
//! | kind | default limit | what |
//! |---|---|---|
//! | [`InputKind::Spectra`] | 256 MiB | CSV, JSON, CGATS spectra files |
//! | [`InputKind::Bundle`] | 1 GiB | `.sharp` bundles |
//! | [`InputKind::Config`] | 1 MiB | TOML configs, scene files |
//! | [`InputKind::Texture`] | 1 GiB | EXR and PNG textures |
//! | [`InputKind::Table`] | 256 MiB | coefficient tables and manifests |
//!
//! The environment variable [`LIMIT_ENV`] (`SHARP_MAX_INPUT_BYTES`) replaces every limit:
//! a byte count, optionally with a binary suffix `K`, `M`, `G` or `T` (`SHARP_MAX_INPUT_BYTES=4G`).
//! An unparsable value is ignored (the defaults apply), so a typo never lifts the bound.

use crate::error::{Error, ErrorKind};
use std::fs::File;
use std::io::Read;
use std::path::Path;

/// The environment variable that replaces every input limit (bytes, or with a `K`/`M`/`G`/`T`
/// binary suffix).
pub const LIMIT_ENV: &str = "SHARP_MAX_INPUT_BYTES";

const MIB: u64 = 1 << 20;

/// What an input file is; decides its size limit and how errors name it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputKind {
    /// Spectra files (CSV, JSON, CGATS): 256 MiB.
    Spectra,
    /// `.sharp` bundles: 1 GiB.
    Bundle,
    /// Configuration and scene files (TOML, JSON): 1 MiB.
    Config,
    /// Image textures (EXR, PNG): 1 GiB.
    Texture,
    /// Coefficient tables and their manifests: 256 MiB.
    Table,
    /// Meshes (Wavefront OBJ) and their material libraries (MTL): 1 GiB.
    Mesh,
}

impl InputKind {
    /// The limit in bytes without [`LIMIT_ENV`].
    pub const fn default_limit(self) -> u64 {
        match self {
            InputKind::Spectra => 256 * MIB,
            InputKind::Bundle => 1024 * MIB,
            InputKind::Config => MIB,
            InputKind::Texture => 1024 * MIB,
            InputKind::Table => 256 * MIB,
            InputKind::Mesh => 1024 * MIB,
        }
    }

    /// The limit in effect: [`LIMIT_ENV`] when set to a valid size, else the default.
    pub fn limit(self) -> u64 {
        std::env::var(LIMIT_ENV)
            .ok()
            .and_then(|v| parse_size(&v))
            .unwrap_or(self.default_limit())
    }

    /// How messages name a file of this kind (`spectra file`, `bundle`, ...).
    pub const fn noun(self) -> &'static str {
        match self {
            InputKind::Spectra => "spectra file",
            InputKind::Bundle => "bundle",
            InputKind::Config => "configuration file",
            InputKind::Texture => "texture",
            InputKind::Table => "coefficient table",
            InputKind::Mesh => "mesh",
        }
    }
}

/// `1234`, `64K`, `256M`, `4G`, `1T` (binary multiples; `KiB`, `MB`, ... accepted too).
fn parse_size(s: &str) -> Option<u64> {
    let s = s.trim();
    let digits = s.find(|c: char| !c.is_ascii_digit()).unwrap_or(s.len());
    let (num, suffix) = s.split_at(digits);
    let n: u64 = num.parse().ok()?;
    let shift = match suffix.trim().to_ascii_uppercase().as_str() {
        "" | "B" => 0,
        "K" | "KB" | "KIB" => 10,
        "M" | "MB" | "MIB" => 20,
        "G" | "GB" | "GIB" => 30,
        "T" | "TB" | "TIB" => 40,
        _ => return None,
    };
    n.checked_mul(1u64 << shift)
}

fn human(bytes: u64) -> String {
    if bytes >= MIB && bytes.is_multiple_of(MIB) {
        format!("{} MiB", bytes / MIB)
    } else {
        format!("{bytes} bytes")
    }
}

fn too_large(path: &Path, kind: InputKind, limit: u64, size: Option<u64>) -> Error {
    let size = match size {
        Some(s) => format!("is {s} bytes"),
        None => "is larger".to_string(),
    };
    Error::new(
        path,
        ErrorKind::TooLarge,
        format!(
            "{size}, more than the {} limit for a {} ({limit} bytes); set {LIMIT_ENV}=<bytes> (e.g. 4G) to raise it",
            human(limit),
            kind.noun()
        ),
    )
}

/// An open input file, checked to be a regular file within its limit, whose first bytes can be
/// looked at before the rest is read (a magic number, a format sniff).
///
/// ```
/// use sharp_io::{BoundedReader, InputKind};
/// # fn main() -> Result<(), sharp_io::Error> {
/// let dir = tempfile::tempdir().unwrap();
/// let p = dir.path().join("x.bin");
/// std::fs::write(&p, b"MAGIC and the rest").unwrap();
/// let mut r = BoundedReader::open(&p, InputKind::Bundle)?;
/// assert_eq!(r.prefix(5)?, b"MAGIC");
/// assert_eq!(r.finish()?, b"MAGIC and the rest");
/// # Ok(()) }
/// ```
pub struct BoundedReader<'p> {
    path: &'p Path,
    file: File,
    kind: InputKind,
    limit: u64,
    size: u64,
    head: Vec<u8>,
}

impl<'p> BoundedReader<'p> {
    /// Opens `path` (following symlinks) with the limit of `kind`.
    pub fn open(path: &'p Path, kind: InputKind) -> Result<Self, Error> {
        Self::open_with_limit(path, kind, kind.limit())
    }

    /// Opens `path` with an explicit limit in bytes.
    ///
    /// Errors before reading anything when `path` is not a regular file (a directory, FIFO,
    /// device such as `/dev/zero`, socket) or its size is above `limit`. Opening never blocks on
    /// a FIFO: the type is checked on the path first and again on the opened file.
    pub fn open_with_limit(path: &'p Path, kind: InputKind, limit: u64) -> Result<Self, Error> {
        let meta = std::fs::metadata(path).map_err(|e| Error::os(path, "cannot read", e))?;
        if !meta.is_file() {
            return Err(not_regular(path, &meta, kind));
        }
        if meta.len() > limit {
            return Err(too_large(path, kind, limit, Some(meta.len())));
        }
        let file = open_nonblocking(path).map_err(|e| Error::os(path, "cannot open", e))?;
        // The path could have been swapped between the check and the open.
        let meta = file
            .metadata()
            .map_err(|e| Error::os(path, "cannot read", e))?;
        if !meta.is_file() {
            return Err(not_regular(path, &meta, kind));
        }
        if meta.len() > limit {
            return Err(too_large(path, kind, limit, Some(meta.len())));
        }
        Ok(BoundedReader {
            path,
            file,
            kind,
            limit,
            size: meta.len(),
            head: Vec::new(),
        })
    }

    /// The size the file had when opened.
    pub fn len(&self) -> u64 {
        self.size
    }

    /// Whether the file was empty when opened.
    pub fn is_empty(&self) -> bool {
        self.size == 0
    }

    /// The first `n` bytes (fewer if the file is shorter), read only once.
    pub fn prefix(&mut self, n: usize) -> Result<&[u8], Error> {
        let n = n.min(self.limit.min(usize::MAX as u64) as usize);
        if self.head.len() < n {
            let want = (n - self.head.len()) as u64;
            (&mut self.file)
                .take(want)
                .read_to_end(&mut self.head)
                .map_err(|e| Error::os(self.path, "read failed", e))?;
        }
        Ok(&self.head[..n.min(self.head.len())])
    }

    /// The whole file: the prefix already read and the rest, never more than the limit (a
    /// file that grows while it is read is refused rather than read without end).
    pub fn finish(self) -> Result<Vec<u8>, Error> {
        let BoundedReader {
            path,
            mut file,
            kind,
            limit,
            size,
            mut head,
        } = self;
        let cap = size.min(limit).saturating_add(1).min(1 << 30) as usize;
        head.reserve(cap.saturating_sub(head.len()));
        let left = (limit + 1).saturating_sub(head.len() as u64);
        (&mut file)
            .take(left)
            .read_to_end(&mut head)
            .map_err(|e| Error::os(path, "read failed", e))?;
        if head.len() as u64 > limit {
            return Err(too_large(path, kind, limit, None));
        }
        Ok(head)
    }
}

fn not_regular(path: &Path, meta: &std::fs::Metadata, kind: InputKind) -> Error {
    Error::new(
        path,
        ErrorKind::NotRegularFile,
        format!(
            "is {}, not a regular file; a {} must be a regular file",
            describe_type(&meta.file_type()),
            kind.noun()
        ),
    )
}

/// `a directory`, `a FIFO`, `a character device`, ... for messages.
pub(crate) fn describe_type(t: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a directory"
    } else if t.is_symlink() {
        "a symbolic link"
    } else if t.is_file() {
        "a regular file"
    } else {
        "a special file"
    }
}

#[cfg(target_os = "linux")]
fn open_nonblocking(path: &Path) -> std::io::Result<File> {
    use std::os::unix::fs::OpenOptionsExt;
    // O_NONBLOCK: if the path became a FIFO after the type check, open returns instead of
    // waiting for a writer. It has no effect on reads of regular files.
    const O_NONBLOCK: i32 = 0o4000;
    std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(O_NONBLOCK)
        .open(path)
}

#[cfg(not(target_os = "linux"))]
fn open_nonblocking(path: &Path) -> std::io::Result<File> {
    File::open(path)
}

/// Reads the regular file `path`, at most the limit of `kind`; errors name the file, the
/// limit and [`LIMIT_ENV`].
pub fn read_bounded(path: &Path, kind: InputKind) -> Result<Vec<u8>, Error> {
    BoundedReader::open(path, kind)?.finish()
}

/// [`read_bounded`] for text: the bytes must be UTF-8.
pub fn read_to_string_bounded(path: &Path, kind: InputKind) -> Result<String, Error> {
    String::from_utf8(read_bounded(path, kind)?).map_err(|e| {
        Error::new(
            path,
            ErrorKind::InvalidData,
            format!(
                "is not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse() {
        assert_eq!(parse_size("1234"), Some(1234));
        assert_eq!(parse_size("4G"), Some(4 << 30));
        assert_eq!(parse_size("256 MiB"), Some(256 << 20));
        assert_eq!(parse_size("12x"), None);
        assert_eq!(parse_size(""), None);
        assert_eq!(parse_size("99999999999T"), None);
    }

    #[test]
    fn limits_are_enforced_before_reading() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("big.csv");
        std::fs::write(&p, vec![b','; 1000]).unwrap();
        let e = BoundedReader::open_with_limit(&p, InputKind::Spectra, 999)
            .err()
            .unwrap();
        assert_eq!(e.kind(), ErrorKind::TooLarge);
        let msg = e.to_string();
        assert!(msg.contains("big.csv") && msg.contains("999") && msg.contains(LIMIT_ENV));
        let ok = BoundedReader::open_with_limit(&p, InputKind::Spectra, 1000)
            .unwrap()
            .finish()
            .unwrap();
        assert_eq!(ok.len(), 1000);
    }

    #[test]
    fn devices_and_directories_are_refused() {
        let e = read_bounded(Path::new("/dev/zero"), InputKind::Spectra)
            .err()
            .unwrap();
        assert_eq!(e.kind(), ErrorKind::NotRegularFile);
        assert!(e.to_string().contains("character device"), "{e}");
        let dir = tempfile::tempdir().unwrap();
        let e = read_bounded(dir.path(), InputKind::Bundle).err().unwrap();
        assert!(e.to_string().contains("directory"), "{e}");
    }

    #[test]
    fn a_growing_file_is_cut_at_the_limit() {
        // /proc files report size 0 but have content: the read itself is bounded too.
        let r =
            BoundedReader::open_with_limit(Path::new("/proc/self/status"), InputKind::Config, 10);
        if let Ok(r) = r {
            assert_eq!(r.finish().err().unwrap().kind(), ErrorKind::TooLarge);
        }
    }
}
