//! `sharp inspect`: a bundle's header and report, or with `--json` every matrix and table.

use anyhow::Result;
use sharp_basis::{BounceErrors, ErrorStats};
use sharp_bundle::Bundle;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `sharp inspect`.
#[derive(clap::Args)]
pub struct Args {
    /// The `.sharp` bundle to read.
    pub bundle: PathBuf,
    /// Print everything as one JSON object: grid, m, basis, pinv, Q, T, cmfs, to_rgb, lights,
    /// materials, two_bounce_pairs, spectra (when embedded) and report (with `cond_T`).
    #[arg(long)]
    pub json: bool,
}

/// Runs `sharp inspect`.
pub fn run(args: Args) -> Result<ExitCode> {
    // The reader's errors already name the file and what is wrong with it.
    let bundle = Bundle::read(&args.bundle)?;
    let text = if args.json {
        let mut s = serde_json::to_string(&bundle.to_json())?;
        s.push('\n');
        s
    } else {
        // Every string of the summary came from the file: escape control characters.
        crate::output::escape_lines(&describe(&bundle, &args.bundle.display().to_string()))
    };
    out!("{text}");
    Ok(ExitCode::SUCCESS)
}

fn stats_cells(s: Option<&ErrorStats>) -> String {
    match s {
        Some(s) => format!("{:>7.3} {:>7.3} {:>7.3}", s.median, s.p99, s.max),
        None => format!("{:>7} {:>7} {:>7}", "-", "-", "-"),
    }
}

fn row(light: &str, repr: &str, e: &BounceErrors) -> String {
    format!(
        "{light:<16} {repr:<16} {}   {}\n",
        stats_cells(Some(&e.one_bounce)),
        stats_cells(e.two_bounce.as_ref())
    )
}

/// The human-readable summary: header lines, then the error table.
fn describe(b: &Bundle, file: &str) -> String {
    let r = b.report();
    let (ma, mi) = b.format_version();
    let w = b.white();
    let g = b.grid();
    let mut s = String::new();
    // Names and paths from the file are one line each: a newline in one is escaped.
    let one_line = |t: &str| sharp_io::escape_for_terminal(t).into_owned();
    let list = |names: &[String]| {
        let names: Vec<String> = names.iter().map(|n| one_line(n)).collect();
        if names.len() <= 6 {
            names.join(", ")
        } else {
            format!("{}, ... ({} more)", names[..5].join(", "), names.len() - 5)
        }
    };
    s += &format!(
        "{file}: .sharp bundle format {ma}.{mi}, written by {}, CRC-32 {}\n",
        b.tool_version(),
        b.checksum_hex()
    );
    s += &format!(
        "grid {g} ({} samples), m = {}, observer {}\n",
        g.len(),
        b.m(),
        b.observer()
    );
    s += &format!(
        "display white: {} (XYZ {:.4} {:.4} {:.4}), adaptation {}, XYZ scale k = {:.6e}\n",
        w.reference, w.white_xyz[0], w.white_xyz[1], w.white_xyz[2], w.cat, w.xyz_scale
    );
    s += &format!(
        "fit: solver {}, bounces {} (two-bounce weight {}), cond(T) = {:.4}, cost {:.6e}, Lab {}",
        r.solver, r.bounces, r.two_bounce_weight, r.cond_t, r.cost, r.lab_reference
    );
    if let Some(t) = r.seconds {
        s += &format!(", {t:.3} s");
    }
    s += "\n";
    s += &format!("lights ({}): {}\n", r.lights.len(), list(&r.lights));
    s += &format!(
        "materials ({}): {}\n",
        r.materials.len(),
        list(&r.materials)
    );
    s += &format!(
        "two-bounce pairs stored: {}; exact spectra embedded: {}\n",
        b.two_bounce_pairs().len(),
        if b.spectra().is_some() { "yes" } else { "no" }
    );
    if let Some(a) = &r.auto_m {
        s += &format!(
            "m chosen automatically (target {} dE00, met: {}): {}\n",
            a.target_de, a.target_met, a.reason
        );
    }
    for i in &r.inputs {
        s += &format!(
            "input {}  sha256 {}\n",
            one_line(&i.path),
            one_line(&i.sha256)
        );
    }
    s += &format!(
        "\nCIEDE2000 {:<16} {:<16} {:>7} {:>7} {:>7}   {:>7} {:>7} {:>7}\n",
        "", "", "1b med", "1b p99", "1b max", "2b med", "2b p99", "2b max"
    );
    s += &format!("{:<16} {:<16}\n", "light", "representation");
    for le in &r.per_light {
        s += &row(&le.light, "sharp", &le.sharp);
        for (name, e) in &le.baselines {
            s += &row("", name, e);
        }
    }
    for n in &r.notes {
        s += &format!("note: {n}\n");
    }
    s
}
