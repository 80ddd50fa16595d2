//! Fitting the three coefficients of one colour: Gauss-Newton on the CIELAB difference between
//! the target colour and the sigmoid spectrum's colour (3 equations, 3 unknowns), with a
//! finite-difference Jacobian and step halving when a full step does not reduce the residual.

use crate::colorimetry::SpaceColorimetry;
use crate::sigmoid::SigmoidPolynomial;
use nalgebra::{Matrix3, Vector3};
use sharp_colour::Lab;

/// Iteration limit per colour.
pub const MAX_ITERATIONS: usize = 60;
/// Stop when the Lab residual norm is below this.
pub const TOLERANCE_LAB: f64 = 1e-9;

fn residual(cm: &SpaceColorimetry, c: [f64; 3], target: Lab) -> Vector3<f64> {
    let p = SigmoidPolynomial { c };
    let lab = cm.lab(cm.reflectance_xyz(|l| p.reflectance(l)));
    Vector3::new(lab.l - target.l, lab.a - target.a, lab.b - target.b)
}

/// Coefficients whose spectrum has the colour of linear `rgb` in `cm`'s space, starting from
/// `start` (the neighbouring table entry while a table is built). Returns the coefficients
/// and the final residual (CIE76 ΔE).
pub fn fit_rgb(cm: &SpaceColorimetry, rgb: [f64; 3], start: [f64; 3]) -> ([f64; 3], f64) {
    let target = cm.lab(cm.rgb_xyz(rgb));
    let mut c = start;
    let mut r = residual(cm, c, target);
    for _ in 0..MAX_ITERATIONS {
        if r.norm() < TOLERANCE_LAB {
            break;
        }
        let mut j = Matrix3::zeros();
        for k in 0..3 {
            let h = 1e-6 * c[k].abs().max(1.0);
            let mut ck = c;
            ck[k] += h;
            let rk = residual(cm, ck, target);
            j.set_column(k, &((rk - r) / h));
        }
        let Some(step) = j.lu().solve(&r) else { break };
        let mut t = 1.0;
        let mut improved = false;
        for _ in 0..20 {
            let trial = [c[0] - t * step[0], c[1] - t * step[1], c[2] - t * step[2]];
            let rt = residual(cm, trial, target);
            if rt.norm() < r.norm() {
                c = trial;
                r = rt;
                improved = true;
                break;
            }
            t *= 0.5;
        }
        if !improved {
            break;
        }
    }
    (c, r.norm())
}
