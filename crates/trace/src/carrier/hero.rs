//! Hero-wavelength sampling (Wilkie et al. 2014; pbrt-v4 `SampledWavelengths`): each path
//! carries the radiance at four wavelengths, one drawn uniformly (the hero) and three more at
//! equal offsets of a quarter of the range (stratified rotation), and converts to XYZ with the
//! Monte Carlo estimator (1/4) Σ cmf(λ_j) L(λ_j) / p(λ_j).

use super::Carrier;
use super::inputs::CarrierInputs;
use crate::TraceError;
use std::ops::{Add, Mul};

/// Wavelengths per path.
pub const HERO_WAVELENGTHS: usize = 4;

/// Radiance at the path's four wavelengths.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hero(pub [f32; HERO_WAVELENGTHS]);

/// A path's wavelengths, as grid interpolation positions (index of the lower sample, weight
/// of the upper one).
#[derive(Clone, Copy, Debug)]
pub struct HeroPath {
    /// The four wavelengths in nm.
    pub lambda: [f32; HERO_WAVELENGTHS],
    lower: [u32; HERO_WAVELENGTHS],
    weight: [f32; HERO_WAVELENGTHS],
}

/// Tables of the hero carrier: the grid spectra (interpolated per path).
pub struct HeroTables {
    n: usize,
    values: Vec<f32>,
    start: f32,
    step: f32,
    /// Sampling range [start - step/2, end + step/2]: the grid's bins, so the estimator's
    /// expectation matches the grid sum of the spectral carrier.
    range_lo: f32,
    range: f32,
    cmf: [Vec<f32>; 3],
    /// range / (4 Σ ȳ step): the estimator's constant.
    norm: f32,
}

impl Add for Hero {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Hero([0, 1, 2, 3].map(|k| self.0[k] + o.0[k]))
    }
}
impl Mul for Hero {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        Hero([0, 1, 2, 3].map(|k| self.0[k] * o.0[k]))
    }
}
impl Mul<f32> for Hero {
    type Output = Self;
    #[inline]
    fn mul(self, s: f32) -> Self {
        Hero(self.0.map(|v| v * s))
    }
}

impl HeroTables {
    #[inline]
    fn interp(&self, data: &[f32], path: &HeroPath) -> [f32; HERO_WAVELENGTHS] {
        std::array::from_fn(|j| {
            let i = path.lower[j] as usize;
            let w = path.weight[j];
            data[i] * (1.0 - w) + data[(i + 1).min(self.n - 1)] * w
        })
    }
}

impl Carrier for Hero {
    type Path = HeroPath;
    type Tables = HeroTables;
    const KIND: &'static str = "hero";

    fn zero() -> Self {
        Hero([0.0; 4])
    }
    fn one() -> Self {
        Hero([1.0; 4])
    }
    fn tables(inputs: &CarrierInputs) -> Result<HeroTables, TraceError> {
        let n = inputs.n();
        if n < 2 {
            return Err(TraceError::Setup(
                "hero sampling needs a grid of at least 2 samples".into(),
            ));
        }
        let step = inputs.step_nm;
        let start = inputs.wavelengths[0];
        let range = n as f32 * step;
        Ok(HeroTables {
            n,
            values: inputs.spectra.values.clone(),
            start,
            step,
            range_lo: start - 0.5 * step,
            range,
            cmf: inputs.cmf.clone(),
            norm: range / (HERO_WAVELENGTHS as f32 * inputs.y_sum() * step),
        })
    }
    fn start_path(t: &HeroTables, u: f32) -> HeroPath {
        let mut lambda = [0.0f32; 4];
        let mut lower = [0u32; 4];
        let mut weight = [0.0f32; 4];
        for j in 0..HERO_WAVELENGTHS {
            let uj = (u + j as f32 / HERO_WAVELENGTHS as f32).fract();
            let l = t.range_lo + uj * t.range;
            lambda[j] = l;
            // Constant extension over the half bins at both ends.
            let x = ((l - t.start) / t.step).clamp(0.0, (t.n - 1) as f32);
            let i = (x.floor() as usize).min(t.n - 2);
            lower[j] = i as u32;
            weight[j] = x - i as f32;
        }
        HeroPath {
            lambda,
            lower,
            weight,
        }
    }
    #[inline]
    fn lookup(t: &HeroTables, path: &HeroPath, id: u32) -> Self {
        let i = id as usize * t.n;
        Hero(t.interp(&t.values[i..i + t.n], path))
    }
    #[inline]
    fn reflectance_fn(_: &HeroTables, path: &HeroPath, f: impl Fn(f32) -> f32) -> Self {
        Hero(path.lambda.map(f))
    }
    fn to_xyz(self, t: &HeroTables, path: &HeroPath) -> [f32; 3] {
        [0, 1, 2].map(|c| {
            let cmf = t.interp(&t.cmf[c], path);
            (0..4).map(|j| cmf[j] * self.0[j]).sum::<f32>() * t.norm
        })
    }
    fn is_finite(&self) -> bool {
        self.0.iter().all(|v| v.is_finite())
    }
}
