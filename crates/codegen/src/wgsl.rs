//! WGSL output: module-scope `const` declarations, a `SharpCoefficients` struct of `vec4<f32>`
//! fields and plain functions (WGSL has no operator overloading). The module has no entry
//! point and no directive, so it can be concatenated in front of any shader (WGSL's "include").
//! The HLSL and MSL outputs are naga translations of this text.

use crate::header::header_lines;
use crate::identifier::{comment_text, generated_names, unique_constants};
use crate::input::{CodegenInput, NamedCoefficients};
use crate::literal::f32_literal;
use crate::packing::{pack, vec4_count};
use crate::{CodegenError, Language, MatrixSource, Options};
use std::fmt::Write;

/// Generates the WGSL module text.
pub fn generate_wgsl(input: &CodegenInput, with_tables: bool) -> Result<String, CodegenError> {
    generate(
        input,
        &Options {
            with_tables,
            ..Options::new(Language::Wgsl)
        },
    )
}

/// The WGSL text for `o` (its language is ignored: the HLSL and MSL writers call this too).
pub(crate) fn generate(input: &CodegenInput, o: &Options) -> Result<String, CodegenError> {
    input.validate()?;
    let mut s = String::new();
    let mut notes = Vec::new();
    if o.include {
        notes.push(
            "Include mode: WGSL has no #include; concatenate this text in front of your shader \
             (no entry points, no directives)."
                .to_string(),
        );
    }
    notes.extend(mode_notes(o));
    for line in header_lines(input, "WGSL", &notes) {
        s.push_str(&line);
        s.push('\n');
    }
    s.push('\n');
    body(&mut s, input, o)?;
    Ok(s)
}

/// Header notes shared by all languages for the uniform and texture modes.
pub(crate) fn mode_notes(o: &Options) -> Vec<String> {
    let mut notes = Vec::new();
    if let MatrixSource::Uniform { group, binding } = o.matrix {
        notes.push(format!(
            "Uniform mode: M is read from SharpUniforms at group/set {group}, binding {binding} \
             (std140 layout; bytes from `sharp codegen --uniform-blob`)."
        ));
        notes.push(
            "This shader serves every bundle with the same vec4 count; m is sharp_uniforms.info.y."
                .to_string(),
        );
    }
    if o.texture_fetch {
        notes.push(
            "sharp_fetch / sharp_sample read a coefficient texture array: layer j holds field c<j>, \
             RGBA = lanes 0..3."
                .to_string(),
        );
        notes.push(format!(
            "sharp_fetch_h8 reads the {} packing (`sharp convert --texture-layout {}`): eight \
             half floats per rgba32uint texel, no filtering.",
            crate::H8_LAYOUT_NAME,
            crate::H8_LAYOUT_NAME
        ));
    }
    notes
}

fn body(s: &mut String, input: &CodegenInput, o: &Options) -> Result<(), CodegenError> {
    let m = input.m();
    let k = vec4_count(m);
    if o.matrix == MatrixSource::Constants {
        let _ = writeln!(s, "// Number of sharp coefficients.");
        let _ = writeln!(s, "const SHARP_M: u32 = {m}u;");
    }
    let _ = writeln!(s, "// Number of vec4<f32> holding them.");
    let _ = writeln!(s, "const SHARP_VEC4_COUNT: u32 = {k}u;");
    s.push('\n');

    let _ = writeln!(
        s,
        "// m sharp coefficients: coefficient i is lane i % 4 of field c(i / 4); unused lanes are 0."
    );
    let _ = writeln!(s, "struct SharpCoefficients {{");
    for j in 0..k {
        let _ = writeln!(s, "    c{j}: vec4<f32>,");
    }
    let _ = writeln!(s, "}}");
    s.push('\n');

    let matrix_terms: Vec<String> = match o.matrix {
        MatrixSource::Constants => {
            constant_matrix(s, input)?;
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
                "const SHARP_UNIFORM_LAYOUT_VERSION: u32 = {}u;",
                crate::UNIFORM_LAYOUT_VERSION
            );
            let _ = writeln!(
                s,
                "// (layout version, m, vec4 count, 0), then the rows of M in {k} blocks: element \
                 3j + r = row r, columns 4j..4j+3 (zero past m). {} bytes.",
                crate::uniform_blob_len(k)
            );
            let _ = writeln!(s, "struct SharpUniforms {{");
            let _ = writeln!(s, "    info: vec4<u32>,");
            let _ = writeln!(s, "    to_rgb: array<vec4<f32>, {}>,", 3 * k);
            let _ = writeln!(s, "}}");
            let _ = writeln!(
                s,
                "@group({group}) @binding({binding}) var<uniform> sharp_uniforms: SharpUniforms;"
            );
            s.push('\n');
            uniform_terms(k, "vec3<f32>")
        }
    };

    let fields = |f: &dyn Fn(usize) -> String| (0..k).map(f).collect::<Vec<_>>().join(", ");
    let _ = writeln!(
        s,
        "// Componentwise product: light times material, or one more bounce."
    );
    let _ = writeln!(
        s,
        "fn sharp_mul(a: SharpCoefficients, b: SharpCoefficients) -> SharpCoefficients {{"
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
        "fn sharp_add(a: SharpCoefficients, b: SharpCoefficients) -> SharpCoefficients {{"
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
        "fn sharp_scale(a: SharpCoefficients, k: f32) -> SharpCoefficients {{"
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
    let _ = writeln!(s, "fn sharp_to_rgb(c: SharpCoefficients) -> vec3<f32> {{");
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
            "fn sharp_fetch(t: texture_2d_array<f32>, texel: vec2<i32>, level: i32) -> SharpCoefficients {{"
        );
        let _ = writeln!(
            s,
            "    return SharpCoefficients({});",
            fields(&|j| format!("textureLoad(t, texel, {j}, level)"))
        );
        let _ = writeln!(s, "}}");
        let _ = writeln!(
            s,
            "// Filtered coefficients (linear in the spectrum, so filtering them is exact)."
        );
        let _ = writeln!(
            s,
            "fn sharp_sample(t: texture_2d_array<f32>, smp: sampler, uv: vec2<f32>, lod: f32) -> SharpCoefficients {{"
        );
        let _ = writeln!(
            s,
            "    return SharpCoefficients({});",
            fields(&|j| format!("textureSampleLevel(t, smp, uv, {j}, lod)"))
        );
        let _ = writeln!(s, "}}");
        let _ = writeln!(
            s,
            "// Coefficients of one texel of a half-float packed texture array ({}): eight halves \
             per rgba32uint texel, coefficient 2c in the low and 2c+1 in the high 16 bits of channel \
             c; layer l holds fields c<2l>, c<2l+1>. Integer textures cannot be filtered.",
            crate::H8_LAYOUT_NAME
        );
        let _ = writeln!(
            s,
            "fn sharp_fetch_h8(t: texture_2d_array<u32>, texel: vec2<i32>, level: i32) -> SharpCoefficients {{"
        );
        for l in 0..h8_layers(k) {
            let _ = writeln!(s, "    let h{l} = textureLoad(t, texel, {l}, level);");
        }
        let _ = writeln!(
            s,
            "    return SharpCoefficients({});",
            fields(&|j| {
                let (l, a, b) = h8_channels(j);
                format!("vec4<f32>(unpack2x16float(h{l}.{a}), unpack2x16float(h{l}.{b}))")
            })
        );
        let _ = writeln!(s, "}}");
    }

    if o.with_tables {
        table(s, "LIGHT", "lights", &input.lights, k)?;
        table(s, "MATERIAL", "materials", &input.materials, k)?;
    }
    Ok(())
}

/// Layers of the half-float packing holding `k` `vec4` fields (two fields per texel).
pub(crate) fn h8_layers(k: usize) -> usize {
    k.div_ceil(2)
}

/// Where field `c<j>` sits in the half-float packing: its layer and the two `u32` channels
/// (`x`/`y` or `z`/`w`) whose low and high halves are its lanes 0, 1 and 2, 3.
pub(crate) fn h8_channels(j: usize) -> (usize, &'static str, &'static str) {
    if j.is_multiple_of(2) {
        (j / 2, "x", "y")
    } else {
        (j / 2, "z", "w")
    }
}

/// The terms of `sharp_to_rgb` in uniform mode, one per vec4 block: three dot products with the
/// rows of M (`vec3_type` is `vec3<f32>` or `vec3`).
pub(crate) fn uniform_terms(k: usize, vec3_type: &str) -> Vec<String> {
    (0..k)
        .map(|j| {
            let dots: Vec<String> = (0..3)
                .map(|r| format!("dot(sharp_uniforms.to_rgb[{}], c.c{j})", 3 * j + r))
                .collect();
            format!("{vec3_type}({})", dots.join(", "))
        })
        .collect()
}

/// `SHARP_TO_RGB_j` constants: M as k mat4x3 blocks, block j holding columns 4j..4j+3, so
/// that M * c = sum_j block_j * c_j (a mat4x3 times a vec4 is a vec3).
fn constant_matrix(s: &mut String, input: &CodegenInput) -> Result<(), CodegenError> {
    let m = input.m();
    let k = vec4_count(m);
    let columns: Vec<[f64; 3]> = (0..4 * k)
        .map(|c| {
            if c < m {
                [input.to_rgb[0][c], input.to_rgb[1][c], input.to_rgb[2][c]]
            } else {
                [0.0; 3]
            }
        })
        .collect();
    for j in 0..k {
        let _ = writeln!(
            s,
            "// Columns {}..{} of M ({} from sharp coefficients); zero columns pad past m.",
            4 * j,
            4 * j + 3,
            comment_text(&input.space)
        );
        let _ = writeln!(s, "const SHARP_TO_RGB_{j}: mat4x3<f32> = mat4x3<f32>(");
        for c in 4 * j..4 * j + 4 {
            let lits = columns[c]
                .iter()
                .enumerate()
                .map(|(r, v)| f32_literal(*v, &format!("M[{r}][{c}]")))
                .collect::<Result<Vec<_>, _>>()?;
            let _ = writeln!(s, "    vec3<f32>({}),", lits.join(", "));
        }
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
    k: usize,
) -> Result<(), CodegenError> {
    s.push('\n');
    let n = entries.len();
    let _ = writeln!(
        s,
        "// The bundle's {plural}: index constants, then the coefficient table."
    );
    let _ = writeln!(s, "const SHARP_{kind}_COUNT: u32 = {n}u;");
    if n == 0 {
        // WGSL has no zero-length arrays; the count alone tells the shader there are none.
        return Ok(());
    }
    let names: Vec<String> = entries.iter().map(|e| e.name.clone()).collect();
    for (i, id) in unique_constants(&format!("SHARP_{kind}"), &names, &generated_names())
        .iter()
        .enumerate()
    {
        let _ = writeln!(s, "const {id}: u32 = {i}u;");
    }
    let _ = writeln!(
        s,
        "const SHARP_{kind}S: array<SharpCoefficients, {n}> = array<SharpCoefficients, {n}>("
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
                Ok(format!("vec4<f32>({})", lits.join(", ")))
            })
            .collect::<Result<Vec<_>, CodegenError>>()?;
        debug_assert_eq!(vecs.len(), k);
        if vecs.len() == 1 {
            let _ = writeln!(s, "    SharpCoefficients({}),", vecs[0]);
        } else {
            // One vec4 per line keeps lines short enough to read and diff.
            let _ = writeln!(
                s,
                "    SharpCoefficients(\n        {},\n    ),",
                vecs.join(",\n        ")
            );
        }
    }
    let _ = writeln!(s, ");");
    Ok(())
}
