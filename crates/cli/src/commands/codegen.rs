//! `sharp codegen`: WGSL or GLSL constants and functions for a bundle.

use crate::output::write_atomic;
use anyhow::{Context, bail};
use sharp_bundle::{Bundle, DisplaySpace};
use sharp_codegen::{CodegenInput, GlslVersion, Language, generate};
use std::path::PathBuf;
use std::process::ExitCode;

/// Shading language to emit.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum Lang {
    /// WGSL (WebGPU).
    Wgsl,
    /// GLSL (`#version 450` unless `--glsl-version 300es`).
    Glsl,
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

/// Arguments of `sharp codegen`.
#[derive(clap::Args)]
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
    #[arg(long)]
    pub with_tables: bool,
    /// GLSL dialect (with `--lang glsl`).
    #[arg(long, value_enum, default_value = "450")]
    pub glsl_version: GlslVersionArg,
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
    crate::output::check_outputs(&[&args.out], &[&args.bundle])?;
    let bundle = Bundle::read(&args.bundle)
        .with_context(|| format!("{}: cannot read bundle", args.bundle.display()))?;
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
    };
    let text = generate(&input, language, args.with_tables)
        .with_context(|| format!("{}: cannot generate shader code", args.bundle.display()))?;
    write_atomic(&args.out, text.as_bytes())?;
    eprintln!(
        "wrote {} ({:?}, m = {}, {} lights, {} materials{}, {} lines)",
        args.out.display(),
        language,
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
