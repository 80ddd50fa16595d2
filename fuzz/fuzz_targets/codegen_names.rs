//! Fuzz the codegen identifier / comment path: arbitrary bytes become spectrum names and the
//! bundle name of a small input; the generated WGSL and GLSL (plain and include mode) must keep
//! the invariants of `sharp_codegen::identifier` (issue 11, defect 4):
//! - every line is printable ASCII, none ends in `\`, none holds `/*` or `*/`;
//! - every `//` comment passes `is_safe_comment`;
//! - every declared constant matches ^[A-Za-z_][A-Za-z0-9_]*$ (and `is_safe_identifier`),
//!   the index constants are distinct and number exactly the entries;
//! - naga parses and validates the WGSL, with exactly the generator's four functions.
#![no_main]

use sharp_codegen::{
    CodegenInput, GlslVersion, Language, NamedCoefficients, Options, generate_with,
    is_safe_comment, is_safe_identifier,
};

fn is_identifier(s: &str) -> bool {
    let mut c = s.chars();
    c.next()
        .is_some_and(|f| f.is_ascii_alphabetic() || f == '_')
        && c.all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
}

fn check_text(text: &str) {
    for line in text.lines() {
        assert!(line.bytes().all(|b| (0x20..=0x7e).contains(&b)), "{line:?}");
        assert!(!line.ends_with('\\'), "{line:?}");
        assert!(!line.contains("/*") && !line.contains("*/"), "{line:?}");
        if let Some(i) = line.find("//") {
            assert!(is_safe_comment(&line[i + 2..]), "{line:?}");
        }
    }
    assert!(!text.contains('\r'));
}

fn run(data: &[u8]) {
    // Names are the 0xFF-separated pieces (lossy UTF-8): the first is the bundle name, then
    // alternately lights and materials.
    let mut pieces = data
        .split(|b| *b == 0xff)
        .map(|p| String::from_utf8_lossy(p).into_owned());
    let bundle_name = pieces.next().unwrap_or_default();
    let mut lights = Vec::new();
    let mut materials = Vec::new();
    for (i, name) in pieces.take(64).enumerate() {
        let e = NamedCoefficients {
            name,
            coefficients: vec![0.25 + i as f64, -0.5, 1.0],
        };
        if i % 2 == 0 { lights.push(e) } else { materials.push(e) }
    }
    let input = CodegenInput {
        bundle_name: bundle_name.clone(),
        checksum_hex: bundle_name.chars().rev().collect(),
        format_version: "1.0".into(),
        grid: Default::default(),
        space: bundle_name,
        to_rgb: [vec![1.0, 0.0, 0.0], vec![0.0, 1.0, 0.0], vec![0.0, 0.0, 1.0]],
        lights,
        materials,
    };
    for (language, include) in [
        (Language::Wgsl, false),
        (Language::Glsl(GlslVersion::Core450), false),
        (Language::Glsl(GlslVersion::Core450), true),
        (Language::Glsl(GlslVersion::Es300), false),
    ] {
        let text = generate_with(
            &input,
            &Options {
                with_tables: true,
                include,
                ..Options::new(language)
            },
        )
        .expect("valid input generates");
        check_text(&text);
        for line in text.lines() {
            let Some(rest) = line.strip_prefix("const ") else {
                continue;
            };
            // WGSL: `const NAME: type = ...`; GLSL: `const type NAME = ...` / `NAME[n] = ...`.
            let mut words = rest.split([' ', ':', '[']).filter(|w| !w.is_empty());
            let name = if language == Language::Wgsl {
                words.next()
            } else {
                words.nth(1)
            }
            .unwrap_or("");
            assert!(is_identifier(name) && is_safe_identifier(name), "{name:?} in {line:?}");
        }
        if language == Language::Wgsl {
            let module = naga::front::wgsl::parse_str(&text).expect("WGSL parses");
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::all(),
            )
            .validate(&module)
            .expect("WGSL validates");
            assert_eq!(module.functions.len(), 4);
            let mut index_constants: Vec<String> = module
                .constants
                .iter()
                .filter_map(|(_, c)| c.name.clone())
                .filter(|n| {
                    !matches!(
                        n.as_str(),
                        "SHARP_M"
                            | "SHARP_VEC4_COUNT"
                            | "SHARP_LIGHT_COUNT"
                            | "SHARP_MATERIAL_COUNT"
                            | "SHARP_LIGHTS"
                            | "SHARP_MATERIALS"
                    ) && !n.starts_with("SHARP_TO_RGB_")
                })
                .map(|n| n.to_ascii_lowercase())
                .collect();
            let n = index_constants.len();
            assert_eq!(n, input.lights.len() + input.materials.len());
            index_constants.sort();
            index_constants.dedup();
            assert_eq!(index_constants.len(), n, "index constants collide");
        }
    }
}

libfuzzer_sys::fuzz_target!(|data: &[u8]| run(data));
