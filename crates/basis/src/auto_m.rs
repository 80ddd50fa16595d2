//! `--m auto`: the smallest m whose sharp basis meets a colour-difference target.
//!
//! Walks m upward with one [`NestedFitter`] (each m's fit also starts from the previous
//! one, so the fit's own cost never rises with m). Tries m = 3, 4, ... up to 12 (never above the numerical rank of the colour signals, where
//! the basis would have nothing left to describe), fits a basis at each m with the same
//! options, evaluates it, and stops at the first m whose one- and two-bounce p99 dE00 under
//! every light are at most the target. When none does, it keeps the m with the lowest worst
//! p99 and says by how much that misses.

use crate::evaluate::{EvalError, EvalOptions, evaluate, worst_p99};
use crate::fit::NestedFitter;
use crate::report::{AutoMReport, LightErrors};
use crate::{FitError, FitOptions, FitOutcome};
use sharp_colour::Observer;
use sharp_spectra::SpectrumSet;

/// Smallest m `--m auto` tries.
pub const AUTO_M_MIN: usize = 3;
/// Largest m `--m auto` tries.
pub const AUTO_M_MAX: usize = 12;
/// Default dE00 target of `--target-de`.
pub const DEFAULT_TARGET_DE: f64 = 1.0;

/// The search range and target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AutoMOptions {
    /// Worst p99 dE00 (one and two bounces, every light) the chosen m must meet.
    pub target_de: f64,
    /// First m tried.
    pub m_min: usize,
    /// Last m tried.
    pub m_max: usize,
}

impl Default for AutoMOptions {
    fn default() -> Self {
        AutoMOptions {
            target_de: DEFAULT_TARGET_DE,
            m_min: AUTO_M_MIN,
            m_max: AUTO_M_MAX,
        }
    }
}

/// The chosen fit, its errors, and why it was chosen.
#[derive(Clone, Debug)]
pub struct AutoMResult {
    /// The fit at the chosen m.
    pub outcome: FitOutcome,
    /// Its evaluation (the same as `evaluate` on the fit's own sets).
    pub errors: Vec<LightErrors>,
    /// What was tried and why the search stopped.
    pub report: AutoMReport,
}

/// Why `--m auto` could not choose.
#[derive(Debug, thiserror::Error)]
pub enum AutoMError {
    /// The range or target is unusable.
    #[error("invalid --m auto settings: {0}")]
    Invalid(String),
    /// A fit failed.
    #[error("fit at m = {m} failed: {source}")]
    Fit {
        /// The m being fitted.
        m: usize,
        /// The solver's error.
        #[source]
        source: FitError,
    },
    /// An evaluation failed.
    #[error("evaluation at m = {m} failed: {source}")]
    Eval {
        /// The m being evaluated.
        m: usize,
        /// The evaluation error.
        #[source]
        source: EvalError,
    },
}

/// Runs the search. `on_step(m, worst_p99)` is called after each m is evaluated (for a
/// progress display).
pub fn auto_m(
    lights: &SpectrumSet,
    materials: &SpectrumSet,
    observer: &Observer,
    fit: &FitOptions,
    eval: &EvalOptions,
    auto: &AutoMOptions,
    mut on_step: impl FnMut(usize, f64),
) -> Result<AutoMResult, AutoMError> {
    if !(auto.target_de.is_finite() && auto.target_de > 0.0) {
        return Err(AutoMError::Invalid(format!(
            "target dE00 must be a positive number, got {}",
            auto.target_de
        )));
    }
    if auto.m_min < 1 || auto.m_min > auto.m_max {
        return Err(AutoMError::Invalid(format!(
            "empty m range {}..={}",
            auto.m_min, auto.m_max
        )));
    }
    let bounces = if eval.two_bounce_pairs > 0 {
        "one- and two-bounce"
    } else {
        "one-bounce"
    };
    let mut tried: Vec<(usize, f64)> = Vec::new();
    let mut best: Option<(FitOutcome, Vec<LightErrors>, f64)> = None;
    let mut rank_stop: Option<usize> = None;
    let mut refused: Vec<String> = Vec::new();
    let mut m = auto.m_min;
    // One fitter for the whole walk: with nested fits (the default) each m starts from the
    // previous one, so the fit's cost never rises as m grows, and no m is fitted twice.
    let mut fitter: Option<NestedFitter> = None;
    while m <= auto.m_max {
        let attempt = match fitter.as_mut() {
            Some(f) if m <= f.m_max() => f.fit(m),
            _ => match NestedFitter::new(lights, materials, auto.m_max.max(m), fit) {
                Ok(mut f) => {
                    let r = f.fit(m);
                    fitter = Some(f);
                    r
                }
                // the range reaches above the rank: fit up to the rank (or fail at this m)
                Err(FitError::MAboveRank { rank, .. }) if rank >= m => {
                    match NestedFitter::new(lights, materials, rank, fit) {
                        Ok(mut f) => {
                            let r = f.fit(m);
                            fitter = Some(f);
                            r
                        }
                        Err(e) => Err(e),
                    }
                }
                Err(e) => Err(e),
            },
        };
        let outcome = match attempt {
            Ok(o) => o,
            Err(FitError::MAboveRank { rank, .. }) => {
                // Signals too few for the whole range: try m = rank itself once, then stop.
                if tried.is_empty() && rank >= 1 && rank < m {
                    rank_stop = Some(rank);
                    m = rank;
                    continue;
                }
                rank_stop = Some(rank);
                break;
            }
            // A T that cannot be kept well-conditioned at this m is no answer; a larger m may be.
            Err(e @ FitError::IllConditioned { .. }) => {
                refused.push(format!("m = {m} refused ({e})"));
                m += 1;
                continue;
            }
            Err(source) => return Err(AutoMError::Fit { m, source }),
        };
        let rank = outcome.rank;
        let errors = evaluate(&outcome.basis, lights, materials, observer, eval)
            .map_err(|source| AutoMError::Eval { m, source })?;
        let worst = worst_p99(&errors);
        tried.push((m, worst));
        on_step(m, worst);
        let met = worst <= auto.target_de;
        if best.as_ref().is_none_or(|b| worst < b.2) || met {
            best = Some((outcome, errors, worst));
        }
        if met {
            let (outcome, errors, worst) = best.expect("just set");
            let rank_note = match rank_stop {
                Some(rank) => format!(" (m = {rank} is also the rank of the colour signals)"),
                None => String::new(),
            };
            let reason = format!(
                "m = {m} is the smallest m in {}..={} whose {bounces} p99 under every light \
                 (worst {worst:.3} dE00) meets the target {:.3}{rank_note}{}",
                auto.m_min.min(m),
                auto.m_max,
                auto.target_de,
                refused_note(&refused)
            );
            return Ok(AutoMResult {
                outcome,
                errors,
                report: AutoMReport {
                    target_de: auto.target_de,
                    tried,
                    target_met: true,
                    reason,
                },
            });
        }
        if m >= rank || rank_stop.is_some() {
            rank_stop = Some(rank);
            break;
        }
        m += 1;
    }
    let Some((outcome, errors, worst)) = best else {
        return Err(AutoMError::Invalid(format!(
            "no m in {}..={} gave a usable fit{}",
            auto.m_min,
            auto.m_max,
            refused_note(&refused)
        )));
    };
    let chosen = outcome.basis.m();
    let limit = match rank_stop {
        Some(rank) => format!(
            "stopped at m = {rank}, the rank of the colour signals (a larger m has nothing left to describe)"
        ),
        None => format!("no m in {}..={} meets it", auto.m_min, auto.m_max),
    };
    let reason = format!(
        "target {:.3} dE00 not met: {limit}; the best is m = {chosen} with worst {bounces} p99 \
         {worst:.3} dE00, {:.3} over the target{}",
        auto.target_de,
        worst - auto.target_de,
        refused_note(&refused)
    );
    Ok(AutoMResult {
        outcome,
        errors,
        report: AutoMReport {
            target_de: auto.target_de,
            tried,
            target_met: false,
            reason,
        },
    })
}

fn refused_note(refused: &[String]) -> String {
    if refused.is_empty() {
        String::new()
    } else {
        format!(" ({})", refused.join("; "))
    }
}
