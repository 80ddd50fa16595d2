//! What a path carries: the colour representation, as a small `Copy` value type.
//!
//! The integrator is generic over [`Carrier`]; RGB, m sharp coefficients, n grid samples and
//! four hero wavelengths run the same code. A carrier never influences a path's decisions: it
//! only multiplies and accumulates, and converts to XYZ at the end.

pub mod hero;
pub mod inputs;
pub mod rgb;
pub mod sharp;
pub mod spectral;

pub use hero::Hero;
pub use inputs::{CarrierInputs, SharpInputs, SpectrumKind, SpectrumTable};
pub use rgb::Rgb;
pub use sharp::Sharp;
pub use spectral::Spectral;

use std::ops::{Add, Mul};

/// A colour carrier: the quantity multiplied along a path and summed into a pixel.
pub trait Carrier:
    Copy + Send + Sync + Add<Output = Self> + Mul<Output = Self> + Mul<f32, Output = Self> + 'static
{
    /// Per-path state fixed when the path starts (the hero wavelengths); `()` otherwise.
    type Path: Copy + Send + Sync;
    /// Precomputed tables: every scene spectrum in this representation, and the map to XYZ.
    type Tables: Send + Sync;

    /// Short name for reports (`rgb`, `sharp`, `spectral`, `hero`).
    const KIND: &'static str;

    /// The additive identity.
    fn zero() -> Self;
    /// The multiplicative identity.
    fn one() -> Self;
    /// Builds the tables for the spectra in `inputs`.
    fn tables(inputs: &CarrierInputs) -> Result<Self::Tables, crate::TraceError>;
    /// Starts a path from one uniform number `u` (drawn for every carrier, used by Hero only).
    fn start_path(tables: &Self::Tables, u: f32) -> Self::Path;
    /// Scene spectrum `id` (an index into the input table) in this representation.
    fn lookup(tables: &Self::Tables, path: &Self::Path, id: u32) -> Self;
    /// A reflectance given as a function of wavelength in nm (computed per hit, e.g. a thin
    /// film): sampled on the grid and converted, or evaluated at the hero wavelengths.
    fn reflectance_fn(tables: &Self::Tables, path: &Self::Path, f: impl Fn(f32) -> f32) -> Self;
    /// CIE XYZ of this value (Y = 1 for an equal-energy unit emitter seen directly).
    fn to_xyz(self, tables: &Self::Tables, path: &Self::Path) -> [f32; 3];
    /// True if no component is NaN or infinite.
    fn is_finite(&self) -> bool;
}
