//! `sharp rgb2spec`: build a Jakob-Hanika RGB-to-spectrum coefficient table for an RGB space
//! and write it in the rgb2spec format Mitsuba 3 and pbrt-v4 use, or check an existing one.

use anyhow::{Context, bail};
use sharp_upsample::{
    CoefficientTable, Upsampler, encode_rgb2spec, in_gamut_lattice, read_rgb2spec,
    rgb2spec_file_size, round_trip,
};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Lattice steps per axis of the round-trip check (11³ colours before the gamut test).
const CHECK_STEPS: usize = 10;

/// Arguments of `sharp rgb2spec`.
#[derive(clap::Args)]
#[command(after_help = "Examples:
  sharp rgb2spec --space rec2020 --res 64 --out rec2020.coeff
  sharp rgb2spec --space srgb --check srgb.coeff")]
pub struct Args {
    /// RGB space: srgb-linear, rec2020, acescg (D60 illuminant) or dci-p3 (P3 primaries, D65).
    #[arg(long, default_value = "srgb-linear")]
    pub space: String,
    /// Entries per axis (4 to 128; Mitsuba 3 and pbrt-v4 ship 64).
    #[arg(long, default_value_t = 64)]
    pub res: usize,
    /// Output table (written atomically).
    #[arg(long, required_unless_present = "check", conflicts_with = "check")]
    pub out: Option<PathBuf>,
    /// Read this rgb2spec table (fitted for --space) and report its round trip instead.
    #[arg(long)]
    pub check: Option<PathBuf>,
}

/// Runs `sharp rgb2spec`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    // Unknown spaces fail before any work.
    sharp_upsample::SpaceColorimetry::new(&args.space)?;
    let table = match (&args.out, &args.check) {
        (Some(out), None) => {
            if !(4..=sharp_upsample::RGB2SPEC_MAX_RESOLUTION).contains(&args.res) {
                bail!(
                    "--res {}: must be between 4 and {}",
                    args.res,
                    sharp_upsample::RGB2SPEC_MAX_RESOLUTION
                );
            }
            crate::output::check_writable(out)?;
            let t0 = Instant::now();
            let (table, report) = CoefficientTable::build(&args.space, args.res)?;
            let bytes = encode_rgb2spec(&table);
            crate::output::write_atomic(out, &bytes)?;
            outln!(
                "{}: {}^3 table for {} ({} entries, {} out of a reflectance's reach, largest other fit residual {:.1e} ΔE76) built in {:.1} s, {} bytes",
                out.display(),
                table.res,
                table.space,
                report.entries,
                report.unreachable,
                report.max_residual,
                t0.elapsed().as_secs_f64(),
                bytes.len()
            );
            table
        }
        (None, Some(path)) => {
            let table = read_rgb2spec(path, &args.space)?;
            let extra = std::fs::metadata(path)
                .map(|m| m.len().saturating_sub(rgb2spec_file_size(table.res) as u64))
                .unwrap_or(0);
            outln!(
                "{}: {}^3 rgb2spec table, read for {}{}",
                path.display(),
                table.res,
                table.space,
                if extra > 0 {
                    format!(" ({extra} bytes after the coefficients ignored)")
                } else {
                    String::new()
                }
            );
            table
        }
        _ => bail!("give --out FILE to build a table or --check FILE to check one"),
    };
    let up = Upsampler::from_table(table)?;
    let colours = in_gamut_lattice(&up.colorimetry, CHECK_STEPS);
    let rt = round_trip(&up, &colours)
        .context("no colour of the lattice is in the space's reflectance gamut")?;
    outln!(
        "round trip under {} over {} in-gamut colours of an {n}^3 lattice (ΔE00): table + polish max {:.2e} at {:?}; table interpolation alone median {:.3}, p99 {:.3}, max {:.3}",
        up.colorimetry.illuminant,
        colours.len(),
        rt.polished.max,
        rt.worst,
        rt.interpolated.median,
        rt.interpolated.p99,
        rt.interpolated.max,
        n = CHECK_STEPS + 1
    );
    Ok(ExitCode::SUCCESS)
}
