//! Building a bundle from a fit: display matrices from the observer, coefficient tables from
//! the fitted spectra.

use crate::bundle::{Bundle, BundleParts, FitSpectra, NamedCoefficients, WhiteAdaptation};
use crate::display_space::DisplaySpace;
use crate::error::BundleError;
use nalgebra::{DMatrix, Matrix3};
use sharp_colour::{Cat, Observer, RgbSpace, Xyz, cat_matrix, xy_to_xyz};
use sharp_model::{FitReport, SharpBasis};
use sharp_spectra::SpectrumSet;

/// Which white the RGB display matrices take as the adapted white of the XYZ they convert.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AdaptationWhite {
    /// D65 (x = 0.3127, y = 0.3290, the white of sRGB and Rec.2020): sRGB and Rec.2020 need no
    /// adaptation; ACEScg is adapted from D65 to the ACES white. The usual renderer convention.
    D65,
    /// The XYZ of the fit's first light: that light renders as neutral (R = G = B) in every
    /// space, like a camera white-balanced to it.
    FirstLight,
    /// No adaptation: XYZ goes through each space's XYZ-to-RGB matrix unchanged.
    None,
}

/// Choices of [`Bundle::from_fit`] that are not part of the fit itself.
#[derive(Clone, Debug, PartialEq)]
pub struct BundleOptions {
    /// Tool version string stored in the bundle (the CLI passes `sharp <version>`).
    pub tool_version: String,
    /// Source white of the RGB matrices.
    pub white: AdaptationWhite,
    /// Adaptation transform from the source white to each RGB space's white.
    pub cat: Cat,
    /// Store the exact fitted spectra (`SPEC` section) so that a reader can recompute every
    /// error of the report from the bundle alone.
    pub embed_spectra: bool,
    /// Material index pairs (j, k) the two-bounce evaluation used, stored in the `PAIR`
    /// section so an independent checker uses the same pairs.
    pub two_bounce_pairs: Vec<(usize, usize)>,
}

impl Default for BundleOptions {
    /// `sharp-bundle`'s own version, D65 white, Bradford, spectra embedded, no pairs.
    fn default() -> Self {
        BundleOptions {
            tool_version: format!("sharp {}", env!("CARGO_PKG_VERSION")),
            white: AdaptationWhite::D65,
            cat: Cat::Bradford,
            embed_spectra: true,
            two_bounce_pairs: Vec::new(),
        }
    }
}

/// The name a bundle stores for a transform.
pub fn cat_name(cat: Cat) -> &'static str {
    match cat {
        Cat::Bradford => "bradford",
        Cat::Cat02 => "cat02",
        Cat::VonKries => "von-kries",
    }
}

fn to_dmatrix(m: &Matrix3<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(3, 3, |r, c| m[(r, c)])
}

fn table(set: &SpectrumSet, basis: &SharpBasis) -> Vec<NamedCoefficients> {
    set.spectra
        .iter()
        .map(|s| NamedCoefficients {
            name: s.name.clone(),
            coeffs: basis.project(&s.values).iter().copied().collect(),
        })
        .collect()
}

impl Bundle {
    /// Builds the bundle of a fit.
    ///
    /// The XYZ matrix is `k * CMF^T * Q~` with `k = 1 / sum(y_bar)` over the grid samples (an
    /// equal-energy spectrum of value 1 has Y = 1, the convention of
    /// `sharp_colour::renderer_rgb::emission_rgb`); each RGB matrix is
    /// `XYZ_to_RGB(space) * CAT(source white -> space white) * M_xyz`. The coefficient tables
    /// are `pinv * spectrum` of the spectra exactly as given (not luminance-normalised).
    ///
    /// Errors if the grids of basis, sets and observer differ, if the report disagrees with
    /// the basis (m, light and material names), or if anything is not finite.
    pub fn from_fit(
        basis: &SharpBasis,
        lights: &SpectrumSet,
        materials: &SpectrumSet,
        observer: &Observer,
        report: FitReport,
        opts: &BundleOptions,
    ) -> Result<Bundle, BundleError> {
        let grid = basis.grid;
        let n = grid.len();
        for (what, g) in [
            ("lights", lights.grid),
            ("materials", materials.grid),
            ("observer", observer.grid),
        ] {
            if g != grid {
                return Err(BundleError::Build(format!(
                    "{what} are on grid {g}, the basis on {grid}"
                )));
            }
        }
        for s in lights.spectra.iter().chain(&materials.spectra) {
            if s.values.len() != n {
                return Err(BundleError::Build(format!(
                    "spectrum '{}' has {} samples, the grid {grid} has {n}",
                    s.name,
                    s.values.len()
                )));
            }
        }
        let cmfs = DMatrix::from_fn(n, 3, |i, c| match c {
            0 => observer.x_bar[i],
            1 => observer.y_bar[i],
            _ => observer.z_bar[i],
        });
        let y_sum: f64 = observer.y_bar.iter().sum();
        if !(y_sum > 0.0 && y_sum.is_finite()) {
            return Err(BundleError::Build(format!(
                "observer {}: sum of y_bar is {y_sum}",
                observer.name
            )));
        }
        let k = 1.0 / y_sum;
        let m_xyz: DMatrix<f64> = cmfs.transpose() * &basis.basis * k;

        let d65 = xy_to_xyz([0.3127, 0.3290], 1.0);
        let (reference, source_white) = match opts.white {
            AdaptationWhite::D65 | AdaptationWhite::None => (
                if opts.white == AdaptationWhite::D65 {
                    "d65".to_string()
                } else {
                    "none".to_string()
                },
                d65,
            ),
            AdaptationWhite::FirstLight => {
                let first = lights.spectra.first().ok_or_else(|| {
                    BundleError::Build("white 'first light' needs at least one light".into())
                })?;
                let xyz =
                    cmfs.transpose() * nalgebra::DVector::from_column_slice(&first.values) * k;
                if !(xyz[1] > 0.0 && xyz.iter().all(|v| v.is_finite())) {
                    return Err(BundleError::Build(format!(
                        "light '{}' has luminance {} and cannot be the white",
                        first.name, xyz[1]
                    )));
                }
                (
                    format!("first-light:{}", first.name),
                    Xyz::new(xyz[0] / xyz[1], 1.0, xyz[2] / xyz[1]),
                )
            }
        };
        let adapting = opts.white != AdaptationWhite::None;
        let rgb_matrix = |space: RgbSpace| -> DMatrix<f64> {
            let cat = if adapting {
                cat_matrix(opts.cat, source_white, space.white_xyz())
            } else {
                Matrix3::identity()
            };
            to_dmatrix(&(space.xyz_to_rgb_matrix() * cat)) * &m_xyz
        };
        let mut display: [DMatrix<f64>; 4] = Default::default();
        display[DisplaySpace::SrgbLinear.index()] = rgb_matrix(RgbSpace::srgb());
        display[DisplaySpace::Rec2020.index()] = rgb_matrix(RgbSpace::rec2020());
        display[DisplaySpace::Acescg.index()] = rgb_matrix(RgbSpace::acescg());
        display[DisplaySpace::Xyz.index()] = m_xyz;

        let q = materials.len();
        let mut pairs = Vec::with_capacity(opts.two_bounce_pairs.len());
        for &(j, kk) in &opts.two_bounce_pairs {
            if j >= q || kk >= q {
                return Err(BundleError::Build(format!(
                    "two-bounce pair ({j}, {kk}) refers past the {q} materials"
                )));
            }
            pairs.push((j as u32, kk as u32));
        }
        let spectra = opts.embed_spectra.then(|| FitSpectra {
            lights: lights.spectra.iter().map(|s| s.values.clone()).collect(),
            materials: materials.spectra.iter().map(|s| s.values.clone()).collect(),
        });

        Bundle::new(BundleParts {
            tool_version: opts.tool_version.clone(),
            observer: observer.name.clone(),
            cmfs,
            white: WhiteAdaptation {
                reference,
                white_xyz: source_white.to_array(),
                cat: if adapting {
                    cat_name(opts.cat).to_string()
                } else {
                    "none".to_string()
                },
                xyz_scale: k,
            },
            basis: basis.clone(),
            display,
            lights: table(lights, basis),
            materials: table(materials, basis),
            two_bounce_pairs: pairs,
            spectra,
            report,
        })
    }
}
