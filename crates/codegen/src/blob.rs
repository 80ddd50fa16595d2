//! The binary buffers a renderer uploads instead of compiling bundle constants into a shader:
//! the display matrix as the `SharpUniforms` uniform block and the coefficient tables as a
//! storage-buffer array of `SharpCoefficients`. All values are little-endian f32 / u32.

use crate::CodegenError;
use crate::input::CodegenInput;
use crate::literal::f32_literal;
use crate::packing::{pack, vec4_count};

/// Version of the `SharpUniforms` layout, stored in `info.x` of the blob.
pub const UNIFORM_LAYOUT_VERSION: u32 = 1;

/// Size in bytes of the `SharpUniforms` block for `k` vec4s: a `uvec4`, then 3k `vec4` rows.
/// Only `vec4`s, so std140, WGSL's uniform layout and HLSL cbuffer packing (naga's, DXC's and
/// glslang's) agree: no matrix padding or packing rule can differ.
pub fn uniform_blob_len(k: usize) -> usize {
    16 + 48 * k
}

/// The f32 a shader would hold for `value` (subnormals flushed, `-0` as `0`), or the error the
/// text generators give for it.
fn f32_of(value: f64, what: &str) -> Result<f32, CodegenError> {
    let text = f32_literal(value, what)?;
    // f32_literal prints 9 significant digits, which parse back to exactly the same f32.
    text.parse::<f32>()
        .map_err(|e| CodegenError::Shape(format!("{what}: {e}")))
}

/// The bytes of `SharpUniforms` for `input` (the `--uniform-blob` file): (layout version, m, k,
/// 0) as u32; then for block j in 0..k and row r in 0..3 a vec4 holding M[r][4j..4j+4] (zero
/// past m), element 3j + r at byte 16 + 16 (3j + r). Upload it to the uniform buffer the
/// generated `sharp_uniforms` binding names.
pub fn uniform_blob(input: &CodegenInput) -> Result<Vec<u8>, CodegenError> {
    input.validate()?;
    let m = input.m();
    let k = vec4_count(m);
    let mut out = Vec::with_capacity(uniform_blob_len(k));
    for v in [UNIFORM_LAYOUT_VERSION, m as u32, k as u32, 0] {
        out.extend(v.to_le_bytes());
    }
    for j in 0..k {
        for r in 0..3 {
            for c in 4 * j..4 * j + 4 {
                let v = if c < m { input.to_rgb[r][c] } else { 0.0 };
                out.extend(f32_of(v, &format!("M[{r}][{c}]"))?.to_le_bytes());
            }
        }
    }
    debug_assert_eq!(out.len(), uniform_blob_len(k));
    Ok(out)
}

/// The bytes of `array<SharpCoefficients>` (std430 / WGSL storage layout: 16 k bytes per entry,
/// lane order as in `SharpCoefficients`, unused lanes zero) for the lights, then the materials:
/// material i is entry `lights.len() + i`.
pub fn table_blob(input: &CodegenInput) -> Result<Vec<u8>, CodegenError> {
    input.validate()?;
    let mut out = Vec::new();
    for (plural, table) in [("lights", &input.lights), ("materials", &input.materials)] {
        for e in table {
            for (i, v) in pack(&e.coefficients).iter().flatten().enumerate() {
                let what = format!("{plural} '{}' coefficient {i}", e.name);
                out.extend(f32_of(*v, &what)?.to_le_bytes());
            }
        }
    }
    Ok(out)
}
