//! Synthetic spectra for unit tests: smooth seeded reflectances, a smooth daylight-like light,
//! a warm incandescent-like light and a spiky fluorescent-like light, on 400:700:10.

use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub const N: usize = 31;

pub fn wavelength(i: usize) -> f64 {
    400.0 + 10.0 * i as f64
}

/// q smooth reflectances in (0.02, 0.98): sums of a few sigmoids and bumps.
pub fn materials(q: usize, seed: u64) -> DMatrix<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut s = DMatrix::zeros(N, q);
    for c in 0..q {
        let base: f64 = rng.random_range(0.05..0.5);
        let edge: f64 = rng.random_range(420.0..680.0);
        let width: f64 = rng.random_range(10.0..60.0);
        let amp: f64 = rng.random_range(-0.4..0.5);
        let bump_at: f64 = rng.random_range(400.0..700.0);
        let bump_w: f64 = rng.random_range(20.0..80.0);
        let bump: f64 = rng.random_range(-0.2..0.3);
        for i in 0..N {
            let x = wavelength(i);
            let v = base
                + amp / (1.0 + (-(x - edge) / width).exp())
                + bump * (-((x - bump_at) / bump_w).powi(2)).exp();
            s[(i, c)] = v.clamp(0.02, 0.98);
        }
    }
    s
}

/// Three lights as columns: smooth daylight-like, warm (Planck 2856 K), spiky fluorescent.
pub fn lights() -> DMatrix<f64> {
    DMatrix::from_fn(N, 3, |i, c| {
        let x = wavelength(i);
        match c {
            0 => 1.0 + 0.25 * ((x - 460.0) / 60.0).sin() - 0.1 * ((x - 550.0) / 100.0).powi(2),
            1 => planck(x, 2856.0) / planck(560.0, 2856.0),
            _ => {
                let broad = 0.3 + 0.5 * (-((x - 590.0) / 70.0).powi(2)).exp();
                let spikes = [(440.0, 2.0), (550.0, 3.0), (580.0, 1.5)];
                broad
                    + spikes
                        .iter()
                        .map(|(w, a)| a * (-((x - w) / 6.0).powi(2)).exp())
                        .sum::<f64>()
            }
        }
    })
}

fn planck(nm: f64, t: f64) -> f64 {
    let l = nm * 1e-9;
    1.0 / (l.powi(5) * ((1.438_776_9e-2 / (l * t)).exp() - 1.0))
}
