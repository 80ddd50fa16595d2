//! Assembling the carrier inputs of a loaded scene: observer, RGB convention, sharp basis.

use crate::TraceError;
use crate::carrier::{CarrierInputs, SharpInputs};
use crate::scene_file::LoadedScene;
use sharp_colour::renderer_rgb::RendererRgb;
use sharp_colour::{Observer, RgbSpace};
use sharp_spectra::Grid;

/// The sharp basis as plain row-major matrices (from a bundle or an in-process fit).
#[derive(Clone, Debug)]
pub struct BasisMatrices {
    /// Grid of the basis.
    pub grid: Grid,
    /// m.
    pub m: usize,
    /// Pseudoinverse, m x n row-major.
    pub pinv: Vec<f64>,
    /// Sharp basis Q~, n x m row-major.
    pub basis: Vec<f64>,
}

impl BasisMatrices {
    /// From a `SharpBasis`-like pair of nalgebra matrices (basis n x m, pinv m x n).
    pub fn from_nalgebra(
        grid: Grid,
        basis: &nalgebra::DMatrix<f64>,
        pinv: &nalgebra::DMatrix<f64>,
    ) -> Self {
        let (n, m) = basis.shape();
        Self {
            grid,
            m,
            pinv: (0..m)
                .flat_map(|k| (0..n).map(move |i| pinv[(k, i)]))
                .collect(),
            basis: (0..n)
                .flat_map(|i| (0..m).map(move |k| basis[(i, k)]))
                .collect(),
        }
    }
}

/// Builds the inputs every carrier needs for `loaded` on `grid`, in RGB working space `space`.
pub fn carrier_inputs(
    loaded: &LoadedScene,
    grid: &Grid,
    observer: &Observer,
    space: &RgbSpace,
    sharp: Option<&BasisMatrices>,
) -> Result<CarrierInputs, TraceError> {
    if observer.grid != *grid {
        return Err(TraceError::Setup(format!(
            "observer grid {} differs from scene grid {grid}",
            observer.grid
        )));
    }
    if let Some(b) = sharp
        && b.grid != *grid
    {
        return Err(TraceError::Setup(format!(
            "sharp basis grid {} differs from scene grid {grid}",
            b.grid
        )));
    }
    let conv = RendererRgb::new(observer, space);
    let flat3 = |m: &nalgebra::DMatrix<f64>| -> Vec<f32> {
        (0..3)
            .flat_map(|r| (0..m.ncols()).map(move |c| m[(r, c)] as f32))
            .collect()
    };
    let m = space.rgb_to_xyz_matrix();
    let rgb_to_xyz = [0, 1, 2].map(|r| [0, 1, 2].map(|c| m[(r, c)] as f32));
    let f32v = |v: &[f64]| v.iter().map(|&x| x as f32).collect::<Vec<f32>>();
    Ok(CarrierInputs {
        wavelengths: grid.wavelengths().iter().map(|&w| w as f32).collect(),
        step_nm: grid.step_nm() as f32,
        cmf: [
            f32v(&observer.x_bar),
            f32v(&observer.y_bar),
            f32v(&observer.z_bar),
        ],
        spectra: loaded.spectra.clone(),
        albedo_rgb: flat3(conv.albedo_matrix()),
        emission_rgb: flat3(conv.emission_matrix()),
        rgb_to_xyz,
        sharp: sharp.map(|b| SharpInputs {
            m: b.m,
            pinv: f32v(&b.pinv),
            basis: f32v(&b.basis),
        }),
    })
}
