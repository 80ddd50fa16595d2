//! HLSL and MSL: the WGSL output, parsed and validated by naga, written by naga's HLSL or MSL
//! back end. One source of truth: the same constants and functions as the WGSL, under the same
//! names (naga renames only identifiers that are reserved in the target, and
//! [`crate::identifier`] never emits those), with the generator's header comment in front.

use crate::header::header_lines;
use crate::wgsl::mode_notes;
use crate::{CodegenError, Language, Options, input::CodegenInput};

/// Parses and validates generated WGSL into a naga module.
pub(crate) fn wgsl_module(
    wgsl: &str,
    language: &'static str,
) -> Result<(naga::Module, naga::valid::ModuleInfo), CodegenError> {
    let fail = |message: String| CodegenError::Translation { language, message };
    let module = naga::front::wgsl::parse_str(wgsl).map_err(|e| fail(e.emit_to_string(wgsl)))?;
    // Only `unpack2x16float` (in `sharp_fetch_h8`) needs a capability: f16 values held in
    // f32s, which HLSL shader model 5 (`f16tof32`) and every Metal version have.
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::SHADER_FLOAT16_IN_FLOAT32,
    )
    .validate(&module)
    .map_err(|e| fail(format!("{e:?}")))?;
    Ok((module, info))
}

/// The HLSL or MSL text for `o` (`o.language` is `Hlsl` or `Msl`).
pub(crate) fn generate(input: &CodegenInput, o: &Options) -> Result<String, CodegenError> {
    let wgsl = crate::wgsl::generate(
        input,
        &Options {
            include: false,
            ..*o
        },
    )?;
    let (name, dialect) = match o.language {
        Language::Hlsl => (
            "HLSL",
            "HLSL shader model 5.1, translated by naga 30 from the WGSL",
        ),
        _ => (
            "MSL",
            "Metal Shading Language 1.0, translated by naga 30 from the WGSL",
        ),
    };
    let (module, info) = wgsl_module(&wgsl, name)?;
    let fail = |message: String| CodegenError::Translation {
        language: name,
        message,
    };
    let body = match o.language {
        Language::Hlsl => {
            let mut text = String::new();
            let options = naga::back::hlsl::Options::default();
            let pipeline = naga::back::hlsl::PipelineOptions::default();
            naga::back::hlsl::Writer::new(&mut text, &options, &pipeline)
                .write(&module, &info, None)
                .map_err(|e| fail(e.to_string()))?;
            text
        }
        _ => {
            let options = naga::back::msl::Options::default();
            let pipeline = naga::back::msl::PipelineOptions::default();
            naga::back::msl::write_string(&module, &info, &options, &pipeline)
                .map_err(|e| fail(e.to_string()))?
                .0
        }
    };
    let guard = format!("SHARP_{name}_INCLUDED");
    let mut notes = vec![
        "Names as in the WGSL output; the SharpCoefficients constructor is naga's.".to_string(),
    ];
    if o.include {
        notes.push(format!(
            "Include mode: guarded by {guard}; `#include \"sharp.{}\"`.",
            name.to_ascii_lowercase()
        ));
    }
    notes.extend(mode_notes(o));
    let mut s = String::new();
    for line in header_lines(input, dialect, &notes) {
        s.push_str(&line);
        s.push('\n');
    }
    if o.include {
        s.push_str(&format!("#ifndef {guard}\n#define {guard}\n"));
    }
    s.push('\n');
    s.push_str(&body);
    if !s.ends_with('\n') {
        s.push('\n');
    }
    if o.include {
        s.push_str(&format!("\n#endif // {guard}\n"));
    }
    Ok(s)
}
