//! WGSL of the quad test: a full-screen quad vertex shader and one fragment shader per
//! representation. The sharp fragment shader is appended to the module `sharp_codegen`
//! generates for the bundle (the text an engine gets) and calls its `SharpCoefficients`,
//! `sharp_mul`, `sharp_scale`, `sharp_add` and `sharp_to_rgb`; only the texture loads and the
//! light loop are written here.
//!
//! Bindings: `materials` (a `texture_2d_array<f32>`, one layer per texel group) at 0, or the
//! storage buffers `materials_k` at 2 + k ([`crate::storage`], spectral only), and the
//! `Scene` uniform at 1: `inv_size` (1/width, 1/height), the light positions, the lights in the
//! representation's own type and, for spectral, the 3 x 61 matrix to display RGB as 48 `vec4`s
//! (row r, samples 4j..4j+3 at index 16 r + j).

use crate::representation::{Packing, Representation, TexelFormat};
use crate::storage::BufferLayout;
use std::fmt::Write;

/// Number of `vec4`s of a 61-sample spectrum (64 lanes, the last three zero).
pub const SPECTRAL_VEC4: usize = 16;

const VERTEX: &str = r#"
// Full-screen quad: two triangles, no vertex buffer.
@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    return vec4<f32>(corners[i], 0.0, 1.0);
}
"#;

/// Lights and lighting mode the shader is specialised for.
#[derive(Clone, Copy, Debug)]
pub struct ShaderLights {
    /// Number of lights N (1 for ambient).
    pub count: usize,
    /// Ambient: one light of weight 1, no falloff computed.
    pub ambient: bool,
}

/// The complete WGSL module for `rep` under `packing`. `sharp_module` is the generated module
/// (required for [`Representation::Sharp`], ignored otherwise). `buffers` puts the materials
/// in storage buffers of that layout instead of the array texture (spectral only).
pub fn quad_module(
    rep: Representation,
    packing: Packing,
    lights: ShaderLights,
    sharp_module: Option<&str>,
    buffers: Option<&BufferLayout>,
) -> String {
    debug_assert!(buffers.is_none() || rep == Representation::Spectral);
    let mut s = String::new();
    if let (Representation::Sharp { .. }, Some(generated)) = (rep, sharp_module) {
        s.push_str(generated);
        s.push_str("\n// ---- sharp-gpu quad test (appended to the generated module) ----\n");
    }
    let n = lights.count.max(1);
    let light_type = match rep {
        Representation::Rgb => "vec4<f32>".to_string(),
        Representation::Sharp { .. } => "SharpCoefficients".to_string(),
        Representation::Spectral => {
            let _ = writeln!(
                s,
                "struct Spectrum {{\n    s: array<vec4<f32>, {SPECTRAL_VEC4}>,\n}}"
            );
            "Spectrum".to_string()
        }
    };
    let _ = writeln!(s, "const N_LIGHTS: u32 = {n}u;");
    let _ = writeln!(s, "const WEIGHT_SCALE: f32 = {:?};", 2.0f32 / n as f32);
    let _ = writeln!(s, "struct Scene {{");
    let _ = writeln!(s, "    inv_size: vec4<f32>,");
    let _ = writeln!(s, "    positions: array<vec4<f32>, {n}>,");
    let _ = writeln!(s, "    lights: array<{light_type}, {n}>,");
    if rep == Representation::Spectral {
        let _ = writeln!(s, "    to_rgb: array<vec4<f32>, {}>,", 3 * SPECTRAL_VEC4);
    }
    let _ = writeln!(s, "}}");
    match buffers {
        Some(b) => s.push_str(&b.wgsl_declarations()),
        None => {
            let _ = writeln!(
                s,
                "@group(0) @binding(0) var materials: texture_2d_array<{}>;",
                packing.format.wgsl_sampled_type()
            );
        }
    }
    s.push_str("@group(0) @binding(1) var<uniform> scene: Scene;\n");
    s.push_str(VERTEX);
    s.push_str(
        r#"
// Weight of light i at quad coordinates uv: 2 / N / (1 + 8 d^2).
fn light_weight(i: u32, uv: vec2<f32>) -> f32 {
    let d = uv - scene.positions[i].xy;
    return WEIGHT_SCALE / (1.0 + 8.0 * dot(d, d));
}
"#,
    );
    match rep {
        Representation::Rgb => rgb_fragment(&mut s, packing, lights),
        Representation::Sharp { m } => sharp_fragment(&mut s, m, packing, lights),
        Representation::Spectral => spectral_fragment(&mut s, packing, lights, buffers),
    }
    s
}

/// The fragment entry point's head: texel coordinates and quad coordinates.
const FS_HEAD: &str = "@fragment\nfn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {\n    let t = vec2<i32>(pos.xy);\n";

/// The expression of texel `t`'s RGB albedo (`vec3<f32>`); for the half-float packing it
/// calls `load_albedo_h8`, which [`rgb_h8_loader`] writes.
pub(crate) fn rgb_albedo(packing: Packing, t: &str) -> String {
    if packing.format == TexelFormat::Rgba32uiH8 {
        format!("load_albedo_h8({t})")
    } else {
        format!("textureLoad(materials, {t}, 0, 0).xyz")
    }
}

/// `fn load_albedo_h8(t: vec2<i32>) -> vec3<f32>`: R, G in channel x, B in the low half of y
/// (half-float packing only; nothing otherwise).
pub(crate) fn rgb_h8_loader(s: &mut String, packing: Packing) {
    if packing.format == TexelFormat::Rgba32uiH8 {
        s.push_str(
            "fn load_albedo_h8(t: vec2<i32>) -> vec3<f32> {\n\
             \x20   let h = textureLoad(materials, t, 0, 0);\n\
             \x20   return vec3<f32>(unpack2x16float(h.x), unpack2x16float(h.y).x);\n}\n",
        );
    }
}

/// `fn load_spectrum(t: vec2<i32>) -> array<vec4<f32>, 16>`: the 64 lanes (61 samples, then
/// zeros) of texel `t`, from 16 float layers or 8 half-float layers.
pub(crate) fn spectrum_loader(s: &mut String, packing: Packing) {
    let _ = writeln!(
        s,
        "fn load_spectrum(t: vec2<i32>) -> array<vec4<f32>, {SPECTRAL_VEC4}> {{\n\
         \x20   var r: array<vec4<f32>, {SPECTRAL_VEC4}>;"
    );
    if packing.format == TexelFormat::Rgba32uiH8 {
        let _ = writeln!(
            s,
            "    for (var j = 0; j < {}; j++) {{\n\
             \x20       let h = textureLoad(materials, t, j, 0);\n\
             \x20       r[2 * j] = vec4<f32>(unpack2x16float(h.x), unpack2x16float(h.y));\n\
             \x20       r[2 * j + 1] = vec4<f32>(unpack2x16float(h.z), unpack2x16float(h.w));\n\
             \x20   }}",
            SPECTRAL_VEC4 / 2
        );
    } else {
        let _ = writeln!(
            s,
            "    for (var j = 0; j < {SPECTRAL_VEC4}; j++) {{\n\
             \x20       r[j] = textureLoad(materials, t, j, 0);\n\
             \x20   }}"
        );
    }
    s.push_str("    return r;\n}\n");
}

fn rgb_fragment(s: &mut String, packing: Packing, lights: ShaderLights) {
    rgb_h8_loader(s, packing);
    s.push_str(FS_HEAD);
    let _ = writeln!(s, "    let albedo = {};", rgb_albedo(packing, "t"));
    if lights.ambient {
        s.push_str("    let rgb = scene.lights[0].xyz * albedo;\n");
    } else {
        s.push_str(
            "    let uv = pos.xy * scene.inv_size.xy;\n\
             \x20   var irradiance = vec3<f32>(0.0);\n\
             \x20   for (var i = 0u; i < N_LIGHTS; i++) {\n\
             \x20       irradiance += scene.lights[i].xyz * light_weight(i, uv);\n\
             \x20   }\n\
             \x20   let rgb = irradiance * albedo;\n",
        );
    }
    s.push_str("    return vec4<f32>(rgb, 1.0);\n}\n");
}

/// `fn load_material(t: vec2<i32>) -> SharpCoefficients`: the m coefficients of texel `t` of
/// the `materials` array texture (coefficient i in channel i % p of layer i / p; lanes past m
/// zero). The half-float packing calls the generated `sharp_fetch_h8` (the module must be
/// generated with the texture fetch helpers).
pub(crate) fn sharp_load_material(s: &mut String, m: usize, packing: Packing) {
    if packing.format == TexelFormat::Rgba32uiH8 {
        s.push_str(
            "fn load_material(t: vec2<i32>) -> SharpCoefficients {\n\
             \x20   return sharp_fetch_h8(materials, t, 0);\n}\n",
        );
        return;
    }
    let p = packing.per_texel;
    let layers = packing.layers(m);
    let k = m.div_ceil(4);
    let _ = writeln!(s, "fn load_material(t: vec2<i32>) -> SharpCoefficients {{");
    for l in 0..layers {
        let _ = writeln!(s, "    let t{l} = textureLoad(materials, t, {l}, 0);");
    }
    let lane = ["x", "y", "z", "w"];
    let fields: Vec<String> = (0..k)
        .map(|j| {
            if p == 4 && j < layers {
                // Four per texel: the layer is the field (its lanes past m are zero).
                return format!("t{j}");
            }
            let lanes: Vec<String> = (0..4)
                .map(|l| {
                    let i = 4 * j + l;
                    if i < m {
                        format!("t{}.{}", i / p, lane[i % p])
                    } else {
                        "0.0".to_string()
                    }
                })
                .collect();
            format!("vec4<f32>({})", lanes.join(", "))
        })
        .collect();
    let _ = writeln!(
        s,
        "    return SharpCoefficients({});\n}}",
        fields.join(", ")
    );
}

/// The sharp fragment shader: the lights weighted and summed (the irradiance's coefficients),
/// times the material's coefficients, to RGB (the sum over lights of weight x light x
/// material, with one product per pixel; every representation is shaded in this order).
fn sharp_fragment(s: &mut String, m: usize, packing: Packing, lights: ShaderLights) {
    sharp_load_material(s, m, packing);
    s.push_str(FS_HEAD);
    s.push_str("    let material = load_material(t);\n");
    if lights.ambient {
        s.push_str("    let c = sharp_mul(scene.lights[0], material);\n");
    } else {
        s.push_str(
            "    let uv = pos.xy * scene.inv_size.xy;\n\
             \x20   var irradiance = sharp_scale(scene.lights[0], light_weight(0u, uv));\n\
             \x20   for (var i = 1u; i < N_LIGHTS; i++) {\n\
             \x20       irradiance = sharp_add(irradiance, sharp_scale(scene.lights[i], light_weight(i, uv)));\n\
             \x20   }\n\
             \x20   let c = sharp_mul(irradiance, material);\n",
        );
    }
    s.push_str("    return vec4<f32>(sharp_to_rgb(c), 1.0);\n}\n");
}

/// `fn load_spectrum(t: vec2<i32>) -> array<vec4<f32>, 16>` reading the storage buffers of
/// `layout` (16 float planes, or 8 half-float planes), element `t.y * width + t.x` of each.
pub(crate) fn spectrum_buffer_loader(s: &mut String, layout: &BufferLayout) {
    let _ = writeln!(
        s,
        "fn load_spectrum(t: vec2<i32>) -> array<vec4<f32>, {SPECTRAL_VEC4}> {{\n\
         \x20   let i = u32(t.y) * {}u + u32(t.x);\n\
         \x20   var r: array<vec4<f32>, {SPECTRAL_VEC4}>;",
        layout.width
    );
    for plane in 0..layout.planes {
        let e = layout.wgsl_element(plane, "i");
        if layout.format == TexelFormat::Rgba32uiH8 {
            let _ = writeln!(
                s,
                "    let h{plane} = {e};\n\
                 \x20   r[{}] = vec4<f32>(unpack2x16float(h{plane}.x), unpack2x16float(h{plane}.y));\n\
                 \x20   r[{}] = vec4<f32>(unpack2x16float(h{plane}.z), unpack2x16float(h{plane}.w));",
                2 * plane,
                2 * plane + 1
            );
        } else {
            let _ = writeln!(s, "    r[{plane}] = {e};");
        }
    }
    s.push_str("    return r;\n}\n");
}

fn spectral_fragment(
    s: &mut String,
    packing: Packing,
    lights: ShaderLights,
    buffers: Option<&BufferLayout>,
) {
    match buffers {
        Some(b) => spectrum_buffer_loader(s, b),
        None if packing.format == TexelFormat::Rgba32uiH8 => spectrum_loader(s, packing),
        None => {}
    }
    s.push_str(FS_HEAD);
    if buffers.is_some() || packing.format == TexelFormat::Rgba32uiH8 {
        s.push_str("    var r = load_spectrum(t);\n");
    } else {
        let _ = writeln!(
            s,
            "    var r: array<vec4<f32>, {SPECTRAL_VEC4}>;\n\
             \x20   for (var j = 0; j < {SPECTRAL_VEC4}; j++) {{\n\
             \x20       r[j] = textureLoad(materials, t, j, 0);\n\
             \x20   }}"
        );
    }
    let _ = writeln!(s, "    var acc: array<vec4<f32>, {SPECTRAL_VEC4}>;");
    if lights.ambient {
        let _ = writeln!(
            s,
            "    for (var j = 0; j < {SPECTRAL_VEC4}; j++) {{\n\
             \x20       acc[j] = scene.lights[0].s[j] * r[j];\n\
             \x20   }}"
        );
    } else {
        let _ = writeln!(
            s,
            "    let uv = pos.xy * scene.inv_size.xy;\n\
             \x20   for (var i = 0u; i < N_LIGHTS; i++) {{\n\
             \x20       let w = light_weight(i, uv);\n\
             \x20       for (var j = 0; j < {SPECTRAL_VEC4}; j++) {{\n\
             \x20           acc[j] += scene.lights[i].s[j] * w;\n\
             \x20       }}\n\
             \x20   }}\n\
             \x20   for (var j = 0; j < {SPECTRAL_VEC4}; j++) {{\n\
             \x20       acc[j] *= r[j];\n\
             \x20   }}"
        );
    }
    let _ = writeln!(
        s,
        "    var rgb = vec3<f32>(0.0);\n\
         \x20   for (var j = 0; j < {SPECTRAL_VEC4}; j++) {{\n\
         \x20       rgb += vec3<f32>(dot(acc[j], scene.to_rgb[j]), dot(acc[j], scene.to_rgb[{SPECTRAL_VEC4} + j]), dot(acc[j], scene.to_rgb[{} + j]));\n\
         \x20   }}\n\
         \x20   return vec4<f32>(rgb, 1.0);\n}}",
        2 * SPECTRAL_VEC4
    );
}
