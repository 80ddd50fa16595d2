//! `sharp codegen`: WGSL, GLSL, HLSL or MSL constants and functions for a bundle, optionally as
//! an include file, with the display matrix in a uniform block whose bytes it also writes.

use crate::output::write_atomic;
use anyhow::{Context, bail};
use sharp_bundle::{Bundle, DisplaySpace};
use sharp_codegen::{
    CodegenInput, GlslVersion, Language, MatrixSource, Options, generate_with, table_blob,
    uniform_blob,
};
use std::path::PathBuf;
use std::process::ExitCode;

/// Shading language to emit.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum Lang {
    /// WGSL (WebGPU).
    Wgsl,
    /// GLSL (`#version 450` unless `--glsl-version 300es`).
    Glsl,
    /// HLSL (shader model 5.1; naga's translation of the WGSL).
    Hlsl,
    /// Metal Shading Language (naga's translation of the WGSL).
    Msl,
}

/// GLSL dialect of the `#version` line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum GlslVersionArg {
    /// `#version 450` (Vulkan / OpenGL 4.5).
    #[value(name = "450")]
    V450,
    /// `#version 300 es` (OpenGL ES 3.0 / WebGL 2), highp precision.
    #[value(name = "300es")]
    V300es,
}

const AFTER_HELP: &str = "\
Examples:
  sharp codegen scene.sharp --lang glsl --include --out shaders/sharp.glsl
      then, in a shader: #extension GL_GOOGLE_include_directive : require
                         #include \"sharp.glsl\"
  sharp codegen scene.sharp --lang wgsl --uniform --uniform-blob sharp_m.bin \\
      --table-blob sharp_tables.bin --out sharp.wgsl
      one compiled pipeline; upload sharp_m.bin to the uniform buffer at group 0, binding 0
      and sharp_tables.bin to a storage buffer; a new bundle only needs new blobs
  sharp codegen scene.sharp --lang hlsl --include --out sharp.hlsl
  sharp codegen scene.sharp --lang msl --with-tables --out sharp.metal
See docs/CODEGEN.md for a walkthrough per language.";

/// Arguments of `sharp codegen`.
#[derive(clap::Args)]
#[command(after_help = AFTER_HELP)]
pub struct Args {
    /// The `.sharp` bundle.
    pub bundle: PathBuf,
    /// Output language.
    #[arg(long, value_enum)]
    pub lang: Lang,
    /// Output space of `sharp_to_rgb`: srgb-linear, rec2020, acescg or xyz.
    #[arg(long, default_value = "srgb-linear")]
    pub space: String,
    /// Also emit every light and material of the bundle as constant tables.
    #[arg(long, conflicts_with = "uniform")]
    pub with_tables: bool,
    /// GLSL dialect (with `--lang glsl`).
    #[arg(long, value_enum, default_value = "450")]
    pub glsl_version: GlslVersionArg,
    /// Include mode: no `#version`, include guards (GLSL, HLSL, MSL), so `#include
    /// "sharp.glsl"` works; for WGSL, a module text without entry points to concatenate.
    #[arg(long)]
    pub include: bool,
    /// Read the display matrix from a uniform block (`SharpUniforms`, std140) instead of
    /// constants, so one compiled shader serves every bundle with the same vec4 count.
    #[arg(long)]
    pub uniform: bool,
    /// Bind group (WGSL) / descriptor set (Vulkan) of the uniform block.
    #[arg(long, default_value_t = 0, requires = "uniform")]
    pub uniform_group: u32,
    /// Binding index of the uniform block.
    #[arg(long, default_value_t = 0, requires = "uniform")]
    pub uniform_binding: u32,
    /// Also write the uniform block's bytes (M, then m and the vec4 count) to this file.
    #[arg(long)]
    pub uniform_blob: Option<PathBuf>,
    /// Also write the lights then the materials as `array<SharpCoefficients>` bytes (std430).
    #[arg(long)]
    pub table_blob: Option<PathBuf>,
    /// Emit `sharp_fetch` / `sharp_sample` for coefficient texture arrays (layer j = field c<j>).
    #[arg(long)]
    pub texture_fetch: bool,
    /// Output file (written atomically).
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `sharp codegen`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let Some(space) = DisplaySpace::from_name(&args.space) else {
        bail!(
            "--space {}: unknown space (expected srgb-linear, rec2020, acescg or xyz)",
            args.space
        );
    };
    let outputs: Vec<&PathBuf> = std::iter::once(&args.out)
        .chain(args.uniform_blob.iter())
        .chain(args.table_blob.iter())
        .collect();
    crate::output::check_outputs(&outputs, &[&args.bundle])?;
    let bundle = Bundle::read(&args.bundle)?;
    // Any name is fine: it only reaches the output through sharp_codegen::comment_text.
    let name = args
        .bundle
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| args.bundle.display().to_string());
    let input = CodegenInput::from_bundle(&bundle, &name, space);
    let language = match (args.lang, args.glsl_version) {
        (Lang::Wgsl, _) => Language::Wgsl,
        (Lang::Glsl, GlslVersionArg::V450) => Language::Glsl(GlslVersion::Core450),
        (Lang::Glsl, GlslVersionArg::V300es) => Language::Glsl(GlslVersion::Es300),
        (Lang::Hlsl, _) => Language::Hlsl,
        (Lang::Msl, _) => Language::Msl,
    };
    let options = Options {
        language,
        with_tables: args.with_tables,
        include: args.include,
        matrix: if args.uniform {
            MatrixSource::Uniform {
                group: args.uniform_group,
                binding: args.uniform_binding,
            }
        } else {
            MatrixSource::Constants
        },
        texture_fetch: args.texture_fetch,
    };
    let text = generate_with(&input, &options)
        .with_context(|| format!("{}: cannot generate shader code", args.bundle.display()))?;
    // Blobs are computed before anything is written, so a failure leaves no partial output.
    let blobs = [
        (&args.uniform_blob, "uniform blob", uniform_blob(&input)),
        (&args.table_blob, "table blob", table_blob(&input)),
    ];
    let mut to_write = Vec::new();
    for (path, what, bytes) in blobs {
        if let Some(path) = path {
            let bytes = bytes
                .with_context(|| format!("{}: cannot write the {what}", args.bundle.display()))?;
            to_write.push((path, what, bytes));
        }
    }
    for (path, what, bytes) in &to_write {
        write_atomic(path, bytes)?;
        eprintln!("wrote {} ({what}, {} bytes)", path.display(), bytes.len());
    }
    write_atomic(&args.out, text.as_bytes())?;
    eprintln!(
        "wrote {} ({:?}{}, m = {}, {} lights, {} materials{}, {} lines)",
        args.out.display(),
        language,
        if args.include { ", include mode" } else { "" },
        input.m(),
        input.lights.len(),
        input.materials.len(),
        if args.with_tables {
            " as tables"
        } else {
            " not emitted"
        },
        text.lines().count()
    );
    Ok(ExitCode::SUCCESS)
}
