//! The sharp carrier: M coefficients in a sharp basis, multiplied componentwise (the point of
//! spectral sharpening: products of coefficients approximate products of spectra).

use super::Carrier;
use super::inputs::CarrierInputs;
use crate::TraceError;
use std::ops::{Add, Mul};

/// M sharp coefficients (fixed size so loops unroll and vectorise).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sharp<const M: usize>(pub [f32; M]);

/// Tables of the sharp carrier.
pub struct SharpTables<const M: usize> {
    values: Vec<[f32; M]>,
    /// m x n row-major.
    pinv: Vec<f32>,
    wavelengths: Vec<f32>,
    /// XYZ of each basis vector (k = 1 / Σ ȳ).
    to_xyz: [[f32; 3]; M],
}

impl<const M: usize> Add for Sharp<M> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        let mut r = self.0;
        for k in 0..M {
            r[k] += o.0[k];
        }
        Sharp(r)
    }
}
impl<const M: usize> Mul for Sharp<M> {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        let mut r = self.0;
        for k in 0..M {
            r[k] *= o.0[k];
        }
        Sharp(r)
    }
}
impl<const M: usize> Mul<f32> for Sharp<M> {
    type Output = Self;
    #[inline]
    fn mul(self, s: f32) -> Self {
        let mut r = self.0;
        for v in r.iter_mut() {
            *v *= s;
        }
        Sharp(r)
    }
}

impl<const M: usize> Sharp<M> {
    fn project(pinv: &[f32], s: &[f32]) -> [f32; M] {
        let n = s.len();
        let mut c = [0.0f32; M];
        for (k, ck) in c.iter_mut().enumerate() {
            *ck = pinv[k * n..(k + 1) * n]
                .iter()
                .zip(s)
                .map(|(a, b)| a * b)
                .sum();
        }
        c
    }
}

impl<const M: usize> Carrier for Sharp<M> {
    type Path = ();
    type Tables = SharpTables<M>;
    const KIND: &'static str = "sharp";

    fn zero() -> Self {
        Sharp([0.0; M])
    }
    fn one() -> Self {
        Sharp([1.0; M])
    }
    fn tables(inputs: &CarrierInputs) -> Result<SharpTables<M>, TraceError> {
        let sharp = inputs
            .sharp
            .as_ref()
            .ok_or_else(|| TraceError::Setup("the sharp carrier needs a sharp basis".into()))?;
        let n = inputs.n();
        if sharp.m != M || sharp.pinv.len() != M * n || sharp.basis.len() != M * n {
            return Err(TraceError::Setup(format!(
                "sharp basis has m = {} on {} samples; carrier Sharp<{M}> on {n} samples",
                sharp.m,
                sharp.pinv.len() / sharp.m.max(1)
            )));
        }
        let t = &inputs.spectra;
        let values = (0..t.len() as u32)
            .map(|id| Self::project(&sharp.pinv, t.get(id)))
            .collect();
        let k = 1.0 / inputs.y_sum();
        let mut to_xyz = [[0.0f32; 3]; M];
        for (j, xyz) in to_xyz.iter_mut().enumerate() {
            for (c, x) in xyz.iter_mut().enumerate() {
                *x = (0..n)
                    .map(|i| inputs.cmf[c][i] * sharp.basis[i * M + j])
                    .sum::<f32>()
                    * k;
            }
        }
        Ok(SharpTables {
            values,
            pinv: sharp.pinv.clone(),
            wavelengths: inputs.wavelengths.clone(),
            to_xyz,
        })
    }
    #[inline]
    fn start_path(_: &SharpTables<M>, _u: f32) {}
    #[inline]
    fn lookup(t: &SharpTables<M>, _: &(), id: u32) -> Self {
        Sharp(t.values[id as usize])
    }
    fn reflectance_fn(t: &SharpTables<M>, _: &(), f: impl Fn(f32) -> f32) -> Self {
        let s: Vec<f32> = t.wavelengths.iter().map(|&l| f(l)).collect();
        Sharp(Self::project(&t.pinv, &s))
    }
    fn to_xyz(self, t: &SharpTables<M>, _: &()) -> [f32; 3] {
        let mut xyz = [0.0f32; 3];
        for k in 0..M {
            for c in 0..3 {
                xyz[c] += t.to_xyz[k][c] * self.0[k];
            }
        }
        xyz
    }
    fn is_finite(&self) -> bool {
        self.0.iter().all(|v| v.is_finite())
    }
}
