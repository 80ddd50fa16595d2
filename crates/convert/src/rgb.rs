//! RGB inputs: colours given as `r,g,b` and their encoding, brought to reflectance spectra by
//! Jakob-Hanika upsampling before projection.

use crate::ConvertError;
use sharp_colour::srgb_decode;

/// How RGB values are encoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RgbEncoding {
    /// Linear sRGB values.
    Linear,
    /// sRGB transfer-function encoded (as in 8-bit PNGs and colour pickers).
    Srgb,
}

impl RgbEncoding {
    /// `linear` or `srgb`.
    pub fn name(self) -> &'static str {
        match self {
            RgbEncoding::Linear => "linear",
            RgbEncoding::Srgb => "srgb",
        }
    }

    /// Linear value of one encoded component.
    pub fn decode(self, v: f64) -> f64 {
        match self {
            RgbEncoding::Linear => v,
            RgbEncoding::Srgb => srgb_decode(v),
        }
    }
}

/// Parses `r,g,b` (three finite numbers).
pub fn parse_rgb(spec: &str) -> Result<[f64; 3], ConvertError> {
    let bad = |m: String| ConvertError::Input {
        spec: spec.to_string(),
        message: m,
    };
    let parts: Vec<&str> = spec.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(bad(format!(
            "expected three comma-separated numbers r,g,b, found {} value(s)",
            parts.len()
        )));
    }
    let mut out = [0.0; 3];
    for (i, p) in parts.iter().enumerate() {
        let v: f64 = p
            .parse()
            .map_err(|_| bad(format!("component {} ('{p}') is not a number", i + 1)))?;
        if !v.is_finite() {
            return Err(bad(format!("component {} is not finite", i + 1)));
        }
        out[i] = v;
    }
    Ok(out)
}
