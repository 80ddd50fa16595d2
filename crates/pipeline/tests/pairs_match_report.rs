//! A bundle's pair section is exactly the pairs its report was computed on: re-evaluating the
//! bundle's basis on the pairs read back from the written file reproduces the report's
//! two-bounce figures bit for bit.

use sharp_basis::evaluate::{EvalOptions, evaluate};
use sharp_bundle::Bundle;
use sharp_pipeline::{FitRequest, MChoice, PipelineError, run_fit};
use sharp_spectra::{Grid, SampledSpectrum, SpectrumKind, SpectrumSet, library};

fn sets(lights: &[&str], materials: &str) -> (SpectrumSet, SpectrumSet) {
    let grid = Grid::default();
    let mut l = SpectrumSet::new(grid, SpectrumKind::Illuminant);
    for name in lights {
        l.spectra.push(library::illuminant(name, &grid).unwrap());
    }
    (l, library::reflectances(materials, &grid).unwrap())
}

#[test]
fn bundle_pairs_are_the_pairs_of_its_report() {
    let (lights, materials) = sets(&["D65", "F2"], "colorchecker24");
    let mut req = FitRequest::new(lights.clone(), materials.clone(), MChoice::Fixed(5));
    req.eval.two_bounce_pairs = 150;
    req.eval.pair_seed = 7;
    let run = run_fit(&req, &mut |_| {}).unwrap();

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fit.sharp");
    run.bundle.write_atomic(&path).unwrap();
    let read = Bundle::read(&path).unwrap();
    let stored: Vec<(usize, usize)> = read
        .two_bounce_pairs()
        .iter()
        .map(|&(j, k)| (j as usize, k as usize))
        .collect();
    assert_eq!(stored, run.pairs);
    assert_eq!(stored.len(), 150);

    // Recompute from the file alone: the stored basis on the stored pairs.
    let again = evaluate(
        read.basis(),
        &lights,
        &materials,
        &req.observer,
        &EvalOptions {
            explicit_pairs: Some(stored),
            baselines: req.eval.baselines.clone(),
            ..EvalOptions::default()
        },
    )
    .unwrap();
    for (a, b) in again.iter().zip(&read.report().per_light) {
        assert_eq!(a.light, b.light);
        assert_eq!(a.sharp, b.sharp, "{}: sharp errors differ", a.light);
        for (name, base) in &a.baselines {
            assert_eq!(Some(base), b.baselines.get(name), "{}: {name}", a.light);
        }
    }
    // The Drew-Finlayson baseline was fitted and evaluated on the same pairs.
    assert!(
        read.report().per_light[0]
            .baselines
            .contains_key("drew-finlayson")
    );
}

#[test]
fn refuses_bad_requests_before_work() {
    let (lights, materials) = sets(&["D65"], "colorchecker24");
    let too_big = FitRequest::new(lights.clone(), materials.clone(), MChoice::Fixed(61));
    let e = run_fit(&too_big, &mut |_| panic!("no stage may start")).unwrap_err();
    assert!(matches!(e, PipelineError::Invalid(_)), "{e}");
    assert!(e.to_string().contains("at most 16"), "{e}");

    let grid = lights.grid;
    let mut dark = SpectrumSet::new(grid, SpectrumKind::Illuminant);
    dark.spectra
        .push(SampledSpectrum::new("dark", grid, vec![1e-320; grid.len()]));
    let e = run_fit(
        &FitRequest::new(dark, materials, MChoice::Fixed(4)),
        &mut |_| panic!("no stage may start"),
    )
    .unwrap_err();
    assert!(e.to_string().contains("light `dark` is zero"), "{e}");
}
