//! The direct ("sledgehammer") objective: one residual per light x material (and per light x
//! sampled material pair). Exactly the sum the problem states; slow on big sets, kept to
//! verify the reduced objective and for small scenes. The sum is Drew & Finlayson's (JOSA A
//! 2003) multiplication error with Waddle's (CIC 2013; thesis 2018) second bounces.

use super::FitData;
use super::objective::{Objective, OneBounceBlock, PairInputs, TwoBounceBlock};
use nalgebra::DMatrix;

/// The objective with every light x material pair as its own residual.
pub fn direct_objective(data: &FitData) -> Objective {
    let q = data.q;
    let qt = q.transpose(); // `*` is a GEMM, nalgebra's tr_mul a dot loop
    let (target_map, metric) = data.target_map();
    let tt = target_map.transpose();
    let b = &qt * data.materials;
    let mut one = Vec::new();
    let mut two = Vec::new();
    for e in data.lights.column_iter() {
        let light = &qt * e;
        let targets = &tt * scale_rows(data.materials, e.as_slice());
        one.push(OneBounceBlock {
            light: light.clone(),
            materials: b.clone(),
            targets,
        });
        if let Some((left, right)) = &data.pairs {
            let products = scale_rows(&left.component_mul(right), e.as_slice());
            two.push(TwoBounceBlock {
                light,
                inputs: PairInputs::Explicit {
                    left: &qt * left,
                    right: &qt * right,
                },
                targets: &tt * &products,
            });
        }
    }
    let (e1, e2) = data.full_energies();
    Objective::new(
        q.ncols(),
        one,
        two,
        data.two_bounce_weight,
        data.max_cond,
        metric,
    )
    .with_full_energy(e1, e2)
}

/// `diag(e) x` for spectra stored as columns.
pub(crate) fn scale_rows(x: &DMatrix<f64>, e: &[f64]) -> DMatrix<f64> {
    let mut out = x.clone();
    for (r, mut row) in out.row_iter_mut().enumerate() {
        row *= e[r];
    }
    out
}
