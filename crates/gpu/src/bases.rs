//! Where the sharp bases come from: `.sharp` files, or a fit in process for the lights and
//! materials of the test.
//!
//! The in-process fit is `sharp_basis::fit_basis` with its default options except one-bounce
//! signals (neither scene has interreflection), on exactly the scene's lights and fit materials
//! (the quad: its 1,293 ColorChecker and Munsell chips; the Cornell box: the scene file's base
//! reflectances, the materials and chip sets before mixing), turned into a bundle by
//! `Bundle::from_fit` (D65, Bradford) so that M comes from the same code path as a `sharp fit` bundle. Its fit report
//! is not evaluated (a note says so); the bench measures the errors itself.

use crate::GpuError;
use crate::scene::SceneSpectra;
use sharp_basis::{BounceErrors, ErrorStats, FitOptions, FitReport, LightErrors, fit_basis};
use sharp_bundle::{Bundle, BundleOptions};
use sharp_colour::Observer;
use sharp_spectra::{SampledSpectrum, SpectrumKind, SpectrumSet};
use std::collections::BTreeMap;
use std::path::Path;

/// Reads a bundle and checks that it is on the scene's grid.
pub fn read_bundle(path: &Path, scene: &impl SceneSpectra) -> Result<Bundle, GpuError> {
    let b = Bundle::read(path).map_err(|e| GpuError::Input(e.to_string()))?;
    if b.grid() != scene.grid() {
        return Err(GpuError::Input(format!(
            "bundle {} is on grid {}; the GPU bench shades on {} (61 samples)",
            path.display(),
            b.grid(),
            scene.grid()
        )));
    }
    Ok(b)
}

/// Fits an m-coefficient basis for the scene's lights and fit materials.
pub fn fit_bundle(scene: &impl SceneSpectra, m: usize) -> Result<Bundle, GpuError> {
    let grid = scene.grid();
    let lights = SpectrumSet {
        grid,
        kind: SpectrumKind::Illuminant,
        spectra: scene
            .lights()
            .into_iter()
            .map(|(n, v)| SampledSpectrum::new(n.to_string(), grid, v.to_vec()))
            .collect(),
    };
    let materials = SpectrumSet {
        grid,
        kind: SpectrumKind::Reflectance,
        spectra: scene
            .fit_materials()
            .into_iter()
            .map(|(n, v)| SampledSpectrum::new(n.to_string(), grid, v.to_vec()))
            .collect(),
    };
    let opts = FitOptions {
        bounces: 1,
        ..FitOptions::default()
    };
    let outcome = fit_basis(&lights, &materials, m, &opts)
        .map_err(|e| GpuError::Fit(format!("m = {m}: {e}")))?;
    let zero = ErrorStats {
        median: 0.0,
        p99: 0.0,
        max: 0.0,
        count: 0,
    };
    let light_names: Vec<String> = lights.spectra.iter().map(|s| s.name.clone()).collect();
    let report = FitReport {
        solver: outcome.solver.name().into(),
        m,
        cond_t: outcome.cond_t,
        bounces: 1,
        two_bounce_weight: opts.two_bounce_weight,
        lab_reference: "light-white".into(),
        observer: "cie1931-2".into(),
        per_light: light_names
            .iter()
            .map(|l| LightErrors {
                light: l.clone(),
                sharp: BounceErrors {
                    one_bounce: zero,
                    two_bounce: None,
                },
                baselines: BTreeMap::new(),
            })
            .collect(),
        lights: light_names,
        materials: materials.spectra.iter().map(|s| s.name.clone()).collect(),
        cost: outcome.cost,
        seconds: None,
        inputs: Vec::new(),
        auto_m: None,
        notes: vec![
            "fitted in process by sharp bench gpu; errors not evaluated here (the bench measures them)"
                .into(),
        ],
        constraint: None,
    };
    let bundle_opts = BundleOptions {
        embed_spectra: false,
        ..BundleOptions::default()
    };
    Bundle::from_fit(
        &outcome.basis,
        &lights,
        &materials,
        &Observer::cie1931_2(&grid),
        report,
        &bundle_opts,
    )
    .map_err(|e| GpuError::Fit(format!("m = {m}: bundle: {e}")))
}
