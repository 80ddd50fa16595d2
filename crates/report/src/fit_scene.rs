//! Fitting the bases a demo light needs: the scene's light and its base reflectances, fitted
//! with the two-bounce-aware reduced solver (or Drew-Finlayson, the published baseline),
//! evaluated, and written as a `.sharp` bundle.

use crate::DemoError;
use sharp_basis::evaluate::{Baseline, EvalOptions, LabReference, evaluate};
use sharp_basis::pairs::two_bounce_pairs;
use sharp_basis::{FitOptions, FitOutcome, FitReport, InputFile, LightErrors, Solver, fit_basis};
use sharp_bundle::{Bundle, BundleOptions};
use sharp_colour::Observer;
use sharp_spectra::{SampledSpectrum, SpectrumKind, SpectrumSet};
use sharp_trace::scene_file::LoadedScene;

/// The scene's light and base reflectances as spectrum sets (the fit's inputs).
pub fn scene_sets(loaded: &LoadedScene) -> (SpectrumSet, SpectrumSet) {
    let grid = loaded.scene_grid;
    let mut lights = SpectrumSet::new(grid, SpectrumKind::Illuminant);
    lights.spectra.push(SampledSpectrum::new(
        loaded.light.name.clone(),
        grid,
        loaded.light.values.clone(),
    ));
    let mut materials = SpectrumSet::new(grid, SpectrumKind::Reflectance);
    for s in &loaded.base_reflectances {
        materials
            .spectra
            .push(SampledSpectrum::new(s.name.clone(), grid, s.values.clone()));
    }
    (lights, materials)
}

/// SHA-256 (lowercase hex) of a set's sampled values, little-endian f64 in order: identifies
/// the exact data a bundle was fitted on.
fn sha256_of(set: &SpectrumSet) -> String {
    use sha2::{Digest, Sha256};
    let mut h = Sha256::new();
    for s in &set.spectra {
        for v in &s.values {
            h.update(v.to_le_bytes());
        }
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// A fitted basis with its evaluation on the fit's own colour pairs.
pub struct SceneFit {
    /// The solver's result.
    pub outcome: FitOutcome,
    /// One- and two-bounce errors per light, with the `rgb` and `pca` baselines.
    pub errors: Vec<LightErrors>,
    /// The bundle built from it.
    pub bundle: Bundle,
}

/// Fits `m` coefficients with `solver` for the scene's light and materials, evaluates it
/// (`pairs` two-bounce pairs, Lab after Bradford adaptation to D65) and builds its bundle.
pub fn fit_scene(
    loaded: &LoadedScene,
    observer: &Observer,
    m: usize,
    solver: Solver,
    pairs: usize,
) -> Result<SceneFit, DemoError> {
    let (lights, materials) = scene_sets(loaded);
    let fit_opts = FitOptions {
        solver,
        ..FitOptions::default()
    };
    let outcome = fit_basis(&lights, &materials, m, &fit_opts).map_err(|e| {
        DemoError(format!(
            "fitting m = {m} ({}) under {}: {e}",
            solver.name(),
            loaded.light.name
        ))
    })?;
    let eval_opts = EvalOptions {
        lab_reference: LabReference::D65Adapted,
        two_bounce_pairs: pairs,
        baselines: vec![Baseline::Rgb, Baseline::Pca],
        ..EvalOptions::default()
    };
    let errors =
        evaluate(&outcome.basis, &lights, &materials, observer, &eval_opts).map_err(|e| {
            DemoError(format!(
                "evaluating m = {m} under {}: {e}",
                loaded.light.name
            ))
        })?;
    let report = FitReport {
        solver: solver.name().to_string(),
        m,
        cond_t: outcome.cond_t,
        bounces: fit_opts.bounces,
        two_bounce_weight: fit_opts.two_bounce_weight,
        lab_reference: eval_opts.lab_reference.name().to_string(),
        observer: observer.name.clone(),
        per_light: errors.clone(),
        lights: lights.names().iter().map(|n| n.to_string()).collect(),
        materials: materials.names().iter().map(|n| n.to_string()).collect(),
        cost: outcome.cost,
        seconds: None,
        inputs: vec![
            InputFile {
                path: format!("scene:{} light", loaded.name),
                sha256: sha256_of(&lights),
            },
            InputFile {
                path: format!("scene:{} reflectances", loaded.name),
                sha256: sha256_of(&materials),
            },
        ],
        auto_m: None,
        notes: outcome.notes.clone(),
    };
    let bundle_opts = BundleOptions {
        tool_version: format!("sharp {}", env!("CARGO_PKG_VERSION")),
        two_bounce_pairs: two_bounce_pairs(materials.len(), pairs, eval_opts.pair_seed),
        ..BundleOptions::default()
    };
    let bundle = Bundle::from_fit(
        &outcome.basis,
        &lights,
        &materials,
        observer,
        report,
        &bundle_opts,
    )
    .map_err(|e| {
        DemoError(format!(
            "building the bundle for m = {m} under {}: {e}",
            loaded.light.name
        ))
    })?;
    Ok(SceneFit {
        outcome,
        errors,
        bundle,
    })
}
