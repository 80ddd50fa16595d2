//! Issue 11, defect 4: strings from a bundle (spectrum names, the bundle's file name) never
//! reach generated code raw. Each hostile name below is put into a synthetic bundle; the
//! generated WGSL, GLSL (plain and include mode), HLSL and MSL must then (a) be accepted by
//! naga (and glslangValidator when installed), (b) declare no function or constant other than
//! the generator's own and the index constants, none named after the attacker, (c) hold every
//! coefficient of the bundle, in order, and (d) have comments of escaped printable ASCII only.

mod common;

use common::fixture;
use sharp_codegen::{
    CodegenInput, GlslVersion, Language, Options, generate_with, is_safe_comment,
    is_safe_identifier,
};
use std::process::Command;

/// Names that broke out of a comment before the fix, or that collide or are reserved.
fn hostile_names() -> Vec<(&'static str, String)> {
    let entry = "SharpCoefficients(vec4<f32>(9.0, 9.0, 9.0, 9.0), vec4<f32>(9.0, 9.0, 9.0, 9.0)),";
    vec![
        (
            "U+2028 function",
            "red\u{2028}fn attacker() -> f32 { return 1.0; }\u{2028}".into(),
        ),
        ("U+2029 table entry", format!("x\u{2029}{entry}")),
        ("U+2028 table entry", format!("y\u{2028}{entry}\u{2028}")),
        ("U+0085 NEL", "z\u{85}const ATTACKER_K: u32 = 1u;".into()),
        ("CR", "w\rconst ATTACKER_CR: u32 = 7u;".into()),
        ("trailing backslash", "swallow the next line \\".into()),
        ("block comment", "a */ fn attacker_block() {} /* b".into()),
        ("block comment open", "/* unterminated".into()),
        ("collision 1", "a-b".into()),
        ("collision 2", "a b".into()),
        ("collision 3", "A_B".into()),
        ("collision with generator", "count".into()),
        ("reserved wgsl", "fn".into()),
        ("reserved glsl", "main".into()),
        ("reserved hlsl", "cbuffer".into()),
        ("reserved msl", "kernel".into()),
        ("empty", String::new()),
        ("digits", "123".into()),
        ("non-ASCII", "Grün ß 赤".into()),
        ("trigraph", "what??/".into()),
    ]
}

fn hostile_input(bundle_name: &str) -> CodegenInput {
    let mut input = fixture::input(6, true);
    input.bundle_name = bundle_name.to_string();
    for (e, (_, name)) in input.materials.iter_mut().zip(hostile_names()) {
        e.name = name;
    }
    input.lights[0].name = "light\u{2028}fn attacker_light() {}\\".into();
    input
}

const HOSTILE_BUNDLE_NAMES: [&str; 3] = [
    "bundle\u{2028}fn attacker_bundle() -> u32 { return 1u; }\u{2028}const SHARP_Q: u32 = 1u;",
    "bundle\u{2029}const ATTACKER_P: u32 = 2u;",
    "ends in backslash\\",
];

/// Text-level invariants that hold for every language.
fn check_text(text: &str, what: &str) {
    for (n, line) in text.lines().enumerate() {
        assert!(
            line.bytes().all(|b| (0x20..=0x7e).contains(&b)),
            "{what}: line {n} is not printable ASCII: {line:?}"
        );
        assert!(
            !line.ends_with('\\'),
            "{what}: line {n} ends in a backslash"
        );
        assert!(
            !line.contains("/*") && !line.contains("*/"),
            "{what}: line {n}: {line}"
        );
        let (code, comment) = match line.find("//") {
            Some(i) => (&line[..i], Some(&line[i + 2..])),
            None => (line, None),
        };
        // A sanitised index constant may contain the word (SHARP_MATERIAL_..._ATTACKER); a
        // token of its own (a function, a constant) may not.
        for token in code.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_')) {
            let t = token.to_ascii_lowercase();
            assert!(
                !t.starts_with("attacker")
                    && (t.is_empty() || t.starts_with("sharp") || !t.contains("attacker")),
                "{what}: attacker token {token:?} in code at line {n}: {line}"
            );
        }
        if let Some(c) = comment {
            assert!(
                is_safe_comment(c),
                "{what}: unsafe comment at line {n}: {c:?}"
            );
        }
    }
    assert!(!text.contains('\r'));
}

fn validate(module: &naga::Module, what: &str) {
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(module)
    .unwrap_or_else(|e| panic!("{what}: naga validation failed: {e:?}"));
}

/// Every constant and function of `module` is the generator's, or a safe index constant; the
/// index constants of a table are 0..n in order; the tables hold the bundle's coefficients.
fn check_module(module: &naga::Module, input: &CodegenInput, what: &str) {
    let functions: Vec<&str> = module
        .functions
        .iter()
        .filter_map(|(_, f)| f.name.as_deref())
        // naga's GLSL front end keeps the test wrapper's `main` as a function too.
        .filter(|f| *f != "main")
        .collect();
    for f in &functions {
        assert!(
            ["sharp_mul", "sharp_add", "sharp_scale", "sharp_to_rgb"].contains(f),
            "{what}: unexpected function {f}"
        );
    }
    assert_eq!(functions.len(), 4, "{what}: {functions:?}");
    let mut light_ids = Vec::new();
    let mut material_ids = Vec::new();
    for (_, c) in module.constants.iter() {
        let name = c.name.as_deref().unwrap_or("");
        assert!(
            is_safe_identifier(name),
            "{what}: unsafe constant name {name:?}"
        );
        let generator = [
            "SHARP_M",
            "SHARP_VEC4_COUNT",
            "SHARP_LIGHT_COUNT",
            "SHARP_MATERIAL_COUNT",
            "SHARP_LIGHTS",
            "SHARP_MATERIALS",
        ];
        if generator.contains(&name) || name.starts_with("SHARP_TO_RGB_") {
            continue;
        }
        let value = match module.global_expressions[c.init] {
            naga::Expression::Literal(naga::Literal::U32(v)) => v,
            ref other => panic!("{what}: constant {name} = {other:?}"),
        };
        if name.starts_with("SHARP_LIGHT_") {
            light_ids.push((name.to_string(), value));
        } else if name.starts_with("SHARP_MATERIAL_") {
            material_ids.push((name.to_string(), value));
        } else {
            panic!("{what}: unexpected constant {name}");
        }
    }
    for (ids, n) in [
        (&light_ids, input.lights.len()),
        (&material_ids, input.materials.len()),
    ] {
        let values: Vec<u32> = ids.iter().map(|(_, v)| *v).collect();
        assert_eq!(values, (0..n as u32).collect::<Vec<_>>(), "{what}: {ids:?}");
        let mut names: Vec<String> = ids.iter().map(|(n, _)| n.to_ascii_lowercase()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), n, "{what}: index constants collide: {ids:?}");
    }
    assert_eq!(
        common::const_values(module, "SHARP_LIGHTS"),
        common::expected_table(&input.lights),
        "{what}: light table"
    );
    assert_eq!(
        common::const_values(module, "SHARP_MATERIALS"),
        common::expected_table(&input.materials),
        "{what}: material table"
    );
    for j in 0..2 {
        assert_eq!(
            common::const_values(module, &format!("SHARP_TO_RGB_{j}")),
            common::expected_matrix_block(input, j),
            "{what}: M block {j}"
        );
    }
}

fn glslang_available() -> bool {
    let ok = Command::new("glslangValidator")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        println!("SKIPPED: glslangValidator not installed (apt-get install -y glslang-tools)");
    }
    ok
}

fn glslang_accepts(files: &[(&str, &str)], main: &str, args: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    let out = Command::new("glslangValidator")
        .current_dir(dir.path())
        .args(args)
        .arg(main)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "glslangValidator rejected {main}:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn hostile_names_cannot_inject_code_in_any_language() {
    let glslang = glslang_available();
    let mut checked = 0;
    for bundle_name in HOSTILE_BUNDLE_NAMES {
        let input = hostile_input(bundle_name);
        let opts = |language| Options {
            with_tables: true,
            ..Options::new(language)
        };
        // WGSL: naga reads back every constant.
        let wgsl = generate_with(&input, &opts(Language::Wgsl)).unwrap();
        check_text(&wgsl, "WGSL");
        let module = naga::front::wgsl::parse_str(&wgsl)
            .unwrap_or_else(|e| panic!("{}", e.emit_to_string(&wgsl)));
        validate(&module, "WGSL");
        check_module(&module, &input, "WGSL");

        // GLSL 450 and its include mode, through naga's GLSL front end and glslang.
        let glsl = generate_with(&input, &opts(Language::Glsl(GlslVersion::Core450))).unwrap();
        check_text(&glsl, "GLSL");
        let frag = format!("{glsl}{}", common::glsl_fragment(2));
        let module = naga::front::glsl::Frontend::default()
            .parse(
                &naga::front::glsl::Options::from(naga::ShaderStage::Fragment),
                &frag,
            )
            .unwrap_or_else(|e| panic!("{}", e.emit_to_string(&frag)));
        validate(&module, "GLSL");
        check_module(&module, &input, "GLSL");
        let include = generate_with(
            &input,
            &Options {
                include: true,
                ..opts(Language::Glsl(GlslVersion::Core450))
            },
        )
        .unwrap();
        check_text(&include, "GLSL include");
        if glslang {
            glslang_accepts(&[("use.frag", &frag)], "use.frag", &["-G"]);
            let main = format!(
                "#version 450\n#extension GL_GOOGLE_include_directive : require\n#include \"sharp.glsl\"\n{}",
                common::glsl_fragment(2)
            );
            glslang_accepts(
                &[("sharp.glsl", &include), ("main.frag", &main)],
                "main.frag",
                &["-V"],
            );
            let es = generate_with(&input, &opts(Language::Glsl(GlslVersion::Es300))).unwrap();
            check_text(&es, "GLSL ES");
            let es_frag = format!("{es}{}", common::glsl_fragment(2));
            glslang_accepts(&[("use.frag", &es_frag)], "use.frag", &[]);
        }

        // HLSL and MSL are naga translations: check their text, and that they declare no
        // attacker function (check_text looks at every code token).
        for language in [Language::Hlsl, Language::Msl] {
            let text = generate_with(&input, &opts(language)).unwrap();
            check_text(&text, language.short_name());
            assert!(text.contains("sharp_to_rgb"), "{language:?}");
        }
        checked += 1;
    }
    println!(
        "{checked} hostile bundle names x {} hostile material names: WGSL, GLSL 450 (+ include, ES), HLSL, MSL clean; glslang {}",
        hostile_names().len(),
        if glslang { "ran" } else { "skipped" }
    );
}

#[test]
fn every_index_constant_is_a_safe_unique_identifier() {
    let input = hostile_input("b");
    let wgsl = generate_with(
        &input,
        &Options {
            with_tables: true,
            ..Options::new(Language::Wgsl)
        },
    )
    .unwrap();
    let ids: Vec<&str> = wgsl
        .lines()
        .filter_map(|l| l.strip_prefix("const SHARP_MATERIAL_"))
        .filter_map(|l| l.split(':').next())
        .collect();
    // COUNT, then one per material; the reserved-word, colliding and empty names all present.
    for want in [
        "COUNT", "A_B", "A_B_2", "A_B_3", "COUNT_2", "FN", "MAIN", "CBUFFER", "KERNEL", "UNNAMED",
        "123",
    ] {
        assert!(ids.contains(&want), "{want} missing from {ids:?}");
    }
    assert_eq!(ids.len(), 1 + input.materials.len());
}
