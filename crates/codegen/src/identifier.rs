//! The only two ways a string from a file (a spectrum name, the bundle's file name, a space
//! name, a checksum) reaches generated text: as part of an identifier built by
//! [`constant_suffix`] / [`unique_constants`], or inside a `//` comment via [`comment_text`].
//!
//! Identifiers use a strict character set: ASCII letters, digits and `_`, never a leading digit
//! or underscore, never `__` (GLSL, WGSL and C++ reserve it), never a reserved word of WGSL,
//! GLSL, HLSL or MSL (compared ignoring case), never `gl_` / `naga_` prefixed, and unique within
//! the generated file (collisions get `_2`, `_3`, ...).
//!
//! Comment text is printable ASCII only: every other character, and the characters that could
//! end or extend a comment (`\` for a line continuation, `*` for `*/` and `/*`, `?` for the C
//! trigraph `??/`), is written as `\u{hex}`. So U+2028 / U+2029 (WGSL line breaks), U+0085, CR,
//! LF and a trailing backslash cannot end a comment and turn the rest of a name into code.

use std::collections::BTreeSet;

/// Longest suffix [`constant_suffix`] returns; longer ones are cut and end in a hash of the name.
pub const MAX_SUFFIX_LEN: usize = 48;

/// Longest text [`comment_text`] returns (escapes included); longer names are cut with `...`.
pub const MAX_COMMENT_LEN: usize = 120;

/// Reserved words and keywords of WGSL, GLSL (450 and ES 3.00), HLSL and MSL (C++14 plus the
/// Metal address spaces and types), lower case; identifiers are compared ignoring case.
#[rustfmt::skip]
const RESERVED: &[&str] = &[
    // WGSL keywords and reserved words (WGSL spec section 15.3-15.4).
    "alias", "break", "case", "const", "const_assert", "continue", "continuing", "default",
    "diagnostic", "discard", "else", "enable", "false", "fn", "for", "if", "let", "loop",
    "override", "requires", "return", "struct", "switch", "true", "var", "while", "null", "self",
    "super", "abstract", "active", "alignas", "alignof", "as", "asm", "asm_fragment", "async",
    "attribute", "auto", "await", "become", "binding_array", "cast", "catch", "class", "co_await",
    "co_return", "co_yield", "coherent", "column_major", "common", "compile", "compile_fragment",
    "concept", "const_cast", "consteval", "constexpr", "constinit", "crate", "debugger",
    "decltype", "delete", "demote", "demote_to_helper", "do", "dynamic_cast", "enum", "explicit",
    "export", "extends", "extern", "external", "fallthrough", "filter", "final", "finally",
    "friend", "from", "fxgroup", "get", "goto", "groupshared", "highp", "impl", "implements",
    "import", "inline", "instanceof", "interface", "layout", "lowp", "macro", "macro_rules",
    "match", "mediump", "meta", "mod", "module", "move", "mut", "mutable", "namespace", "new",
    "nil", "noexcept", "noinline", "nointerpolation", "non_coherent", "noncoherent",
    "noperspective", "nullptr", "of", "operator", "package", "packoffset", "partition", "pass",
    "patch", "pixelfragment", "precise", "precision", "premerge", "priv", "protected", "pub",
    "public", "readonly", "ref", "regardless", "register", "reinterpret_cast", "require",
    "resource", "restrict", "row_major", "sampler", "sample", "shared", "signed", "sizeof",
    "smooth", "snorm", "static", "static_assert", "static_cast", "std", "subroutine", "target",
    "template", "this", "thread_local", "throw", "trait", "try", "type", "typedef", "typeid",
    "typename", "typeof", "union", "unless", "unorm", "unsafe", "unsized", "use", "using",
    "varying", "virtual", "volatile", "wgsl", "where", "with", "writeonly", "yield", "array",
    "atomic", "bool", "f16", "f32", "i32", "u32", "mat2x2", "mat2x3", "mat2x4", "mat3x2", "mat3x3",
    "mat3x4", "mat4x2", "mat4x3", "mat4x4", "ptr", "vec2", "vec3", "vec4", "uniform", "storage",
    "workgroup", "private", "function", "handle",
    // GLSL 4.50 / ES 3.00 keywords and reserved words.
    "attribute", "buffer", "centroid", "flat", "in", "inout", "invariant", "out", "float",
    "double", "int", "void", "uint", "lowp", "bvec2", "bvec3", "bvec4", "ivec2", "ivec3", "ivec4",
    "uvec2", "uvec3", "uvec4", "dvec2", "dvec3", "dvec4", "mat2", "mat3", "mat4", "input",
    "output", "hvec2", "hvec3", "hvec4", "fvec2", "fvec3", "fvec4", "half", "fixed", "long",
    "short", "superp", "sampler2d", "sampler3d", "samplercube", "image2d", "atomic_uint", "main",
    "gl_position",
    // HLSL keywords.
    "appendstructuredbuffer", "blendstate", "byteaddressbuffer", "cbuffer", "compileshader",
    "computeshader", "consumestructuredbuffer", "depthstencilstate", "depthstencilview",
    "domainshader", "dword", "float1", "float2", "float3", "float4", "float4x4", "float3x4",
    "float4x3", "geometryshader", "hullshader", "globallycoherent", "linear", "matrix",
    "pixelshader", "point", "line", "lineadj", "triangle", "triangleadj", "rasterizerstate",
    "rendertargetview", "rwbuffer", "rwbyteaddressbuffer", "rwstructuredbuffer", "rwtexture1d",
    "rwtexture2d", "rwtexture3d", "samplercomparisonstate", "samplerstate", "stateblock",
    "stateblock_state", "string", "structuredbuffer", "tbuffer", "technique", "technique10",
    "technique11", "texture", "texture1d", "texture2d", "texture3d", "texturecube", "vector",
    "vertexshader", "uint2", "uint3", "uint4", "int2", "int3", "int4", "min16float", "snorm",
    // MSL / C++14.
    "and", "and_eq", "bitand", "bitor", "bool2", "char", "compl", "constant", "device", "kernel",
    "metal", "not", "not_eq", "or", "or_eq", "thread", "threadgroup", "vertex", "fragment", "xor",
    "xor_eq", "wchar_t", "char16_t", "char32_t", "size_t", "ptrdiff_t", "uchar", "ushort", "ulong",
    "simd", "packed_float3", "private", "typename",
];

/// Module-scope names the generators themselves declare; spectrum index constants never take
/// one of them (a light called `count` must not redefine `SHARP_LIGHT_COUNT`).
pub(crate) const GENERATED_NAMES: &[&str] = &[
    "SHARP_M",
    "SHARP_VEC4_COUNT",
    "SHARP_TO_RGB_0",
    "SHARP_TO_RGB_1",
    "SHARP_TO_RGB_2",
    "SHARP_TO_RGB_3",
    "SHARP_LIGHT_COUNT",
    "SHARP_MATERIAL_COUNT",
    "SHARP_LIGHTS",
    "SHARP_MATERIALS",
    "SHARP_UNIFORM_LAYOUT_VERSION",
    "SharpCoefficients",
    "SharpUniforms",
    "SharpUniformBlock",
    "sharp_uniforms",
    "sharp_mul",
    "sharp_add",
    "sharp_scale",
    "sharp_to_rgb",
    "sharp_fetch",
    "sharp_sample",
];

/// [`GENERATED_NAMES`] as a set.
pub(crate) fn generated_names() -> BTreeSet<String> {
    GENERATED_NAMES.iter().map(|s| s.to_string()).collect()
}

/// True when `s` (ignoring case) is a reserved word of one of the target languages.
pub fn is_reserved_word(s: &str) -> bool {
    let lower = s.to_ascii_lowercase();
    RESERVED.contains(&lower.as_str())
}

/// True when `s` is an identifier [`unique_constants`] may emit: `^[A-Za-z][A-Za-z0-9_]*$`,
/// no `__`, no trailing `_`, not reserved, not starting with `gl_` or `naga_` (any case).
pub fn is_safe_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    let Some(first) = chars.next() else {
        return false;
    };
    let lower = s.to_ascii_lowercase();
    first.is_ascii_alphabetic()
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !s.contains("__")
        && !s.ends_with('_')
        && !is_reserved_word(s)
        && !lower.starts_with("gl_")
        && !lower.starts_with("naga_")
}

/// 32-bit FNV-1a of `bytes` (the short hash that keeps cut suffixes apart).
fn fnv1a(bytes: &[u8]) -> u32 {
    bytes.iter().fold(0x811c_9dc5u32, |h, b| {
        (h ^ u32::from(*b)).wrapping_mul(0x0100_0193)
    })
}

/// Upper-case identifier suffix for a spectrum name: ASCII letters and digits kept, every other
/// run of characters becomes one `_` (never `__`), leading and trailing `_` dropped. An empty
/// result becomes `UNNAMED`; a result longer than [`MAX_SUFFIX_LEN`] is cut and ends in `_` and
/// eight hex digits of a hash of the whole name. The suffix may start with a digit: it is
/// always used after a prefix (see [`unique_constants`]).
pub fn constant_suffix(name: &str) -> String {
    let mut out = String::new();
    for ch in name.chars() {
        if ch.is_ascii_alphanumeric() {
            out.push(ch.to_ascii_uppercase());
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    let trimmed = out.trim_matches('_');
    if trimmed.is_empty() {
        return "UNNAMED".to_string();
    }
    if trimmed.len() <= MAX_SUFFIX_LEN {
        return trimmed.to_string();
    }
    // ASCII only, so byte slicing is on character boundaries.
    let cut = trimmed[..MAX_SUFFIX_LEN - 9].trim_end_matches('_');
    format!("{cut}_{:08X}", fnv1a(name.as_bytes()))
}

/// Unique, safe identifiers `PREFIX_SUFFIX` for a list of names, none equal to an identifier in
/// `taken` (the generator's own names) or to an earlier one: a collision gets `_2`, `_3`, ...
/// so every entry stays addressable. `prefix` must itself be a safe identifier.
pub fn unique_constants(prefix: &str, names: &[String], taken: &BTreeSet<String>) -> Vec<String> {
    debug_assert!(is_safe_identifier(prefix), "{prefix}");
    let mut used: BTreeSet<String> = taken.iter().map(|t| t.to_ascii_lowercase()).collect();
    names
        .iter()
        .map(|n| {
            let base = format!("{prefix}_{}", constant_suffix(n));
            let mut candidate = base.clone();
            let mut k = 2u64;
            // Case-insensitive uniqueness: HLSL semantics and some engines' reflection fold
            // case, and it costs nothing here (suffixes are upper case anyway).
            while !is_safe_identifier(&candidate) || !used.insert(candidate.to_ascii_lowercase()) {
                candidate = format!("{base}_{k}");
                k += 1;
            }
            candidate
        })
        .collect()
}

/// `text` made safe for a `//` comment: printable ASCII (U+0020..U+007E) except `\`, `*` and
/// `?` is kept, every other character is written `\u{hex}`; output longer than
/// [`MAX_COMMENT_LEN`] is cut and ends in `...`. The result has no line break of any language,
/// no trailing backslash, no `/*` or `*/` and no trigraph.
pub fn comment_text(text: &str) -> String {
    let mut out = String::new();
    for ch in text.chars() {
        let piece = if (' '..='~').contains(&ch) && !matches!(ch, '\\' | '*' | '?') {
            ch.to_string()
        } else {
            format!("\\u{{{:x}}}", ch as u32)
        };
        if out.len() + piece.len() > MAX_COMMENT_LEN {
            out.push_str("...");
            break;
        }
        out.push_str(&piece);
    }
    out
}

/// True when `text` is something [`comment_text`] may return: printable ASCII without `*`, `?`,
/// a trailing `\`, or a `\` that does not start a `\u{` escape.
pub fn is_safe_comment(text: &str) -> bool {
    text.bytes()
        .all(|b| (0x20..=0x7e).contains(&b) && b != b'*' && b != b'?')
        && text
            .match_indices('\\')
            .all(|(i, _)| text[i + 1..].starts_with("u{"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suffixes_are_identifier_safe() {
        assert_eq!(constant_suffix("D65"), "D65");
        assert_eq!(constant_suffix("LED-B1"), "LED_B1");
        assert_eq!(constant_suffix("5 YR 6/8"), "5_YR_6_8");
        assert_eq!(constant_suffix("__x__y"), "X_Y");
        assert_eq!(constant_suffix("ß"), "UNNAMED");
        assert_eq!(constant_suffix(""), "UNNAMED");
        let long = "a".repeat(200);
        let s = constant_suffix(&long);
        assert_eq!(s.len(), MAX_SUFFIX_LEN);
        assert_ne!(s, constant_suffix(&"a".repeat(201)));
    }

    #[test]
    fn collisions_get_numbered_and_generator_names_are_avoided() {
        let names: Vec<String> = ["a-b", "a b", "A_B", "a b 2", "count", "Count"]
            .map(String::from)
            .to_vec();
        let taken = BTreeSet::from(["SHARP_LIGHT_COUNT".to_string()]);
        assert_eq!(
            unique_constants("SHARP_LIGHT", &names, &taken),
            vec![
                "SHARP_LIGHT_A_B",
                "SHARP_LIGHT_A_B_2",
                "SHARP_LIGHT_A_B_3",
                "SHARP_LIGHT_A_B_2_2",
                "SHARP_LIGHT_COUNT_2",
                "SHARP_LIGHT_COUNT_3",
            ]
        );
    }

    #[test]
    fn reserved_words_and_bad_shapes_are_rejected() {
        for bad in [
            "",
            "while",
            "FN",
            "Texture2D",
            "cbuffer",
            "kernel",
            "1abc",
            "_x",
            "a__b",
            "a_",
            "gl_Foo",
            "GL_X",
            "naga_x",
            "a-b",
            "é",
        ] {
            assert!(!is_safe_identifier(bad), "{bad:?}");
        }
        assert!(is_safe_identifier("SHARP_LIGHT_D65"));
        // A prefix that would be reserved on its own still yields safe identifiers.
        let ids = unique_constants("X", &["".into(), "1".into()], &BTreeSet::new());
        assert_eq!(ids, vec!["X_UNNAMED", "X_1"]);
    }

    #[test]
    fn comments_cannot_be_escaped() {
        assert_eq!(comment_text("a\nb"), "a\\u{a}b");
        assert_eq!(comment_text("x\u{2028}fn f(){}"), "x\\u{2028}fn f(){}");
        assert_eq!(comment_text("end\\"), "end\\u{5c}");
        assert_eq!(comment_text("a*/b/*c"), "a\\u{2a}/b/\\u{2a}c");
        assert_eq!(comment_text("??/"), "\\u{3f}\\u{3f}/");
        assert_eq!(comment_text("5 YR 6/8"), "5 YR 6/8");
        for s in [
            "a\u{2029}b",
            "\u{85}",
            "\r",
            "é",
            "\\",
            "x".repeat(500).as_str(),
        ] {
            let c = comment_text(s);
            assert!(is_safe_comment(&c), "{s:?} -> {c:?}");
            assert!(c.len() <= MAX_COMMENT_LEN + 3);
        }
        assert!(!is_safe_comment("a\\"));
        assert!(!is_safe_comment("a*/"));
    }
}
