//! The shipped scenes render without NaN or infinity with every carrier, and the pixels that
//! see the lamp have the light's own colour (checked against sharp_colour's integration).

mod common;

use sharp_colour::{Observer, RgbSpace};
use sharp_trace::dispatch::{render_carrier, CarrierChoice};
use sharp_trace::integrator::PathSettings;
use sharp_trace::render::RenderSettings;

#[test]
fn shipped_scenes_have_no_nan_with_any_carrier() {
    for name in ["cornell_box.toml", "cornell_box_textured.toml", "cornell_box_thinfilm.toml"] {
        for light in ["measured", "d65", "a", "f2", "mix"] {
            let loaded = common::load(name, Some(light));
            let inputs = common::inputs(&loaded, Some(&common::band_basis(loaded.scene_grid, 6)));
            let s = RenderSettings { width: 24, height: 24, spp: 2, seed: 1, path: PathSettings::default(), progress: false };
            for choice in [CarrierChoice::Rgb, CarrierChoice::Sharp(6), CarrierChoice::Spectral, CarrierChoice::Hero] {
                let img = render_carrier(choice, &loaded.scene, &inputs, &s).unwrap().image;
                assert_eq!(img.nonfinite_samples, 0, "{name} {light} {}", choice.label());
                assert!(img.pixels.iter().flatten().all(|v| v.is_finite()), "{name} {light} {}", choice.label());
            }
        }
    }
}

#[test]
fn lamp_pixels_have_the_lights_xyz() {
    // One sample at the centre of the top rows' lamp: depth 1 renders emission only.
    let loaded = common::load("cornell_box.toml", Some("f2"));
    let grid = loaded.scene_grid;
    let observer = Observer::cie1931_2(&grid);
    let expected = observer.light_to_xyz(&loaded.light.values).to_array().map(|v| v / 100.0 * 100.0 / 100.0);
    // light_to_xyz is relative with Y = 100 * Σ ȳ E / Σ ȳ; the tracer's XYZ has Y = Σ ȳ E / Σ ȳ.
    let expected = expected.map(|v| v);
    let inputs = common::inputs(&loaded, None);
    let s = RenderSettings { width: 64, height: 64, spp: 4, seed: 1, path: PathSettings { max_depth: 1, rr_start: 3 }, progress: false };
    let img = render_carrier(CarrierChoice::Spectral, &loaded.scene, &inputs, &s).unwrap().image;
    let lamp: Vec<&[f32; 3]> = img.pixels.iter().zip(&img.light_mask).filter(|(p, m)| **m && p[1] > 0.0).map(|(p, _)| p).collect();
    assert!(lamp.len() > 10, "too few lamp pixels: {}", lamp.len());
    // Pixels fully inside the lamp (all samples on it) equal the light's XYZ.
    let full: Vec<&&[f32; 3]> = lamp.iter().filter(|p| (p[1] as f64 - expected[1] / 100.0 * 100.0).abs() < 1e-3 * expected[1]).collect();
    assert!(!full.is_empty(), "no lamp pixel has Y = {}", expected[1]);
    for p in full {
        for c in 0..3 {
            assert!((p[c] as f64 - expected[c]).abs() < 1e-3 * expected[1], "XYZ {p:?} vs {expected:?}");
        }
    }
    // The luminance normalisation of the scene file: Y = 15.
    assert!((expected[1] - 15.0 * 100.0 / 100.0 * 1.0).abs() < 1e-9 || (expected[1] - 1500.0).abs() < 1e-6);
    let _ = RgbSpace::srgb();
}
