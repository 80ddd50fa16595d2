//! Running a fit request: validate, fit (one m or the `auto` walk), evaluate on one draw of
//! two-bounce pairs, assemble the report, build the bundle with those same pairs.

use crate::error::PipelineError;
use crate::provenance::hash_set;
use crate::request::{FitRequest, MAX_M, MChoice};
use sharp_basis::auto_m::{AutoMOptions, auto_m};
use sharp_basis::evaluate::{Baseline, evaluate};
use sharp_basis::pairs::two_bounce_pairs;
use sharp_basis::{
    CandidateScorer, FitOptions, FitOutcome, NestedFitter, Solver, fit_basis, fit_basis_scored,
};
use sharp_bundle::{Bundle, BundleOptions};
use sharp_model::FitReport;
use sharp_spectra::check_light;
use std::time::Instant;

/// A step of [`run_fit`], reported to its progress callback as it starts.
#[derive(Clone, Debug, PartialEq)]
pub enum FitStage {
    /// Fitting a fixed m with the named solver.
    Fitting {
        /// The m.
        m: usize,
        /// The solver's name.
        solver: &'static str,
    },
    /// `--m auto` evaluated one m.
    AutoStep {
        /// The m just evaluated.
        m: usize,
        /// Its worst one- and two-bounce p99 over the lights.
        worst_p99: f64,
    },
    /// Fitting the Drew-Finlayson baseline at the chosen m.
    Baseline {
        /// The m.
        m: usize,
    },
    /// Evaluating the basis and its baselines.
    Evaluating {
        /// Lights x materials one-bounce signals.
        one_bounce: usize,
        /// Two-bounce pairs per light.
        two_bounce_pairs: usize,
    },
    /// Building the bundle.
    Bundling,
}

/// The result of [`run_fit`].
#[derive(Clone, Debug)]
pub struct FitRun {
    /// The solver's result at the chosen m.
    pub outcome: FitOutcome,
    /// The two-bounce material pairs (j, k) the evaluation used; the bundle stores exactly
    /// these.
    pub pairs: Vec<(usize, usize)>,
    /// The report stored in the bundle (its `per_light` is the evaluation).
    pub report: FitReport,
    /// The bundle, ready to write.
    pub bundle: Bundle,
    /// Wall-clock seconds of the whole run.
    pub seconds: f64,
}

/// Refuses an m (named `what` in the message) that no fit on a grid of `n` samples accepts:
/// outside 1..=[`MAX_M`], or not below n. Callers can check before loading any data.
pub fn check_m(m: usize, n: usize, what: &str) -> Result<(), PipelineError> {
    let top = MAX_M.min(n.saturating_sub(1));
    if m == 0 || m > top {
        return Err(PipelineError::Invalid(format!(
            "{what} = {m} is outside 1..={top}: sharp fits at most {MAX_M} coefficients, \
             and fewer than the grid's {n} samples"
        )));
    }
    Ok(())
}

/// Refuses a request that cannot succeed, before any work starts.
pub fn validate(req: &FitRequest) -> Result<(), PipelineError> {
    let invalid = |s: String| Err(PipelineError::Invalid(s));
    if req.lights.is_empty() {
        return invalid("no lights to fit".into());
    }
    if req.materials.is_empty() {
        return invalid("no materials to fit".into());
    }
    if req.materials.grid != req.lights.grid || req.observer.grid != req.lights.grid {
        return invalid(format!(
            "lights ({}), materials ({}) and observer ({}) must be on one grid",
            req.lights.grid, req.materials.grid, req.observer.grid
        ));
    }
    for light in &req.lights.spectra {
        check_light(light).map_err(PipelineError::Light)?;
    }
    let n = req.lights.grid.len();
    let check_m = |m: usize, what: &str| check_m(m, n, what);
    match req.m {
        MChoice::Fixed(m) => check_m(m, "m")?,
        MChoice::Auto {
            target_de,
            m_min,
            m_max,
        } => {
            if !(target_de.is_finite() && target_de > 0.0) {
                return invalid(format!(
                    "target dE00 must be a positive number, got {target_de}"
                ));
            }
            check_m(m_min, "m_min")?;
            check_m(m_max, "m_max")?;
            if m_min > m_max {
                return invalid(format!("empty m range {m_min}..={m_max}"));
            }
        }
    }
    Ok(())
}

/// Runs `req`: the one fit pipeline of the workspace. `progress` is called as each stage
/// starts.
pub fn run_fit(
    req: &FitRequest,
    progress: &mut dyn FnMut(FitStage),
) -> Result<FitRun, PipelineError> {
    run_fit_scored(req, progress, None)
}

/// [`run_fit`] with the perceptual chain's candidates scored by `scorer` (e.g.
/// [`crate::PreviewScorer`], a small render of the scene) instead of the path check.
/// `--m auto` walks are not scored this way (they use the path check).
pub fn run_fit_scored(
    req: &FitRequest,
    progress: &mut dyn FnMut(FitStage),
    scorer: Option<&dyn CandidateScorer>,
) -> Result<FitRun, PipelineError> {
    run_fit_with(req, progress, scorer, None)
}

/// The solver options a request fits with: its own, measuring in the evaluation's Lab (the
/// perceptual objective minimises what is judged).
fn fit_options(req: &FitRequest) -> FitOptions {
    FitOptions {
        lab_reference: req.eval.lab_reference,
        ..req.fit.clone()
    }
}

/// Fits of one request at several fixed m (e.g. m = 3..9 for a table) sharing one
/// [`NestedFitter`]: its data preparation, and each m's nested fit and perceptual chain as the
/// next one's start, so fitting m = 3..9 costs about what fitting m = 9 alone does. Each fit
/// is what [`run_fit_scored`] returns for the request at that m.
pub struct FitSeries {
    req: FitRequest,
    fitter: NestedFitter,
}

impl FitSeries {
    /// Prepares fits of `req` (its `m` is ignored) at up to `m_max` coefficients.
    pub fn new(req: &FitRequest, m_max: usize) -> Result<FitSeries, PipelineError> {
        let mut req = req.clone();
        req.m = MChoice::Fixed(m_max);
        validate(&req)?;
        let fitter = NestedFitter::new(&req.lights, &req.materials, m_max, &fit_options(&req))
            .map_err(|source| PipelineError::Fit { m: m_max, source })?;
        Ok(FitSeries { req, fitter })
    }

    /// The request's fit at `m` (at most the series' `m_max`); calls with increasing m reuse
    /// the earlier ones' work. One series is scored one way: a different scorer restarts the
    /// chain.
    pub fn run(
        &mut self,
        m: usize,
        progress: &mut dyn FnMut(FitStage),
        scorer: Option<&dyn CandidateScorer>,
    ) -> Result<FitRun, PipelineError> {
        if m == 0 || m > self.fitter.m_max() {
            return Err(PipelineError::Invalid(format!(
                "m = {m} is outside this fit series' 1..={}",
                self.fitter.m_max()
            )));
        }
        self.req.m = MChoice::Fixed(m);
        run_fit_with(&self.req, progress, scorer, Some(&mut self.fitter))
    }
}

/// [`run_fit_scored`], fitting a fixed m with `fitter` when given (built by
/// [`FitSeries::new`] from this request) instead of a fresh one.
fn run_fit_with(
    req: &FitRequest,
    progress: &mut dyn FnMut(FitStage),
    scorer: Option<&dyn CandidateScorer>,
    fitter: Option<&mut NestedFitter>,
) -> Result<FitRun, PipelineError> {
    validate(req)?;
    let started = Instant::now();
    let (lights, materials) = (&req.lights, &req.materials);

    // One draw of two-bounce pairs for everything below: the auto walk, the evaluation and
    // the bundle's PAIR section.
    let pairs = match &req.eval.explicit_pairs {
        Some(p) => p.clone(),
        None => two_bounce_pairs(
            materials.len(),
            req.eval.two_bounce_pairs,
            req.eval.pair_seed,
        ),
    };
    let mut eval = req.eval.clone();
    eval.explicit_pairs = Some(pairs.clone());
    let fit_opts = fit_options(req);

    let (outcome, auto_report) = match req.m {
        MChoice::Fixed(m) => {
            progress(FitStage::Fitting {
                m,
                solver: req.fit.solver.name(),
            });
            let outcome = match fitter {
                Some(f) => f.fit_scored(m, scorer),
                None => fit_basis_scored(lights, materials, m, &fit_opts, scorer),
            }
            .map_err(|source| PipelineError::Fit { m, source })?;
            (outcome, None)
        }
        MChoice::Auto {
            target_de,
            m_min,
            m_max,
        } => {
            let auto = AutoMOptions {
                target_de,
                m_min,
                m_max,
            };
            let r = auto_m(
                lights,
                materials,
                &req.observer,
                &fit_opts,
                &eval,
                &auto,
                |m, worst_p99| progress(FitStage::AutoStep { m, worst_p99 }),
            )?;
            (r.outcome, Some(r.report))
        }
    };
    let m = outcome.basis.m();
    let mut notes = outcome.notes.clone();

    // The published baseline: Drew-Finlayson interval sharpening at the same m.
    if req.drew_finlayson_baseline && req.fit.solver != Solver::DrewFinlayson {
        progress(FitStage::Baseline { m });
        let df_opts = FitOptions {
            solver: Solver::DrewFinlayson,
            // the published baseline, unconstrained
            nonnegative: false,
            ..req.fit.clone()
        };
        match fit_basis(lights, materials, m, &df_opts) {
            Ok(df) => eval.baselines.push(Baseline::Basis {
                name: "drew-finlayson".into(),
                basis: df.basis,
            }),
            Err(e) => notes.push(format!("drew-finlayson baseline not evaluated: {e}")),
        }
    }
    progress(FitStage::Evaluating {
        one_bounce: lights.len() * materials.len(),
        two_bounce_pairs: pairs.len(),
    });
    let per_light = evaluate(&outcome.basis, lights, materials, &req.observer, &eval)?;
    let seconds = started.elapsed().as_secs_f64();

    let inputs = match &req.inputs {
        Some(i) => i.clone(),
        None => vec![hash_set("lights", lights), hash_set("materials", materials)],
    };
    let report = FitReport {
        solver: outcome.solver.name().to_string(),
        m,
        cond_t: outcome.cond_t,
        bounces: req.fit.bounces,
        two_bounce_weight: req.fit.two_bounce_weight,
        lab_reference: eval.lab_reference.name().to_string(),
        observer: req.observer.name.clone(),
        per_light,
        lights: lights.names().iter().map(|n| n.to_string()).collect(),
        materials: materials.names().iter().map(|n| n.to_string()).collect(),
        cost: outcome.cost,
        seconds: req.record_timing.then_some(seconds),
        inputs,
        auto_m: auto_report,
        notes,
        constraint: req
            .fit
            .nonnegative
            .then(|| sharp_model::report::CONSTRAINT_NONNEGATIVE.to_string()),
    };

    progress(FitStage::Bundling);
    let bundle_opts = BundleOptions {
        two_bounce_pairs: pairs.clone(),
        ..req.bundle.clone()
    };
    let bundle = Bundle::from_fit(
        &outcome.basis,
        lights,
        materials,
        &req.observer,
        report.clone(),
        &bundle_opts,
    )?;
    Ok(FitRun {
        outcome,
        pairs,
        report,
        bundle,
        seconds,
    })
}
