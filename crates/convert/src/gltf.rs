//! glTF 2.0 materials to sharp coefficients (`sharp convert BUNDLE SCENE.gltf|glb --out DIR`).
//!
//! Every material's `pbrMetallicRoughness.baseColorFactor` (linear RGB, glTF 2.0 §3.9.2) and
//! `baseColorTexture` (sRGB-encoded, multiplied by the factor, as glTF defines the base colour)
//! is upsampled through the bundled sRGB reflectance table and projected into the bundle. The
//! textures are written packed as the generated shaders read them
//! ([`TextureLayout::Rgba`]), and the glTF is written again with the extension
//! [`EXTENSION`] on each material (schema in docs/GLTF.md). The JSON is handled as a
//! `serde_json::Value`: keys are only added, so everything else in the file is kept (objects
//! come out with their keys sorted); a `.glb` keeps its binary chunk byte for byte. Files the
//! glTF references by relative URI are copied beside the output so that it stays valid.

use crate::ConvertError;
use crate::texture::{self, CoefficientImage, TextureLayout};
use serde_json::{Value, json};
use sharp_bundle::Bundle;
use std::path::{Component, Path, PathBuf};

/// Name of the glTF extension that carries sharp coefficients (docs/GLTF.md).
pub const EXTENSION: &str = "EXT_sharp_spectral";

const GLB_MAGIC: &[u8; 4] = b"glTF";
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

/// The converted scene: files to write (textures and copied resources first, the glTF last),
/// warnings, and counts for reporting.
pub struct GltfOutput {
    /// (path, bytes) in write order; the glTF itself is the last entry.
    pub files: Vec<(PathBuf, Vec<u8>)>,
    /// Warnings (clamped texels, ...).
    pub warnings: Vec<String>,
    /// Materials converted.
    pub materials: usize,
    /// Of which with a base colour texture.
    pub textured: usize,
}

fn err(path: &Path, message: impl Into<String>) -> ConvertError {
    ConvertError::Texture {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// A parsed `.gltf` or `.glb`: the JSON and, for a `.glb`, its binary chunk.
struct Document {
    json: Value,
    bin: Option<Vec<u8>>,
    glb: bool,
}

fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    b.get(at..at + 4)
        .map(|s| u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
}

fn parse_document(path: &Path, bytes: &[u8]) -> Result<Document, ConvertError> {
    let parse_json = |text: &[u8]| -> Result<Value, ConvertError> {
        let v: Value = serde_json::from_slice(text).map_err(|e| {
            err(
                path,
                format!(
                    "line {}, column {}: invalid glTF JSON: {e}",
                    e.line(),
                    e.column()
                ),
            )
        })?;
        if !v.is_object() {
            return Err(err(path, "the glTF JSON is not an object"));
        }
        Ok(v)
    };
    if !bytes.starts_with(GLB_MAGIC) {
        return Ok(Document {
            json: parse_json(bytes)?,
            bin: None,
            glb: false,
        });
    }
    let bad = |m: &str| err(path, format!("invalid GLB: {m}"));
    let version = u32_at(bytes, 4).ok_or_else(|| bad("truncated header"))?;
    if version != 2 {
        return Err(bad(&format!("container version {version}, only 2 is read")));
    }
    let length = u32_at(bytes, 8).ok_or_else(|| bad("truncated header"))? as usize;
    if length > bytes.len() {
        return Err(bad(&format!(
            "header says {length} bytes, the file has {}",
            bytes.len()
        )));
    }
    let mut at = 12;
    let mut json = None;
    let mut bin = None;
    while at + 8 <= length {
        let len = u32_at(bytes, at).ok_or_else(|| bad("truncated chunk"))? as usize;
        let kind = u32_at(bytes, at + 4).ok_or_else(|| bad("truncated chunk"))?;
        let data = bytes
            .get(at + 8..(at + 8).saturating_add(len))
            .filter(|_| at + 8 + len <= length)
            .ok_or_else(|| bad(&format!("chunk at byte {at} runs past the end")))?;
        match (kind, json.is_none(), bin.is_none()) {
            (CHUNK_JSON, true, _) => json = Some(parse_json(data)?),
            (CHUNK_BIN, false, true) => bin = Some(data.to_vec()),
            _ => {} // unknown chunks are skipped, as the specification requires
        }
        at += 8 + len;
    }
    Ok(Document {
        json: json.ok_or_else(|| bad("no JSON chunk"))?,
        bin,
        glb: true,
    })
}

fn encode_glb(json: &Value, bin: Option<&[u8]>) -> Vec<u8> {
    let mut text = serde_json::to_vec(json).expect("a Value always serialises");
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    let bin_len = bin.map(|b| 8 + b.len().next_multiple_of(4)).unwrap_or(0);
    let total = 12 + 8 + text.len() + bin_len;
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(GLB_MAGIC);
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(&CHUNK_JSON.to_le_bytes());
    out.extend_from_slice(&text);
    if let Some(b) = bin {
        let padded = b.len().next_multiple_of(4);
        out.extend_from_slice(&(padded as u32).to_le_bytes());
        out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
        out.extend_from_slice(b);
        out.resize(out.len() + padded - b.len(), 0);
    }
    out
}

/// Decodes standard base64 (RFC 4648 §4, padding optional), or `None`.
fn base64_decode(s: &str) -> Option<Vec<u8>> {
    let value = |c: u8| -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return None,
        } as u32)
    };
    let s = s.trim_end_matches('=').as_bytes();
    let mut out = Vec::with_capacity(s.len() * 3 / 4);
    for chunk in s.chunks(4) {
        if chunk.len() == 1 {
            return None;
        }
        let mut acc = 0u32;
        for (i, &c) in chunk.iter().enumerate() {
            acc |= value(c)? << (18 - 6 * i);
        }
        let bytes = acc.to_be_bytes();
        out.extend_from_slice(&bytes[1..chunk.len()]);
    }
    Some(out)
}

/// Percent-decodes a URI path (glTF URIs are RFC 3986), or `None`.
fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let h = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(h, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// A relative file URI as a path inside the scene's directory, or an error for absolute
/// paths, `..` and other schemes (they are neither read nor copied).
fn relative_uri(scene: &Path, what: &str, uri: &str) -> Result<PathBuf, ConvertError> {
    let decoded = percent_decode(uri).ok_or_else(|| {
        err(
            scene,
            format!("{what}: URI '{uri}' is not valid percent-encoding"),
        )
    })?;
    let p = PathBuf::from(&decoded);
    let plain = !decoded.contains(':') && p.components().all(|c| matches!(c, Component::Normal(_)));
    if !plain || decoded.is_empty() {
        return Err(err(
            scene,
            format!(
                "{what}: URI '{uri}' is not a relative path inside the glTF's directory (absolute paths, `..` and URL schemes other than data: are not read)"
            ),
        ));
    }
    Ok(p)
}

struct Resources<'a> {
    scene: &'a Path,
    dir: PathBuf,
    doc: &'a Document,
}

impl Resources<'_> {
    fn data_uri(&self, what: &str, uri: &str) -> Result<Option<Vec<u8>>, ConvertError> {
        let Some(rest) = uri.strip_prefix("data:") else {
            return Ok(None);
        };
        let Some((_, data)) = rest.split_once(";base64,") else {
            return Err(err(
                self.scene,
                format!("{what}: a data: URI must be base64 (`data:...;base64,`)"),
            ));
        };
        base64_decode(data).map(Some).ok_or_else(|| {
            err(
                self.scene,
                format!("{what}: invalid base64 in the data: URI"),
            )
        })
    }

    fn file(&self, what: &str, uri: &str) -> Result<Vec<u8>, ConvertError> {
        if let Some(b) = self.data_uri(what, uri)? {
            return Ok(b);
        }
        let p = self.dir.join(relative_uri(self.scene, what, uri)?);
        // A symbolic link on the way must not lead out of the glTF's directory.
        let real = p
            .canonicalize()
            .map_err(|e| err(&p, format!("{what}: cannot read: {e}")))?;
        let dir = self
            .dir
            .canonicalize()
            .map_err(|e| err(&self.dir, format!("cannot read the glTF's directory: {e}")))?;
        if !real.starts_with(&dir) {
            return Err(err(
                &p,
                format!(
                    "{what}: URI '{uri}' leads outside the glTF's directory through a symbolic \
                     link (to {}); it is neither read nor copied",
                    real.display()
                ),
            ));
        }
        sharp_io::read_bounded(&p, sharp_io::InputKind::Texture)
            .map_err(|e| err(&p, format!("{what}: {}", e.message())))
    }

    fn buffer(&self, index: usize) -> Result<Vec<u8>, ConvertError> {
        let what = format!("buffers[{index}]");
        let b = self
            .doc
            .json
            .get("buffers")
            .and_then(|b| b.get(index))
            .ok_or_else(|| err(self.scene, format!("{what} does not exist")))?;
        match b.get("uri").and_then(Value::as_str) {
            Some(uri) => self.file(&what, uri),
            None => self.doc.bin.clone().ok_or_else(|| {
                err(
                    self.scene,
                    format!("{what} has no uri and the file has no GLB binary chunk"),
                )
            }),
        }
    }

    fn image(&self, index: usize) -> Result<Vec<u8>, ConvertError> {
        let what = format!("images[{index}]");
        let img = self
            .doc
            .json
            .get("images")
            .and_then(|i| i.get(index))
            .ok_or_else(|| err(self.scene, format!("{what} does not exist")))?;
        if let Some(uri) = img.get("uri").and_then(Value::as_str) {
            return self.file(&what, uri);
        }
        let view_index = index_field(self.scene, img, &what, "bufferView")?
            .ok_or_else(|| err(self.scene, format!("{what} has neither uri nor bufferView")))?;
        let vwhat = format!("bufferViews[{view_index}]");
        let view = self
            .doc
            .json
            .get("bufferViews")
            .and_then(|v| v.get(view_index))
            .ok_or_else(|| err(self.scene, format!("{what}: {vwhat} does not exist")))?;
        let buffer = index_field(self.scene, view, &vwhat, "buffer")?
            .ok_or_else(|| err(self.scene, format!("{vwhat} has no buffer")))?;
        let offset = index_field(self.scene, view, &vwhat, "byteOffset")?.unwrap_or(0);
        let length = index_field(self.scene, view, &vwhat, "byteLength")?
            .ok_or_else(|| err(self.scene, format!("{vwhat} has no byteLength")))?;
        let data = self.buffer(buffer)?;
        data.get(offset..offset.saturating_add(length))
            .map(<[u8]>::to_vec)
            .ok_or_else(|| {
                err(
                    self.scene,
                    format!(
                        "{vwhat}: bytes {offset}..{} lie outside buffers[{buffer}] ({} bytes)",
                        offset.saturating_add(length),
                        data.len()
                    ),
                )
            })
    }
}

/// A non-negative integer field, `None` when absent, an error when of another type.
fn index_field(
    scene: &Path,
    obj: &Value,
    what: &str,
    key: &str,
) -> Result<Option<usize>, ConvertError> {
    match obj.get(key) {
        None => Ok(None),
        Some(v) => v
            .as_u64()
            .map(|u| Some(u as usize))
            .ok_or_else(|| err(scene, format!("{what}.{key} is not a non-negative integer"))),
    }
}

/// `baseColorFactor` of a material: four numbers in [0, 1], default (1, 1, 1, 1).
fn base_color_factor(
    scene: &Path,
    what: &str,
    pbr: Option<&Value>,
) -> Result<[f64; 4], ConvertError> {
    let Some(v) = pbr.and_then(|p| p.get("baseColorFactor")) else {
        return Ok([1.0; 4]);
    };
    let bad = || {
        err(
            scene,
            format!(
                "{what}.pbrMetallicRoughness.baseColorFactor must be 4 numbers in [0, 1], not {v}"
            ),
        )
    };
    let a = v.as_array().filter(|a| a.len() == 4).ok_or_else(bad)?;
    let mut out = [0.0; 4];
    for (o, x) in out.iter_mut().zip(a) {
        *o = x
            .as_f64()
            .filter(|x| (0.0..=1.0).contains(x))
            .ok_or_else(bad)?;
    }
    Ok(out)
}

/// Converts the materials of the glTF at `scene` with `bundle` into `out_dir`.
pub fn convert_gltf(
    bundle: &Bundle,
    scene: &Path,
    out_dir: &Path,
) -> Result<GltfOutput, ConvertError> {
    let bytes = sharp_io::read_bounded(scene, sharp_io::InputKind::Texture)
        .map_err(|e| err(scene, e.message().to_string()))?;
    let mut doc = parse_document(scene, &bytes)?;
    let dir = scene
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."));
    let stem = scene
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene".into());
    let up = sharp_upsample::Upsampler::bundled("srgb-linear")
        .map_err(|e| ConvertError::Rgb(e.to_string()))?;
    let m = bundle.m();
    let mut files = Vec::new();
    let mut warnings = Vec::new();
    let mut extensions = Vec::new();
    let mut textured = 0;
    let materials = doc
        .json
        .get("materials")
        .and_then(Value::as_array)
        .cloned()
        .unwrap_or_default();
    {
        let res = Resources {
            scene,
            dir: dir.clone(),
            doc: &doc,
        };
        for (i, mat) in materials.iter().enumerate() {
            let what = format!("materials[{i}]");
            let pbr = mat.get("pbrMetallicRoughness");
            let factor = base_color_factor(scene, &what, pbr)?;
            let rgb = [factor[0], factor[1], factor[2]];
            let (c, _) = texture::rgb_to_coefficients(scene, 1, 1, &[rgb], &up, bundle)?;
            let mut ext = json!({
                "bundle": {"checksum": bundle.checksum_hex(), "m": m},
                "baseColorCoefficients": c.data.iter().map(|&v| f64::from(v)).collect::<Vec<_>>(),
            });
            if let Some(tex) = pbr.and_then(|p| p.get("baseColorTexture")) {
                let twhat = format!("{what}.pbrMetallicRoughness.baseColorTexture");
                let t = index_field(scene, tex, &twhat, "index")?
                    .ok_or_else(|| err(scene, format!("{twhat} has no index")))?;
                let tex_coord = index_field(scene, tex, &twhat, "texCoord")?.unwrap_or(0);
                let source = doc
                    .json
                    .get("textures")
                    .and_then(|ts| ts.get(t))
                    .ok_or_else(|| err(scene, format!("{twhat}: textures[{t}] does not exist")))
                    .and_then(|tx| index_field(scene, tx, &format!("textures[{t}]"), "source"))?
                    .ok_or_else(|| err(scene, format!("textures[{t}] has no source image")))?;
                let image_name = PathBuf::from(format!("{}#images[{source}]", scene.display()));
                let png = res.image(source)?;
                if !png.starts_with(b"\x89PNG") {
                    return Err(err(
                        &image_name,
                        "only PNG base colour textures are read (this image is not a PNG)",
                    ));
                }
                let (w, h, channels, v) = texture::decode_png(&image_name, png)?;
                // glTF: base colour = sRGB-decoded texel times the (linear) factor.
                let linear: Vec<[f64; 3]> = v
                    .chunks_exact(channels)
                    .map(|p| {
                        let t = match channels {
                            1 | 2 => [p[0]; 3],
                            _ => [p[0], p[1], p[2]],
                        };
                        [0, 1, 2].map(|k| sharp_colour::srgb_decode(t[k]) * rgb[k])
                    })
                    .collect();
                let (img, _) =
                    texture::rgb_to_coefficients(&image_name, w, h, &linear, &up, bundle)?;
                let name = format!("{stem}_material{i}{}", TextureLayout::Rgba.suffix());
                let bytes =
                    texture::encode_packed_exr(&img).map_err(|e| err(&out_dir.join(&name), e))?;
                files.push((out_dir.join(&name), bytes));
                ext["baseColorTexture"] = texture_json(&name, &img, tex_coord);
                textured += 1;
            }
            extensions.push(ext);
        }
        // Files the glTF references by relative URI are copied beside the output.
        if !same_dir(&dir, out_dir) {
            for (key, what) in [("buffers", "buffers"), ("images", "images")] {
                let list = doc
                    .json
                    .get(key)
                    .and_then(Value::as_array)
                    .cloned()
                    .unwrap_or_default();
                for (j, item) in list.iter().enumerate() {
                    let Some(uri) = item.get("uri").and_then(Value::as_str) else {
                        continue;
                    };
                    if uri.starts_with("data:") {
                        continue;
                    }
                    let rel = relative_uri(scene, &format!("{what}[{j}]"), uri)?;
                    let bytes = res.file(&format!("{what}[{j}]"), uri)?;
                    files.push((out_dir.join(rel), bytes));
                }
            }
        }
    }
    for (mat, ext) in doc
        .json
        .get_mut("materials")
        .and_then(Value::as_array_mut)
        .into_iter()
        .flatten()
        .zip(extensions)
    {
        let obj = mat
            .as_object_mut()
            .ok_or_else(|| err(scene, "a material is not a JSON object"))?;
        let exts = obj.entry("extensions").or_insert_with(|| json!({}));
        exts.as_object_mut()
            .ok_or_else(|| err(scene, "a material's `extensions` is not an object"))?
            .insert(EXTENSION.into(), ext);
    }
    if !materials.is_empty() {
        let root = doc.json.as_object_mut().expect("checked to be an object");
        let used = root.entry("extensionsUsed").or_insert_with(|| json!([]));
        let list = used
            .as_array_mut()
            .ok_or_else(|| err(scene, "`extensionsUsed` is not an array"))?;
        if !list.iter().any(|v| v == EXTENSION) {
            list.push(json!(EXTENSION));
        }
    } else {
        warnings.push(format!("{}: the glTF has no materials", scene.display()));
    }
    let name = scene
        .file_name()
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("scene.gltf"));
    let gltf = if doc.glb {
        encode_glb(&doc.json, doc.bin.as_deref())
    } else {
        let mut t = serde_json::to_vec_pretty(&doc.json).expect("a Value always serialises");
        t.push(b'\n');
        t
    };
    files.push((out_dir.join(name), gltf));
    Ok(GltfOutput {
        files,
        warnings,
        materials: materials.len(),
        textured,
    })
}

fn texture_json(uri: &str, img: &CoefficientImage, tex_coord: usize) -> Value {
    json!({
        "uri": uri,
        "layout": "rgba",
        "layers": img.m.div_ceil(4),
        "width": img.width,
        "height": img.height,
        "texCoord": tex_coord,
    })
}

fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648_vectors() {
        // RFC 4648 §10 test vectors.
        for (plain, enc) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(
                base64_decode(enc).as_deref(),
                Some(plain.as_bytes()),
                "{enc}"
            );
        }
        assert_eq!(base64_decode("Z"), None);
        assert_eq!(base64_decode("Zm9*"), None);
    }

    #[test]
    fn uris_outside_the_directory_are_refused() {
        let s = Path::new("scene.gltf");
        assert_eq!(
            relative_uri(s, "images[0]", "tex%20a.png").unwrap(),
            PathBuf::from("tex a.png")
        );
        for bad in [
            "../x.png",
            "/etc/passwd",
            "http://example.com/a.png",
            "a/../../b",
        ] {
            assert!(relative_uri(s, "images[0]", bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn glb_round_trips_its_chunks() {
        let json = json!({"asset": {"version": "2.0"}});
        let bin = vec![1u8, 2, 3, 4, 5];
        let glb = encode_glb(&json, Some(&bin));
        assert_eq!(u32_at(&glb, 8).unwrap() as usize, glb.len());
        let doc = parse_document(Path::new("a.glb"), &glb).unwrap();
        assert_eq!(doc.json, json);
        // The BIN chunk is padded to 4 bytes with zeros (glTF 2.0 §4.4.3.3).
        assert_eq!(doc.bin.unwrap(), [1, 2, 3, 4, 5, 0, 0, 0]);
        let e = parse_document(Path::new("a.glb"), &glb[..20])
            .err()
            .unwrap();
        assert!(
            e.to_string().contains("a.glb") && e.to_string().contains("GLB"),
            "{e}"
        );
    }
}
