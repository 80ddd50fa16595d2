//! Drew-Finlayson interval sharpening (Finlayson, Drew & Funt 1994; Drew & Finlayson, JOSA A
//! 2003): for each wavelength interval, the basis combination `Q t` with the largest share
//! of its energy inside the interval, i.e. the top eigenvector of `Q^T Delta Q` (Delta the
//! interval's indicator). The directions are then scaled by least squares
//! ([`scale_columns`](super::starts::scale_columns)), the best any scaling can do, so the
//! baseline is judged on its directions alone.

use crate::FitError;
use nalgebra::DMatrix;
use sharp_spectra::Grid;

/// m equal wavelength partitions of the grid, `[start + k w, start + (k+1) w]`.
pub fn default_intervals(grid: &Grid, m: usize) -> Vec<(f64, f64)> {
    let (a, b) = (grid.start_nm(), grid.end_nm());
    let w = (b - a) / m as f64;
    (0..m)
        .map(|k| (a + k as f64 * w, a + (k + 1) as f64 * w))
        .collect()
}

/// The sharpened directions (m x m, one column per interval). An interval holds the grid
/// samples with `lo <= wavelength < hi`; the last also includes `hi`, so the default
/// partitions cover every sample once.
pub fn df_directions(
    q: &DMatrix<f64>,
    grid: &Grid,
    intervals: &[(f64, f64)],
) -> Result<DMatrix<f64>, FitError> {
    let m = q.ncols();
    if intervals.len() != m {
        return Err(FitError::InvalidOption(format!(
            "Drew-Finlayson needs one interval per basis vector: {} intervals for m = {m}",
            intervals.len()
        )));
    }
    let wl = grid.wavelengths();
    let mut v = DMatrix::zeros(m, m);
    for (k, &(lo, hi)) in intervals.iter().enumerate() {
        if !(lo.is_finite() && hi.is_finite() && hi > lo) {
            return Err(FitError::InvalidOption(format!(
                "Drew-Finlayson interval {k} [{lo}, {hi}] is empty or not finite"
            )));
        }
        let last = k + 1 == intervals.len();
        let inside: Vec<usize> = (0..wl.len())
            .filter(|&i| wl[i] >= lo && (wl[i] < hi || (last && wl[i] <= hi)))
            .collect();
        if inside.is_empty() {
            return Err(FitError::InvalidOption(format!(
                "Drew-Finlayson interval {k} [{lo}, {hi}] nm holds no grid sample"
            )));
        }
        let mut a = DMatrix::<f64>::zeros(m, m);
        for &i in &inside {
            let row = q.row(i);
            a += row.transpose() * row;
        }
        let eig = a.symmetric_eigen();
        let top = eig.eigenvalues.imax();
        let mut col = eig.eigenvectors.column(top).into_owned();
        // sign: positive inside the interval (the scaling would fix it anyway)
        let inside_sum: f64 = inside.iter().map(|&i| q.row(i).dot(&col.transpose())).sum();
        if inside_sum < 0.0 {
            col.neg_mut();
        }
        v.set_column(k, &col);
    }
    Ok(v)
}
