//! Paths do not depend on the carrier: for the same random stream, every carrier visits the
//! same surface points in the same order (recorded by the integrator and compared).

mod common;

use sharp_trace::carrier::{Carrier, Hero, Rgb, Sharp, Spectral};
use sharp_trace::integrator::{PathSettings, trace_path};
use sharp_trace::rng::PathRng;
use sharp_trace::scene_file::LoadedScene;

fn visits<C: Carrier>(loaded: &LoadedScene, tables: &C::Tables) -> Vec<Vec<[f32; 3]>> {
    let scene = &loaded.scene;
    let settings = PathSettings {
        max_depth: 8,
        rr_start: 2,
    };
    let mut all = Vec::new();
    for pixel in 0..400u64 {
        for sample in 0..4u64 {
            let mut rng = PathRng::new(5, pixel, sample);
            let u_lambda = rng.next_f32();
            let (x, y) = (
                (pixel % 20) as f32 * 5.0 + rng.next_f32(),
                (pixel / 20) as f32 * 5.0 + rng.next_f32(),
            );
            let ray = scene.camera.ray(x, y, 100, 100);
            let mut rec: Vec<[f32; 3]> = Vec::new();
            trace_path::<C, _>(scene, tables, ray, u_lambda, &mut rng, &settings, &mut rec);
            all.push(rec);
        }
    }
    all
}

fn check(name: &str) {
    let loaded = common::load(name, Some("a"));
    let inputs = common::inputs(&loaded, Some(&common::band_basis(loaded.scene_grid, 8)));
    let rgb = visits::<Rgb>(&loaded, &Rgb::tables(&inputs).unwrap());
    let sharp = visits::<Sharp<8>>(&loaded, &Sharp::<8>::tables(&inputs).unwrap());
    let spectral = visits::<Spectral<61>>(&loaded, &Spectral::<61>::tables(&inputs).unwrap());
    let hero = visits::<Hero>(&loaded, &Hero::tables(&inputs).unwrap());
    let total: usize = rgb.iter().map(Vec::len).sum();
    // The test must see multi-bounce paths, not only camera hits.
    assert!(total > 2 * 1600, "{name}: only {total} recorded points");
    assert_eq!(rgb, sharp, "{name}: rgb vs sharp");
    assert_eq!(rgb, spectral, "{name}: rgb vs spectral");
    assert_eq!(rgb, hero, "{name}: rgb vs hero");
}

#[test]
fn all_carriers_visit_the_same_points_in_the_cornell_box() {
    check("cornell_box.toml");
}

#[test]
fn all_carriers_visit_the_same_points_with_textures_and_thin_film() {
    check("cornell_box_textured.toml");
    check("cornell_box_thinfilm.toml");
}
