//! Measure the sharpening solvers on D65 / A / F2 x Munsell 1269 (fit time, cost, cond(T),
//! one- and two-bounce CIEDE2000 with Lab relative to each light's white).
//!
//! `cargo run --release -p sharp-basis --example solver_measure -- [--w2 0.25] [--m 6,8]`
//!
//! Data: the bundled library (`sharp_spectra::library`) on 400:700:5, or `--data DIR` with
//! `lights.csv` (61 rows x 3 columns D65, A, F2) and `munsell.csv` (61 rows x q).

use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sharp_basis::{FitOptions, Solver, fit_basis};
use sharp_colour::{Observer, delta_e_2000, xyz_to_lab};
use sharp_spectra::{Grid, SampledSpectrum, SpectrumKind, SpectrumSet};
use std::time::Instant;

fn load_csv(path: &str) -> DMatrix<f64> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let rows: Vec<Vec<f64>> = text
        .lines()
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    DMatrix::from_fn(rows.len(), rows[0].len(), |r, c| rows[r][c])
}

fn to_set(x: &DMatrix<f64>, grid: Grid, kind: SpectrumKind, names: &[String]) -> SpectrumSet {
    SpectrumSet {
        grid,
        kind,
        spectra: x
            .column_iter()
            .zip(names)
            .map(|(c, n)| SampledSpectrum::new(n.clone(), grid, c.iter().copied().collect()))
            .collect(),
    }
}

fn stats(mut v: Vec<f64>) -> (f64, f64, f64) {
    v.sort_by(f64::total_cmp);
    let q = |p: f64| {
        let x = p * (v.len() - 1) as f64;
        let (i, f) = (x.floor() as usize, x - x.floor());
        if i + 1 < v.len() {
            v[i] * (1.0 - f) + v[i + 1] * f
        } else {
            v[i]
        }
    };
    (q(0.5), q(0.99), *v.last().unwrap())
}

/// dE00 one bounce (all materials) and two bounces (20,000 seeded pairs) under one light.
fn errors(
    basis: &sharp_basis::SharpBasis,
    obs: &Observer,
    e: &[f64],
    s: &DMatrix<f64>,
) -> ((f64, f64, f64), (f64, f64, f64)) {
    let white = obs.signal_to_xyz(e, e);
    let ec = basis.project(e);
    let sc: Vec<DVector<f64>> = s.column_iter().map(|c| &basis.pinv * c).collect();
    let lab = |signal: &[f64]| xyz_to_lab(obs.signal_to_xyz(signal, e), white);
    let one: Vec<f64> = (0..s.ncols())
        .map(|j| {
            let exact: Vec<f64> = e
                .iter()
                .zip(s.column(j).iter())
                .map(|(a, b)| a * b)
                .collect();
            let sharp = basis.reconstruct(&ec.component_mul(&sc[j]));
            delta_e_2000(lab(&exact), lab(sharp.as_slice()))
        })
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(12345);
    let two: Vec<f64> = (0..20000)
        .map(|_| {
            let (j, k) = (
                rng.random_range(0..s.ncols()),
                rng.random_range(0..s.ncols()),
            );
            let exact: Vec<f64> = (0..e.len()).map(|i| e[i] * s[(i, j)] * s[(i, k)]).collect();
            let sharp = basis.reconstruct(&ec.component_mul(&sc[j]).component_mul(&sc[k]));
            delta_e_2000(lab(&exact), lab(sharp.as_slice()))
        })
        .collect();
    (stats(one), stats(two))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let get = |flag: &str, default: &str| {
        args.iter()
            .position(|a| a == flag)
            .map(|i| args[i + 1].clone())
            .unwrap_or(default.to_string())
    };
    let w2s: Vec<f64> = get("--w2", "0.25")
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let ms: Vec<usize> = get("--m", "6,8")
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let solver: Solver = get("--solver", "reduced").parse().unwrap();
    let bounces: u8 = get("--bounces", "2").parse().unwrap();
    let max_cond: f64 = get("--max-cond", "100").parse().unwrap();
    let scenes = get("--scenes", "D65,A,F2,joint");
    let spectral = match get("--spectral", "default").as_str() {
        "observer" => sharp_basis::SpectralWeighting::Observer,
        "uniform" => sharp_basis::SpectralWeighting::Uniform,
        _ => FitOptions::default().spectral_weighting,
    };
    let dir = get("--data", "library");
    let grid = Grid::new(400.0, 700.0, 5.0).unwrap();
    let obs = Observer::cie1931_2(&grid);
    let (l, s) = if dir == "library" {
        let l: Vec<Vec<f64>> = ["D65", "A", "F2"]
            .iter()
            .map(|n| sharp_spectra::library::illuminant(n, &grid).unwrap().values)
            .collect();
        let mats = sharp_spectra::library::reflectances("munsell1269", &grid).unwrap();
        (
            DMatrix::from_fn(grid.len(), 3, |r, c| l[c][r]),
            DMatrix::from_fn(grid.len(), mats.len(), |r, c| mats.spectra[c].values[r]),
        )
    } else {
        (
            load_csv(&format!("{dir}/lights.csv")),
            load_csv(&format!("{dir}/munsell.csv")),
        )
    };
    let lnames: Vec<String> = ["D65", "A", "F2"].iter().map(|s| s.to_string()).collect();
    let snames: Vec<String> = (0..s.ncols()).map(|i| format!("m{i}")).collect();
    let mats = to_set(&s, grid, SpectrumKind::Reflectance, &snames);
    for scene in scenes.split(',') {
        let cols: Vec<usize> = match scene {
            "D65" => vec![0],
            "A" => vec![1],
            "F2" => vec![2],
            _ => vec![0, 1, 2],
        };
        let lx = DMatrix::from_columns(&cols.iter().map(|&c| l.column(c)).collect::<Vec<_>>());
        let ln: Vec<String> = cols.iter().map(|&c| lnames[c].clone()).collect();
        let lights = to_set(&lx, grid, SpectrumKind::Illuminant, &ln);
        for &m in &ms {
            for &w2 in &w2s {
                let opts = FitOptions {
                    solver,
                    bounces,
                    two_bounce_weight: w2,
                    max_cond,
                    spectral_weighting: spectral,
                    ..FitOptions::default()
                };
                let t0 = Instant::now();
                let out = match fit_basis(&lights, &mats, m, &opts) {
                    Ok(o) => o,
                    Err(e) => {
                        println!("{scene} m={m} w2={w2}: ERROR {e}");
                        continue;
                    }
                };
                let secs = t0.elapsed().as_secs_f64();
                print!(
                    "{scene:5} m={m} w2={w2:<5} {:>6.3}s cond={:7.2} cost1={:.3e} cost2={:.3e} |",
                    secs, out.cond_t, out.cost_one_bounce, out.cost_two_bounce
                );
                for (k, &c) in cols
                    .iter()
                    .enumerate()
                    .filter(|_| !args.iter().any(|a| a == "--no-eval"))
                {
                    let (one, two) = errors(&out.basis, &obs, l.column(c).as_slice(), &s);
                    print!(
                        " {}: 1b {:.2}/{:.2}/{:.2} 2b {:.2}/{:.2}/{:.2} |",
                        ln[k], one.0, one.1, one.2, two.0, two.1, two.2
                    );
                }
                println!("  [{}]", out.notes.join("; "));
            }
        }
    }
}
