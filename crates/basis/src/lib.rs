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
pub mod stats;
pub mod signals;

pub use fit::{fit_basis, FitError, FitOptions, FitOutcome, Solver, SpectralWeighting};
pub use pca::{pca_basis, signal_rank};
pub use report::{AutoMReport, BounceErrors, ErrorStats, FitReport, InputFile, LightErrors};
pub use sharp_basis::SharpBasis;
pub use signals::LightWeighting;
