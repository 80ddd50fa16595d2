//! The material pairs a two-bounce evaluation uses: light -> material j -> material k -> eye.
//!
//! Every representation (the sharp basis and each baseline) is evaluated on the *same* pairs,
//! and the pairs must be reproducible outside Rust (the Python check of a bundle recomputes the
//! two-bounce errors), so the sampler is SplitMix64 (Steele, Lea & Flood 2014), which is five
//! lines in any language:
//!
//! ```text
//! state = seed
//! next(): state = (state + 0x9E3779B97F4A7C15) mod 2^64
//!         z = state
//!         z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) mod 2^64
//!         z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) mod 2^64
//!         return z ^ (z >> 31)
//! pair i: j = next() mod q, then k = next() mod q
//! ```
//!
//! When the set is small enough that every unordered pair fits in the requested count
//! (q (q + 1) / 2 <= count), all pairs j <= k are used instead, in row-major order: the product
//! of two reflectances is symmetric, so (k, j) would repeat (j, k).

/// SplitMix64: a tiny, well-mixed 64-bit generator, used so the pairs can be regenerated
/// exactly in another language.
#[derive(Clone, Debug)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator starting from `seed`.
    pub fn new(seed: u64) -> Self {
        SplitMix64 { state: seed }
    }

    /// The next 64-bit output.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

/// The two-bounce material pairs (j, k) for `q` materials: every unordered pair when they
/// number at most `count`, otherwise `count` pairs drawn with SplitMix64 from `seed` (see the
/// module docs for the exact recipe). Empty when `q == 0` or `count == 0`.
pub fn two_bounce_pairs(q: usize, count: usize, seed: u64) -> Vec<(usize, usize)> {
    if q == 0 || count == 0 {
        return Vec::new();
    }
    let all_unordered = q * (q + 1) / 2;
    if all_unordered <= count {
        let mut pairs = Vec::with_capacity(all_unordered);
        for j in 0..q {
            for k in j..q {
                pairs.push((j, k));
            }
        }
        return pairs;
    }
    let mut rng = SplitMix64::new(seed);
    (0..count)
        .map(|_| {
            let j = (rng.next_u64() % q as u64) as usize;
            let k = (rng.next_u64() % q as u64) as usize;
            (j, k)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference outputs of SplitMix64 from seed 0, as printed by the public-domain C reference
    // implementation (Vigna, prng.di.unimi.it/splitmix64.c) and reproduced by the five-line
    // Python in the module docs.
    #[test]
    fn splitmix64_matches_reference_sequence() {
        let mut r = SplitMix64::new(0);
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(r.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(r.next_u64(), 0x06C4_5D18_8009_454F);
    }

    #[test]
    fn small_sets_use_every_unordered_pair() {
        let p = two_bounce_pairs(3, 100, 7);
        assert_eq!(p, vec![(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]);
    }

    #[test]
    fn large_sets_are_sampled_deterministically_in_range() {
        let a = two_bounce_pairs(1269, 20_000, 0);
        let b = two_bounce_pairs(1269, 20_000, 0);
        assert_eq!(a.len(), 20_000);
        assert_eq!(a, b);
        assert!(a.iter().all(|&(j, k)| j < 1269 && k < 1269));
        assert_ne!(a, two_bounce_pairs(1269, 20_000, 1));
        assert!(two_bounce_pairs(0, 10, 0).is_empty());
        assert!(two_bounce_pairs(10, 0, 0).is_empty());
    }
}
