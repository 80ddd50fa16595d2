//! Rendered RGB passes back to colour (`sharp combine`): pass k's R, G, B are the sharp
//! coefficients 3k, 3k + 1, 3k + 2 of every pixel (the last pass's channels beyond m are
//! ignored), and the bundle's 3 x m display matrix M of the chosen space maps them to that
//! space (`M_xyz = k CMF^T Q~`, the RGB matrices `XYZ_to_RGB CAT M_xyz`; docs/FORMAT.md).

use crate::PeerError;
use sharp_bundle::{Bundle, DisplaySpace};
use sharp_trace::image_out::RgbImage;

/// Passes a bundle of m coefficients needs: `ceil(m / 3)`.
pub fn pass_count(m: usize) -> usize {
    m.div_ceil(3)
}

/// Combines `passes` (in order; `names` name them in errors) with `bundle`'s matrix for
/// `space`. Every pass must have the same size; a non-finite pixel is an error naming the
/// file and the pixel (no NaN reaches an output).
pub fn combine_passes(
    passes: &[RgbImage],
    names: &[String],
    bundle: &Bundle,
    space: DisplaySpace,
) -> Result<RgbImage, PeerError> {
    let m = bundle.m();
    let want = pass_count(m);
    if passes.len() != want {
        return Err(PeerError::Input(format!(
            "the bundle has m = {m} coefficients, which take {want} pass(es) of 3; got {}",
            passes.len()
        )));
    }
    let name = |i: usize| names.get(i).cloned().unwrap_or_else(|| format!("pass {i}"));
    let (w, h) = (passes[0].width, passes[0].height);
    for (i, p) in passes.iter().enumerate() {
        if (p.width, p.height) != (w, h) {
            return Err(PeerError::Input(format!(
                "{}: {}x{} pixels, but {} has {w}x{h}",
                name(i),
                p.width,
                p.height,
                name(0)
            )));
        }
        if p.pixels.len() != (w as usize) * (h as usize) {
            return Err(PeerError::Input(format!(
                "{}: pixel count does not match its size",
                name(i)
            )));
        }
        if let Some(k) = p
            .pixels
            .iter()
            .position(|px| px.iter().any(|v| !v.is_finite()))
        {
            return Err(PeerError::Input(format!(
                "{}: pixel ({}, {}) is not finite",
                name(i),
                k % w as usize,
                k / w as usize
            )));
        }
    }
    let matrix = bundle.to_rgb(space);
    let mut c = vec![0.0f64; m];
    let pixels: Vec<[f32; 3]> = (0..passes[0].pixels.len())
        .map(|k| {
            for (j, v) in c.iter_mut().enumerate() {
                *v = passes[j / 3].pixels[k][j % 3] as f64;
            }
            [0, 1, 2].map(|r| (0..m).map(|j| matrix[(r, j)] * c[j]).sum::<f64>() as f32)
        })
        .collect();
    // Finite passes times a finite matrix can still overflow f32: no such pixel is written.
    if let Some(k) = pixels
        .iter()
        .position(|px| px.iter().any(|v| !v.is_finite()))
    {
        return Err(PeerError::Input(format!(
            "the combined pixel ({}, {}) is not finite in f32: the bundle's display matrix \
             times these passes overflows (is the bundle or a pass scaled wrongly?)",
            k % w as usize,
            k / w as usize
        )));
    }
    Ok(RgbImage {
        width: w,
        height: h,
        pixels,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Passes of `m` coefficients, one pixel, coefficient j = `c(j)`.
    fn passes(m: usize, c: impl Fn(usize) -> f32) -> Vec<RgbImage> {
        (0..pass_count(m))
            .map(|p| RgbImage {
                width: 1,
                height: 1,
                pixels: vec![[0, 1, 2].map(|ch| if 3 * p + ch < m { c(3 * p + ch) } else { 0.0 })],
            })
            .collect()
    }

    #[test]
    fn a_pixel_is_the_display_matrix_times_its_coefficients() {
        let b = sharp_bundle::example_bundle();
        let m = b.m();
        let c = |j: usize| 0.1 + 0.05 * j as f32;
        let got = combine_passes(&passes(m, c), &[], &b, DisplaySpace::SrgbLinear).unwrap();
        let mx = b.to_rgb(DisplaySpace::SrgbLinear);
        for r in 0..3 {
            let want: f64 = (0..m).map(|j| mx[(r, j)] * f64::from(c(j))).sum();
            assert!((f64::from(got.pixels[0][r]) - want).abs() < 1e-6 * want.abs().max(1.0));
        }
    }

    #[test]
    fn a_combination_that_overflows_f32_is_an_error() {
        let b = sharp_bundle::example_bundle();
        let m = b.m();
        let mx = b.to_rgb(DisplaySpace::SrgbLinear).clone();
        // Every coefficient at f32::MAX with the sign of row 0's entry: the sum is
        // f32::MAX * sum_j |M_0j|, beyond f32 when that sum exceeds 1.
        let row_sum: f64 = (0..m).map(|j| mx[(0, j)].abs()).sum();
        assert!(
            row_sum > 1.0,
            "test needs a row of |M| summing over 1: {row_sum}"
        );
        let c = |j: usize| f32::MAX.copysign(mx[(0, j)] as f32);
        let err = combine_passes(&passes(m, c), &[], &b, DisplaySpace::SrgbLinear).unwrap_err();
        assert!(err.to_string().contains("is not finite in f32"), "{err}");
    }
}
