//! `--m auto`: chooses the smallest m meeting the target, reports misses, stops at the rank.

use sharp_basis::auto_m::{AutoMOptions, auto_m};
use sharp_basis::evaluate::{EvalOptions, worst_p99};
use sharp_basis::{FitOptions, fit_basis};
use sharp_colour::Observer;
use sharp_spectra::{Grid, SampledSpectrum, SpectrumKind, SpectrumSet, library};

fn d65(grid: Grid) -> SpectrumSet {
    SpectrumSet {
        grid,
        kind: SpectrumKind::Illuminant,
        spectra: vec![library::illuminant("D65", &grid).unwrap()],
    }
}

fn quick_eval() -> EvalOptions {
    EvalOptions {
        two_bounce_pairs: 300,
        ..EvalOptions::default()
    }
}

#[test]
fn picks_the_first_m_whose_worst_p99_meets_the_target() {
    let grid = Grid::default();
    let obs = Observer::cie1931_2(&grid);
    let mats = library::reflectances("colorchecker24", &grid).unwrap();
    let fit = FitOptions::default();
    let eval = quick_eval();
    // Measure m = 3..=6 independently, then ask for a target between the m = 4 value and the
    // best of m = 3: auto must return the first m at or below it.
    let worst: Vec<f64> = (3..=6)
        .map(|m| {
            let o = fit_basis(&d65(grid), &mats, m, &fit).unwrap();
            worst_p99(
                &sharp_basis::evaluate::evaluate(&o.basis, &d65(grid), &mats, &obs, &eval).unwrap(),
            )
        })
        .collect();
    let target = worst[1] + 1e-9;
    let expected = 3 + worst.iter().position(|&w| w <= target).unwrap();
    let auto = AutoMOptions {
        target_de: target,
        ..AutoMOptions::default()
    };
    let mut steps = Vec::new();
    let r = auto_m(&d65(grid), &mats, &obs, &fit, &eval, &auto, |m, w| {
        steps.push((m, w))
    })
    .unwrap();
    assert_eq!(r.outcome.basis.m(), expected);
    assert!(r.report.target_met, "{}", r.report.reason);
    assert_eq!(r.report.tried, steps);
    assert_eq!(r.report.tried.len(), expected - 2);
    for (i, &(m, w)) in r.report.tried.iter().enumerate() {
        assert_eq!(m, 3 + i);
        assert!((w - worst[i]).abs() < 1e-12, "m = {m}: {w} vs {}", worst[i]);
    }
    assert!(
        r.report
            .reason
            .contains(&format!("m = {expected} is the smallest m")),
        "{}",
        r.report.reason
    );
}

#[test]
fn a_missed_target_keeps_the_best_m_and_says_by_how_much() {
    let grid = Grid::default();
    let obs = Observer::cie1931_2(&grid);
    let mats = library::reflectances("colorchecker24", &grid).unwrap();
    let auto = AutoMOptions {
        target_de: 1e-6,
        m_min: 3,
        m_max: 5,
    };
    let r = auto_m(
        &d65(grid),
        &mats,
        &obs,
        &FitOptions::default(),
        &quick_eval(),
        &auto,
        |_, _| {},
    )
    .unwrap();
    assert!(!r.report.target_met);
    assert_eq!(
        r.report.tried.iter().map(|t| t.0).collect::<Vec<_>>(),
        vec![3, 4, 5]
    );
    let (best_m, best_w) = r
        .report
        .tried
        .iter()
        .cloned()
        .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
    assert_eq!(r.outcome.basis.m(), best_m);
    assert!((worst_p99(&r.errors) - best_w).abs() < 1e-12);
    assert!(
        r.report.reason.contains("not met") && r.report.reason.contains("no m in 3..=5"),
        "{}",
        r.report.reason
    );
    assert!(
        r.report
            .reason
            .contains(&format!("{:.3} over the target", best_w - 1e-6)),
        "{}",
        r.report.reason
    );
}

#[test]
fn stops_at_the_rank_of_the_colour_signals() {
    // Two materials under one light, one bounce: two colour signals, rank 2, below m = 3.
    let grid = Grid::default();
    let obs = Observer::cie1931_2(&grid);
    let wl = grid.wavelengths();
    let mats = SpectrumSet {
        grid,
        kind: SpectrumKind::Reflectance,
        spectra: vec![
            SampledSpectrum::new(
                "blueish",
                grid,
                wl.iter()
                    .map(|&l| 0.2 + 0.6 * (-((l - 450.0) / 40.0).powi(2)).exp())
                    .collect(),
            ),
            SampledSpectrum::new(
                "reddish",
                grid,
                wl.iter()
                    .map(|&l| 0.1 + 0.7 / (1.0 + (-(l - 600.0) / 20.0).exp()))
                    .collect(),
            ),
        ],
    };
    let fit = FitOptions {
        bounces: 1,
        ..FitOptions::default()
    };
    let auto = AutoMOptions {
        target_de: 1e-9,
        ..AutoMOptions::default()
    };
    let r = auto_m(
        &d65(grid),
        &mats,
        &obs,
        &fit,
        &quick_eval(),
        &auto,
        |_, _| {},
    )
    .unwrap();
    assert_eq!(r.outcome.basis.m(), 2);
    assert_eq!(r.report.tried.len(), 1);
    let reason = &r.report.reason;
    assert!(reason.contains("rank"), "{reason}");
}

#[test]
fn rejects_bad_settings() {
    let grid = Grid::default();
    let obs = Observer::cie1931_2(&grid);
    let mats = library::reflectances("colorchecker24", &grid).unwrap();
    for auto in [
        AutoMOptions {
            target_de: 0.0,
            ..AutoMOptions::default()
        },
        AutoMOptions {
            target_de: f64::NAN,
            ..AutoMOptions::default()
        },
        AutoMOptions {
            m_min: 6,
            m_max: 5,
            ..AutoMOptions::default()
        },
    ] {
        assert!(
            auto_m(
                &d65(grid),
                &mats,
                &obs,
                &FitOptions::default(),
                &quick_eval(),
                &auto,
                |_, _| {}
            )
            .is_err()
        );
    }
}
