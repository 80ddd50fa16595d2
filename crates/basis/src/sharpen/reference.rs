//! Reference solvers for the tests (compiled only under `cfg(test)`): the same objective
//! minimised by independent implementations, so that [`super::refine::refine`] is checked
//! against code it shares nothing with.
//!
//! - [`refine_minpack`]: the `levenberg-marquardt` crate (a port of MINPACK's `lmder`) on the
//!   residuals of [`Objective::residuals`];
//! - [`refine_lbfgs`]: L-BFGS with a More-Thuente line search (argmin) on cost and gradient.

use super::objective::{Evaluation, Objective};
use super::refine::LmOptions;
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
