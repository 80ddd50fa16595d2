//! `sharp combine`: rendered RGB passes (EXR, in order) of a bundle's coefficients to one
//! image in a display space, EXR plus an sRGB PNG ([`sharp_peer::combine`] does the work).

use anyhow::{Result, bail};
use sharp_bundle::{Bundle, DisplaySpace};
use sharp_colour::RgbSpace;
use sharp_peer::combine_passes;
use sharp_trace::image_out::{png_bytes_srgb, read_exr, write_exr_to};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `sharp combine`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Example:
  sharp combine out/pass_0.exr out/pass_1.exr --bundle box-a.sharp --out box-a.exr")]
pub struct Args {
    /// The rendered passes, pass 0 first (pass k holds coefficients 3k..3k+2 as R, G, B).
    #[arg(required = true)]
    pub passes: Vec<PathBuf>,
    /// The bundle the passes were exported with.
    #[arg(long)]
    pub bundle: PathBuf,
    /// Output space of the EXR: srgb-linear, rec2020, acescg or xyz.
    #[arg(long, default_value = "srgb-linear")]
    pub space: String,
    /// Exposure of the PNG in stops (-64..=64).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true,
          value_parser = crate::output::parse_exposure)]
    pub exposure: f32,
    /// Output EXR; an sRGB PNG is written beside it with the same stem.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `sharp combine`.
pub fn run(args: Args) -> Result<ExitCode> {
    let Some(space) = DisplaySpace::from_name(&args.space) else {
        bail!(
            "--space: unknown space `{}` (srgb-linear, rec2020, acescg, xyz)",
            args.space
        );
    };
    let png = args.out.with_extension("png");
    let mut inputs = args.passes.clone();
    inputs.push(args.bundle.clone());
    crate::output::check_outputs(&[&args.out, &png], &inputs)?;
    let bundle = Bundle::read(&args.bundle)?;
    let mut images = Vec::with_capacity(args.passes.len());
    for p in &args.passes {
        images.push(read_exr(p)?);
    }
    let names: Vec<String> = args
        .passes
        .iter()
        .map(|p| p.display().to_string())
        .collect();
    let image = combine_passes(&images, &names, &bundle, space)?;
    let srgb = if space == DisplaySpace::SrgbLinear {
        image.clone()
    } else {
        combine_passes(&images, &names, &bundle, DisplaySpace::SrgbLinear)?
    };
    // the EXR's chromaticities: the space's, or for XYZ the OpenEXR convention (primaries
    // (1, 0), (0, 1), (0, 0), white (1/3, 1/3))
    let exr_space = RgbSpace::by_name(&args.space).unwrap_or(RgbSpace {
        name: "xyz".into(),
        primaries: [[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]],
        white_xy: [1.0 / 3.0, 1.0 / 3.0],
    });
    crate::output::write_atomic_with(&args.out, |w| write_exr_to(&image, &exr_space, w))?;
    crate::output::write_atomic(&png, &png_bytes_srgb(&srgb, args.exposure)?)?;
    outln!(
        "{} pass(es) of {}x{} | m = {} | {} | wrote {} and {}",
        images.len(),
        image.width,
        image.height,
        bundle.m(),
        space,
        args.out.display(),
        png.display()
    );
    Ok(ExitCode::SUCCESS)
}
