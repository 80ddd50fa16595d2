//! CIE standard colorimetric observers and the integration of spectra to XYZ
//! (CIE 15:2004 §7.1; CIE 018:2019 for the observers' tabulation).

use crate::Xyz;
use sharp_spectra::{Grid, TabulatedSpectrum};

/// A colour-matching observer sampled on a [`Grid`]: x̄, ȳ, z̄ at each grid wavelength.
///
/// The colour-matching functions are *sampled* (not bin-averaged) at the grid wavelengths by
/// linear interpolation of the 1 nm CIE tables, exact at whole nanometres. They are smooth
/// weighting functions, and sampling them is what colour-science's
/// `sd_to_XYZ(..., method="Integration")` does after aligning the CMFs to the data's shape,
/// so the two agree when given the same 5 nm data. Outside the tables' 360-830 nm range the
/// functions are taken as zero (they are below 1e-4 of their peak there).
///
/// ```
/// use sharp_colour::Observer;
/// use sharp_spectra::Grid;
/// let obs = Observer::cie1931_2(&Grid::default());
/// assert_eq!(obs.y_bar.len(), 61);
/// assert_eq!(obs.y_bar[31], 1.0); // ȳ(555 nm) = 1 exactly in the CIE table.
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Observer {
    /// `cie1931-2` or `cie1964-10` (or the name given to [`Observer::from_tables`]).
    pub name: String,
    /// The grid the functions are sampled on.
    pub grid: Grid,
    /// x̄ at each grid wavelength.
    pub x_bar: Vec<f64>,
    /// ȳ at each grid wavelength.
    pub y_bar: Vec<f64>,
    /// z̄ at each grid wavelength.
    pub z_bar: Vec<f64>,
}

/// The observer names [`Observer::by_name`] accepts.
pub const OBSERVER_NAMES: [&str; 2] = ["cie1931-2", "cie1964-10"];

/// An observer name that is not one of [`OBSERVER_NAMES`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown observer '{0}' (known: cie1931-2, cie1964-10)")]
pub struct UnknownObserver(pub String);

impl Observer {
    /// The CIE 1931 2° standard colorimetric observer (CIE 018:2019 Table 1; CIE 15:2004).
    pub fn cie1931_2(grid: &Grid) -> Observer {
        Observer::bundled("cie1931-2", grid)
    }

    /// The CIE 1964 10° supplementary standard colorimetric observer (CIE 15:2004 Table 2).
    pub fn cie1964_10(grid: &Grid) -> Observer {
        Observer::bundled("cie1964-10", grid)
    }

    /// The observer called `name` (`cie1931-2` or `cie1964-10`, case-insensitive).
    pub fn by_name(name: &str, grid: &Grid) -> Result<Observer, UnknownObserver> {
        match name.to_ascii_lowercase().as_str() {
            "cie1931-2" => Ok(Observer::cie1931_2(grid)),
            "cie1964-10" => Ok(Observer::cie1964_10(grid)),
            _ => Err(UnknownObserver(name.to_string())),
        }
    }

    fn bundled(name: &str, grid: &Grid) -> Observer {
        // The tables are embedded in sharp-spectra and checked by its tests and ours; a failure
        // here is a broken build, not bad user input.
        let tables = sharp_spectra::library::observer_table(name)
            .unwrap_or_else(|e| panic!("bundled observer {name} is unreadable: {e}"));
        Observer::from_tables(name, grid, &tables)
    }

    /// An observer from tabulated x̄, ȳ, z̄ (any increasing wavelengths), sampled on `grid`
    /// by linear interpolation, zero outside the tables' range.
    pub fn from_tables(name: &str, grid: &Grid, tables: &[TabulatedSpectrum; 3]) -> Observer {
        let sample = |t: &TabulatedSpectrum| -> Vec<f64> {
            grid.wavelengths()
                .into_iter()
                .map(|nm| interpolate_linear(t, nm))
                .collect()
        };
        Observer {
            name: name.to_string(),
            grid: *grid,
            x_bar: sample(&tables[0]),
            y_bar: sample(&tables[1]),
            z_bar: sample(&tables[2]),
        }
    }

    /// Σ x̄·w, Σ ȳ·w, Σ z̄·w over the grid. The wavelength step is left out everywhere in this
    /// type because every result is normalised by a sum with the same step.
    fn weighted_sums(&self, w: impl Iterator<Item = f64>) -> Xyz {
        let mut acc = Xyz::new(0.0, 0.0, 0.0);
        for (i, v) in w.enumerate() {
            acc.x += self.x_bar[i] * v;
            acc.y += self.y_bar[i] * v;
            acc.z += self.z_bar[i] * v;
        }
        acc
    }

    fn check_len(&self, what: &str, len: usize) {
        assert_eq!(
            len,
            self.grid.len(),
            "{what} has {len} samples but observer {} is on grid {} ({} samples)",
            self.name,
            self.grid,
            self.grid.len()
        );
    }

    /// XYZ of a reflectance (or transmittance) factor `refl` under the light `illum`, both on
    /// the observer's grid, normalised so that the perfect diffuser has Y = 100
    /// (CIE 15:2004 eqs. 7.1-7.2: k = 100 / Σ S(λ) ȳ(λ)).
    ///
    /// # Panics
    /// When a slice's length differs from the grid's (a programming error).
    ///
    /// ```
    /// use sharp_colour::Observer;
    /// use sharp_spectra::Grid;
    /// let g = Grid::default();
    /// let obs = Observer::cie1931_2(&g);
    /// let light = vec![1.0; g.len()];
    /// let grey = vec![0.5; g.len()];
    /// assert!((obs.reflectance_to_xyz(&grey, &light).y - 50.0).abs() < 1e-12);
    /// ```
    pub fn reflectance_to_xyz(&self, refl: &[f64], illum: &[f64]) -> Xyz {
        self.check_len("reflectance", refl.len());
        self.check_len("illuminant", illum.len());
        let k = 100.0 / self.weighted_sums(illum.iter().copied()).y;
        self.weighted_sums(refl.iter().zip(illum).map(|(r, e)| r * e))
            .scale(k)
    }

    /// XYZ of the perfect diffuser under `illum` (the reference white of CIELAB), Y = 100.
    pub fn illuminant_white(&self, illum: &[f64]) -> Xyz {
        self.check_len("illuminant", illum.len());
        let xyz = self.weighted_sums(illum.iter().copied());
        xyz.scale(100.0 / xyz.y)
    }

    /// Relative XYZ of a light `light`: k = 100 / Σ ȳ, so an equal-energy light of value 1
    /// has Y = 100. This is colour-science's `sd_to_XYZ(sd, cmfs, method="Integration")`
    /// with no illuminant (which then defaults to equal energy).
    pub fn light_to_xyz(&self, light: &[f64]) -> Xyz {
        self.check_len("light", light.len());
        let k = 100.0 / self.y_bar.iter().sum::<f64>();
        self.weighted_sums(light.iter().copied()).scale(k)
    }

    /// XYZ of a colour signal (light already multiplied by the materials it met), normalised
    /// so that `white_signal` (typically the light itself, i.e. its perfect-diffuser signal)
    /// has Y = 100 (CIE 15:2004 §7.1 with the white's luminance as reference).
    pub fn signal_to_xyz(&self, signal: &[f64], white_signal: &[f64]) -> Xyz {
        self.check_len("signal", signal.len());
        self.check_len("white signal", white_signal.len());
        let k = 100.0 / self.weighted_sums(white_signal.iter().copied()).y;
        self.weighted_sums(signal.iter().copied()).scale(k)
    }

    /// Unnormalised Σ x̄·s, Σ ȳ·s, Σ z̄·s over the grid samples (no step, no k): the building
    /// block when a caller chooses its own normalisation.
    pub fn integrate(&self, spectrum: &[f64]) -> Xyz {
        self.check_len("spectrum", spectrum.len());
        self.weighted_sums(spectrum.iter().copied())
    }
}

/// Linear interpolation of a tabulated function at `nm`; zero outside the table.
fn interpolate_linear(t: &TabulatedSpectrum, nm: f64) -> f64 {
    let w = &t.wavelengths_nm;
    let (first, last) = match (w.first(), w.last()) {
        (Some(&f), Some(&l)) => (f, l),
        _ => return 0.0,
    };
    if nm < first || nm > last {
        return 0.0;
    }
    // First index whose wavelength is > nm; the sample at or below nm is just before it.
    let hi = w.partition_point(|&x| x <= nm);
    if hi == 0 {
        return t.values[0];
    }
    let lo = hi - 1;
    if hi == w.len() || w[lo] == nm {
        return t.values[lo];
    }
    let f = (nm - w[lo]) / (w[hi] - w[lo]);
    t.values[lo] + f * (t.values[hi] - t.values[lo])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tab(w: &[f64], v: &[f64]) -> TabulatedSpectrum {
        TabulatedSpectrum {
            name: "t".into(),
            wavelengths_nm: w.to_vec(),
            values: v.to_vec(),
        }
    }

    #[test]
    fn interpolation_is_exact_at_samples_linear_between_and_zero_outside() {
        let t = tab(&[400.0, 401.0, 402.0], &[1.0, 3.0, 2.0]);
        assert_eq!(interpolate_linear(&t, 401.0), 3.0);
        assert_eq!(interpolate_linear(&t, 402.0), 2.0);
        assert_eq!(interpolate_linear(&t, 400.25), 1.5);
        assert_eq!(interpolate_linear(&t, 399.0), 0.0);
        assert_eq!(interpolate_linear(&t, 402.5), 0.0);
    }

    #[test]
    fn unknown_observer_is_an_error_naming_it() {
        let e = Observer::by_name("cie2006-2", &Grid::default()).unwrap_err();
        assert!(e.to_string().contains("cie2006-2"));
    }
}
