//! The spectral reference carrier: the radiance at every one of the N grid wavelengths.

use super::Carrier;
use super::inputs::CarrierInputs;
use crate::TraceError;
use std::ops::{Add, Mul};

/// N samples on the grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spectral<const N: usize>(pub [f32; N]);

/// Tables of the spectral carrier.
pub struct SpectralTables<const N: usize> {
    values: Vec<[f32; N]>,
    wavelengths: [f32; N],
    /// CMFs scaled by 1 / Σ ȳ.
    cmf: [[f32; N]; 3],
}

impl<const N: usize> Add for Spectral<N> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        let mut r = self.0;
        for k in 0..N {
            r[k] += o.0[k];
        }
        Spectral(r)
    }
}
impl<const N: usize> Mul for Spectral<N> {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        let mut r = self.0;
        for k in 0..N {
            r[k] *= o.0[k];
        }
        Spectral(r)
    }
}
impl<const N: usize> Mul<f32> for Spectral<N> {
    type Output = Self;
    #[inline]
    fn mul(self, s: f32) -> Self {
        let mut r = self.0;
        for v in r.iter_mut() {
            *v *= s;
        }
        Spectral(r)
    }
}

impl<const N: usize> Carrier for Spectral<N> {
    type Path = ();
    type Tables = SpectralTables<N>;
    const KIND: &'static str = "spectral";

    fn zero() -> Self {
        Spectral([0.0; N])
    }
    fn one() -> Self {
        Spectral([1.0; N])
    }
    fn tables(inputs: &CarrierInputs) -> Result<SpectralTables<N>, TraceError> {
        if inputs.n() != N {
            return Err(TraceError::Setup(format!(
                "grid has {} samples; carrier Spectral<{N}>",
                inputs.n()
            )));
        }
        let t = &inputs.spectra;
        let values = (0..t.len() as u32)
            .map(|id| <[f32; N]>::try_from(t.get(id)).expect("length checked"))
            .collect();
        let k = 1.0 / inputs.y_sum();
        let cmf = [0, 1, 2].map(|c| std::array::from_fn(|i| inputs.cmf[c][i] * k));
        let wavelengths = <[f32; N]>::try_from(&inputs.wavelengths[..]).expect("length checked");
        Ok(SpectralTables {
            values,
            wavelengths,
            cmf,
        })
    }
    #[inline]
    fn start_path(_: &SpectralTables<N>, _u: f32) {}
    #[inline]
    fn lookup(t: &SpectralTables<N>, _: &(), id: u32) -> Self {
        Spectral(t.values[id as usize])
    }
    fn reflectance_fn(t: &SpectralTables<N>, _: &(), f: impl Fn(f32) -> f32) -> Self {
        Spectral(t.wavelengths.map(f))
    }
    fn to_xyz(self, t: &SpectralTables<N>, _: &()) -> [f32; 3] {
        [0, 1, 2].map(|c| t.cmf[c].iter().zip(&self.0).map(|(a, b)| a * b).sum())
    }
    fn is_finite(&self) -> bool {
        self.0.iter().all(|v| v.is_finite())
    }
}
