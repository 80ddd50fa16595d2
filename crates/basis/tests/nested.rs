//! Nested fits: the fit's own cost never rises with m (D65, A, F2 on a Munsell 1269 subset),
//! checked against an independent reference: the best un-nested fit at every m.

use sharp_basis::fit::NestedFitter;
use sharp_basis::{FitOptions, fit_basis};
use sharp_spectra::{Grid, SpectrumKind, SpectrumSet, library};

fn scene() -> (SpectrumSet, SpectrumSet) {
    let grid = Grid::default();
    let lights = SpectrumSet {
        grid,
        kind: SpectrumKind::Illuminant,
        spectra: ["D65", "A", "F2"]
            .iter()
            .map(|n| library::illuminant(n, &grid).unwrap())
            .collect(),
    };
    let mut munsell = library::reflectances("munsell1269", &grid).unwrap();
    // every 6th chip: 212 materials keep the test quick and the hue circle covered
    munsell.spectra = munsell.spectra.into_iter().step_by(6).collect();
    (lights, munsell)
}

#[test]
fn nested_cost_never_rises_with_m_and_beats_every_unnested_fit() {
    let (lights, materials) = scene();
    let opts = FitOptions::default();
    assert!(opts.nested, "nesting is the default");
    let mut fitter = NestedFitter::new(&lights, &materials, 10, &opts).unwrap();
    let mut prev = f64::INFINITY;
    for m in 3..=10 {
        let nested = fitter.fit(m).unwrap();
        assert!(
            nested.cost <= prev * (1.0 + 1e-12),
            "m = {m}: cost {} above m - 1's {prev}",
            nested.cost
        );
        prev = nested.cost;
        // independent reference: the same fit without the nested start
        let alone = fit_basis(
            &lights,
            &materials,
            m,
            &FitOptions {
                nested: false,
                ..opts.clone()
            },
        )
        .unwrap();
        assert!(
            nested.cost <= alone.cost * (1.0 + 1e-9),
            "m = {m}: nested {} vs un-nested {}",
            nested.cost,
            alone.cost
        );
        // fit_basis at m is the same chain
        if m == 5 {
            let direct_call = fit_basis(&lights, &materials, m, &opts).unwrap();
            assert_eq!(direct_call.cost, nested.cost);
            assert_eq!(direct_call.basis, nested.basis);
        }
    }
}
