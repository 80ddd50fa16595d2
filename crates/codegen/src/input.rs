//! What the generators need from a bundle, as plain data: keeping this apart from the bundle
//! file format lets shaders be generated (and tested) from any source of coefficients.

use crate::CodegenError;
use sharp_spectra::Grid;

/// Largest number of coefficients the generators pack (four `vec4`s).
pub const MAX_COEFFICIENTS: usize = 16;

/// The coefficients of one named light or material.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedCoefficients {
    /// The spectrum's name as stored in the bundle.
    pub name: String,
    /// Its m sharp coefficients.
    pub coefficients: Vec<f64>,
}

/// Everything a generated shader states: identity of the bundle, the display matrix for one
/// output space and (optionally used) coefficient tables.
#[derive(Clone, Debug, PartialEq)]
pub struct CodegenInput {
    /// Bundle name, written in the header comment.
    pub bundle_name: String,
    /// Bundle checksum as hex, written in the header comment.
    pub checksum_hex: String,
    /// Bundle format version (`major.minor`).
    pub format_version: String,
    /// Wavelength grid of the bundle's basis.
    pub grid: Grid,
    /// Output space name (`srgb-linear`, `rec2020`, `acescg`, `xyz`).
    pub space: String,
    /// The 3 x m matrix M from sharp coefficients to the output space, as three rows.
    pub to_rgb: [Vec<f64>; 3],
    /// Light coefficient table, in bundle order.
    pub lights: Vec<NamedCoefficients>,
    /// Material coefficient table, in bundle order.
    pub materials: Vec<NamedCoefficients>,
}

impl CodegenInput {
    /// Number of coefficients m.
    pub fn m(&self) -> usize {
        self.to_rgb[0].len()
    }

    /// Checks shapes (every row and table entry has m values, 1 <= m <= MAX_COEFFICIENTS);
    /// value checks (finite, f32 range) happen when the literals are printed.
    pub fn validate(&self) -> Result<(), CodegenError> {
        let m = self.m();
        if m == 0 || m > MAX_COEFFICIENTS {
            return Err(CodegenError::UnsupportedM(m));
        }
        for (r, row) in self.to_rgb.iter().enumerate() {
            if row.len() != m {
                return Err(CodegenError::Shape(format!(
                    "row {r} of the to-RGB matrix has {} columns, row 0 has {m}",
                    row.len()
                )));
            }
        }
        for (kind, table) in [("light", &self.lights), ("material", &self.materials)] {
            for e in table {
                if e.coefficients.len() != m {
                    return Err(CodegenError::Shape(format!(
                        "{kind} '{}' has {} coefficients, the bundle has m = {m}",
                        e.name,
                        e.coefficients.len()
                    )));
                }
            }
        }
        Ok(())
    }
}
