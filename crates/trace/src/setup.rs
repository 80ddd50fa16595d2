//! Assembling the carrier inputs of a loaded scene: observer, RGB convention, sharp basis.
//!
//! The sharp basis is the workspace's one basis type, [`SharpBasis`] (from a bundle, or a fit
//! by the caller); the renderer converts it once into the f32 row-major tables the sharp
//! carrier multiplies with ([`SharpInputs`]).

use crate::TraceError;
use crate::carrier::{CarrierInputs, SharpInputs};
use crate::scene_file::LoadedScene;
use sharp_colour::renderer_rgb::RendererRgb;
use sharp_colour::{Observer, RgbSpace};
use sharp_model::SharpBasis;
use sharp_spectra::Grid;

/// Builds the inputs every carrier needs for `loaded` on `grid`, in RGB working space `space`.
pub fn carrier_inputs(
    loaded: &LoadedScene,
    grid: &Grid,
    observer: &Observer,
    space: &RgbSpace,
    sharp: Option<&SharpBasis>,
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
    let conv = RendererRgb::new(observer, space).map_err(|e| {
        TraceError::Setup(format!(
            "grid {grid}: the RGB carrier needs D65 as its white, and {e} (use a grid that \
             covers the visible range)"
        ))
    })?;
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
        sharp: sharp.map(SharpInputs::from_basis),
    })
}
