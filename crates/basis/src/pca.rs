//! The orthonormal basis Q: uncentred PCA (SVD) of colour signals, the numerical rank of a
//! signal set, and the exact column compression that the PCA and the reduced solver share.

use crate::FitError;
use nalgebra::DMatrix;

/// Relative tolerance of [`signal_rank`]: a singular value counts when it exceeds
/// `RANK_RTOL * sigma_1`. 1e-12 is about 4500 ulps of the largest singular value, the size
/// of the rounding noise a QR/SVD of a few thousand double-precision columns leaves behind
/// (numpy's `matrix_rank` uses `max(rows, cols) * eps`, 8.5e-13 for 61 x 3807).
pub const RANK_RTOL: f64 = 1e-12;

/// A k x r matrix `L` (r = min(k, N)) with `L L^T = X X^T`, i.e. `X = L V^T` for some V with
/// orthonormal columns, so `||A X||_F = ||A L||_F` for every matrix A.
///
/// This is how many columns (materials, material pairs, colour signals) are replaced by at
/// most k "virtual" columns without changing any sum of squared linear residuals. It is
/// computed from the Householder QR of `X^T` (`X^T = V R`, `L = R^T`), not from the Gram
/// matrix `X X^T`, so that small residuals do not drown in the rounding of large ones.
pub fn compress_columns(x: &DMatrix<f64>) -> DMatrix<f64> {
    let (k, n) = x.shape();
    if n <= k {
        return x.clone();
    }
    let r = x.transpose().qr().unpack_r(); // k x k (n > k)
    r.transpose()
}

/// The first m left singular vectors of `signals` (n x N, one colour signal per column,
/// uncentred) and all min(n, N) singular values, largest first.
///
/// For wide inputs (N > n) the SVD is taken of the n x n compressed matrix
/// [`compress_columns`], which has the same left singular vectors and values. The sign of
/// each vector is fixed so that its largest-magnitude entry is positive (determinism).
pub fn pca_basis(signals: &DMatrix<f64>, m: usize) -> Result<(DMatrix<f64>, Vec<f64>), FitError> {
    let (n, cols) = signals.shape();
    if n == 0 || cols == 0 {
        return Err(FitError::Empty("colour signals"));
    }
    if let Some(pos) = signals.iter().position(|v| !v.is_finite()) {
        return Err(FitError::NonFiniteSignal {
            row: pos % n,
            column: pos / n,
        });
    }
    if m == 0 || m > n {
        return Err(FitError::InvalidM { m, n });
    }
    let compact = compress_columns(signals);
    let svd = compact.svd(true, false);
    let u = svd.u.as_ref().ok_or(FitError::Numerical(
        "SVD of the colour signals did not converge",
    ))?;
    let sv: Vec<f64> = svd.singular_values.iter().copied().collect();
    let rank = signal_rank(&sv);
    if m > rank {
        return Err(FitError::MAboveRank { m, rank });
    }
    let mut q = u.columns(0, m).into_owned();
    for mut col in q.column_iter_mut() {
        let imax = col.iamax();
        if col[imax] < 0.0 {
            col.neg_mut();
        }
    }
    Ok((q, sv))
}

/// Numerical rank of a signal set from its singular values (any order): the number of
/// values above `RANK_RTOL` times the largest. Zero for an empty or all-zero set.
pub fn signal_rank(singular_values: &[f64]) -> usize {
    let top = singular_values.iter().cloned().fold(0.0_f64, f64::max);
    if !(top > 0.0) || !top.is_finite() {
        return 0;
    }
    singular_values
        .iter()
        .filter(|&&s| s > RANK_RTOL * top)
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random(rows: usize, cols: usize, seed: u64) -> DMatrix<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        DMatrix::from_fn(rows, cols, |_, _| rng.random_range(-1.0..1.0))
    }

    #[test]
    fn compression_preserves_every_linear_residual() {
        let x = random(7, 300, 1);
        let l = compress_columns(&x);
        assert_eq!(l.shape(), (7, 7));
        let a = random(4, 7, 2);
        let direct = (&a * &x).norm_squared();
        let compact = (&a * &l).norm_squared();
        assert!(
            (direct - compact).abs() <= 1e-12 * direct,
            "{direct} vs {compact}"
        );
        // Gram matrices agree
        let g1 = &x * x.transpose();
        let g2 = &l * l.transpose();
        assert!((g1 - g2).norm() < 1e-10);
    }

    #[test]
    fn pca_matches_full_svd_and_is_orthonormal() {
        let x = random(12, 200, 3);
        let (q, sv) = pca_basis(&x, 5).unwrap();
        let full = x.clone().svd(true, false);
        for (a, b) in sv.iter().zip(full.singular_values.iter()) {
            assert!((a - b).abs() < 1e-10 * b.max(1.0));
        }
        let qtq = q.transpose() * &q;
        assert!((qtq - DMatrix::identity(5, 5)).norm() < 1e-12);
        // Same subspace as the full SVD's first 5 vectors.
        let u5 = full.u.unwrap().columns(0, 5).into_owned();
        let proj = &u5 * u5.transpose() - &q * q.transpose();
        assert!(proj.norm() < 1e-9);
    }

    #[test]
    fn rank_of_a_rank_three_set_is_three_and_m_above_it_is_refused() {
        let x = random(10, 3, 4) * random(3, 50, 5);
        let (_, sv) = pca_basis(&x, 2).unwrap();
        assert_eq!(signal_rank(&sv), 3);
        match pca_basis(&x, 4) {
            Err(FitError::MAboveRank { m: 4, rank: 3 }) => {}
            other => panic!("expected MAboveRank, got {other:?}"),
        }
    }

    #[test]
    fn bad_inputs_are_errors_not_panics() {
        let mut x = random(5, 8, 6);
        assert!(matches!(pca_basis(&x, 0), Err(FitError::InvalidM { .. })));
        assert!(matches!(pca_basis(&x, 6), Err(FitError::InvalidM { .. })));
        x[(2, 3)] = f64::NAN;
        assert!(matches!(
            pca_basis(&x, 2),
            Err(FitError::NonFiniteSignal { row: 2, column: 3 })
        ));
        assert_eq!(signal_rank(&[]), 0);
        assert_eq!(signal_rank(&[0.0, 0.0]), 0);
    }
}
