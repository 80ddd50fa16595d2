//! Initial transforms for the nonlinear solve, and the column scaling that turns any set of
//! directions into a T (band-box starts in the spirit of Drew & Finlayson's interval
//! sharpening, JOSA A 2003; the scaling follows from Waddle's product model, CIC 2013 /
//! thesis 2018).
//!
//! Scaling matters: the product model has no scale freedom. With `T = V D`,
//! `T ((T^-1 a) o (T^-1 b)) = V D^-1 ((V^-1 a) o (V^-1 b))`, so each column scale changes
//! the fit (only a permutation of the columns leaves it unchanged). The one-bounce cost is,
//! however, *linear* in `g = diag(D^-1)`, so the best scaling of given directions V is a
//! small linear least-squares problem: that is [`scale_columns`].

use super::objective::Objective;
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `T = V diag(1 / g)` with g minimising the one-bounce cost of `objective` over all column
/// scalings of the directions `v`. `None` when V is singular or a column gets no weight.
pub fn scale_columns(objective: &Objective, v: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let m = v.ncols();
    let vinv = v.clone().try_inverse()?;
    let vtv = v.tr_mul(v);
    let mut normal = DMatrix::<f64>::zeros(m, m);
    let mut rhs = DVector::<f64>::zeros(m);
    for block in &objective.one {
        let a = &vinv * &block.light;
        let mut g = &vinv * &block.materials; // m x K, becomes (V^-1 a) o (V^-1 b_k)
        for (r, mut row) in g.row_iter_mut().enumerate() {
            row *= a[r];
        }
        normal += vtv.component_mul(&(&g * g.transpose()));
        let vtc = v.tr_mul(&block.targets);
        rhs += DVector::from_iterator(m, g.component_mul(&vtc).row_iter().map(|r| r.sum()));
    }
    let gamma = normal.cholesky()?.solve(&rhs);
    let top = gamma.amax();
    if !(top > 0.0)
        || gamma
            .iter()
            .any(|x| !x.is_finite() || x.abs() < 1e-12 * top)
    {
        return None;
    }
    let mut t = v.clone();
    for (k, mut col) in t.column_iter_mut().enumerate() {
        col /= gamma[k];
    }
    Some(t)
}

/// m contiguous bands of sample indices, as equal as possible: `[(first, end_exclusive)]`.
pub fn equal_bands(n: usize, m: usize) -> Vec<(usize, usize)> {
    (0..m).map(|k| (k * n / m, (k + 1) * n / m)).collect()
}

/// m contiguous bands with random cut points (each band at least one sample wide).
pub fn random_bands(n: usize, m: usize, rng: &mut ChaCha8Rng) -> Vec<(usize, usize)> {
    let mut cuts: Vec<usize> = Vec::with_capacity(m + 1);
    while cuts.len() < m - 1 {
        let c = rng.random_range(1..n);
        if !cuts.contains(&c) {
            cuts.push(c);
        }
    }
    cuts.push(0);
    cuts.push(n);
    cuts.sort_unstable();
    cuts.windows(2).map(|w| (w[0], w[1])).collect()
}

/// Directions `Q^T chi_k` of band indicator functions projected onto the basis.
pub fn box_directions(q: &DMatrix<f64>, bands: &[(usize, usize)]) -> DMatrix<f64> {
    let m = q.ncols();
    let mut v = DMatrix::zeros(m, bands.len());
    for (k, &(a, b)) in bands.iter().enumerate() {
        for i in a..b {
            for r in 0..m {
                v[(r, k)] += q[(i, r)];
            }
        }
    }
    v
}

/// `count` seeded random directions: random bands, each column perturbed by Gaussian-like
/// noise of 10 % of its norm, so starts differ in shape as well as in band edges.
pub fn random_directions(q: &DMatrix<f64>, count: usize, seed: u64) -> Vec<DMatrix<f64>> {
    let (n, m) = q.shape();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|_| {
            let bands = random_bands(n, m, &mut rng);
            let mut v = box_directions(q, &bands);
            for mut col in v.column_iter_mut() {
                let norm = col.norm();
                for x in col.iter_mut() {
                    // sum of 3 uniforms: cheap, bounded, roughly normal
                    let g: f64 = (0..3).map(|_| rng.random_range(-1.0..1.0)).sum::<f64>() / 3.0;
                    *x += 0.1 * norm * g;
                }
            }
            v
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_cover_the_grid_without_overlap() {
        assert_eq!(equal_bands(10, 3), vec![(0, 3), (3, 6), (6, 10)]);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..50 {
            let b = random_bands(61, 8, &mut rng);
            assert_eq!(b.len(), 8);
            assert_eq!(b[0].0, 0);
            assert_eq!(b[7].1, 61);
            assert!(b.windows(2).all(|w| w[0].1 == w[1].0));
            assert!(b.iter().all(|&(a, e)| e > a));
        }
    }
}
