//! Filling a [`CodegenInput`] from a `.sharp` bundle.

use crate::input::{CodegenInput, NamedCoefficients};
use sharp_bundle::{Bundle, DisplaySpace};

impl CodegenInput {
    /// The constants of `bundle` for output space `space`; `bundle_name` is what the header
    /// calls the bundle (the format stores no name, so callers pass e.g. the file stem).
    pub fn from_bundle(bundle: &Bundle, bundle_name: &str, space: DisplaySpace) -> CodegenInput {
        let m = bundle.to_rgb(space);
        let (major, minor) = bundle.format_version();
        let table = |t: &[sharp_bundle::NamedCoefficients]| {
            t.iter()
                .map(|e| NamedCoefficients {
                    name: e.name.clone(),
                    coefficients: e.coeffs.clone(),
                })
                .collect()
        };
        CodegenInput {
            bundle_name: bundle_name.to_string(),
            checksum_hex: bundle.checksum_hex(),
            format_version: format!("{major}.{minor}"),
            grid: bundle.grid(),
            space: space.name().to_string(),
            to_rgb: [0, 1, 2].map(|r| m.row(r).iter().copied().collect()),
            lights: table(bundle.lights()),
            materials: table(bundle.materials()),
        }
    }
}
