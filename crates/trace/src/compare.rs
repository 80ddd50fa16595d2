//! Per-pixel colour differences between two renders (CIEDE2000) and their statistics.

use crate::render::XyzImage;
use serde::Serialize;
use sharp_colour::{Xyz, delta_e_2000, xyz_to_lab};

/// The Lab reference white for comparing renders of a scene: the light's chromaticity, at the
/// luminance of the 99th percentile of the reference's non-emitter pixels (so L* = 100 is a
/// bright surface of the scene, not the lamp).
pub fn reference_white(reference: &XyzImage, light_xyz: [f64; 3]) -> Xyz {
    let mut ys: Vec<f32> = reference
        .pixels
        .iter()
        .zip(&reference.light_mask)
        .filter(|(_, l)| !**l)
        .map(|(p, _)| p[1])
        .filter(|y| y.is_finite())
        .collect();
    ys.sort_by(f32::total_cmp);
    let y = ys
        .get(((ys.len() as f64 * 0.99) as usize).min(ys.len().saturating_sub(1)))
        .copied()
        .unwrap_or(1.0) as f64;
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

/// Median, 99th percentile and maximum of a set of colour differences.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct DeStats {
    /// Median.
    pub median: f64,
    /// 99th percentile (nearest rank).
    pub p99: f64,
    /// Maximum.
    pub max: f64,
}

impl DeStats {
    /// Statistics of the values present in `values` (all zero if none).
    pub fn of(values: &[Option<f64>]) -> DeStats {
        let mut v: Vec<f64> = values.iter().flatten().copied().collect();
        if v.is_empty() {
            return DeStats::default();
        }
        v.sort_by(f64::total_cmp);
        let rank = |q: f64| v[((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1];
        DeStats {
            median: rank(0.5),
            p99: rank(0.99),
            max: v[v.len() - 1],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_by_nearest_rank() {
        let v: Vec<Option<f64>> = (1..=100).map(|i| Some(i as f64)).chain([None]).collect();
        let s = DeStats::of(&v);
        assert_eq!(
            s,
            DeStats {
                median: 50.0,
                p99: 99.0,
                max: 100.0
            }
        );
    }
}
