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
        "hlsl",
        "--out",
        o,
    ]);
    assert!(!r.status.success());
    assert!(!out_path.exists());
}
