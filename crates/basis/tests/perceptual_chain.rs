//! The perceptual chain: nested in m like the spectral fit, so its own objective never rises
//! with m, and its transform chosen by the caller's scorer when one is given.

use sharp_basis::{
    CandidateScorer, FitObjective, FitOptions, NestedFitter, SharpBasis, fit_basis,
    fit_basis_scored,
};
use sharp_spectra::{Grid, SpectrumKind, SpectrumSet, library};
use std::sync::atomic::{AtomicUsize, Ordering};

fn sets(light: &str) -> (SpectrumSet, SpectrumSet) {
    let grid = Grid::default();
    let mut lights = SpectrumSet::new(grid, SpectrumKind::Illuminant);
    lights
        .spectra
        .push(library::illuminant(light, &grid).unwrap());
    (
        lights,
        library::reflectances("colorchecker24", &grid).unwrap(),
    )
}

fn perceptual() -> FitOptions {
    FitOptions {
        objective: FitObjective::Perceptual,
        second_bounce_pairs: 300,
        ..FitOptions::default()
    }
}

/// One fitter walked m = 3..7 and fresh fits at each m agree, and the perceptual cost never
/// rises (the m - 1 minimum embedded is one of the starts at m).
#[test]
fn the_perceptual_cost_never_rises_with_m_under_a_and_f2() {
    for light in ["A", "F2"] {
        let (lights, materials) = sets(light);
        let opts = perceptual();
        let mut fitter = NestedFitter::new(&lights, &materials, 7, &opts).unwrap();
        let mut last = f64::INFINITY;
        for m in 3..=7 {
            let walked = fitter.fit(m).unwrap();
            let cost = walked.perceptual_cost.expect("perceptual fits report it");
            assert!(cost.is_finite() && cost > 0.0, "{light} m = {m}: {cost}");
            assert!(
                cost <= last * (1.0 + 1e-9),
                "{light}: perceptual cost rose from {last:.6e} to {cost:.6e} at m = {m}"
            );
            last = cost;
            let fresh = fit_basis(&lights, &materials, m, &opts).unwrap();
            let rel = (fresh.perceptual_cost.unwrap() - cost).abs() / cost;
            assert!(rel < 1e-9, "{light} m = {m}: fresh fit differs by {rel:e}");
        }
    }
}

/// Scores every candidate alike: the tie goes to the first candidate, the spectral fit.
struct Constant(AtomicUsize);

impl CandidateScorer for Constant {
    fn name(&self) -> String {
        "constant".into()
    }
    fn score(&self, _: &SharpBasis) -> Option<f64> {
        self.0.fetch_add(1, Ordering::Relaxed);
        Some(1.0)
    }
}

/// A scorer replaces the path check: with a constant score the chosen transform is the
/// spectral fit's, exactly.
#[test]
fn a_scorer_chooses_the_transform() {
    let (lights, materials) = sets("A");
    let m = 5;
    let scorer = Constant(AtomicUsize::new(0));
    let scored = fit_basis_scored(&lights, &materials, m, &perceptual(), Some(&scorer)).unwrap();
    // chain steps at m = 3, 4, 5: spectral, perceptual and tail-aware at 3, and the previous
    // choice embedded at 4 and 5
    assert_eq!(scorer.0.load(Ordering::Relaxed), 3 + 4 + 4);
    assert!(scored.notes.iter().any(|n| n.starts_with("constant:")));
    let spectral = fit_basis(
        &lights,
        &materials,
        m,
        &FitOptions {
            second_bounce_pairs: 300,
            ..FitOptions::default()
        },
    )
    .unwrap();
    let diff = (&scored.basis.basis - &spectral.basis.basis).norm();
    assert!(
        diff < 1e-12,
        "scored T differs from the spectral T by {diff}"
    );
}
