//! WGSL of the Cornell box: a shadow pass per light sample, and the shading pass per
//! representation. As for the quad, the sharp shading pass is appended to the module
//! `sharp_codegen` generates for the bundle and calls its `sharp_mul`, `sharp_scale` and
//! `sharp_to_rgb`; the material load is the quad's `load_material`.
//!
//! Bindings of the shading pass: `materials` (the atlas, a `texture_2d_array<f32>`) at 0, the
//! `Geometry` uniform at 1, the shadow maps (`texture_depth_2d_array`, one layer per sample
//! holding the distance to the nearest surface over the far plane) at 2 and the `Shading` uniform (the light in the
//! representation's type; for spectral the 3 x 61 matrix to RGB as 48 `vec4`s) at 3.
//!
//! `Geometry` (shared by every pass): the camera (`eye`; `right / (tan_half aspect)`;
//! `up / tan_half`; `forward`; `near, far`), the shadow frame (`right` with `w = 1 / tan_half`,
//! `up`, `forward` with `w = size`, `bias` = normal offset per unit depth and distance bias),
//! then the samples (`xyz`, `w` = area weight) and their emitter normals.
//!
//! Entry points: `vs_main`, `fs_main` (colour) and `fs_gbuffer` (per pixel: the geometric
//! factor `g`, the atlas texel x and y, and 1 for a surface / 2 for an emitter; 0 where
//! nothing is drawn), which the f64 reference shades on the CPU. Both call the same
//! `direct_weight`.

use crate::representation::{Packing, Representation, TexelFormat};
use crate::shaders::{
    SPECTRAL_VEC4, rgb_albedo, rgb_h8_loader, sharp_load_material, spectrum_loader,
};
use std::fmt::Write;

/// Most light samples a box shader takes.
pub const MAX_SAMPLES: usize = 64;

/// `Geometry` and the vertex stage input, shared by the shadow and shading modules.
fn geometry_decl(s: &mut String, samples: usize) {
    let _ = writeln!(s, "const N_SAMPLES: u32 = {samples}u;");
    s.push_str(
        r#"const PI: f32 = 3.14159265358979;
struct Camera {
    eye: vec4<f32>,
    right: vec4<f32>,
    up: vec4<f32>,
    forward: vec4<f32>,
    depth: vec4<f32>,
}
struct ShadowFrame {
    right: vec4<f32>,
    up: vec4<f32>,
    forward: vec4<f32>,
    bias: vec4<f32>,
}
struct Geometry {
    camera: Camera,
    frame: ShadowFrame,
    samples: array<vec4<f32>, N_SAMPLES>,
    sample_normals: array<vec4<f32>, N_SAMPLES>,
}
struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) kind: f32,
    @location(2) normal: vec3<f32>,
    @location(3) uv: vec2<f32>,
    @location(4) region: vec4<f32>,
}
"#,
    );
}

/// The shadow module: renders the distance from light sample `pass.index.x` to the nearest
/// surface, looking along the shadow frame's forward with a square 2 x 80 degree view.
pub fn shadow_module(samples: usize) -> String {
    let mut s = String::new();
    geometry_decl(&mut s, samples);
    s.push_str(
        r#"struct ShadowPass {
    index: vec4<u32>,
}
@group(0) @binding(0) var<uniform> geo: Geometry;
@group(0) @binding(1) var<uniform> pass_info: ShadowPass;
struct ShadowOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) offset: vec3<f32>,
}
@vertex
fn vs_shadow(v: VertexIn) -> ShadowOut {
    let f = geo.frame;
    let d = v.position - geo.samples[pass_info.index.x].xyz;
    let z = dot(d, f.forward.xyz);
    let near = geo.camera.depth.x;
    let far = geo.camera.depth.y;
    var out: ShadowOut;
    out.clip = vec4<f32>(dot(d, f.right.xyz) * f.right.w, dot(d, f.up.xyz) * f.right.w, (z - near) * far / (far - near), z);
    out.offset = d;
    return out;
}
// The depth written is the distance to the sample over the far plane (so the depth test
// keeps the nearest surface and the map stores its distance).
@fragment
fn fs_shadow(i: ShadowOut) -> @builtin(frag_depth) f32 {
    return min(length(i.offset) / geo.camera.depth.y, 1.0);
}
"#,
    );
    s
}

const SHADING_COMMON: &str = r#"@group(0) @binding(0) var materials: texture_2d_array<f32>;
@group(0) @binding(1) var<uniform> geo: Geometry;
@group(0) @binding(2) var shadow_maps: texture_depth_2d_array;
@group(0) @binding(3) var<uniform> shading: Shading;
struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) uv: vec2<f32>,
    @location(2) @interpolate(flat) normal: vec3<f32>,
    @location(3) @interpolate(flat) region: vec4<f32>,
    @location(4) @interpolate(flat) kind: f32,
}
@vertex
fn vs_main(v: VertexIn) -> VsOut {
    let c = geo.camera;
    let d = v.position - c.eye.xyz;
    let z = dot(d, c.forward.xyz);
    let near = c.depth.x;
    let far = c.depth.y;
    var out: VsOut;
    out.clip = vec4<f32>(dot(d, c.right.xyz), dot(d, c.up.xyz), (z - near) * far / (far - near), z);
    out.world = v.position;
    out.uv = v.uv;
    out.normal = v.normal;
    out.region = v.region;
    out.kind = v.kind;
    return out;
}
// The atlas texel of a material region (x0, y0, w, h) at uv: wrap, floor, clamp, as
// sharp_trace's SpectralTexture::texel.
fn atlas_texel(uv: vec2<f32>, region: vec4<f32>) -> vec2<i32> {
    let f = uv - floor(uv);
    let size = vec2<u32>(region.zw);
    let t = min(vec2<u32>(f * region.zw), size - vec2<u32>(1u));
    return vec2<i32>(region.xy) + vec2<i32>(t);
}
// Shadow-map visibility of sample s from point p (normal n, towards the viewer): the point,
// pushed along n by the normal offset, is projected into sample s's map; beyond the map's
// field of view it counts as visible.
fn visible(s: u32, p: vec3<f32>, n: vec3<f32>) -> bool {
    let f = geo.frame;
    let y = geo.samples[s].xyz;
    let z0 = dot(p - y, f.forward.xyz);
    let q = p + n * (f.bias.x * max(z0, 0.0));
    let d = q - y;
    let z = dot(d, f.forward.xyz);
    if z <= geo.camera.depth.x {
        return true;
    }
    let sx = dot(d, f.right.xyz) * f.right.w / z;
    let sy = dot(d, f.up.xyz) * f.right.w / z;
    if abs(sx) >= 1.0 || abs(sy) >= 1.0 {
        return true;
    }
    let size = f.forward.w;
    let t = min(vec2<i32>(vec2<f32>(sx * 0.5 + 0.5, 0.5 - sy * 0.5) * size), vec2<i32>(i32(size) - 1));
    let stored = textureLoad(shadow_maps, t, i32(s), 0) * geo.camera.depth.y;
    return length(d) <= stored + f.bias.y;
}
// The geometric factor g = (1 / pi) sum_s V_s w_s cos_p cos_s / d^2 of point p.
fn direct_weight(p: vec3<f32>, normal: vec3<f32>) -> f32 {
    var n = normal;
    if dot(n, geo.camera.eye.xyz - p) < 0.0 {
        n = -n;
    }
    var g = 0.0;
    for (var s = 0u; s < N_SAMPLES; s++) {
        let d = geo.samples[s].xyz - p;
        let d2 = dot(d, d);
        let wi = d * inverseSqrt(d2);
        let cos_p = dot(n, wi);
        let cos_s = -dot(geo.sample_normals[s].xyz, wi);
        if cos_p > 0.0 && cos_s > 0.0 && visible(s, p, n) {
            g += geo.samples[s].w * cos_p * cos_s / d2;
        }
    }
    return g / PI;
}
@fragment
fn fs_gbuffer(i: VsOut) -> @location(0) vec4<f32> {
    if i.kind > 0.5 {
        return vec4<f32>(0.0, 0.0, 0.0, 2.0);
    }
    let t = atlas_texel(i.uv, i.region);
    return vec4<f32>(direct_weight(i.world, i.normal), f32(t.x), f32(t.y), 1.0);
}
"#;

/// The shading module of `rep` under `packing` for `samples` light samples. `sharp_module` is
/// the generated module (required for [`Representation::Sharp`], ignored otherwise).
pub fn box_module(
    rep: Representation,
    packing: Packing,
    samples: usize,
    sharp_module: Option<&str>,
) -> String {
    let mut s = String::new();
    if let (Representation::Sharp { .. }, Some(generated)) = (rep, sharp_module) {
        s.push_str(generated);
        s.push_str("\n// ---- sharp-gpu Cornell box (appended to the generated module) ----\n");
    }
    geometry_decl(&mut s, samples);
    match rep {
        Representation::Rgb => s.push_str("struct Shading {\n    light: vec4<f32>,\n}\n"),
        Representation::Sharp { .. } => {
            s.push_str("struct Shading {\n    light: SharpCoefficients,\n}\n")
        }
        Representation::Spectral => {
            let _ = writeln!(
                s,
                "struct Spectrum {{\n    s: array<vec4<f32>, {SPECTRAL_VEC4}>,\n}}\n\
                 struct Shading {{\n    light: Spectrum,\n    to_rgb: array<vec4<f32>, {}>,\n}}",
                3 * SPECTRAL_VEC4
            );
        }
    }
    if packing.format == TexelFormat::Rgba32uiH8 {
        s.push_str(&SHADING_COMMON.replacen(
            "var materials: texture_2d_array<f32>",
            "var materials: texture_2d_array<u32>",
            1,
        ));
    } else {
        s.push_str(SHADING_COMMON);
    }
    let head = "@fragment\nfn fs_main(i: VsOut) -> @location(0) vec4<f32> {\n";
    match rep {
        Representation::Rgb => {
            rgb_h8_loader(&mut s, packing);
            s.push_str(head);
            let _ = writeln!(
                s,
                "    if i.kind > 0.5 {{\n        return vec4<f32>(shading.light.xyz, 1.0);\n    }}\n\
                 \x20   let albedo = {};\n\
                 \x20   let g = direct_weight(i.world, i.normal);\n\
                 \x20   return vec4<f32>(shading.light.xyz * albedo * g, 1.0);\n}}",
                rgb_albedo(packing, "atlas_texel(i.uv, i.region)")
            );
        }
        Representation::Sharp { m } => {
            sharp_load_material(&mut s, m, packing);
            s.push_str(head);
            s.push_str(
                "    if i.kind > 0.5 {\n        return vec4<f32>(sharp_to_rgb(shading.light), 1.0);\n    }\n\
                 \x20   let material = load_material(atlas_texel(i.uv, i.region));\n\
                 \x20   let g = direct_weight(i.world, i.normal);\n\
                 \x20   return vec4<f32>(sharp_to_rgb(sharp_scale(sharp_mul(shading.light, material), g)), 1.0);\n}\n",
            );
        }
        Representation::Spectral => {
            let n = SPECTRAL_VEC4;
            let _ = writeln!(
                s,
                "fn spectrum_to_rgb(a: array<vec4<f32>, {n}>) -> vec3<f32> {{\n\
                 \x20   var rgb = vec3<f32>(0.0);\n\
                 \x20   for (var j = 0; j < {n}; j++) {{\n\
                 \x20       rgb += vec3<f32>(dot(a[j], shading.to_rgb[j]), dot(a[j], shading.to_rgb[{n} + j]), dot(a[j], shading.to_rgb[{} + j]));\n\
                 \x20   }}\n\
                 \x20   return rgb;\n}}",
                2 * n
            );
            let h8 = packing.format == TexelFormat::Rgba32uiH8;
            if h8 {
                spectrum_loader(&mut s, packing);
            }
            s.push_str(head);
            let (load, texel) = if h8 {
                ("\n    var r = load_spectrum(t);", "r[j]")
            } else {
                ("", "textureLoad(materials, t, j, 0)")
            };
            let _ = writeln!(
                s,
                "    if i.kind > 0.5 {{\n        return vec4<f32>(spectrum_to_rgb(shading.light.s), 1.0);\n    }}\n\
                 \x20   let t = atlas_texel(i.uv, i.region);{load}\n\
                 \x20   var acc: array<vec4<f32>, {n}>;\n\
                 \x20   for (var j = 0; j < {n}; j++) {{\n\
                 \x20       acc[j] = shading.light.s[j] * {texel};\n\
                 \x20   }}\n\
                 \x20   let g = direct_weight(i.world, i.normal);\n\
                 \x20   return vec4<f32>(spectrum_to_rgb(acc) * g, 1.0);\n}}"
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn validate(src: &str) {
        let module = naga::front::wgsl::parse_str(src).unwrap_or_else(|e| {
            panic!("{}\n{src}", e.emit_to_string(src));
        });
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::all(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{e:?}\n{src}"));
    }

    #[test]
    fn shadow_and_rgb_spectral_modules_validate() {
        let p = Packing {
            format: TexelFormat::Rgba32f,
            per_texel: 4,
        };
        validate(&shadow_module(8));
        validate(&box_module(Representation::Rgb, p, 8, None));
        validate(&box_module(Representation::Spectral, p, 8, None));
        validate(&box_module(Representation::Rgb, Packing::H8, 8, None));
        validate(&box_module(Representation::Spectral, Packing::H8, 8, None));
    }
}
