//! Conversion throughput: how many spectra per second one core turns into coefficients.
//! Used by `sharp bench convert`; the timing lives here, never in unit tests.

use crate::projector::Projector;
use std::time::Instant;

/// Measured throughput.
#[derive(Clone, Debug)]
pub struct Throughput {
    /// Spectra converted per timed run.
    pub spectra: usize,
    /// Grid samples per spectrum (n).
    pub n: usize,
    /// Coefficients per spectrum (m).
    pub m: usize,
    /// Batch size of the matrix-matrix path.
    pub batch: usize,
    /// Best of the runs, batched (GEMM): spectra per second on one thread.
    pub batched_per_second: f64,
    /// Best of the runs, one matrix-vector product per spectrum.
    pub single_per_second: f64,
    /// Sum of all outputs (printed so the work cannot be optimised away, and compared between
    /// the two paths).
    pub checksum_batched: f64,
    /// Same for the one-at-a-time path.
    pub checksum_single: f64,
}

/// Converts `count` spectra (a pool of distinct pseudo-random spectra of `pool` entries,
/// cycled) with `projector`, batched by `batch`, best of `runs` runs, on the calling thread.
pub fn measure(
    projector: &Projector,
    count: usize,
    pool: usize,
    batch: usize,
    runs: usize,
) -> Throughput {
    let (m, n) = (projector.m(), projector.n());
    let pool = pool.max(batch);
    // Reflectance-like values in [0, 1) from a 64-bit LCG (deterministic, no dependency).
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let spectra: Vec<f64> = (0..pool * n)
        .map(|_| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        })
        .collect();
    let mut out = vec![0.0; batch * m];
    let mut best_batched = f64::INFINITY;
    let mut checksum_batched = 0.0;
    for _ in 0..runs {
        let t = Instant::now();
        let mut sum = 0.0;
        let mut done = 0;
        while done < count {
            let k = batch.min(count - done);
            let start = (done % pool).min(pool - k);
            projector.project_batch(&spectra[start * n..(start + k) * n], &mut out[..k * m]);
            sum += out[..k * m].iter().sum::<f64>();
            done += k;
        }
        best_batched = best_batched.min(t.elapsed().as_secs_f64());
        checksum_batched = sum;
    }
    let mut best_single = f64::INFINITY;
    let mut checksum_single = 0.0;
    let mut one = vec![0.0; m];
    for _ in 0..runs {
        let t = Instant::now();
        let mut sum = 0.0;
        for i in 0..count {
            let k = i % pool;
            projector.project_into(&spectra[k * n..(k + 1) * n], &mut one);
            sum += one.iter().sum::<f64>();
        }
        best_single = best_single.min(t.elapsed().as_secs_f64());
        checksum_single = sum;
    }
    Throughput {
        spectra: count,
        n,
        m,
        batch,
        batched_per_second: count as f64 / best_batched,
        single_per_second: count as f64 / best_single,
        checksum_batched,
        checksum_single,
    }
}
