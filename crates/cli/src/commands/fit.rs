//! `sharp fit`: fit a sharp basis for a scene's lights and materials, evaluate it beside the
//! baselines, and write a `.sharp` bundle; `sharp bench fit`: solver timings.
//!
//! Every option can also come from a TOML `--config` file with the same keys (kebab-case,
//! e.g. `target-de = 1.0`); the command line wins over the file, and relative file paths in
//! the file are relative to the file's directory.

use crate::commands::eval::{Spinner, error_table, load_lights, load_materials};
use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use sharp_basis::auto_m::{AutoMOptions, DEFAULT_TARGET_DE, auto_m};
use sharp_basis::evaluate::{
    Baseline, DEFAULT_TWO_BOUNCE_PAIRS, EvalOptions, LabReference, evaluate,
};
use sharp_basis::pairs::two_bounce_pairs;
use sharp_basis::{FitOptions, FitOutcome, FitReport, InputFile, Solver, fit_basis};
use sharp_bundle::{Bundle, BundleOptions};
use sharp_colour::Observer;
use sharp_spectra::{Grid, SpectrumKind};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// Arguments of `sharp fit`.
#[derive(clap::Args, Debug, Default)]
pub struct Args {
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
}

/// `m` as given: a number or `auto`.
#[derive(Clone, Copy, Debug, PartialEq)]
enum MChoice {
    Fixed(usize),
    Auto,
}

fn parse_m(s: &str) -> Result<MChoice> {
    if s.eq_ignore_ascii_case("auto") {
        return Ok(MChoice::Auto);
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

/// The keys of a `--config` TOML file: the command-line options under the same names.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct FitConfig {
    lights: Option<Vec<String>>,
    materials: Option<Vec<String>>,
    m: Option<toml::Value>,
    target_de: Option<f64>,
    bounces: Option<u8>,
    solver: Option<String>,
    two_bounce_weight: Option<f64>,
    grid: Option<String>,
    observer: Option<String>,
    lab_reference: Option<String>,
    seed: Option<u64>,
    pairs: Option<usize>,
    out: Option<PathBuf>,
}

/// A spec from a config file: a path relative to the file when such a file exists, otherwise
/// left as written (a library name, or a path the loader will report as missing).
fn relative_to(dir: &Path, spec: &str) -> String {
    let p = Path::new(spec);
    if p.is_relative() && dir.join(p).exists() {
        dir.join(p).to_string_lossy().into_owned()
    } else {
        spec.to_string()
    }
}

/// Fills every option missing on the command line from `--config`.
fn merge_config(mut args: Args) -> Result<Args> {
    let Some(path) = args.config.clone() else {
        return Ok(args);
    };
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("{}: cannot read config", path.display()))?;
    let cfg: FitConfig =
        toml::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    if args.lights.is_empty() {
        args.lights = cfg
            .lights
            .unwrap_or_default()
            .iter()
            .map(|s| relative_to(&dir, s))
            .collect();
    }
    if args.materials.is_empty() {
        args.materials = cfg
            .materials
            .unwrap_or_default()
            .iter()
            .map(|s| relative_to(&dir, s))
            .collect();
    }
    if args.m.is_none() {
        args.m = match cfg.m {
            None => None,
            Some(toml::Value::Integer(i)) => Some(i.to_string()),
            Some(toml::Value::String(s)) => Some(s),
            Some(other) => bail!(
                "{}: `m` must be a whole number or \"auto\", got {other}",
                path.display()
            ),
        };
    }
    args.target_de = args.target_de.or(cfg.target_de);
    args.bounces = args.bounces.or(cfg.bounces);
    args.solver = args.solver.or(cfg.solver);
    args.two_bounce_weight = args.two_bounce_weight.or(cfg.two_bounce_weight);
    args.grid = args.grid.or(cfg.grid);
    args.observer = args.observer.or(cfg.observer);
    args.lab_reference = args.lab_reference.or(cfg.lab_reference);
    args.seed = args.seed.or(cfg.seed);
    args.pairs = args.pairs.or(cfg.pairs);
    if args.out.is_none() {
        args.out = cfg
            .out
            .map(|o| if o.is_relative() { dir.join(o) } else { o });
    }
    Ok(args)
}

/// Fully resolved settings of one fit.
struct Settings {
    lights: Vec<String>,
    materials: Vec<String>,
    m: MChoice,
    target_de: f64,
    fit: FitOptions,
    grid: Grid,
    observer: Observer,
    eval: EvalOptions,
    out: PathBuf,
}

fn settings(args: &Args) -> Result<Settings> {
    if args.lights.is_empty() {
        bail!(
            "no lights: give --lights D65,A,... (library names or files) or `lights` in --config"
        );
    }
    if args.materials.is_empty() {
        bail!(
            "no materials: give --materials munsell1269 (a library set or files) or `materials` in --config"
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
    let grid: Grid = match &args.grid {
        Some(g) => g.parse().map_err(|e| anyhow::anyhow!("--grid {g}: {e}"))?,
        None => Grid::default(),
    };
    let observer_name = args.observer.clone().unwrap_or_else(|| "cie1931-2".into());
    let observer =
        Observer::by_name(&observer_name, &grid).map_err(|e| anyhow::anyhow!("--observer: {e}"))?;
    let m = parse_m(args.m.as_deref().unwrap_or("6"))?;
    let target_de = args.target_de.unwrap_or(DEFAULT_TARGET_DE);
    if !(target_de.is_finite() && target_de > 0.0) {
        bail!("--target-de: expected a positive number, got {target_de}");
    }
    let mut fit = FitOptions::default();
    if let Some(s) = &args.solver {
        fit.solver = parse_solver(s)?;
    }
    fit.bounces = args.bounces.unwrap_or(2);
    if !(1..=2).contains(&fit.bounces) {
        bail!("--bounces: expected 1 or 2, got {}", fit.bounces);
    }
    if let Some(w) = args.two_bounce_weight {
        if !(w.is_finite() && w >= 0.0) {
            bail!("--two-bounce-weight: expected a number >= 0, got {w}");
        }
        fit.two_bounce_weight = w;
    }
    if let Some(seed) = args.seed {
        fit.seed = seed;
    }
    let lab_reference = match &args.lab_reference {
        Some(s) => s
            .parse::<LabReference>()
            .map_err(|e| anyhow::anyhow!("--lab-reference: {e}"))?,
        None => LabReference::LightWhite,
    };
    let eval = EvalOptions {
        lab_reference,
        two_bounce_pairs: args.pairs.unwrap_or(DEFAULT_TWO_BOUNCE_PAIRS),
        pair_seed: fit.seed,
        explicit_pairs: None,
        baselines: vec![
            Baseline::Rgb,
            Baseline::Pca,
            Baseline::PcaLightMatrix,
            Baseline::Full,
        ],
    };
    Ok(Settings {
        lights: args.lights.clone(),
        materials: args.materials.clone(),
        m,
        target_de,
        fit,
        grid,
        observer,
        eval,
        out,
    })
}

/// SHA-256 of every input: a file's bytes as given, or for bundled library data
/// `library:<name>` and the hash of the values the library gives on the fit's grid
/// (little-endian f64, spectrum after spectrum), which changes exactly when the data does.
fn input_hashes(specs: &[String], grid: &Grid, kind: SpectrumKind) -> Result<Vec<InputFile>> {
    use sharp_spectra::library;
    let mut out = Vec::with_capacity(specs.len());
    for spec in specs {
        let canonical = match kind {
            SpectrumKind::Illuminant => library::canonical_illuminant_name(spec),
            SpectrumKind::Reflectance => library::canonical_reflectance_set_name(spec),
        };
        let Some(name) = canonical else {
            let bytes =
                std::fs::read(spec).with_context(|| format!("{spec}: cannot read to hash it"))?;
            out.push(InputFile {
                path: spec.clone(),
                sha256: hex(&Sha256::digest(&bytes)),
            });
            continue;
        };
        let spectra = match kind {
            SpectrumKind::Illuminant => {
                vec![library::illuminant(name, grid).map_err(|e| anyhow::anyhow!("{e}"))?]
            }
            SpectrumKind::Reflectance => {
                library::reflectances(name, grid)
                    .map_err(|e| anyhow::anyhow!("{e}"))?
                    .spectra
            }
        };
        let mut h = Sha256::new();
        for s in &spectra {
            for v in &s.values {
                h.update(v.to_le_bytes());
            }
        }
        out.push(InputFile {
            path: format!("library:{name}"),
            sha256: hex(&h.finalize()),
        });
    }
    Ok(out)
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Runs `sharp fit`.
pub fn run(args: Args) -> Result<ExitCode> {
    let args = merge_config(args)?;
    let s = settings(&args)?;
    let started = Instant::now();

    let lights = load_lights(&s.lights, &s.grid)?;
    let materials = load_materials(&s.materials, &s.grid)?;

    let (outcome, errors_main, auto_report) = match s.m {
        MChoice::Fixed(m) => {
            let spin = Spinner::new(format!("fitting m = {m} ({})", s.fit.solver.name()));
            let outcome = fit_basis(&lights, &materials, m, &s.fit)
                .with_context(|| format!("fit at m = {m}"))?;
            spin.finish();
            (outcome, None, None)
        }
        MChoice::Auto => {
            let spin = Spinner::new(format!("choosing m for target {:.2} dE00", s.target_de));
            let auto = AutoMOptions {
                target_de: s.target_de,
                ..AutoMOptions::default()
            };
            let r = auto_m(
                &lights,
                &materials,
                &s.observer,
                &s.fit,
                &s.eval,
                &auto,
                |m, worst| {
                    spin.message(format!("m = {m}: worst p99 {worst:.3} dE00"));
                },
            )?;
            spin.finish();
            (r.outcome, Some(r.errors), Some(r.report))
        }
    };
    let m = outcome.basis.m();
    let mut notes = outcome.notes.clone();

    // The published baseline: Drew-Finlayson interval sharpening at the same m.
    let mut eval_opts = s.eval.clone();
    if s.fit.solver != Solver::DrewFinlayson {
        let spin = Spinner::new(format!("Drew-Finlayson baseline at m = {m}"));
        let df_opts = FitOptions {
            solver: Solver::DrewFinlayson,
            ..s.fit.clone()
        };
        match fit_basis(&lights, &materials, m, &df_opts) {
            Ok(df) => eval_opts.baselines.push(Baseline::Basis {
                name: "drew-finlayson".into(),
                basis: df.basis,
            }),
            Err(e) => notes.push(format!("drew-finlayson baseline not evaluated: {e}")),
        }
        spin.finish();
    }
    let spin = Spinner::new("evaluating (one and two bounces, baselines)");
    let mut per_light = evaluate(&outcome.basis, &lights, &materials, &s.observer, &eval_opts)?;
    spin.finish();
    if let Some(main) = errors_main {
        // auto_m evaluated without the Drew-Finlayson baseline; the sharp numbers agree.
        debug_assert_eq!(
            main.iter().map(|l| &l.sharp).collect::<Vec<_>>(),
            per_light.iter().map(|l| &l.sharp).collect::<Vec<_>>()
        );
    }
    let seconds = started.elapsed().as_secs_f64();

    let mut inputs = input_hashes(&s.lights, &s.grid, SpectrumKind::Illuminant)?;
    inputs.extend(input_hashes(
        &s.materials,
        &s.grid,
        SpectrumKind::Reflectance,
    )?);
    let report = FitReport {
        solver: outcome.solver.name().to_string(),
        m,
        cond_t: outcome.cond_t,
        bounces: s.fit.bounces,
        two_bounce_weight: s.fit.two_bounce_weight,
        lab_reference: s.eval.lab_reference.name().to_string(),
        observer: s.observer.name.clone(),
        per_light: std::mem::take(&mut per_light),
        lights: lights.names().iter().map(|n| n.to_string()).collect(),
        materials: materials.names().iter().map(|n| n.to_string()).collect(),
        cost: outcome.cost,
        seconds: args.record_timing.then_some(seconds),
        inputs,
        auto_m: auto_report,
        notes,
    };

    let pairs = two_bounce_pairs(materials.len(), s.eval.two_bounce_pairs, s.eval.pair_seed);
    let bundle_opts = BundleOptions {
        tool_version: format!("sharp {}", env!("CARGO_PKG_VERSION")),
        two_bounce_pairs: pairs,
        ..BundleOptions::default()
    };
    let bundle = Bundle::from_fit(
        &outcome.basis,
        &lights,
        &materials,
        &s.observer,
        report.clone(),
        &bundle_opts,
    )
    .context("building the bundle")?;
    bundle
        .write_atomic(&s.out)
        .with_context(|| format!("{}: writing the bundle", s.out.display()))?;

    let table = fit_summary(&report, &outcome, &s.out);
    if args.json {
        eprint!("{table}");
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{table}");
    }
    Ok(ExitCode::SUCCESS)
}

fn fit_summary(report: &FitReport, outcome: &FitOutcome, out: &Path) -> String {
    let mut s = error_table(&report.per_light, report.m);
    s.push_str(&format!(
        "m = {}, solver {}, cond(T) = {:.3}, cost = {:.4e}, bounces in objective: {}, lab: {}\n",
        report.m, report.solver, report.cond_t, outcome.cost, report.bounces, report.lab_reference
    ));
    if let Some(a) = &report.auto_m {
        s.push_str(&format!("m auto: {}\n", a.reason));
    }
    for n in &report.notes {
        s.push_str(&format!("note: {n}\n"));
    }
    s.push_str(&format!("wrote {}\n", out.display()));
    s
}

/// Arguments of `sharp bench fit`.
#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// Lights of the reduced-versus-direct comparison.
    #[arg(long, value_delimiter = ',', default_value = "D65")]
    pub lights: Vec<String>,
    /// Materials of every benchmark.
    #[arg(long, value_delimiter = ',', default_value = "munsell1269")]
    pub materials: Vec<String>,
    /// Smallest m of the comparison.
    #[arg(long, default_value_t = 4)]
    pub m_min: usize,
    /// Largest m of the comparison.
    #[arg(long, default_value_t = 9)]
    pub m_max: usize,
    /// Bounces in the objective of the comparison (the direct solver is slow with 2).
    #[arg(long, default_value_t = 1)]
    pub bounces: u8,
    /// Runs per measurement; the fastest is reported.
    #[arg(long, default_value_t = 1)]
    pub repeat: usize,
    /// Print the results as JSON.
    #[arg(long)]
    pub json: bool,
}

/// One row of the reduced-versus-direct comparison.
#[derive(Debug, Serialize)]
struct SolverTiming {
    m: usize,
    reduced_s: f64,
    direct_s: f64,
    ratio: f64,
    reduced_cost: f64,
    direct_cost: f64,
    relative_cost_difference: f64,
}

/// The results of `sharp bench fit`.
#[derive(Debug, Serialize)]
struct FitBench {
    lights: Vec<String>,
    materials: Vec<String>,
    bounces: u8,
    threads: usize,
    solvers: Vec<SolverTiming>,
    whole_fit: WholeFit,
}

/// The whole-fit measurement: 3 lights, Munsell 1269, two bounces, m = 8.
#[derive(Debug, Serialize)]
struct WholeFit {
    lights: Vec<String>,
    materials: String,
    m: usize,
    bounces: u8,
    solver: String,
    fit_s: f64,
    evaluate_s: f64,
    cond_t: f64,
    worst_p99: f64,
}

fn fastest<T>(repeat: usize, mut f: impl FnMut() -> Result<T>) -> Result<(f64, T)> {
    let mut best: Option<(f64, T)> = None;
    for _ in 0..repeat.max(1) {
        let t0 = Instant::now();
        let r = f()?;
        let dt = t0.elapsed().as_secs_f64();
        if best.as_ref().is_none_or(|b| dt < b.0) {
            best = Some((dt, r));
        }
    }
    Ok(best.expect("at least one run"))
}

/// Runs `sharp bench fit`.
pub fn run_bench(args: BenchArgs) -> Result<ExitCode> {
    if args.m_min < 1 || args.m_min > args.m_max {
        bail!(
            "--m-min {} / --m-max {}: empty range",
            args.m_min,
            args.m_max
        );
    }
    let grid = Grid::default();
    let observer = Observer::cie1931_2(&grid);
    let lights = load_lights(&args.lights, &grid)?;
    let materials = load_materials(&args.materials, &grid)?;
    let mut solvers = Vec::new();
    for m in args.m_min..=args.m_max {
        let spin = Spinner::new(format!("bench: reduced vs direct at m = {m}"));
        let base = FitOptions {
            bounces: args.bounces,
            ..FitOptions::default()
        };
        let (reduced_s, r) = fastest(args.repeat, || {
            Ok(fit_basis(
                &lights,
                &materials,
                m,
                &FitOptions {
                    solver: Solver::Reduced,
                    ..base.clone()
                },
            )?)
        })?;
        let (direct_s, d) = fastest(args.repeat, || {
            Ok(fit_basis(
                &lights,
                &materials,
                m,
                &FitOptions {
                    solver: Solver::Direct,
                    ..base.clone()
                },
            )?)
        })?;
        spin.finish();
        solvers.push(SolverTiming {
            m,
            reduced_s,
            direct_s,
            ratio: direct_s / reduced_s,
            reduced_cost: r.cost,
            direct_cost: d.cost,
            relative_cost_difference: (r.cost - d.cost).abs() / d.cost.abs().max(f64::MIN_POSITIVE),
        });
    }
    let whole_lights: Vec<String> = ["D65", "A", "F2"].iter().map(|s| s.to_string()).collect();
    let wl = load_lights(&whole_lights, &grid)?;
    let munsell = load_materials(&["munsell1269".to_string()], &grid)?;
    let spin = Spinner::new("bench: D65 + A + F2 x Munsell 1269, two bounces, m = 8");
    let opts = FitOptions {
        bounces: 2,
        ..FitOptions::default()
    };
    let (fit_s, outcome) = fastest(args.repeat, || Ok(fit_basis(&wl, &munsell, 8, &opts)?))?;
    let (evaluate_s, errors) = fastest(args.repeat, || {
        Ok(evaluate(
            &outcome.basis,
            &wl,
            &munsell,
            &observer,
            &EvalOptions::default(),
        )?)
    })?;
    spin.finish();
    let bench = FitBench {
        lights: args.lights.clone(),
        materials: args.materials.clone(),
        bounces: args.bounces,
        threads: rayon::current_num_threads(),
        solvers,
        whole_fit: WholeFit {
            lights: whole_lights,
            materials: "munsell1269".into(),
            m: 8,
            bounces: 2,
            solver: outcome.solver.name().into(),
            fit_s,
            evaluate_s,
            cond_t: outcome.cond_t,
            worst_p99: sharp_basis::evaluate::worst_p99(&errors),
        },
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&bench)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "reduced vs direct: lights {}, materials {}, {} bounce(s) in the objective, {} threads",
        bench.lights.join(","),
        bench.materials.join(","),
        bench.bounces,
        bench.threads
    );
    println!(
        "{:>3} {:>11} {:>11} {:>8} {:>14}",
        "m", "reduced s", "direct s", "ratio", "rel. cost diff"
    );
    for t in &bench.solvers {
        println!(
            "{:>3} {:>11.4} {:>11.4} {:>7.1}x {:>14.2e}",
            t.m, t.reduced_s, t.direct_s, t.ratio, t.relative_cost_difference
        );
    }
    let w = &bench.whole_fit;
    println!(
        "whole fit: {} x {} chips, two bounces, m = {} ({}): fit {:.3} s, evaluation {:.3} s, cond(T) {:.2}, worst p99 {:.3}",
        w.lights.join("+"),
        munsell.len(),
        w.m,
        w.solver,
        w.fit_s,
        w.evaluate_s,
        w.cond_t,
        w.worst_p99
    );
    Ok(ExitCode::SUCCESS)
}
