//! Benchmarks of the sharpening solvers (issue 3, item 9):
//!
//! - `solve/{direct,reduced}/m`: one Levenberg-Marquardt solve from the same start (equal
//!   bands, least-squares scaled) on D65 + A + F2 x Munsell 1269, one bounce, m = 4..9; the
//!   reduced objective includes building its compressed blocks. The ratio direct / reduced
//!   is the speed-up of the reduction.
//!   `solve/dense/m` is the same solve with the previous explicit-Jacobian LM
//!   ([`refine_dense`]) on the reduced objective: the ratio dense / reduced is the speed-up of
//!   the relative-step normal equations.
//! - `fit/munsell1269_d65_a_f2_two_bounces_m8`: the whole default `fit_basis` (PCA with all
//!   second-bounce pairs, reduced objective, every start).
//! - `fit_vs_m/m`: the whole default `fit_basis` (nested m = 1..m, two bounces, all pairs)
//!   on D65 + A + F2 x Munsell 1269 for m = 4..12: the scaling with m (docs/SCALING.md).
//!
//! `cargo bench -p sharp-basis --bench sharpen`

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::DMatrix;
use sharp_basis::fit::objective_for;
use sharp_basis::sharpen::FitData;
use sharp_basis::sharpen::refine::{LmOptions, refine, refine_dense};
use sharp_basis::sharpen::starts::{box_directions, equal_bands, scale_columns};
use sharp_basis::signals::pca_signals;
use sharp_basis::{FitOptions, Solver, fit_basis, pca_basis};
use sharp_spectra::{Grid, SpectrumKind, SpectrumSet, library};
use std::hint::black_box;

fn scene() -> (SpectrumSet, SpectrumSet) {
    let grid = Grid::default();
    let mut lights = SpectrumSet::new(grid, SpectrumKind::Illuminant);
    for name in ["D65", "A", "F2"] {
        let mut l = library::illuminant(name, &grid).expect("bundled light");
        // equal luminance, as fit_basis does by default (keeps the lights comparable)
        let mean: f64 = l.values.iter().sum::<f64>() / l.values.len() as f64;
        l.values.iter_mut().for_each(|v| *v /= mean);
        lights.spectra.push(l);
    }
    (
        lights,
        library::reflectances("munsell1269", &grid).expect("bundled Munsell"),
    )
}

fn matrix(set: &SpectrumSet) -> DMatrix<f64> {
    DMatrix::from_fn(set.grid.len(), set.len(), |r, c| set.spectra[c].values[r])
}

fn solve(c: &mut Criterion) {
    let (lights, materials) = scene();
    let (e, s) = (matrix(&lights), matrix(&materials));
    let mut group = c.benchmark_group("solve");
    group.sample_size(10);
    for m in 4..=9 {
        let (q, _) = pca_basis(&pca_signals(&e, &s, None, 0.0), m).unwrap();
        let data = FitData {
            q: &q,
            lights: &e,
            materials: &s,
            pairs: None,
            two_bounce_weight: 0.0,
            max_cond: 100.0,
            spectral_weight: None,
        };
        let start = {
            let obj = objective_for(&data, Solver::Reduced);
            scale_columns(&obj, &box_directions(&q, &equal_bands(q.nrows(), m))).unwrap()
        };
        let opts = LmOptions::default();
        for solver in [Solver::Direct, Solver::Reduced] {
            group.bench_with_input(BenchmarkId::new(solver.name(), m), &m, |b, _| {
                b.iter(|| {
                    let obj = objective_for(&data, solver);
                    black_box(refine(&obj, &start, &opts).unwrap().1.total)
                })
            });
        }
        group.bench_with_input(BenchmarkId::new("dense", m), &m, |b, _| {
            b.iter(|| {
                let obj = objective_for(&data, Solver::Reduced);
                black_box(refine_dense(&obj, &start, &opts).unwrap().1.total)
            })
        });
    }
    group.finish();
}

fn whole_fit(c: &mut Criterion) {
    let (lights, materials) = scene();
    let mut group = c.benchmark_group("fit");
    group.sample_size(10);
    group.bench_function("munsell1269_d65_a_f2_two_bounces_m8", |b| {
        b.iter(|| {
            black_box(
                fit_basis(&lights, &materials, 8, &FitOptions::default())
                    .unwrap()
                    .cost,
            )
        })
    });
    group.finish();
}

fn fit_vs_m(c: &mut Criterion) {
    let grid = Grid::default();
    let lights = SpectrumSet {
        grid,
        kind: SpectrumKind::Illuminant,
        spectra: ["D65", "A", "F2"]
            .iter()
            .map(|n| library::illuminant(n, &grid).expect("bundled light"))
            .collect(),
    };
    let materials = library::reflectances("munsell1269", &grid).expect("bundled Munsell");
    let mut group = c.benchmark_group("fit_vs_m");
    group.sample_size(10);
    for m in [4, 6, 8, 10, 12] {
        group.bench_with_input(BenchmarkId::from_parameter(m), &m, |b, &m| {
            b.iter(|| {
                black_box(
                    fit_basis(&lights, &materials, m, &FitOptions::default())
                        .unwrap()
                        .cost,
                )
            })
        });
    }
    group.finish();
}

criterion_group!(benches, solve, whole_fit, fit_vs_m);
criterion_main!(benches);
