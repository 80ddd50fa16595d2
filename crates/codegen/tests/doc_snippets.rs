//! The "drop it into your engine" shaders of docs/CODEGEN.md, compiled as written: each block
//! marked `<!-- snippet: NAME -->` is taken from the page, the generated file it includes is
//! written next to it (the options the page names), and a compiler that is not sharp's checks
//! the pair: naga's WGSL front end and validator (WGSL, uniform block), glslangValidator with
//! a real `#include` (GLSL), glslang's HLSL front end and spirv-val (HLSL). MSL has no
//! compiler here: the generated MSL must declare every sharp name the snippet uses. Missing
//! tools print `SKIPPED: ...`.

mod common;

use common::fixture;
use sharp_codegen::{GlslVersion, Language, MatrixSource, Options, generate_with};
use std::path::Path;
use std::process::Command;

/// The snippet named `name` in docs/CODEGEN.md: the fenced block after its marker.
fn snippet(name: &str) -> String {
    let page = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/CODEGEN.md"),
    )
    .unwrap();
    let marker = format!("<!-- snippet: {name} -->");
    let at = page
        .find(&marker)
        .unwrap_or_else(|| panic!("docs/CODEGEN.md has no {marker}"));
    let rest = &page[at + marker.len()..];
    let open = rest.find("```").expect("a fenced block after the marker");
    let body_start = open + rest[open..].find('\n').unwrap() + 1;
    let end = body_start + rest[body_start..].find("\n```").unwrap();
    rest[body_start..end].to_string() + "\n"
}

fn generated(language: Language, uniform: bool, texture_fetch: bool) -> String {
    let input = fixture::input(6, true);
    generate_with(
        &input,
        &Options {
            include: true,
            texture_fetch,
            matrix: if uniform {
                MatrixSource::Uniform {
                    group: 0,
                    binding: 0,
                }
            } else {
                MatrixSource::Constants
            },
            ..Options::new(language)
        },
    )
    .unwrap()
}

fn validate_wgsl(src: &str, what: &str) {
    let module = naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("{what}: {}\n{src}", e.emit_to_string(src)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{what}: naga validation failed: {e:?}"));
    assert_eq!(module.entry_points.len(), 1, "{what}: one entry point");
}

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

#[test]
fn wgsl_snippets_validate_in_naga() {
    let s = snippet("wgsl");
    validate_wgsl(
        &(generated(Language::Wgsl, false, true) + &s),
        "WGSL snippet",
    );
    let h8 = snippet("wgsl-h8");
    assert!(h8.contains("sharp_fetch_h8("));
    validate_wgsl(
        &(generated(Language::Wgsl, false, true) + &h8),
        "WGSL half-float snippet",
    );
    let u = snippet("wgsl-uniform");
    let text = generated(Language::Wgsl, true, false);
    assert!(text.contains("@group(0) @binding(0) var<uniform> sharp_uniforms"));
    validate_wgsl(&(text + &u), "WGSL uniform snippet");
}

#[test]
fn glsl_snippet_compiles_in_glslang_through_include() {
    if !tool("glslangValidator", "glslang-tools") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("sharp.glsl"),
        generated(Language::Glsl(GlslVersion::Core450), false, true),
    )
    .unwrap();
    let spirv_val = tool("spirv-val", "spirv-tools");
    for name in ["glsl", "glsl-h8"] {
        std::fs::write(dir.path().join("main.frag"), snippet(name)).unwrap();
        run_tool(
            dir.path(),
            "glslangValidator",
            &["-V", "main.frag", "-o", "main.spv"],
        );
        if spirv_val {
            run_tool(dir.path(), "spirv-val", &["main.spv"]);
        }
    }
}

#[test]
fn hlsl_snippet_compiles_in_glslang_and_validates_in_spirv_val() {
    if !tool("glslangValidator", "glslang-tools") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("sharp.hlsl"),
        generated(Language::Hlsl, false, false),
    )
    .unwrap();
    std::fs::write(dir.path().join("main.hlsl"), snippet("hlsl")).unwrap();
    run_tool(
        dir.path(),
        "glslangValidator",
        &[
            "-D",
            "-V",
            "-S",
            "frag",
            "-e",
            "main",
            "main.hlsl",
            "-o",
            "main.spv",
        ],
    );
    if tool("spirv-val", "spirv-tools") {
        run_tool(dir.path(), "spirv-val", &["main.spv"]);
    }
}

#[test]
fn msl_snippet_uses_only_names_the_generated_msl_declares() {
    let s = snippet("msl");
    let msl = generated(Language::Msl, false, false);
    assert!(s.contains("#include \"sharp.metal\""));
    for name in ["SharpCoefficients", "sharp_mul", "sharp_to_rgb"] {
        assert!(s.contains(name), "the snippet uses {name}");
    }
    assert!(msl.contains("struct SharpCoefficients"));
    for f in ["sharp_mul(", "sharp_to_rgb("] {
        let decl = msl
            .lines()
            .any(|l| l.contains(f) && !l.trim_start().starts_with("return"));
        assert!(decl, "generated MSL declares {f}");
    }
    assert!(msl.contains("metal::float3 sharp_to_rgb("));
}
