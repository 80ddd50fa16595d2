//! Shader code for sharp bundles: GLSL and WGSL constants and functions that let a real-time
//! renderer carry m sharp coefficients instead of RGB.
//!
//! A generated file holds, for one bundle and one output space:
//! - `SHARP_M` and the packing of the m coefficients into `vec4`s (`SharpCoefficients`, fields
//!   `c0`, `c1`, ...; unused lanes zero);
//! - the 3 x m display matrix M as `mat4x3` blocks `SHARP_TO_RGB_j`;
//! - `sharp_mul` (light times material, one more bounce), `sharp_add`, `sharp_scale` and
//!   `sharp_to_rgb`;
//! - optionally (`with_tables`) every light and material of the bundle as constant arrays
//!   `SHARP_LIGHTS` / `SHARP_MATERIALS` with index constants named after the spectra.
//!
//! The input is a plain [`CodegenInput`] (filled from a bundle by
//! [`CodegenInput::from_bundle`], or built directly), so generation does not depend on how
//! coefficients were obtained.
//!
//! ```
//! use sharp_codegen::{generate, CodegenInput, Language, NamedCoefficients};
//! let input = CodegenInput {
//!     bundle_name: "example".into(),
//!     checksum_hex: "00".into(),
//!     format_version: "1.0".into(),
//!     grid: Default::default(),
//!     space: "srgb-linear".into(),
//!     to_rgb: [vec![1.0, 0.0, 0.0], vec![0.0, 1.0, 0.0], vec![0.0, 0.0, 1.0]],
//!     lights: vec![NamedCoefficients { name: "D65".into(), coefficients: vec![1.0, 1.0, 1.0] }],
//!     materials: vec![],
//! };
//! let wgsl = generate(&input, Language::Wgsl, true).unwrap();
//! assert!(wgsl.contains("fn sharp_mul("));
//! assert!(wgsl.contains("const SHARP_LIGHT_D65: u32 = 0u;"));
//! ```

mod from_bundle;
mod glsl;
mod header;
mod identifier;
mod input;
mod literal;
mod packing;
mod wgsl;

pub use glsl::{GlslVersion, generate_glsl};
pub use input::{CodegenInput, MAX_COEFFICIENTS, NamedCoefficients};
pub use literal::f32_literal;
pub use packing::{pack, vec4_count};
pub use wgsl::generate_wgsl;

/// Target shading language.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Language {
    /// WGSL (WebGPU).
    Wgsl,
    /// GLSL in the given dialect.
    Glsl(GlslVersion),
}

/// Generates shader text for `input` in `language`; `with_tables` adds the light and material
/// coefficient tables.
pub fn generate(
    input: &CodegenInput,
    language: Language,
    with_tables: bool,
) -> Result<String, CodegenError> {
    match language {
        Language::Wgsl => generate_wgsl(input, with_tables),
        Language::Glsl(v) => generate_glsl(input, v, with_tables),
    }
}

/// Why shader text could not be generated.
#[derive(Debug, thiserror::Error)]
pub enum CodegenError {
    /// m is 0 or larger than the generators pack.
    #[error("m = {0} is not supported: shaders pack 1 to {MAX_COEFFICIENTS} coefficients")]
    UnsupportedM(usize),
    /// Inconsistent matrix or table sizes.
    #[error("inconsistent bundle data: {0}")]
    Shape(String),
    /// A value is NaN or infinite.
    #[error("{what} is {value}, which cannot be written into a shader")]
    NonFinite {
        /// Which constant.
        what: String,
        /// The offending value.
        value: f64,
    },
    /// A value is finite in f64 but overflows f32.
    #[error("{what} = {value:e} does not fit in an f32")]
    OutOfF32Range {
        /// Which constant.
        what: String,
        /// The offending value.
        value: f64,
    },
}
