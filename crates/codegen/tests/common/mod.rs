//! Shared test support: a synthetic bundle, shader wrappers, the GPU runner and the f64
//! reference the GPU results are compared with.

#![allow(dead_code)]

pub mod fixture;
pub mod gpu;

use sharp_codegen::{CodegenInput, NamedCoefficients};

/// Marks a job without a second bounce.
pub const NO_SECOND: u32 = u32::MAX;

/// The WGSL compute entry point appended to a generated module: job (light, material,
/// second material or NO_SECOND, mode) -> sharp_to_rgb of the product. Mode 1 also runs the
/// colour through sharp_scale / sharp_add (0.25 c + 0.75 c = c).
pub const WGSL_KERNEL: &str = r#"
@group(0) @binding(0) var<storage, read> jobs: array<vec4<u32>>;
@group(0) @binding(1) var<storage, read_write> out_rgb: array<vec4<f32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= arrayLength(&jobs)) {
        return;
    }
    let job = jobs[i];
    var c = sharp_mul(SHARP_LIGHTS[job.x], SHARP_MATERIALS[job.y]);
    if (job.z != 0xffffffffu) {
        c = sharp_mul(c, SHARP_MATERIALS[job.z]);
    }
    if (job.w == 1u) {
        c = sharp_add(sharp_scale(c, 0.25), sharp_scale(c, 0.75));
    }
    out_rgb[i] = vec4<f32>(sharp_to_rgb(c), 0.0);
}
"#;

/// The same kernel in GLSL 450 (Vulkan-style bindings).
pub const GLSL_KERNEL: &str = r#"
layout(local_size_x = 64) in;
layout(std430, set = 0, binding = 0) readonly buffer Jobs { uvec4 jobs[]; };
layout(std430, set = 0, binding = 1) buffer OutRgb { vec4 out_rgb[]; };

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= uint(jobs.length())) {
        return;
    }
    uvec4 job = jobs[i];
    SharpCoefficients c = sharp_mul(SHARP_LIGHTS[job.x], SHARP_MATERIALS[job.y]);
    if (job.z != 0xffffffffu) {
        c = sharp_mul(c, SHARP_MATERIALS[job.z]);
    }
    if (job.w == 1u) {
        c = sharp_add(sharp_scale(c, 0.25), sharp_scale(c, 0.75));
    }
    out_rgb[i] = vec4(sharp_to_rgb(c), 0.0);
}
"#;

/// A minimal fragment shader using the functions (for front ends that need a stage), for a
/// module with `k` vec4 per coefficient set.
pub fn glsl_fragment(k: usize) -> String {
    let args = (0..k)
        .map(|j| format!("vec4({}.5)", j))
        .collect::<Vec<_>>()
        .join(", ");
    format!(
        "\nlayout(location = 0) out vec4 frag_colour;\nvoid main() {{\n    SharpCoefficients e = sharp_scale(SharpCoefficients({args}), 2.0);\n    frag_colour = vec4(sharp_to_rgb(sharp_add(sharp_mul(e, e), e)), 1.0);\n}}\n"
    )
}

/// Every light x material (mode alternating 0/1) plus second bounces for a deterministic
/// sample of material pairs under every light.
pub fn jobs(input: &CodegenInput, pairs: usize) -> Vec<[u32; 4]> {
    let (nl, nm) = (input.lights.len() as u32, input.materials.len() as u32);
    let mut out = Vec::new();
    for l in 0..nl {
        for s in 0..nm {
            out.push([l, s, NO_SECOND, (l + s) % 2]);
        }
    }
    // Pairs spread over the table by a fixed stride coprime with typical sizes.
    let total = (nm as u64) * (nm as u64);
    let count = (pairs as u64).min(total);
    for p in 0..count {
        let idx = (p * 7919 + 13) % total;
        let (a, b) = ((idx / nm as u64) as u32, (idx % nm as u64) as u32);
        for l in 0..nl {
            out.push([l, a, b, 0]);
        }
    }
    out
}

/// The f64 reference for one job: M (e .* s [.* s2]).
pub fn reference_rgb(input: &CodegenInput, job: [u32; 4]) -> [f64; 3] {
    let e = &input.lights[job[0] as usize].coefficients;
    let s = &input.materials[job[1] as usize].coefficients;
    let m = input.m();
    let mut c: Vec<f64> = (0..m).map(|i| e[i] * s[i]).collect();
    if job[2] != NO_SECOND {
        let s2 = &input.materials[job[2] as usize].coefficients;
        for i in 0..m {
            c[i] *= s2[i];
        }
    }
    [0, 1, 2].map(|r| (0..m).map(|i| input.to_rgb[r][i] * c[i]).sum())
}

/// Largest error of the GPU colours relative to the largest |component| of the same reference
/// pixel (f32 carries ~7 digits of the pixel's magnitude, not of each small component).
/// Returns (max relative error, job index where it occurs).
pub fn max_relative_error(
    input: &CodegenInput,
    jobs: &[[u32; 4]],
    gpu: &[[f32; 4]],
) -> (f64, usize) {
    let mut worst = (0.0f64, 0usize);
    for (k, (job, g)) in jobs.iter().zip(gpu).enumerate() {
        let r = reference_rgb(input, *job);
        let scale = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let err = (0..3)
            .map(|c| (g[c] as f64 - r[c]).abs())
            .fold(0.0, f64::max);
        let rel = if scale > 0.0 { err / scale } else { err };
        assert!(
            g.iter().all(|v| v.is_finite()),
            "job {k}: non-finite GPU output {g:?}"
        );
        if rel > worst.0 {
            worst = (rel, k);
        }
    }
    worst
}

/// All f32 leaves of a constant's initialiser, in declaration order.
pub fn const_values(module: &naga::Module, name: &str) -> Vec<f32> {
    fn walk(module: &naga::Module, h: naga::Handle<naga::Expression>, out: &mut Vec<f32>) {
        match &module.global_expressions[h] {
            naga::Expression::Literal(naga::Literal::F32(v)) => out.push(*v),
            naga::Expression::Compose { components, .. } => {
                for c in components {
                    walk(module, *c, out);
                }
            }
            naga::Expression::ZeroValue(ty) => {
                // A zero vec4 / vec3 (naga folds all-zero constructors).
                let n = match &module.types[*ty].inner {
                    naga::TypeInner::Vector { size, .. } => *size as usize,
                    other => panic!("unexpected zero value of {other:?}"),
                };
                out.extend(std::iter::repeat_n(0.0, n));
            }
            naga::Expression::Splat { size, value } => {
                let mut v = Vec::new();
                walk(module, *value, &mut v);
                for _ in 0..*size as usize {
                    out.extend(&v);
                }
            }
            other => panic!("unexpected constant expression {other:?}"),
        }
    }
    let (_, c) = module
        .constants
        .iter()
        .find(|(_, c)| c.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("constant {name} not found"));
    let mut out = Vec::new();
    walk(module, c.init, &mut out);
    out
}

/// What the compiler should have read: M column by column (zero-padded), and each table
/// entry's packed coefficients.
pub fn expected_matrix_block(input: &CodegenInput, j: usize) -> Vec<f32> {
    let m = input.m();
    let mut out = Vec::new();
    for c in 4 * j..4 * j + 4 {
        for r in 0..3 {
            out.push(if c < m {
                input.to_rgb[r][c] as f32
            } else {
                0.0
            });
        }
    }
    out
}

pub fn expected_table(entries: &[NamedCoefficients]) -> Vec<f32> {
    entries
        .iter()
        .flat_map(|e| {
            sharp_codegen::pack(&e.coefficients)
                .into_iter()
                .flatten()
                .map(|v| v as f32)
        })
        .collect()
}
