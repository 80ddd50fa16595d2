//! `sharp bench gpu`: the seed's GPU test (textured full-screen quad) or the textured Cornell
//! box (rasterised, area light, shadow maps) rendered with RGB, sharp m = 3..12 (generated
//! shaders) and 61-sample spectral on one adapter, timed and compared with an f64 spectral
//! reference. See docs/GPU.md.

use anyhow::{Context, Result, bail};
use sharp_gpu::bench::{BenchOptions, NamedBundle, run_quad};
use sharp_gpu::box_bench::run_box;
use sharp_gpu::{BoxOptions, BoxScene, Gpu, GpuError, Lighting, Packing, SceneSpectra, bases};
use std::path::PathBuf;
use std::process::ExitCode;

/// Exit status when no adapter exists (tests treat it as a skip).
pub const NO_ADAPTER_EXIT: u8 = 3;

/// `--packing`'s default: [`Packing::DEFAULT`] by name.
const DEFAULT_PACKINGS: &str = "rgba32f-3,rgba32f-4,rgba16f-4,rgba32ui-h8";

/// Arguments of `sharp bench gpu`.
#[derive(clap::Args, Debug)]
pub struct GpuBenchArgs {
    /// Scene: `quad` (the seed's textured full-screen quad), `cornell_box`
    /// (config/scenes/cornell_box_textured.toml, rasterised with its area light and shadow
    /// maps), or a scene file (`.toml`) of the same kind.
    #[arg(long, default_value = "quad")]
    pub scene: String,
    /// Cornell box: light samples per emitting triangle are N x N (2: 8 samples for the box's
    /// quad light).
    #[arg(long, default_value_t = 2)]
    pub light_samples_side: u32,
    /// Cornell box: shadow-map side in texels.
    #[arg(long, default_value_t = 1024)]
    pub shadow_size: u32,
    /// Sharp m values: a list (`4,6,8`) or a range (`3..12`, inclusive).
    #[arg(long, default_value = "3..12")]
    pub m: String,
    /// Lights: 0 = ambient (one D65 light, weight 1), else 1 to 16 lights with falloff.
    #[arg(long, default_value_t = 0)]
    pub lights: usize,
    /// Frame (and texture) size, WxH.
    #[arg(long, default_value = "1024x768")]
    pub size: String,
    /// Timed frames per representation (the median counts).
    #[arg(long, default_value_t = 20)]
    pub frames: u32,
    /// Packings of the sharp rows: rgba32f-3 (alpha reserved, the seed), rgba32f-4,
    /// rgba16f-3, rgba16f-4, rgba32ui-h8 (eight half floats per rgba32uint texel: one fetch
    /// for m <= 8); comma-separated.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = DEFAULT_PACKINGS
    )]
    pub packing: Vec<String>,
    /// Bundles to bench instead of fitting (comma-separated; one row set per bundle; 61
    /// samples, 400-700 nm at 5 nm). Without it each m is fitted in process for the test's
    /// lights and materials.
    #[arg(long, value_delimiter = ',')]
    pub bundle: Vec<PathBuf>,
    /// Leave out the 61-sample spectral rows (from textures and, on the quad, from storage
    /// buffers).
    #[arg(long)]
    pub no_spectral: bool,
    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,
}

fn parse_size(s: &str) -> Result<(u32, u32)> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .with_context(|| format!("--size {s}: expected WxH, e.g. 1024x768"))?;
    let w: u32 = w
        .trim()
        .parse()
        .with_context(|| format!("--size {s}: width"))?;
    let h: u32 = h
        .trim()
        .parse()
        .with_context(|| format!("--size {s}: height"))?;
    if w == 0 || h == 0 || w > 8192 || h > 8192 {
        bail!("--size {s}: width and height must be 1 to 8192");
    }
    Ok((w, h))
}

fn parse_ms(s: &str) -> Result<Vec<usize>> {
    let check = |m: usize| {
        if (1..=sharp_codegen::MAX_COEFFICIENTS).contains(&m) {
            Ok(m)
        } else {
            bail!(
                "--m {s}: m = {m} is outside 1..={}",
                sharp_codegen::MAX_COEFFICIENTS
            )
        }
    };
    if let Some((a, b)) = s.split_once("..") {
        let a: usize = a.trim().parse().with_context(|| format!("--m {s}"))?;
        let b: usize = b
            .trim_start_matches('=')
            .trim()
            .parse()
            .with_context(|| format!("--m {s}"))?;
        if a > b {
            bail!("--m {s}: empty range");
        }
        return (a..=b).map(check).collect();
    }
    s.split(',')
        .map(|x| {
            x.trim()
                .parse::<usize>()
                .with_context(|| format!("--m {s}"))
                .and_then(check)
        })
        .collect()
}

enum Scene {
    Quad(sharp_gpu::QuadScene),
    Box(Box<BoxScene>),
}

/// Runs `sharp bench gpu`.
pub fn run(args: GpuBenchArgs) -> Result<ExitCode> {
    let box_path = match args.scene.as_str() {
        "quad" => None,
        "cornell_box" | "cornell-box" => Some(sharp_gpu::cornell::default_scene()),
        s if s.ends_with(".toml") => Some(PathBuf::from(s)),
        s => bail!("--scene {s}: expected quad, cornell_box or a scene file (.toml)"),
    };
    let (width, height) = parse_size(&args.size)?;
    if !(1..=sharp_gpu::timing::MAX_FRAMES).contains(&args.frames) {
        bail!(
            "--frames {}: use 1 to {}",
            args.frames,
            sharp_gpu::timing::MAX_FRAMES
        );
    }
    let lighting = Lighting::from_count(args.lights)?;
    let packings = args
        .packing
        .iter()
        .map(|p| {
            Packing::from_name(p).with_context(|| {
                format!(
                    "--packing {p}: expected rgba32f-3, rgba32f-4, rgba16f-3, rgba16f-4 or rgba32ui-h8"
                )
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let ms = if args.bundle.is_empty() {
        parse_ms(&args.m)?
    } else {
        Vec::new()
    };
    // The scene (and its file) is checked before any GPU work.
    let scene = match box_path {
        None => Scene::Quad(sharp_gpu::QuadScene::new(width, height, lighting)?),
        Some(path) => Scene::Box(Box::new(BoxScene::load(&BoxOptions {
            path,
            width,
            height,
            samples_side: args.light_samples_side,
            shadow_size: args.shadow_size,
        })?)),
    };
    let gpu = match Gpu::new() {
        Ok(g) => g,
        Err(e @ GpuError::NoAdapter(_)) => {
            eprintln!("sharp bench gpu: {e}");
            return Ok(ExitCode::from(NO_ADAPTER_EXIT));
        }
        Err(e) => return Err(e.into()),
    };
    let opts = BenchOptions {
        width,
        height,
        frames: args.frames,
        lighting,
        packings,
        spectral: !args.no_spectral,
    };
    let mut progress = |line: &str| eprintln!("rendering {line}");
    let report = match &scene {
        Scene::Quad(scene) => {
            let (bundles, source) = bundles(&args, &ms, scene)?;
            run_quad(&gpu, &opts, &bundles, &source, &mut progress)?
        }
        Scene::Box(scene) => {
            let (bundles, source) = bundles(&args, &ms, scene.as_ref())?;
            run_box(&gpu, scene, &opts, &bundles, &source, &mut progress)?
        }
    };
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        out!("{}", report.to_text());
    }
    Ok(ExitCode::SUCCESS)
}

/// The bases of the run: the `--bundle` files, or one fit per m for the scene's lights and
/// materials.
fn bundles(
    args: &GpuBenchArgs,
    ms: &[usize],
    scene: &impl SceneSpectra,
) -> Result<(Vec<NamedBundle>, String)> {
    if args.bundle.is_empty() {
        let mut out = Vec::new();
        for &m in ms {
            eprintln!("fitting m = {m} for the test's lights and materials");
            out.push(NamedBundle {
                name: format!("fit-m{m}"),
                bundle: bases::fit_bundle(scene, m)?,
            });
        }
        Ok((
            out,
            "fitted in process (sharp_basis::fit_basis, one bounce) for the test's lights and materials".to_string(),
        ))
    } else {
        let mut out = Vec::new();
        for p in &args.bundle {
            out.push(NamedBundle {
                name: p
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "bundle".into()),
                bundle: bases::read_bundle(p, scene)?,
            });
        }
        Ok((out, "bundle files".to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_sizes_and_m_lists() {
        assert_eq!(parse_size("64x48").unwrap(), (64, 48));
        assert!(parse_size("64").is_err());
        assert!(parse_size("0x4").is_err());
        assert_eq!(parse_ms("3..5").unwrap(), [3, 4, 5]);
        assert_eq!(parse_ms("4,8").unwrap(), [4, 8]);
        assert!(parse_ms("0,4").is_err());
        assert!(parse_ms("5..3").is_err());
    }

    #[test]
    fn default_packings_are_the_library_default() {
        let parsed: Vec<Packing> = DEFAULT_PACKINGS
            .split(',')
            .map(|p| Packing::from_name(p).unwrap())
            .collect();
        assert_eq!(parsed, Packing::DEFAULT);
    }
}
