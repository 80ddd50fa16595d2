//! `sharp eval`: the error table of an existing bundle on any lights and materials (held-out
//! evaluation), with a warning for every light or material the bundle was not fitted on.
//!
//! Also the pieces `sharp fit` shares: loading light and material specs, the progress
//! spinner, and the error table.

use crate::output;
use anyhow::{Context, Result};
use serde::Serialize;
use sharp_basis::evaluate::{
    Baseline, DEFAULT_PAIR_SEED, DEFAULT_TWO_BOUNCE_PAIRS, EvalOptions, LabReference, evaluate,
};
use sharp_basis::{BounceErrors, LightErrors};
use sharp_bundle::Bundle;
use sharp_colour::Observer;
use sharp_report::progress::Progress;
use sharp_spectra::{Grid, SpectrumSet};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `sharp eval`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The bundle to evaluate.
    pub bundle: PathBuf,
    /// Lights: library illuminant names or spectrum files [default: the bundle's own lights,
    /// by the names its report gives (library illuminants)].
    #[arg(long, value_delimiter = ',', num_args = 1..)]
    pub lights: Vec<String>,
    /// Materials: library reflectance sets or spectrum files.
    #[arg(long, value_delimiter = ',', num_args = 1.., required = true)]
    pub materials: Vec<String>,
    /// Lab white: light-white or d65-adapted [default: the bundle's].
    #[arg(long)]
    pub lab_reference: Option<String>,
    /// Number of two-bounce material pairs (0 skips two bounces) [default: 20000].
    #[arg(long)]
    pub pairs: Option<usize>,
    /// Seed of the pair sampler [default: 1]. Without --seed and --pairs, on exactly the
    /// bundle's own materials, the bundle's stored pairs are used (reproducing its report).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Print the results as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// What `sharp eval --json` prints.
#[derive(Debug, Serialize)]
struct EvalReport {
    bundle: String,
    m: usize,
    observer: String,
    lab_reference: String,
    lights_not_in_fit: Vec<String>,
    materials_not_in_fit: Vec<String>,
    per_light: Vec<LightErrors>,
    /// The bundle's own in-sample figures (its fit report) for the evaluated lights it was
    /// fitted on, to read beside the held-out ones.
    in_sample: Vec<LightErrors>,
}

/// Runs `sharp eval`.
pub fn run(args: Args) -> Result<ExitCode> {
    let bundle = Bundle::read(&args.bundle)?;
    let basis = bundle.basis().clone();
    let grid = basis.grid;
    let observer = Observer::by_name(bundle.observer(), &grid)
        .map_err(|e| anyhow::anyhow!("{}: bundle observer: {e}", args.bundle.display()))?;
    let lab_reference = match &args.lab_reference {
        Some(s) => s
            .parse::<LabReference>()
            .map_err(|e| anyhow::anyhow!("--lab-reference: {e}"))?,
        None => bundle
            .report()
            .lab_reference
            .parse::<LabReference>()
            .unwrap_or_default(),
    };
    let light_specs = if args.lights.is_empty() {
        bundle.report().lights.clone()
    } else {
        args.lights.clone()
    };
    let lights = load_lights(&light_specs, &grid).with_context(|| {
        if args.lights.is_empty() {
            "the bundle's own lights (from its report) are not library illuminants: give --lights"
                .to_string()
        } else {
            "--lights".to_string()
        }
    })?;
    let materials = load_materials(&args.materials, &grid)?;

    let lights_not_in_fit: Vec<String> = lights
        .names()
        .into_iter()
        .filter(|n| bundle.in_fit_light(n).is_none())
        .map(String::from)
        .collect();
    let materials_not_in_fit: Vec<String> = materials
        .names()
        .into_iter()
        .filter(|n| bundle.in_fit_material(n).is_none())
        .map(String::from)
        .collect();
    if !lights_not_in_fit.is_empty() {
        output::warn(format!(
            "{}: {} light(s) not in the bundle's fit (held out): {}",
            args.bundle.display(),
            lights_not_in_fit.len(),
            lights_not_in_fit.join(", ")
        ));
    }
    if !materials_not_in_fit.is_empty() {
        output::warn(format!(
            "{}: {} material(s) not in the bundle's fit (held out): {}",
            args.bundle.display(),
            materials_not_in_fit.len(),
            name_list(&materials_not_in_fit, 20)
        ));
    }

    let mut outside = Vec::new();
    for (set, light) in [(&lights, true), (&materials, false)] {
        for s in &set.spectra {
            let fitted = if light {
                bundle.in_fit_light(&s.name)
            } else {
                bundle.in_fit_material(&s.name)
            };
            if fitted.is_none()
                && let Some(w) = sharp_bundle::outside_constraint(
                    &bundle,
                    light,
                    &s.name,
                    basis.project(&s.values).as_slice(),
                )
            {
                outside.push(w);
            }
        }
    }
    for w in outside.iter().take(20) {
        output::warn(format!("{}: {w}", args.bundle.display()));
    }
    if outside.len() > 20 {
        output::warn(format!(
            "{}: ... and {} more spectra outside the non-negative range",
            args.bundle.display(),
            outside.len() - 20
        ));
    }

    let own_materials = materials.names().len() == bundle.materials().len()
        && materials
            .names()
            .iter()
            .zip(bundle.materials())
            .all(|(a, b)| *a == b.name);
    let explicit_pairs = (own_materials && args.seed.is_none() && args.pairs.is_none())
        .then(|| {
            bundle
                .two_bounce_pairs()
                .iter()
                .map(|&(j, k)| (j as usize, k as usize))
                .collect::<Vec<_>>()
        })
        .filter(|p| !p.is_empty());
    let opts = EvalOptions {
        lab_reference,
        two_bounce_pairs: args.pairs.unwrap_or(DEFAULT_TWO_BOUNCE_PAIRS),
        pair_seed: args.seed.unwrap_or(DEFAULT_PAIR_SEED),
        explicit_pairs,
        baselines: vec![
            Baseline::Rgb,
            Baseline::Pca,
            Baseline::PcaLightMatrix,
            Baseline::Full,
        ],
    };
    let spin = Spinner::new("evaluating");
    let per_light = evaluate(&basis, &lights, &materials, &observer, &opts)?;
    spin.finish();
    let light_names = lights.names();
    let in_sample: Vec<LightErrors> = bundle
        .report()
        .per_light
        .iter()
        .filter(|l| light_names.contains(&l.light.as_str()))
        .cloned()
        .collect();
    let held_out = !(lights_not_in_fit.is_empty() && materials_not_in_fit.is_empty());

    if args.json {
        let report = EvalReport {
            bundle: args.bundle.display().to_string(),
            m: basis.m(),
            observer: observer.name.clone(),
            lab_reference: lab_reference.name().into(),
            lights_not_in_fit,
            materials_not_in_fit,
            per_light,
            in_sample,
        };
        outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        if held_out {
            outln!(
                "held out ({} of {} light(s), {} of {} material(s) not in the fit):",
                lights_not_in_fit.len(),
                lights.len(),
                materials_not_in_fit.len(),
                materials.len()
            );
        }
        out!(
            "{}",
            output::escape_lines(&error_table(&per_light, basis.m()))
        );
        if held_out && !in_sample.is_empty() {
            outln!(
                "in sample (the bundle's own fit report, {} material(s), lab {}):",
                bundle.materials().len(),
                bundle.report().lab_reference
            );
            out!(
                "{}",
                output::escape_lines(&error_table(&in_sample, basis.m()))
            );
        }
        outln!(
            "{} on {} light(s) x {} material(s), lab {}, cond(T) of the bundle {:.3}",
            args.bundle.display(),
            lights.len(),
            materials.len(),
            lab_reference,
            bundle.report().cond_t
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// At most `max` names, then "... and N more".
fn name_list(names: &[String], max: usize) -> String {
    if names.len() <= max {
        names.join(", ")
    } else {
        format!(
            "{}, ... and {} more",
            names[..max].join(", "),
            names.len() - max
        )
    }
}

fn print_diagnostics(diags: &[sharp_spectra::Diagnostic]) {
    for d in diags {
        eprintln!("{}", output::escape_lines(&d.to_string()));
    }
}

/// Prints every diagnostic of a failed load (each names its file, line and column) and
/// returns the one-line error the command exits with.
fn load_failed(e: sharp_spectra::load::LoadError, what: &str) -> anyhow::Error {
    print_diagnostics(&e.diagnostics);
    let errors = e.diagnostics.iter().filter(|d| d.is_error()).count();
    anyhow::anyhow!("could not load the {what}: {errors} error(s) above")
}

/// Loads light specs (library illuminant names or files) on `grid`, printing warnings, and
/// refuses a zero or non-finite light ([`sharp_spectra::check_light`]).
pub(crate) fn load_lights(specs: &[String], grid: &Grid) -> Result<SpectrumSet> {
    let (set, diags) = sharp_spectra::load::resolve_lights(specs, grid, &Default::default())
        .map_err(|e| load_failed(e, "lights"))?;
    print_diagnostics(&diags);
    for light in &set.spectra {
        sharp_spectra::check_light(light).map_err(anyhow::Error::msg)?;
    }
    Ok(set)
}

/// Loads material specs (library reflectance sets or files) on `grid`, printing warnings.
pub(crate) fn load_materials(specs: &[String], grid: &Grid) -> Result<SpectrumSet> {
    let (set, diags) = sharp_spectra::load::resolve_materials(specs, grid, &Default::default())
        .map_err(|e| load_failed(e, "materials"))?;
    print_diagnostics(&diags);
    Ok(set)
}

/// A spinner for one command stage: the workspace's one progress display
/// ([`sharp_report::progress::Progress`]), a plain line per stage when stderr is not a
/// terminal.
pub(crate) struct Spinner(Progress);

impl Spinner {
    /// Starts a spinner with `message`.
    pub(crate) fn new(message: impl Into<String>) -> Spinner {
        Spinner(Progress::new(None, message))
    }

    /// Replaces the message (a new line in a log).
    pub(crate) fn message(&self, message: impl Into<String>) {
        self.0.message(message);
    }

    /// Removes the spinner.
    pub(crate) fn finish(self) {
        self.0.finish();
    }
}

fn stats_cells(b: &BounceErrors) -> String {
    let one = format!(
        "{:>7.3} {:>7.3} {:>7.3}",
        b.one_bounce.median, b.one_bounce.p99, b.one_bounce.max
    );
    let two = match &b.two_bounce {
        Some(t) => format!("{:>7.3} {:>7.3} {:>7.3}", t.median, t.p99, t.max),
        None => format!("{:>7} {:>7} {:>7}", "-", "-", "-"),
    };
    format!("{one} | {two}")
}

/// The error table: per light, the sharp basis then each baseline, one- and two-bounce
/// median / p99 / max dE00.
pub(crate) fn error_table(per_light: &[LightErrors], m: usize) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "{:<18} {:<16} {:>23} | {:>23}\n{:<18} {:<16} {:>7} {:>7} {:>7} | {:>7} {:>7} {:>7}\n",
        "",
        "",
        "one bounce dE00",
        "two bounces dE00",
        "light",
        "representation",
        "median",
        "p99",
        "max",
        "median",
        "p99",
        "max"
    ));
    for l in per_light {
        s.push_str(&format!(
            "{:<18} {:<16} {}\n",
            l.light,
            format!("sharp m={m}"),
            stats_cells(&l.sharp)
        ));
        // The usual baselines in a fixed order, then any others by name.
        let known = ["rgb", "pca", "pca-light-matrix", "drew-finlayson", "full"];
        let others = l.baselines.keys().filter(|k| !known.contains(&k.as_str()));
        for name in known.iter().map(|k| k.to_string()).chain(others.cloned()) {
            if let Some(b) = l.baselines.get(&name) {
                s.push_str(&format!("{:<18} {:<16} {}\n", "", name, stats_cells(b)));
            }
        }
    }
    s
}
