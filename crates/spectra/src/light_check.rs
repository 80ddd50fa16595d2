//! The one check every command applies to a light before using it: after resampling, a light
//! must be finite everywhere and carry enough power to be normalised (a white of Y = 100).

use crate::SampledSpectrum;

/// The smallest peak value a light may have: below it, normalising the light's white to
/// Y = 100 multiplies by more than 1e150 and sub-normal numbers lose every digit.
pub const MIN_LIGHT_PEAK: f64 = 1e-150;

/// `Ok` when `light` can be used as a light; otherwise the sentence every command prints.
pub fn check_light(light: &SampledSpectrum) -> Result<(), String> {
    let grid = light.grid;
    if let Some(i) = light.values.iter().position(|v| !v.is_finite()) {
        return Err(format!(
            "light `{}` is not finite at {} nm after resampling to {grid}: a light must be a \
             finite spectral power distribution",
            light.name,
            grid.wavelength(i)
        ));
    }
    let peak = light.values.iter().cloned().fold(0.0_f64, f64::max);
    if !(peak >= MIN_LIGHT_PEAK) {
        return Err(format!(
            "light `{}` is zero (peak {peak:e}) after resampling to {grid}: a light needs \
             positive power inside the grid's range to be normalised",
            light.name
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Grid;

    #[test]
    fn refuses_zero_tiny_and_nonfinite_lights() {
        let grid = Grid::default();
        let n = grid.len();
        let ok = SampledSpectrum::new("ok", grid, vec![1.0; n]);
        assert!(check_light(&ok).is_ok());
        let zero = SampledSpectrum::new("zero", grid, vec![0.0; n]);
        assert!(check_light(&zero).unwrap_err().contains("is zero"));
        let tiny = SampledSpectrum::new("tiny", grid, vec![1e-320; n]);
        assert!(check_light(&tiny).unwrap_err().contains("is zero"));
        let mut nan = vec![1.0; n];
        nan[3] = f64::NAN;
        let nan = SampledSpectrum::new("nan", grid, nan);
        assert!(check_light(&nan).unwrap_err().contains("415 nm"));
    }
}
