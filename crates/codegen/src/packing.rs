//! Packing m coefficients into `vec4`s: coefficient i sits in vector i / 4, lane i % 4, and the
//! lanes past m are zero so that products and dot products over whole vectors stay exact.

/// Number of `vec4`s holding m coefficients (m <= 4: one, <= 8: two, <= 12: three).
pub fn vec4_count(m: usize) -> usize {
    m.div_ceil(4)
}

/// The coefficients as `vec4_count(len)` groups of four, zero-padded.
pub fn pack(values: &[f64]) -> Vec<[f64; 4]> {
    let mut out = vec![[0.0; 4]; vec4_count(values.len())];
    for (i, v) in values.iter().enumerate() {
        out[i / 4][i % 4] = *v;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_follow_the_issue() {
        assert_eq!(
            (1..=13).map(vec4_count).collect::<Vec<_>>(),
            [1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4]
        );
    }

    #[test]
    fn unused_lanes_are_zero() {
        assert_eq!(
            pack(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]),
            vec![[1.0, 2.0, 3.0, 4.0], [5.0, 6.0, 0.0, 0.0]]
        );
    }
}
