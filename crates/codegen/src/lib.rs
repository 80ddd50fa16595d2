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

mod backends;
mod blob;
mod from_bundle;
mod glsl;
mod header;
mod identifier;
mod input;
mod literal;
mod packing;
mod wgsl;

pub use blob::{UNIFORM_LAYOUT_VERSION, table_blob, uniform_blob, uniform_blob_len};
pub use glsl::{GlslVersion, generate_glsl};
pub use identifier::{
    comment_text, constant_suffix, is_reserved_word, is_safe_comment, is_safe_identifier,
    unique_constants,
};
pub use input::{CodegenInput, MAX_COEFFICIENTS, NamedCoefficients};
pub use literal::f32_literal;
pub use packing::{pack, vec4_count};
pub use wgsl::generate_wgsl;

/// Name of the half-float packed texture layout `sharp_fetch_h8` reads: eight IEEE half floats
/// per `rgba32uint` texel, coefficient `8l + 2c` in the low and `8l + 2c + 1` in the high 16
/// bits of channel c of layer l (what WGSL `unpack2x16float` / GLSL `unpackHalf2x16` return
/// as `.x` / `.y`). The same name is used by `sharp bench gpu --packing` and
/// `sharp convert --texture-layout`.
pub const H8_LAYOUT_NAME: &str = "rgba32ui-h8";

/// Target shading language.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Language {
    /// WGSL (WebGPU).
    Wgsl,
    /// GLSL in the given dialect.
    Glsl(GlslVersion),
    /// HLSL (shader model 5.1), translated by naga's HLSL back end from the validated WGSL.
    Hlsl,
    /// Metal Shading Language 1.0, translated by naga's MSL back end from the validated WGSL.
    Msl,
}

impl Language {
    /// Short name used in headers and include guards (`WGSL`, `GLSL`, `HLSL`, `MSL`).
    pub fn short_name(self) -> &'static str {
        match self {
            Language::Wgsl => "WGSL",
            Language::Glsl(_) => "GLSL",
            Language::Hlsl => "HLSL",
            Language::Msl => "MSL",
        }
    }
}

/// Where `sharp_to_rgb` reads the display matrix M from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum MatrixSource {
    /// Compile-time constants `SHARP_TO_RGB_j` (the default): the shader belongs to one bundle.
    #[default]
    Constants,
    /// A uniform block (`SharpUniforms`, std140 = WGSL uniform layout) whose bytes
    /// [`uniform_blob`] writes: one compiled shader serves every bundle with the same number of
    /// `vec4`s. `group` is the WGSL `@group` / Vulkan `set`, `binding` the binding index.
    Uniform {
        /// Bind group (WGSL) / descriptor set (Vulkan GLSL); HLSL register space.
        group: u32,
        /// Binding index; HLSL register `b<binding>`.
        binding: u32,
    },
}

/// Everything that selects what [`generate_with`] writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Options {
    /// Output language.
    pub language: Language,
    /// Emit every light and material as constant tables (not with [`MatrixSource::Uniform`]).
    pub with_tables: bool,
    /// Include mode: text meant to be `#include`d (GLSL, HLSL, MSL: no `#version`, include
    /// guards) or concatenated in front of a shader (WGSL, which has no `#include`).
    pub include: bool,
    /// Where the display matrix comes from.
    pub matrix: MatrixSource,
    /// Emit `sharp_fetch` / `sharp_sample`, reading `SharpCoefficients` from a coefficient
    /// texture array whose layer j holds field `c<j>` (what `sharp convert` writes), and
    /// `sharp_fetch_h8`, reading the half-float packing [`H8_LAYOUT_NAME`] (unfiltered).
    pub texture_fetch: bool,
}

impl Options {
    /// Default options for `language`: constants, no tables, not include mode, no fetch helper.
    pub fn new(language: Language) -> Options {
        Options {
            language,
            with_tables: false,
            include: false,
            matrix: MatrixSource::Constants,
            texture_fetch: false,
        }
    }
}

/// Generates shader text for `input` in `language`; `with_tables` adds the light and material
/// coefficient tables. Same as [`generate_with`] with the other options at their defaults.
pub fn generate(
    input: &CodegenInput,
    language: Language,
    with_tables: bool,
) -> Result<String, CodegenError> {
    generate_with(
        input,
        &Options {
            with_tables,
            ..Options::new(language)
        },
    )
}

/// Generates shader text for `input` as `options` select.
pub fn generate_with(input: &CodegenInput, options: &Options) -> Result<String, CodegenError> {
    if options.with_tables && options.matrix != MatrixSource::Constants {
        return Err(CodegenError::Options(
            "constant tables tie the shader to one bundle, a uniform matrix is meant not to: \
             use the table blob (a storage buffer) with the uniform layout"
                .into(),
        ));
    }
    match options.language {
        Language::Wgsl => wgsl::generate(input, options),
        Language::Glsl(v) => glsl::generate(input, v, options),
        Language::Hlsl | Language::Msl => backends::generate(input, options),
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
    /// Options that cannot be combined.
    #[error("unsupported options: {0}")]
    Options(String),
    /// naga rejected the WGSL it was to translate, or its back end failed (a bug: report it).
    #[error("naga translation to {language} failed: {message}")]
    Translation {
        /// Target language.
        language: &'static str,
        /// naga's message.
        message: String,
    },
}
