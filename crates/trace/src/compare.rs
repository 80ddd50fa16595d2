//! Per-pixel colour differences between two renders (CIEDE2000) and their statistics.

use crate::render::XyzImage;
use sharp_colour::{Cat, Xyz, cat_matrix, delta_e_2000, xyz_to_lab};
use sharp_model::percentile_sorted;

/// The Lab reference white for comparing renders of a scene: the light's chromaticity, at the
/// luminance of the 99th percentile (the workspace's one percentile rule) of the reference's non-emitter pixels (so L* = 100 is a
/// bright surface of the scene, not the lamp).
pub fn reference_white(reference: &XyzImage, light_xyz: [f64; 3]) -> Xyz {
    let mut ys: Vec<f64> = reference
        .pixels
        .iter()
        .zip(&reference.light_mask)
        .filter(|(_, l)| !**l)
        .map(|(p, _)| p[1] as f64)
        .filter(|y| y.is_finite())
        .collect();
    ys.sort_by(f64::total_cmp);
    let y = percentile_sorted(&ys, 99.0).unwrap_or(1.0);
    let y = if y > 0.0 { y } else { 1.0 };
    let k = y / light_xyz[1].max(1e-30);
    Xyz::new(light_xyz[0] * k, light_xyz[1] * k, light_xyz[2] * k)
}

/// CIEDE2000 per pixel (None for emitter pixels of the reference or mismatched sizes).
pub fn delta_e_2000_map(reference: &XyzImage, test: &[[f32; 3]], white: Xyz) -> Vec<Option<f64>> {
    reference
        .pixels
        .iter()
        .zip(test)
        .zip(&reference.light_mask)
        .map(|((a, b), light)| {
            if *light {
                return None;
            }
            let la = xyz_to_lab(Xyz::new(a[0] as f64, a[1] as f64, a[2] as f64), white);
            let lb = xyz_to_lab(Xyz::new(b[0] as f64, b[1] as f64, b[2] as f64), white);
            let d = delta_e_2000(la, lb);
            d.is_finite().then_some(d)
        })
        .collect()
}

/// Per-pixel CIEDE2000 with Lab after Bradford adaptation from `light_white` to D65 (at the
/// same luminance): the colour a viewer adapted to the display's white sees.
pub fn d65_adapted_de_map(
    reference: &XyzImage,
    test: &[[f32; 3]],
    light_white: Xyz,
) -> Vec<Option<f64>> {
    let d65 = Xyz::new(
        0.95047 * light_white.y,
        light_white.y,
        1.08883 * light_white.y,
    );
    let cat = cat_matrix(Cat::Bradford, light_white, d65);
    let adapt = |px: &[[f32; 3]]| -> Vec<[f32; 3]> {
        px.iter()
            .map(|p| {
                let v = cat * nalgebra::Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64);
                [v[0] as f32, v[1] as f32, v[2] as f32]
            })
            .collect()
    };
    let mut r = reference.clone();
    r.pixels = adapt(&reference.pixels);
    delta_e_2000_map(&r, &adapt(test), d65)
}

/// The render comparison every tool reports (`sharp render --de-map`, `sharp bench render`,
/// `sharp demo`): per-pixel CIEDE2000 of `test` against `reference`, the white of
/// [`reference_white`] (the light's chromaticity at the reference's 99th-percentile surface
/// luminance), Lab after Bradford adaptation to D65, emitter pixels excluded.
pub fn render_de_map(
    reference: &XyzImage,
    test: &[[f32; 3]],
    light_xyz: [f64; 3],
) -> Vec<Option<f64>> {
    d65_adapted_de_map(reference, test, reference_white(reference, light_xyz))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against colour-science 0.4.7: `chromatic_adaptation_VonKries(XYZ, w_A, w_D65,
    /// transform="Bradford")`, `XYZ_to_Lab` with the D65 white, `delta_E(method="CIE 2000")`
    /// gives 3.21610768895 for these two colours under a white of A's chromaticity.
    #[test]
    fn the_adapted_difference_matches_colour_science() {
        let reference = XyzImage {
            width: 1,
            height: 1,
            pixels: vec![[0.20, 0.15, 0.05]],
            light_mask: vec![false],
            nonfinite_samples: 0,
        };
        let white_a = Xyz::new(1.0985, 1.0, 0.35585);
        let de = d65_adapted_de_map(&reference, &[[0.21, 0.15, 0.045]], white_a);
        let d = de[0].unwrap();
        assert!((d - 3.21610768895).abs() < 1e-4, "{d}");
    }
}
