//! `sharp fit`: parse the arguments (and `--config`), build a [`FitRequest`], run the
//! library's fit pipeline ([`sharp_pipeline::run_fit`]), write the bundle, print the report.
//!
//! Every option can also come from a TOML `--config` file with the same keys (kebab-case,
//! e.g. `target-de = 1.0`); the command line wins over the file, and relative file paths in
//! the file are relative to the file's directory.

use crate::commands::eval::{Spinner, error_table, load_lights, load_materials};
use crate::commands::fit_config::merge_config;
use anyhow::{Context, Result, bail};
use sharp_basis::CandidateScorer;
use sharp_basis::Solver;
use sharp_basis::auto_m::{AUTO_M_MAX, AUTO_M_MIN, DEFAULT_TARGET_DE};
use sharp_basis::evaluate::{DEFAULT_TWO_BOUNCE_PAIRS, LabReference};
use sharp_basis::fit::FitObjective;
use sharp_colour::Observer;
use sharp_pipeline::provenance::hash_specs;
use sharp_pipeline::scene::scene_file_request;
use sharp_pipeline::{FitRequest, FitRun, FitStage, MChoice, PreviewScorer, run_fit_scored};
use sharp_spectra::{Grid, SpectrumKind};
use sharp_trace::scene_file::LoadedScene;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `sharp fit`.
#[derive(clap::Args, Debug, Default)]
#[command(after_help = "Examples:
  sharp fit --lights D65 --materials munsell1269 --m 8 --out d65.sharp
  sharp fit --lights D65,A,F2 --materials colorchecker24 --m auto --target-de 1.0 --out joint.sharp
  sharp fit --scene config/scenes/cornell_box.toml --light a --m 6 --out box-a.sharp
  sharp fit --config config/fits/munsell-a.toml")]
pub struct Args {
    /// Fit exactly what a scene renders (its light, every reflectance of its materials and
    /// textures, the spectra of its thin films) instead of --lights / --materials.
    #[arg(long, conflicts_with_all = ["lights", "materials"])]
    pub scene: Option<PathBuf>,
    /// The scene's light choice with --scene (measured, d65, a, f2, mix, a library
    /// illuminant, or a spectrum file relative to the current directory, else to the scene
    /// file) [default: the scene's].
    #[arg(long, requires = "scene")]
    pub light: Option<String>,
    /// Lights: library illuminant names (D65, A, F2, LED-B1, ...) or spectrum files;
    /// comma-separated or repeated.
    #[arg(long, value_delimiter = ',', num_args = 1..)]
    pub lights: Vec<String>,
    /// Materials: library reflectance sets (munsell1269, colorchecker24, cie224-r99,
    /// cie13.3-tcs, cornell-box) or spectrum files; comma-separated or repeated.
    #[arg(long, value_delimiter = ',', num_args = 1..)]
    pub materials: Vec<String>,
    /// Number of sharp coefficients (1..=n), or `auto` for the smallest m in 3..=12 that
    /// meets --target-de [default: 6].
    #[arg(long)]
    pub m: Option<String>,
    /// dE00 target of `--m auto`: worst one- and two-bounce p99 over the lights [default: 1.0].
    #[arg(long, allow_negative_numbers = true)]
    pub target_de: Option<f64>,
    /// 1: fit one bounce only; 2: include second-bounce signals in the objective [default: 2].
    #[arg(long)]
    pub bounces: Option<u8>,
    /// Sharpening solver: reduced, direct, closed, drew-finlayson [default: reduced].
    #[arg(long)]
    pub solver: Option<String>,
    /// Weight of the second-bounce residual relative to the first [default: the solver's].
    #[arg(long)]
    pub two_bounce_weight: Option<f64>,
    /// What the fit minimises: spectral (relative spectral energy) or perceptual (linearised
    /// CIEDE2000 in the evaluation's Lab, nested in m, with a tail-aware candidate)
    /// [default: perceptual with --scene (candidates chosen by a preview render of the scene),
    /// else spectral].
    #[arg(long)]
    pub objective: Option<String>,
    /// Wavelength grid start:end:step in nm [default: 400:700:5].
    #[arg(long)]
    pub grid: Option<String>,
    /// Observer: cie1931-2 or cie1964-10 [default: cie1931-2].
    #[arg(long)]
    pub observer: Option<String>,
    /// Lab white of the evaluation: light-white or d65-adapted [default: light-white].
    #[arg(long)]
    pub lab_reference: Option<String>,
    /// TOML file with any of these options (same names).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Seed of every random choice (solver starts, sampled pairs) [default: the solver's, 1].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Number of two-bounce material pairs the evaluation samples [default: 20000].
    #[arg(long)]
    pub pairs: Option<usize>,
    /// Output bundle.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the fit report as JSON on stdout (the table then goes to stderr).
    #[arg(long)]
    pub json: bool,
    /// Store the fit's wall-clock time in the report (the bundle is then not byte-identical
    /// between runs).
    #[arg(long)]
    pub record_timing: bool,
    /// Constrain the fit so every fitted material's coefficients lie in [0, 1] and every
    /// light's are >= 0 (renderable as RGB passes, `sharp export mitsuba`); recorded in the
    /// bundle's report as `constraint = "nonnegative"`.
    #[arg(long)]
    pub nonnegative: bool,
}

/// Parses `--m`: a number or `auto` (with the target and the default range).
fn parse_m(s: &str, target_de: f64) -> Result<MChoice> {
    if s.eq_ignore_ascii_case("auto") {
        return Ok(MChoice::Auto {
            target_de,
            m_min: AUTO_M_MIN,
            m_max: AUTO_M_MAX,
        });
    }
    match s.trim().parse::<usize>() {
        Ok(m) if m >= 1 => Ok(MChoice::Fixed(m)),
        _ => bail!("--m: expected a positive whole number or `auto`, got `{s}`"),
    }
}

fn parse_solver(s: &str) -> Result<Solver> {
    s.parse::<Solver>()
        .map_err(|e| anyhow::anyhow!("--solver: {e}"))
}

/// The request the arguments describe, and the output path.
/// The fit request, the output path, and the loaded scene of a `--scene` fit (its preview
/// render scores the candidate transforms).
fn request(args: &Args) -> Result<(FitRequest, PathBuf, Option<LoadedScene>)> {
    if args.scene.is_none() && args.lights.is_empty() {
        bail!(
            "no lights: give --lights D65,A,... (library names or files), `lights` in --config, \
             or --scene"
        );
    }
    if args.scene.is_none() && args.materials.is_empty() {
        bail!(
            "no materials: give --materials munsell1269 (a library set or files), `materials` \
             in --config, or --scene"
        );
    }
    let out = args
        .out
        .clone()
        .context("no output: give --out scene.sharp (or `out` in --config)")?;
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty())
        && !dir.is_dir()
    {
        bail!(
            "--out {}: directory {} does not exist",
            out.display(),
            dir.display()
        );
    }
    // The bundle must not land on an input, and the fit must not run for nothing.
    let mut inputs: Vec<PathBuf> = args
        .lights
        .iter()
        .chain(&args.materials)
        .map(PathBuf::from)
        .filter(|p| p.exists())
        .collect();
    inputs.extend(args.config.iter().cloned());
    inputs.extend(args.scene.iter().cloned());
    crate::output::check_outputs(&[&out], &inputs)?;
    crate::output::check_writable(&out)?;
    let grid: Grid = match &args.grid {
        Some(g) => g.parse().map_err(|e| anyhow::anyhow!("--grid {g}: {e}"))?,
        None => Grid::default(),
    };
    let observer_name = args.observer.clone().unwrap_or_else(|| "cie1931-2".into());
    let observer =
        Observer::by_name(&observer_name, &grid).map_err(|e| anyhow::anyhow!("--observer: {e}"))?;
    let target_de = args.target_de.unwrap_or(DEFAULT_TARGET_DE);
    if !(target_de.is_finite() && target_de > 0.0) {
        bail!("--target-de: expected a positive number, got {target_de}");
    }
    let m = parse_m(args.m.as_deref().unwrap_or("6"), target_de)?;
    // Refuse an impossible m before loading or hashing anything.
    if let MChoice::Fixed(m) = m {
        sharp_pipeline::run::check_m(m, grid.len(), "m")
            .map_err(|e| anyhow::anyhow!("--m {m}: {e}"))?;
    }
    let mut loaded_scene = None;
    let mut req = match &args.scene {
        Some(scene) => {
            let (req, warnings, loaded) =
                scene_file_request(scene, args.light.clone(), &grid, &observer_name, m)?;
            warnings.iter().for_each(crate::output::warn);
            // The files the scene names (its OBJ, spectrum files) are inputs too.
            crate::output::check_outputs(&[&out], &loaded.files)?;
            loaded_scene = Some(loaded);
            req
        }
        None => {
            let lights = load_lights(&args.lights, &grid)?;
            let materials = load_materials(&args.materials, &grid)?;
            let mut req = FitRequest::new(lights, materials, m);
            let mut inputs = hash_specs(&args.lights, &grid, SpectrumKind::Illuminant)?;
            inputs.extend(hash_specs(
                &args.materials,
                &grid,
                SpectrumKind::Reflectance,
            )?);
            req.inputs = Some(inputs);
            req
        }
    };
    req.observer = observer;
    if let Some(s) = &args.solver {
        req.fit.solver = parse_solver(s)?;
    }
    req.fit.bounces = args.bounces.unwrap_or(2);
    if !(1..=2).contains(&req.fit.bounces) {
        bail!("--bounces: expected 1 or 2, got {}", req.fit.bounces);
    }
    if let Some(w) = args.two_bounce_weight {
        if !(w.is_finite() && w >= 0.0) {
            bail!("--two-bounce-weight: expected a number >= 0, got {w}");
        }
        req.fit.two_bounce_weight = w;
    }
    if let Some(seed) = args.seed {
        req.fit.seed = seed;
    }
    if let Some(s) = &args.objective {
        req.fit.objective = s
            .parse::<FitObjective>()
            .map_err(|e| anyhow::anyhow!("--objective: {e}"))?;
    }
    if let Some(s) = &args.lab_reference {
        req.eval.lab_reference = s
            .parse::<LabReference>()
            .map_err(|e| anyhow::anyhow!("--lab-reference: {e}"))?;
    }
    req.eval.two_bounce_pairs = args.pairs.unwrap_or(DEFAULT_TWO_BOUNCE_PAIRS);
    req.eval.pair_seed = req.fit.seed;
    req.record_timing = args.record_timing;
    req.fit.nonnegative = args.nonnegative;
    if args.nonnegative && args.objective.is_none() {
        // the constrained solve works on the spectral objective (a scene fit's default is
        // the perceptual one)
        req.fit.objective = FitObjective::Spectral;
    }
    Ok((req, out, loaded_scene))
}

/// The spinner message of a pipeline stage.
fn stage_message(stage: &FitStage) -> String {
    match stage {
        FitStage::Fitting { m, solver } => format!("fitting m = {m} ({solver})"),
        FitStage::AutoStep { m, worst_p99 } => {
            format!("choosing m: m = {m} has worst p99 {worst_p99:.3} dE00")
        }
        FitStage::Baseline { m } => format!("Drew-Finlayson baseline at m = {m}"),
        FitStage::Evaluating {
            one_bounce,
            two_bounce_pairs,
        } => format!(
            "evaluating ({one_bounce} one-bounce signals, {two_bounce_pairs} two-bounce pairs, \
             baselines)"
        ),
        FitStage::Bundling => "building the bundle".to_string(),
    }
}

/// Runs `sharp fit`.
pub fn run(args: Args) -> Result<ExitCode> {
    let args = merge_config(args)?;
    let (req, out, loaded) = request(&args)?;
    let spin = Spinner::new("fitting");
    let preview = match &loaded {
        Some(l) if req.fit.objective == FitObjective::Perceptual => {
            spin.message("rendering the preview the scene fit chooses by".to_string());
            Some(PreviewScorer::new(l, &req.observer)?)
        }
        _ => None,
    };
    let run = run_fit_scored(
        &req,
        &mut |stage| spin.message(stage_message(&stage)),
        preview.as_ref().map(|p| p as &dyn CandidateScorer),
    )?;
    spin.finish();
    run.bundle
        .write_atomic(&out)
        .with_context(|| format!("{}: writing the bundle", out.display()))?;
    let table = fit_summary(&run, &out);
    if args.json {
        eprint!("{table}");
        outln!("{}", serde_json::to_string_pretty(&run.report)?);
    } else {
        out!("{table}");
    }
    Ok(ExitCode::SUCCESS)
}

fn fit_summary(run: &FitRun, out: &Path) -> String {
    let report = &run.report;
    let mut s = error_table(&report.per_light, report.m);
    s.push_str(&format!(
        "m = {}, solver {}, cond(T) = {:.3}, cost = {:.4e}, bounces in objective: {}, lab: {}\n",
        report.m, report.solver, report.cond_t, report.cost, report.bounces, report.lab_reference
    ));
    if let Some(c) = &report.constraint {
        s.push_str(&format!("constraint: {c}\n"));
    }
    if let Some(a) = &report.auto_m {
        s.push_str(&format!("m auto: {}\n", a.reason));
    }
    for n in &report.notes {
        s.push_str(&format!("note: {n}\n"));
    }
    s.push_str(&format!("wrote {}\n", out.display()));
    s
}
