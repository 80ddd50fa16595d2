//! Nonlinear refinement of T: L-BFGS with a More-Thuente line search (argmin) on the
//! objective, T flattened column-major into m^2 parameters.

use super::objective::{Evaluation, Objective};
use argmin::core::{CostFunction, Error, Executor, Gradient, State};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::LBFGS;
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
        RefineOptions { max_iters: 400, tol_grad: 1e-11, tol_cost: 1e-15, memory: 12 }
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

/// Minimise `objective` from `start` with L-BFGS. Returns the best T visited, its
/// evaluation and the iterations run; `None` if the start itself is singular.
pub fn refine(objective: &Objective, start: &DMatrix<f64>, opts: &RefineOptions) -> Option<(DMatrix<f64>, Evaluation, u64)> {
    let (start_eval, _) = objective.evaluate(start, false)?;
    let best = RefCell::new(None);
    let problem = Problem { objective, best: &best };
    let init = DVector::from_column_slice(start.as_slice());
    problem.record(start_eval.total, &init);
    let problem = Problem { objective, best: &best };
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
