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
//! - [`refine_minpack`]: the `levenberg-marquardt` crate on the same residuals, and
//! - [`refine_lbfgs`]: L-BFGS with a More-Thuente line search (argmin) on cost and
//!   gradient; both kept as independent references that the tests hold `refine` to.

use super::objective::{Evaluation, Objective};
use argmin::core::{CostFunction, Error, Executor, Gradient, State};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::LBFGS;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::Dyn;
use nalgebra::storage::Owned;
use nalgebra::{DMatrix, DVector};
use std::cell::RefCell;

/// Settings of one L-BFGS run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefineOptions {
    /// Iteration cap.
    pub max_iters: u64,
    /// Stop when the gradient norm falls below this.
    pub tol_grad: f64,
    /// Stop when an iteration improves the cost by less than this (absolute; costs are
    /// relative energies, so 1e-15 is far below anything that matters).
    pub tol_cost: f64,
    /// L-BFGS history length.
    pub memory: usize,
}

impl Default for RefineOptions {
    fn default() -> Self {
        RefineOptions {
            max_iters: 400,
            tol_grad: 1e-11,
            tol_cost: 1e-15,
            memory: 12,
        }
    }
}

/// Cost returned where T is singular: large but finite so the line search backs off.
const SINGULAR_COST: f64 = 1e10;

struct Problem<'a> {
    objective: &'a Objective,
    /// Best point seen, so that a line-search failure near the optimum loses nothing.
    best: &'a RefCell<Option<(f64, DVector<f64>)>>,
}

impl Problem<'_> {
    fn matrix(&self, p: &DVector<f64>) -> DMatrix<f64> {
        DMatrix::from_column_slice(self.objective.m, self.objective.m, p.as_slice())
    }
    fn record(&self, cost: f64, p: &DVector<f64>) {
        let mut best = self.best.borrow_mut();
        if best.as_ref().is_none_or(|(c, _)| cost < *c) {
            *best = Some((cost, p.clone()));
        }
    }
}

impl CostFunction for Problem<'_> {
    type Param = DVector<f64>;
    type Output = f64;
    fn cost(&self, p: &Self::Param) -> Result<f64, Error> {
        match self.objective.evaluate(&self.matrix(p), false) {
            Some((e, _)) => {
                self.record(e.total, p);
                Ok(e.total)
            }
            None => Ok(SINGULAR_COST),
        }
    }
}

impl Gradient for Problem<'_> {
    type Param = DVector<f64>;
    type Gradient = DVector<f64>;
    fn gradient(&self, p: &Self::Param) -> Result<DVector<f64>, Error> {
        match self.objective.evaluate(&self.matrix(p), true) {
            Some((e, Some(g))) => {
                self.record(e.total, p);
                Ok(DVector::from_column_slice(g.as_slice()))
            }
            _ => Ok(DVector::zeros(p.len())),
        }
    }
}

/// Minimise `objective` from `start` with L-BFGS (argmin). Returns the best T visited, its
/// evaluation and the iterations run; `None` if the start itself is singular.
pub fn refine_lbfgs(
    objective: &Objective,
    start: &DMatrix<f64>,
    opts: &RefineOptions,
) -> Option<(DMatrix<f64>, Evaluation, u64)> {
    let (start_eval, _) = objective.evaluate(start, false)?;
    let best = RefCell::new(None);
    let problem = Problem {
        objective,
        best: &best,
    };
    let init = DVector::from_column_slice(start.as_slice());
    problem.record(start_eval.total, &init);
    let problem = Problem {
        objective,
        best: &best,
    };
    let mut iters = 0;
    let solver = LBFGS::new(MoreThuenteLineSearch::new(), opts.memory)
        .with_tolerance_grad(opts.tol_grad)
        .and_then(|s| s.with_tolerance_cost(opts.tol_cost));
    if let Ok(solver) = solver {
        let run = Executor::new(problem, solver)
            .configure(|state| state.param(init).max_iters(opts.max_iters))
            .run();
        // A line-search failure is an ordinary way to stop near the optimum: the best
        // point recorded during the run is kept either way.
        if let Ok(result) = run {
            iters = result.state().get_iter();
        }
    }
    let (_, best) = best.into_inner()?;
    let t = DMatrix::from_column_slice(objective.m, objective.m, best.as_slice());
    let (eval, _) = objective.evaluate(&t, false)?;
    Some((t, eval, iters))
}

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

/// Residual value used where T is singular: the step is rejected and the trust region
/// shrinks, instead of ending the run.
const SINGULAR_RESIDUAL: f64 = 1e3;

struct LmProblem<'a> {
    objective: &'a Objective,
    params: DVector<f64>,
    best: &'a RefCell<Option<(f64, DVector<f64>)>>,
}

impl LmProblem<'_> {
    fn matrix(&self) -> DMatrix<f64> {
        DMatrix::from_column_slice(self.objective.m, self.objective.m, self.params.as_slice())
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for LmProblem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.params.copy_from(x);
    }

    fn params(&self) -> DVector<f64> {
        self.params.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        match self.objective.residuals(&self.matrix(), false) {
            Some((r, _)) => {
                let cost = r.norm_squared();
                let mut best = self.best.borrow_mut();
                if best.as_ref().is_none_or(|(c, _)| cost < *c) {
                    *best = Some((cost, self.params.clone()));
                }
                Some(r)
            }
            None => Some(DVector::from_element(
                self.objective.residual_count(),
                SINGULAR_RESIDUAL,
            )),
        }
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        self.objective
            .residuals(&self.matrix(), true)
            .and_then(|(_, j)| j)
    }
}

/// Minimise `objective` from `start` with the `levenberg-marquardt` crate (MINPACK). Returns
/// the best T visited, its evaluation and the number of residual evaluations.
pub fn refine_minpack(
    objective: &Objective,
    start: &DMatrix<f64>,
    opts: &LmOptions,
) -> Option<(DMatrix<f64>, Evaluation, u64)> {
    objective.evaluate(start, false)?;
    let best = RefCell::new(None);
    let problem = LmProblem {
        objective,
        params: DVector::from_column_slice(start.as_slice()),
        best: &best,
    };
    let (_, report) = LevenbergMarquardt::new()
        .with_ftol(opts.tol)
        .with_xtol(opts.tol)
        .with_gtol(0.0)
        .with_patience(opts.patience)
        .minimize(problem);
    let (_, params) = best.into_inner()?;
    let t = DMatrix::from_column_slice(objective.m, objective.m, params.as_slice());
    let (eval, _) = objective.evaluate(&t, false)?;
    Some((t, eval, report.number_of_evaluations as u64))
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
