//! The colour of every spectrum in a set: XYZ, xy and CIELAB, as `sharp spectra xyz` reports
//! it. Reflectances are measured under an illuminant (CIE 15:2004 §7.1, perfect diffuser
//! Y = 100) with CIELAB relative to that illuminant's white; lights are measured as sources
//! with their own Y normalised to 100 and CIELAB relative to a reference white (the
//! equal-energy illuminant E unless another is given).

use crate::{Lab, Observer, Xyz, xyz_to_lab, xyz_to_xy};
use sharp_spectra::{Grid, SampledSpectrum, SpectrumSet};

/// XYZ, chromaticity and CIELAB of one named spectrum.
#[derive(Clone, Debug, PartialEq)]
pub struct SpectrumColour {
    /// The spectrum's name.
    pub name: String,
    /// Tristimulus values (reference white Y = 100).
    pub xyz: Xyz,
    /// Chromaticity coordinates x, y.
    pub xy: [f64; 2],
    /// CIELAB relative to the reference white.
    pub lab: Lab,
}

/// Why a set's colours cannot be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SpectrumColourError {
    /// A spectrum is not on the observer's grid.
    #[error("spectrum '{name}' is on grid {found} but the observer is on {expected}")]
    GridMismatch {
        /// The spectrum.
        name: String,
        /// Its grid.
        found: Grid,
        /// The observer's grid.
        expected: Grid,
    },
    /// A light (or illuminant) has no luminance on the grid, so nothing can be normalised to it.
    #[error(
        "'{name}' has zero (or non-finite) luminance Σ S ȳ on grid {grid}: it cannot serve as a light or white"
    )]
    NoLuminance {
        /// The light.
        name: String,
        /// The grid.
        grid: Grid,
    },
    /// A result was not finite (an input value so large that the sums overflow).
    #[error("the colour of '{name}' is not finite")]
    NotFinite {
        /// The spectrum.
        name: String,
    },
}

fn check_grid(obs: &Observer, s: &SampledSpectrum) -> Result<(), SpectrumColourError> {
    if s.grid != obs.grid || s.values.len() != obs.grid.len() {
        return Err(SpectrumColourError::GridMismatch {
            name: s.name.clone(),
            found: s.grid,
            expected: obs.grid,
        });
    }
    Ok(())
}

/// The white (Y = 100) of light `light`, or an error when it has no luminance.
pub fn white_of(obs: &Observer, light: &SampledSpectrum) -> Result<Xyz, SpectrumColourError> {
    check_grid(obs, light)?;
    let raw = obs.integrate(&light.values);
    if !(raw.y.is_finite() && raw.y > 0.0 && raw.is_finite()) {
        return Err(SpectrumColourError::NoLuminance {
            name: light.name.clone(),
            grid: obs.grid,
        });
    }
    Ok(raw.scale(100.0 / raw.y))
}

fn colour(name: &str, xyz: Xyz, white: Xyz) -> Result<SpectrumColour, SpectrumColourError> {
    let lab = xyz_to_lab(xyz, white);
    let xy = xyz_to_xy(xyz);
    let finite = xyz.is_finite()
        && xy.iter().all(|v| v.is_finite())
        && lab.to_array().iter().all(|v| v.is_finite());
    if !finite {
        return Err(SpectrumColourError::NotFinite {
            name: name.to_string(),
        });
    }
    Ok(SpectrumColour {
        name: name.to_string(),
        xyz,
        xy,
        lab,
    })
}

/// The colour of every reflectance in `set` under `illuminant`, in set order: XYZ with the
/// perfect diffuser at Y = 100 and CIELAB relative to the illuminant's white.
///
/// ```
/// use sharp_colour::{spectrum_colour::reflectance_colours, Observer};
/// use sharp_spectra::{Grid, SampledSpectrum, SpectrumKind, SpectrumSet};
/// let g = Grid::default();
/// let obs = Observer::cie1931_2(&g);
/// let mut set = SpectrumSet::new(g, SpectrumKind::Reflectance);
/// set.spectra.push(SampledSpectrum::constant("white", g, 1.0));
/// let e = SampledSpectrum::constant("E", g, 1.0);
/// let c = reflectance_colours(&obs, &set, &e).unwrap();
/// assert!((c[0].lab.l - 100.0).abs() < 1e-12 && c[0].lab.a.abs() < 1e-12);
/// ```
pub fn reflectance_colours(
    obs: &Observer,
    set: &SpectrumSet,
    illuminant: &SampledSpectrum,
) -> Result<Vec<SpectrumColour>, SpectrumColourError> {
    let white = white_of(obs, illuminant)?;
    set.spectra
        .iter()
        .map(|s| {
            check_grid(obs, s)?;
            colour(
                &s.name,
                obs.reflectance_to_xyz(&s.values, &illuminant.values),
                white,
            )
        })
        .collect()
}

/// The colour of every light in `set`, in set order, each normalised to its own Y = 100 (so
/// only its chromaticity matters), with CIELAB relative to the white of `reference` (Y = 100),
/// or to the equal-energy illuminant E on the observer's grid when `reference` is `None`.
/// Every light then has L* = 100, and a*, b* say how far its colour is from the reference.
pub fn light_colours(
    obs: &Observer,
    set: &SpectrumSet,
    reference: Option<&SampledSpectrum>,
) -> Result<Vec<SpectrumColour>, SpectrumColourError> {
    let equal_energy = SampledSpectrum::constant("E", obs.grid, 1.0);
    let white = white_of(obs, reference.unwrap_or(&equal_energy))?;
    set.spectra
        .iter()
        .map(|s| colour(&s.name, white_of(obs, s)?, white))
        .collect()
}
