//! The render benchmark: every carrier on the same paths in one process, timed, and compared
//! with the spectral reference per pixel (CIEDE2000, emitter pixels excluded).

use crate::compare::render_de_map;
use serde::Serialize;
use sharp_model::{ErrorStats, error_stats_of_present};
use sharp_trace::TraceError;
use sharp_trace::carrier::CarrierInputs;
use sharp_trace::dispatch::{CarrierChoice, render_carrier};
use sharp_trace::render::{RenderSettings, XyzImage};
use sharp_trace::scene::Scene;

/// One carrier's row of the benchmark.
#[derive(Clone, Debug, Serialize)]
pub struct CarrierResult {
    /// `rgb`, `sharp`, `spectral` or `hero`.
    pub carrier: String,
    /// Number of sharp coefficients (sharp only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub m: Option<usize>,
    /// Wall time of the render (the fastest of the repeats).
    pub seconds: f64,
    /// seconds / seconds of RGB.
    pub relative_cost: f64,
    /// CIEDE2000 against the spectral render (`None` when no pixel is comparable).
    pub de00: Option<ErrorStats>,
    /// Samples dropped as NaN/inf (reported, not serialised in the table).
    #[serde(skip)]
    pub nonfinite_samples: u64,
    /// The image (not serialised).
    #[serde(skip)]
    pub image: Option<XyzImage>,
}

/// The benchmark report, in the JSON shape of `sharp bench render --json`.
#[derive(Clone, Debug, Serialize)]
pub struct BenchReport {
    /// Scene name.
    pub scene: String,
    /// Samples per pixel.
    pub spp: u32,
    /// [width, height].
    pub size: [u32; 2],
    /// One row per carrier, RGB first.
    pub carriers: Vec<CarrierResult>,
}

/// A carrier to benchmark with its inputs (sharp carriers differ in their basis).
pub struct BenchCase {
    /// The carrier.
    pub choice: CarrierChoice,
    /// Its inputs.
    pub inputs: CarrierInputs,
}

/// Renders every case `repeats` times (rounds over all cases, so slow drifts of machine load
/// hit every carrier alike), keeps the fastest time of each, and compares each image with the
/// spectral case. Requires one `rgb` and one `spectral` case.
pub fn bench_render(
    scene_name: &str,
    scene: &Scene,
    cases: &[BenchCase],
    settings: &RenderSettings,
    repeats: u32,
    light_xyz: [f64; 3],
    mut on_done: impl FnMut(&str, f64),
) -> Result<BenchReport, TraceError> {
    let need = |k: &str| {
        cases
            .iter()
            .position(|c| c.choice.kind() == k)
            .ok_or_else(|| TraceError::Setup(format!("bench needs a {k} carrier")))
    };
    let rgb = need("rgb")?;
    let spectral = need("spectral")?;
    let mut best = vec![f64::INFINITY; cases.len()];
    let mut images: Vec<Option<XyzImage>> = vec![None; cases.len()];
    for _ in 0..repeats.max(1) {
        for (i, c) in cases.iter().enumerate() {
            let r = render_carrier(c.choice, scene, &c.inputs, settings)?;
            best[i] = best[i].min(r.seconds);
            on_done(&c.choice.label(), r.seconds);
            images[i] = Some(r.image);
        }
    }
    let images: Vec<XyzImage> = images
        .into_iter()
        .map(|i| i.expect("rendered at least once"))
        .collect();
    let reference = &images[spectral];
    let carriers = cases
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let de = render_de_map(reference, &images[i].pixels, light_xyz);
            CarrierResult {
                carrier: c.choice.kind().to_string(),
                m: match c.choice {
                    CarrierChoice::Sharp(m) => Some(m),
                    _ => None,
                },
                seconds: best[i],
                relative_cost: best[i] / best[rgb],
                de00: error_stats_of_present(&de),
                nonfinite_samples: images[i].nonfinite_samples,
                image: Some(images[i].clone()),
            }
        })
        .collect();
    Ok(BenchReport {
        scene: scene_name.to_string(),
        spp: settings.spp,
        size: [settings.width, settings.height],
        carriers,
    })
}
