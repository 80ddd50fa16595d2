//! Sharpening: the m x m transform T that makes coefficients multiply.
//!
//! The model is Drew & Finlayson's spectral sharpening for multiplication ("Multispectral
//! processing without spectra", JOSA A 20(7), 2003): with `Q~ = Q T`, the product of two
//! spectra is approximated by the componentwise product of their `pinv(Q~)` coefficients.
//! The objective over light x material pairs (and second bounces, kept well conditioned)
//! follows C. A. Waddle, "Real-Time Spectral Rendering" (CIC 2013) and the thesis "Fast
//! spectral multiplication for real-time rendering" (2018).
//!
//! - [`objective`]: the cost every solver minimises (or is judged by) and its gradient;
//! - [`direct`] and [`reduced`]: two constructions of that cost, every pair versus a few
//!   exactly equivalent virtual materials;
//! - [`closed_form`]: the exact one-light solution by eigendecomposition;
//! - [`drew_finlayson`]: interval sharpening, the published baseline;
//! - [`starts`]: initial T's for the nonlinear solve, and the least-squares column scaling;
//! - [`refine`]: Levenberg-Marquardt from a start on the relative-step normal equations
//!   ([`objective::Objective::normal_equations`], J^T J in O(K m^4) without forming J), with
//!   the dense-Jacobian LM kept beside it (the tests also hold it to MINPACK and argmin's
//!   L-BFGS, in the test-only `reference` module);
//! - [`perceptual`]: the linearised-CIEDE2000 objective (direct form, per-signal weights);
//! - [`nonnegative`]: the constrained solve of `--nonnegative` (materials' coefficients in
//!   [0, 1], lights' >= 0), a penalty continuation in Levenberg-Marquardt.

pub mod closed_form;
pub mod direct;
pub mod drew_finlayson;
pub mod nonnegative;
pub mod objective;
pub mod perceptual;
pub mod reduced;
pub mod refine;
pub mod starts;
pub mod tail;

use nalgebra::DMatrix;

/// What a sharpening objective is built from (lights already weighted).
#[derive(Clone, Debug)]
pub struct FitData<'a> {
    /// Orthonormal basis Q, n x m.
    pub q: &'a DMatrix<f64>,
    /// Lights as columns, n x p.
    pub lights: &'a DMatrix<f64>,
    /// Materials as columns, n x q.
    pub materials: &'a DMatrix<f64>,
    /// Second-bounce pair factors (left, right), n x N each; see
    /// [`crate::signals::pair_factors`].
    pub pairs: Option<(DMatrix<f64>, DMatrix<f64>)>,
    /// Weight of the relative second-bounce cost.
    pub two_bounce_weight: f64,
    /// cond(T) above which the conditioning penalty acts.
    pub max_cond: f64,
    /// Per-sample weights w of the spectral error `||diag(w)^(1/2) (Q~ (e~ o s~) - E o S)||^2`
    /// (`None`: all 1, plain least squares). With G = Q^T diag(w) Q = H^T H the residual in
    /// coefficients is `H (T (u o v) - c_w)`, `c_w = G^-1 Q^T diag(w) (E o S)`, still linear
    /// in S, so the reduction is unchanged.
    pub spectral_weight: Option<Vec<f64>>,
}

impl FitData<'_> {
    /// `(sum_ij ||E_i o S_j||_w^2, sum_i,pairs ||E_i o S_j o S_k||_w^2)`: the energy of the
    /// full one- and second-bounce signals under the spectral weight (the second is 0 without
    /// pairs). The pair factors reproduce sums of squares over all pairs exactly.
    pub fn full_energies(&self) -> (f64, f64) {
        let n = self.q.nrows();
        let w = |i: usize| self.spectral_weight.as_ref().map_or(1.0, |w| w[i]);
        let mut e1 = 0.0;
        let mut e2 = 0.0;
        for i in 0..n {
            let light2: f64 = self.lights.row(i).iter().map(|x| x * x).sum();
            let mat2: f64 = self.materials.row(i).iter().map(|x| x * x).sum();
            e1 += w(i) * light2 * mat2;
            if let Some((l, r)) = &self.pairs {
                let pair2: f64 = l
                    .row(i)
                    .iter()
                    .zip(r.row(i).iter())
                    .map(|(a, b)| (a * b) * (a * b))
                    .sum();
                e2 += w(i) * light2 * pair2;
            }
        }
        (e1, e2)
    }

    /// The matrix whose transpose maps a product signal to its target coefficients
    /// (`Q`, or `diag(w) Q G^-1` with a spectral weight), and the metric H.
    pub fn target_map(&self) -> (DMatrix<f64>, Option<DMatrix<f64>>) {
        match &self.spectral_weight {
            None => (self.q.clone(), None),
            Some(w) => {
                let mut wq = self.q.clone();
                for (r, mut row) in wq.row_iter_mut().enumerate() {
                    row *= w[r];
                }
                let g = self.q.transpose() * &wq;
                match g.clone().cholesky() {
                    Some(ch) => {
                        let h = ch.l().transpose();
                        let ginv = ch.inverse();
                        (wq * ginv, Some(h))
                    }
                    None => (self.q.clone(), None),
                }
            }
        }
    }
}

#[cfg(test)]
mod reference;
#[cfg(test)]
pub(crate) mod test_data;
#[cfg(test)]
mod tests;
