//! How good a sharp basis is: CIEDE2000 of its colour signals against the exact n-sample
//! product, for one bounce (every light x material) and two bounces (a seeded sample of
//! material pairs, the same for every representation), with the baselines beside it.
//!
//! The exact colour of light E on material S is the XYZ of the signal E .* S, normalised so the
//! perfect diffuser under E has Y = 100 (so its white is the light itself); two bounces use
//! E .* S_j .* S_k with the same white. Lab is taken either relative to that white
//! ([`LabReference::LightWhite`]) or after Bradford adaptation from that white to D65's
//! ([`LabReference::D65Adapted`]). Everything up to Lab is linear in the signal, so each light
//! folds its normalisation, observer and adaptation into one 3 x n [`Readout`], and each
//! representation into a 3 x m (or 3 x 3) matrix: the evaluation is dominated by CIEDE2000
//! itself and runs in parallel with rayon, deterministically (results are collected in order).

use crate::SharpBasis;
use crate::baselines::{
    ExactLight, PeercyModel, PeercySurfaceModel, Predictor, RgbModel, SharpModel, identity_basis,
    material_rows,
};
use crate::pairs::two_bounce_pairs;
use crate::report::{BounceErrors, ErrorStats, LightErrors};
use crate::stats::error_stats;
use nalgebra::{DMatrix, Matrix3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sharp_colour::{Cat, Lab, Observer, RgbSpace, Xyz, cat_matrix, delta_e_2000, xyz_to_lab};
use sharp_spectra::{Grid, SpectrumSet};
use std::collections::BTreeMap;
use std::fmt;
use std::str::FromStr;

/// Default number of two-bounce material pairs.
pub const DEFAULT_TWO_BOUNCE_PAIRS: usize = 20_000;

/// Default seed of the two-bounce pair sampler (the fit's default seed too).
pub const DEFAULT_PAIR_SEED: u64 = 1;

/// The white Lab is computed against.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LabReference {
    /// Lab relative to each light's own white (the perfect diffuser under the light).
    #[default]
    LightWhite,
    /// XYZ adapted from the light's white to D65's with Bradford, then Lab relative to D65.
    D65Adapted,
}

impl LabReference {
    /// The name used on the command line and in reports: `light-white` or `d65-adapted`.
    pub fn name(self) -> &'static str {
        match self {
            LabReference::LightWhite => "light-white",
            LabReference::D65Adapted => "d65-adapted",
        }
    }
}

impl fmt::Display for LabReference {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for LabReference {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "light-white" => Ok(LabReference::LightWhite),
            "d65-adapted" => Ok(LabReference::D65Adapted),
            other => Err(format!(
                "unknown Lab reference `{other}` (expected light-white or d65-adapted)"
            )),
        }
    }
}

/// A representation to evaluate beside the sharp basis, on the same colour pairs.
// A handful of these exist per evaluation, so the inline SharpBasis costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub enum Baseline {
    /// `rgb`: the renderer convention of `sharp_colour::renderer_rgb` in linear sRGB.
    Rgb,
    /// `pca`: Peercy's m x m linear model in the sharp basis's own orthonormal Q (lights as
    /// coefficient vectors, surfaces as m x m matrices).
    Pca,
    /// `pca-light-matrix`: the same model with the light as the m x m matrix and materials as
    /// m coefficients (see [`crate::baselines`]).
    PcaLightMatrix,
    /// `full`: the identity basis (m = n); error ~0, a check of the evaluation.
    Full,
    /// Another basis under its own name, e.g. `drew-finlayson`.
    Basis {
        /// The report key.
        name: String,
        /// The basis (same grid as the evaluated one).
        basis: SharpBasis,
    },
}

impl Baseline {
    /// The key of this baseline in [`LightErrors::baselines`].
    pub fn name(&self) -> &str {
        match self {
            Baseline::Rgb => "rgb",
            Baseline::Pca => "pca",
            Baseline::PcaLightMatrix => "pca-light-matrix",
            Baseline::Full => "full",
            Baseline::Basis { name, .. } => name,
        }
    }
}

/// How an evaluation is run.
#[derive(Clone, Debug)]
pub struct EvalOptions {
    /// The white Lab is relative to.
    pub lab_reference: LabReference,
    /// Number of two-bounce material pairs (all unordered pairs when fewer exist); 0 skips
    /// the two-bounce evaluation.
    pub two_bounce_pairs: usize,
    /// Seed of the pair sampler ([`crate::pairs::two_bounce_pairs`]).
    pub pair_seed: u64,
    /// Use exactly these (j, k) material pairs instead of sampling (e.g. the pairs a bundle
    /// stored, to reproduce its report); every index must be below the number of materials.
    pub explicit_pairs: Option<Vec<(usize, usize)>>,
    /// Baselines evaluated on the same pairs.
    pub baselines: Vec<Baseline>,
}

impl Default for EvalOptions {
    fn default() -> Self {
        EvalOptions {
            lab_reference: LabReference::LightWhite,
            two_bounce_pairs: DEFAULT_TWO_BOUNCE_PAIRS,
            pair_seed: DEFAULT_PAIR_SEED,
            explicit_pairs: None,
            baselines: vec![
                Baseline::Rgb,
                Baseline::Pca,
                Baseline::PcaLightMatrix,
                Baseline::Full,
            ],
        }
    }
}

/// Why an evaluation could not be run.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// Two inputs are sampled on different grids.
    #[error("{what} is on grid {found}, but the basis is on {expected}")]
    GridMismatch {
        /// Which input.
        what: String,
        /// The basis grid.
        expected: Grid,
        /// The input's grid.
        found: Grid,
    },
    /// No lights or no materials.
    #[error("nothing to evaluate: no {0}")]
    Empty(&'static str),
    /// A light whose luminance is zero or not finite has no white to normalise against.
    #[error(
        "light `{}` has no usable luminance (Y of the light is zero or not finite)",
        sharp_io::escape_for_terminal(.0)
    )]
    DarkLight(String),
    /// D65 is needed for `d65-adapted` but could not be sampled on the grid.
    #[error("cannot sample D65 on grid {grid} for the d65-adapted Lab reference: {message}")]
    D65 {
        /// The grid.
        grid: Grid,
        /// What went wrong.
        message: String,
    },
    /// The RGB baseline's white (D65) has a non-positive RGB channel on this grid.
    #[error(
        "the RGB baseline needs D65 as its white, but on grid {grid}: {message} (use a grid \
         that covers the visible range)"
    )]
    BadWhite {
        /// The grid.
        grid: Grid,
        /// What went wrong.
        message: String,
    },
    /// An explicit two-bounce pair names a material that does not exist.
    #[error("two-bounce pair ({j}, {k}) is out of range for {materials} materials")]
    BadPair {
        /// First material index.
        j: usize,
        /// Second material index.
        k: usize,
        /// Number of materials.
        materials: usize,
    },
    /// A representation produced a NaN or infinite colour (a broken basis).
    #[error(
        "{representation} gives non-finite colours under light `{}` ({bounce})",
        sharp_io::escape_for_terminal(.light)
    )]
    NonFinite {
        /// `sharp` or the baseline name.
        representation: String,
        /// The light.
        light: String,
        /// `one bounce` or `two bounces`.
        bounce: &'static str,
    },
}

/// Per-light linear map from a colour signal (n samples) to the XYZ that Lab is taken from.
pub(crate) struct Readout {
    /// 3 x n, row-major: `k * cat * [x̄; ȳ; z̄]` with `k = 100 / sum(ȳ E)`.
    pub(crate) rows: Vec<f64>,
    /// The adaptation applied after normalisation (identity for `light-white`).
    pub(crate) cat: Matrix3<f64>,
    /// The white Lab is relative to.
    pub(crate) lab_white: Xyz,
}

impl Readout {
    fn new(
        observer: &Observer,
        light: &[f64],
        name: &str,
        reference: LabReference,
        d65_white: Option<Xyz>,
    ) -> Result<Self, EvalError> {
        let n = light.len();
        let y_light: f64 = observer.y_bar.iter().zip(light).map(|(y, e)| y * e).sum();
        if !(y_light.is_finite() && y_light > 0.0) {
            return Err(EvalError::DarkLight(name.to_string()));
        }
        let k = 100.0 / y_light;
        let cmf = [&observer.x_bar, &observer.y_bar, &observer.z_bar];
        let white = Xyz {
            x: k * dot(cmf[0], light),
            y: 100.0,
            z: k * dot(cmf[2], light),
        };
        let (cat, lab_white) = match (reference, d65_white) {
            (LabReference::D65Adapted, Some(d65)) => (cat_matrix(Cat::Bradford, white, d65), d65),
            _ => (Matrix3::identity(), white),
        };
        let mut rows = vec![0.0; 3 * n];
        for c in 0..3 {
            for i in 0..n {
                rows[c * n + i] = k
                    * (cat[(c, 0)] * cmf[0][i] + cat[(c, 1)] * cmf[1][i] + cat[(c, 2)] * cmf[2][i]);
            }
        }
        Ok(Readout {
            rows,
            cat,
            lab_white,
        })
    }

    /// The readout as a 3 x n matrix.
    pub(crate) fn matrix(&self) -> DMatrix<f64> {
        DMatrix::from_row_slice(3, self.rows.len() / 3, &self.rows)
    }

    fn lab(&self, xyz: [f64; 3]) -> Lab {
        xyz_to_lab(
            Xyz {
                x: xyz[0],
                y: xyz[1],
                z: xyz[2],
            },
            self.lab_white,
        )
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The white D65 Lab is relative to under [`LabReference::D65Adapted`]: D65 from the bundled
/// library on the evaluation grid, through the same observer (Y = 100).
pub fn d65_white(observer: &Observer, grid: &Grid) -> Result<Xyz, EvalError> {
    let d65 = sharp_spectra::library::illuminant("D65", grid).map_err(|e| EvalError::D65 {
        grid: *grid,
        message: e.to_string(),
    })?;
    Ok(observer.illuminant_white(&d65.values))
}

/// Exact Lab of every one-bounce and two-bounce colour under one light.
struct ExactLabs {
    one: Vec<Lab>,
    two: Vec<Lab>,
}

/// Evaluates `basis` (and `opts.baselines`) on every light x material and on the two-bounce
/// pairs, returning one [`LightErrors`] per light in input order.
///
/// Deterministic: the same inputs give the same numbers bit for bit (the pairs come from a
/// fixed-seed generator and parallel results are gathered in order).
pub fn evaluate(
    basis: &SharpBasis,
    lights: &SpectrumSet,
    materials: &SpectrumSet,
    observer: &Observer,
    opts: &EvalOptions,
) -> Result<Vec<LightErrors>, EvalError> {
    let grid = basis.grid;
    let check = |what: String, found: Grid| -> Result<(), EvalError> {
        if found == grid {
            Ok(())
        } else {
            Err(EvalError::GridMismatch {
                what,
                expected: grid,
                found,
            })
        }
    };
    check("the light set".into(), lights.grid)?;
    check("the material set".into(), materials.grid)?;
    check(format!("observer {}", observer.name), observer.grid)?;
    for b in &opts.baselines {
        if let Baseline::Basis { name, basis: other } = b {
            check(format!("baseline `{name}`"), other.grid)?;
        }
    }
    if lights.is_empty() {
        return Err(EvalError::Empty("lights"));
    }
    if materials.is_empty() {
        return Err(EvalError::Empty("materials"));
    }
    let d65 = match opts.lab_reference {
        LabReference::D65Adapted => Some(d65_white(observer, &grid)?),
        LabReference::LightWhite => None,
    };

    let pairs = match &opts.explicit_pairs {
        Some(p) => {
            if let Some(&(j, k)) = p.iter().find(|&&(j, k)| j.max(k) >= materials.len()) {
                return Err(EvalError::BadPair {
                    j,
                    k,
                    materials: materials.len(),
                });
            }
            p.clone()
        }
        None => two_bounce_pairs(materials.len(), opts.two_bounce_pairs, opts.pair_seed),
    };
    let rows = material_rows(materials);

    // Light-independent preparation of every representation.
    let sharp = SharpModel::new(basis, materials);
    let full_basis = identity_basis(grid);
    enum Prepared<'a> {
        Sharp(SharpModel<'a>),
        Pca(PeercySurfaceModel<'a>),
        PcaLight(PeercyModel<'a>),
        Rgb(RgbModel),
    }
    let prepared: Vec<(String, Prepared)> = opts
        .baselines
        .iter()
        .map(|b| {
            let p = match b {
                Baseline::Rgb => {
                    Prepared::Rgb(RgbModel::new(observer, RgbSpace::srgb(), materials)?)
                }
                Baseline::Pca => Prepared::Pca(PeercySurfaceModel::new(&basis.q, materials)),
                Baseline::PcaLightMatrix => {
                    Prepared::PcaLight(PeercyModel::new(&basis.q, materials))
                }
                Baseline::Full => Prepared::Sharp(SharpModel::new(&full_basis, materials)),
                Baseline::Basis { basis, .. } => Prepared::Sharp(SharpModel::new(basis, materials)),
            };
            Ok((b.name().to_string(), p))
        })
        .collect::<Result<_, EvalError>>()?;

    let mut out = Vec::with_capacity(lights.len());
    for light in &lights.spectra {
        let e = &light.values;
        let readout = Readout::new(observer, e, &light.name, opts.lab_reference, d65)?;
        let exact_model = ExactLight::new(&readout, e, &rows);
        let exact = ExactLabs {
            one: (0..materials.len())
                .into_par_iter()
                .map(|j| readout.lab(exact_model.one_bounce(j)))
                .collect(),
            two: pairs
                .par_iter()
                .map(|&(j, k)| readout.lab(exact_model.two_bounce(j, k)))
                .collect(),
        };
        let sharp_errors = bounce_errors(
            &sharp.for_light(&readout, e),
            &readout,
            &exact,
            &pairs,
            "sharp",
            &light.name,
        )?;
        let mut baselines = BTreeMap::new();
        for (name, p) in &prepared {
            let errors = match p {
                Prepared::Sharp(m) => bounce_errors(
                    &m.for_light(&readout, e),
                    &readout,
                    &exact,
                    &pairs,
                    name,
                    &light.name,
                )?,
                Prepared::Pca(m) => bounce_errors(
                    &m.for_light(&readout, e),
                    &readout,
                    &exact,
                    &pairs,
                    name,
                    &light.name,
                )?,
                Prepared::PcaLight(m) => bounce_errors(
                    &m.for_light(&readout, e),
                    &readout,
                    &exact,
                    &pairs,
                    name,
                    &light.name,
                )?,
                Prepared::Rgb(m) => bounce_errors(
                    &m.for_light(&readout, e),
                    &readout,
                    &exact,
                    &pairs,
                    name,
                    &light.name,
                )?,
            };
            baselines.insert(name.clone(), errors);
        }
        out.push(LightErrors {
            light: light.name.clone(),
            sharp: sharp_errors,
            baselines,
        });
    }
    Ok(out)
}

fn bounce_errors<P: Predictor>(
    model: &P,
    readout: &Readout,
    exact: &ExactLabs,
    pairs: &[(usize, usize)],
    representation: &str,
    light: &str,
) -> Result<BounceErrors, EvalError> {
    let non_finite = |bounce| EvalError::NonFinite {
        representation: representation.to_string(),
        light: light.to_string(),
        bounce,
    };
    let one: Vec<f64> = exact
        .one
        .par_iter()
        .enumerate()
        .map(|(j, reference)| delta_e_2000(readout.lab(model.one_bounce(j)), *reference))
        .collect();
    let one_bounce = error_stats(&one).ok_or_else(|| non_finite("one bounce"))?;
    let two_bounce = if pairs.is_empty() {
        None
    } else {
        let two: Vec<f64> = pairs
            .par_iter()
            .zip(exact.two.par_iter())
            .map(|(&(j, k), reference)| {
                delta_e_2000(readout.lab(model.two_bounce(j, k)), *reference)
            })
            .collect();
        Some(error_stats(&two).ok_or_else(|| non_finite("two bounces"))?)
    };
    Ok(BounceErrors {
        one_bounce,
        two_bounce,
    })
}

/// The worst p99 over every light and both bounces of the sharp basis: what `--m auto`
/// compares with its target.
pub fn worst_p99(errors: &[LightErrors]) -> f64 {
    errors
        .iter()
        .flat_map(|l| std::iter::once(l.sharp.one_bounce).chain(l.sharp.two_bounce))
        .map(|s: ErrorStats| s.p99)
        .fold(0.0, f64::max)
}
