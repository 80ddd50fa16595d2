//! Fitting the bases a demo light needs, through the library's one fit pipeline
//! ([`sharp_pipeline::run_fit_scored`]): the scene's light and base reflectances, the
//! two-bounce-aware reduced solver (or Drew-Finlayson, the published baseline), evaluated with
//! Lab after Bradford adaptation to D65. The reduced fits of one light share one
//! [`FitSeries`], so fitting m = 3..9 costs about what m = 9 alone does.

use crate::DemoError;
use sharp_basis::evaluate::{Baseline, LabReference};
use sharp_basis::{CandidateScorer, FitObjective, Solver};
use sharp_colour::Observer;
use sharp_pipeline::scene::scene_request;
use sharp_pipeline::{FitRequest, FitRun, FitSeries, MChoice, PreviewScorer, run_fit_scored};
use sharp_trace::scene_file::LoadedScene;

/// The fits of one scene under its light: every m of the reduced solver from one series,
/// Drew-Finlayson fits on their own.
pub struct SceneFits<'a> {
    loaded: &'a LoadedScene,
    req: FitRequest,
    /// The perceptual chain's scorer (a small render of the scene), built once.
    preview: Option<PreviewScorer<'a>>,
    series: Option<FitSeries>,
    m_max: usize,
}

impl<'a> SceneFits<'a> {
    /// Prepares fits of the scene's light and materials (reduced fits up to `m_max`
    /// coefficients), each evaluated on `pairs` two-bounce pairs (Lab after Bradford
    /// adaptation to D65, the RGB and PCA baselines).
    pub fn new(
        loaded: &'a LoadedScene,
        observer: &Observer,
        pairs: usize,
        m_max: usize,
    ) -> Result<SceneFits<'a>, DemoError> {
        let mut req = scene_request(loaded, MChoice::Fixed(m_max));
        // The demo fits the scene's own sets with the solver's exhaustive pair handling.
        req.fit.second_bounce_pairs = 0;
        req.fit.solver = Solver::Reduced;
        req.observer = observer.clone();
        req.eval.lab_reference = LabReference::D65Adapted;
        req.eval.two_bounce_pairs = pairs;
        req.eval.baselines = vec![Baseline::Rgb, Baseline::Pca];
        req.drew_finlayson_baseline = false;
        let preview = match req.fit.objective {
            FitObjective::Perceptual => {
                Some(PreviewScorer::new(loaded, observer).map_err(|e| {
                    DemoError(format!(
                        "preview of {} under {}: {e}",
                        loaded.name, loaded.light.name
                    ))
                })?)
            }
            FitObjective::Spectral => None,
        };
        Ok(SceneFits {
            loaded,
            req,
            preview,
            series: None,
            m_max,
        })
    }

    /// Fits `m` coefficients with `solver` and builds its bundle (reduced fits: m at most the
    /// `m_max` given to [`SceneFits::new`]).
    pub fn fit(&mut self, m: usize, solver: Solver) -> Result<FitRun, DemoError> {
        let what = |e: sharp_pipeline::PipelineError| {
            DemoError(format!(
                "fitting m = {m} ({}) under {}: {e}",
                solver.name(),
                self.loaded.light.name
            ))
        };
        let scorer = self.preview.as_ref().map(|s| s as &dyn CandidateScorer);
        if solver == Solver::Reduced {
            let series = match &mut self.series {
                Some(series) => series,
                None => self
                    .series
                    .insert(FitSeries::new(&self.req, self.m_max).map_err(what)?),
            };
            return series.run(m, &mut |_| {}, scorer).map_err(what);
        }
        let mut req = self.req.clone();
        req.m = MChoice::Fixed(m);
        req.fit.solver = solver;
        run_fit_scored(&req, &mut |_| {}, scorer).map_err(what)
    }
}
