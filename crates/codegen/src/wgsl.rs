//! WGSL output: module-scope `const` declarations, a `SharpCoefficients` struct of `vec4<f32>`
//! fields and plain functions (WGSL has no operator overloading).

use crate::CodegenError;
use crate::header::header_lines;
use crate::identifier::{comment_text, unique_constants};
use crate::input::{CodegenInput, NamedCoefficients};
use crate::literal::f32_literal;
use crate::packing::{pack, vec4_count};
use std::fmt::Write;

/// Generates the WGSL module text.
pub fn generate_wgsl(input: &CodegenInput, with_tables: bool) -> Result<String, CodegenError> {
    input.validate()?;
    let m = input.m();
    let k = vec4_count(m);
    let mut s = String::new();
    for line in header_lines(input, "WGSL", &[]) {
        s.push_str(&line);
        s.push('\n');
    }
    s.push('\n');
    let _ = writeln!(s, "// Number of sharp coefficients.");
    let _ = writeln!(s, "const SHARP_M: u32 = {m}u;");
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

    // M is stored as k mat4x3 blocks: block j holds columns 4j..4j+3 of M, so that
    // M * c = sum_j block_j * c_j (a mat4x3 times a vec4 is a vec3).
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
    let terms = (0..k)
        .map(|j| format!("SHARP_TO_RGB_{j} * c.c{j}"))
        .collect::<Vec<_>>()
        .join(" + ");
    let _ = writeln!(s, "    return {terms};");
    let _ = writeln!(s, "}}");

    if with_tables {
        table(&mut s, "LIGHT", "lights", &input.lights, k)?;
        table(&mut s, "MATERIAL", "materials", &input.materials, k)?;
    }
    Ok(s)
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
    for (i, id) in unique_constants(&format!("SHARP_{kind}"), &names)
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
