//! `sharp spectra xyz`: XYZ, xy and CIELAB of every spectrum in the inputs.
//!
//! Reflectances (the default) are measured under `--illuminant` with the perfect diffuser at
//! Y = 100 and CIELAB relative to the illuminant's white (CIE 15:2004). With
//! `--kind illuminant` the inputs are lights: each is normalised to its own Y = 100, and its
//! CIELAB is relative to the `--illuminant` white if one is given, else to the equal-energy
//! illuminant E, so L* = 100 and a*, b* say how far the light's colour is from that white.
//! The work is `sharp_colour::spectrum_colour`; this module parses, loads and prints.

use super::spectra::{KindArg, ScaleArg};
use anyhow::bail;
use serde::Serialize;
use sharp_colour::{Observer, SpectrumColour, light_colours, reflectance_colours};
use sharp_spectra::ingest::{IngestOptions, Scale};
use sharp_spectra::load::{self, LoadError};
use sharp_spectra::{Diagnostic, Grid, SampledSpectrum, SpectrumKind, SpectrumSet};
use std::process::ExitCode;

/// Arguments of `sharp spectra xyz`.
#[derive(clap::Args)]
pub struct Args {
    /// Spectral files (CSV, JSON, CGATS), or bundled names (a reflectance set such as
    /// `colorchecker24`, or with --kind illuminant a light such as `F2`).
    #[arg(required = true)]
    pub inputs: Vec<String>,
    /// The light reflectances are seen under: a bundled name (D65, A, F2, LED-B1, ...) or a
    /// file holding one spectrum. Required for reflectances; with --kind illuminant it is the
    /// reference white of CIELAB (default: equal energy E).
    #[arg(long)]
    pub illuminant: Option<String>,
    /// Colour-matching functions.
    #[arg(long, default_value = "cie1931-2", value_parser = ["cie1931-2", "cie1964-10"])]
    pub observer: String,
    /// Grid START:END:STEP (nm) everything is brought to before integrating.
    #[arg(long, default_value = "400:700:5")]
    pub grid: Grid,
    /// What the inputs are.
    #[arg(long, value_enum, default_value = "reflectance")]
    pub kind: KindArg,
    /// Value scale of the input files.
    #[arg(long, value_enum, default_value = "auto")]
    pub scale: ScaleArg,
    /// Treat every warning as an error (no constant extension, no clamping).
    #[arg(long)]
    pub strict: bool,
    /// Print a JSON array `[{"name", "XYZ": [X,Y,Z], "xy": [x,y], "Lab": [L,a,b]}, ...]`.
    #[arg(long)]
    pub json: bool,
}

/// One element of the `--json` array.
#[derive(Serialize)]
struct JsonRow<'a> {
    name: &'a str,
    #[serde(rename = "XYZ")]
    xyz: [f64; 3],
    xy: [f64; 2],
    #[serde(rename = "Lab")]
    lab: [f64; 3],
}

fn report(diags: &[Diagnostic]) {
    for d in diags {
        eprintln!("{d}");
    }
}

/// Loads or reports every diagnostic and gives up.
fn loaded(
    r: Result<(SpectrumSet, Vec<Diagnostic>), LoadError>,
    what: &str,
) -> anyhow::Result<SpectrumSet> {
    match r {
        Ok((set, warnings)) => {
            report(&warnings);
            Ok(set)
        }
        Err(e) => {
            report(&e.diagnostics);
            let n = e.diagnostics.iter().filter(|d| d.is_error()).count();
            bail!("{n} error(s) in the {what}");
        }
    }
}

fn one_light(spec: &str, grid: &Grid, opts: &IngestOptions) -> anyhow::Result<SampledSpectrum> {
    let set = loaded(
        load::resolve_lights(&[spec.to_string()], grid, opts),
        "illuminant",
    )?;
    match <[SampledSpectrum; 1]>::try_from(set.spectra) {
        Ok([s]) => Ok(s),
        Err(v) => bail!(
            "--illuminant {spec}: holds {} spectra; give a name or a file with exactly one",
            v.len()
        ),
    }
}

/// Runs `sharp spectra xyz`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let grid = args.grid;
    let scale = match args.scale {
        ScaleArg::Fraction => Scale::Fraction,
        ScaleArg::Percent => Scale::Percent,
        ScaleArg::Auto => Scale::Auto,
    };
    let observer = Observer::by_name(&args.observer, &grid)?;
    let (colours, white_text) = match args.kind {
        KindArg::Reflectance => {
            let Some(spec) = args.illuminant.as_deref() else {
                bail!("reflectances need --illuminant NAME|FILE (e.g. --illuminant D65)");
            };
            // The illuminant file's own scale is irrelevant (only relative power matters).
            let light = one_light(
                spec,
                &grid,
                &IngestOptions {
                    strict: args.strict,
                    ..IngestOptions::for_kind(SpectrumKind::Illuminant)
                },
            )?;
            let opts = IngestOptions {
                kind: SpectrumKind::Reflectance,
                scale,
                strict: args.strict,
                format: None,
            };
            let set = loaded(
                load::resolve_materials(&args.inputs, &grid, &opts),
                "inputs",
            )?;
            (
                reflectance_colours(&observer, &set, &light)?,
                format!("under {}, Lab relative to its white", light.name),
            )
        }
        KindArg::Illuminant => {
            let opts = IngestOptions {
                kind: SpectrumKind::Illuminant,
                scale,
                strict: args.strict,
                format: None,
            };
            let reference = match args.illuminant.as_deref() {
                Some(spec) => Some(one_light(spec, &grid, &opts)?),
                None => None,
            };
            let set = loaded(load::resolve_lights(&args.inputs, &grid, &opts), "inputs")?;
            let text = match &reference {
                Some(r) => format!("at Y = 100, Lab relative to {}", r.name),
                None => "at Y = 100, Lab relative to equal energy E".to_string(),
            };
            (light_colours(&observer, &set, reference.as_ref())?, text)
        }
    };
    if args.json {
        let rows: Vec<JsonRow> = colours
            .iter()
            .map(|c| JsonRow {
                name: &c.name,
                xyz: c.xyz.to_array(),
                xy: c.xy,
                lab: c.lab.to_array(),
            })
            .collect();
        outln!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        outln!(
            "# {} {} {white_text}; observer {}, grid {grid}",
            colours.len(),
            if matches!(args.kind, KindArg::Reflectance) {
                "reflectances"
            } else {
                "lights"
            },
            observer.name
        );
        print_table(&colours)?;
    }
    Ok(ExitCode::SUCCESS)
}

fn print_table(colours: &[SpectrumColour]) -> anyhow::Result<()> {
    let w = colours
        .iter()
        .map(|c| c.name.chars().count())
        .max()
        .unwrap_or(0)
        .max(4);
    outln!(
        "{:<w$}  {:>9} {:>9} {:>9}  {:>8} {:>8}  {:>8} {:>8} {:>8}",
        "name",
        "X",
        "Y",
        "Z",
        "x",
        "y",
        "L*",
        "a*",
        "b*"
    );
    for c in colours {
        outln!(
            "{:<w$}  {:>9.4} {:>9.4} {:>9.4}  {:>8.5} {:>8.5}  {:>8.3} {:>8.3} {:>8.3}",
            c.name,
            c.xyz.x,
            c.xyz.y,
            c.xyz.z,
            c.xy[0],
            c.xy[1],
            c.lab.l,
            c.lab.a,
            c.lab.b
        );
    }
    Ok(())
}
