//! The converted table in three encodings, each holding the manifest so that one file is the
//! whole output (one atomic write, one up-to-date check):
//!
//! - `json`: `{"manifest": {...}, "m": m, "lights": [...], "materials": [...], "textures": [...]}`
//!   (pretty-printed; each entry has `name`, `source`, `in_fit`, `coefficients` and, outside
//!   the fit, `estimate`);
//! - `csv`: a first line `# sharp convert manifest: {json}`, a header
//!   `role,name,source,in_fit,c0,...,c{m-1}`, one row per entry;
//! - `bin`: little-endian, `b"SHARPCVT"`, u16 major = 1, u16 minor = 0, u32 manifest length,
//!   manifest JSON (UTF-8), u32 m, u32 entry count, then per entry: u8 role (0 light,
//!   1 material), u8 in_fit, u32 name length, name (UTF-8), m f64; finally the CRC-32 of all
//!   preceding bytes (u32).
//!
//! Numbers are written with the shortest representation that reads back to the same f64, so
//! the bytes are a function of the inputs alone.

use crate::entry::{Entry, Role};
use crate::manifest::Manifest;
use serde::Serialize;

/// Output encoding of the table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TableFormat {
    /// Pretty JSON.
    Json,
    /// Little-endian binary.
    Bin,
    /// CSV with a manifest comment line.
    Csv,
}

impl TableFormat {
    /// `json`, `bin` or `csv`.
    pub fn name(self) -> &'static str {
        match self {
            TableFormat::Json => "json",
            TableFormat::Bin => "bin",
            TableFormat::Csv => "csv",
        }
    }
}

/// A coefficient texture written beside the table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TextureRecord {
    /// Input texture(s).
    pub input: String,
    /// Output EXR path.
    pub output: String,
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
}

const BIN_MAGIC: &[u8; 8] = b"SHARPCVT";
const CSV_PREFIX: &str = "# sharp convert manifest: ";

#[derive(Serialize)]
struct JsonEntry<'a> {
    name: &'a str,
    source: &'a str,
    in_fit: bool,
    coefficients: &'a [f64],
    #[serde(skip_serializing_if = "Option::is_none")]
    estimate: &'a Option<crate::entry::FitEstimate>,
}

#[derive(Serialize)]
struct JsonTable<'a> {
    manifest: &'a Manifest,
    m: usize,
    lights: Vec<JsonEntry<'a>>,
    materials: Vec<JsonEntry<'a>>,
    textures: &'a [TextureRecord],
}

fn json_entries(entries: &[Entry], role: Role) -> Vec<JsonEntry<'_>> {
    entries
        .iter()
        .filter(|e| e.role == role)
        .map(|e| JsonEntry {
            name: &e.name,
            source: &e.source,
            in_fit: e.in_fit,
            coefficients: &e.coefficients,
            estimate: &e.estimate,
        })
        .collect()
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) || s.starts_with(' ') || s.ends_with(' ') {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Encodes the table. `entries` are written lights first, then materials, each in input order.
pub fn encode(
    format: TableFormat,
    manifest: &Manifest,
    m: usize,
    entries: &[Entry],
    textures: &[TextureRecord],
) -> Vec<u8> {
    match format {
        TableFormat::Json => {
            let t = JsonTable {
                manifest,
                m,
                lights: json_entries(entries, Role::Light),
                materials: json_entries(entries, Role::Material),
                textures,
            };
            let mut s = serde_json::to_string_pretty(&t).expect("tables serialise");
            s.push('\n');
            s.into_bytes()
        }
        TableFormat::Csv => {
            let mut s = String::new();
            s.push_str(CSV_PREFIX);
            s.push_str(&serde_json::to_string(manifest).expect("manifest serialises"));
            s.push('\n');
            s.push_str("role,name,source,in_fit");
            for j in 0..m {
                s.push_str(&format!(",c{j}"));
            }
            s.push('\n');
            for role in [Role::Light, Role::Material] {
                for e in entries.iter().filter(|e| e.role == role) {
                    s.push_str(&format!(
                        "{},{},{},{}",
                        role.name(),
                        csv_field(&e.name),
                        csv_field(&e.source),
                        e.in_fit
                    ));
                    for c in &e.coefficients {
                        s.push_str(&format!(",{c:?}"));
                    }
                    s.push('\n');
                }
            }
            for t in textures {
                s.push_str(&format!(
                    "# texture: {} -> {} ({} x {})\n",
                    t.input, t.output, t.width, t.height
                ));
            }
            s.into_bytes()
        }
        TableFormat::Bin => {
            let mut b = Vec::new();
            b.extend_from_slice(BIN_MAGIC);
            b.extend_from_slice(&1u16.to_le_bytes());
            b.extend_from_slice(&0u16.to_le_bytes());
            let mj = serde_json::to_vec(manifest).expect("manifest serialises");
            b.extend_from_slice(&(mj.len() as u32).to_le_bytes());
            b.extend_from_slice(&mj);
            b.extend_from_slice(&(m as u32).to_le_bytes());
            b.extend_from_slice(&(entries.len() as u32).to_le_bytes());
            for role in [Role::Light, Role::Material] {
                for e in entries.iter().filter(|e| e.role == role) {
                    b.push(if role == Role::Light { 0 } else { 1 });
                    b.push(e.in_fit as u8);
                    b.extend_from_slice(&(e.name.len() as u32).to_le_bytes());
                    b.extend_from_slice(e.name.as_bytes());
                    for c in &e.coefficients {
                        b.extend_from_slice(&c.to_le_bytes());
                    }
                }
            }
            let crc = sharp_bundle::crc32(&b);
            b.extend_from_slice(&crc.to_le_bytes());
            b
        }
    }
}

/// The manifest stored in an encoded table (any of the three formats), or `None` if the
/// bytes are not a table this tool wrote.
pub fn read_manifest(bytes: &[u8]) -> Option<Manifest> {
    if bytes.starts_with(BIN_MAGIC) {
        let len = u32::from_le_bytes(bytes.get(12..16)?.try_into().ok()?) as usize;
        return serde_json::from_slice(bytes.get(16..16 + len)?).ok();
    }
    let text = std::str::from_utf8(bytes).ok()?;
    if let Some(rest) = text.strip_prefix(CSV_PREFIX) {
        return serde_json::from_str(rest.lines().next()?).ok();
    }
    let v: serde_json::Value = serde_json::from_str(text).ok()?;
    serde_json::from_value(v.get("manifest")?.clone()).ok()
}

/// True when every coefficient texture a JSON table lists exists (CSV and binary tables list
/// no texture paths in a machine-readable form, so for them this is true).
pub fn texture_outputs_exist(bytes: &[u8]) -> bool {
    let Ok(v) = serde_json::from_slice::<serde_json::Value>(bytes) else {
        return true;
    };
    v.get("textures")
        .and_then(|t| t.as_array())
        .is_none_or(|t| {
            t.iter().all(|r| {
                r.get("output")
                    .and_then(|o| o.as_str())
                    .is_some_and(|o| std::path::Path::new(o).is_file())
            })
        })
}
