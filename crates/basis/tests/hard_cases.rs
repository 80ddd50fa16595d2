//! Hard cases for `fit_basis`: spiky and line lights, extreme materials, degenerate sets, and
//! the invariants every fit must keep (cond(T) bounded, nothing non-finite, independence of
//! light scale, material order and thread count).
//!
//! Every error bound is measured against a brute-force reference computed here, independently
//! of `sharp_basis::evaluate`: the exact colour of light E on material S is the CIE 1931 XYZ
//! of the n-sample product E .* S (white = E itself, Y = 100), the sharp colour is that of
//! Q~ (e~ .* s~) with e~ = pinv(Q~) E, s~ = pinv(Q~) S, and the difference is CIEDE2000 in Lab
//! relative to the light's white. The bounds are the measured values (printed with
//! `--nocapture`) rounded up by about 25 %, so they catch regressions, not rounding.

use nalgebra::DVector;
use sharp_basis::{FitError, FitOptions, FitOutcome, fit_basis};
use sharp_colour::{Observer, delta_e_2000, xyz_to_lab};
use sharp_spectra::ingest::{IngestOptions, read_path};
use sharp_spectra::resample::{ResampleOptions, to_grid};
use sharp_spectra::{Grid, SampledSpectrum, SpectrumKind, SpectrumSet};
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Every spectrum of a bundled (or test) file, resampled onto `grid`.
fn load(path: &Path, kind: SpectrumKind, grid: &Grid) -> Vec<SampledSpectrum> {
    let got = read_path(path, &IngestOptions::for_kind(kind))
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    got.spectra
        .iter()
        .map(|t| {
            to_grid(t, grid, &ResampleOptions::default())
                .unwrap_or_else(|e| panic!("{e}"))
                .0
        })
        .collect()
}

fn light(name: &str, grid: &Grid) -> SampledSpectrum {
    let path = repo().join(format!("spectra/illuminants/{name}.csv"));
    load(&path, SpectrumKind::Illuminant, grid).remove(0)
}

fn lights(names: &[&str], grid: &Grid) -> SpectrumSet {
    SpectrumSet {
        grid: *grid,
        kind: SpectrumKind::Illuminant,
        spectra: names.iter().map(|n| light(n, grid)).collect(),
    }
}

fn reflectances(file: &str, grid: &Grid) -> SpectrumSet {
    let path = repo().join(format!("spectra/reflectances/{file}"));
    SpectrumSet {
        grid: *grid,
        kind: SpectrumKind::Reflectance,
        spectra: load(&path, SpectrumKind::Reflectance, grid),
    }
}

fn set(kind: SpectrumKind, grid: &Grid, spectra: Vec<SampledSpectrum>) -> SpectrumSet {
    SpectrumSet {
        grid: *grid,
        kind,
        spectra,
    }
}

/// One-bounce fit (fast) unless a test asks otherwise.
fn one_bounce() -> FitOptions {
    FitOptions {
        bounces: 1,
        ..FitOptions::default()
    }
}

/// CIEDE2000 of every light x material pair, brute force (see the module docs).
fn delta_es(fit: &FitOutcome, lights: &SpectrumSet, materials: &SpectrumSet) -> Vec<f64> {
    let obs = Observer::cie1931_2(&lights.grid);
    let b = &fit.basis;
    let mut out = Vec::new();
    for e in &lights.spectra {
        let white = obs.signal_to_xyz(&e.values, &e.values);
        let ec = b.pinv.clone() * DVector::from_column_slice(&e.values);
        for s in &materials.spectra {
            let exact: Vec<f64> = e.values.iter().zip(&s.values).map(|(a, b)| a * b).collect();
            let sc = b.pinv.clone() * DVector::from_column_slice(&s.values);
            let sharp: Vec<f64> = (b.basis.clone() * ec.component_mul(&sc))
                .iter()
                .copied()
                .collect();
            let lab_exact = xyz_to_lab(obs.signal_to_xyz(&exact, &e.values), white);
            let lab_sharp = xyz_to_lab(obs.signal_to_xyz(&sharp, &e.values), white);
            out.push(delta_e_2000(lab_exact, lab_sharp));
        }
    }
    out
}

struct Stats {
    p99: f64,
    max: f64,
}

fn stats(mut v: Vec<f64>) -> Stats {
    assert!(!v.is_empty());
    assert!(v.iter().all(|x| x.is_finite()), "non-finite dE00");
    v.sort_by(f64::total_cmp);
    let p99 = v[((v.len() as f64 - 1.0) * 0.99).round() as usize];
    Stats {
        p99,
        max: *v.last().unwrap(),
    }
}

/// Every number a fit hands on is finite, and cond(T) is reported and within the bound.
fn assert_sane(fit: &FitOutcome, opts: &FitOptions) {
    let b = &fit.basis;
    for (what, m) in [
        ("Q", &b.q),
        ("T", &b.t),
        ("Q T", &b.basis),
        ("pinv", &b.pinv),
    ] {
        assert!(
            m.iter().all(|v| v.is_finite()),
            "{what} has a non-finite entry"
        );
    }
    assert!(
        fit.cond_t.is_finite() && fit.cond_t >= 1.0,
        "cond(T) = {}",
        fit.cond_t
    );
    assert!(
        fit.cond_t <= opts.max_cond * 1.05,
        "cond(T) = {} above the bound {}",
        fit.cond_t,
        opts.max_cond
    );
    // cond(T) as reported is the 2-norm condition number of the T actually returned.
    let sv = b.t.clone().svd(false, false).singular_values;
    let cond = sv.max() / sv.min();
    assert!(
        (cond - fit.cond_t).abs() <= 1e-6 * cond,
        "reported cond(T) {} but T has {cond}",
        fit.cond_t
    );
    assert!(fit.cost.is_finite() && fit.cost >= 0.0);
    assert!(fit.singular_values.iter().all(|v| v.is_finite()));
}

/// Fits, checks sanity, measures, prints and returns (p99, max) dE00.
fn fit_and_measure(
    label: &str,
    l: &SpectrumSet,
    s: &SpectrumSet,
    m: usize,
    opts: &FitOptions,
) -> (FitOutcome, Stats) {
    let fit = fit_basis(l, s, m, opts).unwrap_or_else(|e| panic!("{label}: {e}"));
    assert_sane(&fit, opts);
    let st = stats(delta_es(&fit, l, s));
    println!(
        "{label}: m = {m}, cond(T) = {:.2}, p99 dE00 = {:.4}, max = {:.4}",
        fit.cond_t, st.p99, st.max
    );
    (fit, st)
}

// ---------------------------------------------------------------------------------------
// Spiky and narrow lights
// ---------------------------------------------------------------------------------------

#[test]
fn fluorescent_and_led_lights_fit_with_bounded_error() {
    let grid = Grid::default();
    let cc = reflectances("colorchecker24.csv", &grid);
    // (lights, m, bound on max dE00). Measured max (one bounce, m = 6) with two versions
    // of the default solver: F2 0.84 / 1.10, F10 0.52 / 0.66, F11 1.00 / 1.26, LED-RGB1
    // 1.07 / 0.36; three FL3 lamps together need m = 12 (0.64 / 0.87; at m = 6 they reach
    // 15, which is the PCA truncation itself: see the projection test below). Bounds: the
    // worse of the two plus about 30 %.
    let cases: [(&[&str], usize, f64); 5] = [
        (&["F2"], 6, 1.45),
        (&["F10"], 6, 0.9),
        (&["F11"], 6, 1.65),
        (&["FL3.1", "FL3.8", "FL3.15"], 12, 1.15),
        (&["LED-RGB1"], 6, 1.4),
    ];
    let mut over = Vec::new();
    for (names, m, bound) in cases {
        let l = lights(names, &grid);
        let (_, st) = fit_and_measure(&names.join("+"), &l, &cc, m, &one_bounce());
        if st.max > bound {
            over.push(format!("{names:?}: max dE00 {} above {bound}", st.max));
        }
    }
    assert!(over.is_empty(), "{over:?}");
}

#[test]
fn a_laser_line_alone_has_rank_one_and_m_above_it_is_a_clear_error() {
    let grid = Grid::default();
    let laser = load(
        &repo().join("tests/data/ingest/good/laser_532nm_0.1nm.csv"),
        SpectrumKind::Illuminant,
        &grid,
    )
    .remove(0);
    // All of the line's energy lands in the 530 nm bin: every colour signal is a multiple of
    // one unit vector, so the signals have rank 1.
    let nonzero: Vec<usize> = (0..grid.len())
        .filter(|&i| laser.values[i] != 0.0)
        .collect();
    assert_eq!(nonzero, vec![grid.index_of(530.0).unwrap()]);
    let l = set(SpectrumKind::Illuminant, &grid, vec![laser]);
    let cc = reflectances("colorchecker24.csv", &grid);
    match fit_basis(&l, &cc, 3, &one_bounce()) {
        Err(FitError::MAboveRank { m: 3, rank: 1 }) => {}
        other => panic!("expected MAboveRank {{ m: 3, rank: 1 }}, got {other:?}"),
    }
    let msg = FitError::MAboveRank { m: 3, rank: 1 }.to_string();
    assert!(msg.contains("m = 3") && msg.contains("rank 1"), "{msg}");
    // m = 1 is what the data supports, and represents it exactly: a monochromatic light's
    // colours differ only in luminance, which one coefficient carries.
    let (_, st) = fit_and_measure("laser alone", &l, &cc, 1, &one_bounce());
    assert!(st.max < 1e-6, "laser alone, m = 1: max dE00 {}", st.max);
}

#[test]
fn a_laser_beside_a_broadband_light_is_represented() {
    let grid = Grid::default();
    let laser = load(
        &repo().join("tests/data/ingest/good/laser_532nm_0.1nm.csv"),
        SpectrumKind::Illuminant,
        &grid,
    )
    .remove(0);
    let l = set(
        SpectrumKind::Illuminant,
        &grid,
        vec![light("D65", &grid), laser],
    );
    let cc = reflectances("colorchecker24.csv", &grid);
    let (fit, _) = fit_and_measure("D65 + laser 532", &l, &cc, 6, &one_bounce());
    // Per light: under the laser every material has the laser's chromaticity; only L* can be
    // wrong. Measured per-light maxima are printed by `fit_and_measure` for the pair.
    let only_laser = set(SpectrumKind::Illuminant, &grid, vec![l.spectra[1].clone()]);
    let st = stats(delta_es(&fit, &only_laser, &cc));
    println!("  under the laser alone: max dE00 = {:.4}", st.max);
    // Measured 0.016 / 0.031 (two solver versions).
    assert!(st.max < 0.08, "laser: max dE00 {}", st.max);
    let only_d65 = set(SpectrumKind::Illuminant, &grid, vec![l.spectra[0].clone()]);
    let st = stats(delta_es(&fit, &only_d65, &cc));
    println!("  under D65: max dE00 = {:.4}", st.max);
    // Measured 1.99 / 1.82 (D65 shares 6 vectors with a line).
    assert!(st.max < 2.5, "D65 beside a laser: max dE00 {}", st.max);
}

#[test]
fn mercury_lines_at_a_tenth_of_a_nanometre_come_in_through_ingest_and_fit() {
    let grid = Grid::default();
    let path = repo().join("tests/data/ingest/good/hg_lines_0.1nm.csv");
    let hg = load(&path, SpectrumKind::Illuminant, &grid).remove(0);
    // Energy over 400-700 nm is kept: the fixture's analytic line area sum is 1.30397209880325
    // (tests/data/ingest/README.md, line_energies.csv).
    let energy = hg.integral();
    assert!(
        (energy - 1.303_972_098_8).abs() < 1e-6,
        "Hg energy {energy}"
    );
    let l = set(SpectrumKind::Illuminant, &grid, vec![hg]);
    let cc = reflectances("colorchecker24.csv", &grid);
    // Four lines inside 400-700 nm fall in 4 bins (404.66 -> 405, 435.83 -> 435, 546.07 -> 545,
    // 576.96 and 579.07 -> 575, 580): rank = number of non-zero bins.
    let nonzero = l.spectra[0].values.iter().filter(|&&v| v > 1e-9).count();
    let fit = fit_basis(&l, &cc, 3, &one_bounce()).expect("Hg fit at m = 3");
    assert_eq!(
        fit.rank, nonzero,
        "rank of line-light signals = number of lit bins"
    );
    let (_, st) = fit_and_measure("Hg lines", &l, &cc, 3, &one_bounce());
    // Measured 4.89 / 3.17 at m = 3 (five lit bins, three vectors).
    assert!(st.max < 6.0, "Hg lines: max dE00 {}", st.max);
}

// ---------------------------------------------------------------------------------------
// Extreme materials
// ---------------------------------------------------------------------------------------

fn scaled(s: &SampledSpectrum, k: f64, name: &str) -> SampledSpectrum {
    SampledSpectrum::new(name, s.grid, s.values.iter().map(|v| v * k).collect())
}

#[test]
fn near_black_materials_below_half_a_percent() {
    let grid = Grid::default();
    let cc = reflectances("colorchecker24.csv", &grid);
    let dark: Vec<SampledSpectrum> = cc
        .spectra
        .iter()
        .map(|s| scaled(s, 0.0049 / s.max(), &format!("dark {}", s.name)))
        .collect();
    assert!(dark.iter().all(|s| s.max() < 0.005));
    let s = set(SpectrumKind::Reflectance, &grid, dark);
    let l = lights(&["D65", "A", "F11"], &grid);
    let (_, st) = fit_and_measure("near-black", &l, &s, 6, &one_bounce());
    // L* of these is about 2-4; CIEDE2000 at such lightness is small in absolute terms.
    // Measured 1.31 / 1.28 (m = 6, three lights).
    assert!(st.max < 1.65, "near-black max dE00 {}", st.max);
}

#[test]
fn near_perfect_white_and_mixed_with_normal_materials() {
    let grid = Grid::default();
    let n = grid.len();
    let whites: Vec<SampledSpectrum> = (0..5)
        .map(|k| {
            SampledSpectrum::new(
                format!("white {k}"),
                grid,
                (0..n)
                    .map(|i| 0.999 - 0.002 * ((i + k) % 3) as f64)
                    .collect(),
            )
        })
        .collect();
    let mut all = reflectances("colorchecker24.csv", &grid).spectra;
    all.extend(whites);
    let s = set(SpectrumKind::Reflectance, &grid, all);
    let l = lights(&["D65", "F2"], &grid);
    let (_, st) = fit_and_measure("near-white + colorchecker", &l, &s, 6, &one_bounce());
    // Measured 3.07 / 2.73.
    assert!(st.max < 3.8, "near-white max dE00 {}", st.max);
}

/// Block (optimal-colour) reflectances: 1 on [a, b), 0 elsewhere, and their complements.
fn blocks(grid: &Grid) -> Vec<SampledSpectrum> {
    let n = grid.len();
    let mut out = Vec::new();
    for width in [6, 12, 20, 30] {
        for start in (0..n - width).step_by(5) {
            let v: Vec<f64> = (0..n)
                .map(|i| {
                    if (start..start + width).contains(&i) {
                        1.0
                    } else {
                        0.0
                    }
                })
                .collect();
            out.push(SampledSpectrum::new(
                format!("band {start}+{width}"),
                *grid,
                v.clone(),
            ));
            out.push(SampledSpectrum::new(
                format!("stop {start}+{width}"),
                *grid,
                v.iter().map(|x| 1.0 - x).collect(),
            ));
        }
    }
    out
}

#[test]
fn optimal_colour_block_spectra_with_sharp_edges() {
    let grid = Grid::default();
    let s = set(SpectrumKind::Reflectance, &grid, blocks(&grid));
    let l = lights(&["D65"], &grid);
    let opts = one_bounce();
    // Blocks are the hardest reflectances there are: a linear model of m vectors cannot
    // follow an edge. The bound is measured (m = 6 and m = 9) and must improve with m.
    let (_, st6) = fit_and_measure("optimal colours", &l, &s, 6, &opts);
    let (_, st9) = fit_and_measure("optimal colours", &l, &s, 9, &opts);
    // Measured p99 20.1 / 28.8 (m = 6) and 11.3 / 14.8 (m = 9) with two solver versions.
    assert!(
        st6.p99 < 36.0 && st9.p99 < 19.0,
        "blocks: p99 {} (m=6), {} (m=9)",
        st6.p99,
        st9.p99
    );
    assert!(st9.p99 < st6.p99, "more basis vectors must help on blocks");
}

#[test]
fn the_most_saturated_munsell_chips() {
    let grid = Grid::default();
    let munsell = reflectances("munsell1269.csv", &grid);
    let obs = Observer::cie1931_2(&grid);
    let d65 = light("D65", &grid);
    let white = obs.illuminant_white(&d65.values);
    let mut by_chroma: Vec<(f64, SampledSpectrum)> = munsell
        .spectra
        .iter()
        .map(|s| {
            (
                xyz_to_lab(obs.reflectance_to_xyz(&s.values, &d65.values), white).chroma(),
                s.clone(),
            )
        })
        .collect();
    by_chroma.sort_by(|a, b| b.0.total_cmp(&a.0));
    let top: Vec<SampledSpectrum> = by_chroma.iter().take(40).map(|(_, s)| s.clone()).collect();
    println!(
        "most saturated chip: {} (C* = {:.1})",
        top[0].name, by_chroma[0].0
    );
    assert!(by_chroma[0].0 > 60.0);
    let s = set(SpectrumKind::Reflectance, &grid, top);
    let l = lights(&["D65", "A", "F11"], &grid);
    let (_, st) = fit_and_measure("40 most saturated Munsell", &l, &s, 6, &one_bounce());
    // Measured p99 5.25 / 6.19, max 15.0 / 11.1 (m = 6, three lights, two solver
    // versions): saturated chips are where 6 vectors run out.
    assert!(
        st.p99 < 8.0 && st.max < 19.5,
        "saturated Munsell p99 {} max {}",
        st.p99,
        st.max
    );
}

#[test]
fn reflectance_above_one_is_fitted_without_trouble() {
    // Fluorescent-looking materials: a peak of 1.4 at 600-640 nm. (Ingest accepts them with a
    // warning; the fit must simply work.)
    let grid = Grid::default();
    let mut all = reflectances("colorchecker24.csv", &grid).spectra;
    let fl: Vec<f64> = grid
        .wavelengths()
        .iter()
        .map(|&w| {
            if (600.0..=640.0).contains(&w) {
                1.4
            } else {
                0.3
            }
        })
        .collect();
    all.push(SampledSpectrum::new("fluorescent orange", grid, fl));
    let s = set(SpectrumKind::Reflectance, &grid, all);
    let l = lights(&["D65", "A"], &grid);
    let (_, st) = fit_and_measure("colorchecker + reflectance 1.4", &l, &s, 6, &one_bounce());
    // Measured 3.02 / 1.75.
    assert!(st.max < 3.8, "max dE00 {}", st.max);
}

// ---------------------------------------------------------------------------------------
// Degenerate sets
// ---------------------------------------------------------------------------------------

#[test]
fn one_material_one_light_has_rank_one() {
    let grid = Grid::default();
    let cc = reflectances("colorchecker24.csv", &grid);
    let s = set(
        SpectrumKind::Reflectance,
        &grid,
        vec![cc.spectra[0].clone()],
    );
    let l = lights(&["D65"], &grid);
    match fit_basis(&l, &s, 3, &one_bounce()) {
        Err(FitError::MAboveRank { m: 3, rank: 1 }) => {}
        other => panic!("expected MAboveRank {{ m: 3, rank: 1 }}, got {other:?}"),
    }
    let (_, st) = fit_and_measure("one material, m = 1", &l, &s, 1, &one_bounce());
    assert!(st.max < 1e-6, "one material is exact at m = 1: {}", st.max);
}

#[test]
fn fewer_materials_than_m() {
    let grid = Grid::default();
    let cc = reflectances("colorchecker24.csv", &grid);
    let s = set(SpectrumKind::Reflectance, &grid, cc.spectra[..2].to_vec());
    let l = lights(&["D65", "A"], &grid);
    // 2 lights x 2 materials: rank 4 at most.
    let fit = fit_basis(&l, &s, 4, &one_bounce()).expect("m = rank is allowed");
    assert_eq!(fit.rank, 4);
    match fit_basis(&l, &s, 6, &one_bounce()) {
        Err(FitError::MAboveRank { m: 6, rank: 4 }) => {}
        other => panic!("expected MAboveRank {{ m: 6, rank: 4 }}, got {other:?}"),
    }
}

#[test]
fn duplicate_materials_change_nothing_but_weight() {
    let grid = Grid::default();
    let cc = reflectances("colorchecker24.csv", &grid);
    let mut dup = cc.spectra.clone();
    for s in &cc.spectra[..6] {
        let mut d = s.clone();
        d.name = format!("{} (copy)", s.name);
        dup.push(d);
    }
    let s = set(SpectrumKind::Reflectance, &grid, dup);
    let l = lights(&["D65", "F2"], &grid);
    let (fit, st) = fit_and_measure("colorchecker + 6 duplicates", &l, &s, 6, &one_bounce());
    // Measured 2.51 / 2.98 (the duplicates weigh six chips double).
    assert!(st.max < 3.9, "max dE00 {}", st.max);
    // Duplicates add no rank.
    let plain = fit_basis(&l, &cc, 6, &one_bounce()).unwrap();
    assert_eq!(fit.rank, plain.rank);
}

#[test]
fn a_material_that_is_a_combination_of_others_adds_no_rank() {
    let grid = Grid::default();
    let cc = reflectances("colorchecker24.csv", &grid);
    let s3: Vec<SampledSpectrum> = cc.spectra[..3].to_vec();
    let mix: Vec<f64> = (0..grid.len())
        .map(|i| 0.3 * s3[0].values[i] + 0.5 * s3[1].values[i] + 0.2 * s3[2].values[i])
        .collect();
    let mut with_mix = s3.clone();
    with_mix.push(SampledSpectrum::new("mix", grid, mix));
    let l = lights(&["D65"], &grid);
    let a = fit_basis(
        &l,
        &set(SpectrumKind::Reflectance, &grid, s3),
        3,
        &one_bounce(),
    )
    .unwrap();
    let b = fit_basis(
        &l,
        &set(SpectrumKind::Reflectance, &grid, with_mix.clone()),
        3,
        &one_bounce(),
    )
    .unwrap();
    assert_eq!(a.rank, 3);
    assert_eq!(b.rank, 3, "a linear combination must not raise the rank");
    match fit_basis(
        &l,
        &set(SpectrumKind::Reflectance, &grid, with_mix),
        4,
        &one_bounce(),
    ) {
        Err(FitError::MAboveRank { m: 4, rank: 3 }) => {}
        other => panic!("expected MAboveRank {{ m: 4, rank: 3 }}, got {other:?}"),
    }
}

#[test]
fn two_identical_lights_are_one_light() {
    let grid = Grid::default();
    let cc = reflectances("colorchecker24.csv", &grid);
    let f2 = light("F2", &grid);
    let mut f2b = f2.clone();
    f2b.name = "F2 again".into();
    let two = set(SpectrumKind::Illuminant, &grid, vec![f2.clone(), f2b]);
    let one = set(SpectrumKind::Illuminant, &grid, vec![f2]);
    let (a, _) = fit_and_measure("F2 twice", &two, &cc, 6, &one_bounce());
    let (b, _) = fit_and_measure("F2 once", &one, &cc, 6, &one_bounce());
    assert_eq!(a.rank, b.rank);
    // Same signals (twice each): the same subspace and the same relative cost.
    let pa = &a.basis.q * a.basis.q.transpose();
    let pb = &b.basis.q * b.basis.q.transpose();
    assert!(
        (pa - pb).norm() < 1e-8,
        "identical lights changed the PCA subspace"
    );
    assert!(
        (a.cost_one_bounce - b.cost_one_bounce).abs()
            <= 1e-6 * b.cost_one_bounce.max(1e-12) + 1e-12,
        "relative cost {} vs {}",
        a.cost_one_bounce,
        b.cost_one_bounce
    );
}

#[test]
fn lights_a_million_apart_in_scale() {
    let grid = Grid::default();
    let cc = reflectances("colorchecker24.csv", &grid);
    let d65 = light("D65", &grid);
    let a = light("A", &grid);
    let tiny = set(
        SpectrumKind::Illuminant,
        &grid,
        vec![scaled(&d65, 1e-3, "D65"), scaled(&a, 1e3, "A")],
    );
    let plain = set(SpectrumKind::Illuminant, &grid, vec![d65, a]);
    // Equal-luminance weighting (the default) makes the scale irrelevant.
    let (fa, sa) = fit_and_measure("D65 x 1e-3 + A x 1e3", &tiny, &cc, 6, &one_bounce());
    let (fb, sb) = fit_and_measure("D65 + A", &plain, &cc, 6, &one_bounce());
    assert!(
        (sa.max - sb.max).abs() < 1e-6,
        "scale changed the error: {} vs {}",
        sa.max,
        sb.max
    );
    assert!((fa.cond_t - fb.cond_t).abs() < 1e-6 * fb.cond_t);
    // As given, the bright light owns the fit, but nothing breaks or goes non-finite.
    let as_given = FitOptions {
        light_weighting: sharp_basis::LightWeighting::AsGiven,
        ..one_bounce()
    };
    let (_, st) = fit_and_measure("as given, 1e6 apart", &tiny, &cc, 6, &as_given);
    assert!(st.max.is_finite());
}

// ---------------------------------------------------------------------------------------
// Invariants
// ---------------------------------------------------------------------------------------

#[test]
fn scaling_one_light_changes_nothing() {
    let grid = Grid::default();
    let cc = reflectances("colorchecker24.csv", &grid);
    let l = lights(&["D65", "F11"], &grid);
    let mut l2 = l.clone();
    l2.spectra[1] = scaled(&l.spectra[1], 37.5, "F11");
    let opts = FitOptions::default(); // two-bounce default fit
    let a = fit_basis(&l, &cc, 6, &opts).unwrap();
    let b = fit_basis(&l2, &cc, 6, &opts).unwrap();
    assert_sane(&a, &opts);
    let d = (&a.basis.basis - &b.basis.basis).amax();
    println!("max |Q~ difference| after scaling a light by 37.5: {d:.3e}");
    assert!(
        d < 1e-9 * a.basis.basis.amax(),
        "scaling a light changed Q~ by {d}"
    );
}

#[test]
fn reordering_materials_changes_nothing() {
    let grid = Grid::default();
    let cc = reflectances("colorchecker24.csv", &grid);
    let mut rev = cc.clone();
    rev.spectra.reverse();
    let mut rot = cc.clone();
    rot.spectra.rotate_left(7);
    let l = lights(&["D65", "F2", "A"], &grid);
    let opts = FitOptions::default();
    let a = fit_basis(&l, &cc, 5, &opts).unwrap();
    for other in [rev, rot] {
        let b = fit_basis(&l, &other, 5, &opts).unwrap();
        // The subspace and the errors are the same; Q~ may differ by rounding only.
        let d = (&a.basis.basis - &b.basis.basis).amax();
        println!("max |Q~ difference| after reordering materials: {d:.3e}");
        assert!(
            d < 1e-6 * a.basis.basis.amax(),
            "reordering changed Q~ by {d}"
        );
        let ea = stats(delta_es(&a, &l, &cc));
        let eb = stats(delta_es(&b, &l, &cc));
        assert!((ea.max - eb.max).abs() < 1e-6, "{} vs {}", ea.max, eb.max);
    }
}

#[test]
fn identical_across_runs() {
    let grid = Grid::default();
    let cc = reflectances("colorchecker24.csv", &grid);
    let l = lights(&["D65", "F2", "LED-RGB1"], &grid);
    let opts = FitOptions::default();
    let a = fit_basis(&l, &cc, 6, &opts).unwrap();
    let b = fit_basis(&l, &cc, 6, &opts).unwrap();
    assert_eq!(a, b, "two runs of the same fit differ");
}

#[test]
fn identical_across_thread_counts() {
    let grid = Grid::default();
    let cc = reflectances("colorchecker24.csv", &grid);
    let l = lights(&["D65", "F2", "LED-RGB1"], &grid);
    let opts = FitOptions::default();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| fit_basis(&l, &cc, 6, &opts).unwrap())
    };
    let one = run(1);
    let two = run(2);
    let three = run(3);
    assert_eq!(one, two, "1 vs 2 threads");
    assert_eq!(one, three, "1 vs 3 threads");
}

#[test]
fn every_solver_reports_a_finite_bounded_cond_on_spiky_input() {
    let grid = Grid::default();
    let cc = reflectances("colorchecker24.csv", &grid);
    let l = lights(&["F2", "F11", "LED-RGB1"], &grid);
    for solver in [
        sharp_basis::Solver::Reduced,
        sharp_basis::Solver::Direct,
        sharp_basis::Solver::ClosedForm,
        sharp_basis::Solver::DrewFinlayson,
    ] {
        let opts = FitOptions {
            solver,
            ..FitOptions::default()
        };
        let fit = fit_basis(&l, &cc, 5, &opts).unwrap_or_else(|e| panic!("{solver}: {e}"));
        println!(
            "{solver}: cond(T) = {:.2}, cost = {:.4e}",
            fit.cond_t, fit.cost
        );
        assert!(fit.cond_t.is_finite() && fit.cond_t >= 1.0);
        assert!(
            fit.basis
                .pinv
                .iter()
                .chain(fit.basis.basis.iter())
                .all(|v| v.is_finite())
        );
        if matches!(
            solver,
            sharp_basis::Solver::Reduced | sharp_basis::Solver::Direct
        ) {
            assert!(
                fit.cond_t <= opts.max_cond * 1.05,
                "{solver}: cond(T) {}",
                fit.cond_t
            );
        }
    }
}

#[test]
fn bad_spectra_are_errors_naming_the_spectrum() {
    let grid = Grid::default();
    let cc = reflectances("colorchecker24.csv", &grid);
    let mut l = lights(&["D65"], &grid);
    l.spectra[0].values[10] = f64::NAN;
    match fit_basis(&l, &cc, 3, &one_bounce()) {
        Err(e @ FitError::NonFinite { .. }) => assert!(
            e.to_string().contains("'D65'") && e.to_string().contains("450 nm"),
            "{e}"
        ),
        other => panic!("{other:?}"),
    }
    let mut l = lights(&["D65"], &grid);
    l.spectra[0].values = vec![0.0; grid.len()];
    assert!(matches!(
        fit_basis(&l, &cc, 3, &one_bounce()),
        Err(FitError::DarkLight { .. })
    ));
    let l = lights(&["D65"], &grid);
    let mut s = cc.clone();
    s.spectra[3].values[0] = f64::INFINITY;
    assert!(matches!(
        fit_basis(&l, &s, 3, &one_bounce()),
        Err(FitError::NonFinite {
            kind: "material",
            ..
        })
    ));
    let black = set(
        SpectrumKind::Reflectance,
        &grid,
        vec![SampledSpectrum::constant("black", grid, 0.0)],
    );
    match fit_basis(&l, &black, 1, &one_bounce()) {
        Err(e) => println!("all-black materials: {e}"),
        Ok(f) => panic!("all-black materials fitted: rank {}", f.rank),
    }
}

/// CIEDE2000 of the orthogonal projection Q Q^T (E .* S): the truncation error of the PCA,
/// which no T can beat (T only changes how the m-dimensional subspace is used).
fn projection_delta_es(
    fit: &FitOutcome,
    lights: &SpectrumSet,
    materials: &SpectrumSet,
) -> Vec<f64> {
    let obs = Observer::cie1931_2(&lights.grid);
    let q = &fit.basis.q;
    let mut out = Vec::new();
    for e in &lights.spectra {
        let white = obs.signal_to_xyz(&e.values, &e.values);
        for s in &materials.spectra {
            let exact: Vec<f64> = e.values.iter().zip(&s.values).map(|(a, b)| a * b).collect();
            let v = DVector::from_column_slice(&exact);
            let p: Vec<f64> = (q * (q.transpose() * &v)).iter().copied().collect();
            out.push(delta_e_2000(
                xyz_to_lab(obs.signal_to_xyz(&exact, &e.values), white),
                xyz_to_lab(obs.signal_to_xyz(&p, &e.values), white),
            ));
        }
    }
    out
}

#[test]
fn on_spiky_lights_sharpening_adds_little_beyond_the_pca_truncation() {
    // Measured (max dE00, sharp vs projection, m = 6 / 9): FL3.1 0.86/1.87, 0.27/0.91;
    // FL3.15 1.01/0.94, 0.23/0.25; LED-RGB1 1.07/2.64, 0.33/0.23. With a later default
    // solver: FL3.1 1.54/0.91, 0.23/0.28; F11 1.26/1.14, 0.21/0.23. The sharp product model
    // may beat the L2 projection in dE00 or lose a little, never much.
    let grid = Grid::default();
    let cc = reflectances("colorchecker24.csv", &grid);
    for name in ["FL3.1", "FL3.15", "LED-RGB1", "F11"] {
        let l = lights(&[name], &grid);
        for m in [6, 9] {
            let fit = fit_basis(&l, &cc, m, &one_bounce()).unwrap();
            let sharp = stats(delta_es(&fit, &l, &cc));
            let proj = stats(projection_delta_es(&fit, &l, &cc));
            println!(
                "{name} m = {m}: sharp max {:.3}, projection max {:.3}",
                sharp.max, proj.max
            );
            assert!(
                sharp.max <= 2.0 * proj.max + 0.2,
                "{name} m = {m}: sharp {} vs projection {}",
                sharp.max,
                proj.max
            );
        }
    }
}
