//! Scenes and bundles: the fit request of a loaded scene, and whether a bundle's fit covers
//! the lights and reflectances a scene uses (a basis used outside its fit can be worse than
//! RGB, so every tool that renders with a bundle says so).

use crate::error::PipelineError;
use crate::provenance::{hash_file, hash_set};
use crate::request::{FitRequest, MChoice};
use sharp_basis::FitObjective;
use sharp_bundle::Bundle;
use sharp_spectra::{Grid, SampledSpectrum, SpectrumKind, SpectrumSet};
use sharp_trace::scene::Surface;
use sharp_trace::scene_file::{LoadOptions, LoadedScene, load_scene};
use std::path::Path;

/// Second-bounce pairs the solver samples when a scene has many materials (it uses all
/// pairs otherwise).
pub const SCENE_MAX_SOLVER_PAIRS: usize = 20_000;

/// Film thicknesses sampled per thin-film material (evenly over its range).
pub const THIN_FILM_THICKNESSES: usize = 8;
/// Incidence cosines sampled per thickness (evenly over 0.2..=1, the angles a render meets
/// most).
pub const THIN_FILM_ANGLES: usize = 5;

/// The reflectances the scene's thin-film materials produce over the thicknesses and angles
/// the renderer meets, named `<material>:thin-film t=<nm> cos=<cosine>`.
pub fn thin_film_spectra(loaded: &LoadedScene) -> Vec<SampledSpectrum> {
    let grid = loaded.scene_grid;
    let mut out = Vec::new();
    for material in &loaded.scene.materials {
        let Surface::ThinFilm(film) = &material.surface else {
            continue;
        };
        for ti in 0..THIN_FILM_THICKNESSES {
            let f = ti as f32 / (THIN_FILM_THICKNESSES - 1) as f32;
            let t = film.thickness_min_nm + f * (film.thickness_max_nm - film.thickness_min_nm);
            for ai in 0..THIN_FILM_ANGLES {
                let cos = 0.2 + 0.8 * ai as f32 / (THIN_FILM_ANGLES - 1) as f32;
                let values = grid
                    .wavelengths()
                    .iter()
                    .map(|&w| film.reflectance(w as f32, t, cos) as f64)
                    .collect();
                out.push(SampledSpectrum::new(
                    format!("{}:thin-film t={t:.0}nm cos={cos:.2}", material.name),
                    grid,
                    values,
                ));
            }
        }
    }
    out
}

/// The scene's light and every reflectance it renders (base reflectances, texture chips, and
/// the thin-film spectra of [`thin_film_spectra`]) as spectrum sets: a scene fit's inputs.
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
    materials.spectra.extend(thin_film_spectra(loaded));
    (lights, materials)
}

/// Smallest weight of a scene reflectance relative to the largest, so a reflectance the
/// scene barely shows still counts a little.
pub const SCENE_WEIGHT_FLOOR: f64 = 1e-6;

/// How much of the scene each reflectance of [`scene_sets`]' materials covers: the surface
/// area of the materials showing it, a texture's area shared equally among the chips it is
/// made of (its mixtures draw chips uniformly), a thin film's area shared among its sampled
/// spectra. Walls then count as much as the thousands of texels beside them, as they do in
/// the rendered image. Floored at [`SCENE_WEIGHT_FLOOR`] of the largest.
pub fn scene_material_weights(loaded: &LoadedScene, materials: &SpectrumSet) -> Vec<f64> {
    let areas = loaded.material_areas();
    let mut by_name: std::collections::BTreeMap<&str, f64> = std::collections::BTreeMap::new();
    for (i, bases) in loaded.material_bases.iter().enumerate() {
        let a = areas.get(i).copied().unwrap_or(0.0);
        for b in bases {
            *by_name.entry(b.as_str()).or_default() += a / bases.len() as f64;
        }
    }
    let per_film = (THIN_FILM_THICKNESSES * THIN_FILM_ANGLES) as f64;
    for (i, material) in loaded.scene.materials.iter().enumerate() {
        if let Surface::ThinFilm(_) = material.surface {
            let a = areas.get(i).copied().unwrap_or(0.0);
            *by_name.entry(material.name.as_str()).or_default() += a / per_film;
        }
    }
    let raw: Vec<f64> = materials
        .spectra
        .iter()
        .map(|s| {
            let film = s.name.split_once(":thin-film").map(|(m, _)| m);
            by_name.get(film.unwrap_or(&s.name)).copied().unwrap_or(0.0)
        })
        .collect();
    let max = raw.iter().cloned().fold(0.0, f64::max);
    if !(max > 0.0 && max.is_finite()) {
        return vec![1.0; raw.len()];
    }
    raw.iter()
        .map(|w| w.max(SCENE_WEIGHT_FLOOR * max))
        .collect()
}

/// A request fitting exactly the scene's light and reflectances, each reflectance weighted by
/// the area it covers ([`scene_material_weights`]; set `fit.material_weights = None` for
/// equal weights), with the perceptual objective (linearised CIEDE2000, nested in m; callers
/// that have the scene score its candidate transforms with [`crate::PreviewScorer`], else
/// the path check of `sharp_basis::path_check` chooses), and the inputs named
/// `scene:<name> light` and `scene:<name> reflectances`.
///
/// Measured on the textured Cornell box (`sharp bench render
/// config/scenes/cornell_box_textured.toml --light a --m 6,7,8,9 --spp 8 --size 256x256`, dE00
/// against spectral on the same paths, Lab adapted to D65): render p99 1.17, 0.48, 0.29, 0.29
/// at m = 6..9 under A.
pub fn scene_request(loaded: &LoadedScene, m: MChoice) -> FitRequest {
    let (lights, materials) = scene_sets(loaded);
    let weights = scene_material_weights(loaded, &materials);
    let q = materials.len();
    let inputs = vec![
        hash_set(&format!("scene:{} light", loaded.name), &lights),
        hash_set(&format!("scene:{} reflectances", loaded.name), &materials),
    ];
    let mut req = FitRequest::new(lights, materials, m);
    req.fit.material_weights = Some(weights);
    req.fit.objective = FitObjective::Perceptual;
    if q * q > SCENE_MAX_SOLVER_PAIRS {
        req.fit.second_bounce_pairs = SCENE_MAX_SOLVER_PAIRS;
    }
    req.inputs = Some(inputs);
    req
}

/// The request of `sharp fit --scene`: the scene file loaded on `grid` with `light` (the
/// scene's default when `None`), its fit request, and the scene file's hash first among the
/// inputs. Returns the scene's load warnings and the loaded scene too (a
/// [`crate::PreviewScorer`] renders it).
pub fn scene_file_request(
    scene: &Path,
    light: Option<String>,
    grid: &Grid,
    observer: &str,
    m: MChoice,
) -> Result<(FitRequest, Vec<String>, LoadedScene), PipelineError> {
    let opts = LoadOptions {
        grid: *grid,
        light,
        observer: observer.to_string(),
    };
    let loaded = load_scene(scene, &opts).map_err(|e| PipelineError::Invalid(e.to_string()))?;
    let warnings = loaded.warnings.iter().map(|w| w.to_string()).collect();
    let mut req = scene_request(&loaded, m);
    let file = hash_file(&scene.to_string_lossy())?;
    req.inputs.get_or_insert_with(Vec::new).insert(0, file);
    Ok((req, warnings, loaded))
}

/// Warnings for scene lights and reflectances that the bundle's fit did not include.
pub fn coverage_warnings(bundle: &Bundle, loaded: &LoadedScene) -> Vec<String> {
    let mut out = Vec::new();
    // The scene's light itself (what `fit --scene` fits, named by the scene's light choice)
    // covers every source it is made of.
    let light_fitted = bundle.in_fit_light(&loaded.light.name).is_some();
    let missing_lights: Vec<&str> = loaded
        .light_sources
        .iter()
        .filter(|l| !light_fitted && bundle.in_fit_light(l).is_none())
        .map(|s| s.as_str())
        .collect();
    if !missing_lights.is_empty() {
        out.push(format!(
            "the bundle's fit did not include the light {} (fitted: {}); sharp colours may be \
             less accurate",
            missing_lights.join(", "),
            bundle
                .lights()
                .iter()
                .map(|l| l.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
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
            "the bundle's fit did not include {} of the scene's {} reflectances ({}{}); sharp \
             colours may be less accurate",
            missing.len(),
            loaded.base_reflectances.len(),
            shown.join(", "),
            if missing.len() > shown.len() {
                ", ..."
            } else {
                ""
            }
        ));
    }
    out
}
