//! Sharp spectral bases: PCA of colour signals, sharpening transforms, evaluation.

pub mod auto_m;
pub mod baselines;
pub mod evaluate;
pub mod fit;
pub mod pairs;
pub mod pca;
pub mod report;
pub mod sharp_basis;
pub mod sharpen;
pub mod signals;
pub mod stats;

pub use fit::{FitError, FitOptions, FitOutcome, Solver, SpectralWeighting, fit_basis};
pub use pca::{pca_basis, signal_rank};
pub use report::{AutoMReport, BounceErrors, ErrorStats, FitReport, InputFile, LightErrors};
pub use sharp_basis::SharpBasis;
pub use signals::LightWeighting;
