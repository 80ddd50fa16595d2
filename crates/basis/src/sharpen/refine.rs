//! Nonlinear refinement of T for the Drew & Finlayson (JOSA A 2003) / Waddle (CIC 2013;
//! thesis 2018) objective, with T flattened into m^2 parameters:
//!
//! - [`refine`]: Levenberg-Marquardt on the normal equations `(J^T J + mu D) d = -J^T r`
//!   (Marquardt scaling D = diag(J^T J), Nielsen's damping update) in the relative step
//!   `T -> T (I + D)` of [`Objective::normal_equations`], which builds `J^T J` in O(K m^4)
//!   from the row structure of the Jacobian instead of forming the m K x m^2 Jacobian
//!   (O(K m^5)). The objective is a small-residual nonlinear least-squares problem, where
//!   Gauss-Newton-type steps converge in tens of iterations; this is the solver `fit_basis`
//!   uses.
//! - [`refine_dense`]: the same LM on the explicit Jacobian of [`Objective::residuals`] (the
//!   previous solver; 8x slower per iteration at m = 12).
//!
//! Two independent reference solvers that the tests hold `refine` to (the `levenberg-marquardt`
//! crate's MINPACK port and argmin's L-BFGS) live in `reference.rs`, compiled for tests only,
//! so the library builds without argmin or levenberg-marquardt.

use super::objective::{Evaluation, Objective};
use nalgebra::{DMatrix, DVector};

/// Settings of one Levenberg-Marquardt run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LmOptions {
    /// Cap on residual evaluations, in units of (m^2 + 1) (MINPACK's "patience").
    pub patience: usize,
    /// Relative tolerance on the cost reduction and the step (ftol = xtol).
    pub tol: f64,
    /// Stop after this many Jacobians (normal-equation builds) in [`refine`]; `None`: no cap
    /// beyond `patience`. Used to screen many starts cheaply before refining the best.
    pub max_jacobians: Option<usize>,
}

impl Default for LmOptions {
    fn default() -> Self {
        LmOptions {
            patience: 4,
            tol: 1e-12,
            max_jacobians: None,
        }
    }
}

/// Minimise `objective` from `start` with Levenberg-Marquardt on the normal equations of
/// the relative step `T -> T (I + D)` ([`Objective::normal_equations`]: `J^T J` in
/// O(K m^4) without forming J). Returns the best T, its evaluation and the number of
/// normal-equation builds ("Jacobians"); `None` if the start is singular. Deterministic: no
/// randomness, no threads.
pub fn refine(
    objective: &Objective,
    start: &DMatrix<f64>,
    opts: &LmOptions,
) -> Option<(DMatrix<f64>, Evaluation, u64)> {
    let m = objective.m;
    let np = m * m;
    let max_iters = (opts.patience * (np + 1)).max(1);
    let max_jacobians = opts.max_jacobians.unwrap_or(usize::MAX) as u64;
    let mut t = start.clone();
    let mut ne = objective.normal_equations(&t)?;
    let mut cost = ne.cost;
    let mut mu = 1e-3 * ne.jtj.diagonal().max();
    let mut nu = 2.0;
    let mut jacobians = 1u64;
    let mut evaluations = 0usize;
    while evaluations < max_iters && jacobians < max_jacobians {
        // Marquardt scaling, floored so that a parameter with no influence still gets damping
        let dmax = ne.jtj.diagonal().max();
        let mut a = ne.jtj.clone();
        for i in 0..np {
            a[(i, i)] += mu * ne.jtj[(i, i)].max(1e-12 * dmax);
        }
        let Some(chol) = a.cholesky() else {
            mu *= nu;
            nu *= 2.0;
            evaluations += 1;
            continue;
        };
        let step = -chol.solve(&ne.jtr);
        // D is row-major in the step vector; T_new = T + T D
        let d = DMatrix::from_row_slice(m, m, step.as_slice());
        let t_new = &t + &t * &d;
        evaluations += 1;
        let new_cost = objective
            .evaluate(&t_new, false)
            .map_or(f64::INFINITY, |(e, _)| e.total);
        // predicted reduction of ||r||^2 by the linear model: -(2 g.d + d^T JtJ d)
        let predicted = -(2.0 * ne.jtr.dot(&step) + step.dot(&(&ne.jtj * &step)));
        let rho = if predicted > 0.0 {
            (cost - new_cost) / predicted
        } else {
            -1.0
        };
        if rho > 0.0 && new_cost.is_finite() {
            let improvement = cost - new_cost;
            let Some(ne_new) = objective.normal_equations(&t_new) else {
                break;
            };
            t = t_new;
            ne = ne_new;
            jacobians += 1;
            cost = ne.cost;
            mu *= (1.0 - (2.0 * rho - 1.0).powi(3)).max(1.0 / 3.0);
            nu = 2.0;
            let small_step = step.norm() <= opts.tol;
            if improvement <= opts.tol * cost || small_step {
                break;
            }
        } else {
            mu *= nu;
            nu *= 2.0;
            if !mu.is_finite() || mu > 1e30 * dmax.max(1e-300) {
                break;
            }
        }
    }
    let (eval, _) = objective.evaluate(&t, false)?;
    Some((t, eval, jacobians))
}

/// The Levenberg-Marquardt of [`refine`] with the explicit Jacobian of
/// [`Objective::residuals`] in absolute coordinates (`J^T J` by one GEMM of the m K x m^2
/// Jacobian, O(K m^5)): the solver `fit_basis` used before the relative normal equations,
/// kept as a reference and for the benchmark's before/after.
pub fn refine_dense(
    objective: &Objective,
    start: &DMatrix<f64>,
    opts: &LmOptions,
) -> Option<(DMatrix<f64>, Evaluation, u64)> {
    let m = objective.m;
    let np = m * m;
    let max_iters = (opts.patience * (np + 1)).max(1);
    let mut x = DVector::from_column_slice(start.as_slice());
    let as_t = |x: &DVector<f64>| DMatrix::from_column_slice(m, m, x.as_slice());
    let (mut r, j) = objective.residuals(&as_t(&x), true)?;
    let mut j = j?;
    let mut cost = r.norm_squared();
    let jt = j.transpose(); // nalgebra's tr_mul is a dot-product loop; `*` is a GEMM
    let mut jtj = &jt * &j;
    let mut g = &jt * &r;
    let mut mu = 1e-3 * jtj.diagonal().max();
    let mut nu = 2.0;
    let mut jacobians = 1u64;
    let mut evaluations = 0usize;
    while evaluations < max_iters {
        // Marquardt scaling, floored so that a parameter with no influence still gets damping
        let dmax = jtj.diagonal().max();
        let mut a = jtj.clone();
        for i in 0..np {
            a[(i, i)] += mu * jtj[(i, i)].max(1e-12 * dmax);
        }
        let Some(chol) = a.cholesky() else {
            mu *= nu;
            nu *= 2.0;
            evaluations += 1;
            continue;
        };
        let step = -chol.solve(&g);
        let x_new = &x + &step;
        evaluations += 1;
        let trial = objective.residuals(&as_t(&x_new), false);
        let new_cost = trial
            .as_ref()
            .map_or(f64::INFINITY, |(rn, _)| rn.norm_squared());
        // predicted reduction of ||r||^2 by the linear model: -(2 g.d + d^T JtJ d)
        let predicted = -(2.0 * g.dot(&step) + step.dot(&(&jtj * &step)));
        let rho = if predicted > 0.0 {
            (cost - new_cost) / predicted
        } else {
            -1.0
        };
        if rho > 0.0 && new_cost.is_finite() {
            let improvement = cost - new_cost;
            x = x_new;
            let Some((rn, Some(jn))) = objective.residuals(&as_t(&x), true) else {
                break;
            };
            r = rn;
            j = jn;
            jacobians += 1;
            cost = new_cost;
            let jt = j.transpose();
            jtj = &jt * &j;
            g = &jt * &r;
            mu *= (1.0 - (2.0 * rho - 1.0).powi(3)).max(1.0 / 3.0);
            nu = 2.0;
            let small_step = step.norm() <= opts.tol * (x.norm() + opts.tol);
            if improvement <= opts.tol * cost || small_step {
                break;
            }
        } else {
            mu *= nu;
            nu *= 2.0;
            if !mu.is_finite() || mu > 1e30 * dmax.max(1e-300) {
                break;
            }
        }
    }
    let t = as_t(&x);
    let (eval, _) = objective.evaluate(&t, false)?;
    Some((t, eval, jacobians))
}
