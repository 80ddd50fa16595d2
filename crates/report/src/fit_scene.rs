//! Fitting the bases a demo light needs, through the library's one fit pipeline
//! ([`sharp_pipeline::run_fit`]): the scene's light and base reflectances, the
//! two-bounce-aware reduced solver (or Drew-Finlayson, the published baseline), evaluated with
//! Lab after Bradford adaptation to D65.

use crate::DemoError;
use sharp_basis::evaluate::{Baseline, LabReference};
use sharp_basis::{CandidateScorer, FitObjective, Solver};
use sharp_colour::Observer;
use sharp_pipeline::scene::scene_request;
use sharp_pipeline::{FitRun, MChoice, PreviewScorer, run_fit_scored};
use sharp_trace::scene_file::LoadedScene;

/// Fits `m` coefficients with `solver` for the scene's light and materials, evaluates it
/// (`pairs` two-bounce pairs, Lab after Bradford adaptation to D65, the RGB and PCA
/// baselines) and builds its bundle.
pub fn fit_scene(
    loaded: &LoadedScene,
    observer: &Observer,
    m: usize,
    solver: Solver,
    pairs: usize,
) -> Result<FitRun, DemoError> {
    let mut req = scene_request(loaded, MChoice::Fixed(m));
    // The demo fits the scene's own sets with the solver's exhaustive pair handling.
    req.fit.second_bounce_pairs = 0;
    req.fit.solver = solver;
    req.observer = observer.clone();
    req.eval.lab_reference = LabReference::D65Adapted;
    req.eval.two_bounce_pairs = pairs;
    req.eval.baselines = vec![Baseline::Rgb, Baseline::Pca];
    req.drew_finlayson_baseline = false;
    let preview = match req.fit.objective {
        FitObjective::Perceptual => Some(PreviewScorer::new(loaded, observer).map_err(|e| {
            DemoError(format!(
                "preview of {} under {}: {e}",
                loaded.name, loaded.light.name
            ))
        })?),
        FitObjective::Spectral => None,
    };
    let scorer = preview.as_ref().map(|s| s as &dyn CandidateScorer);
    run_fit_scored(&req, &mut |_| {}, scorer).map_err(|e| {
        DemoError(format!(
            "fitting m = {m} ({}) under {}: {e}",
            solver.name(),
            loaded.light.name
        ))
    })
}
