//! The generated WGSL and GLSL are accepted by independent compilers: naga (WGSL and GLSL front
//! ends, then its validator) and, when installed, Khronos' glslangValidator. The constants the
//! compiler reads back are compared with the input, so a printing bug cannot hide.

mod common;

use common::{const_values, expected_matrix_block, expected_table, fixture};
use sharp_codegen::{CodegenInput, GlslVersion, Language, generate};
use std::process::Command;

const MS: [usize; 8] = [1, 3, 4, 5, 8, 9, 12, 16];

fn validate(module: &naga::Module, what: &str) -> naga::valid::ModuleInfo {
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(module)
    .unwrap_or_else(|e| panic!("{what}: naga validation failed: {e:?}"))
}

fn parse_wgsl(src: &str, what: &str) -> naga::Module {
    naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("{what}: {}", e.emit_to_string(src)))
}

fn parse_glsl(src: &str, stage: naga::ShaderStage, what: &str) -> naga::Module {
    naga::front::glsl::Frontend::default()
        .parse(&naga::front::glsl::Options::from(stage), src)
        .unwrap_or_else(|e| panic!("{what}: {}\n{src}", e.emit_to_string(src)))
}

fn check_constants(module: &naga::Module, input: &CodegenInput, what: &str) {
    for j in 0..sharp_codegen::vec4_count(input.m()) {
        assert_eq!(
            const_values(module, &format!("SHARP_TO_RGB_{j}")),
            expected_matrix_block(input, j),
            "{what}: M block {j}"
        );
    }
    assert_eq!(
        const_values(module, "SHARP_LIGHTS"),
        expected_table(&input.lights),
        "{what}: light table"
    );
    assert_eq!(
        const_values(module, "SHARP_MATERIALS"),
        expected_table(&input.materials),
        "{what}: material table"
    );
}

#[test]
fn wgsl_parses_validates_and_holds_the_bundle_constants() {
    for m in MS {
        for sharpen in [false, true] {
            let input = fixture::input(m, sharpen);
            for with_tables in [false, true] {
                let what = format!("WGSL m={m} sharpen={sharpen} tables={with_tables}");
                let src = generate(&input, Language::Wgsl, with_tables).unwrap();
                let module = parse_wgsl(&src, &what);
                validate(&module, &what);
                if with_tables {
                    check_constants(&module, &input, &what);
                    // With an entry point that indexes the tables at run time.
                    let full = format!("{src}{}", common::WGSL_KERNEL);
                    validate(&parse_wgsl(&full, &what), &what);
                }
            }
        }
    }
}

#[test]
fn glsl_450_parses_and_validates_in_naga_as_compute_and_fragment() {
    for m in MS {
        let input = fixture::input(m, true);
        let k = sharp_codegen::vec4_count(m);
        for with_tables in [false, true] {
            let what = format!("GLSL m={m} tables={with_tables}");
            let src = generate(&input, Language::Glsl(GlslVersion::Core450), with_tables).unwrap();
            assert!(src.starts_with("#version 450\n"));
            let frag = format!("{src}{}", common::glsl_fragment(k));
            validate(
                &parse_glsl(&frag, naga::ShaderStage::Fragment, &what),
                &what,
            );
            if with_tables {
                let comp = format!("{src}{}", common::GLSL_KERNEL);
                let module = parse_glsl(&comp, naga::ShaderStage::Compute, &what);
                validate(&module, &what);
                check_constants(&module, &input, &what);
            }
        }
    }
}

#[test]
fn naga_glsl_front_end_rejects_es_so_es_is_checked_by_glslang_only() {
    // Recorded fact for docs/CODEGEN.md: naga 30's GLSL front end accepts only 440/450/460.
    let input = fixture::input(4, false);
    let src = generate(&input, Language::Glsl(GlslVersion::Es300), false).unwrap();
    let frag = format!("{src}{}", common::glsl_fragment(1));
    let r = naga::front::glsl::Frontend::default().parse(
        &naga::front::glsl::Options::from(naga::ShaderStage::Fragment),
        &frag,
    );
    assert!(
        r.is_err(),
        "naga now accepts GLSL ES: validate ES with naga too"
    );
}

fn glslang() -> Option<&'static str> {
    match Command::new("glslangValidator").arg("--version").output() {
        Ok(o) if o.status.success() => Some("glslangValidator"),
        _ => {
            println!("SKIPPED: glslangValidator not installed (apt-get install -y glslang-tools)");
            None
        }
    }
}

fn glslang_accepts(src: &str, file_name: &str, extra: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(file_name);
    std::fs::write(&path, src).unwrap();
    let spv = dir.path().join("out.spv");
    let out = Command::new("glslangValidator")
        .args(extra)
        .arg(&path)
        .arg("-o")
        .arg(&spv)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "glslangValidator rejected {file_name}:\n{}{}\n--- source ---\n{src}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn glslang_accepts_glsl_450_compute_and_fragment_and_es_300_fragment() {
    let Some(_) = glslang() else { return };
    let mut checked = 0;
    for m in MS {
        let input = fixture::input(m, true);
        let k = sharp_codegen::vec4_count(m);
        let core = generate(&input, Language::Glsl(GlslVersion::Core450), true).unwrap();
        // Vulkan semantics (SPIR-V out) for the compute kernel, OpenGL semantics for fragment.
        glslang_accepts(
            &format!("{core}{}", common::GLSL_KERNEL),
            "kernel.comp",
            &["-V", "--target-env", "vulkan1.1"],
        );
        glslang_accepts(
            &format!("{core}{}", common::glsl_fragment(k)),
            "use.frag",
            &["-G"],
        );
        let es = generate(&input, Language::Glsl(GlslVersion::Es300), true).unwrap();
        assert!(es.starts_with("#version 300 es\n"));
        // ES 3.00 has no compute shaders and glslang's ES 300 profile has no SPIR-V target:
        // validate only (no -V / -G, so no -o either).
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("use.frag");
        std::fs::write(&path, format!("{es}{}", common::glsl_fragment(k))).unwrap();
        let out = Command::new("glslangValidator")
            .arg(&path)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "GLSL ES 3.00 rejected (m={m}):\n{}",
            String::from_utf8_lossy(&out.stdout)
        );
        checked += 3;
    }
    println!(
        "glslangValidator accepted {checked} shaders (GLSL 450 compute + fragment, GLSL ES 3.00 fragment)"
    );
}

#[test]
fn output_is_deterministic_and_formatted() {
    let input = fixture::input(6, true);
    for lang in [
        Language::Wgsl,
        Language::Glsl(GlslVersion::Core450),
        Language::Glsl(GlslVersion::Es300),
    ] {
        let a = generate(&input, lang, true).unwrap();
        let b = generate(&input.clone(), lang, true).unwrap();
        assert_eq!(a, b);
        let longest = a.lines().map(str::len).max().unwrap();
        assert!(
            longest < 160,
            "{lang:?}: a {longest}-character line is not human-readable"
        );
        assert!(a.lines().count() > 50);
        assert!(!a.contains("NaN") && !a.contains("inf"), "{lang:?}");
        for needle in [
            "bundle:          synthetic-m6-sharpened",
            "checksum:        0123456789abcdef",
            "grid:            400:700:5 nm (61 samples)",
            "m:               6 sharp coefficients in 2 vec4 (lanes 6..7 are zero)",
            "format version:  1.0",
        ] {
            assert!(a.contains(needle), "{lang:?}: header lacks {needle:?}");
        }
        // Names in comments, index constants beside them.
        assert!(
            a.contains("// 6: led white") && a.contains("SHARP_LIGHT_LED_WHITE"),
            "{lang:?}"
        );
    }
}

#[test]
fn bad_values_are_errors_naming_the_constant() {
    let mut input = fixture::input(4, false);
    input.materials[3].coefficients[2] = f64::NAN;
    let e = generate(&input, Language::Wgsl, true)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(&input.materials[3].name) && e.contains("coefficient 2") && e.contains("NaN"),
        "{e}"
    );
    // Without tables the bad material is not emitted, so it is not an error.
    assert!(generate(&input, Language::Wgsl, false).is_ok());
    let mut input = fixture::input(4, false);
    input.to_rgb[1][3] = 1e300;
    let e = generate(&input, Language::Glsl(GlslVersion::Core450), false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("M[1][3]"), "{e}");
    let mut input = fixture::input(4, false);
    input.lights[0].coefficients.pop();
    let e = generate(&input, Language::Wgsl, false)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("blackbody-2700K") && e.contains("3 coefficients"),
        "{e}"
    );
    let mut input = fixture::input(4, false);
    input.to_rgb = [vec![], vec![], vec![]];
    assert!(generate(&input, Language::Wgsl, false).is_err());
}
