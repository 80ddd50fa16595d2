//! A [`FitSeries`] (one nested fitter over several m) gives, at every m, exactly the bundle a
//! fresh `run_fit` of the same request at that m writes, under both objectives.

use sharp_basis::FitObjective;
use sharp_pipeline::{FitRequest, FitSeries, MChoice, PipelineError, run_fit};
use sharp_spectra::{Grid, SpectrumKind, SpectrumSet, library};

fn request(objective: FitObjective) -> FitRequest {
    let grid = Grid::default();
    let mut lights = SpectrumSet::new(grid, SpectrumKind::Illuminant);
    for name in ["D65", "A"] {
        lights
            .spectra
            .push(library::illuminant(name, &grid).unwrap());
    }
    let materials = library::reflectances("colorchecker24", &grid).unwrap();
    let mut req = FitRequest::new(lights, materials, MChoice::Fixed(3));
    req.fit.objective = objective;
    req.eval.two_bounce_pairs = 100;
    req
}

#[test]
fn series_fits_are_the_fresh_fits_byte_for_byte() {
    for objective in [FitObjective::Spectral, FitObjective::Perceptual] {
        let req = request(objective);
        let mut series = FitSeries::new(&req, 6).unwrap();
        for m in 3..=6 {
            let shared = series.run(m, &mut |_| {}, None).unwrap();
            let mut fresh_req = req.clone();
            fresh_req.m = MChoice::Fixed(m);
            let fresh = run_fit(&fresh_req, &mut |_| {}).unwrap();
            assert_eq!(shared.outcome.basis.m(), m);
            assert!(
                shared.bundle.to_bytes() == fresh.bundle.to_bytes(),
                "{objective:?} m = {m}: the series' bundle differs from a fresh fit's"
            );
        }
        assert!(matches!(
            series.run(7, &mut |_| {}, None),
            Err(PipelineError::Invalid(msg)) if msg.contains("1..=6")
        ));
    }
}
