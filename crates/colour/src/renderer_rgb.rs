//! The RGB convention sharp's RGB baselines share (the fit's RGB comparison and the path
//! tracer's RGB carrier), so that "RGB rendering" means one thing everywhere:
//!
//! * a material's **albedo** is the linear RGB of its XYZ under CIE D65, divided channel by
//!   channel by the RGB of the perfect diffuser under D65, so a perfect white is exactly
//!   (1, 1, 1) and an RGB renderer conserves energy at every bounce;
//! * a light's (or any colour signal's) **emission** is the linear RGB of its XYZ with
//!   k = 1 / Σ ȳ, so an equal-energy light of value 1 has Y = 1;
//! * an RGB render of light E on material S is `emission_rgb(E) .* albedo_rgb(S)`.
//!
//! The per-channel division absorbs the small difference between the tabulated D65 on the
//! grid and the space's nominal white (xy 0.3127, 0.3290 for sRGB), and acts as a von Kries
//! white balance in the space's own primaries when that white is not D65 (ACEScg).
//! XYZ to RGB uses the space's matrix derived by SMPTE RP 177 ([`RgbSpace`]).

use crate::{Observer, RgbSpace, Xyz};
use nalgebra::{DMatrix, Matrix3, Vector3};

/// The renderer RGB convention for one observer, grid and RGB space, with everything that
/// does not depend on the spectrum precomputed. Both maps are linear in the spectrum, and
/// [`RendererRgb::albedo_matrix`] / [`RendererRgb::emission_matrix`] give them as 3 x n
/// matrices.
///
/// ```
/// use sharp_colour::{Observer, RgbSpace, renderer_rgb::RendererRgb};
/// use sharp_spectra::Grid;
/// let g = Grid::default();
/// let conv = RendererRgb::new(&Observer::cie1931_2(&g), &RgbSpace::srgb()).unwrap();
/// let white = conv.albedo_rgb(&vec![1.0; g.len()]);
/// assert!(white.iter().all(|c| (c - 1.0).abs() < 1e-12));
/// ```
#[derive(Clone, Debug)]
pub struct RendererRgb {
    /// albedo = albedo_map · reflectance (3 x n).
    albedo_map: DMatrix<f64>,
    /// emission = emission_map · spd (3 x n).
    emission_map: DMatrix<f64>,
}

/// Why a white light cannot define the albedo convention.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("white light gives RGB {rgb:?} in {space}: every channel must be positive and finite")]
pub struct BadWhite {
    /// The white's linear RGB.
    pub rgb: [f64; 3],
    /// The RGB space's name.
    pub space: String,
}

impl RendererRgb {
    /// The convention with CIE D65 (from the bundled library, on the observer's grid) as the
    /// light that defines albedo. D65 has positive RGB in every bundled space on the full
    /// visible range; a grid that covers only part of it (e.g. 400-410 nm) can give D65 a
    /// negative channel, and then there is no convention: [`BadWhite`].
    pub fn new(observer: &Observer, space: &RgbSpace) -> Result<RendererRgb, BadWhite> {
        let d65 = bundled_d65(&observer.grid);
        RendererRgb::with_white(observer, space, &d65)
    }

    /// The convention with `white_light` (on the observer's grid) in place of D65.
    pub fn with_white(
        observer: &Observer,
        space: &RgbSpace,
        white_light: &[f64],
    ) -> Result<RendererRgb, BadWhite> {
        let n = observer.grid.len();
        assert_eq!(
            white_light.len(),
            n,
            "white light must have one value per grid sample"
        );
        let m: Matrix3<f64> = space.xyz_to_rgb_matrix();
        // Row i of cmf_rgb is the "RGB matching function" of channel i: M applied to x̄ȳz̄.
        let cmf_rgb = DMatrix::from_fn(3, n, |r, c| {
            let v = m * Vector3::new(observer.x_bar[c], observer.y_bar[c], observer.z_bar[c]);
            v[r]
        });
        let sum_y: f64 = observer.y_bar.iter().sum();
        let emission_map = &cmf_rgb / sum_y;
        let white = &cmf_rgb * nalgebra::DVector::from_column_slice(white_light);
        let rgb = [white[0], white[1], white[2]];
        if !rgb.iter().all(|c| c.is_finite() && *c > 0.0) {
            return Err(BadWhite {
                rgb,
                space: space.name.clone(),
            });
        }
        let albedo_map = DMatrix::from_fn(3, n, |r, c| cmf_rgb[(r, c)] * white_light[c] / rgb[r]);
        Ok(RendererRgb {
            albedo_map,
            emission_map,
        })
    }

    /// Linear RGB albedo of reflectance `refl` (perfect diffuser = (1, 1, 1)).
    pub fn albedo_rgb(&self, refl: &[f64]) -> [f64; 3] {
        apply(&self.albedo_map, refl)
    }

    /// Linear RGB of light `spd` with k = 1 / Σ ȳ (equal-energy 1 has Y = 1).
    pub fn emission_rgb(&self, spd: &[f64]) -> [f64; 3] {
        apply(&self.emission_map, spd)
    }

    /// Linear RGB of a colour signal (light times materials), same scale as emission.
    pub fn signal_rgb(&self, signal: &[f64]) -> [f64; 3] {
        apply(&self.emission_map, signal)
    }

    /// The 3 x n matrix A with albedo_rgb(s) = A s.
    pub fn albedo_matrix(&self) -> &DMatrix<f64> {
        &self.albedo_map
    }

    /// The 3 x n matrix B with emission_rgb(e) = signal_rgb(e) = B e.
    pub fn emission_matrix(&self) -> &DMatrix<f64> {
        &self.emission_map
    }
}

/// CIE D65 from the bundled library on `grid` (constant extension beyond its 300-780 nm table).
fn bundled_d65(grid: &sharp_spectra::Grid) -> Vec<f64> {
    // Embedded data, tested by sharp-spectra: failing here is a broken build, not user input.
    sharp_spectra::library::illuminant("D65", grid)
        .expect("bundled D65 is readable")
        .values
}

fn apply(map: &DMatrix<f64>, v: &[f64]) -> [f64; 3] {
    assert_eq!(
        v.len(),
        map.ncols(),
        "spectrum has {} samples, convention expects {}",
        v.len(),
        map.ncols()
    );
    let mut out = [0.0; 3];
    for (r, o) in out.iter_mut().enumerate() {
        *o = (0..v.len()).map(|c| map[(r, c)] * v[c]).sum();
    }
    out
}

/// Albedo RGB of `refl` under the convention of this module (builds a [`RendererRgb`]; reuse
/// one for many spectra).
pub fn albedo_rgb(
    observer: &Observer,
    space: &RgbSpace,
    refl: &[f64],
) -> Result<[f64; 3], BadWhite> {
    Ok(RendererRgb::new(observer, space)?.albedo_rgb(refl))
}

/// Emission RGB of light `spd`: linear RGB of XYZ with k = 1 / Σ ȳ.
pub fn emission_rgb(observer: &Observer, space: &RgbSpace, spd: &[f64]) -> [f64; 3] {
    let xyz: Xyz = observer
        .integrate(spd)
        .scale(1.0 / observer.y_bar.iter().sum::<f64>());
    space.xyz_to_rgb(xyz)
}

/// RGB of a colour signal: the same map as [`emission_rgb`].
pub fn signal_rgb(observer: &Observer, space: &RgbSpace, signal: &[f64]) -> [f64; 3] {
    emission_rgb(observer, space, signal)
}
