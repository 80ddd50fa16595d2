//! What to fit: the request a caller builds (the CLI from its arguments, the demo from a
//! scene, a build pipeline from its own data).

use sharp_basis::FitOptions;
use sharp_basis::auto_m::{AUTO_M_MAX, AUTO_M_MIN, DEFAULT_TARGET_DE};
use sharp_basis::evaluate::EvalOptions;
use sharp_bundle::BundleOptions;
use sharp_colour::Observer;
use sharp_model::InputFile;
use sharp_spectra::SpectrumSet;

/// The largest m a fit accepts. Beyond it the solver's time grows past what an interactive
/// tool should take, and no published use of sharp bases needs more.
pub const MAX_M: usize = 16;

/// How many coefficients to fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MChoice {
    /// Exactly this m (1..=[`MAX_M`]).
    Fixed(usize),
    /// The smallest m in `m_min..=m_max` whose worst one- and two-bounce p99 over the lights
    /// is at most `target_de`.
    Auto {
        /// The dE00 target.
        target_de: f64,
        /// First m tried.
        m_min: usize,
        /// Last m tried.
        m_max: usize,
    },
}

impl MChoice {
    /// `--m auto` with the default range and target.
    pub fn auto() -> MChoice {
        MChoice::Auto {
            target_de: DEFAULT_TARGET_DE,
            m_min: AUTO_M_MIN,
            m_max: AUTO_M_MAX,
        }
    }
}

/// Everything a fit needs. Build it with [`FitRequest::new`] and change the fields that
/// differ from the defaults.
#[derive(Clone, Debug)]
pub struct FitRequest {
    /// The lights to fit for (on the fit's grid).
    pub lights: SpectrumSet,
    /// The materials to fit for (on the same grid).
    pub materials: SpectrumSet,
    /// How many coefficients.
    pub m: MChoice,
    /// Solver options (bounces, solver, seed, two-bounce weight).
    pub fit: FitOptions,
    /// The observer of the evaluation and of the bundle's matrices.
    pub observer: Observer,
    /// How the evaluation runs (Lab reference, number of two-bounce pairs and their seed,
    /// baselines). When `explicit_pairs` is `None`, [`crate::run_fit`] draws the pairs once
    /// and uses them for the evaluation and the bundle alike.
    pub eval: EvalOptions,
    /// Also fit Drew-Finlayson at the chosen m and evaluate it as a baseline.
    pub drew_finlayson_baseline: bool,
    /// Where the inputs came from (see [`crate::provenance`]); `None` hashes the sampled
    /// values of the two sets.
    pub inputs: Option<Vec<InputFile>>,
    /// Store the fit's wall-clock time in the report (the bundle is then not byte-identical
    /// between runs).
    pub record_timing: bool,
    /// Bundle options (tool version, adaptation, embedded spectra); its pair list is
    /// replaced by the evaluation's pairs.
    pub bundle: BundleOptions,
}

impl FitRequest {
    /// A request with the defaults of `sharp fit`: two-bounce-aware reduced solver, CIE 1931
    /// 2 degree observer on the lights' grid, Lab relative to each light's white, 20,000
    /// seeded two-bounce pairs, the RGB / PCA / full baselines and Drew-Finlayson.
    pub fn new(lights: SpectrumSet, materials: SpectrumSet, m: MChoice) -> FitRequest {
        let observer = Observer::cie1931_2(&lights.grid);
        FitRequest {
            lights,
            materials,
            m,
            fit: FitOptions::default(),
            observer,
            eval: EvalOptions::default(),
            drew_finlayson_baseline: true,
            inputs: None,
            record_timing: false,
            bundle: BundleOptions {
                tool_version: format!("sharp {}", env!("CARGO_PKG_VERSION")),
                ..BundleOptions::default()
            },
        }
    }
}
