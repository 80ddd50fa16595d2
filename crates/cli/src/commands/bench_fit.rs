//! `sharp bench fit`: the reduced solver against the direct one at each m (same cost, time
//! ratio), and the time of a whole three-light, two-bounce fit.

use crate::commands::eval::{Spinner, load_lights, load_materials};
use anyhow::{Result, bail};
use serde::Serialize;
use sharp_basis::evaluate::{EvalOptions, evaluate};
use sharp_basis::{FitOptions, Solver, fit_basis};
use sharp_colour::Observer;
use sharp_spectra::Grid;
use std::process::ExitCode;
use std::time::Instant;

/// Arguments of `sharp bench fit`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  sharp bench fit --m-min 4 --m-max 9
  sharp bench fit --lights D65,A --materials colorchecker24 --json")]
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
        outln!("{}", serde_json::to_string_pretty(&bench)?);
        return Ok(ExitCode::SUCCESS);
    }
    outln!(
        "reduced vs direct: lights {}, materials {}, {} bounce(s) in the objective, {} threads",
        bench.lights.join(","),
        bench.materials.join(","),
        bench.bounces,
        bench.threads
    );
    outln!(
        "{:>3} {:>11} {:>11} {:>8} {:>14}",
        "m",
        "reduced s",
        "direct s",
        "ratio",
        "rel. cost diff"
    );
    for t in &bench.solvers {
        outln!(
            "{:>3} {:>11.4} {:>11.4} {:>7.1}x {:>14.2e}",
            t.m,
            t.reduced_s,
            t.direct_s,
            t.ratio,
            t.relative_cost_difference
        );
    }
    let w = &bench.whole_fit;
    outln!(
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
