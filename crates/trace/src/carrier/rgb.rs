//! The RGB carrier: three linear working-space values, materials and lights converted with the
//! renderer RGB convention (`albedo_rgb`, `emission_rgb`).

use super::Carrier;
use super::inputs::{CarrierInputs, SpectrumKind, mat3n};
use std::ops::{Add, Mul};

/// Linear RGB in the working space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rgb(pub [f32; 3]);

/// Tables of the RGB carrier.
pub struct RgbTables {
    values: Vec<[f32; 3]>,
    albedo_rgb: Vec<f32>,
    wavelengths: Vec<f32>,
    rgb_to_xyz: [[f32; 3]; 3],
}

impl Add for Rgb {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Rgb([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
}
impl Mul for Rgb {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        Rgb([self.0[0] * o.0[0], self.0[1] * o.0[1], self.0[2] * o.0[2]])
    }
}
impl Mul<f32> for Rgb {
    type Output = Self;
    #[inline]
    fn mul(self, s: f32) -> Self {
        Rgb([self.0[0] * s, self.0[1] * s, self.0[2] * s])
    }
}

impl Carrier for Rgb {
    type Path = ();
    type Tables = RgbTables;
    const KIND: &'static str = "rgb";

    fn zero() -> Self {
        Rgb([0.0; 3])
    }
    fn one() -> Self {
        Rgb([1.0; 3])
    }
    fn tables(inputs: &CarrierInputs) -> Result<RgbTables, crate::TraceError> {
        let t = &inputs.spectra;
        let values = (0..t.len() as u32)
            .map(|id| match t.kinds[id as usize] {
                SpectrumKind::Reflectance => mat3n(&inputs.albedo_rgb, t.get(id)),
                SpectrumKind::Illuminant => mat3n(&inputs.emission_rgb, t.get(id)),
            })
            .collect();
        Ok(RgbTables {
            values,
            albedo_rgb: inputs.albedo_rgb.clone(),
            wavelengths: inputs.wavelengths.clone(),
            rgb_to_xyz: inputs.rgb_to_xyz,
        })
    }
    #[inline]
    fn start_path(_: &RgbTables, _u: f32) {}
    #[inline]
    fn lookup(t: &RgbTables, _: &(), id: u32) -> Self {
        Rgb(t.values[id as usize])
    }
    fn reflectance_fn(t: &RgbTables, _: &(), f: impl Fn(f32) -> f32) -> Self {
        let s: Vec<f32> = t.wavelengths.iter().map(|&l| f(l)).collect();
        Rgb(mat3n(&t.albedo_rgb, &s))
    }
    fn to_xyz(self, t: &RgbTables, _: &()) -> [f32; 3] {
        let m = &t.rgb_to_xyz;
        let c = self.0;
        [0, 1, 2].map(|r| m[r][0] * c[0] + m[r][1] * c[1] + m[r][2] * c[2])
    }
    fn is_finite(&self) -> bool {
        self.0.iter().all(|v| v.is_finite())
    }
}
