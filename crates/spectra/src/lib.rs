//! Spectra for sharp: the wavelength [`Grid`], spectrum types, ingest of CSV / JSON / CGATS
//! files, resampling onto a grid, and the bundled library of named CIE data and measured
//! reflectances.
//!
//! Everything downstream (colorimetry, basis fitting, bundles, the path tracer) works on
//! [`SampledSpectrum`] values that share one [`Grid`]; the default is 400-700 nm every 5 nm.

pub mod diagnostic;
pub mod export;
pub mod grid;
pub mod ingest;
pub mod library;
pub mod load;
pub mod resample;
pub mod spectrum;

pub use diagnostic::{Diagnostic, Severity};
pub use grid::{Grid, GridError, MAX_WAVELENGTH_NM, MIN_WAVELENGTH_NM};
pub use spectrum::{SampledSpectrum, SpectrumKind, SpectrumSet, TabulatedSpectrum};
