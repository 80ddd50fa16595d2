//! Sharp spectral bases: PCA of colour signals, sharpening transforms, evaluation.

pub mod report;
pub mod sharp_basis;

pub use report::{AutoMReport, BounceErrors, ErrorStats, FitReport, InputFile, LightErrors};
pub use sharp_basis::SharpBasis;
