//! The shipped scenes render without NaN or infinity with every carrier, and the pixels that
//! see the lamp have the light's own colour (checked against sharp_colour's integration).

mod common;

use sharp_colour::{Observer, RgbSpace};
use sharp_trace::dispatch::{CarrierChoice, render_carrier};
use sharp_trace::integrator::PathSettings;
use sharp_trace::render::RenderSettings;

#[test]
fn shipped_scenes_have_no_nan_with_any_carrier() {
    for name in [
        "cornell_box.toml",
        "cornell_box_textured.toml",
        "cornell_box_thinfilm.toml",
    ] {
        for light in ["measured", "d65", "a", "f2", "mix"] {
            let loaded = common::load(name, Some(light));
            let inputs = common::inputs(&loaded, Some(&common::band_basis(loaded.scene_grid, 6)));
            let s = RenderSettings {
                width: 24,
                height: 24,
                spp: 2,
                seed: 1,
                path: PathSettings::default(),
                progress: false,
            };
            for choice in [
                CarrierChoice::Rgb,
                CarrierChoice::Sharp(6),
                CarrierChoice::Spectral,
                CarrierChoice::Hero,
            ] {
                let img = render_carrier(choice, &loaded.scene, &inputs, &s)
                    .unwrap()
                    .image;
                assert_eq!(
                    img.nonfinite_samples,
                    0,
                    "{name} {light} {}",
                    choice.label()
                );
                assert!(
                    img.pixels.iter().flatten().all(|v| v.is_finite()),
                    "{name} {light} {}",
                    choice.label()
                );
            }
        }
    }
}

#[test]
fn lamp_pixels_have_the_lights_xyz() {
    // Depth 1 renders emission only; pixels whose every sample lands on the lamp must equal
    // the light's XYZ from sharp_colour (light_to_xyz has k = 100 / Σ ȳ, the tracer 1 / Σ ȳ).
    let loaded = common::load("cornell_box.toml", Some("f2"));
    let observer = Observer::cie1931_2(&loaded.scene_grid);
    let expected = observer
        .light_to_xyz(&loaded.light.values)
        .to_array()
        .map(|v| v / 100.0);
    // The scene file normalises every light to Y = 15.
    assert!((expected[1] - 15.0).abs() < 1e-9, "{expected:?}");
    let s = RenderSettings {
        width: 64,
        height: 64,
        spp: 4,
        seed: 1,
        path: PathSettings {
            max_depth: 1,
            rr_start: 3,
        },
        progress: false,
    };
    for choice in [CarrierChoice::Spectral, CarrierChoice::Rgb] {
        let img = render_carrier(choice, &loaded.scene, &common::inputs(&loaded, None), &s)
            .unwrap()
            .image;
        let full: Vec<&[f32; 3]> = img
            .pixels
            .iter()
            .filter(|p| (p[1] as f64 - 15.0).abs() < 1e-3)
            .collect();
        assert!(
            full.len() > 4,
            "{}: {} full lamp pixels",
            choice.label(),
            full.len()
        );
        for p in full {
            for c in 0..3 {
                assert!(
                    (p[c] as f64 - expected[c]).abs() < 2e-3 * expected[1],
                    "{}: XYZ {p:?} vs {expected:?}",
                    choice.label()
                );
            }
        }
        // Everything else is black at depth 1 (no other emitters).
        assert!(
            img.pixels
                .iter()
                .zip(&img.light_mask)
                .all(|(p, m)| *m || p[1] < 15.0)
        );
    }
    let _ = RgbSpace::srgb();
}
