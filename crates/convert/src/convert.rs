//! The conversion itself: resolve every input, project it, decide whether the fit covers it,
//! estimate the error of what it does not cover, and encode the table.

use crate::ConvertError;
use crate::entry::{Entry, Role};
use crate::estimate::{
    Partners, bundle_lights, bundle_materials, light_estimate, material_estimate,
};
use crate::manifest::{BundleRef, InputRef, Manifest, sha256_file};
use crate::projector::Projector;
use crate::resolve::{Resolved, resolve};
use crate::rgb::{RgbEncoding, parse_rgb};
use crate::table::{TableFormat, TextureRecord, encode};
use crate::texture;
use sharp_bundle::Bundle;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// What to convert and how.
#[derive(Clone, Debug)]
pub struct ConvertRequest {
    /// The bundle file.
    pub bundle_path: PathBuf,
    /// Material specs (bundle names, files, library reflectance sets).
    pub materials: Vec<String>,
    /// Light specs (bundle names, files, library illuminants).
    pub lights: Vec<String>,
    /// Table encoding.
    pub format: TableFormat,
    /// Turn every warning (including "outside the fit") into an error.
    pub strict: bool,
    /// RGB albedo colours `r,g,b`, upsampled to reflectances (Jakob-Hanika, in `rgb_space`).
    pub rgb: Vec<String>,
    /// The linear RGB space of every RGB input (colours and textures): `RgbSpace::srgb()` as
    /// before, or any space `sharp_upsample` has a white illuminant for (Rec.2020, ACEScg,
    /// DCI-P3).
    pub rgb_space: sharp_colour::RgbSpace,
    /// Encoding of every RGB input; required when there is one.
    pub rgb_encoding: Option<RgbEncoding>,
    /// Multispectral OpenEXR textures (channels named by wavelength, `400nm`, ...).
    pub spectral_textures: Vec<PathBuf>,
    /// One multispectral texture given as single-channel images, wavelength in each name.
    pub spectral_stack: Vec<PathBuf>,
    /// RGB textures (PNG, OpenEXR), upsampled per pixel like `rgb`.
    pub rgb_textures: Vec<PathBuf>,
    /// Directory of the coefficient EXRs (`<stem>.sharp.exr`, `<stem>.sharp.rgba.exr` or
    /// `<stem>.sharp.h8.exr`).
    pub texture_dir: PathBuf,
    /// Layout of the coefficient EXRs: one channel per coefficient, RGBA layers as the
    /// generated shaders' `sharp_fetch` reads them, or half floats in UINT RGBA layers as
    /// `sharp_fetch_h8` reads them.
    pub texture_layout: texture::TextureLayout,
}

/// The result: bytes to write, and warnings to print.
pub struct ConvertOutput {
    /// The encoded table (with its manifest).
    pub table: Vec<u8>,
    /// Coefficient textures: (path, EXR bytes).
    pub textures: Vec<(PathBuf, Vec<u8>)>,
    /// Every warning except the "outside the fit" ones, in input order.
    pub warnings: Vec<String>,
    /// One warning per light or material outside the bundle's fit, with its own one-bounce
    /// error (a command prints a summary of these, or all of them when asked).
    pub outside_fit: Vec<String>,
    /// The entries, for reporting.
    pub entries: Vec<Entry>,
}

impl ConvertRequest {
    /// The manifest of this request: bundle identity and hash, every input's hash, options.
    pub fn manifest(&self, bundle: &Bundle) -> Result<Manifest, ConvertError> {
        let mut inputs = Vec::new();
        for s in &self.materials {
            inputs.push(InputRef::new("material", s)?);
        }
        for s in &self.lights {
            inputs.push(InputRef::new("light", s)?);
        }
        for s in &self.rgb {
            inputs.push(InputRef {
                role: "rgb".into(),
                spec: s.clone(),
                sha256: None,
            });
        }
        for (role, paths) in [
            ("spectral-texture", &self.spectral_textures),
            ("spectral-stack", &self.spectral_stack),
            ("rgb-texture", &self.rgb_textures),
        ] {
            for p in paths {
                inputs.push(InputRef {
                    role: role.into(),
                    spec: p.display().to_string(),
                    sha256: Some(sha256_file(p)?),
                });
            }
        }
        Ok(Manifest {
            tool: "sharp convert".into(),
            tool_version: env!("CARGO_PKG_VERSION").into(),
            bundle: BundleRef {
                path: self.bundle_path.display().to_string(),
                checksum: bundle.checksum_hex(),
                sha256: sha256_file(&self.bundle_path)?,
                m: bundle.m(),
                grid: bundle.grid().to_string(),
            },
            inputs,
            options: vec![
                format!("format={}", self.format.name()),
                format!("strict={}", self.strict),
                format!(
                    "rgb_encoding={}",
                    self.rgb_encoding.map(|e| e.name()).unwrap_or("none")
                ),
                format!(
                    "rgb_upsampling=jakob-hanika-2019 {} {}^3 fit 360-830nm",
                    self.rgb_space.name,
                    if sharp_upsample::has_bundled_table(&self.rgb_space.name) {
                        sharp_upsample::BUNDLED_RESOLUTION
                    } else {
                        sharp_upsample::RUNTIME_RESOLUTION
                    }
                ),
                format!("texture_dir={}", self.texture_dir.display()),
                format!("texture_layout={}", self.texture_layout.name()),
            ],
        })
    }
}

/// True when `existing` (the bytes of a previous output) carries exactly `manifest`.
pub fn is_up_to_date(existing: &[u8], manifest: &Manifest) -> bool {
    crate::table::read_manifest(existing).as_ref() == Some(manifest)
}

/// Whether a spectrum matches the fitted one closely enough to be "the same" spectrum.
fn same_spectrum(a: &[f64], b: &[f64]) -> bool {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-12);
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-6 * scale)
}

/// Converts every input of `request` with `bundle`.
pub fn convert(bundle: &Bundle, request: &ConvertRequest) -> Result<ConvertOutput, ConvertError> {
    let manifest = request.manifest(bundle)?;
    let projector = Projector::from_bundle(bundle);
    let mut warnings = Vec::new();
    let mut outside_fit = Vec::new();
    let mut entries: Vec<Entry> = Vec::new();
    let mut seen: HashMap<(Role, String), String> = HashMap::new();
    let mut light_partners: Option<Partners> = None;
    let mut material_partners: Option<Partners> = None;

    // Every input resolved first (in command-line order: lights, materials, RGB colours).
    let mut inputs: Vec<(Role, String, Vec<Resolved>)> = Vec::new();
    for spec in &request.lights {
        inputs.push((
            Role::Light,
            spec.clone(),
            resolve(bundle, Role::Light, spec, request.strict, &mut warnings)?,
        ));
    }
    for spec in &request.materials {
        inputs.push((
            Role::Material,
            spec.clone(),
            resolve(bundle, Role::Material, spec, request.strict, &mut warnings)?,
        ));
    }
    for (spec, r) in request
        .rgb
        .iter()
        .zip(upsample_rgb(bundle, request, &mut warnings)?)
    {
        inputs.push((Role::Material, spec.clone(), vec![r]));
    }
    for (role, spec, resolved) in inputs {
        let spec = &spec;
        {
            for r in resolved {
                if let Some(first) = seen.insert((role, r.name.clone()), r.source.clone()) {
                    return Err(ConvertError::DuplicateName {
                        role: role.name(),
                        name: r.name,
                        first,
                        second: r.source,
                    });
                }
                let fitted = match role {
                    Role::Light => bundle.in_fit_light(&r.name),
                    Role::Material => bundle.in_fit_material(&r.name),
                };
                let embedded = fitted.and_then(|_| {
                    let i = match role {
                        Role::Light => bundle.lights().iter().position(|e| e.name == r.name)?,
                        Role::Material => {
                            bundle.materials().iter().position(|e| e.name == r.name)?
                        }
                    };
                    bundle.spectra().map(|s| match role {
                        Role::Light => s.lights[i].clone(),
                        Role::Material => s.materials[i].clone(),
                    })
                });
                let in_fit = match (&r.bundle_coefficients, fitted, &r.spectrum, &embedded) {
                    (Some(_), _, _, _) => true,
                    (None, Some(_), Some(s), Some(e)) => same_spectrum(s, e),
                    (None, Some(_), _, None) => true,
                    _ => false,
                };
                if fitted.is_some() && !in_fit {
                    warnings.push(format!(
                        "{} '{}' ({}) has the name of a fitted {} but a different spectrum: treated as outside the fit",
                        role.name(),
                        r.name,
                        r.source,
                        role.name()
                    ));
                }
                let coefficients = match (&r.bundle_coefficients, &r.spectrum) {
                    (Some(c), _) => c.clone(),
                    (None, Some(s)) => projector.project(s),
                    (None, None) => unreachable!("resolve returns a spectrum or coefficients"),
                };
                if coefficients.iter().any(|c| !c.is_finite()) {
                    return Err(ConvertError::Input {
                        spec: spec.clone(),
                        message: format!(
                            "{} '{}' projects to non-finite coefficients",
                            role.name(),
                            r.name
                        ),
                    });
                }
                let estimate = if in_fit {
                    None
                } else {
                    let s = r
                        .spectrum
                        .as_ref()
                        .expect("out-of-fit spectra come from data");
                    Some(match role {
                        Role::Material => material_estimate(
                            bundle,
                            light_partners.get_or_insert_with(|| bundle_lights(bundle)),
                            s,
                            &coefficients,
                        ),
                        Role::Light => light_estimate(
                            bundle,
                            material_partners.get_or_insert_with(|| bundle_materials(bundle)),
                            s,
                            &coefficients,
                        ),
                    })
                };
                if !in_fit
                    && let Some(w) = sharp_bundle::outside_constraint(
                        bundle,
                        role == Role::Light,
                        &r.name,
                        &coefficients,
                    )
                {
                    warnings.push(w);
                }
                if let Some(e) = &estimate {
                    outside_fit.push(format!(
                        "{} '{}' ({}) is not in the bundle's fit, so the bundle's accuracy claim does not cover it; its own one-bounce error against the bundle's {} {}: max ΔE00 {:.3} (against '{}'), mean {:.3}{}",
                        role.name(),
                        r.name,
                        r.source,
                        e.partners,
                        if role == Role::Material { "lights" } else { "materials" },
                        e.max_de00,
                        e.worst_partner,
                        e.mean_de00,
                        if e.partners_reconstructed { " (partner spectra reconstructed from the bundle's coefficients: approximate)" } else { "" }
                    ));
                }
                entries.push(Entry {
                    role,
                    name: r.name,
                    source: r.source,
                    in_fit,
                    coefficients,
                    estimate,
                });
            }
        }
    }
    if request.strict && !(warnings.is_empty() && outside_fit.is_empty()) {
        warnings.extend(outside_fit);
        return Err(ConvertError::Strict(warnings));
    }
    let (records, texture_bytes) = convert_textures(bundle, request, &mut warnings)?;
    if request.strict && !warnings.is_empty() {
        return Err(ConvertError::Strict(warnings));
    }
    let table = encode(request.format, &manifest, bundle.m(), &entries, &records);
    Ok(ConvertOutput {
        table,
        textures: texture_bytes,
        warnings,
        outside_fit,
        entries,
    })
}

type Textures = (Vec<TextureRecord>, Vec<(PathBuf, Vec<u8>)>);

/// Output path of a texture: `<texture_dir>/<stem>.sharp.exr` (or `.sharp.rgba.exr`,
/// `.sharp.h8.exr`).
fn texture_output(request: &ConvertRequest, stem: &str) -> PathBuf {
    request
        .texture_dir
        .join(format!("{stem}{}", request.texture_layout.suffix()))
}

fn stem(p: &Path) -> String {
    p.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "texture".into())
}

/// The name of a stack's output: the common prefix of its file names, without trailing
/// separators (`wall_400nm.exr`, `wall_410nm.exr` -> `wall`).
fn stack_stem(paths: &[PathBuf]) -> String {
    let names: Vec<String> = paths.iter().map(|p| stem(p)).collect();
    let mut prefix = names[0].clone();
    for n in &names[1..] {
        while !n.starts_with(&prefix) {
            prefix.pop();
        }
    }
    let trimmed = prefix.trim_end_matches(|c: char| c.is_ascii_digit() || "._- ".contains(c));
    if trimmed.is_empty() {
        "stack".into()
    } else {
        trimmed.to_string()
    }
}

fn convert_textures(
    bundle: &Bundle,
    request: &ConvertRequest,
    warnings: &mut Vec<String>,
) -> Result<Textures, ConvertError> {
    let mut records = Vec::new();
    let mut bytes = Vec::new();
    let mut push = |input: String,
                    out: PathBuf,
                    img: texture::CoefficientImage,
                    records: &mut Vec<TextureRecord>|
     -> Result<(), ConvertError> {
        let b = texture::encode_coefficient_texture(&img, request.texture_layout).map_err(|m| {
            ConvertError::Texture {
                path: out.clone(),
                message: m,
            }
        })?;
        records.push(TextureRecord {
            input,
            output: out.display().to_string(),
            width: img.width,
            height: img.height,
        });
        bytes.push((out, b));
        Ok(())
    };
    for p in &request.spectral_textures {
        let img = texture::read_spectral_exr(p, warnings)?;
        let c = texture::spectral_to_coefficients(p, &img, bundle, request.strict, warnings)?;
        push(
            p.display().to_string(),
            texture_output(request, &stem(p)),
            c,
            &mut records,
        )?;
    }
    if !request.spectral_stack.is_empty() {
        let img = texture::read_spectral_stack(&request.spectral_stack)?;
        let first = &request.spectral_stack[0];
        let c = texture::spectral_to_coefficients(first, &img, bundle, request.strict, warnings)?;
        let input = request
            .spectral_stack
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(" ");
        push(
            input,
            texture_output(request, &stack_stem(&request.spectral_stack)),
            c,
            &mut records,
        )?;
    }
    if !request.rgb_textures.is_empty() {
        let Some(encoding) = request.rgb_encoding else {
            return Err(ConvertError::Rgb(
                "RGB textures need --rgb-encoding linear|srgb|rec2020|gamma26|acescct (the file alone does not say which)"
                    .into(),
            ));
        };
        let up = upsampler(request)?;
        for p in &request.rgb_textures {
            let (w, h, rgb) = texture::read_rgb_texture(p, encoding)?;
            let (c, clamped) = texture::rgb_to_coefficients(p, w, h, &rgb, &up, bundle)?;
            if clamped > 0 {
                warnings.push(format!("{}: {clamped} pixel(s) outside [0, 1] after decoding were clamped (a reflectance cannot exceed 1)", p.display()));
            }
            push(
                p.display().to_string(),
                texture_output(request, &stem(p)),
                c,
                &mut records,
            )?;
        }
    }
    let mut seen = std::collections::HashSet::new();
    for r in &records {
        if !seen.insert(r.output.clone()) {
            return Err(ConvertError::Texture {
                path: PathBuf::from(&r.output),
                message: "two input textures would write the same output".into(),
            });
        }
    }
    Ok((records, bytes))
}

/// The upsampler of the request's RGB space.
fn upsampler(request: &ConvertRequest) -> Result<sharp_upsample::Upsampler, ConvertError> {
    sharp_upsample::Upsampler::for_space(&request.rgb_space.name)
        .map_err(|e| ConvertError::Rgb(e.to_string()))
}

/// Upsamples every `--rgb` colour to a reflectance on the bundle grid.
fn upsample_rgb(
    bundle: &Bundle,
    request: &ConvertRequest,
    warnings: &mut Vec<String>,
) -> Result<Vec<Resolved>, ConvertError> {
    if request.rgb.is_empty() {
        return Ok(Vec::new());
    }
    let Some(encoding) = request.rgb_encoding else {
        return Err(ConvertError::Rgb(
            "RGB inputs need --rgb-encoding linear|srgb|rec2020|gamma26|acescct (the values alone do not say which)".into(),
        ));
    };
    let up = upsampler(request)?;
    let wl = bundle.grid().wavelengths();
    let mut out = Vec::new();
    for spec in &request.rgb {
        let encoded = parse_rgb(spec)?;
        let linear = encoded.map(|v| encoding.decode(v));
        if linear.iter().any(|v| !(0.0..=1.0).contains(v)) {
            warnings.push(format!("rgb {spec}: linear value {linear:?} is outside [0, 1] and was clamped: a reflectance cannot exceed 1"));
        }
        let (poly, residual) = up.reflectance(linear);
        if residual > 0.05 {
            warnings.push(format!(
                "rgb {spec}: the upsampled spectrum misses the colour by {residual:.3} ΔE76"
            ));
        }
        out.push(Resolved {
            name: format!("rgb({spec})"),
            source: format!(
                "rgb:{}{} {spec}; jakob-hanika c = [{:e}, {:e}, {:e}] over t = (λ - 380 nm) / 400 nm",
                encoding.name(),
                space_suffix(&request.rgb_space),
                poly.c[0],
                poly.c[1],
                poly.c[2]
            ),
            spectrum: Some(poly.sample(&wl)),
            bundle_coefficients: None,
        });
    }
    Ok(out)
}

/// ` in SPACE` for RGB inputs outside linear sRGB (the sRGB sources read as before).
fn space_suffix(space: &sharp_colour::RgbSpace) -> String {
    if space.name == "srgb-linear" {
        String::new()
    } else {
        format!(" in {}", space.name)
    }
}

/// The directory textures are written to by default: the table's directory.
pub fn default_texture_dir(out: &Path) -> PathBuf {
    match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}
