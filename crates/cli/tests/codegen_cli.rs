//! `sharp codegen` end to end: the emitted WGSL and GLSL compile in naga, their constants equal
//! what `sharp inspect --json` reports for the same bundle, outputs are byte-identical across
//! runs, and bad inputs fail with a clear message and no output file.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn sharp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sharp"))
        .args(args)
        .output()
        .expect("run sharp")
}

fn example_bundle(dir: &Path) -> PathBuf {
    let p = dir.join("example.sharp");
    sharp_bundle::example_bundle().write_atomic(&p).unwrap();
    p
}

/// f32 leaves of a module constant (Compose trees of literals).
fn const_values(module: &naga::Module, name: &str) -> Vec<f32> {
    fn walk(module: &naga::Module, h: naga::Handle<naga::Expression>, out: &mut Vec<f32>) {
        match &module.global_expressions[h] {
            naga::Expression::Literal(naga::Literal::F32(v)) => out.push(*v),
            naga::Expression::Compose { components, .. } => {
                components.iter().for_each(|c| walk(module, *c, out))
            }
            naga::Expression::ZeroValue(ty) => match &module.types[*ty].inner {
                naga::TypeInner::Vector { size, .. } => {
                    out.extend(std::iter::repeat_n(0.0, *size as usize))
                }
                other => panic!("zero value of {other:?}"),
            },
            other => panic!("unexpected constant expression {other:?}"),
        }
    }
    let (_, c) = module
        .constants
        .iter()
        .find(|(_, c)| c.name.as_deref() == Some(name))
        .expect(name);
    let mut out = Vec::new();
    walk(module, c.init, &mut out);
    out
}

fn inspect_json(bundle: &Path) -> serde_json::Value {
    let out = sharp(&["inspect", bundle.to_str().unwrap(), "--json"]);
    assert!(
        out.status.success(),
        "inspect: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// M columns (padded to 4 per block) and tables as the shader should hold them, from JSON.
fn expected_from_json(j: &serde_json::Value, space: &str) -> (Vec<Vec<f32>>, Vec<f32>, Vec<f32>) {
    let m = j["m"].as_u64().unwrap() as usize;
    let k = m.div_ceil(4);
    let rows = &j["to_rgb"][space];
    let blocks = (0..k)
        .map(|b| {
            (4 * b..4 * b + 4)
                .flat_map(|c| (0..3).map(move |r| (r, c)))
                .map(|(r, c)| {
                    if c < m {
                        rows[r][c].as_f64().unwrap() as f32
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    let table = |order: &str, table: &str| -> Vec<f32> {
        j[order]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|n| {
                let c = &j[table][n.as_str().unwrap()];
                (0..4 * k).map(move |i| {
                    if i < m {
                        c[i].as_f64().unwrap() as f32
                    } else {
                        0.0
                    }
                })
            })
            .collect()
    };
    (
        blocks,
        table("light_order", "lights"),
        table("material_order", "materials"),
    )
}

fn check_module(module: &naga::Module, j: &serde_json::Value, space: &str) {
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(module)
    .expect("naga validation");
    let (blocks, lights, materials) = expected_from_json(j, space);
    for (b, want) in blocks.iter().enumerate() {
        assert_eq!(
            &const_values(module, &format!("SHARP_TO_RGB_{b}")),
            want,
            "{space} block {b}"
        );
    }
    assert_eq!(const_values(module, "SHARP_LIGHTS"), lights);
    assert_eq!(const_values(module, "SHARP_MATERIALS"), materials);
}

#[test]
fn codegen_constants_match_inspect_json_in_both_languages() {
    let dir = tempfile::tempdir().unwrap();
    let bundle = example_bundle(dir.path());
    let j = inspect_json(&bundle);
    for space in ["srgb-linear", "rec2020", "acescg", "xyz"] {
        let wgsl = dir.path().join(format!("{space}.wgsl"));
        let out = sharp(&[
            "codegen",
            bundle.to_str().unwrap(),
            "--lang",
            "wgsl",
            "--space",
            space,
            "--with-tables",
            "--out",
            wgsl.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = std::fs::read_to_string(&wgsl).unwrap();
        assert!(text.contains(&format!(
            "// checksum:        {}",
            j["checksum"].as_str().unwrap()
        )));
        assert!(text.contains(&format!("// output space:    {space}")));
        let module = naga::front::wgsl::parse_str(&text)
            .unwrap_or_else(|e| panic!("{}", e.emit_to_string(&text)));
        check_module(&module, &j, space);

        let glsl = dir.path().join(format!("{space}.glsl"));
        let out = sharp(&[
            "codegen",
            bundle.to_str().unwrap(),
            "--lang",
            "glsl",
            "--space",
            space,
            "--with-tables",
            "--out",
            glsl.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = std::fs::read_to_string(&glsl).unwrap();
        assert!(text.starts_with("#version 450\n"));
        let frag = format!(
            "{text}\nlayout(location = 0) out vec4 o;\nvoid main() {{ o = vec4(sharp_to_rgb(sharp_mul(SHARP_LIGHTS[0], SHARP_MATERIALS[1])), 1.0); }}\n"
        );
        let module = naga::front::glsl::Frontend::default()
            .parse(
                &naga::front::glsl::Options::from(naga::ShaderStage::Fragment),
                &frag,
            )
            .unwrap_or_else(|e| panic!("{}", e.emit_to_string(&frag)));
        check_module(&module, &j, space);
    }
}

#[test]
fn codegen_is_byte_identical_across_runs_and_es_variant_is_selectable() {
    let dir = tempfile::tempdir().unwrap();
    let bundle = example_bundle(dir.path());
    let mut texts = Vec::new();
    for i in 0..2 {
        let out_path = dir.path().join(format!("run{i}.glsl"));
        let out = sharp(&[
            "codegen",
            bundle.to_str().unwrap(),
            "--lang",
            "glsl",
            "--glsl-version",
            "300es",
            "--with-tables",
            "--out",
            out_path.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        texts.push(std::fs::read(&out_path).unwrap());
    }
    assert_eq!(texts[0], texts[1]);
    assert!(texts[0].starts_with(b"#version 300 es\nprecision highp float;\n"));
}

#[test]
fn codegen_bad_inputs_fail_clearly_without_output() {
    let dir = tempfile::tempdir().unwrap();
    let bundle = example_bundle(dir.path());
    let out_path = dir.path().join("out.wgsl");
    let o = out_path.to_str().unwrap();

    let missing = dir.path().join("missing.sharp");
    let r = sharp(&[
        "codegen",
        missing.to_str().unwrap(),
        "--lang",
        "wgsl",
        "--out",
        o,
    ]);
    assert!(!r.status.success());
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("missing.sharp"), "{err}");
    assert!(!out_path.exists());

    let mut bytes = std::fs::read(&bundle).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x40;
    let corrupt = dir.path().join("corrupt.sharp");
    std::fs::write(&corrupt, &bytes).unwrap();
    let r = sharp(&[
        "codegen",
        corrupt.to_str().unwrap(),
        "--lang",
        "wgsl",
        "--out",
        o,
    ]);
    assert!(!r.status.success());
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("corrupt.sharp"), "{err}");
    assert!(!out_path.exists());

    let r = sharp(&[
        "codegen",
        bundle.to_str().unwrap(),
        "--lang",
        "wgsl",
        "--space",
        "p3",
        "--out",
        o,
    ]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("--space p3"));
    assert!(!out_path.exists());

    let r = sharp(&[
        "codegen",
        bundle.to_str().unwrap(),
        "--lang",
        "cuda",
        "--out",
        o,
    ]);
    assert!(!r.status.success());
    assert!(!out_path.exists());
}

/// Issue 11 defect 4: the bundle's file name is copied into the header comment; a U+2028 /
/// U+2029 (WGSL line breaks) or a trailing backslash (GLSL line continuation) in it must not
/// turn the rest of the name into code.
#[test]
fn hostile_bundle_file_names_stay_inside_comments() {
    let dir = tempfile::tempdir().unwrap();
    let j = inspect_json(&example_bundle(dir.path()));
    for stem in [
        "ex\u{2028}fn attacker() -> f32 { return 1.0; }\u{2028}",
        "ex\u{2029}const ATTACKER: u32 = 1u;",
        "ends in a backslash \\",
        // (A file name cannot hold `/`, so `*/` cannot come from it.)
        "nel\u{85}const ATTACKER: u32 = 1u;\ttab",
    ] {
        let bundle = dir.path().join(format!("{stem}.sharp"));
        sharp_bundle::example_bundle()
            .write_atomic(&bundle)
            .unwrap();
        for lang in ["wgsl", "glsl", "hlsl", "msl"] {
            let out_path = dir.path().join(format!("out.{lang}"));
            let r = sharp(&[
                "codegen",
                bundle.to_str().unwrap(),
                "--lang",
                lang,
                "--with-tables",
                "--out",
                out_path.to_str().unwrap(),
            ]);
            assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
            let text = std::fs::read_to_string(&out_path).unwrap();
            for line in text.lines() {
                assert!(line.bytes().all(|b| (0x20..=0x7e).contains(&b)), "{line:?}");
                assert!(!line.ends_with('\\') && !line.contains("*/"), "{line:?}");
                let code = line.split("//").next().unwrap();
                assert!(
                    !code.to_ascii_lowercase().contains("attacker"),
                    "{lang}: {line}"
                );
            }
            assert!(
                text.contains("// bundle:          ex\\u{2028}fn attacker()")
                    || !stem.contains('\u{2028}')
            );
            let module = match lang {
                "wgsl" => naga::front::wgsl::parse_str(&text).unwrap(),
                "glsl" => {
                    let frag = format!(
                        "{text}\nlayout(location = 0) out vec4 o;\nvoid main() {{ o = vec4(sharp_to_rgb(SHARP_LIGHTS[0]), 1.0); }}\n"
                    );
                    naga::front::glsl::Frontend::default()
                        .parse(
                            &naga::front::glsl::Options::from(naga::ShaderStage::Fragment),
                            &frag,
                        )
                        .unwrap_or_else(|e| panic!("{}", e.emit_to_string(&frag)))
                }
                _ => continue,
            };
            check_module(&module, &j, "srgb-linear");
            // The generator's four functions (and, from GLSL, the wrapper's `main`).
            let functions: Vec<_> = module
                .functions
                .iter()
                .filter_map(|(_, f)| f.name.clone())
                .filter(|f| f != "main")
                .collect();
            assert_eq!(functions.len(), 4, "{lang}: extra functions {functions:?}");
        }
    }
}

/// `--uniform --uniform-blob`: the blob holds M as `sharp inspect --json` reports it, in the
/// std140 layout the generated block declares; `--include` drops `#version`.
#[test]
fn uniform_blob_and_include_flags() {
    let dir = tempfile::tempdir().unwrap();
    let bundle = example_bundle(dir.path());
    let j = inspect_json(&bundle);
    let out_path = dir.path().join("sharp.glsl");
    let blob = dir.path().join("m.bin");
    let tables = dir.path().join("t.bin");
    let r = sharp(&[
        "codegen",
        bundle.to_str().unwrap(),
        "--lang",
        "glsl",
        "--include",
        "--uniform",
        "--uniform-binding",
        "3",
        "--uniform-blob",
        blob.to_str().unwrap(),
        "--table-blob",
        tables.to_str().unwrap(),
        "--out",
        out_path.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = std::fs::read_to_string(&out_path).unwrap();
    assert!(!text.lines().any(|l| l.starts_with("#version")));
    assert!(text.contains("#ifndef SHARP_GLSL_INCLUDED"));
    assert!(text.contains("layout(std140, binding = 3) uniform SharpUniformBlock"));
    let bytes = std::fs::read(&blob).unwrap();
    let m = j["m"].as_u64().unwrap() as usize;
    let k = m.div_ceil(4);
    assert_eq!(bytes.len(), 16 + 48 * k);
    let f = |o: usize| f32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
    let rows = &j["to_rgb"]["srgb-linear"];
    for c in 0..m {
        for r in 0..3 {
            let at = 16 + 16 * (3 * (c / 4) + r) + 4 * (c % 4);
            assert_eq!(f(at), rows[r][c].as_f64().unwrap() as f32);
        }
    }
    let (_, lights, materials) = expected_from_json(&j, "srgb-linear");
    let t = std::fs::read(&tables).unwrap();
    let want: Vec<u8> = lights
        .iter()
        .chain(&materials)
        .flat_map(|v| v.to_le_bytes())
        .collect();
    assert_eq!(t, want);
    // --with-tables and --uniform conflict (tables would pin the shader to one bundle).
    let r = sharp(&[
        "codegen",
        bundle.to_str().unwrap(),
        "--lang",
        "wgsl",
        "--uniform",
        "--with-tables",
        "--out",
        dir.path().join("x.wgsl").to_str().unwrap(),
    ]);
    assert!(!r.status.success());
    assert!(!dir.path().join("x.wgsl").exists());
}
