//! Resampling: energy conservation (property), Sprague against colour-science, and the
//! bundled line-spectrum fixtures against their exact bin integrals.

use proptest::prelude::*;
use proptest::strategy::ValueTree;
use sharp_spectra::resample::{
    Method, ResampleOptions, Sprague, choose_method, integrate_piecewise_linear, to_grid,
};
use sharp_spectra::{Grid, TabulatedSpectrum};

fn spectrum(x: Vec<f64>, y: Vec<f64>) -> TabulatedSpectrum {
    TabulatedSpectrum {
        name: "p".into(),
        wavelengths_nm: x,
        values: y,
    }
}

/// A random source grid from 300-395 nm to 705-1000 nm with steps in `(0.01, max_step]`, and
/// random values (some spikes), plus a target grid inside 400-700 nm.
fn source_and_grid() -> impl Strategy<Value = (TabulatedSpectrum, Grid)> {
    let grid = (
        0usize..20,
        prop::sample::select(vec![1.0, 2.0, 2.5, 4.0, 5.0, 10.0]),
        2usize..60,
    )
        .prop_map(|(s, h, n)| {
            let start = 400.0 + s as f64 * 5.0;
            let n = n.min(((700.0 - start) / h) as usize + 1).max(2);
            Grid::new(start, start + h * (n - 1) as f64, h).unwrap()
        });
    (grid, 300.0f64..395.0, any::<u64>()).prop_map(|(g, first, seed)| {
        // A small deterministic generator so that one seed fixes the whole grid.
        let mut state = seed | 1;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let h = g.step_nm();
        let mut x = vec![first];
        let mut y = vec![next()];
        while *x.last().unwrap() < 705.0 {
            let step = 0.01 + next() * (h - 0.01);
            x.push(x.last().unwrap() + step);
            y.push(if next() < 0.05 {
                100.0 * next()
            } else {
                next()
            });
        }
        (spectrum(x, y), g)
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 500, ..ProptestConfig::default() })]

    /// Going coarser conserves energy: `step * sum(values)` equals the integral of the
    /// piecewise-linear source over `[start - step/2, end + step/2]` to 1e-9 (relative).
    #[test]
    fn coarser_resampling_conserves_energy((s, g) in source_and_grid()) {
        prop_assert_eq!(choose_method(&s, &g), Method::BinIntegral);
        let (out, warnings) = to_grid(&s, &g, &ResampleOptions::default()).unwrap();
        prop_assert!(warnings.is_empty());
        let h = g.step_nm();
        let source = integrate_piecewise_linear(&s.wavelengths_nm, &s.values, g.start_nm() - h / 2.0, g.end_nm() + h / 2.0);
        let ours = h * out.values.iter().sum::<f64>();
        prop_assert!((ours - source).abs() <= 1e-9 * source.abs(), "{} vs {}", ours, source);
    }
}

/// The largest relative energy error of the property above over many seeds, printed so the
/// report can quote a measured number.
#[test]
fn energy_error_is_at_rounding_level() {
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let mut worst: f64 = 0.0;
    for _ in 0..2000 {
        let (s, g) = source_and_grid().new_tree(&mut runner).unwrap().current();
        let (out, _) = to_grid(&s, &g, &ResampleOptions::default()).unwrap();
        let h = g.step_nm();
        let source = integrate_piecewise_linear(
            &s.wavelengths_nm,
            &s.values,
            g.start_nm() - h / 2.0,
            g.end_nm() + h / 2.0,
        );
        let ours = h * out.values.iter().sum::<f64>();
        worst = worst.max((ours - source).abs() / source.abs());
    }
    println!("worst relative energy error over 2000 random spectra: {worst:e}");
    assert!(worst < 1e-12, "{worst}");
}

/// Sprague values computed once with colour-science 0.4.7:
/// `colour.algebra.SpragueInterpolator(np.arange(400, 701, 20.0), y)(t)` for the `y` below.
#[test]
fn sprague_matches_colour_science() {
    let x: Vec<f64> = (0..16).map(|i| 400.0 + 20.0 * i as f64).collect();
    let y = vec![
        0.05, 0.08, 0.15, 0.32, 0.55, 0.61, 0.58, 0.42, 0.30, 0.35, 0.52, 0.70, 0.74, 0.71, 0.66,
        0.60,
    ];
    let colour = [
        (400.0, 0.04999999999999997),
        (405.0, 0.05615150269138756),
        (412.5, 0.06669050152792316),
        (437.0, 0.13354473039398934),
        (555.0, 0.31645751953125),
        (611.3, 0.6327157147368354),
        (695.0, 0.6154018507962025),
        (700.0, 0.6000000000000008),
    ];
    let sp = Sprague::new(&x, &y);
    for (t, want) in colour {
        assert!(
            (sp.at(t) - want).abs() < 1e-13,
            "{t}: {} vs {want}",
            sp.at(t)
        );
    }
    // And through to_grid (20 nm source, 5 nm grid: Sprague is chosen).
    let s = spectrum(x, y);
    let g = Grid::default();
    assert_eq!(choose_method(&s, &g), Method::Sprague);
    let (out, _) = to_grid(&s, &g, &ResampleOptions::default()).unwrap();
    assert!((out.values[1] - 0.05615150269138756).abs() < 1e-13);
    assert!((out.values[31] - 0.31645751953125).abs() < 1e-13);
    assert!((out.values[59] - 0.6154018507962025).abs() < 1e-13);
}

fn fixture(name: &str) -> String {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/ingest/good")
        .join(name);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn read_one(name: &str) -> TabulatedSpectrum {
    let opts =
        sharp_spectra::ingest::IngestOptions::for_kind(sharp_spectra::SpectrumKind::Illuminant);
    let got =
        sharp_spectra::ingest::read_bytes(fixture(name).as_bytes(), name.as_ref(), &opts).unwrap();
    got.spectra.into_iter().next().unwrap()
}

/// The 0.1 nm line fixtures against the bin integrals the data helper computed independently
/// in Python (`*.expected_400_700_5.csv`, 12 decimals).
#[test]
fn line_spectra_match_their_exact_bin_means() {
    for stem in ["hg_lines_0.1nm", "laser_532nm_0.1nm", "laser_532.5nm_0.1nm"] {
        let s = read_one(&format!("{stem}.csv"));
        let (out, w) = to_grid(&s, &Grid::default(), &ResampleOptions::default()).unwrap();
        assert!(w.is_empty());
        let expected = fixture(&format!("{stem}.expected_400_700_5.csv"));
        let want: Vec<f64> = expected
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
            .collect();
        assert_eq!(want.len(), 61);
        let worst = out
            .values
            .iter()
            .zip(&want)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!("{stem}: worst bin difference {worst:e}");
        assert!(worst < 1e-9, "{stem}: {worst}");
    }
    // Energies over 400-700 nm (line_energies.csv): Hg 1.3039720988, lasers 0.1.
    for (stem, energy) in [
        ("hg_lines_0.1nm", 1.3039720988),
        ("laser_532nm_0.1nm", 0.1),
        ("laser_532.5nm_0.1nm", 0.1),
    ] {
        let s = read_one(&format!("{stem}.csv"));
        let (out, _) = to_grid(&s, &Grid::default(), &ResampleOptions::default()).unwrap();
        let ours = 5.0 * out.values.iter().sum::<f64>();
        let rel = (ours - energy).abs() / energy;
        println!("{stem}: energy {ours} vs {energy}, relative error {rel:e}");
        assert!(rel < 1e-9, "{stem}: {rel}");
    }
}

#[test]
fn a_532_nm_laser_lands_in_the_530_nm_bin() {
    let s = read_one("laser_532nm_0.1nm.csv");
    let (out, _) = to_grid(&s, &Grid::default(), &ResampleOptions::default()).unwrap();
    let g = Grid::default();
    for (i, v) in out.values.iter().enumerate() {
        let want = if g.wavelength(i) == 530.0 { 0.02 } else { 0.0 };
        assert!((v - want).abs() < 1e-12, "{} nm: {v}", g.wavelength(i));
    }
}
