//! Fits against m in one run: the nested chain of [`NestedFitter`] (what `fit_basis(m)` runs
//! for every m), printing one JSON line per m with the cost, cond(T), the time of that step
//! and the cumulative time (= the time of `fit_basis` at that m, after data preparation),
//! and the sharp basis' one- and two-bounce p99 dE00 per light, in-sample and on held-out
//! material sets.
//!
//! `cargo run --release -p sharp-basis --example fit_curve -- --m 4..16 [--no-nest]
//!  [--lights D65,A,F2] [--materials munsell1269] [--held-out cie224-r99,colorchecker24]
//!  [--perceptual] [--no-eval] [--screen 12] [--keep 3]`

use sharp_basis::evaluate::{EvalOptions, evaluate};
use sharp_basis::fit::{FitObjective, NestedFitter};
use sharp_basis::{FitOptions, LightErrors};
use sharp_colour::Observer;
use sharp_spectra::{Grid, SpectrumKind, SpectrumSet, library};
use std::time::Instant;

fn value<'a>(args: &'a [String], name: &str) -> Option<&'a str> {
    args.iter()
        .position(|a| a == name)
        .map(|i| args[i + 1].as_str())
}

fn p99s(errors: &[LightErrors]) -> String {
    errors
        .iter()
        .map(|l| {
            format!(
                "\"{}\": [{:.4}, {:.4}]",
                l.light,
                l.sharp.one_bounce.p99,
                l.sharp.two_bounce.map_or(f64::NAN, |s| s.p99)
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let grid = Grid::default();
    let range = value(&args, "--m").unwrap_or("4..12");
    let (lo, hi) = range.split_once("..").expect("--m a..b");
    let (lo, hi): (usize, usize) = (lo.parse().unwrap(), hi.parse().unwrap());
    let lights = SpectrumSet {
        grid,
        kind: SpectrumKind::Illuminant,
        spectra: value(&args, "--lights")
            .unwrap_or("D65,A,F2")
            .split(',')
            .map(|n| library::illuminant(n, &grid).expect("library light"))
            .collect(),
    };
    let materials =
        library::reflectances(value(&args, "--materials").unwrap_or("munsell1269"), &grid)
            .expect("library materials");
    let held: Vec<(String, SpectrumSet)> = value(&args, "--held-out")
        .map(|v| {
            v.split(',')
                .map(|n| {
                    (
                        n.to_string(),
                        library::reflectances(n, &grid).expect("library materials"),
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    let mut opts = FitOptions {
        nested: !args.iter().any(|a| a == "--no-nest"),
        ..FitOptions::default()
    };
    if args.iter().any(|a| a == "--perceptual") {
        opts.objective = FitObjective::Perceptual;
    }
    if let Some(v) = value(&args, "--screen") {
        opts.screen_jacobians = v.parse().unwrap();
    }
    if let Some(v) = value(&args, "--keep") {
        opts.keep_starts = v.parse().unwrap();
    }
    let eval = !args.iter().any(|a| a == "--no-eval");
    let observer = Observer::cie1931_2(&grid);
    let eopts = EvalOptions {
        baselines: vec![],
        ..EvalOptions::default()
    };
    let t0 = Instant::now();
    let mut fitter = NestedFitter::new(&lights, &materials, hi, &opts).expect("prepare");
    let prep = t0.elapsed().as_secs_f64();
    let mut cumulative = prep;
    for m in lo..=hi {
        let t1 = Instant::now();
        let fit = fitter.fit(m);
        let step = t1.elapsed().as_secs_f64();
        cumulative = if opts.nested {
            cumulative + step
        } else {
            prep + step
        };
        let fit = match fit {
            Ok(f) => f,
            Err(e) => {
                println!("{{\"m\": {m}, \"error\": \"{e}\"}}");
                continue;
            }
        };
        let mut line = format!(
            "{{\"m\": {m}, \"cost\": {:.9e}, \"cost_one\": {:.6e}, \"cost_two\": {:.6e}, \"cond\": {:.3}, \"step_s\": {step:.4}, \"fit_s\": {cumulative:.4}",
            fit.cost, fit.cost_one_bounce, fit.cost_two_bounce, fit.cond_t
        );
        if eval {
            let e = evaluate(&fit.basis, &lights, &materials, &observer, &eopts).expect("eval");
            line += &format!(", \"in_sample\": {{{}}}", p99s(&e));
            for (name, set) in &held {
                let e = evaluate(&fit.basis, &lights, set, &observer, &eopts).expect("eval");
                line += &format!(", \"{name}\": {{{}}}", p99s(&e));
            }
        }
        println!("{line}}}");
    }
}
