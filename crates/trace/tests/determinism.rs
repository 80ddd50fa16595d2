//! The same seed gives the same image: across runs and across thread counts.

mod common;

use sharp_trace::dispatch::{CarrierChoice, render_carrier};
use sharp_trace::integrator::PathSettings;
use sharp_trace::render::RenderSettings;

#[test]
fn identical_images_for_one_and_two_threads() {
    let loaded = common::load("cornell_box.toml", None);
    let inputs = common::inputs(&loaded, Some(&common::band_basis(loaded.scene_grid, 6)));
    let s = RenderSettings {
        width: 40,
        height: 30,
        spp: 3,
        seed: 9,
        path: PathSettings::default(),
        progress: false,
    };
    for choice in [
        CarrierChoice::Rgb,
        CarrierChoice::Sharp(6),
        CarrierChoice::Spectral,
        CarrierChoice::Hero,
    ] {
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                render_carrier(choice, &loaded.scene, &inputs, &s)
                    .unwrap()
                    .image
            })
        };
        let one = run(1);
        let two = run(2);
        let again = run(2);
        assert_eq!(one, two, "{}: 1 vs 2 threads", choice.label());
        assert_eq!(two, again, "{}: two runs", choice.label());
        assert!(
            one.pixels.iter().any(|p| p[1] > 0.0),
            "{}: image is black",
            choice.label()
        );
    }
}

#[test]
fn a_different_seed_gives_a_different_image() {
    let loaded = common::load("cornell_box.toml", None);
    let inputs = common::inputs(&loaded, None);
    let mut s = RenderSettings {
        width: 24,
        height: 24,
        spp: 2,
        seed: 1,
        path: PathSettings::default(),
        progress: false,
    };
    let a = render_carrier(CarrierChoice::Rgb, &loaded.scene, &inputs, &s)
        .unwrap()
        .image;
    s.seed = 2;
    let b = render_carrier(CarrierChoice::Rgb, &loaded.scene, &inputs, &s)
        .unwrap()
        .image;
    assert_ne!(a.pixels, b.pixels);
}
