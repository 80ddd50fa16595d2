//! The reduced objective: the same cost as [`direct_objective`](super::direct::direct_objective),
//! exactly, from a few virtual materials per light.
//!
//! Implements the compressed form of the Drew & Finlayson (JOSA A 2003) / Waddle (CIC 2013;
//! thesis 2018) objective: the material set enters only through its Gram matrix.
//!
//! For a fixed light the one-bounce residual `r_j = K b_j - c_j` (`K = T diag(u) T^-1`) is
//! linear in the stacked vector `x_j = [b_j; c_j]` (2m numbers): `r_j = [K, -I] x_j`. So
//! `sum_j ||r_j||^2 = ||[K, -I] X||_F^2` only depends on the Gram matrix `X X^T`, and X
//! (2m x q) can be replaced by `L` (2m x 2m) with `L L^T = X X^T`
//! ([`compress_columns`], a Householder QR, not a Gram matrix, to keep precision).
//! This is finer than compressing the materials by their own SVD (d = rank S <= n virtual
//! materials shared by all lights): 2m per light, e.g. 12 instead of 1269 Munsell chips at
//! m = 6, with no approximation at all.
//!
//! The second-bounce residual `T (u o diag(P Y P^T)) - c` with `Y = sym(b_j b_k^T)` is linear
//! in `(vech Y, c)`, m(m+1)/2 + m numbers, so any set of pairs (a seeded sample, or all q^2
//! ordered pairs through the factor of S, see [`crate::signals::pair_factors`]) compresses to
//! m(m+1)/2 + m virtual pairs per light (44 at m = 8), each a symmetric m x m matrix Y.

use super::FitData;
use super::direct::scale_rows;
use super::objective::{Objective, OneBounceBlock, PairInputs, TwoBounceBlock};
use crate::pca::compress_columns;
use nalgebra::DMatrix;

/// The objective on compressed virtual materials and pairs; equal to the direct objective
/// for every T up to rounding.
pub fn reduced_objective(data: &FitData) -> Objective {
    let q = data.q;
    let qt = q.transpose(); // `*` is a GEMM, nalgebra's tr_mul a dot loop
    let (target_map, metric) = data.target_map();
    let tt = target_map.transpose();
    let m = q.ncols();
    let b = &qt * data.materials;
    let pair_coeffs = data
        .pairs
        .as_ref()
        .map(|(l, r)| (&qt * l, &qt * r, l.component_mul(r)));
    let mut one = Vec::new();
    let mut two = Vec::new();
    for e in data.lights.column_iter() {
        let light = &qt * e;
        let c = &tt * scale_rows(data.materials, e.as_slice());
        let x = stack(&b, &c);
        let l = compress_columns(&x);
        one.push(OneBounceBlock {
            light: light.clone(),
            materials: l.rows(0, m).into_owned(),
            targets: l.rows(m, m).into_owned(),
        });
        if let Some((bl, br, products)) = &pair_coeffs {
            let c2 = &tt * scale_rows(products, e.as_slice());
            let packed = pack_pairs(bl, br);
            let l = compress_columns(&stack(&packed, &c2));
            let np = packed.nrows();
            let ys = (0..l.ncols())
                .map(|k| unpack_symmetric(m, l.column(k).rows(0, np).as_slice()))
                .collect();
            two.push(TwoBounceBlock {
                light,
                inputs: PairInputs::Compressed { ys },
                targets: l.rows(np, m).into_owned(),
            });
        }
    }
    let (e1, e2) = data.full_energies();
    Objective::new(m, one, two, data.two_bounce_weight, data.max_cond, metric)
        .with_full_energy(e1, e2)
}

fn stack(top: &DMatrix<f64>, bottom: &DMatrix<f64>) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(top.nrows() + bottom.nrows(), top.ncols());
    out.rows_mut(0, top.nrows()).copy_from(top);
    out.rows_mut(top.nrows(), bottom.nrows()).copy_from(bottom);
    out
}

/// Column t: the upper triangle (a <= b, row-major) of `sym(bl_t br_t^T)`.
fn pack_pairs(bl: &DMatrix<f64>, br: &DMatrix<f64>) -> DMatrix<f64> {
    let m = bl.nrows();
    let np = m * (m + 1) / 2;
    let mut out = DMatrix::zeros(np, bl.ncols());
    for t in 0..bl.ncols() {
        let mut i = 0;
        for a in 0..m {
            for b in a..m {
                out[(i, t)] = 0.5 * (bl[(a, t)] * br[(b, t)] + bl[(b, t)] * br[(a, t)]);
                i += 1;
            }
        }
    }
    out
}

fn unpack_symmetric(m: usize, packed: &[f64]) -> DMatrix<f64> {
    let mut y = DMatrix::zeros(m, m);
    let mut i = 0;
    for a in 0..m {
        for b in a..m {
            y[(a, b)] = packed[i];
            y[(b, a)] = packed[i];
            i += 1;
        }
    }
    y
}
