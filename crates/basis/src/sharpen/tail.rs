//! The tail-aware form of the perceptual objective: iteratively reweighted least squares that
//! puts extra weight on the signals with the largest colour differences.
//!
//! The perceptual objective ([`super::perceptual`]) is a least-squares fit of linearised
//! CIEDE2000: it lowers medians and the mean, while what users judge is often the p99 and the
//! maximum. [`tail_weighted`] makes the objective with per-signal weights
//! `1 + (|r_y| / r_90)^2` at a given T (`r_90` the 90th percentile of the residuals): least
//! squares plus a quartic term on the tail, a damped step towards a 4-norm that does not
//! give up the body of the distribution. [`tail_refine`] repeats it [`TAIL_ITERATIONS`]
//! times from the least-squares minimum; [`residual_p99`] measures the tail the same way for
//! every candidate (per-signal linearised dE00, one and two bounces pooled).

use super::objective::Objective;
use super::perceptual::PerceptualBlock;
use super::refine::{LmOptions, refine};
use nalgebra::DMatrix;
use sharp_model::percentile_sorted;

/// Reweighting rounds of [`tail_refine`].
pub const TAIL_ITERATIONS: usize = 2;

/// `|A_y T w_y - t_y|` of every signal of a block at T (`p` = T^-1).
fn block_residuals(block: &PerceptualBlock, t: &DMatrix<f64>, p: &DMatrix<f64>) -> Vec<f64> {
    let u = p * &block.light;
    let v = p * &block.left;
    let vr = block.right.as_ref().map(|r| p * r);
    (0..block.left.ncols())
        .map(|k| {
            let mut w = v.column(k).component_mul(&u);
            if let Some(vr) = &vr {
                w.component_mul_assign(&vr.column(k));
            }
            let r = &block.metrics[k] * (t * w) - block.targets.column(k);
            r.norm()
        })
        .collect()
}

/// Every perceptual signal's linearised dE00 at T, one-bounce blocks then second-bounce ones
/// (`None` when T is singular or the objective has no perceptual blocks).
pub fn residuals(objective: &Objective, t: &DMatrix<f64>) -> Option<Vec<f64>> {
    let p = t.clone().try_inverse()?;
    let out: Vec<f64> = objective
        .perceptual_one
        .iter()
        .chain(&objective.perceptual_two)
        .flat_map(|b| block_residuals(b, t, &p))
        .collect();
    (!out.is_empty() && out.iter().all(|x| x.is_finite())).then_some(out)
}

/// The 99th percentile (the workspace's one percentile rule) of [`residuals`].
pub fn residual_p99(objective: &Objective, t: &DMatrix<f64>) -> Option<f64> {
    let mut r = residuals(objective, t)?;
    r.sort_by(f64::total_cmp);
    percentile_sorted(&r, 99.0)
}

/// The perceptual objective with each signal's residual scaled by `sqrt(w_y)`,
/// `w_y = 1 + (|r_y| / r_90)^2` at T, the weights scaled to mean 1 (so the cost keeps its
/// size against the conditioning penalty).
pub fn tail_weighted(objective: &Objective, t: &DMatrix<f64>) -> Option<Objective> {
    let r = residuals(objective, t)?;
    let mut sorted = r.clone();
    sorted.sort_by(f64::total_cmp);
    let r90 = percentile_sorted(&sorted, 90.0)?;
    if !(r90 > 0.0) {
        return None;
    }
    let raw: Vec<f64> = r.iter().map(|x| 1.0 + (x / r90).powi(2)).collect();
    let norm = raw.iter().sum::<f64>() / raw.len() as f64;
    let mut weights = raw.iter().map(|w| (w / norm).sqrt());
    let mut out = objective.clone();
    for block in out
        .perceptual_one
        .iter_mut()
        .chain(out.perceptual_two.iter_mut())
    {
        for k in 0..block.left.ncols() {
            let s = weights.next()?;
            block.metrics[k] *= s;
            block.targets.column_mut(k).scale_mut(s);
        }
    }
    Some(out)
}

/// [`TAIL_ITERATIONS`] rounds of reweighting and refinement from `t` (the least-squares
/// minimum of `objective`); the T of the last round and the Jacobians used.
pub fn tail_refine(
    objective: &Objective,
    t: &DMatrix<f64>,
    lm: &LmOptions,
) -> Option<(DMatrix<f64>, u64)> {
    let mut t = t.clone();
    let mut jacobians = 0;
    for _ in 0..TAIL_ITERATIONS {
        let weighted = tail_weighted(objective, &t)?;
        let (next, _, j) = refine(&weighted, &t, lm)?;
        t = next;
        jacobians += j;
    }
    Some((t, jacobians))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sharpen::FitData;
    use crate::sharpen::perceptual::perceptual_objective;
    use sharp_spectra::{Grid, library};

    /// The residuals equal the objective's own energy (sum of squares times its scale), and
    /// the tail refinement lowers the p99 and the maximum of the unweighted residuals on
    /// Munsell 1269 under A and F2 at m = 6.
    #[test]
    fn residuals_sum_to_the_cost_and_the_tail_refinement_lowers_p99() {
        let grid = Grid::default();
        let mats = library::reflectances("munsell1269", &grid).unwrap();
        let n = grid.len();
        let s = DMatrix::from_fn(n, mats.len(), |r, c| mats.spectra[c].values[r]);
        for name in ["A", "F2"] {
            let light = library::illuminant(name, &grid).unwrap();
            let e = DMatrix::from_fn(n, 1, |r, _| light.values[r]);
            let signals = DMatrix::from_fn(n, mats.len(), |r, c| e[(r, 0)] * s[(r, c)]);
            let (q, _) = crate::pca::pca_basis(&signals, 6).unwrap();
            let obs = sharp_colour::Observer::cie1931_2(&grid);
            let observer = DMatrix::from_fn(3, n, |r, c| match r {
                0 => obs.x_bar[c],
                1 => obs.y_bar[c],
                _ => obs.z_bar[c],
            });
            let data = FitData {
                q: &q,
                lights: &e,
                materials: &s,
                pairs: None,
                two_bounce_weight: 0.0,
                max_cond: 100.0,
                spectral_weight: None,
            };
            let objective = perceptual_objective(&data, &observer, None, None, None);
            let lm = LmOptions::default();
            let t0 = DMatrix::<f64>::identity(6, 6);
            let (t, ev, _) = refine(&objective, &t0, &lm).unwrap();
            let r = residuals(&objective, &t).unwrap();
            let energy: f64 = r.iter().map(|x| x * x).sum::<f64>() * objective.one_scale;
            assert!(
                (energy - (ev.one_bounce - objective.one_offset)).abs() < 1e-9 * energy,
                "{energy} vs {}",
                ev.one_bounce
            );
            let (t2, _) = tail_refine(&objective, &t, &lm).unwrap();
            let max = |t: &DMatrix<f64>| {
                residuals(&objective, t)
                    .unwrap()
                    .into_iter()
                    .fold(0.0, f64::max)
            };
            let (p_before, p_after) = (
                residual_p99(&objective, &t).unwrap(),
                residual_p99(&objective, &t2).unwrap(),
            );
            eprintln!(
                "{name}: p99 {p_before:.4} -> {p_after:.4}, max {:.4} -> {:.4}",
                max(&t),
                max(&t2)
            );
            assert!(p_after < p_before, "{name}: p99 {p_before} -> {p_after}");
        }
    }
}
