//! `fit --scene` gives a bundle that covers the scene: rendering the scene with it warns about
//! nothing, while a bundle fitted for another light is reported.

use sharp_pipeline::scene::{coverage_warnings, scene_request};
use sharp_pipeline::{FitRequest, MChoice, run_fit};
use sharp_spectra::{Grid, SpectrumKind, SpectrumSet, library};
use sharp_trace::scene_file::{LoadOptions, load_scene};
use std::path::Path;

fn scene(light: &str) -> sharp_trace::scene_file::LoadedScene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/scenes/cornell_box.toml");
    let opts = LoadOptions {
        grid: Grid::default(),
        light: Some(light.into()),
        observer: "cie1931-2".into(),
    };
    load_scene(&path, &opts).unwrap()
}

#[test]
fn a_scene_fit_covers_its_scene_and_another_light_is_reported() {
    for light in ["a", "mix"] {
        let loaded = scene(light);
        let mut req = scene_request(&loaded, MChoice::Fixed(3));
        req.eval.two_bounce_pairs = 10;
        let run = run_fit(&req, &mut |_| {}).unwrap();
        let warnings = coverage_warnings(&run.bundle, &loaded);
        assert!(warnings.is_empty(), "{light}: {warnings:?}");
        // Every base reflectance of the scene is in the fit.
        assert_eq!(run.report.materials.len(), loaded.base_reflectances.len());
    }

    let loaded = scene("a");
    let grid = Grid::default();
    let mut lights = SpectrumSet::new(grid, SpectrumKind::Illuminant);
    lights
        .spectra
        .push(library::illuminant("D65", &grid).unwrap());
    let (_, materials) = sharp_pipeline::scene::scene_sets(&loaded);
    let mut req = FitRequest::new(lights, materials, MChoice::Fixed(3));
    req.eval.two_bounce_pairs = 10;
    let run = run_fit(&req, &mut |_| {}).unwrap();
    let warnings = coverage_warnings(&run.bundle, &loaded);
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains("did not include the light A"),
        "{warnings:?}"
    );
}
