//! Issue 13 item 3, engine-ready output: include mode (GLSL `#include` with guards, WGSL
//! concatenation), HLSL and MSL through naga's back ends, the uniform-buffer layout with its
//! blob, and the coefficient-texture fetch helpers. Each language is checked by a compiler
//! that is not sharp's: glslangValidator (GLSL, and HLSL through its HLSL front end), spirv-val
//! on the SPIR-V, naga's validator; and executed through wgpu (lavapipe) where it can be.
//! Missing tools or adapters print `SKIPPED: ...`.

mod common;

use common::gpu::{BufferRun, run_pipeline_once};
use common::{NO_SECOND, const_values, expected_matrix_block, expected_table, fixture};
use sharp_codegen::{
    CodegenInput, GlslVersion, Language, MatrixSource, Options, generate_with, table_blob,
    uniform_blob, uniform_blob_len, vec4_count,
};
use std::path::Path;
use std::process::Command;

fn tool(name: &str, package: &str) -> bool {
    let ok = Command::new(name)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        println!("SKIPPED: {name} not installed (apt-get install -y {package})");
    }
    ok
}

fn run_tool(dir: &Path, program: &str, args: &[&str]) {
    let out = Command::new(program)
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{program} {args:?} failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

fn validate(module: &naga::Module, what: &str) -> naga::valid::ModuleInfo {
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(module)
    .unwrap_or_else(|e| panic!("{what}: naga validation failed: {e:?}"))
}

fn parse_glsl(src: &str, stage: naga::ShaderStage) -> naga::Module {
    naga::front::glsl::Frontend::default()
        .parse(&naga::front::glsl::Options::from(stage), src)
        .unwrap_or_else(|e| panic!("{}\n{src}", e.emit_to_string(src)))
}

fn parse_wgsl(src: &str) -> naga::Module {
    naga::front::wgsl::parse_str(src).unwrap_or_else(|e| panic!("{}", e.emit_to_string(src)))
}

fn opts(language: Language) -> Options {
    Options::new(language)
}

fn check_tables(module: &naga::Module, input: &CodegenInput, what: &str) {
    for j in 0..vec4_count(input.m()) {
        assert_eq!(
            const_values(module, &format!("SHARP_TO_RGB_{j}")),
            expected_matrix_block(input, j),
            "{what}: block {j}"
        );
    }
    assert_eq!(
        const_values(module, "SHARP_LIGHTS"),
        expected_table(&input.lights)
    );
    assert_eq!(
        const_values(module, "SHARP_MATERIALS"),
        expected_table(&input.materials)
    );
}

#[test]
fn glsl_include_mode_has_no_version_and_is_guarded() {
    for m in [3, 6, 12] {
        let input = fixture::input(m, true);
        let k = vec4_count(m);
        for version in [GlslVersion::Core450, GlslVersion::Es300] {
            let text = generate_with(
                &input,
                &Options {
                    include: true,
                    with_tables: true,
                    ..opts(Language::Glsl(version))
                },
            )
            .unwrap();
            assert!(
                !text
                    .lines()
                    .any(|l| l.starts_with("#version") || l.starts_with("precision")),
                "{version:?}"
            );
            for name in [
                "SharpCoefficients",
                "sharp_mul",
                "sharp_add",
                "sharp_scale",
                "sharp_to_rgb",
            ] {
                assert!(text.contains(name), "{name}");
            }
            if version == GlslVersion::Core450 {
                // Included twice (as an engine's shader graph may): the guard keeps one copy,
                // naga validates it and reads the bundle's constants back.
                let frag = format!("#version 450\n{text}{text}{}", common::glsl_fragment(k));
                let module = parse_glsl(&frag, naga::ShaderStage::Fragment);
                validate(&module, "GLSL include x2");
                check_tables(&module, &input, "GLSL include");
            }
        }
    }
}

#[test]
fn glslang_compiles_include_directive_for_450_and_es_300() {
    if !tool("glslangValidator", "glslang-tools") {
        return;
    }
    let input = fixture::input(6, true);
    let dir = tempfile::tempdir().unwrap();
    for version in [GlslVersion::Core450, GlslVersion::Es300] {
        let text = generate_with(
            &input,
            &Options {
                include: true,
                with_tables: true,
                texture_fetch: true,
                ..opts(Language::Glsl(version))
            },
        )
        .unwrap();
        std::fs::write(dir.path().join("sharp.glsl"), &text).unwrap();
        let body = common::glsl_fragment(2).replace(
            "SharpCoefficients e = ",
            "SharpCoefficients t = sharp_add(sharp_add(sharp_fetch(coeffs, ivec2(0), 0), sharp_sample(coeffs, vec2(0.5), 0.0)), sharp_fetch_h8(hcoeffs, ivec2(0), 0));\n    SharpCoefficients e = sharp_mul(t, SHARP_MATERIALS[SHARP_MATERIAL_COUNT - 1u]);\n    e = ",
        );
        let (main, args): (String, &[&str]) = match version {
            // A real `#include` (twice: the guard keeps one copy), compiled to Vulkan SPIR-V.
            GlslVersion::Core450 => (
                format!(
                    "#version 450\n#extension GL_GOOGLE_include_directive : require\n#include \"sharp.glsl\"\n#include \"sharp.glsl\"\nlayout(binding = 0) uniform highp sampler2DArray coeffs;\nlayout(binding = 1) uniform highp usampler2DArray hcoeffs;\n{body}"
                ),
                &["-V"],
            ),
            // glslang resolves #include only when it generates SPIR-V, which its ES 300
            // profile cannot: paste the file twice, as an engine's own include step would.
            GlslVersion::Es300 => (
                format!(
                    "#version 300 es\nprecision highp float;\nprecision highp int;\nprecision highp sampler2DArray;\nprecision highp usampler2DArray;\n{text}{text}uniform highp sampler2DArray coeffs;\nuniform highp usampler2DArray hcoeffs;\n{body}"
                ),
                &[],
            ),
        };
        std::fs::write(dir.path().join("main.frag"), main).unwrap();
        run_tool(
            dir.path(),
            "glslangValidator",
            &[args, &["main.frag"]].concat(),
        );
    }
    println!(
        "glslangValidator compiled #include \"sharp.glsl\" (twice, guarded) for GLSL 450 (SPIR-V) and ES 3.00"
    );
}

#[test]
fn wgsl_include_mode_is_a_module_without_entry_points_to_concatenate() {
    let input = fixture::input(8, true);
    let text = generate_with(
        &input,
        &Options {
            include: true,
            with_tables: true,
            texture_fetch: true,
            ..opts(Language::Wgsl)
        },
    )
    .unwrap();
    let module = parse_wgsl(&text);
    assert!(module.entry_points.is_empty());
    assert!(!text.contains("enable ") && !text.contains("requires "));
    let full = format!("{text}{}", common::WGSL_KERNEL);
    let module = parse_wgsl(&full);
    validate(&module, "WGSL include + kernel");
    check_tables(&module, &input, "WGSL include");
}

/// The buffer kernel in HLSL, Vulkan bindings for glslang: jobs (t0), output (u1), the
/// table blob (t3); `ALPHA` is replaced by an expression for m.
const HLSL_KERNEL: &str = r#"
[[vk::binding(0, 0)]] StructuredBuffer<uint4> jobs : register(t0);
[[vk::binding(1, 0)]] RWStructuredBuffer<float4> out_rgb : register(u1);
[[vk::binding(3, 0)]] StructuredBuffer<SharpCoefficients> sharp_table : register(t3);

[numthreads(64, 1, 1)]
void main(uint3 gid : SV_DispatchThreadID) {
    uint n;
    uint stride;
    jobs.GetDimensions(n, stride);
    uint i = gid.x;
    if (i >= n) {
        return;
    }
    uint4 job = jobs[i];
    SharpCoefficients c = sharp_mul(sharp_table[job.x], sharp_table[job.y]);
    if (job.z != 0xffffffffu) {
        c = sharp_mul(c, sharp_table[job.z]);
    }
    if (job.w == 1u) {
        c = sharp_add(sharp_scale(c, 0.25), sharp_scale(c, 0.75));
    }
    out_rgb[i] = float4(sharp_to_rgb(c), ALPHA);
}
"#;

/// Compiles `hlsl` + the kernel with glslang's HLSL front end; spirv-val when installed.
fn compile_hlsl(hlsl: &str, alpha: &str, spirv_val: bool) -> Vec<u32> {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("sharp.hlsl"), hlsl).unwrap();
    std::fs::write(
        dir.path().join("kernel.hlsl"),
        format!(
            "#include \"sharp.hlsl\"\n#include \"sharp.hlsl\"\n{}",
            HLSL_KERNEL.replace("ALPHA", alpha)
        ),
    )
    .unwrap();
    run_tool(
        dir.path(),
        "glslangValidator",
        &[
            "-D",
            "-V",
            "--hlsl-offsets",
            "-S",
            "comp",
            "-e",
            "main",
            "kernel.hlsl",
            "-o",
            "kernel.spv",
        ],
    );
    if spirv_val {
        run_tool(
            dir.path(),
            "spirv-val",
            &["--target-env", "vulkan1.1", "kernel.spv"],
        );
    }
    let bytes = std::fs::read(dir.path().join("kernel.spv")).unwrap();
    bytes
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

/// HLSL (naga's translation, `#include`d twice) -> glslang's HLSL front end -> SPIR-V ->
/// spirv-val. The constants mode is compiled; the uniform mode is also run on wgpu as ONE
/// pipeline for two bundles (blobs only change) against each bundle's f64 reference.
/// glslang rejects naga's HLSL array constructors of `--with-tables` ("Recursion detected"),
/// so tables are read from the table blob here.
#[test]
fn hlsl_compiles_in_glslang_validates_in_spirv_val_and_runs_on_gpu() {
    if !tool("glslangValidator", "glslang-tools") {
        return;
    }
    let spirv_val = tool("spirv-val", "spirv-tools");
    for m in [3, 6, 9] {
        let a = fixture::input(m, true);
        let mut b = fixture::input(m, false);
        b.to_rgb.swap(0, 2);
        let include = Options {
            include: true,
            ..opts(Language::Hlsl)
        };
        compile_hlsl(
            &generate_with(&a, &include).unwrap(),
            "float(SHARP_M)",
            spirv_val,
        );
        // With the fetch helpers (sharp_fetch, sharp_sample, sharp_fetch_h8 on a uint texture).
        let fetch = generate_with(
            &a,
            &Options {
                texture_fetch: true,
                ..include
            },
        )
        .unwrap();
        // naga appends `_` to names ending in a digit (as it does to `c0_`).
        assert!(
            fetch.contains("sharp_fetch_h8_(Texture2DArray<uint4>") && fetch.contains("f16tof32("),
            "HLSL m={m}: no h8 helper"
        );
        compile_hlsl(&fetch, "float(SHARP_M)", spirv_val);
        let uniform = Options {
            matrix: MatrixSource::Uniform {
                group: 0,
                binding: 2,
            },
            ..include
        };
        let words = compile_hlsl(
            &generate_with(&a, &uniform).unwrap(),
            "float(sharp_uniforms.info.y)",
            spirv_val,
        );
        let inputs = [&a, &b];
        let jobs: Vec<Vec<[u32; 4]>> = inputs.iter().map(|i| common::jobs(i, 100)).collect();
        let gpu_jobs: Vec<Vec<[u32; 4]>> = inputs
            .iter()
            .zip(&jobs)
            .map(|(i, j)| table_jobs(i, j))
            .collect();
        let uniforms: Vec<Vec<u8>> = inputs.iter().map(|i| uniform_blob(i).unwrap()).collect();
        let tables: Vec<Vec<u8>> = inputs.iter().map(|i| table_blob(i).unwrap()).collect();
        let runs: Vec<BufferRun> = (0..2)
            .map(|r| BufferRun {
                jobs: &gpu_jobs[r],
                uniform: &uniforms[r],
                table: &tables[r],
            })
            .collect();
        let Some(outputs) =
            run_pipeline_once(wgpu::ShaderSource::SpirV(words.as_slice().into()), &runs)
                .unwrap_or_else(|e| panic!("HLSL m={m}: {e}"))
        else {
            println!("SKIPPED: no wgpu adapter (HLSL execution)");
            return;
        };
        for (r, input) in inputs.iter().enumerate() {
            let (err, _) = common::max_relative_error(input, &jobs[r], &outputs[r]);
            assert!(outputs[r].iter().all(|o| o[3] == m as f32));
            println!(
                "HLSL uniform mode m={m}, bundle {r} (naga HLSL -> glslang -> SPIR-V -> wgpu, one pipeline): {} jobs, max relative error {err:.3e}",
                jobs[r].len()
            );
            assert!(err <= 1e-5, "HLSL m={m} bundle {r}: {err:e}");
        }
    }
    println!(
        "glslangValidator (HLSL front end) compiled naga's HLSL{}",
        if spirv_val {
            "; spirv-val accepted the SPIR-V"
        } else {
            ""
        }
    );
}

/// No Metal compiler installs here: the MSL is naga's translation of a module naga validated;
/// the same module, written as SPIR-V by naga, passes spirv-val; the MSL declares the API.
#[test]
fn msl_is_a_translation_of_a_validated_module_whose_spirv_validates() {
    let spirv_val = tool("spirv-val", "spirv-tools");
    for m in [4, 7, 16] {
        let input = fixture::input(m, true);
        let o = Options {
            include: true,
            with_tables: true,
            texture_fetch: true,
            ..opts(Language::Msl)
        };
        let msl = generate_with(&input, &o).unwrap();
        assert!(msl.contains("#include <metal_stdlib>"));
        assert!(
            msl.contains("#ifndef SHARP_MSL_INCLUDED")
                && msl.trim_end().ends_with("#endif // SHARP_MSL_INCLUDED")
        );
        for f in [
            "struct SharpCoefficients",
            "sharp_mul(",
            "sharp_add(",
            "sharp_scale(",
            "sharp_to_rgb(",
            "sharp_fetch(",
            "sharp_fetch_h8_(",
            "SHARP_MATERIALS",
        ] {
            assert!(msl.contains(f), "MSL m={m} lacks {f}");
        }
        let wgsl = generate_with(
            &input,
            &Options {
                language: Language::Wgsl,
                ..o
            },
        )
        .unwrap();
        let full = format!("{wgsl}{}", common::WGSL_KERNEL);
        let module = parse_wgsl(&full);
        let info = validate(&module, "WGSL for MSL");
        check_tables(&module, &input, "MSL source");
        if spirv_val {
            let words = naga::back::spv::write_vec(
                &module,
                &info,
                &naga::back::spv::Options::default(),
                None,
            )
            .unwrap();
            let dir = tempfile::tempdir().unwrap();
            let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
            std::fs::write(dir.path().join("m.spv"), bytes).unwrap();
            run_tool(dir.path(), "spirv-val", &["m.spv"]);
        }
    }
}

/// The uniform block's layout as naga computes it (its own layouter, WGSL uniform rules) is the
/// one `uniform_blob` writes; GLSL's std140 block, read by naga's GLSL front end, has the same
/// offsets.
#[test]
fn uniform_layout_is_what_naga_computes_for_wgsl_and_std140() {
    for m in [1, 4, 6, 12, 16] {
        let input = fixture::input(m, false);
        let k = vec4_count(m);
        let uniform = Options {
            matrix: MatrixSource::Uniform {
                group: 1,
                binding: 5,
            },
            ..opts(Language::Wgsl)
        };
        let wgsl = generate_with(&input, &uniform).unwrap();
        let glsl = generate_with(
            &input,
            &Options {
                language: Language::Glsl(GlslVersion::Core450),
                ..uniform
            },
        )
        .unwrap();
        let glsl_module = parse_glsl(
            &format!("{glsl}{}", common::glsl_fragment(k)),
            naga::ShaderStage::Fragment,
        );
        for (what, module) in [("WGSL", parse_wgsl(&wgsl)), ("GLSL", glsl_module)] {
            validate(&module, what);
            let mut layouter = naga::proc::Layouter::default();
            layouter.update(module.to_ctx()).unwrap();
            let (_, var) = module
                .global_variables
                .iter()
                .find(|(_, v)| v.space == naga::AddressSpace::Uniform)
                .unwrap_or_else(|| panic!("{what}: no uniform"));
            let binding = var.binding.as_ref().unwrap();
            assert_eq!((binding.group, binding.binding), (1, 5), "{what}");
            let naga::TypeInner::Struct { members, span } = &module.types[var.ty].inner else {
                panic!("{what}: uniform is not a struct");
            };
            assert_eq!(*span as usize, uniform_blob_len(k), "{what} m={m}");
            assert_eq!(members[0].offset, 0);
            assert_eq!(members[1].offset, 16, "{what}");
            assert_eq!(layouter[members[1].ty].size as usize, 48 * k, "{what}");
        }
        let blob = uniform_blob(&input).unwrap();
        assert_eq!(blob.len(), uniform_blob_len(k));
        // info at 0; M[r][c] in element 3 (c / 4) + r, lane c % 4.
        let f = |o: usize| f32::from_le_bytes(blob[o..o + 4].try_into().unwrap());
        let u = |o: usize| u32::from_le_bytes(blob[o..o + 4].try_into().unwrap());
        for c in 0..4 * k {
            for r in 0..3 {
                let want = if c < m {
                    input.to_rgb[r][c] as f32
                } else {
                    0.0
                };
                assert_eq!(f(16 + 16 * (3 * (c / 4) + r) + 4 * (c % 4)), want);
            }
        }
        assert_eq!([u(0), u(4), u(8), u(12)], [1, m as u32, k as u32, 0]);
    }
}

const WGSL_BUFFER_KERNEL: &str = r#"
@group(0) @binding(0) var<storage, read> jobs: array<vec4<u32>>;
@group(0) @binding(1) var<storage, read_write> out_rgb: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> sharp_table: array<SharpCoefficients>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= arrayLength(&jobs)) {
        return;
    }
    let job = jobs[i];
    var c = sharp_mul(sharp_table[job.x], sharp_table[job.y]);
    if (job.z != 0xffffffffu) {
        c = sharp_mul(c, sharp_table[job.z]);
    }
    if (job.w == 1u) {
        c = sharp_add(sharp_scale(c, 0.25), sharp_scale(c, 0.75));
    }
    out_rgb[i] = vec4<f32>(sharp_to_rgb(c), f32(sharp_uniforms.info.y));
}
"#;

const GLSL_BUFFER_KERNEL: &str = r#"
layout(local_size_x = 64) in;
layout(std430, set = 0, binding = 0) readonly buffer Jobs { uvec4 jobs[]; };
layout(std430, set = 0, binding = 1) buffer OutRgb { vec4 out_rgb[]; };
layout(std430, set = 0, binding = 3) readonly buffer Table { SharpCoefficients sharp_table[]; };

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= uint(jobs.length())) {
        return;
    }
    uvec4 job = jobs[i];
    SharpCoefficients c = sharp_mul(sharp_table[job.x], sharp_table[job.y]);
    if (job.z != 0xffffffffu) {
        c = sharp_mul(c, sharp_table[job.z]);
    }
    if (job.w == 1u) {
        c = sharp_add(sharp_scale(c, 0.25), sharp_scale(c, 0.75));
    }
    out_rgb[i] = vec4(sharp_to_rgb(c), float(sharp_uniforms.info.y));
}
"#;

/// Jobs with material indices moved past the lights, as in the table blob.
fn table_jobs(input: &CodegenInput, jobs: &[[u32; 4]]) -> Vec<[u32; 4]> {
    let nl = input.lights.len() as u32;
    jobs.iter()
        .map(|j| {
            [
                j[0],
                nl + j[1],
                if j[2] == NO_SECOND {
                    NO_SECOND
                } else {
                    nl + j[2]
                },
                j[3],
            ]
        })
        .collect()
}

/// One compiled pipeline, two bundles (m = 6 sharpened, m = 5 PCA: same vec4 count, different
/// m, matrix and coefficients): only the blobs change between the dispatches, and each run
/// matches its own bundle's f64 reference.
#[test]
fn one_pipeline_renders_two_bundles_from_their_blobs() {
    let a = fixture::input(6, true);
    let mut b = fixture::input(5, false);
    b.bundle_name = "second".into();
    // A different output space too (rows permuted), so a stale matrix cannot pass.
    b.to_rgb.swap(0, 2);
    for (lang, kernel) in [
        (Language::Wgsl, WGSL_BUFFER_KERNEL),
        (Language::Glsl(GlslVersion::Core450), GLSL_BUFFER_KERNEL),
    ] {
        let o = Options {
            matrix: MatrixSource::Uniform {
                group: 0,
                binding: 2,
            },
            ..opts(lang)
        };
        let text_a = generate_with(&a, &o).unwrap();
        let text_b = generate_with(&b, &o).unwrap();
        // Past the header comment, the shader does not depend on the bundle.
        let body = |t: &str| {
            t.lines()
                .filter(|l| !l.starts_with("//"))
                .collect::<Vec<_>>()
                .join("\n")
        };
        assert_eq!(body(&text_a), body(&text_b), "{lang:?}");
        let wgsl = match lang {
            Language::Wgsl => format!("{text_a}{kernel}"),
            _ => {
                let module = parse_glsl(&format!("{text_a}{kernel}"), naga::ShaderStage::Compute);
                let info = validate(&module, "GLSL uniform kernel");
                naga::back::wgsl::write_string(
                    &module,
                    &info,
                    naga::back::wgsl::WriterFlags::empty(),
                )
                .unwrap()
            }
        };
        let inputs = [&a, &b];
        let jobs: Vec<Vec<[u32; 4]>> = inputs.iter().map(|i| common::jobs(i, 100)).collect();
        let gpu_jobs: Vec<Vec<[u32; 4]>> = inputs
            .iter()
            .zip(&jobs)
            .map(|(i, j)| table_jobs(i, j))
            .collect();
        let uniforms: Vec<Vec<u8>> = inputs.iter().map(|i| uniform_blob(i).unwrap()).collect();
        let tables: Vec<Vec<u8>> = inputs.iter().map(|i| table_blob(i).unwrap()).collect();
        let runs: Vec<BufferRun> = (0..2)
            .map(|r| BufferRun {
                jobs: &gpu_jobs[r],
                uniform: &uniforms[r],
                table: &tables[r],
            })
            .collect();
        let Some(outputs) =
            run_pipeline_once(wgpu::ShaderSource::Wgsl(wgsl.as_str().into()), &runs)
                .unwrap_or_else(|e| panic!("{lang:?}: {e}"))
        else {
            println!("SKIPPED: no wgpu adapter (uniform layout)");
            return;
        };
        for (r, input) in inputs.iter().enumerate() {
            let (err, _) = common::max_relative_error(input, &jobs[r], &outputs[r]);
            // The alpha channel carries m as the shader read it from the uniform blob.
            assert!(outputs[r].iter().all(|o| o[3] == input.m() as f32));
            println!(
                "{lang:?} uniform layout, one pipeline, bundle {} (m = {}): {} jobs, max relative error {err:.3e}",
                input.bundle_name,
                input.m(),
                jobs[r].len()
            );
            assert!(err <= 1e-5, "{lang:?} bundle {r}: {err:e}");
        }
        // And the two bundles really differ (the test would not notice a stale matrix else).
        let (cross, _) = common::max_relative_error(&b, &jobs[1], &outputs[0][..jobs[1].len()]);
        assert!(cross > 1e-3, "bundles too similar to tell apart: {cross:e}");
    }
}

#[test]
fn uniform_mode_rejects_constant_tables() {
    let input = fixture::input(4, false);
    let e = generate_with(
        &input,
        &Options {
            with_tables: true,
            matrix: MatrixSource::Uniform {
                group: 0,
                binding: 0,
            },
            ..opts(Language::Wgsl)
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("table"), "{e}");
}
