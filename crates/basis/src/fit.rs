//! The one entry point: lights and materials in, a sharp basis and how good it is out.
//!
//! Steps: validate the inputs; weight the lights (equal luminance by default); form the
//! colour signals (one bounce, plus second bounces when asked) and take Q from their
//! uncentred PCA; build the sharpening objective (reduced by default, exact); minimise it
//! from several starts (closed form, Drew-Finlayson, band boxes, seeded random bands) with
//! Levenberg-Marquardt under a conditioning penalty; order T's columns by wavelength; report.

use crate::SharpBasis;
use crate::evaluate::{LabReference, d65_white};
use crate::path_check::PathCheck;
use crate::pca::{pca_basis, signal_rank};
use crate::sharpen::FitData;
use crate::sharpen::closed_form::{closed_form_one_light, mean_k_start};
use crate::sharpen::direct::direct_objective;
use crate::sharpen::drew_finlayson::{default_intervals, df_directions};
use crate::sharpen::nonnegative::{BoxData, refine_nonnegative};
use crate::sharpen::objective::{Evaluation, Objective};
use crate::sharpen::perceptual::perceptual_objective;
use crate::sharpen::reduced::reduced_objective;
use crate::sharpen::refine::{LmOptions, refine};
use crate::sharpen::starts::{box_directions, equal_bands, random_directions, scale_columns};
use crate::sharpen::tail::{TAIL_ITERATIONS, residual_p99, tail_refine};
use crate::signals::{
    LightWeighting, SecondBouncePairs, light_scales, pair_factors, pca_signals,
    pca_signals_from_factors, sample_pairs, sample_pairs_weighted,
};
use nalgebra::DMatrix;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sharp_spectra::SpectrumSet;
use std::fmt;
use std::str::FromStr;

/// Which sharpening solver produces T.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Solver {
    /// Levenberg-Marquardt on the residual of every light x material pair (verification,
    /// small sets).
    Direct,
    /// Levenberg-Marquardt on the exactly equivalent compressed residual (the default;
    /// fast).
    #[default]
    Reduced,
    /// The closed-form one-light solution (eigendecomposition of the least-squares K); with
    /// several lights, the best of the per-light closed forms. No nonlinear solve.
    #[serde(rename = "closed")]
    ClosedForm,
    /// Drew-Finlayson interval sharpening with least-squares column scaling (baseline).
    DrewFinlayson,
}

impl Solver {
    /// The name used on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Solver::Direct => "direct",
            Solver::Reduced => "reduced",
            Solver::ClosedForm => "closed",
            Solver::DrewFinlayson => "drew-finlayson",
        }
    }
}

impl fmt::Display for Solver {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Solver {
    type Err = FitError;
    fn from_str(s: &str) -> Result<Self, FitError> {
        match s.to_ascii_lowercase().as_str() {
            "direct" => Ok(Solver::Direct),
            "reduced" => Ok(Solver::Reduced),
            "closed" | "closed-form" => Ok(Solver::ClosedForm),
            "drew-finlayson" | "df" => Ok(Solver::DrewFinlayson),
            _ => Err(FitError::InvalidOption(format!(
                "unknown solver '{s}' (expected direct, reduced, closed or drew-finlayson)"
            ))),
        }
    }
}

/// Which spectral errors the fit minimises.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SpectralWeighting {
    /// Every grid sample counts equally (plain least squares on spectra).
    Uniform,
    /// Samples weighted by the observer's sensitivity `(x_bar + y_bar + z_bar) / max`, floored
    /// at [`OBSERVER_WEIGHT_FLOOR`], in both the PCA and the sharpening objective: errors
    /// the eye cannot see cost little. The default: on Munsell 1269 under F2 at m = 8 it
    /// lowers the one-bounce p99 from 1.15 to 0.50 dE00 and the two-bounce p99 from 1.76 to
    /// 1.11 (D65 and A stay within the targets).
    #[default]
    Observer,
}

/// What the sharpening objective measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FitObjective {
    /// Relative spectral error energy (observer-weighted by default), in the exact reduced
    /// form: every light x material and every second-bounce pair, compressed.
    #[default]
    Spectral,
    /// Linearised CIE colour difference: each signal's spectral residual is mapped by the
    /// Jacobian of XYZ -> CIELAB at its target colour times the observer (and CIE94-style
    /// chroma/hue weights), so dark and saturated colours count as the eye judges them.
    /// Per-signal weights break the exact reduction: this is a direct objective over every
    /// one-bounce signal and a seeded sample of second-bounce pairs, walked up m beside the
    /// spectral chain (each m refined from the spectral fit and from the previous m's
    /// perceptual fit embedded, plus a tail-aware candidate, [`crate::sharpen::tail`]); a
    /// [`CandidateScorer`] or the path check chooses the transform. See
    /// [`crate::sharpen::perceptual`].
    Perceptual,
}

impl FitObjective {
    /// The name used on the command line and in reports: `spectral` or `perceptual`.
    pub fn name(self) -> &'static str {
        match self {
            FitObjective::Spectral => "spectral",
            FitObjective::Perceptual => "perceptual",
        }
    }
}

impl FromStr for FitObjective {
    type Err = FitError;
    fn from_str(s: &str) -> Result<Self, FitError> {
        match s.to_ascii_lowercase().as_str() {
            "spectral" => Ok(FitObjective::Spectral),
            "perceptual" => Ok(FitObjective::Perceptual),
            _ => Err(FitError::InvalidOption(format!(
                "unknown objective '{s}' (expected spectral or perceptual)"
            ))),
        }
    }
}

/// Smallest observer weight, so no sample is ignored entirely (second bounces and held-out
/// lights can move energy there).
pub const OBSERVER_WEIGHT_FLOOR: f64 = 0.02;

/// Default [`FitOptions::screen_jacobians`]: on Munsell 1269 x D65 / A / F2 the starts that
/// end at the best minimum are among the best three after 12 Gauss-Newton steps, while the
/// ones that end elsewhere take 100-500 steps to get there.
pub const DEFAULT_SCREEN_JACOBIANS: usize = 12;

/// Second-bounce pairs the perceptual objective samples when
/// [`FitOptions::second_bounce_pairs`] is 0 (the exact all-pairs reduction does not apply).
pub const PERCEPTUAL_PAIRS: usize = 2000;

/// Default [`FitOptions::keep_starts`].
pub const DEFAULT_KEEP_STARTS: usize = 3;

/// Options of [`fit_basis`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct FitOptions {
    /// The solver.
    pub solver: Solver,
    /// 1: one-bounce signals only; 2: second bounces in the PCA and the objective.
    pub bounces: u8,
    /// Weight of the relative second-bounce cost against the relative one-bounce cost (and
    /// of the second-bounce share of the PCA signals).
    pub two_bounce_weight: f64,
    /// cond(T) bound: the objective is penalised above it, and a fit that still exceeds it
    /// by more than 5 % is refused.
    pub max_cond: f64,
    /// How lights are scaled before fitting.
    pub light_weighting: LightWeighting,
    /// How grid samples are weighted in the PCA and the objective.
    pub spectral_weighting: SpectralWeighting,
    /// Number of seeded second-bounce material pairs; 0 = every ordered pair, exactly
    /// (through the factor of the material matrix; also the cheapest).
    pub second_bounce_pairs: usize,
    /// Seed of every random choice (pair sample, random starts).
    pub seed: u64,
    /// Seeded random starts in addition to the closed-form, Drew-Finlayson and box starts.
    pub random_starts: usize,
    /// Drew-Finlayson intervals in nm (one per basis vector); `None`: m equal partitions.
    pub df_intervals: Option<Vec<(f64, f64)>>,
    /// Levenberg-Marquardt budget per start, in units of m^2 + 1 residual evaluations.
    pub lm_patience: usize,
    /// Fit m = 1, 2, ..., m in turn, each also started from the previous fit embedded
    /// (`diag(T_prev, t)`), so that the cost never rises with m: a larger m never gives a
    /// worse basis by the fit's own measure. Default on.
    pub nested: bool,
    /// Jacobians every start gets before only the best [`FitOptions::keep_starts`] (and the
    /// nested start) are refined to convergence; 0 refines every start fully.
    pub screen_jacobians: usize,
    /// Starts refined to convergence after screening.
    pub keep_starts: usize,
    /// Constrain the fit so every fitted material's coefficients lie in [0, 1] and every
    /// fitted light's are >= 0 (an RGB renderer can then carry them, three per pass; see
    /// [`crate::sharpen::nonnegative`]). Default off.
    pub nonnegative: bool,
    /// What the fit minimises.
    pub objective: FitObjective,
    /// Weight of each material (one per material, finite and > 0; `None`: all equal): how
    /// much each counts, e.g. the share of a scene's surface it covers. One-bounce errors
    /// count `w_j` times, second-bounce pairs `w_j w_k` times (exactly with all pairs,
    /// importance-sampled otherwise). Only relative sizes matter.
    pub material_weights: Option<Vec<f64>>,
    /// The Lab white of the perceptual objective (the evaluation's, so the fit minimises what
    /// is judged); unused by the spectral objective.
    pub lab_reference: LabReference,
}

impl Default for FitOptions {
    /// Two-bounce-aware reduced fit, all second-bounce pairs, equal-luminance lights,
    /// observer-weighted spectral errors, cond(T) <= 100, 4 random starts. The second-bounce
    /// weight 0.25 is the measured compromise on Munsell 1269 (m = 6 and 8, D65 / A / F2):
    /// weight 0 leaves two-bounce p99 at 4-28 dE00; 0.1-1 bring it to 1-2 while one-bounce
    /// p99 moves by less than 0.1, except under F2 at m = 8 where any weight costs one-bounce
    /// accuracy (see the solver notes in docs).
    fn default() -> Self {
        FitOptions {
            solver: Solver::Reduced,
            bounces: 2,
            two_bounce_weight: 0.25,
            max_cond: 100.0,
            light_weighting: LightWeighting::EqualLuminance,
            spectral_weighting: SpectralWeighting::Observer,
            second_bounce_pairs: 0,
            seed: 1,
            random_starts: 4,
            df_intervals: None,
            lm_patience: LmOptions::default().patience,
            nested: true,
            screen_jacobians: DEFAULT_SCREEN_JACOBIANS,
            keep_starts: DEFAULT_KEEP_STARTS,
            nonnegative: false,
            objective: FitObjective::Spectral,
            lab_reference: LabReference::LightWhite,
            material_weights: None,
        }
    }
}

/// What [`fit_basis`] returns.
#[derive(Clone, Debug, PartialEq)]
pub struct FitOutcome {
    /// The fitted basis (Q, T, Q T and its pseudoinverse).
    pub basis: SharpBasis,
    /// 2-norm condition number of T.
    pub cond_t: f64,
    /// Final objective (relative one-bounce + weight x relative two-bounce + penalty).
    pub cost: f64,
    /// Relative one-bounce residual energy `sum ||r||^2 / sum ||Q^T (E o S)||^2`.
    pub cost_one_bounce: f64,
    /// Relative second-bounce residual energy (0 for one-bounce fits).
    pub cost_two_bounce: f64,
    /// The solver used.
    pub solver: Solver,
    /// Number of starts refined (1 for closed form and Drew-Finlayson).
    pub starts_tried: usize,
    /// All singular values of the (weighted) colour signals, largest first.
    pub singular_values: Vec<f64>,
    /// Numerical rank of the signals ([`signal_rank`]).
    pub rank: usize,
    /// Remarks: which start won, penalties, fallbacks.
    pub notes: Vec<String>,
    /// The perceptual chain's own objective at m (the perceptual minimum P_m, relative
    /// linearised-dE00 energy; never above the value at m - 1 in a nested fit), whichever
    /// candidate was chosen; `None` for the spectral objective.
    pub perceptual_cost: Option<f64>,
}

/// Why a fit failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FitError {
    /// An input set has no spectra.
    #[error("no {0} to fit")]
    Empty(&'static str),
    /// Lights and materials are on different grids.
    #[error(
        "lights are on grid {lights} but materials on {materials}: resample both onto one grid"
    )]
    GridMismatch {
        /// Grid of the lights.
        lights: String,
        /// Grid of the materials.
        materials: String,
    },
    /// A spectrum has a NaN or infinite value.
    #[error("{kind} '{name}' has a non-finite value at {wavelength_nm} nm")]
    NonFinite {
        /// `light` or `material`.
        kind: &'static str,
        /// Spectrum name.
        name: String,
        /// Where.
        wavelength_nm: f64,
    },
    /// A light has a negative value.
    #[error("light '{name}' is negative ({value}) at {wavelength_nm} nm")]
    NegativeLight {
        /// Light name.
        name: String,
        /// Where.
        wavelength_nm: f64,
        /// The value.
        value: f64,
    },
    /// A light has no luminance, so it cannot be weighted.
    #[error("light '{name}' has zero luminance: it cannot be scaled to equal luminance")]
    DarkLight {
        /// Light name.
        name: String,
    },
    /// A signal matrix entry is not finite.
    #[error("colour signal {column} has a non-finite value at sample {row}")]
    NonFiniteSignal {
        /// Grid sample.
        row: usize,
        /// Signal index.
        column: usize,
    },
    /// m outside 1..=n.
    #[error("m = {m} is not possible on a grid of {n} samples (need 1 <= m <= {n})")]
    InvalidM {
        /// Requested m.
        m: usize,
        /// Grid samples.
        n: usize,
    },
    /// m above the numerical rank of the signals.
    #[error(
        "m = {m} exceeds the numerical rank {rank} of the colour signals: use m <= {rank} or more varied lights/materials"
    )]
    MAboveRank {
        /// Requested m.
        m: usize,
        /// Rank of the signals.
        rank: usize,
    },
    /// An option is out of range.
    #[error("invalid fit option: {0}")]
    InvalidOption(String),
    /// No start gave a T within the conditioning bound.
    #[error(
        "the best sharpening transform has cond(T) = {cond:.3e}, above the bound {max_cond} even with the conditioning penalty; raise max_cond, lower m, or add second bounces"
    )]
    IllConditioned {
        /// Best cond(T) reached.
        cond: f64,
        /// The bound.
        max_cond: f64,
    },
    /// `nonnegative` could not bring every coefficient into its bounds.
    #[error(
        "the non-negative constraint cannot be met: {0} (a material above 1 or a light with negative values cannot be represented; drop --nonnegative or the offending spectrum)"
    )]
    Infeasible(String),
    /// A numerical step failed (should not happen on valid data).
    #[error("numerical failure: {0}")]
    Numerical(&'static str),
}

/// Largest q^2 the direct solver enumerates when asked for all second-bounce pairs.
pub const DIRECT_MAX_PAIRS: usize = 250_000;

/// Largest Jacobian (entries) the direct solver builds: 40 M doubles = 320 MB.
pub const DIRECT_MAX_JACOBIAN: usize = 40_000_000;

/// Fit a sharp basis of `m` vectors to `lights` x `materials` (both on the same grid).
///
/// With [`FitOptions::nested`] (the default) the reduced and direct solvers fit m = 1, ..., m
/// in turn ([`NestedFitter`]), each also from the previous fit, so `fit_basis(.., m + 1, ..)`
/// never has a higher [`FitOutcome::cost`] than `fit_basis(.., m, ..)`.
pub fn fit_basis(
    lights: &SpectrumSet,
    materials: &SpectrumSet,
    m: usize,
    opts: &FitOptions,
) -> Result<FitOutcome, FitError> {
    NestedFitter::new(lights, materials, m, opts)?.fit(m)
}

/// [`fit_basis`] with the perceptual chain's candidates scored by `scorer` (the spectral
/// objective ignores it).
pub fn fit_basis_scored(
    lights: &SpectrumSet,
    materials: &SpectrumSet,
    m: usize,
    opts: &FitOptions,
    scorer: Option<&dyn CandidateScorer>,
) -> Result<FitOutcome, FitError> {
    NestedFitter::new(lights, materials, m, opts)?.fit_scored(m, scorer)
}

/// Fits of m = 1, 2, ... on one set of lights and materials, sharing the data preparation
/// (light weighting, signals, PCA, pair factors) and, when nested, each m's T as a start of
/// the next: what [`fit_basis`] runs for one m and `--m auto` walks upward.
#[derive(Clone, Debug)]
pub struct NestedFitter {
    opts: FitOptions,
    grid: sharp_spectra::Grid,
    names: Vec<String>,
    material_names: Vec<String>,
    e: DMatrix<f64>,
    /// Materials as columns, each scaled by the square root of its weight.
    s: DMatrix<f64>,
    /// Materials as given.
    s_raw: DMatrix<f64>,
    /// Material weights normalised to mean 1 (`None`: all 1).
    weights: Option<Vec<f64>>,
    q: DMatrix<f64>,
    factors: Option<(DMatrix<f64>, DMatrix<f64>)>,
    spectral_weight: Option<Vec<f64>>,
    singular_values: Vec<f64>,
    rank: usize,
    /// T and cost of the last nested fit, and its m.
    prev: Option<(usize, DMatrix<f64>, f64)>,
    chain_notes: Vec<String>,
    /// The last step of the perceptual chain (perceptual objective, nested fits).
    perceptual: Option<PerceptualLink>,
    /// The render-like check the perceptual chain chooses by (built on first use).
    path_check: Option<Option<PathCheck>>,
    /// The name of the scorer the current chain was scored by (`None`: the path check).
    scorer_name: Option<String>,
}

/// One step of the perceptual chain at k: the perceptual minimum and the transform chosen
/// by the path check.
#[derive(Clone, Debug)]
struct PerceptualLink {
    k: usize,
    perceptual: DMatrix<f64>,
    perceptual_cost: f64,
    chosen: DMatrix<f64>,
    chosen_eval: Evaluation,
    notes: Vec<String>,
}

/// Scores a candidate sharp basis of the perceptual chain, lower is better (e.g. the p99
/// dE00 of a small render of the scene the basis is for). Without one the chain scores by
/// [`PathCheck`].
pub trait CandidateScorer: Sync {
    /// What the score is, for the fit's notes (e.g. "preview render 96 x 96, 4 spp").
    fn name(&self) -> String;
    /// The score of `basis`; `None` when it cannot be scored (the candidate is then skipped).
    fn score(&self, basis: &SharpBasis) -> Option<f64>;
}

/// How much worse (relative p99) than the best candidate the path check lets the perceptual
/// minimum be before choosing another candidate, when no caller's scorer is given.
pub const PATH_CHECK_MARGIN: f64 = 0.25;

/// Jacobians each reweighting round of the tail-aware perceptual T may use.
pub const TAIL_JACOBIANS: usize = 40;

/// Smallest m the perceptual chain starts at (below it the spectral fit is taken as is: with
/// one or two vectors there is nothing for the chain to carry).
pub const PERCEPTUAL_CHAIN_START: usize = 3;

impl NestedFitter {
    /// Prepare fits of up to `m_max` vectors (validates the inputs and options; fails with
    /// [`FitError::MAboveRank`] when `m_max` exceeds the rank of the colour signals).
    pub fn new(
        lights: &SpectrumSet,
        materials: &SpectrumSet,
        m_max: usize,
        opts: &FitOptions,
    ) -> Result<NestedFitter, FitError> {
        validate(lights, materials, opts)?;
        let grid = lights.grid;
        let n = grid.len();
        if m_max == 0 || m_max > n {
            return Err(FitError::InvalidM { m: m_max, n });
        }
        let p = lights.len();
        let qn = materials.len();
        let names: Vec<String> = lights.spectra.iter().map(|s| s.name.clone()).collect();
        let mut e = DMatrix::from_fn(n, p, |r, c| lights.spectra[c].values[r]);
        let s = DMatrix::from_fn(n, qn, |r, c| materials.spectra[c].values[r]);
        let y_bar = luminance_weights(&grid);
        let scales = light_scales(&e, &names, opts.light_weighting, &y_bar)?;
        for (c, k) in scales.iter().enumerate() {
            e.column_mut(c).scale_mut(*k);
        }
        // Material weights (mean 1): one-bounce residuals scale with sqrt(w_j), so the
        // weighted materials are the columns of `s`; second bounces are importance-sampled
        // pairs of the unweighted materials (or, with all pairs, weighted exactly by the
        // columns of `s`).
        let weights = opts.material_weights.as_ref().map(|w| {
            let mean = w.iter().sum::<f64>() / w.len() as f64;
            w.iter().map(|x| x / mean).collect::<Vec<f64>>()
        });
        let s_raw = s;
        let s = match &weights {
            Some(w) => {
                let mut sw = s_raw.clone();
                for (c, wc) in w.iter().enumerate() {
                    sw.column_mut(c).scale_mut(wc.sqrt());
                }
                sw
            }
            None => s_raw.clone(),
        };
        let pairs = (opts.bounces == 2).then(|| match (&weights, opts.second_bounce_pairs) {
            (_, 0) => SecondBouncePairs::All,
            (None, count) => SecondBouncePairs::Sampled(sample_pairs(qn, count, opts.seed)),
            (Some(w), count) => {
                SecondBouncePairs::Sampled(sample_pairs_weighted(w, count, opts.seed))
            }
        });
        let spectral_weight = match opts.spectral_weighting {
            SpectralWeighting::Uniform => None,
            SpectralWeighting::Observer => Some(observer_weights(&grid)),
        };
        // weighted sampled pairs are pairs of the unweighted materials
        let pair_materials = match (&weights, &pairs) {
            (Some(_), Some(SecondBouncePairs::Sampled(_))) => &s_raw,
            _ => &s,
        };
        let mut signals = match &weights {
            None => pca_signals(&e, &s, pairs.as_ref(), opts.two_bounce_weight),
            Some(_) => {
                let factors = pairs
                    .as_ref()
                    .filter(|_| opts.two_bounce_weight > 0.0)
                    .map(|p| pair_factors(pair_materials, p));
                pca_signals_from_factors(&e, &s, factors.as_ref(), opts.two_bounce_weight)
            }
        };
        if let Some(w) = &spectral_weight {
            for (r, mut row) in signals.row_iter_mut().enumerate() {
                row *= w[r].sqrt();
            }
        }
        let (mut q, singular_values) = pca_basis(&signals, m_max)?;
        if let Some(w) = &spectral_weight {
            // the weighted PCA's subspace is spanned by diag(w)^-1/2 U; orthonormalise it so
            // Q stays orthonormal (the projection every tool uses is Q^T). Householder QR
            // keeps the leading k columns of every prefix: the bases stay nested.
            for (r, mut row) in q.row_iter_mut().enumerate() {
                row /= w[r].sqrt();
            }
            q = q.qr().q();
            for mut col in q.column_iter_mut() {
                let imax = col.iamax();
                if col[imax] < 0.0 {
                    col.neg_mut();
                }
            }
        }
        let rank = signal_rank(&singular_values);
        let factors = match (&pairs, opts.solver) {
            (None, _) => None,
            (Some(SecondBouncePairs::All), Solver::Direct) => {
                if qn.saturating_mul(qn) > DIRECT_MAX_PAIRS {
                    return Err(FitError::InvalidOption(format!(
                        "the direct solver would enumerate {qn}^2 second-bounce pairs (limit {DIRECT_MAX_PAIRS}): set second_bounce_pairs or use the reduced solver, which handles all pairs exactly"
                    )));
                }
                Some(pair_factors(
                    &s,
                    &SecondBouncePairs::Sampled(sample_pairs(qn, usize::MAX, 0)),
                ))
            }
            (Some(pp), _) => Some(pair_factors(pair_materials, pp)),
        };
        Ok(NestedFitter {
            opts: opts.clone(),
            grid,
            names,
            material_names: materials.spectra.iter().map(|s| s.name.clone()).collect(),
            e,
            s,
            s_raw,
            weights,
            q,
            factors,
            spectral_weight,
            singular_values,
            rank,
            prev: None,
            chain_notes: Vec::new(),
            perceptual: None,
            path_check: None,
            scorer_name: None,
        })
    }

    /// Largest m this fitter can fit (the `m_max` it was made with).
    pub fn m_max(&self) -> usize {
        self.q.ncols()
    }

    /// Numerical rank of the colour signals.
    pub fn rank(&self) -> usize {
        self.rank
    }

    fn data(&self, k: usize) -> (DMatrix<f64>, FitData<'_>) {
        let qk = self.q.columns(0, k).into_owned();
        let data = FitData {
            q: &self.q,
            lights: &self.e,
            materials: &self.s,
            pairs: self.factors.clone(),
            two_bounce_weight: self.opts.two_bounce_weight,
            max_cond: self.opts.max_cond,
            spectral_weight: self.spectral_weight.clone(),
        };
        (qk, data)
    }

    /// One nested (or stand-alone) nonlinear solve at k: T, its evaluation, the starts and
    /// the summary of the solve.
    #[allow(clippy::type_complexity)]
    fn solve_at(
        &self,
        k: usize,
        nested_from: Option<&DMatrix<f64>>,
    ) -> Result<(DMatrix<f64>, Evaluation, Vec<String>, usize), FitError> {
        let opts = &self.opts;
        let (qk, data) = self.data(k);
        let data = FitData { q: &qk, ..data };
        let objective = objective_for(&data, opts.solver);
        let intervals = match (&opts.df_intervals, k == self.m_max()) {
            (Some(iv), true) => iv.clone(),
            _ => default_intervals(&self.grid, k),
        };
        let df = df_directions(&qk, &self.grid, &intervals)
            .ok()
            .and_then(|v| scale_columns(&objective, &v));
        let mut starts = standard_starts(&objective, &qk, &self.names, df, opts);
        if let Some(t) = nested_from.and_then(|t| embed_start(&objective, t, opts.max_cond)) {
            starts.push((format!("nested from m = {}", k - 1), t));
        }
        if starts.is_empty() {
            return Err(FitError::Numerical(
                "no usable start for the sharpening solve",
            ));
        }
        let (t, ev, i, iters, agree, finished) =
            solve_from_starts(&objective, &starts, opts, nested_from.is_some())?;
        let note = format!(
            "best of {} starts{}: {} ({iters} Jacobians); {agree} of {finished} refined starts reached this minimum to 1e-6",
            starts.len(),
            if nested_from.is_some() {
                format!(" (nested fits m = 1..{k})")
            } else {
                String::new()
            },
            starts[i].0,
        );
        Ok((t, ev, vec![note], starts.len()))
    }

    /// The perceptual objective at k vectors (direct: every one-bounce signal and
    /// [`PERCEPTUAL_PAIRS`] seeded second-bounce pairs, or `second_bounce_pairs` when
    /// smaller), and a description of it.
    fn perceptual_objective_at(&self, k: usize) -> Result<(Objective, String), FitError> {
        let opts = &self.opts;
        let (qk, data) = self.data(k);
        // perceptual targets are the colours of the materials as given; their weights scale
        // the residuals instead
        let data = FitData {
            q: &qk,
            materials: &self.s_raw,
            ..data
        };
        let obs = sharp_colour::Observer::cie1931_2(&self.grid);
        let n = self.grid.len();
        let observer = DMatrix::from_fn(3, n, |r, c| match r {
            0 => obs.x_bar[c],
            1 => obs.y_bar[c],
            _ => obs.z_bar[c],
        });
        let count = if opts.second_bounce_pairs == 0 {
            PERCEPTUAL_PAIRS
        } else {
            opts.second_bounce_pairs.min(PERCEPTUAL_PAIRS)
        };
        let pairs = (opts.bounces == 2).then(|| match &self.weights {
            None => sample_pairs(self.s.ncols(), count, opts.seed),
            Some(w) => sample_pairs_weighted(w, count, opts.seed),
        });
        let adapt_to = match opts.lab_reference {
            LabReference::LightWhite => None,
            LabReference::D65Adapted => {
                let w = d65_white(&obs, &self.grid)
                    .map_err(|_| FitError::Numerical("D65 is not available on this grid"))?;
                Some([w.x, w.y, w.z])
            }
        };
        let objective = perceptual_objective(
            &data,
            &observer,
            pairs.as_deref(),
            adapt_to,
            self.weights.as_deref(),
        );
        let signals = self.e.ncols() * (self.s.ncols() + pairs.as_ref().map_or(0, |p| p.len()));
        let what = format!(
            "linearised dE00 in {} Lab, direct form on {signals} signals: every one-bounce signal and {} sampled pairs per light",
            opts.lab_reference.name(),
            pairs.as_ref().map_or(0, |p| p.len())
        );
        Ok((objective, what))
    }

    /// One step of the perceptual chain at k, after the spectral solve gave `spectral`
    /// (`ev_spectral` its evaluation): the perceptual minimum P_k (the better by the
    /// perceptual objective of the refinements from the spectral T and from P_(k-1)
    /// embedded, so the perceptual cost never rises with k), then the chosen C_k: the best by
    /// the path check of the spectral T, P_k and C_(k-1) embedded (so the path-check p99
    /// never rises with k either, beyond what the embedding's finite scale adds).
    fn perceptual_step(
        &mut self,
        k: usize,
        spectral: &DMatrix<f64>,
        ev_spectral: &Evaluation,
        scorer: Option<&dyn CandidateScorer>,
    ) -> Result<(), FitError> {
        let (objective, what) = self.perceptual_objective_at(k)?;
        let lm = LmOptions {
            patience: self.opts.lm_patience,
            ..LmOptions::default()
        };
        let prev = self.perceptual.as_ref().filter(|c| c.k + 1 == k).cloned();
        let mut starts = vec![("the spectral fit".to_string(), spectral.clone())];
        if let Some(c) = &prev
            && let Some(t) = embed_start(&objective, &c.perceptual, self.opts.max_cond)
        {
            starts.push((format!("the perceptual fit of m = {} embedded", k - 1), t));
        }
        let refined: Vec<Option<(DMatrix<f64>, Evaluation, u64)>> = starts
            .par_iter()
            .map(|(_, t0)| refine(&objective, t0, &lm))
            .collect();
        let (best, (t_p, ev_p, iters)) = refined
            .into_iter()
            .enumerate()
            .filter_map(|(i, r)| r.map(|r| (i, r)))
            .min_by(|a, b| a.1.1.total.total_cmp(&b.1.1.total).then(a.0.cmp(&b.0)))
            .ok_or(FitError::Numerical("perceptual refinement diverged"))?;
        let mut notes = vec![format!(
            "perceptual objective ({what}), refined from {} ({iters} Jacobians; {} starts)",
            starts[best].0,
            starts.len()
        )];
        // Candidates for the transform a renderer gets, scored by render-like paths (or the
        // caller's scorer, e.g. a preview render of the scene).
        let (qk, _) = self.data(k);
        let grid = self.grid;
        if scorer.is_none() && self.path_check.is_none() {
            self.path_check = Some(PathCheck::new(
                &self.grid,
                &self.e,
                &self.s_raw,
                self.weights.as_deref(),
                self.opts.lab_reference,
                self.opts.seed,
            ));
        }
        let check = self.path_check.as_ref().and_then(|c| c.as_ref());
        let score = |t: &DMatrix<f64>| match scorer {
            Some(s) => make_basis(grid, qk.clone(), t.clone()).and_then(|b| s.score(&b)),
            None => {
                let tinv = t.clone().try_inverse()?;
                let pinv = tinv * qk.transpose();
                check?.errors(&(&qk * t), &pinv).map(|e| e.p99)
            }
        };
        let score_name = scorer.map_or_else(
            || "path check (paths of 1-5 reflections, p99 dE00)".to_string(),
            |s| s.name(),
        );
        let mut candidates: Vec<(String, DMatrix<f64>, Evaluation)> = vec![
            ("spectral".into(), spectral.clone(), *ev_spectral),
            ("perceptual".into(), t_p.clone(), ev_p),
        ];
        // The tail-aware form: reweighted towards the worst signals, from P_k.
        let tail_lm = LmOptions {
            max_jacobians: Some(TAIL_JACOBIANS),
            ..lm
        };
        let mut preferred = 1;
        if let Some((t_t, jac)) = tail_refine(&objective, &t_p, &tail_lm)
            && let Some((ev_t, _)) = objective.evaluate(&t_t, false)
        {
            let (p_ls, p_tail) = (
                residual_p99(&objective, &t_p),
                residual_p99(&objective, &t_t),
            );
            notes.push(format!(
                "tail-aware perceptual T ({TAIL_ITERATIONS} reweighting rounds, {jac} Jacobians): p99 of the fit's linearised dE00 {} (least squares {})",
                p_tail.map_or("-".into(), |v| format!("{v:.3}")),
                p_ls.map_or("-".into(), |v| format!("{v:.3}"))
            ));
            if let (Some(a), Some(b)) = (p_ls, p_tail)
                && b < a
            {
                preferred = candidates.len();
            }
            candidates.push(("tail-aware perceptual".into(), t_t, ev_t));
        }
        if let Some(c) = &prev
            && let Some(t) = embed_start(&objective, &c.chosen, self.opts.max_cond)
            && let Some((ev, _)) = objective.evaluate(&t, false)
        {
            candidates.push((format!("the chosen T of m = {} embedded", k - 1), t, ev));
        }
        let scores: Vec<Option<f64>> = candidates.iter().map(|c| score(&c.1)).collect();
        let best = scores
            .iter()
            .enumerate()
            .filter(|(i, _)| candidates[*i].2.cond <= self.opts.max_cond * 1.05)
            .filter_map(|(i, s)| s.map(|s| (i, s)))
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        // A caller's scorer measures what is judged (e.g. a render of the scene): its best
        // wins. The path check is a proxy: it only guards against a perceptual T that
        // multi-bounce paths make much worse (PATH_CHECK_MARGIN), else the perceptual T with
        // the lower p99 of the fit's own linearised dE00 (least squares or tail-aware: what
        // the one- and two-bounce evaluation measures) is kept.
        let chosen = match (scorer, best, scores[preferred]) {
            (Some(_), Some((i, _)), _) => i,
            (None, Some((i, b)), Some(p)) if p > b * (1.0 + PATH_CHECK_MARGIN) => i,
            (None, Some((i, _)), None) => i,
            _ => preferred,
        };
        notes.push(format!(
            "{score_name}: {}; the {} T kept",
            candidates
                .iter()
                .zip(&scores)
                .map(|(c, s)| format!("{} {}", c.0, s.map_or("-".into(), |v| format!("{v:.3}"))))
                .collect::<Vec<_>>()
                .join(", "),
            candidates[chosen].0
        ));
        let (_, t_c, ev_c) = candidates.swap_remove(chosen);
        self.perceptual = Some(PerceptualLink {
            k,
            perceptual: t_p,
            perceptual_cost: ev_p.total,
            chosen: t_c,
            chosen_eval: ev_c,
            notes,
        });
        Ok(())
    }

    /// The constrained refinement of `--nonnegative` from the unconstrained `t` (see
    /// [`crate::sharpen::nonnegative`]); refuses a result that still violates the bounds or
    /// the conditioning limit.
    fn constrain(
        &self,
        objective: &Objective,
        qk: &DMatrix<f64>,
        t: &DMatrix<f64>,
        before: &Evaluation,
    ) -> Result<(DMatrix<f64>, Evaluation, String), FitError> {
        let data = BoxData {
            materials: qk.transpose() * &self.s,
            lights: qk.transpose() * &self.e,
        };
        let c = refine_nonnegative(objective, t, &data, self.opts.lm_patience.max(1)).ok_or(
            FitError::Numerical("the non-negative refinement became singular"),
        )?;
        let (amount, is_light, index, k) = c.violation;
        if amount > 0.0 {
            return Err(FitError::Infeasible(if is_light {
                format!(
                    "light '{}' keeps coefficient {k} at {:.3e} below 0 after {} penalty rounds",
                    self.names[index], -amount, c.rounds
                )
            } else {
                format!(
                    "material '{}' keeps coefficient {k} {:.3e} outside [0, 1] after {} penalty rounds",
                    self.material_names[index], amount, c.rounds
                )
            }));
        }
        if c.eval.cond > self.opts.max_cond * 1.05 {
            return Err(FitError::IllConditioned {
                cond: c.eval.cond,
                max_cond: self.opts.max_cond,
            });
        }
        let note = format!(
            "non-negative: coefficients of every fitted material in [0, 1] and of every fitted light >= 0 after {} penalty rounds; cost {:.6e} (unconstrained {:.6e})",
            c.rounds, c.eval.total, before.total
        );
        Ok((c.t, c.eval, note))
    }

    /// The fit at `m` (at most [`NestedFitter::m_max`]). Nested reduced and direct fits first
    /// fit every smaller m not fitted yet; calls with increasing m reuse that work.
    pub fn fit(&mut self, m: usize) -> Result<FitOutcome, FitError> {
        self.fit_scored(m, None)
    }

    /// [`NestedFitter::fit`] with the perceptual chain's candidates scored by `scorer`
    /// instead of the path check. A chain is scored one way: changing the scorer between
    /// calls restarts it.
    pub fn fit_scored(
        &mut self,
        m: usize,
        scorer: Option<&dyn CandidateScorer>,
    ) -> Result<FitOutcome, FitError> {
        let opts = self.opts.clone();
        let scorer_name = scorer.map(|s| s.name());
        if self.scorer_name != scorer_name {
            self.prev = None;
            self.chain_notes.clear();
            self.perceptual = None;
            self.scorer_name = scorer_name;
        }
        let n = self.grid.len();
        if m == 0 || m > self.m_max() {
            return Err(FitError::InvalidM { m, n });
        }
        let (p, qn) = (self.e.ncols(), self.s.ncols());
        if opts.solver == Solver::Direct {
            let rows = m * (p * qn + self.factors.as_ref().map_or(0, |(l, _)| p * l.ncols()));
            if rows.saturating_mul(m * m) > DIRECT_MAX_JACOBIAN {
                return Err(FitError::InvalidOption(format!(
                    "the direct solver would need a {rows} x {} Jacobian (limit {DIRECT_MAX_JACOBIAN} entries): use the reduced solver (same minimum) or fewer second-bounce pairs",
                    m * m
                )));
            }
        }
        let mut notes = Vec::new();
        let mut perceptual_cost: Option<f64> = None;
        let (qk, data) = self.data(m);
        let data = FitData { q: &qk, ..data };
        let objective = objective_for(&data, opts.solver);
        let (t, eval, starts_tried) = match opts.solver {
            Solver::DrewFinlayson => {
                let intervals = match (&opts.df_intervals, m == self.m_max()) {
                    (Some(iv), true) => iv.clone(),
                    _ => default_intervals(&self.grid, m),
                };
                let v = df_directions(&qk, &self.grid, &intervals)?;
                let t = scale_columns(&objective, &v).ok_or(FitError::Numerical(
                    "Drew-Finlayson directions are singular",
                ))?;
                let (eval, _) = objective
                    .evaluate(&t, false)
                    .ok_or(FitError::Numerical("Drew-Finlayson T is singular"))?;
                (t, eval, 1)
            }
            Solver::ClosedForm => {
                let mut best: Option<(DMatrix<f64>, Evaluation, usize)> = None;
                for (i, block) in objective.one.iter().enumerate() {
                    let Some((t, exact)) = closed_form_one_light(&objective, block) else {
                        continue;
                    };
                    if !exact {
                        notes.push(format!(
                            "closed form for '{}': complex eigenpair, real parts used (not exact)",
                            self.names[i]
                        ));
                    }
                    if let Some((ev, _)) = objective.evaluate(&t, false)
                        && best.as_ref().is_none_or(|b| ev.total < b.1.total)
                    {
                        best = Some((t, ev, i));
                    }
                }
                let (t, ev, i) =
                    best.ok_or(FitError::Numerical("no light gave a closed-form solution"))?;
                if p > 1 {
                    notes.push(format!(
                        "closed form of light '{}' (best of {p} per-light solutions on all lights)",
                        self.names[i]
                    ));
                }
                (t, ev, p)
            }
            Solver::Direct | Solver::Reduced => {
                let perceptual = opts.objective == FitObjective::Perceptual;
                let result = if opts.nested {
                    // restart the chain if m is below what was already fitted
                    if self.prev.as_ref().is_some_and(|(k, _, _)| *k >= m) {
                        self.prev = None;
                        self.chain_notes.clear();
                        self.perceptual = None;
                    }
                    let first = self.prev.as_ref().map_or(1, |(k, _, _)| k + 1);
                    let mut last = None;
                    for k in first..=m {
                        let from = self.prev.as_ref().map(|(_, t, _)| t.clone());
                        let (t, ev, solve_notes, count) = self.solve_at(k, from.as_ref())?;
                        if let Some((_, _, prev_cost)) = &self.prev
                            && ev.total > prev_cost * (1.0 + 1e-12)
                        {
                            self.chain_notes.push(format!(
                                "m = {k}: cost {:.6e} above m = {} ({prev_cost:.6e})",
                                ev.total,
                                k - 1
                            ));
                        }
                        if perceptual && (k >= PERCEPTUAL_CHAIN_START || k == m) {
                            let before = self.perceptual.as_ref().map(|c| c.perceptual_cost);
                            self.perceptual_step(k, &t, &ev, scorer)?;
                            if let (Some(b), Some(c)) = (before, &self.perceptual)
                                && c.perceptual_cost > b * (1.0 + 1e-9)
                            {
                                self.chain_notes.push(format!(
                                    "m = {k}: perceptual cost {:.6e} above m = {} ({b:.6e})",
                                    c.perceptual_cost,
                                    k - 1
                                ));
                            }
                        }
                        self.prev = Some((k, t.clone(), ev.total));
                        last = Some((t, ev, solve_notes, count));
                    }
                    notes.extend(self.chain_notes.iter().cloned());
                    last.ok_or(FitError::Numerical("empty nested chain"))?
                } else {
                    let r = self.solve_at(m, None)?;
                    if perceptual {
                        self.perceptual = None;
                        self.perceptual_step(m, &r.0, &r.1, scorer)?;
                    }
                    r
                };
                let (mut t, mut ev, solve_notes, count) = result;
                notes.extend(solve_notes);
                if perceptual {
                    let link = self
                        .perceptual
                        .as_ref()
                        .filter(|c| c.k == m)
                        .ok_or(FitError::Numerical("the perceptual chain did not reach m"))?;
                    notes.extend(link.notes.iter().cloned());
                    perceptual_cost = Some(link.perceptual_cost);
                    t = link.chosen.clone();
                    ev = link.chosen_eval;
                }
                if ev.cond > opts.max_cond * 1.05 {
                    return Err(FitError::IllConditioned {
                        cond: ev.cond,
                        max_cond: opts.max_cond,
                    });
                }
                (t, ev, count)
            }
        };
        let (t, eval) = if opts.nonnegative {
            let (t, eval, note) = self.constrain(&objective, &qk, &t, &eval)?;
            notes.push(note);
            (t, eval)
        } else {
            (t, eval)
        };
        if eval.penalty > 0.0 {
            notes.push(format!(
                "cond(T) = {:.2} at the bound {}: conditioning penalty {:.3e} active",
                eval.cond, opts.max_cond, eval.penalty
            ));
        }
        if eval.cond > opts.max_cond
            && matches!(opts.solver, Solver::ClosedForm | Solver::DrewFinlayson)
        {
            notes.push(format!(
                "cond(T) = {:.3e} exceeds max_cond = {} ({} is not regularised)",
                eval.cond, opts.max_cond, opts.solver
            ));
        }
        let t = order_columns(&qk, &t);
        let basis = make_basis(self.grid, qk, t).ok_or(FitError::Numerical("T is singular"))?;
        Ok(FitOutcome {
            basis,
            cond_t: eval.cond,
            cost: eval.total,
            cost_one_bounce: eval.one_bounce,
            cost_two_bounce: eval.two_bounce,
            solver: opts.solver,
            starts_tried,
            singular_values: self.singular_values.clone(),
            rank: self.rank,
            notes,
            perceptual_cost,
        })
    }
}

/// The starts of the nonlinear solve at one m: per-light closed forms, mean-K, Drew-Finlayson,
/// equal bands and seeded random bands (all least-squares scaled).
fn standard_starts(
    objective: &Objective,
    q: &DMatrix<f64>,
    names: &[String],
    df: Option<DMatrix<f64>>,
    opts: &FitOptions,
) -> Vec<(String, DMatrix<f64>)> {
    let (n, m) = q.shape();
    let mut starts: Vec<(String, DMatrix<f64>)> = Vec::new();
    for (i, block) in objective.one.iter().enumerate() {
        if let Some((t, _)) = closed_form_one_light(objective, block) {
            starts.push((format!("closed form ({})", names[i]), t));
        }
    }
    if objective.one.len() > 1
        && let Some(t) = mean_k_start(objective)
    {
        starts.push(("mean-K eigenvectors".into(), t));
    }
    if let Some(t) = df {
        starts.push(("Drew-Finlayson".into(), t));
    }
    if let Some(t) = scale_columns(objective, &box_directions(q, &equal_bands(n, m))) {
        starts.push(("equal bands".into(), t));
    }
    for (k, v) in random_directions(q, opts.random_starts, opts.seed)
        .into_iter()
        .enumerate()
    {
        if let Some(t) = scale_columns(objective, &v) {
            starts.push((format!("random bands #{k}"), t));
        }
    }
    starts
}

/// The (m - 1)-vector fit `prev` embedded into m vectors: `T = diag(T_prev, t)`, the new
/// sharp vector being the new PCA vector scaled by t. As `|t|` grows the new coefficient
/// vanishes and the cost tends to the m - 1 cost (the cost is measured on full spectra); a
/// finite t usually improves on it. t is the best of a log-spaced grid over the range that
/// keeps cond(T) within `max(cond(T_prev), max_cond)`, both signs.
fn embed_start(objective: &Objective, prev: &DMatrix<f64>, max_cond: f64) -> Option<DMatrix<f64>> {
    let k = prev.nrows();
    let m = k + 1;
    if objective.m != m {
        return None;
    }
    let sv = prev.clone().svd(false, false).singular_values;
    let (smax, smin) = (sv.max(), sv.min());
    if !(smin > 0.0) {
        return None;
    }
    let bound = (smax / smin).max(max_cond);
    let (lo, hi) = ((smax / bound).ln(), (smin * bound).ln());
    let mut t = DMatrix::<f64>::zeros(m, m);
    t.view_mut((0, 0), (k, k)).copy_from(prev);
    let mut best: Option<(f64, DMatrix<f64>)> = None;
    const STEPS: usize = 24;
    for sign in [1.0, -1.0] {
        for i in 0..=STEPS {
            let x = lo + (hi - lo) * i as f64 / STEPS as f64;
            t[(k, k)] = sign * x.exp();
            if let Some((e, _)) = objective.evaluate(&t, false)
                && best.as_ref().is_none_or(|b| e.total < b.0)
            {
                best = Some((e.total, t.clone()));
            }
        }
    }
    best.map(|b| b.1)
}

/// One solve at one m: every start refined for `screen_jacobians` Jacobians, then the best
/// `keep_starts` (and the nested start, the last one, when `nested`) refined to convergence.
/// Returns (T, evaluation, index of the winning start, its Jacobians, how many refined
/// results reached the minimum to 1e-6, how many were refined to the end).
#[allow(clippy::type_complexity)]
fn solve_from_starts(
    objective: &Objective,
    starts: &[(String, DMatrix<f64>)],
    opts: &FitOptions,
    nested: bool,
) -> Result<(DMatrix<f64>, Evaluation, usize, u64, usize, usize), FitError> {
    let m = objective.m;
    let full = LmOptions {
        patience: opts.lm_patience,
        ..LmOptions::default()
    };
    let profile = std::env::var_os("SHARP_FIT_PROFILE").is_some();
    let run = |t0: &DMatrix<f64>, o: &LmOptions, name: &str| {
        let clock = std::time::Instant::now();
        let r = refine(objective, t0, o);
        if profile {
            eprintln!(
                "profile m={m} start '{name}': {:.3} s, {:?} Jacobians, cost {:?}",
                clock.elapsed().as_secs_f64(),
                r.as_ref().map(|x| x.2),
                r.as_ref().map(|x| x.1.total)
            );
        }
        r
    };
    let screen = opts.screen_jacobians > 0 && starts.len() > opts.keep_starts.max(1);
    // (start index, T, evaluation, Jacobians so far)
    let mut finalists: Vec<(usize, DMatrix<f64>, Evaluation, u64)> = Vec::new();
    if screen {
        let short = LmOptions {
            max_jacobians: Some(opts.screen_jacobians),
            ..full
        };
        let screened: Vec<Option<(DMatrix<f64>, Evaluation, u64)>> = starts
            .par_iter()
            .map(|(name, t0)| run(t0, &short, name))
            .collect();
        let mut order: Vec<(usize, f64)> = screened
            .iter()
            .enumerate()
            .filter_map(|(i, r)| r.as_ref().map(|r| (i, r.1.total)))
            .collect();
        order.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        let mut keep: Vec<usize> = order
            .iter()
            .take(opts.keep_starts.max(1))
            .map(|x| x.0)
            .collect();
        let last = starts.len() - 1;
        if nested && !keep.contains(&last) && screened[last].is_some() {
            keep.push(last);
        }
        for i in keep {
            let (t, e, j) = screened[i].clone().expect("kept starts were refined");
            finalists.push((i, t, e, j));
        }
    } else {
        for (i, (_, t0)) in starts.iter().enumerate() {
            finalists.push((i, t0.clone(), Evaluation::default(), 0));
        }
    }
    let refined: Vec<Option<(usize, DMatrix<f64>, Evaluation, u64)>> = finalists
        .par_iter()
        .map(|(i, t0, _, j0)| run(t0, &full, &starts[*i].0).map(|(t, e, j)| (*i, t, e, j + j0)))
        .collect();
    let done: Vec<_> = refined.into_iter().flatten().collect();
    let best = done
        .iter()
        .min_by(|a, b| a.2.total.total_cmp(&b.2.total).then(a.0.cmp(&b.0)))
        .cloned()
        .ok_or(FitError::Numerical("every start diverged"))?;
    let agree = done
        .iter()
        .filter(|r| r.2.total <= best.2.total * (1.0 + 1e-6))
        .count();
    Ok((best.1, best.2, best.0, best.3, agree, done.len()))
}

/// The objective [`fit_basis`] minimises, for given Q (exposed for tests and benchmarks).
pub fn objective_for(data: &FitData, solver: Solver) -> Objective {
    match solver {
        Solver::Direct => direct_objective(data),
        _ => reduced_objective(data),
    }
}

/// Sort T's columns by the centroid wavelength index of the sharp basis vectors (a
/// permutation of T's columns permutes the coefficients and leaves the fit unchanged).
fn order_columns(q: &DMatrix<f64>, t: &DMatrix<f64>) -> DMatrix<f64> {
    let basis = q * t;
    let centroid = |k: usize| {
        let col = basis.column(k);
        let w: f64 = col.iter().map(|x| x * x).sum();
        col.iter()
            .enumerate()
            .map(|(i, x)| i as f64 * x * x)
            .sum::<f64>()
            / w
    };
    let mut order: Vec<usize> = (0..t.ncols()).collect();
    order.sort_by(|&a, &b| centroid(a).total_cmp(&centroid(b)));
    DMatrix::from_columns(&order.iter().map(|&k| t.column(k)).collect::<Vec<_>>())
}

fn make_basis(grid: sharp_spectra::Grid, q: DMatrix<f64>, t: DMatrix<f64>) -> Option<SharpBasis> {
    let tinv = t.clone().try_inverse()?;
    let basis = &q * &t;
    let pinv = tinv * q.transpose();
    Some(SharpBasis {
        grid,
        q,
        t,
        basis,
        pinv,
    })
}

/// `(x_bar + y_bar + z_bar) / max`, floored (CIE 1931 2 degree).
fn observer_weights(grid: &sharp_spectra::Grid) -> Vec<f64> {
    let o = sharp_colour::Observer::cie1931_2(grid);
    let sum: Vec<f64> = (0..grid.len())
        .map(|i| o.x_bar[i] + o.y_bar[i] + o.z_bar[i])
        .collect();
    let top = sum.iter().cloned().fold(0.0, f64::max);
    sum.iter()
        .map(|v| (v / top).max(OBSERVER_WEIGHT_FLOOR))
        .collect()
}

/// CIE 1931 2 degree y-bar sampled on the grid (for equal-luminance weighting).
fn luminance_weights(grid: &sharp_spectra::Grid) -> Vec<f64> {
    sharp_colour::Observer::cie1931_2(grid).y_bar
}

fn validate(
    lights: &SpectrumSet,
    materials: &SpectrumSet,
    opts: &FitOptions,
) -> Result<(), FitError> {
    if lights.is_empty() {
        return Err(FitError::Empty("lights"));
    }
    if materials.is_empty() {
        return Err(FitError::Empty("materials"));
    }
    if lights.grid != materials.grid {
        return Err(FitError::GridMismatch {
            lights: lights.grid.to_string(),
            materials: materials.grid.to_string(),
        });
    }
    let grid = lights.grid;
    for (kind, set) in [("light", lights), ("material", materials)] {
        for s in &set.spectra {
            if s.values.len() != grid.len() {
                return Err(FitError::GridMismatch {
                    lights: grid.to_string(),
                    materials: format!("{} samples in '{}'", s.values.len(), s.name),
                });
            }
            if let Some(i) = s.values.iter().position(|v| !v.is_finite()) {
                return Err(FitError::NonFinite {
                    kind,
                    name: s.name.clone(),
                    wavelength_nm: grid.wavelength(i),
                });
            }
        }
    }
    for s in &lights.spectra {
        // small negatives are interpolation ringing next to spikes (Sprague); a light that
        // goes below -1 % of its peak is wrong data
        let floor = -0.01 * s.values.iter().cloned().fold(0.0, f64::max);
        if let Some(i) = s.values.iter().position(|&v| v < floor) {
            return Err(FitError::NegativeLight {
                name: s.name.clone(),
                wavelength_nm: grid.wavelength(i),
                value: s.values[i],
            });
        }
        if s.values.iter().all(|&v| v == 0.0) {
            return Err(FitError::DarkLight {
                name: s.name.clone(),
            });
        }
    }
    if let Some(w) = &opts.material_weights {
        if w.len() != materials.len() {
            return Err(FitError::InvalidOption(format!(
                "{} material weights for {} materials",
                w.len(),
                materials.len()
            )));
        }
        if let Some(i) = w.iter().position(|x| !(x.is_finite() && *x > 0.0)) {
            return Err(FitError::InvalidOption(format!(
                "material weight of '{}' is {} (weights must be finite and > 0)",
                materials.spectra[i].name, w[i]
            )));
        }
    }
    if opts.bounces != 1 && opts.bounces != 2 {
        return Err(FitError::InvalidOption(format!(
            "bounces must be 1 or 2, not {}",
            opts.bounces
        )));
    }
    if !(opts.two_bounce_weight >= 0.0 && opts.two_bounce_weight.is_finite()) {
        return Err(FitError::InvalidOption(format!(
            "two_bounce_weight must be finite and >= 0, not {}",
            opts.two_bounce_weight
        )));
    }
    if !(opts.max_cond > 1.0) {
        return Err(FitError::InvalidOption(format!(
            "max_cond must be > 1, not {}",
            opts.max_cond
        )));
    }
    if opts.lm_patience == 0 {
        return Err(FitError::InvalidOption(
            "lm_patience must be at least 1".into(),
        ));
    }
    if opts.nonnegative && opts.objective == FitObjective::Perceptual {
        return Err(FitError::InvalidOption(
            "the non-negative constraint works with the spectral objective only".into(),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sharpen::test_data::{N, lights, materials};
    use sharp_spectra::{Grid, SampledSpectrum, SpectrumKind};

    fn grid() -> Grid {
        Grid::new(400.0, 700.0, 10.0).unwrap()
    }

    fn set(x: &DMatrix<f64>, kind: SpectrumKind, prefix: &str) -> SpectrumSet {
        let g = grid();
        assert_eq!(g.len(), N);
        SpectrumSet {
            grid: g,
            kind,
            spectra: x
                .column_iter()
                .enumerate()
                .map(|(i, c)| {
                    SampledSpectrum::new(format!("{prefix}{i}"), g, c.iter().copied().collect())
                })
                .collect(),
        }
    }

    fn scene() -> (SpectrumSet, SpectrumSet) {
        (
            set(&lights(), SpectrumKind::Illuminant, "light"),
            set(&materials(150, 3), SpectrumKind::Reflectance, "mat"),
        )
    }

    #[test]
    fn reduced_fit_is_a_valid_basis_and_beats_its_baselines_on_its_objective() {
        let (l, s) = scene();
        let opts = FitOptions::default();
        let out = fit_basis(&l, &s, 6, &opts).unwrap();
        let b = &out.basis;
        assert_eq!((b.q.nrows(), b.m()), (N, 6));
        assert!((&b.pinv * &b.basis - DMatrix::<f64>::identity(6, 6)).norm() < 1e-9);
        assert!((b.q.transpose() * &b.q - DMatrix::<f64>::identity(6, 6)).norm() < 1e-12);
        assert!(out.cond_t <= opts.max_cond * 1.05 && out.cond_t >= 1.0);
        assert!(out.cost_one_bounce > 0.0 && out.cost_two_bounce > 0.0);
        assert!(
            (out.cost - (out.cost_one_bounce + opts.two_bounce_weight * out.cost_two_bounce)).abs()
                <= 1e-12 + out.cost * 1e-9
                || out.notes.iter().any(|n| n.contains("penalty"))
        );
        assert_eq!(out.rank, N.min(out.singular_values.len()));
        assert!(out.starts_tried > 3 + 1 + 1);
        for solver in [Solver::ClosedForm, Solver::DrewFinlayson] {
            let base = fit_basis(
                &l,
                &s,
                6,
                &FitOptions {
                    solver,
                    ..opts.clone()
                },
            )
            .unwrap();
            assert!(
                out.cost <= base.cost,
                "{solver}: reduced {} vs {}",
                out.cost,
                base.cost
            );
        }
    }

    #[test]
    fn fits_are_deterministic() {
        let (l, s) = scene();
        let a = fit_basis(&l, &s, 5, &FitOptions::default()).unwrap();
        let b = fit_basis(&l, &s, 5, &FitOptions::default()).unwrap();
        assert_eq!(a, b);
        // the thread count does not matter either
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let c = pool.install(|| fit_basis(&l, &s, 5, &FitOptions::default()).unwrap());
        assert_eq!(a, c);
    }

    #[test]
    fn direct_and_reduced_fits_agree_on_a_small_scene() {
        let l = set(
            &lights().columns(0, 2).into_owned(),
            SpectrumKind::Illuminant,
            "light",
        );
        let s = set(&materials(40, 8), SpectrumKind::Reflectance, "mat");
        let opts = FitOptions {
            second_bounce_pairs: 200,
            random_starts: 1,
            lm_patience: 50,
            ..FitOptions::default()
        };
        let r = fit_basis(&l, &s, 5, &opts).unwrap();
        let d = fit_basis(
            &l,
            &s,
            5,
            &FitOptions {
                solver: Solver::Direct,
                ..opts.clone()
            },
        )
        .unwrap();
        assert!(
            (r.cost - d.cost).abs() < 1e-6 * r.cost,
            "reduced {} direct {}",
            r.cost,
            d.cost
        );
        // all pairs: the direct solver enumerates 1600 pairs, the reduced one uses the factor
        let opts = FitOptions {
            second_bounce_pairs: 0,
            ..opts
        };
        let r = fit_basis(&l, &s, 5, &opts).unwrap();
        let d = fit_basis(
            &l,
            &s,
            5,
            &FitOptions {
                solver: Solver::Direct,
                ..opts.clone()
            },
        )
        .unwrap();
        assert!(
            (r.cost - d.cost).abs() < 1e-6 * r.cost,
            "reduced {} direct {}",
            r.cost,
            d.cost
        );
    }

    #[test]
    fn one_light_one_bounce_closed_form_is_optimal() {
        let l = set(
            &lights().columns(2, 1).into_owned(),
            SpectrumKind::Illuminant,
            "f",
        );
        let s = set(&materials(100, 4), SpectrumKind::Reflectance, "mat");
        let opts = FitOptions {
            bounces: 1,
            max_cond: 1e6,
            ..FitOptions::default()
        };
        let cf = fit_basis(
            &l,
            &s,
            6,
            &FitOptions {
                solver: Solver::ClosedForm,
                ..opts.clone()
            },
        )
        .unwrap();
        let red = fit_basis(&l, &s, 6, &opts).unwrap();
        assert!(
            red.cost >= cf.cost * (1.0 - 1e-9),
            "nothing beats the closed form: {} < {}",
            red.cost,
            cf.cost
        );
        assert!(
            red.cost <= cf.cost * (1.0 + 1e-6),
            "the solve starts from it: {} vs {}",
            red.cost,
            cf.cost
        );
    }

    #[test]
    fn bad_inputs_give_clear_errors() {
        let (l, s) = scene();
        let o = FitOptions::default();
        let empty = SpectrumSet::new(grid(), SpectrumKind::Reflectance);
        assert_eq!(
            fit_basis(&l, &empty, 4, &o).unwrap_err(),
            FitError::Empty("materials")
        );
        assert_eq!(
            fit_basis(
                &SpectrumSet::new(grid(), SpectrumKind::Illuminant),
                &s,
                4,
                &o
            )
            .unwrap_err(),
            FitError::Empty("lights")
        );
        let mut nan = s.clone();
        nan.spectra[7].values[3] = f64::NAN;
        let err = fit_basis(&l, &nan, 4, &o).unwrap_err();
        assert_eq!(
            err.to_string(),
            "material 'mat7' has a non-finite value at 430 nm"
        );
        let mut neg = l.clone();
        neg.spectra[1].values[0] = -1.0;
        assert!(matches!(
            fit_basis(&neg, &s, 4, &o),
            Err(FitError::NegativeLight { .. })
        ));
        neg.spectra[1].values[0] = -1e-4; // interpolation ringing is tolerated
        assert!(
            fit_basis(
                &neg,
                &s,
                3,
                &FitOptions {
                    random_starts: 0,
                    ..o.clone()
                }
            )
            .is_ok()
        );
        // 600 materials, 100,000 sampled pairs, 3 lights, m = 6: a 1.8 M x 36 Jacobian
        let many = set(&materials(600, 2), SpectrumKind::Reflectance, "m");
        let huge = FitOptions {
            solver: Solver::Direct,
            second_bounce_pairs: 100_000,
            ..o.clone()
        };
        assert!(
            matches!(fit_basis(&l, &many, 6, &huge), Err(FitError::InvalidOption(ref msg)) if msg.contains("Jacobian"))
        );
        let mut dark = l.clone();
        dark.spectra[0].values.iter_mut().for_each(|v| *v = 0.0);
        assert!(matches!(
            fit_basis(&dark, &s, 4, &o),
            Err(FitError::DarkLight { .. })
        ));
        let mut other = s.clone();
        other.grid = Grid::new(400.0, 700.0, 5.0).unwrap();
        assert!(matches!(
            fit_basis(&l, &other, 4, &o),
            Err(FitError::GridMismatch { .. })
        ));
        assert!(matches!(
            fit_basis(&l, &s, 0, &o),
            Err(FitError::InvalidM { .. })
        ));
        assert!(matches!(
            fit_basis(&l, &s, 32, &o),
            Err(FitError::InvalidM { .. })
        ));
        let two = SpectrumSet {
            spectra: s.spectra[..2].to_vec(),
            ..s.clone()
        };
        let one_light = SpectrumSet {
            spectra: l.spectra[..1].to_vec(),
            ..l.clone()
        };
        let one = FitOptions {
            bounces: 1,
            ..o.clone()
        };
        assert_eq!(
            fit_basis(&one_light, &two, 3, &one).unwrap_err(),
            FitError::MAboveRank { m: 3, rank: 2 }
        );
        for bad in [
            FitOptions {
                bounces: 3,
                ..o.clone()
            },
            FitOptions {
                two_bounce_weight: f64::NAN,
                ..o.clone()
            },
            FitOptions {
                max_cond: 0.5,
                ..o.clone()
            },
            FitOptions {
                df_intervals: Some(vec![(400.0, 500.0)]),
                solver: Solver::DrewFinlayson,
                ..o.clone()
            },
        ] {
            assert!(
                matches!(fit_basis(&l, &s, 4, &bad), Err(FitError::InvalidOption(_))),
                "{bad:?}"
            );
        }
        let big = set(&materials(600, 1), SpectrumKind::Reflectance, "m");
        assert!(matches!(
            fit_basis(
                &l,
                &big,
                4,
                &FitOptions {
                    solver: Solver::Direct,
                    ..o
                }
            ),
            Err(FitError::InvalidOption(_))
        ));
    }

    #[test]
    fn solver_names_round_trip() {
        for s in [
            Solver::Direct,
            Solver::Reduced,
            Solver::ClosedForm,
            Solver::DrewFinlayson,
        ] {
            assert_eq!(s.name().parse::<Solver>().unwrap(), s);
            assert_eq!(
                serde_json::to_string(&s).unwrap(),
                format!("\"{}\"", s.name())
            );
            assert_eq!(
                serde_json::from_str::<Solver>(&format!("\"{}\"", s.name())).unwrap(),
                s
            );
        }
        assert!("newton".parse::<Solver>().is_err());
    }
}
