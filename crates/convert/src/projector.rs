//! Spectra to sharp coefficients: `c = pinv * s`, one spectrum at a time or a batch at once
//! as a matrix-matrix product (what makes converting a million spectra a fraction of a second).

use nalgebra::{DMatrix, DMatrixView, DMatrixViewMut};

/// The m x n pseudoinverse of a bundle's sharp basis, ready to project spectra on its grid.
#[derive(Clone, Debug)]
pub struct Projector {
    pinv: DMatrix<f64>,
}

impl Projector {
    /// A projector from an m x n pseudoinverse.
    pub fn new(pinv: DMatrix<f64>) -> Projector {
        Projector { pinv }
    }

    /// The projector of a bundle.
    pub fn from_bundle(bundle: &sharp_bundle::Bundle) -> Projector {
        Projector::new(bundle.basis().pinv.clone())
    }

    /// Number of coefficients m.
    pub fn m(&self) -> usize {
        self.pinv.nrows()
    }

    /// Number of grid samples n a spectrum must have.
    pub fn n(&self) -> usize {
        self.pinv.ncols()
    }

    /// The pseudoinverse.
    pub fn pinv(&self) -> &DMatrix<f64> {
        &self.pinv
    }

    /// Coefficients of one spectrum (length n).
    pub fn project(&self, spectrum: &[f64]) -> Vec<f64> {
        assert_eq!(
            spectrum.len(),
            self.n(),
            "Projector::project: spectrum length"
        );
        let mut out = vec![0.0; self.m()];
        self.project_into(spectrum, &mut out);
        out
    }

    /// Coefficients of one spectrum into `out` (length m): one matrix-vector product.
    pub fn project_into(&self, spectrum: &[f64], out: &mut [f64]) {
        let n = self.n();
        assert_eq!(
            spectrum.len(),
            n,
            "Projector::project_into: spectrum length"
        );
        for (j, o) in out.iter_mut().enumerate() {
            let row = self.pinv.row(j);
            *o = (0..n).map(|k| row[k] * spectrum[k]).sum();
        }
    }

    /// Coefficients of many spectra: `spectra` holds N spectra of n samples one after another,
    /// `out` receives N sets of m coefficients one after another. One GEMM (n x N columns in,
    /// m x N columns out), so the cost per spectrum is a few hundred fused multiply-adds.
    pub fn project_batch(&self, spectra: &[f64], out: &mut [f64]) {
        let (m, n) = (self.m(), self.n());
        assert_eq!(
            spectra.len() % n,
            0,
            "Projector::project_batch: not a whole number of spectra"
        );
        let count = spectra.len() / n;
        assert_eq!(
            out.len(),
            count * m,
            "Projector::project_batch: output length"
        );
        let s = DMatrixView::from_slice(spectra, n, count);
        let mut c = DMatrixViewMut::from_slice(out, m, count);
        c.gemm(1.0, &self.pinv, &s, 0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn batch_equals_one_at_a_time_and_the_explicit_sum() {
        let (m, n) = (5, 13);
        let pinv = DMatrix::from_fn(m, n, |r, c| ((r * 31 + c * 17) % 11) as f64 / 7.0 - 0.6);
        let p = Projector::new(pinv.clone());
        let spectra: Vec<f64> = (0..n * 40)
            .map(|i| ((i * 7919) % 101) as f64 / 100.0)
            .collect();
        let mut batch = vec![0.0; m * 40];
        p.project_batch(&spectra, &mut batch);
        for k in 0..40 {
            let one = p.project(&spectra[k * n..(k + 1) * n]);
            for r in 0..m {
                let explicit: f64 = (0..n).map(|c| pinv[(r, c)] * spectra[k * n + c]).sum();
                assert!((one[r] - explicit).abs() < 1e-12);
                assert!((batch[k * m + r] - explicit).abs() < 1e-12);
            }
        }
    }
}
