//! `sharp bench render`: every carrier on the same paths in one process, timed, with the
//! dE00 of each against the spectral render.

use crate::commands::render::{Common, bases_for, light_xyz, prepare, settings};
use crate::output::{warn, write_atomic};
use anyhow::{Context, Result};
use sharp_colour::RgbSpace;
use sharp_report::render_bench::{BenchCase, bench_render};
use sharp_trace::dispatch::CarrierChoice;
use sharp_trace::image_out::{png_bytes_srgb, xyz_to_rgb_image};
use sharp_trace::setup::carrier_inputs;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `sharp bench render`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  sharp bench render config/scenes/cornell_box.toml --light a --m 4,6,8 --spp 8 --size 128x128
  sharp bench render config/scenes/cornell_box_textured.toml --light f2 --m 8 --json")]
pub struct BenchArgs {
    #[command(flatten)]
    pub common: Common,
    /// Sharp m values to run (default: the bundle's m, or 4,6,8 with in-process fits).
    #[arg(long, value_delimiter = ',')]
    pub m: Vec<usize>,
    /// Renders per carrier; the fastest time counts.
    #[arg(long, default_value_t = 1)]
    pub repeats: u32,
    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Also write the JSON report to this file.
    #[arg(long)]
    pub json_out: Option<PathBuf>,
    /// Write each carrier's PNG into this directory (exposure 0).
    #[arg(long)]
    pub images: Option<PathBuf>,
}

/// Runs `sharp bench render`.
pub fn run_bench(args: BenchArgs) -> Result<ExitCode> {
    // Before the benchmark: no output may be an input, and the report must be writable.
    let outputs: Vec<&PathBuf> = args.json_out.iter().chain(args.images.iter()).collect();
    let mut inputs = vec![args.common.scene.clone()];
    inputs.extend(args.common.bundle.clone());
    crate::output::check_outputs(&outputs, &inputs)?;
    if let Some(path) = &args.json_out {
        crate::output::check_writable(path)?;
    }
    let p = prepare(&args.common)?;
    crate::output::check_outputs(&outputs, &p.loaded.files)?;
    let ms: Vec<usize> = if !args.m.is_empty() {
        args.m.clone()
    } else if let Some(b) = &p.bundle {
        vec![b.m()]
    } else {
        vec![4, 6, 8]
    };
    let mut cases = vec![BenchCase {
        choice: CarrierChoice::Rgb,
        inputs: carrier_inputs(&p.loaded, &p.grid, &p.observer, &p.space, None)?,
    }];
    for (&m, basis) in ms.iter().zip(bases_for(&p, &ms)?) {
        cases.push(BenchCase {
            choice: CarrierChoice::Sharp(m),
            inputs: carrier_inputs(&p.loaded, &p.grid, &p.observer, &p.space, Some(&basis))?,
        });
    }
    let plain = carrier_inputs(&p.loaded, &p.grid, &p.observer, &p.space, None)?;
    cases.push(BenchCase {
        choice: CarrierChoice::Spectral,
        inputs: plain.clone(),
    });
    cases.push(BenchCase {
        choice: CarrierChoice::Hero,
        inputs: plain,
    });
    let s = settings(&args.common, false);
    let report = bench_render(
        &p.loaded.name,
        &p.loaded.scene,
        &cases,
        &s,
        args.repeats,
        light_xyz(&p),
        |label, secs| {
            eprintln!("  {label:<12} {secs:8.2} s");
        },
    )?;
    let json = serde_json::to_string_pretty(&report)?;
    if let Some(path) = &args.json_out {
        write_atomic(path, format!("{json}\n").as_bytes())?;
    }
    if let Some(dir) = &args.images {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create directory", dir.display()))?;
        for c in &report.carriers {
            if let Some(img) = &c.image {
                let name = match c.m {
                    Some(m) => format!("{}_sharp{m}.png", report.scene),
                    None => format!("{}_{}.png", report.scene, c.carrier),
                };
                let (rgb, _) = xyz_to_rgb_image(img, &RgbSpace::srgb());
                write_atomic(&dir.join(name), &png_bytes_srgb(&rgb, 0.0)?)?;
            }
        }
    }
    for c in &report.carriers {
        if c.nonfinite_samples > 0 {
            warn(format!(
                "{}: {} NaN/inf path samples dropped",
                c.carrier, c.nonfinite_samples
            ));
        }
    }
    if args.json {
        outln!("{json}");
    } else {
        outln!(
            "{} | light {} | {}x{} | {} spp | max depth {} | {} threads",
            report.scene,
            p.loaded.light.name,
            s.width,
            s.height,
            s.spp,
            s.path.max_depth,
            rayon::current_num_threads()
        );
        outln!(
            "{:<12} {:>9} {:>9} {:>9} {:>9} {:>9}",
            "carrier",
            "seconds",
            "relative",
            "dE med",
            "dE p99",
            "dE max"
        );
        for c in &report.carriers {
            let label = match c.m {
                Some(m) => format!("sharp m={m}"),
                None => c.carrier.clone(),
            };
            let de = match &c.de00 {
                Some(d) => format!("{:>9.3} {:>9.3} {:>9.3}", d.median, d.p99, d.max),
                None => format!("{:>9} {:>9} {:>9}", "-", "-", "-"),
            };
            outln!(
                "{label:<12} {:>9.2} {:>9.2} {de}",
                c.seconds,
                c.relative_cost
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
