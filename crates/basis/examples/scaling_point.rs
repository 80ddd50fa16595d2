//! One point of the scaling study (`scripts/scaling.py` runs many, each in its own process so
//! that its peak memory can be read with `/usr/bin/time -v`): fit `--m` coefficients to
//! `--lights` library lights x `--materials` materials (the Munsell 1269 set replicated with
//! seeded multiplicative noise), and print one JSON line with the stage timings.
//!
//! `cargo run --release -p sharp-basis --example scaling_point -- --materials 10000 --lights 3 --m 6`
//!
//! Stages, timed separately on the same data the fit uses (the fit repeats its own first
//! steps, so `solve` is the fit's total minus those):
//! - `materials_svd`: the column compression (Householder QR) of the n x q material matrix,
//!   the only step that touches every material;
//! - `signals`: building the compact PCA signal matrix (one and second bounces);
//! - `pca_svd`: the SVD of that matrix;
//! - `solve`: the rest of `fit_basis` (nested objectives, starts, Levenberg-Marquardt);
//! - `evaluate`: CIEDE2000 of every light x material and 20,000 two-bounce pairs, beside the
//!   RGB and PCA baselines (what `sharp fit` reports).

use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sharp_basis::evaluate::{Baseline, EvalOptions, evaluate};
use sharp_basis::pca::{compress_columns, pca_basis};
use sharp_basis::signals::{SecondBouncePairs, light_scales, pca_signals};
use sharp_basis::{FitOptions, fit_basis};
use sharp_colour::Observer;
use sharp_spectra::{Grid, SampledSpectrum, SpectrumKind, SpectrumSet, library};
use std::time::Instant;

const LIGHTS: [&str; 10] = [
    "D65", "A", "F2", "F11", "LED-B1", "FL3.8", "LED-RGB1", "F7", "HP1", "D50",
];

fn arg(args: &[String], name: &str, default: usize) -> usize {
    args.iter()
        .position(|a| a == name)
        .map(|i| {
            args[i + 1]
                .parse()
                .unwrap_or_else(|_| panic!("{name}: expected a number"))
        })
        .unwrap_or(default)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let q = arg(&args, "--materials", 1269);
    let p = arg(&args, "--lights", 3).clamp(1, LIGHTS.len());
    let m = arg(&args, "--m", 6);
    let bounces = arg(&args, "--bounces", 2) as u8;
    let eval = arg(&args, "--evaluate", 1) == 1;
    let grid = Grid::default();

    let lights = SpectrumSet {
        grid,
        kind: SpectrumKind::Illuminant,
        spectra: LIGHTS[..p]
            .iter()
            .map(|n| library::illuminant(n, &grid).expect("library light"))
            .collect(),
    };
    let munsell = library::reflectances("munsell1269", &grid).expect("munsell1269");
    // Replicas: each value times (1 + 0.05 u), u uniform in [-1, 1], clamped to [0, 1];
    // the first 1269 are the chips themselves.
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let spectra: Vec<SampledSpectrum> = (0..q)
        .map(|j| {
            let base = &munsell.spectra[j % munsell.len()];
            let values = if j < munsell.len() {
                base.values.clone()
            } else {
                base.values
                    .iter()
                    .map(|v| (v * (1.0 + 0.05 * rng.random_range(-1.0..1.0))).clamp(0.0, 1.0))
                    .collect()
            };
            SampledSpectrum::new(format!("{} #{j}", base.name), grid, values)
        })
        .collect();
    let materials = SpectrumSet {
        grid,
        kind: SpectrumKind::Reflectance,
        spectra,
    };
    let opts = FitOptions {
        bounces,
        ..FitOptions::default()
    };

    // The stages the fit starts with, timed on their own.
    let n = grid.len();
    let mut e = DMatrix::from_fn(n, p, |r, c| lights.spectra[c].values[r]);
    let s = DMatrix::from_fn(n, q, |r, c| materials.spectra[c].values[r]);
    let names: Vec<String> = lights.spectra.iter().map(|l| l.name.clone()).collect();
    let y_bar = Observer::cie1931_2(&grid).y_bar;
    for (c, k) in light_scales(&e, &names, opts.light_weighting, &y_bar)
        .unwrap()
        .iter()
        .enumerate()
    {
        e.column_mut(c).scale_mut(*k);
    }
    let t0 = Instant::now();
    let l = compress_columns(&s);
    let materials_svd = t0.elapsed().as_secs_f64();
    assert_eq!(l.nrows(), n);
    let t0 = Instant::now();
    let pairs = (bounces == 2).then_some(SecondBouncePairs::All);
    let signals = pca_signals(&e, &s, pairs.as_ref(), opts.two_bounce_weight);
    let signals_s = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let _ = pca_basis(&signals, m).expect("PCA");
    let pca_svd = t0.elapsed().as_secs_f64();

    let t0 = Instant::now();
    let fit = fit_basis(&lights, &materials, m, &opts).expect("fit");
    let fit_total = t0.elapsed().as_secs_f64();
    let solve = (fit_total - materials_svd - signals_s - pca_svd).max(0.0);

    let mut evaluate_s = 0.0;
    let mut worst_p99 = f64::NAN;
    if eval {
        let observer = Observer::cie1931_2(&grid);
        let eopts = EvalOptions {
            baselines: vec![Baseline::Rgb, Baseline::Pca],
            ..EvalOptions::default()
        };
        let t0 = Instant::now();
        let errors =
            evaluate(&fit.basis, &lights, &materials, &observer, &eopts).expect("evaluate");
        evaluate_s = t0.elapsed().as_secs_f64();
        worst_p99 = errors
            .iter()
            .map(|l| l.sharp.one_bounce.p99)
            .fold(0.0, f64::max);
    }
    println!(
        "{{\"materials\": {q}, \"lights\": {p}, \"m\": {m}, \"bounces\": {bounces}, \"materials_svd_s\": {materials_svd:.6}, \
         \"signals_s\": {signals_s:.6}, \"pca_svd_s\": {pca_svd:.6}, \"solve_s\": {solve:.6}, \"fit_s\": {fit_total:.6}, \
         \"evaluate_s\": {evaluate_s:.6}, \"cond_t\": {:.4}, \"worst_one_bounce_p99\": {worst_p99:.4}}}",
        fit.cond_t
    );
}
