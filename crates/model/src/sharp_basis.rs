//! The result of a fit: an orthonormal basis Q, the sharpening transform T, and the sharp
//! basis Q~ = Q T with its pseudoinverse.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use sharp_spectra::Grid;

/// A sharp spectral basis on a grid.
///
/// Spectra are represented by m coefficients `c = pinv * s`; the colour signal of a light
/// `e` and a material `s` is `basis * (e~ .* s~)` (componentwise product of coefficients).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SharpBasis {
    /// The grid the basis vectors are sampled on (n samples).
    pub grid: Grid,
    /// Orthonormal PCA basis Q, n x m.
    pub q: DMatrix<f64>,
    /// Sharpening transform T, m x m.
    pub t: DMatrix<f64>,
    /// The sharp basis Q~ = Q T, n x m.
    pub basis: DMatrix<f64>,
    /// Pseudoinverse of Q~, m x n: `T^-1 Q^T`.
    pub pinv: DMatrix<f64>,
}

impl SharpBasis {
    /// Number of coefficients m.
    pub fn m(&self) -> usize {
        self.q.ncols()
    }

    /// Sharp coefficients of a spectrum sampled on `self.grid`.
    pub fn project(&self, spectrum: &[f64]) -> DVector<f64> {
        &self.pinv * DVector::from_column_slice(spectrum)
    }

    /// The spectrum (on `self.grid`) that coefficients `c` represent.
    pub fn reconstruct(&self, c: &DVector<f64>) -> DVector<f64> {
        &self.basis * c
    }
}
