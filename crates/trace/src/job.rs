//! The steps of a render that the CLI and the demo share: where the sharp basis comes from
//! (a bundle, or a fit in process for the scene's own light and materials) and whether a
//! bundle's fit covers the scene.

use crate::TraceError;
use crate::scene_file::LoadedScene;
use crate::setup::BasisMatrices;
use sharp_basis::{FitOptions, fit_basis};
use sharp_bundle::Bundle;
use sharp_spectra::{SampledSpectrum, SpectrumKind, SpectrumSet};

/// Second-bounce pairs sampled by an in-process fit when the scene has many materials (all
/// pairs otherwise).
const FIT_MAX_PAIRS: usize = 20_000;

/// Fits a sharp basis with `m` coefficients for the scene's light and base reflectances
/// (`sharp_basis::fit_basis` with default options, second bounces included).
pub fn fit_for_scene(loaded: &LoadedScene, m: usize) -> Result<BasisMatrices, TraceError> {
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
    let q = materials.len();
    let opts = FitOptions {
        second_bounce_pairs: if q * q > FIT_MAX_PAIRS {
            FIT_MAX_PAIRS
        } else {
            0
        },
        ..FitOptions::default()
    };
    let fit = fit_basis(&lights, &materials, m, &opts)
        .map_err(|e| TraceError::Setup(format!("in-process fit with m = {m} failed: {e}")))?;
    Ok(BasisMatrices::from_nalgebra(
        grid,
        &fit.basis.basis,
        &fit.basis.pinv,
    ))
}

/// The basis of a bundle.
pub fn basis_from_bundle(bundle: &Bundle) -> BasisMatrices {
    let b = bundle.basis();
    BasisMatrices::from_nalgebra(bundle.grid(), &b.basis, &b.pinv)
}

/// Warnings for scene lights and reflectances that the bundle's fit did not include.
pub fn coverage_warnings(bundle: &Bundle, loaded: &LoadedScene) -> Vec<String> {
    let mut out = Vec::new();
    let missing_lights: Vec<&str> = loaded
        .light_sources
        .iter()
        .filter(|l| bundle.in_fit_light(l).is_none())
        .map(|s| s.as_str())
        .collect();
    if !missing_lights.is_empty() {
        out.push(format!(
            "the bundle's fit did not include the light {} (fitted: {}); sharp colours may be less accurate",
            missing_lights.join(", "),
            bundle.lights().iter().map(|l| l.name.as_str()).collect::<Vec<_>>().join(", ")
        ));
    }
    let missing: Vec<&str> = loaded
        .base_reflectances
        .iter()
        .filter(|s| bundle.in_fit_material(&s.name).is_none())
        .map(|s| s.name.as_str())
        .collect();
    if !missing.is_empty() {
        let shown: Vec<&str> = missing.iter().take(5).copied().collect();
        out.push(format!(
            "the bundle's fit did not include {} of the scene's {} reflectances ({}{}); sharp colours may be less accurate",
            missing.len(),
            loaded.base_reflectances.len(),
            shown.join(", "),
            if missing.len() > shown.len() { ", ..." } else { "" }
        ));
    }
    out
}
