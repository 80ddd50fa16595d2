//! Furnace test: inside a closed box whose walls all emit Le and reflect ρ (both flat), the
//! radiance of a path of at most D segments is Le (1 + ρ + ... + ρ^(D-1)) in every direction.
//! Every carrier must reproduce it: Y = Le times that sum.

mod common;

use sharp_trace::dispatch::{CarrierChoice, render_carrier};
use sharp_trace::integrator::PathSettings;
use sharp_trace::render::RenderSettings;

fn mean_y(choice: CarrierChoice, max_depth: u32, rr_start: u32) -> f64 {
    let (scene, inputs) = common::furnace(0.7, 0.5);
    let s = RenderSettings {
        width: 32,
        height: 32,
        spp: 16,
        seed: 3,
        path: PathSettings {
            max_depth,
            rr_start,
        },
        progress: false,
    };
    let img = render_carrier(choice, &scene, &inputs, &s).unwrap().image;
    assert_eq!(img.nonfinite_samples, 0);
    img.pixels.iter().map(|p| p[1] as f64).sum::<f64>() / img.pixels.len() as f64
}

#[test]
fn furnace_radiance_matches_geometric_series_for_every_carrier() {
    let (le, rho) = (0.5f64, 0.7f64);
    for depth in [1u32, 2, 6] {
        let expected: f64 = (0..depth).map(|k| le * rho.powi(k as i32)).sum();
        for choice in [
            CarrierChoice::Rgb,
            CarrierChoice::Sharp(3),
            CarrierChoice::Spectral,
            CarrierChoice::Hero,
        ] {
            // Roulette off (rr_start beyond depth): the estimate has only sampling noise.
            let y = mean_y(choice, depth, 100);
            let tol = if matches!(choice, CarrierChoice::Hero) {
                0.01
            } else {
                0.005
            };
            assert!(
                ((y - expected) / expected).abs() < tol,
                "{} depth {depth}: Y {y} vs {expected}",
                choice.label()
            );
        }
    }
}

#[test]
fn furnace_stays_unbiased_with_russian_roulette() {
    let (le, rho) = (0.5f64, 0.7f64);
    let depth = 12;
    let expected: f64 = (0..depth).map(|k| le * rho.powi(k as i32)).sum();
    let y = mean_y(CarrierChoice::Spectral, depth, 2);
    assert!(
        ((y - expected) / expected).abs() < 0.01,
        "Y {y} vs {expected}"
    );
}
