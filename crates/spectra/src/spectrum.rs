//! Spectra as data: tabulated on their source wavelengths, or sampled on a [`Grid`].

use crate::Grid;
use serde::{Deserialize, Serialize};

/// What a spectrum measures, which decides how it is validated and normalised.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SpectrumKind {
    /// A reflectance (or transmittance) factor, nominally in [0, 1].
    Reflectance,
    /// A relative spectral power distribution of a light; never negative.
    Illuminant,
}

/// A spectrum on its source wavelengths, exactly as read from a file: strictly increasing
/// wavelengths (nm), one finite value per wavelength.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TabulatedSpectrum {
    /// The name as given in the input (spaces and punctuation kept).
    pub name: String,
    /// Source wavelengths (nm), strictly increasing.
    pub wavelengths_nm: Vec<f64>,
    /// One value per wavelength.
    pub values: Vec<f64>,
}

/// A spectrum sampled on a [`Grid`]: `values[i]` is the mean of the spectrum over the grid's
/// bin `i` (for data brought from a finer source) or its value at `grid.wavelength(i)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampledSpectrum {
    /// The name as given in the input.
    pub name: String,
    /// The grid the values are on.
    pub grid: Grid,
    /// `grid.len()` values.
    pub values: Vec<f64>,
}

impl SampledSpectrum {
    /// A spectrum with the given values; `values.len()` must equal `grid.len()`.
    pub fn new(name: impl Into<String>, grid: Grid, values: Vec<f64>) -> Self {
        assert_eq!(
            values.len(),
            grid.len(),
            "SampledSpectrum: one value per grid sample"
        );
        SampledSpectrum {
            name: name.into(),
            grid,
            values,
        }
    }

    /// A constant spectrum (an equal-energy light, or a grey reflectance).
    pub fn constant(name: impl Into<String>, grid: Grid, value: f64) -> Self {
        SampledSpectrum::new(name, grid, vec![value; grid.len()])
    }

    /// The integral over the grid, `step * sum(values)` (nm times value units).
    pub fn integral(&self) -> f64 {
        self.grid.step_nm() * self.values.iter().sum::<f64>()
    }

    /// Largest value.
    pub fn max(&self) -> f64 {
        self.values
            .iter()
            .cloned()
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Several spectra of one kind on one grid, in input order, with unique names.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpectrumSet {
    /// The grid every member is on.
    pub grid: Grid,
    /// What the members measure.
    pub kind: SpectrumKind,
    /// The members, in input order.
    pub spectra: Vec<SampledSpectrum>,
}

impl SpectrumSet {
    /// An empty set on `grid`.
    pub fn new(grid: Grid, kind: SpectrumKind) -> Self {
        SpectrumSet {
            grid,
            kind,
            spectra: Vec::new(),
        }
    }

    /// Number of spectra.
    pub fn len(&self) -> usize {
        self.spectra.len()
    }

    /// True when the set has no spectra.
    pub fn is_empty(&self) -> bool {
        self.spectra.is_empty()
    }

    /// The member called `name`.
    pub fn get(&self, name: &str) -> Option<&SampledSpectrum> {
        self.spectra.iter().find(|s| s.name == name)
    }

    /// The names, in order.
    pub fn names(&self) -> Vec<&str> {
        self.spectra.iter().map(|s| s.name.as_str()).collect()
    }
}
