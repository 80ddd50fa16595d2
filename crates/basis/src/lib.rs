//! Sharp spectral bases: PCA of colour signals, sharpening transforms, evaluation.

pub mod sharp_basis;

pub use sharp_basis::SharpBasis;
