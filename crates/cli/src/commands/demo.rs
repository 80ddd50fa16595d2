//! `sharp demo`: the whole pipeline on bundled data (fits, renders, report); the work is in
//! `sharp_report::demo`.

use anyhow::Result;
use sharp_report::{DemoPlan, default_scene, run_demo};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `sharp demo`.
#[derive(clap::Args)]
pub struct Args {
    /// Output directory (bundles, renders, dE00 maps, report.html, report.json, plot).
    #[arg(long, default_value = "out/demo")]
    pub out: PathBuf,
    /// Smaller images, fewer samples and fewer m: under a minute, for CI.
    #[arg(long)]
    pub quick: bool,
    /// Scene file (default: the textured measured Cornell box in config/scenes/).
    #[arg(long)]
    pub scene: Option<PathBuf>,
}

/// Runs `sharp demo`.
pub fn run(args: Args) -> Result<ExitCode> {
    let plan = if args.quick {
        DemoPlan::quick()
    } else {
        DemoPlan::full()
    };
    let scene = args.scene.unwrap_or_else(default_scene);
    eprintln!(
        "sharp demo: {} under {}, {}x{} pixels, {} spp, sharp m = {:?}",
        scene.display(),
        plan.lights.join(", "),
        plan.size.0,
        plan.size.1,
        plan.spp,
        plan.sharp_m
    );
    let report = run_demo(&args.out, &scene, &plan, args.quick)?;
    for section in &report.lights {
        outln!(
            "\nLight {} (dE00 per pixel vs full spectral, Lab after adaptation to D65)",
            section.light
        );
        outln!(
            "{:<26} {:>8} {:>22} {:>22} {:>8}",
            "representation",
            "cost",
            "render med/p99/max",
            "pairs 1-bounce p99",
            "cond(T)"
        );
        for row in &section.rows {
            let name = match row.m {
                Some(m) => format!("{} m={m}", row.representation),
                None => row.representation.clone(),
            };
            let render = row.de00.map_or("-".to_string(), |d| {
                format!("{:.2}/{:.2}/{:.2}", d.median, d.p99, d.max)
            });
            let pairs = row
                .pairs_one_bounce
                .map_or("-".to_string(), |d| format!("{:.2}", d.p99));
            let cost = row
                .relative_cost
                .map_or("-".to_string(), |c| format!("{c:.2}"));
            let cond = row.cond_t.map_or("-".to_string(), |c| format!("{c:.1}"));
            outln!("{name:<26} {cost:>8} {render:>22} {pairs:>22} {cond:>8}");
        }
    }
    outln!(
        "\nwrote {} ({:.1} s)",
        args.out.join("report.html").display(),
        report.seconds_total
    );
    Ok(ExitCode::SUCCESS)
}
