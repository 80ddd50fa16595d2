//! The fixed numbers of format v1: magic bytes, version, header and table sizes, section tags.
//!
//! `docs/FORMAT.md` is the normative description; these constants are its single source in code.

/// The first eight bytes of every bundle. The high first byte and the CR LF catch files that
/// were mangled by a text-mode transfer (the same trick as PNG).
pub const MAGIC: [u8; 8] = [0x89, b'S', b'H', b'A', b'R', b'P', b'\r', b'\n'];

/// Format major version this crate reads and writes. A reader refuses any other major.
pub const FORMAT_MAJOR: u16 = 1;
/// Format minor version this crate writes. Newer minors only add sections (or append fields at
/// the end of a section), which this reader skips.
pub const FORMAT_MINOR: u16 = 0;

/// Bytes of the fixed header: magic, major, minor, section count, file length.
pub const HEADER_LEN: usize = 24;
/// Bytes of one section-table entry: tag, reserved u32, offset u64, length u64.
pub const TABLE_ENTRY_LEN: usize = 24;
/// Bytes of the trailing CRC-32.
pub const CHECKSUM_LEN: usize = 4;
/// Sections start on multiples of this many bytes (zero padding between them).
pub const SECTION_ALIGN: usize = 8;
/// Upper bound on the number of sections a reader accepts (guards the table size).
pub const MAX_SECTIONS: u32 = 1024;

/// A four-byte ASCII section tag.
pub type Tag = [u8; 4];

/// Tool version, observer name, white and adaptation.
pub const TAG_INFO: Tag = *b"INFO";
/// The wavelength grid.
pub const TAG_GRID: Tag = *b"GRID";
/// The observer's colour-matching functions sampled on the grid.
pub const TAG_CMFS: Tag = *b"CMFS";
/// Q, T, the sharp basis Q~ and its pseudoinverse.
pub const TAG_BASE: Tag = *b"BASE";
/// The 3 x m display matrices.
pub const TAG_DISP: Tag = *b"DISP";
/// Sharp coefficients of the fitted lights.
pub const TAG_LGHT: Tag = *b"LGHT";
/// Sharp coefficients of the fitted materials.
pub const TAG_MATL: Tag = *b"MATL";
/// The fit report as UTF-8 JSON.
pub const TAG_REPT: Tag = *b"REPT";
/// Optional: the material pairs of the two-bounce evaluation.
pub const TAG_PAIR: Tag = *b"PAIR";
/// Optional: the exact sampled spectra of the fitted lights and materials.
pub const TAG_SPEC: Tag = *b"SPEC";

/// Sections every v1 bundle has, in the order the writer emits them.
pub const REQUIRED_TAGS: [Tag; 8] = [
    TAG_INFO, TAG_GRID, TAG_CMFS, TAG_BASE, TAG_DISP, TAG_LGHT, TAG_MATL, TAG_REPT,
];

/// Printable form of a tag for error messages.
pub fn tag_str(tag: &Tag) -> String {
    tag.iter()
        .map(|&b| {
            if b.is_ascii_graphic() {
                (b as char).to_string()
            } else {
                format!("\\x{b:02x}")
            }
        })
        .collect()
}

/// Most grid samples a bundle may have, the grid limit of every sharp tool (a reader checks n
/// before any allocation; the writer refuses more).
pub const MAX_SAMPLES: usize = sharp_spectra::MAX_GRID_SAMPLES;
/// Most coefficients (m) a bundle may have. The fitter stops at [`sharp_model::MAX_M`], but a
/// bundle may also carry an exact reference basis such as the identity of the default grid
/// (m = n = 61).
pub const MAX_M: usize = 64;
/// Most entries of the light or material table.
pub const MAX_TABLE_ENTRIES: usize = 1_000_000;
/// Most two-bounce pairs in `PAIR`.
pub const MAX_PAIRS: usize = 10_000_000;
/// Longest light, material or display-space name, in bytes.
pub const MAX_NAME_BYTES: usize = 4096;
/// Longest tool version, in bytes (printable ASCII only).
pub const MAX_TOOL_VERSION_BYTES: usize = 256;
/// Observer names a bundle may declare.
pub const OBSERVERS: [&str; 2] = ["cie1931-2", "cie1964-10"];
/// Adaptation transforms a bundle may declare.
pub const ADAPTATIONS: [&str; 4] = ["bradford", "cat02", "von-kries", "none"];
/// Largest X or Z of the reference white (normalised to Y = 1) a reader accepts.
pub const MAX_WHITE_XZ: f64 = 1e6;
