//! A small render of the scene that scores candidate bases: what a scene fit chooses its
//! transform by.
//!
//! The fit's objectives see one and two bounces of materials drawn from the scene's list;
//! the image a user judges mixes direct and indirect light, shadows and the materials the
//! camera actually sees. A scene fit has the scene, so it scores each candidate transform of
//! the perceptual chain (see [`sharp_basis::fit`]) the way `sharp bench render` judges a
//! basis: render a preview with the sharp carrier and with the spectral carrier on the same
//! paths, and take the p99 of the per-pixel CIEDE2000 ([`sharp_trace::compare::render_de_map`]).
//! The preview uses its own seed, so it is not the image a benchmark later measures.

use crate::error::PipelineError;
use sharp_basis::CandidateScorer;
use sharp_colour::{Observer, RgbSpace};
use sharp_model::{SharpBasis, error_stats_of_present};
use sharp_trace::compare::render_de_map;
use sharp_trace::dispatch::{CarrierChoice, render_carrier};
use sharp_trace::integrator::PathSettings;
use sharp_trace::render::{RenderSettings, XyzImage};
use sharp_trace::scene_file::LoadedScene;
use sharp_trace::setup::carrier_inputs;

/// Width and height of the preview, in pixels.
pub const PREVIEW_SIZE: u32 = 128;
/// Samples per pixel of the preview.
pub const PREVIEW_SPP: u32 = 4;
/// Seed of the preview's paths (differs from the renderers' default seed 1).
pub const PREVIEW_SEED: u64 = 0x5EED_9EED;

/// Scores a candidate basis by the p99 dE00 of a preview render of `scene` against the
/// spectral render of the same paths.
pub struct PreviewScorer<'a> {
    loaded: &'a LoadedScene,
    observer: Observer,
    space: RgbSpace,
    settings: RenderSettings,
    reference: XyzImage,
    light_xyz: [f64; 3],
}

impl<'a> PreviewScorer<'a> {
    /// Renders the spectral reference of the preview once (observer on the scene's grid).
    pub fn new(loaded: &'a LoadedScene, observer: &Observer) -> Result<Self, PipelineError> {
        let settings = RenderSettings {
            width: PREVIEW_SIZE,
            height: PREVIEW_SIZE,
            spp: PREVIEW_SPP,
            seed: PREVIEW_SEED,
            path: PathSettings::default(),
            progress: false,
        };
        let space = RgbSpace::srgb();
        let setup = |e: sharp_trace::TraceError| PipelineError::Invalid(format!("preview: {e}"));
        let inputs =
            carrier_inputs(loaded, &loaded.scene_grid, observer, &space, None).map_err(setup)?;
        let reference = render_carrier(CarrierChoice::Spectral, &loaded.scene, &inputs, &settings)
            .map_err(setup)?
            .image;
        let light_xyz = observer.light_to_xyz(&loaded.light.values).to_array();
        Ok(PreviewScorer {
            loaded,
            observer: observer.clone(),
            space,
            settings,
            reference,
            light_xyz,
        })
    }
}

impl CandidateScorer for PreviewScorer<'_> {
    fn name(&self) -> String {
        format!(
            "preview render of the scene ({}x{}, {} spp, p99 dE00)",
            self.settings.width, self.settings.height, self.settings.spp
        )
    }

    fn score(&self, basis: &SharpBasis) -> Option<f64> {
        let grid = &self.loaded.scene_grid;
        let inputs =
            carrier_inputs(self.loaded, grid, &self.observer, &self.space, Some(basis)).ok()?;
        let image = render_carrier(
            CarrierChoice::Sharp(basis.m()),
            &self.loaded.scene,
            &inputs,
            &self.settings,
        )
        .ok()?
        .image;
        if image.nonfinite_samples > 0 {
            return None;
        }
        let de = render_de_map(&self.reference, &image.pixels, self.light_xyz);
        error_stats_of_present(&de).map(|s| s.p99)
    }
}
