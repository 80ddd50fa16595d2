//! The closed-form one-light solution.
//!
//! For one light, Drew & Finlayson's (JOSA A 2003) sharpening problem reduces to a linear
//! least-squares fit followed by an eigendecomposition; Waddle (CIC 2013; thesis 2018) uses it
//! as the per-light solution that the multi-light, two-bounce fit starts from.
//!
//! Under one light with coefficients a, a material b maps to `K b` with
//! `K = T diag(T^-1 a) T^-1`. Any diagonalisable K with nonzero eigenvalues is of that form,
//! so the best K is the linear least-squares fit `min ||K B - C||_F` (convex), and T follows
//! from its eigendecomposition `K = V diag(lambda) V^-1`: `T = V diag((V^-1 a) / lambda)`
//! makes `T^-1 a = lambda`, hence `T diag(T^-1 a) T^-1 = K`. The cost then equals the
//! least-squares bound, the lowest any T can reach for that light.
//!
//! If K has a complex-conjugate eigenpair (no real T reproduces it), the pair's eigenvector
//! `x +- i y` is replaced by the real directions x and y, and the columns are scaled by
//! least squares ([`scale_columns`]); the result is then only a start, which the nonlinear
//! solve improves. Eigenvalues that coincide (to 1e-9 relative) share a null space, whose
//! smallest right singular vectors give independent eigenvectors.

use super::objective::{Objective, OneBounceBlock};
use super::starts::scale_columns;
use nalgebra::{Complex, DMatrix, DVector};

/// The least-squares K of one light's one-bounce block: `min_K ||K B - C||_F`.
pub fn fit_k(block: &OneBounceBlock) -> Option<DMatrix<f64>> {
    let bt = block.materials.transpose();
    let ct = block.targets.transpose();
    let svd = bt.svd(true, true);
    let kt = svd.solve(&ct, 1e-14 * svd.singular_values.max()).ok()?;
    Some(kt.transpose())
}

/// The least-squares bound `min_K ||K B - C||_F^2` of a block (absolute residual energy).
pub fn least_squares_bound(block: &OneBounceBlock) -> Option<f64> {
    let k = fit_k(block)?;
    Some((k * &block.materials - &block.targets).norm_squared())
}

/// Real eigen-directions of K: columns of V, the eigenvalues, and whether a complex pair had
/// to be split into real and imaginary parts.
pub fn eigen_directions(k: &DMatrix<f64>) -> Option<(DMatrix<f64>, Vec<f64>, bool)> {
    let m = k.nrows();
    let lambdas = k.clone().schur().complex_eigenvalues();
    let scale = lambdas.iter().map(|l| l.norm()).fold(0.0, f64::max);
    if !(scale > 0.0) || !scale.is_finite() {
        return None;
    }
    let tol = 1e-9 * scale;
    let mut cols: Vec<DVector<f64>> = Vec::with_capacity(m);
    let mut values: Vec<f64> = Vec::with_capacity(m);
    let mut complex = false;
    let mut done = vec![false; m];
    for i in 0..m {
        if done[i] {
            continue;
        }
        let l = lambdas[i];
        if l.im.abs() <= tol {
            // real: cluster equal eigenvalues and take the cluster's null space
            let cluster: Vec<usize> = (i..m)
                .filter(|&j| {
                    !done[j] && lambdas[j].im.abs() <= tol && (lambdas[j].re - l.re).abs() <= tol
                })
                .collect();
            let shifted = k - DMatrix::identity(m, m) * l.re;
            let svd = shifted.svd(false, true);
            let vt = svd.v_t?;
            let mut order: Vec<usize> = (0..m).collect();
            order.sort_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]));
            for (c, &j) in cluster.iter().enumerate() {
                cols.push(vt.row(order[c]).transpose());
                values.push(l.re);
                done[j] = true;
            }
        } else {
            complex = true;
            // the conjugate partner
            let partner =
                (i + 1..m).find(|&j| !done[j] && (lambdas[j] - l.conj()).norm() <= tol * 10.0);
            let shifted = DMatrix::<Complex<f64>>::from_fn(m, m, |r, c| {
                Complex::new(k[(r, c)], 0.0) - if r == c { l } else { Complex::new(0.0, 0.0) }
            });
            let svd = shifted.svd(false, true);
            let vt = svd.v_t?;
            let j = svd.singular_values.imin();
            let x = vt.row(j).transpose();
            cols.push(DVector::from_iterator(m, x.iter().map(|z| z.re)));
            values.push(l.re);
            done[i] = true;
            if let Some(pj) = partner {
                cols.push(DVector::from_iterator(m, x.iter().map(|z| z.im)));
                values.push(l.re);
                done[pj] = true;
            }
        }
    }
    if cols.len() != m {
        return None;
    }
    Some((DMatrix::from_columns(&cols), values, complex))
}

/// The closed-form T for one light's block: exact when K has real, nonzero eigenvalues;
/// otherwise (complex pair) the least-squares-scaled real directions, flagged `false`.
pub fn closed_form_one_light(
    objective: &Objective,
    block: &OneBounceBlock,
) -> Option<(DMatrix<f64>, bool)> {
    let k = fit_k(block)?;
    let (v, lambda, complex) = eigen_directions(&k)?;
    if complex {
        return scale_columns(objective, &v).map(|t| (t, false));
    }
    let vinv = v.clone().try_inverse()?;
    let a = &vinv * &block.light;
    let mut t = v;
    for (c, mut col) in t.column_iter_mut().enumerate() {
        let s = a[c] / lambda[c];
        if !s.is_finite() || s == 0.0 {
            return None;
        }
        col *= s;
    }
    Some((t, true))
}

/// A start for several lights: eigen-directions of the mean of their least-squares K's
/// (they share eigenvectors only if one T fits every light), scaled by least squares.
pub fn mean_k_start(objective: &Objective) -> Option<DMatrix<f64>> {
    let m = objective.m;
    let mut mean = DMatrix::<f64>::zeros(m, m);
    for block in &objective.one {
        // normalise each K so that lights of different brightness count equally
        let k = fit_k(block)?;
        let norm = k.norm();
        if norm > 0.0 {
            mean += k / norm;
        }
    }
    let (v, _, _) = eigen_directions(&mean)?;
    scale_columns(objective, &v)
}
