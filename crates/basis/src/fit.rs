//! The one entry point: lights and materials in, a sharp basis and how good it is out.
//!
//! Steps: validate the inputs; weight the lights (equal luminance by default); form the
//! colour signals (one bounce, plus second bounces when asked) and take Q from their
//! uncentred PCA; build the sharpening objective (reduced by default, exact); minimise it
//! from several starts (closed form, Drew-Finlayson, band boxes, seeded random bands) with
//! Levenberg-Marquardt under a conditioning penalty; order T's columns by wavelength; report.

use crate::SharpBasis;
use crate::pca::{pca_basis, signal_rank};
use crate::sharpen::FitData;
use crate::sharpen::closed_form::{closed_form_one_light, mean_k_start};
use crate::sharpen::direct::direct_objective;
use crate::sharpen::drew_finlayson::{default_intervals, df_directions};
use crate::sharpen::objective::{Evaluation, Objective};
use crate::sharpen::reduced::reduced_objective;
use crate::sharpen::refine::{LmOptions, refine};
use crate::sharpen::starts::{box_directions, equal_bands, random_directions, scale_columns};
use crate::signals::{
    LightWeighting, SecondBouncePairs, light_scales, pair_factors, pca_signals, sample_pairs,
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
    /// L-BFGS on the residual of every light x material pair (verification, small sets).
    Direct,
    /// L-BFGS on the exactly equivalent compressed residual (the default; fast).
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

/// Smallest observer weight, so no sample is ignored entirely (second bounces and held-out
/// lights can move energy there).
pub const OBSERVER_WEIGHT_FLOOR: f64 = 0.02;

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
    /// A numerical step failed (should not happen on valid data).
    #[error("numerical failure: {0}")]
    Numerical(&'static str),
}

/// Largest q^2 the direct solver enumerates when asked for all second-bounce pairs.
pub const DIRECT_MAX_PAIRS: usize = 250_000;

/// Largest Jacobian (entries) the direct solver builds: 40 M doubles = 320 MB.
pub const DIRECT_MAX_JACOBIAN: usize = 40_000_000;

/// Fit a sharp basis of `m` vectors to `lights` x `materials` (both on the same grid).
pub fn fit_basis(
    lights: &SpectrumSet,
    materials: &SpectrumSet,
    m: usize,
    opts: &FitOptions,
) -> Result<FitOutcome, FitError> {
    validate(lights, materials, opts)?;
    let grid = lights.grid;
    let n = grid.len();
    if m == 0 || m > n {
        return Err(FitError::InvalidM { m, n });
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
    let mut notes = Vec::new();

    let pairs = (opts.bounces == 2).then(|| {
        if opts.second_bounce_pairs == 0 {
            SecondBouncePairs::All
        } else {
            SecondBouncePairs::Sampled(sample_pairs(qn, opts.second_bounce_pairs, opts.seed))
        }
    });
    let spectral_weight = match opts.spectral_weighting {
        SpectralWeighting::Uniform => None,
        SpectralWeighting::Observer => Some(observer_weights(&grid)),
    };
    let mut signals = pca_signals(&e, &s, pairs.as_ref(), opts.two_bounce_weight);
    if let Some(w) = &spectral_weight {
        for (r, mut row) in signals.row_iter_mut().enumerate() {
            row *= w[r].sqrt();
        }
    }
    let (mut q, singular_values) = pca_basis(&signals, m)?;
    if let Some(w) = &spectral_weight {
        // the weighted PCA's subspace is spanned by diag(w)^-1/2 U; orthonormalise it so Q
        // stays orthonormal (the projection every tool uses is Q^T)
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
        (Some(pp), _) => Some(pair_factors(&s, pp)),
    };
    let data = FitData {
        q: &q,
        lights: &e,
        materials: &s,
        pairs: factors,
        two_bounce_weight: opts.two_bounce_weight,
        max_cond: opts.max_cond,
        spectral_weight: spectral_weight.clone(),
    };
    if opts.solver == Solver::Direct {
        let rows = m * (p * qn + data.pairs.as_ref().map_or(0, |(l, _)| p * l.ncols()));
        if rows.saturating_mul(m * m) > DIRECT_MAX_JACOBIAN {
            return Err(FitError::InvalidOption(format!(
                "the direct solver would need a {rows} x {} Jacobian (limit {DIRECT_MAX_JACOBIAN} entries): use the reduced solver (same minimum) or fewer second-bounce pairs",
                m * m
            )));
        }
    }
    let objective = match opts.solver {
        Solver::Direct => direct_objective(&data),
        _ => reduced_objective(&data),
    };

    let intervals = opts
        .df_intervals
        .clone()
        .unwrap_or_else(|| default_intervals(&grid, m));
    let df_start = df_directions(&q, &grid, &intervals).map(|v| scale_columns(&objective, &v));

    let (t, eval, starts_tried) = match opts.solver {
        Solver::DrewFinlayson => {
            let t = df_start?.ok_or(FitError::Numerical(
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
                        names[i]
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
                    names[i]
                ));
            }
            (t, ev, p)
        }
        Solver::Direct | Solver::Reduced => {
            let mut starts: Vec<(String, DMatrix<f64>)> = Vec::new();
            for (i, block) in objective.one.iter().enumerate() {
                if let Some((t, _)) = closed_form_one_light(&objective, block) {
                    starts.push((format!("closed form ({})", names[i]), t));
                }
            }
            if p > 1
                && let Some(t) = mean_k_start(&objective)
            {
                starts.push(("mean-K eigenvectors".into(), t));
            }
            if let Ok(Some(t)) = df_start {
                starts.push(("Drew-Finlayson".into(), t));
            }
            if let Some(t) = scale_columns(&objective, &box_directions(&q, &equal_bands(n, m))) {
                starts.push(("equal bands".into(), t));
            }
            for (k, v) in random_directions(&q, opts.random_starts, opts.seed)
                .into_iter()
                .enumerate()
            {
                if let Some(t) = scale_columns(&objective, &v) {
                    starts.push((format!("random bands #{k}"), t));
                }
            }
            if starts.is_empty() {
                return Err(FitError::Numerical(
                    "no usable start for the sharpening solve",
                ));
            }
            let ropts = LmOptions {
                patience: opts.lm_patience,
                ..LmOptions::default()
            };
            let profile = std::env::var_os("SHARP_FIT_PROFILE").is_some();
            let results: Vec<Option<(DMatrix<f64>, Evaluation, u64)>> = starts
                .par_iter()
                .map(|(name, t0)| {
                    let clock = std::time::Instant::now();
                    let r = refine(&objective, t0, &ropts);
                    if profile {
                        eprintln!(
                            "profile m={m} start '{name}': {:.3} s, {:?} Jacobians, cost {:?}",
                            clock.elapsed().as_secs_f64(),
                            r.as_ref().map(|x| x.2),
                            r.as_ref().map(|x| x.1.total)
                        );
                    }
                    r
                })
                .collect();
            let mut best: Option<(usize, DMatrix<f64>, Evaluation, u64)> = None;
            let totals: Vec<f64> = results.iter().flatten().map(|r| r.1.total).collect();
            for (i, r) in results.into_iter().enumerate() {
                if let Some((t, ev, it)) = r
                    && best.as_ref().is_none_or(|b| ev.total < b.2.total)
                {
                    best = Some((i, t, ev, it));
                }
            }
            let (i, t, ev, iters) = best.ok_or(FitError::Numerical("every start diverged"))?;
            let agree = totals
                .iter()
                .filter(|&&c| c <= ev.total * (1.0 + 1e-6))
                .count();
            notes.push(format!(
                "best of {} starts: {} ({iters} Jacobians); {agree} of {} starts reached this minimum to 1e-6",
                starts.len(),
                starts[i].0,
                totals.len()
            ));
            if ev.cond > opts.max_cond * 1.05 {
                return Err(FitError::IllConditioned {
                    cond: ev.cond,
                    max_cond: opts.max_cond,
                });
            }
            (t, ev, starts.len())
        }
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
    let t = order_columns(&q, &t);
    let basis = make_basis(grid, q, t).ok_or(FitError::Numerical("T is singular"))?;
    Ok(FitOutcome {
        basis,
        cond_t: eval.cond,
        cost: eval.total,
        cost_one_bounce: eval.one_bounce,
        cost_two_bounce: eval.two_bounce,
        solver: opts.solver,
        starts_tried,
        singular_values,
        rank,
        notes,
    })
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
