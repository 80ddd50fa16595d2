//! `sharp render` and `sharp bench render`: parse, load the scene, get a sharp basis (bundle
//! or in-process fit), render with `sharp_trace`, write EXR + PNG (+ dE00 map), report.

use crate::output::{warn, write_atomic};
use anyhow::{Context, Result, bail};
use sharp_basis::CandidateScorer;
use sharp_basis::evaluate::LabReference;
use sharp_basis::fit::FitObjective;
use sharp_bundle::Bundle;
use sharp_colour::{Observer, RgbSpace};
use sharp_model::{SharpBasis, error_stats_of_present};
use sharp_pipeline::run::check_m;
use sharp_pipeline::scene::{coverage_warnings, scene_request};
use sharp_pipeline::{FitSeries, MChoice, PreviewScorer};
use sharp_report::compare::render_de_map;
use sharp_report::de_map::{de_map_png, nice_scale};
use sharp_spectra::Grid;
use sharp_trace::dispatch::{CarrierChoice, Rendered, render_carrier};
use sharp_trace::image_out::{png_bytes_srgb, read_exr, rgb_to_xyz_pixels, xyz_to_rgb_image};
use sharp_trace::integrator::PathSettings;
use sharp_trace::render::RenderSettings;
use sharp_trace::scene_file::{LoadOptions, LoadedScene, load_scene};
use sharp_trace::setup::carrier_inputs;
use sharp_trace::spectral_exr::{render_spectral_image, write_spectral_exr_to};
use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;
use std::process::ExitCode;

/// The colour carrier of a render.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum CarrierArg {
    /// Linear RGB (renderer RGB convention).
    Rgb,
    /// m sharp coefficients.
    Sharp,
    /// The full spectrum on the grid (the reference).
    Spectral,
    /// Four hero wavelengths per path.
    Hero,
}

/// Options shared by `render` and `bench render`.
#[derive(clap::Args, Debug)]
pub struct Common {
    /// Scene file (TOML), e.g. config/scenes/cornell_box.toml.
    pub scene: PathBuf,
    /// Bundle (.sharp) for the sharp carrier; without it a basis is fitted in process.
    #[arg(long)]
    pub bundle: Option<PathBuf>,
    /// Samples per pixel.
    #[arg(long, default_value_t = 16)]
    pub spp: u32,
    /// Maximum path depth (Mitsuba convention: 1 = emitters only, 2 = direct light).
    #[arg(long, default_value_t = 6)]
    pub max_depth: u32,
    /// Image size WxH.
    #[arg(long, default_value = "512x512", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Light choice of the scene (measured, d65, a, f2, mix), a library illuminant, or a
    /// spectrum file (relative to the current directory, else to the scene file).
    #[arg(long)]
    pub light: Option<String>,
    /// Seed of all random streams.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output RGB space: srgb-linear, rec2020, acescg.
    #[arg(long, default_value = "srgb-linear")]
    pub space: String,
    /// Spectral grid when no bundle is given.
    #[arg(long, default_value = "400:700:5")]
    pub grid: String,
    /// Observer.
    #[arg(long, default_value = "cie1931-2")]
    pub observer: String,
    /// Objective of the in-process fit when no bundle is given: spectral or perceptual (see
    /// `sharp fit --objective`).
    #[arg(long, default_value = "perceptual")]
    pub objective: String,
}

/// Arguments of `sharp render`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  sharp render config/scenes/cornell_box.toml --carrier spectral --light a --out box.exr
  sharp render config/scenes/cornell_box.toml --carrier spectral --out box.exr --spectral-out box_spectral.exr
  sharp render config/scenes/cornell_box.toml --carrier sharp --m 6 --light a --out box6.exr
  sharp render config/scenes/cornell_box.toml --carrier sharp --bundle box.sharp --light a --out box.exr --reference spectral.exr --de-map de.png")]
pub struct Args {
    #[command(flatten)]
    pub common: Common,
    /// Colour carrier.
    #[arg(long, value_enum)]
    pub carrier: CarrierArg,
    /// Number of sharp coefficients (default: the bundle's m, or 6 for an in-process fit).
    #[arg(long)]
    pub m: Option<usize>,
    /// Exposure of the PNG in stops (-64..=64).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true,
          value_parser = crate::output::parse_exposure)]
    pub exposure: f32,
    /// Reference EXR (same space and size) for the dE00 map.
    #[arg(long, requires = "de_map")]
    pub reference: Option<PathBuf>,
    /// Where to write the dE00 map PNG.
    #[arg(long, requires = "reference")]
    pub de_map: Option<PathBuf>,
    /// Output EXR; a PNG is written beside it with the same stem.
    #[arg(long)]
    pub out: PathBuf,
    /// With `--carrier spectral`: also write the per-pixel spectra as a spectral OpenEXR in
    /// the layout of Fichet et al. 2021 (`S0.<λ>nm` channels, docs/EXR.md).
    #[arg(long)]
    pub spectral_out: Option<PathBuf>,
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("size '{s}' is not WxH"))?;
    let w: u32 = w
        .trim()
        .parse()
        .map_err(|_| format!("size '{s}': width is not a whole number"))?;
    let h: u32 = h
        .trim()
        .parse()
        .map_err(|_| format!("size '{s}': height is not a whole number"))?;
    if w == 0 || h == 0 || w > 16384 || h > 16384 {
        return Err(format!("size '{s}': width and height must be 1..=16384"));
    }
    Ok((w, h))
}

/// A loaded scene with everything its renders share.
pub(crate) struct Prepared {
    pub(crate) loaded: LoadedScene,
    pub(crate) observer: Observer,
    pub(crate) space: RgbSpace,
    pub(crate) grid: Grid,
    pub(crate) bundle: Option<Bundle>,
    pub(crate) objective: FitObjective,
}

pub(crate) fn prepare(c: &Common) -> Result<Prepared> {
    let objective = c
        .objective
        .parse::<FitObjective>()
        .map_err(|e| anyhow::anyhow!("--objective: {e}"))?;
    let space = RgbSpace::by_name(&c.space).with_context(|| {
        format!(
            "unknown RGB space '{}' (known: {})",
            c.space,
            RgbSpace::names().join(", ")
        )
    })?;
    let bundle = match &c.bundle {
        Some(p) => Some(Bundle::read(p)?),
        None => None,
    };
    let grid: Grid = match &bundle {
        Some(b) => b.grid(),
        None => c
            .grid
            .parse()
            .map_err(|e| anyhow::anyhow!("--grid '{}': {e}", c.grid))?,
    };
    let observer_name = bundle
        .as_ref()
        .map(|b| b.observer().to_string())
        .unwrap_or_else(|| c.observer.clone());
    let observer = Observer::by_name(&observer_name, &grid)?;
    if c.spp == 0 {
        bail!("--spp must be at least 1");
    }
    if c.max_depth == 0 {
        bail!("--max-depth must be at least 1");
    }
    let opts = LoadOptions {
        grid,
        light: c.light.clone(),
        observer: observer_name,
    };
    let loaded = load_scene(&c.scene, &opts)?;
    for w in &loaded.warnings {
        warn(w);
    }
    if let Some(b) = &bundle {
        for w in coverage_warnings(b, &loaded) {
            warn(w);
        }
    }
    Ok(Prepared {
        loaded,
        observer,
        space,
        grid,
        bundle,
        objective,
    })
}

/// The sharp basis of each m in `ms` (in that order): the bundle's when one was given (its m
/// must be each of them), else fitted in process for the scene's light and materials, every m
/// from one nested fit ([`FitSeries`]: the same bases as separate fits, for about the cost of
/// the largest m alone).
pub(crate) fn bases_for(p: &Prepared, ms: &[usize]) -> Result<Vec<SharpBasis>> {
    if let Some(b) = &p.bundle {
        return ms
            .iter()
            .map(|&m| {
                if b.m() == m {
                    Ok(b.basis().clone())
                } else {
                    bail!(
                        "the bundle has m = {}, not {m}; fit one with `sharp fit --m {m}` or drop --m",
                        b.m()
                    )
                }
            })
            .collect();
    }
    for &m in ms {
        check_m(m, p.grid.len(), "--m")?;
    }
    let Some(&m_max) = ms.iter().max() else {
        return Ok(Vec::new());
    };
    let list = ms
        .iter()
        .map(|m| m.to_string())
        .collect::<Vec<_>>()
        .join(", ");
    eprintln!(
        "note: no --bundle given: fitting sharp bases (m = {list}) for the scene's light and materials in process"
    );
    let mut req = scene_request(&p.loaded, MChoice::Fixed(m_max));
    req.fit.objective = p.objective;
    req.eval.lab_reference = LabReference::D65Adapted;
    // Only the basis is used: skip the baselines and the two-bounce evaluation.
    req.drew_finlayson_baseline = false;
    req.eval.baselines.clear();
    req.eval.two_bounce_pairs = 0;
    let preview = match req.fit.objective {
        FitObjective::Perceptual => Some(PreviewScorer::new(&p.loaded, &req.observer)?),
        FitObjective::Spectral => None,
    };
    let scorer = preview.as_ref().map(|s| s as &dyn CandidateScorer);
    let mut series = FitSeries::new(&req, m_max)?;
    // Increasing m reuses the smaller fits; the bases go back in the order asked for.
    let mut fitted = BTreeMap::new();
    for m in ms.iter().copied().collect::<BTreeSet<usize>>() {
        fitted.insert(m, series.run(m, &mut |_| {}, scorer)?.outcome.basis);
    }
    Ok(ms.iter().map(|m| fitted[m].clone()).collect())
}

pub(crate) fn settings(c: &Common, progress: bool) -> RenderSettings {
    RenderSettings {
        width: c.size.0,
        height: c.size.1,
        spp: c.spp,
        seed: c.seed,
        path: PathSettings {
            max_depth: c.max_depth,
            ..PathSettings::default()
        },
        progress,
    }
}

pub(crate) fn light_xyz(p: &Prepared) -> [f64; 3] {
    p.observer.light_to_xyz(&p.loaded.light.values).to_array()
}

/// Runs `sharp render`.
pub fn run(args: Args) -> Result<ExitCode> {
    if args
        .out
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.eq_ignore_ascii_case("exr"))
        != Some(true)
    {
        bail!(
            "--out {}: the output must be an .exr file (the PNG is written beside it)",
            args.out.display()
        );
    }
    // Before the render: no output may be an input, and every output must be writable.
    if args.spectral_out.is_some() && args.carrier != CarrierArg::Spectral {
        bail!("--spectral-out needs --carrier spectral (only the spectral carrier has spectra)");
    }
    let png_out = args.out.with_extension("png");
    let mut outputs = vec![args.out.clone(), png_out];
    outputs.extend(args.de_map.clone());
    outputs.extend(args.spectral_out.clone());
    let mut inputs = vec![args.common.scene.clone()];
    inputs.extend(args.common.bundle.clone());
    inputs.extend(args.reference.clone());
    crate::output::check_outputs(&outputs, &inputs)?;
    for o in &outputs {
        crate::output::check_writable(o)?;
    }
    let p = prepare(&args.common)?;
    // The files the scene names (its OBJ, spectrum files) are inputs too.
    crate::output::check_outputs(&outputs, &p.loaded.files)?;
    let choice = match args.carrier {
        CarrierArg::Rgb => CarrierChoice::Rgb,
        CarrierArg::Spectral => CarrierChoice::Spectral,
        CarrierArg::Hero => CarrierChoice::Hero,
        CarrierArg::Sharp => {
            CarrierChoice::Sharp(args.m.or(p.bundle.as_ref().map(|b| b.m())).unwrap_or(6))
        }
    };
    let basis = match choice {
        CarrierChoice::Sharp(m) => bases_for(&p, &[m])?.pop(),
        _ => None,
    };
    let inputs = carrier_inputs(&p.loaded, &p.grid, &p.observer, &p.space, basis.as_ref())?;
    let s = settings(&args.common, true);
    let r = match &args.spectral_out {
        Some(path) => {
            let img = render_spectral_image(&p.loaded.scene, &inputs, &s)?;
            crate::output::write_atomic_with(path, |w| write_spectral_exr_to(&img, &p.space, w))?;
            Rendered {
                image: img.xyz,
                seconds: img.seconds,
            }
        }
        None => render_carrier(choice, &p.loaded.scene, &inputs, &s)?,
    };
    if r.image.nonfinite_samples > 0 {
        warn(format!(
            "{} path samples were NaN or infinite and were dropped",
            r.image.nonfinite_samples
        ));
    }
    let (rgb, bad) = xyz_to_rgb_image(&r.image, &p.space);
    if bad > 0 {
        warn(format!("{bad} pixels had non-finite RGB and were set to 0"));
    }
    let png_path = args.out.with_extension("png");
    // Streamed into the temporary file: the image is not buffered a second time.
    crate::output::write_atomic_with(&args.out, |w| {
        sharp_trace::image_out::write_exr_to(&rgb, &p.space, w)
    })?;
    // The PNG is always sRGB: convert from XYZ if the EXR space is another.
    let srgb = if p.space.name == RgbSpace::srgb().name {
        rgb.clone()
    } else {
        xyz_to_rgb_image(&r.image, &RgbSpace::srgb()).0
    };
    write_atomic(&png_path, &png_bytes_srgb(&srgb, args.exposure)?)?;
    outln!(
        "{} | {} | light {} | {}x{} | {} spp | {:.2} s ({:.4} s/spp) | wrote {} and {}",
        p.loaded.name,
        choice.label(),
        p.loaded.light.name,
        s.width,
        s.height,
        s.spp,
        r.seconds,
        r.seconds / s.spp as f64,
        args.out.display(),
        png_path.display()
    );
    if let (Some(reference), Some(map)) = (&args.reference, &args.de_map) {
        let refimg = read_exr(reference)?;
        if (refimg.width, refimg.height) != (s.width, s.height) {
            bail!(
                "{}: reference is {}x{}, render is {}x{}",
                reference.display(),
                refimg.width,
                refimg.height,
                s.width,
                s.height
            );
        }
        let mut reference_xyz = r.image.clone();
        reference_xyz.pixels = rgb_to_xyz_pixels(&refimg, &p.space);
        let de = render_de_map(&reference_xyz, &r.image.pixels, light_xyz(&p));
        let stats = error_stats_of_present(&de)
            .context("no pixel of the render is comparable with the reference")?;
        let scale = nice_scale(stats.p99);
        write_atomic(map, &de_map_png(s.width, s.height, &de, scale)?)?;
        outln!(
            "dE00 vs {}: median {:.3}, p99 {:.3}, max {:.3} (map {} scaled 0-{scale})",
            reference.display(),
            stats.median,
            stats.p99,
            stats.max,
            map.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}
