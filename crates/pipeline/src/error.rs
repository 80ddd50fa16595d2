//! Why a fit request could not be carried out.

use sharp_basis::FitError;
use sharp_basis::auto_m::AutoMError;
use sharp_basis::evaluate::EvalError;
use sharp_bundle::BundleError;

/// Why [`crate::run_fit`] or a helper of this crate failed. Every message says which step
/// failed and why, in words a user can act on.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// The request itself is unusable (refused before any work starts).
    #[error("{0}")]
    Invalid(String),
    /// A light is zero, negative everywhere or not finite after resampling.
    #[error("{0}")]
    Light(String),
    /// The solver failed at this m.
    #[error("fit at m = {m}: {source}")]
    Fit {
        /// The m being fitted.
        m: usize,
        /// The solver's error.
        #[source]
        source: FitError,
    },
    /// `--m auto` could not choose.
    #[error("{0}")]
    AutoM(#[from] AutoMError),
    /// The evaluation failed.
    #[error("evaluation: {0}")]
    Eval(#[from] EvalError),
    /// The bundle could not be built.
    #[error("building the bundle: {0}")]
    Bundle(#[from] BundleError),
    /// An input could not be read to hash it.
    #[error("{path}: cannot read to hash it: {source}")]
    Io {
        /// The input.
        path: String,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
}
