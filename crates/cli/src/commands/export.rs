//! `sharp export mitsuba`: a sharp scene file as Mitsuba 3 scenes, one `scalar_rgb` pass per
//! three coefficients of a (non-negative) bundle plus a `scalar_spectral` reference
//! ([`sharp_peer::mitsuba`] does the work).

use crate::output::warn;
use anyhow::{Result, bail};
use sharp_bundle::Bundle;
use sharp_peer::mitsuba::{MitsubaOptions, export_mitsuba, write_export};
use std::path::PathBuf;
use std::process::ExitCode;

/// `sharp export` targets.
#[derive(clap::Subcommand)]
pub enum ExportCommand {
    /// Mitsuba 3 scene XML: pass_0.xml, pass_1.xml, ... (scalar_rgb, three sharp coefficients
    /// each) and spectral.xml (scalar_spectral, the real spectra), with meshes and textures.
    Mitsuba(Args),
}

/// Arguments of `sharp export mitsuba`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Example:
  sharp fit --scene config/scenes/cornell_box.toml --light a --m 6 --nonnegative --out box-a.sharp
  sharp export mitsuba config/scenes/cornell_box.toml --light a --bundle box-a.sharp --out mitsuba-a
  mitsuba -m scalar_rgb mitsuba-a/pass_0.xml mitsuba-a/pass_1.xml
  sharp combine mitsuba-a/pass_0.exr mitsuba-a/pass_1.exr --bundle box-a.sharp --out box-a.exr")]
pub struct Args {
    /// The sharp scene file (TOML).
    pub scene: PathBuf,
    /// Light choice of the scene (measured, d65, a, f2, mix) or any library illuminant / file
    /// [default: the scene's].
    #[arg(long)]
    pub light: Option<String>,
    /// The bundle whose coefficients the passes carry (fit with --nonnegative).
    #[arg(long)]
    pub bundle: PathBuf,
    /// Output directory (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Film size WxH.
    #[arg(long, default_value = "256x256")]
    pub size: String,
    /// Samples per pixel written into the scenes.
    #[arg(long, default_value_t = 16)]
    pub spp: u32,
    /// Longest path (Mitsuba max_depth; sharp render's --max-depth).
    #[arg(long, default_value_t = 6)]
    pub max_depth: u32,
    /// Sampler seed, the same in every pass.
    #[arg(long, default_value_t = 0)]
    pub seed: u32,
    /// Write only the passes, not spectral.xml (a textured scene's spectral reference is
    /// thousands of per-texel meshes; one export per scene and light is enough).
    #[arg(long)]
    pub no_spectral: bool,
}

fn parse_size(s: &str) -> Result<(u32, u32)> {
    let parsed = s
        .split_once(['x', 'X'])
        .and_then(|(w, h)| Some((w.trim().parse::<u32>().ok()?, h.trim().parse::<u32>().ok()?)));
    match parsed {
        Some((w, h)) if w > 0 && h > 0 && w <= 16384 && h <= 16384 => Ok((w, h)),
        _ => bail!("--size: expected WxH with 1..=16384 pixels each, got `{s}`"),
    }
}

/// Runs `sharp export ...`.
pub fn run(cmd: ExportCommand) -> Result<ExitCode> {
    match cmd {
        ExportCommand::Mitsuba(args) => run_mitsuba(args),
    }
}

fn run_mitsuba(args: Args) -> Result<ExitCode> {
    let (width, height) = parse_size(&args.size)?;
    let bundle = Bundle::read(&args.bundle)?;
    if !bundle.is_nonnegative() {
        warn(format!(
            "{}: the bundle was not fitted with --nonnegative: coefficients outside [0, 1] may be clamped by an RGB renderer",
            args.bundle.display()
        ));
    }
    let opts = MitsubaOptions {
        light: args.light.clone(),
        width,
        height,
        spp: args.spp,
        max_depth: args.max_depth,
        seed: args.seed,
        spectral: !args.no_spectral,
    };
    let export = export_mitsuba(
        &args.scene,
        &bundle,
        &args.bundle.display().to_string(),
        &opts,
    )?;
    export.warnings.iter().for_each(warn);
    write_export(
        &export,
        &args.out,
        &[args.scene.as_path(), args.bundle.as_path()],
    )?;
    outln!(
        "{} | light {} | m = {} in {} pass(es) | {} files | spectral light scale {:.6} | wrote {}",
        args.scene.display(),
        export.light,
        bundle.m(),
        export.passes,
        export.files.len(),
        export.spectral_light_scale,
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
