//! Textures: multispectral images (an OpenEXR in the spectral layout of Fichet et al. 2021,
//! `S0.560,5nm` / `T.560,5nm`, or with channels named like `400nm`; or a stack of
//! single-channel images with the wavelength in each file name) and RGB images
//! (PNG, EXR), converted pixel by pixel to m-channel coefficient EXRs with channels
//! `sharp.0` ... `sharp.{m-1}` (32-bit float).
//!
//! A multispectral texture's wavelengths rarely equal the bundle grid, so the resampling of
//! `sharp_spectra::resample::to_grid` (linear in the values) is applied once to unit impulses
//! to build an n x w matrix W; every pixel is then `pinv * W * v`, one m x w product.

use crate::ConvertError;
use crate::rgb::RgbEncoding;
use exr::prelude::{
    AnyChannel, AnyChannels, Encoding, FlatSamples, Image, Layer, LayerAttributes,
    ReadChannels as _, ReadLayers as _, SmallVec, WritableImage,
};
use sharp_bundle::Bundle;
use sharp_spectra::TabulatedSpectrum;
use sharp_spectra::resample::{ResampleOptions, to_grid};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// A multispectral image: `pixels[(y * width + x) * w + k]` is the value at wavelength k.
#[derive(Clone, Debug, PartialEq)]
pub struct SpectralImage {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Channel wavelengths (nm), increasing.
    pub wavelengths: Vec<f64>,
    /// Pixel-major values.
    pub pixels: Vec<f64>,
}

/// An m-channel coefficient image, pixel-major.
#[derive(Clone, Debug, PartialEq)]
pub struct CoefficientImage {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Coefficients per pixel.
    pub m: usize,
    /// `data[(y * width + x) * m + j]`.
    pub data: Vec<f32>,
}

fn texture_err(path: &Path, message: impl Into<String>) -> ConvertError {
    ConvertError::Texture {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// The wavelength in a channel or file name: a number directly followed by `nm` (`400nm`,
/// `spectral.402.5nm`, `wall_550nm.exr`), or `None`.
pub fn wavelength_from_name(name: &str) -> Option<f64> {
    let lower = name.to_ascii_lowercase();
    let bytes = lower.as_bytes();
    let mut found = None;
    let mut search = 0;
    while let Some(pos) = lower[search..].find("nm") {
        let end = search + pos;
        let mut start = end;
        while start > 0 && (bytes[start - 1].is_ascii_digit() || bytes[start - 1] == b'.') {
            start -= 1;
        }
        // A leading '.' is a separator (`spectral.400nm`), not a decimal point.
        while start < end && bytes[start] == b'.' {
            start += 1;
        }
        if start < end
            && let Ok(v) = lower[start..end].parse::<f64>()
        {
            found = Some(v);
        }
        search = end + 2;
    }
    found
}

/// Most bytes a decoded texture may take (pixels x channels x sample size), checked before
/// the pixel buffer is allocated: a 50-byte PNG can declare 100000 x 100000 pixels.
pub const MAX_DECODED_TEXTURE_BYTES: usize = 4 << 30;

/// The bytes of a texture file: a regular file within the texture limit of `sharp-io`.
fn read_texture_bytes(path: &Path) -> Result<Vec<u8>, ConvertError> {
    sharp_io::read_bounded(path, sharp_io::InputKind::Texture)
        .map_err(|e| texture_err(path, e.message().to_string()))
}

fn read_exr(path: &Path) -> Result<Image<Layer<AnyChannels<FlatSamples>>>, ConvertError> {
    let bytes = read_texture_bytes(path)?;
    exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_buffered(std::io::Cursor::new(bytes))
        .map_err(|e| texture_err(path, format!("cannot read OpenEXR: {e}")))
}

/// Reads a multispectral OpenEXR.
///
/// Channels in the layout of Fichet, Pacanowski and Wilkie (JCGT 2021,
/// [`sharp_spectra::fichet`]) come first: emissive `S0.<quantity>` or reflective
/// `T.<quantity>` bands (decimal comma or point, any SI length or frequency unit). The other
/// Stokes components (`S1`..`S3`) and bi-spectral `T.<a>.<b>` entries are ignored with a
/// warning (sharp carries unpolarised, non-fluorescent spectra). A file with neither uses the
/// older names with the wavelength before `nm` (`400nm`, `spectral.402.5nm`). Channels
/// without a wavelength (`R`, `G`, `B`, `A`, a preview) are ignored with one warning.
pub fn read_spectral_exr(
    path: &Path,
    warnings: &mut Vec<String>,
) -> Result<SpectralImage, ConvertError> {
    use sharp_spectra::fichet::{SpectralChannel, parse_channel};
    let image = read_exr(path)?;
    let layer = &image.layer_data;
    let (width, height) = (layer.size.width(), layer.size.height());
    let values = |ch: &AnyChannel<FlatSamples>| -> Vec<f64> {
        ch.sample_data.values_as_f32().map(f64::from).collect()
    };
    let (mut emissive, mut reflective, mut legacy) = (Vec::new(), Vec::new(), Vec::new());
    let (mut polarised, mut bispectral, mut ignored) = (Vec::new(), Vec::new(), Vec::new());
    for ch in &layer.channel_data.list {
        let name = ch.name.to_string();
        match parse_channel(&name) {
            Err(e) => {
                return Err(texture_err(
                    path,
                    format!("channel '{name}' (spectral OpenEXR layout): {e}"),
                ));
            }
            Ok(Some(SpectralChannel::Emissive { stokes: 0, nm })) => {
                emissive.push((nm, values(ch), name))
            }
            Ok(Some(SpectralChannel::Emissive { .. })) => polarised.push(name),
            Ok(Some(SpectralChannel::Reflective { nm })) => reflective.push((nm, values(ch), name)),
            Ok(Some(SpectralChannel::Bispectral { .. })) => bispectral.push(name),
            Ok(None) => match wavelength_from_name(&name) {
                Some(nm) => legacy.push((nm, values(ch), name)),
                None => ignored.push(name),
            },
        }
    }
    let quoted = |names: &[String]| {
        let mut v: Vec<String> = names.iter().take(4).map(|n| format!("'{n}'")).collect();
        if names.len() > 4 {
            v.push(format!("... ({} in all)", names.len()));
        }
        v.join(", ")
    };
    if let (Some(e), Some(r)) = (emissive.first(), reflective.first()) {
        return Err(texture_err(
            path,
            format!(
                "channels '{}' (emissive S0) and '{}' (reflective T) are both present: a texture is one or the other",
                e.2, r.2
            ),
        ));
    }
    if !polarised.is_empty() {
        warnings.push(format!(
            "{}: Stokes components S1-S3 are not supported (sharp carries unpolarised light); channels {} are ignored and S0 is used",
            path.display(),
            quoted(&polarised)
        ));
    }
    if !bispectral.is_empty() {
        warnings.push(format!(
            "{}: bi-spectral (fluorescent) channels are not supported; channels {} are ignored",
            path.display(),
            quoted(&bispectral)
        ));
    }
    let layout = if emissive.is_empty() {
        reflective
    } else {
        emissive
    };
    let bands = if layout.is_empty() {
        legacy
    } else {
        if !legacy.is_empty() {
            let names: Vec<String> = legacy.iter().map(|b| b.2.clone()).collect();
            warnings.push(format!(
                "{}: channels {} are outside the spectral layout of the S0/T channels and are ignored",
                path.display(),
                quoted(&names)
            ));
        }
        layout
    };
    if !ignored.is_empty() {
        warnings.push(format!(
            "{}: channel(s) {} have no wavelength in their name and are ignored",
            path.display(),
            quoted(&ignored)
        ));
    }
    assemble(
        path,
        width,
        height,
        bands.into_iter().map(|(nm, v, _)| (nm, v)).collect(),
    )
}

/// Reads a stack of single-channel images (OpenEXR, or 8/16-bit grey PNG scaled to 0..1),
/// each with its wavelength in the file name.
pub fn read_spectral_stack(paths: &[PathBuf]) -> Result<SpectralImage, ConvertError> {
    let first = paths.first().ok_or_else(|| ConvertError::Input {
        spec: "--spectral-stack".into(),
        message: "no files".into(),
    })?;
    let mut bands = Vec::new();
    let mut size = None;
    for p in paths {
        let stem = p
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let nm = wavelength_from_name(&stem)
            .ok_or_else(|| texture_err(p, "no wavelength (e.g. `_550nm`) in the file name"))?;
        let (w, h, values) = read_single_channel(p)?;
        match size {
            None => size = Some((w, h)),
            Some(s) if s != (w, h) => {
                return Err(texture_err(
                    p,
                    format!(
                        "{w} x {h} pixels, the first image of the stack has {} x {}",
                        s.0, s.1
                    ),
                ));
            }
            _ => {}
        }
        bands.push((nm, values));
    }
    let (w, h) = size.expect("at least one file");
    assemble(first, w, h, bands)
}

fn read_single_channel(path: &Path) -> Result<(usize, usize, Vec<f64>), ConvertError> {
    if is_png(path) {
        let (w, h, channels, values) = read_png(path)?;
        if channels != 1 {
            return Err(texture_err(
                path,
                format!("a spectral stack needs grey images, this PNG has {channels} channels"),
            ));
        }
        return Ok((w, h, values));
    }
    let image = read_exr(path)?;
    let layer = &image.layer_data;
    if layer.channel_data.list.len() != 1 {
        return Err(texture_err(
            path,
            format!(
                "a spectral stack needs single-channel images, this one has {}",
                layer.channel_data.list.len()
            ),
        ));
    }
    let v = layer.channel_data.list[0]
        .sample_data
        .values_as_f32()
        .map(f64::from)
        .collect();
    Ok((layer.size.width(), layer.size.height(), v))
}

fn assemble(
    path: &Path,
    width: usize,
    height: usize,
    mut bands: Vec<(f64, Vec<f64>)>,
) -> Result<SpectralImage, ConvertError> {
    if bands.len() < 2 {
        return Err(texture_err(
            path,
            format!(
                "{} wavelength channel(s): a spectral texture needs at least 2 (named like `T.400nm`, `S0.400nm` or `400nm`)",
                bands.len()
            ),
        ));
    }
    bands.sort_by(|a, b| a.0.total_cmp(&b.0));
    for w in bands.windows(2) {
        if w[0].0 == w[1].0 {
            return Err(texture_err(path, format!("two channels at {} nm", w[0].0)));
        }
    }
    let count = width * height;
    let nw = bands.len();
    let mut pixels = vec![0.0; count * nw];
    for (k, (nm, values)) in bands.iter().enumerate() {
        for (p, v) in values.iter().enumerate() {
            if !v.is_finite() {
                return Err(texture_err(
                    path,
                    format!(
                        "pixel ({}, {}) of the {nm} nm channel is not finite",
                        p % width,
                        p / width
                    ),
                ));
            }
            pixels[p * nw + k] = *v;
        }
    }
    Ok(SpectralImage {
        width,
        height,
        wavelengths: bands.into_iter().map(|b| b.0).collect(),
        pixels,
    })
}

/// Converts a multispectral image with `bundle`; resampling warnings go to `warnings`.
pub fn spectral_to_coefficients(
    path: &Path,
    image: &SpectralImage,
    bundle: &Bundle,
    strict: bool,
    warnings: &mut Vec<String>,
) -> Result<CoefficientImage, ConvertError> {
    let grid = bundle.grid();
    let (n, nw, m) = (grid.len(), image.wavelengths.len(), bundle.m());
    // W: n x nw, column k = the grid spectrum of a unit impulse at wavelength k. The impulse
    // rides on a constant 1 (and the constant's own resampling is subtracted) because the
    // resampler clamps Sprague undershoot of non-negative data to 0, which would cut the
    // negative lobes of a bare impulse and make W wrong for every pixel.
    let opts = ResampleOptions {
        strict,
        ..Default::default()
    };
    let resample =
        |values: Vec<f64>| -> Result<(Vec<f64>, Vec<sharp_spectra::Diagnostic>), ConvertError> {
            let t = TabulatedSpectrum {
                name: format!("{}", path.display()),
                wavelengths_nm: image.wavelengths.clone(),
                values,
            };
            let (s, d) = to_grid(&t, &grid, &opts).map_err(|e| texture_err(path, e.to_string()))?;
            Ok((s.values, d))
        };
    let (base, diags) = resample(vec![1.0; nw])?;
    warnings.extend(
        diags
            .iter()
            .map(|d| format!("{}: {}", path.display(), d.message)),
    );
    let mut w = nalgebra::DMatrix::zeros(n, nw);
    for k in 0..nw {
        let mut values = vec![1.0; nw];
        values[k] += 1.0;
        let (s, _) = resample(values)?;
        for i in 0..n {
            w[(i, k)] = s[i] - base[i];
        }
    }
    let p = &bundle.basis().pinv * w; // m x nw
    let count = image.width * image.height;
    let mut data = vec![0.0f32; count * m];
    let pixels = nalgebra::DMatrixView::from_slice(&image.pixels, nw, count);
    let coeffs = &p * pixels; // m x count, column-major = pixel-major
    for (o, c) in data.iter_mut().zip(coeffs.iter()) {
        *o = *c as f32;
    }
    if data.iter().any(|v| !v.is_finite()) {
        return Err(texture_err(
            path,
            "coefficients overflow f32 (pixel values too large)",
        ));
    }
    Ok(CoefficientImage {
        width: image.width,
        height: image.height,
        m,
        data,
    })
}

fn is_png(path: &Path) -> bool {
    path.extension()
        .map(|e| e.eq_ignore_ascii_case("png"))
        .unwrap_or(false)
}

/// (width, height, channels, values 0..1 channel-interleaved) of an 8- or 16-bit PNG.
fn read_png(path: &Path) -> Result<(usize, usize, usize, Vec<f64>), ConvertError> {
    decode_png(path, read_texture_bytes(path)?)
}

/// Decodes an 8- or 16-bit PNG held in memory (`path` names it in errors): (width, height,
/// channels, values 0..1 channel-interleaved). The decoded size is checked against
/// [`MAX_DECODED_TEXTURE_BYTES`] before the pixel buffer exists.
pub fn decode_png(
    path: &Path,
    bytes: Vec<u8>,
) -> Result<(usize, usize, usize, Vec<f64>), ConvertError> {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder
        .read_info()
        .map_err(|e| texture_err(path, format!("cannot read PNG: {e}")))?;
    let size = reader.output_buffer_size();
    if size > MAX_DECODED_TEXTURE_BYTES {
        let info = reader.info();
        return Err(texture_err(
            path,
            format!(
                "PNG of {}x{} pixels decodes to {size} bytes, more than the {MAX_DECODED_TEXTURE_BYTES}-byte limit",
                info.width, info.height
            ),
        ));
    }
    let mut buf = vec![0; size];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| texture_err(path, format!("cannot decode PNG: {e}")))?;
    let channels = info.color_type.samples();
    let (w, h) = (info.width as usize, info.height as usize);
    let values: Vec<f64> = match info.bit_depth {
        png::BitDepth::Sixteen => buf[..info.buffer_size()]
            .chunks_exact(2)
            .map(|c| u16::from_be_bytes([c[0], c[1]]) as f64 / 65535.0)
            .collect(),
        png::BitDepth::Eight => buf[..info.buffer_size()]
            .iter()
            .map(|&v| v as f64 / 255.0)
            .collect(),
        other => {
            return Err(texture_err(
                path,
                format!("unsupported PNG bit depth {other:?}"),
            ));
        }
    };
    Ok((w, h, channels, values))
}

/// Reads an RGB texture (PNG: grey, grey+alpha, RGB or RGBA; EXR: channels R, G, B) as
/// linear RGB, decoding with `encoding`. Returns (width, height, pixel-major RGB).
pub fn read_rgb_texture(
    path: &Path,
    encoding: RgbEncoding,
) -> Result<(usize, usize, Vec<[f64; 3]>), ConvertError> {
    let (w, h, rgb) = if is_png(path) {
        let (w, h, channels, v) = read_png(path)?;
        let rgb: Vec<[f64; 3]> = v
            .chunks_exact(channels)
            .map(|p| match channels {
                1 | 2 => [p[0]; 3],
                _ => [p[0], p[1], p[2]],
            })
            .collect();
        (w, h, rgb)
    } else {
        let image = read_exr(path)?;
        let layer = &image.layer_data;
        let find = |n: &str| {
            layer.channel_data.list.iter().find(|c| {
                c.name.to_string().eq_ignore_ascii_case(n)
                    || c.name
                        .to_string()
                        .to_ascii_lowercase()
                        .ends_with(&format!(".{}", n.to_ascii_lowercase()))
            })
        };
        let (Some(r), Some(g), Some(b)) = (find("R"), find("G"), find("B")) else {
            return Err(texture_err(
                path,
                "an RGB OpenEXR needs channels R, G and B",
            ));
        };
        let (r, g, b): (Vec<f32>, Vec<f32>, Vec<f32>) = (
            r.sample_data.values_as_f32().collect(),
            g.sample_data.values_as_f32().collect(),
            b.sample_data.values_as_f32().collect(),
        );
        let rgb = (0..r.len())
            .map(|i| [r[i] as f64, g[i] as f64, b[i] as f64])
            .collect();
        (layer.size.width(), layer.size.height(), rgb)
    };
    let mut out = Vec::with_capacity(rgb.len());
    for (i, p) in rgb.into_iter().enumerate() {
        if p.iter().any(|v| !v.is_finite()) {
            return Err(texture_err(
                path,
                format!("pixel ({}, {}) is not finite", i % w, i / w),
            ));
        }
        out.push(p.map(|v| encoding.decode(v)));
    }
    Ok((w, h, out))
}

/// Converts linear RGB pixels: Jakob-Hanika upsampling (each distinct colour once), then
/// projection. Returns the image and the number of pixels clamped into [0, 1].
pub fn rgb_to_coefficients(
    path: &Path,
    width: usize,
    height: usize,
    rgb: &[[f64; 3]],
    up: &sharp_upsample::Upsampler,
    bundle: &Bundle,
) -> Result<(CoefficientImage, usize), ConvertError> {
    let m = bundle.m();
    let wl = bundle.grid().wavelengths();
    let mut cache: HashMap<[u64; 3], Vec<f32>> = HashMap::new();
    let mut data = Vec::with_capacity(rgb.len() * m);
    let mut clamped = 0;
    for p in rgb {
        if p.iter().any(|v| !(0.0..=1.0).contains(v)) {
            clamped += 1;
        }
        let key = p.map(|v| v.clamp(0.0, 1.0).to_bits());
        let c = cache.entry(key).or_insert_with(|| {
            let (poly, _) = up.reflectance(p.map(|v| v.clamp(0.0, 1.0)));
            bundle
                .project(&poly.sample(&wl))
                .into_iter()
                .map(|v| v as f32)
                .collect()
        });
        data.extend_from_slice(c);
    }
    if data.iter().any(|v| !v.is_finite()) {
        return Err(texture_err(path, "non-finite coefficients"));
    }
    Ok((
        CoefficientImage {
            width,
            height,
            m,
            data,
        },
        clamped,
    ))
}

/// Encodes a coefficient image as an OpenEXR with channels `sharp.0` ... `sharp.{m-1}` (f32,
/// ZIP compression; EXR stores channels sorted by name, readers look them up by name).
pub fn encode_coefficient_exr(image: &CoefficientImage) -> Result<Vec<u8>, String> {
    let count = image.width * image.height;
    let channels: Vec<AnyChannel<FlatSamples>> = (0..image.m)
        .map(|j| {
            let values: Vec<f32> = (0..count).map(|p| image.data[p * image.m + j]).collect();
            AnyChannel::new(format!("sharp.{j}").as_str(), FlatSamples::F32(values))
        })
        .collect();
    encode_layer(image, LayerAttributes::named("sharp"), channels)
}

/// One OpenEXR layer of `image`'s size with `attributes` and `channels` (sorted by name, as
/// EXR stores them), ZIP compression, encoded in memory: what every coefficient layout writes.
fn encode_layer(
    image: &CoefficientImage,
    attributes: LayerAttributes,
    channels: Vec<AnyChannel<FlatSamples>>,
) -> Result<Vec<u8>, String> {
    let layer = Layer::new(
        (image.width, image.height),
        attributes,
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(SmallVec::from_vec(channels)),
    );
    let mut buf = std::io::Cursor::new(Vec::new());
    Image::from_layer(layer)
        .write()
        .to_buffered(&mut buf)
        .map_err(|e| format!("cannot encode OpenEXR: {e}"))?;
    Ok(buf.into_inner())
}

/// How a coefficient texture is laid out in its OpenEXR file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum TextureLayout {
    /// One f32 channel per coefficient, `sharp.0` ... `sharp.{m-1}` (`<stem>.sharp.exr`).
    #[default]
    Channels,
    /// As the generated shaders read it (`sharp codegen --texture-fetch`): ceil(m/4) RGBA f32
    /// layers `c0` ... `c{K-1}`, channels `c<j>.R`, `c<j>.G`, `c<j>.B`, `c<j>.A` holding
    /// coefficients 4j, 4j+1, 4j+2, 4j+3 (zero past m): layer j is array layer j of the
    /// `texture_2d_array` / `sampler2DArray` that `sharp_fetch` reads into field `c<j>` of
    /// `SharpCoefficients` (`<stem>.sharp.rgba.exr`).
    Rgba,
    /// The half-float packing `rgba32ui-h8` that `sharp_fetch_h8` reads (`sharp codegen
    /// --texture-fetch`): ceil(m/8) layers `h0` ... `h{L-1}` of four 32-bit UINT channels
    /// `h<l>.R`, `h<l>.G`, `h<l>.B`, `h<l>.A`; channel c of layer l holds coefficient 8l + 2c
    /// as an IEEE half float (rounded to nearest even) in its low 16 bits and 8l + 2c + 1 in
    /// its high 16 bits (zero past m). Upload layer l as array layer l of an `rgba32uint`
    /// `texture_2d_array<u32>` / `usampler2DArray` (`<stem>.sharp.h8.exr`).
    Rgba32uiH8,
}

impl TextureLayout {
    /// `channels`, `rgba` or `rgba32ui-h8`.
    pub fn name(self) -> &'static str {
        match self {
            TextureLayout::Channels => "channels",
            TextureLayout::Rgba => "rgba",
            TextureLayout::Rgba32uiH8 => H8_LAYOUT_NAME,
        }
    }

    /// The file-name suffix of this layout: `.sharp.exr`, `.sharp.rgba.exr` or
    /// `.sharp.h8.exr`.
    pub fn suffix(self) -> &'static str {
        match self {
            TextureLayout::Channels => ".sharp.exr",
            TextureLayout::Rgba => ".sharp.rgba.exr",
            TextureLayout::Rgba32uiH8 => ".sharp.h8.exr",
        }
    }
}

/// RGBA lane names of a packed layer, in lane order (lane l holds coefficient 4j + l).
pub const RGBA_LANES: [&str; 4] = ["R", "G", "B", "A"];

/// Name of the half-float packing (the same as `sharp_codegen::H8_LAYOUT_NAME`, which a test
/// keeps equal; this crate does not depend on the code generator).
pub const H8_LAYOUT_NAME: &str = "rgba32ui-h8";

/// Encodes a coefficient image in `layout` (see [`TextureLayout`]).
pub fn encode_coefficient_texture(
    image: &CoefficientImage,
    layout: TextureLayout,
) -> Result<Vec<u8>, String> {
    match layout {
        TextureLayout::Channels => encode_coefficient_exr(image),
        TextureLayout::Rgba => encode_packed_exr(image),
        TextureLayout::Rgba32uiH8 => encode_h8_exr(image),
    }
}

/// Two coefficients as one channel word of the half-float packing: `lo` rounded to an IEEE
/// half float (nearest, ties to even) in bits 0..16, `hi` in bits 16..32.
pub fn pack_half2(lo: f32, hi: f32) -> u32 {
    u32::from(half::f16::from_f32(lo).to_bits())
        | (u32::from(half::f16::from_f32(hi).to_bits()) << 16)
}

/// Encodes a coefficient image in the half-float packing ([`TextureLayout::Rgba32uiH8`]): one
/// OpenEXR of `ceil(m/8)` layers of four UINT channels, ZIP compression, with the
/// attributes `sharpCoefficientCount` (m) and `sharpPacking` (`rgba32ui-h8`).
pub fn encode_h8_exr(image: &CoefficientImage) -> Result<Vec<u8>, String> {
    let count = image.width * image.height;
    let layers = image.m.div_ceil(8);
    let value = |p: usize, i: usize| {
        if i < image.m {
            image.data[p * image.m + i]
        } else {
            0.0
        }
    };
    let mut channels: Vec<AnyChannel<FlatSamples>> = Vec::with_capacity(4 * layers);
    for l in 0..layers {
        for (c, name) in RGBA_LANES.iter().enumerate() {
            let i = 8 * l + 2 * c;
            let words: Vec<u32> = (0..count)
                .map(|p| pack_half2(value(p, i), value(p, i + 1)))
                .collect();
            channels.push(AnyChannel::new(
                format!("h{l}.{name}").as_str(),
                FlatSamples::U32(words),
            ));
        }
    }
    let mut attributes = LayerAttributes::named("sharp");
    attributes.other.insert(
        exr::prelude::Text::new_or_panic("sharpCoefficientCount"),
        exr::meta::attribute::AttributeValue::I32(image.m as i32),
    );
    attributes.other.insert(
        exr::prelude::Text::new_or_panic("sharpPacking"),
        exr::meta::attribute::AttributeValue::Text(exr::prelude::Text::new_or_panic(
            H8_LAYOUT_NAME,
        )),
    );
    encode_layer(image, attributes, channels)
}

/// Encodes a coefficient image packed as the shaders read it ([`TextureLayout::Rgba`]): one
/// OpenEXR of `ceil(m/4)` RGBA f32 layers, ZIP compression.
pub fn encode_packed_exr(image: &CoefficientImage) -> Result<Vec<u8>, String> {
    let count = image.width * image.height;
    let k = image.m.div_ceil(4);
    let mut channels: Vec<AnyChannel<FlatSamples>> = Vec::with_capacity(4 * k);
    for j in 0..k {
        for (lane, name) in RGBA_LANES.iter().enumerate() {
            let i = 4 * j + lane;
            let values: Vec<f32> = if i < image.m {
                (0..count).map(|p| image.data[p * image.m + i]).collect()
            } else {
                vec![0.0; count]
            };
            channels.push(AnyChannel::new(
                format!("c{j}.{name}").as_str(),
                FlatSamples::F32(values),
            ));
        }
    }
    let mut attributes = LayerAttributes::named("sharp");
    attributes.other.insert(
        exr::prelude::Text::new_or_panic("sharpCoefficientCount"),
        exr::meta::attribute::AttributeValue::I32(image.m as i32),
    );
    encode_layer(image, attributes, channels)
}
