//! Deterministic random numbers: one independent stream per (seed, pixel, sample).
//!
//! Every carrier draws the same numbers in the same order, so paths do not depend on the
//! carrier; the stream depends only on its key, so output does not depend on thread count or
//! tile order.

/// SplitMix64 finaliser: a bijective 64-bit mix used to derive stream states from keys.
#[inline]
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// PCG32 (O'Neill 2014, XSH-RR output) seeded from (seed, pixel index, sample index).
#[derive(Clone, Debug)]
pub struct PathRng {
    state: u64,
    inc: u64,
}

impl PathRng {
    /// The stream for one sample of one pixel.
    pub fn new(seed: u64, pixel: u64, sample: u64) -> Self {
        let k = splitmix64(seed ^ splitmix64(pixel ^ splitmix64(sample.wrapping_add(0x51ED))));
        let mut r = Self {
            state: 0,
            inc: (splitmix64(k ^ 0xDA3E_39CB_94B9_5BDB) << 1) | 1,
        };
        r.next_u32();
        r.state = r.state.wrapping_add(k);
        r.next_u32();
        r
    }

    /// Next 32 uniformly distributed bits.
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// A uniform float in [0, 1) (24 random bits, so never exactly 1).
    #[inline]
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: Vec<u32> = (0..8)
            .map({
                let mut r = PathRng::new(1, 2, 3);
                move |_| r.next_u32()
            })
            .collect();
        let b: Vec<u32> = (0..8)
            .map({
                let mut r = PathRng::new(1, 2, 3);
                move |_| r.next_u32()
            })
            .collect();
        let c: Vec<u32> = (0..8)
            .map({
                let mut r = PathRng::new(1, 2, 4);
                move |_| r.next_u32()
            })
            .collect();
        assert_eq!(a, b);
        assert_ne!(a, c);
    }

    #[test]
    fn uniform_mean_and_range() {
        let mut r = PathRng::new(7, 0, 0);
        let n = 200_000;
        let mut sum = 0.0f64;
        for _ in 0..n {
            let u = r.next_f32();
            assert!((0.0..1.0).contains(&u));
            sum += u as f64;
        }
        // Standard error of the mean is 1/sqrt(12 n) = 0.00065; allow 5 sigma.
        assert!(
            (sum / n as f64 - 0.5).abs() < 0.0033,
            "mean {}",
            sum / n as f64
        );
    }
}
