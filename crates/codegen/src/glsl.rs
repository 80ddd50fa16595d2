//! GLSL output: `#version 450` (or `#version 300 es`), `const` globals, a `SharpCoefficients`
//! struct of `vec4` fields and plain functions. The body uses only what GLSL ES 3.00 also has
//! (const arrays of structs, `mat4x3`, `uint`), so the two versions differ only in the first
//! lines.

use crate::header::header_lines;
use crate::identifier::{comment_text, generated_names, unique_constants};
use crate::input::{CodegenInput, NamedCoefficients};
use crate::literal::f32_literal;
use crate::packing::{pack, vec4_count};
use crate::wgsl::mode_notes;
use crate::{CodegenError, Language, MatrixSource, Options};
use std::fmt::Write;

/// Which GLSL dialect the `#version` line declares.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GlslVersion {
    /// Desktop GLSL 4.50 (Vulkan, OpenGL 4.5).
    Core450,
    /// GLSL ES 3.00 (OpenGL ES 3.0, WebGL 2), with `highp` default precision.
    Es300,
}

/// Generates the GLSL text: a `#version` line, the constants and functions. A shader using it
/// appends (or `#include`s after it) its own interface and `main`.
pub fn generate_glsl(
    input: &CodegenInput,
    version: GlslVersion,
    with_tables: bool,
) -> Result<String, CodegenError> {
    generate(
        input,
        version,
        &Options {
            with_tables,
            ..Options::new(Language::Glsl(version))
        },
    )
}

/// Include guard macro of the include mode.
pub const INCLUDE_GUARD: &str = "SHARP_GLSL_INCLUDED";

/// The GLSL text for `o` in dialect `version`.
pub(crate) fn generate(
    input: &CodegenInput,
    version: GlslVersion,
    o: &Options,
) -> Result<String, CodegenError> {
    input.validate()?;
    let m = input.m();
    let k = vec4_count(m);
    let mut s = String::new();
    let mut notes = Vec::new();
    if o.include {
        notes.push(format!(
            "Include mode: no #version; guarded by {INCLUDE_GUARD}. `#include \"sharp.glsl\"` after \
             your #version (and, in ES, precision) lines."
        ));
    } else {
        match version {
            GlslVersion::Core450 => s.push_str("#version 450\n"),
            // Fragment shaders have no default float precision in ES; coefficients need highp.
            GlslVersion::Es300 => {
                s.push_str("#version 300 es\nprecision highp float;\nprecision highp int;\n");
                if o.texture_fetch {
                    s.push_str(
                        "precision highp sampler2DArray;\nprecision highp usampler2DArray;\n",
                    );
                }
            }
        }
    }
    let dialect = match version {
        GlslVersion::Core450 => {
            notes.push(
                "The body below is also valid GLSL ES 3.00: `sharp codegen --glsl-version 300es`."
                    .to_string(),
            );
            "GLSL 450"
        }
        GlslVersion::Es300 => "GLSL ES 3.00",
    };
    notes.extend(mode_notes(o));
    for line in header_lines(input, dialect, &notes) {
        s.push_str(&line);
        s.push('\n');
    }
    if o.include {
        let _ = writeln!(s, "#ifndef {INCLUDE_GUARD}");
        let _ = writeln!(s, "#define {INCLUDE_GUARD}");
    }
    s.push('\n');
    if o.matrix == MatrixSource::Constants {
        let _ = writeln!(s, "// Number of sharp coefficients.");
        let _ = writeln!(s, "const uint SHARP_M = {m}u;");
    }
    let _ = writeln!(s, "// Number of vec4 holding them.");
    let _ = writeln!(s, "const uint SHARP_VEC4_COUNT = {k}u;");
    s.push('\n');

    let _ = writeln!(
        s,
        "// m sharp coefficients: coefficient i is lane i % 4 of field c(i / 4); unused lanes are 0."
    );
    let _ = writeln!(s, "struct SharpCoefficients {{");
    for j in 0..k {
        let _ = writeln!(s, "    vec4 c{j};");
    }
    let _ = writeln!(s, "}};");
    s.push('\n');

    let matrix_terms: Vec<String> = match o.matrix {
        MatrixSource::Constants => {
            constant_matrix(&mut s, input)?;
            (0..k)
                .map(|j| format!("SHARP_TO_RGB_{j} * c.c{j}"))
                .collect()
        }
        MatrixSource::Uniform { group, binding } => {
            let _ = writeln!(
                s,
                "// Layout version of SharpUniforms (info.x), as `sharp codegen --uniform-blob` writes."
            );
            let _ = writeln!(
                s,
                "const uint SHARP_UNIFORM_LAYOUT_VERSION = {}u;",
                crate::UNIFORM_LAYOUT_VERSION
            );
            let _ = writeln!(
                s,
                "// (layout version, m, vec4 count, 0), then the rows of M in {k} blocks: element \
                 3j + r = row r, columns 4j..4j+3 (zero past m). {} bytes.",
                crate::uniform_blob_len(k)
            );
            // ES 3.00 has no binding qualifier (glUniformBlockBinding sets it); desktop GLSL
            // takes `binding`, and Vulkan's `set` only when it is not 0 (OpenGL rejects `set`).
            let layout = match (version, group) {
                (GlslVersion::Es300, _) => "std140".to_string(),
                (GlslVersion::Core450, 0) => format!("std140, binding = {binding}"),
                (GlslVersion::Core450, g) => format!("std140, set = {g}, binding = {binding}"),
            };
            let _ = writeln!(s, "layout({layout}) uniform SharpUniformBlock {{");
            let _ = writeln!(s, "    uvec4 info;");
            let _ = writeln!(s, "    vec4 to_rgb[{}];", 3 * k);
            let _ = writeln!(s, "}} sharp_uniforms;");
            s.push('\n');
            crate::wgsl::uniform_terms(k, "vec3")
        }
    };

    let fields = |f: &dyn Fn(usize) -> String| (0..k).map(f).collect::<Vec<_>>().join(", ");
    let _ = writeln!(
        s,
        "// Componentwise product: light times material, or one more bounce."
    );
    let _ = writeln!(
        s,
        "SharpCoefficients sharp_mul(SharpCoefficients a, SharpCoefficients b) {{"
    );
    let _ = writeln!(
        s,
        "    return SharpCoefficients({});",
        fields(&|j| format!("a.c{j} * b.c{j}"))
    );
    let _ = writeln!(s, "}}");
    s.push('\n');
    let _ = writeln!(s, "// Componentwise sum (accumulating paths).");
    let _ = writeln!(
        s,
        "SharpCoefficients sharp_add(SharpCoefficients a, SharpCoefficients b) {{"
    );
    let _ = writeln!(
        s,
        "    return SharpCoefficients({});",
        fields(&|j| format!("a.c{j} + b.c{j}"))
    );
    let _ = writeln!(s, "}}");
    s.push('\n');
    let _ = writeln!(
        s,
        "// Scaling by a scalar (a BRDF value, a cosine, a pdf weight)."
    );
    let _ = writeln!(
        s,
        "SharpCoefficients sharp_scale(SharpCoefficients a, float k) {{"
    );
    let _ = writeln!(
        s,
        "    return SharpCoefficients({});",
        fields(&|j| format!("a.c{j} * k"))
    );
    let _ = writeln!(s, "}}");
    s.push('\n');
    let _ = writeln!(
        s,
        "// Colour of a colour signal in {} (linear): M times the coefficients.",
        comment_text(&input.space)
    );
    let _ = writeln!(s, "vec3 sharp_to_rgb(SharpCoefficients c) {{");
    let _ = writeln!(s, "    return {};", matrix_terms.join("\n        + "));
    let _ = writeln!(s, "}}");

    if o.texture_fetch {
        s.push('\n');
        let _ = writeln!(
            s,
            "// Coefficients of one texel of a coefficient texture array (layer j = field c<j>)."
        );
        let _ = writeln!(
            s,
            "SharpCoefficients sharp_fetch(highp sampler2DArray t, ivec2 texel, int level) {{"
        );
        let _ = writeln!(
            s,
            "    return SharpCoefficients({});",
            fields(&|j| format!("texelFetch(t, ivec3(texel, {j}), level)"))
        );
        let _ = writeln!(s, "}}");
        let _ = writeln!(
            s,
            "// Filtered coefficients (linear in the spectrum, so filtering them is exact)."
        );
        let _ = writeln!(
            s,
            "SharpCoefficients sharp_sample(highp sampler2DArray t, vec2 uv, float lod) {{"
        );
        let _ = writeln!(
            s,
            "    return SharpCoefficients({});",
            fields(&|j| format!("textureLod(t, vec3(uv, {j}.0), lod)"))
        );
        let _ = writeln!(s, "}}");
        let _ = writeln!(
            s,
            "// Coefficients of one texel of a half-float packed texture array ({}): eight halves \
             per rgba32ui texel, coefficient 2c in the low and 2c+1 in the high 16 bits of channel \
             c; layer l holds fields c<2l>, c<2l+1>. Integer textures cannot be filtered.",
            crate::H8_LAYOUT_NAME
        );
        let _ = writeln!(
            s,
            "SharpCoefficients sharp_fetch_h8(highp usampler2DArray t, ivec2 texel, int level) {{"
        );
        for l in 0..crate::wgsl::h8_layers(k) {
            let _ = writeln!(
                s,
                "    uvec4 h{l} = texelFetch(t, ivec3(texel, {l}), level);"
            );
        }
        let _ = writeln!(
            s,
            "    return SharpCoefficients({});",
            fields(&|j| {
                let (l, a, b) = crate::wgsl::h8_channels(j);
                format!("vec4(unpackHalf2x16(h{l}.{a}), unpackHalf2x16(h{l}.{b}))")
            })
        );
        let _ = writeln!(s, "}}");
    }

    if o.with_tables {
        table(&mut s, "LIGHT", "lights", &input.lights)?;
        table(&mut s, "MATERIAL", "materials", &input.materials)?;
    }
    if o.include {
        let _ = writeln!(s, "\n#endif // {INCLUDE_GUARD}");
    }
    Ok(s)
}

/// `SHARP_TO_RGB_j`: block j of M holds columns 4j..4j+3 as a mat4x3 (4 columns, 3 rows), so
/// M * c = sum_j block_j * c_j.
fn constant_matrix(s: &mut String, input: &CodegenInput) -> Result<(), CodegenError> {
    let m = input.m();
    for j in 0..vec4_count(m) {
        let _ = writeln!(
            s,
            "// Columns {}..{} of M ({} from sharp coefficients); zero columns pad past m.",
            4 * j,
            4 * j + 3,
            comment_text(&input.space)
        );
        let _ = writeln!(s, "const mat4x3 SHARP_TO_RGB_{j} = mat4x3(");
        let cols = (4 * j..4 * j + 4)
            .map(|c| {
                let lits = (0..3)
                    .map(|r| {
                        let v = if c < m { input.to_rgb[r][c] } else { 0.0 };
                        f32_literal(v, &format!("M[{r}][{c}]"))
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                Ok(format!("    vec3({})", lits.join(", ")))
            })
            .collect::<Result<Vec<_>, CodegenError>>()?;
        let _ = writeln!(s, "{}", cols.join(",\n"));
        let _ = writeln!(s, ");");
    }
    s.push('\n');
    Ok(())
}

fn table(
    s: &mut String,
    kind: &str,
    plural: &str,
    entries: &[NamedCoefficients],
) -> Result<(), CodegenError> {
    s.push('\n');
    let n = entries.len();
    let _ = writeln!(
        s,
        "// The bundle's {plural}: index constants, then the coefficient table."
    );
    let _ = writeln!(s, "const uint SHARP_{kind}_COUNT = {n}u;");
    if n == 0 {
        // GLSL has no zero-length arrays; the count alone tells the shader there are none.
        return Ok(());
    }
    let names: Vec<String> = entries.iter().map(|e| e.name.clone()).collect();
    for (i, id) in unique_constants(&format!("SHARP_{kind}"), &names, &generated_names())
        .iter()
        .enumerate()
    {
        let _ = writeln!(s, "const uint {id} = {i}u;");
    }
    let _ = writeln!(
        s,
        "const SharpCoefficients SHARP_{kind}S[{n}] = SharpCoefficients[{n}]("
    );
    for (i, e) in entries.iter().enumerate() {
        let _ = writeln!(s, "    // {i}: {}", comment_text(&e.name));
        let vecs = pack(&e.coefficients)
            .iter()
            .enumerate()
            .map(|(j, v)| {
                let lits = v
                    .iter()
                    .enumerate()
                    .map(|(l, x)| {
                        f32_literal(
                            *x,
                            &format!("{plural} '{}' coefficient {}", e.name, 4 * j + l),
                        )
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                Ok(format!("vec4({})", lits.join(", ")))
            })
            .collect::<Result<Vec<_>, CodegenError>>()?;
        let sep = if i + 1 < n { "," } else { "" };
        if vecs.len() == 1 {
            let _ = writeln!(s, "    SharpCoefficients({}){sep}", vecs[0]);
        } else {
            // One vec4 per line keeps lines short enough to read and diff.
            let _ = writeln!(
                s,
                "    SharpCoefficients(\n        {}\n    ){sep}",
                vecs.join(",\n        ")
            );
        }
    }
    let _ = writeln!(s, ");");
    Ok(())
}
