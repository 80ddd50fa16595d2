//! Per-pixel colour differences between two renders (CIEDE2000) and their statistics.

use sharp_colour::{Xyz, delta_e_2000, xyz_to_lab};
use sharp_model::percentile_sorted;
use sharp_trace::render::XyzImage;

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
