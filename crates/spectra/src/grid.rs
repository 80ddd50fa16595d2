//! The spectral grid: the wavelengths every sampled spectrum of a computation shares.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Shortest wavelength the tools accept anywhere (nm).
pub const MIN_WAVELENGTH_NM: f64 = 300.0;
/// Longest wavelength the tools accept anywhere (nm).
pub const MAX_WAVELENGTH_NM: f64 = 1000.0;

/// The most samples a grid may have (for example 380-780 nm every 0.2 nm). Every size that
/// depends on the grid, up to the n x n matrices of the full-spectral baseline (32 MiB each
/// at this limit), is bounded by it; bundle readers refuse larger grids before allocating.
pub const MAX_GRID_SAMPLES: usize = 2001;

/// A uniform wavelength grid `start_nm, start_nm + step_nm, ..., end_nm`.
///
/// The grid is a value passed to everything that samples spectra, never a constant:
/// the default is 400-700 nm every 5 nm (61 samples), and any other uniform grid
/// (for example 380-780 nm every 1 nm) works the same way downstream.
///
/// ```
/// use sharp_spectra::Grid;
/// let g = Grid::default();
/// assert_eq!(g.len(), 61);
/// assert_eq!(g.wavelength(60), 700.0);
/// let fine: Grid = "380:780:1".parse().unwrap();
/// assert_eq!(fine.len(), 401);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    start_nm: f64,
    step_nm: f64,
    len: usize,
}

/// Why a grid specification was rejected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GridError {
    /// The text was not of the form `start:end:step`.
    #[error("grid '{0}' is not of the form START:END:STEP (e.g. 400:700:5)")]
    Syntax(String),
    /// The numbers do not describe a usable grid.
    #[error("grid {start}:{end}:{step} is invalid: {why}")]
    Invalid {
        /// First wavelength (nm).
        start: f64,
        /// Last wavelength (nm).
        end: f64,
        /// Spacing (nm).
        step: f64,
        /// What is wrong.
        why: &'static str,
    },
}

impl Grid {
    /// A grid from its first and last wavelengths and spacing, all in nm.
    ///
    /// `end_nm - start_nm` must be a whole number of steps (to 1e-6 nm), the grid must have at
    /// least two samples and lie within 300-1000 nm.
    pub fn new(start_nm: f64, end_nm: f64, step_nm: f64) -> Result<Self, GridError> {
        let invalid = |why| GridError::Invalid {
            start: start_nm,
            end: end_nm,
            step: step_nm,
            why,
        };
        if !(start_nm.is_finite() && end_nm.is_finite() && step_nm.is_finite()) {
            return Err(invalid("values must be finite"));
        }
        if step_nm <= 0.0 {
            return Err(invalid("step must be positive"));
        }
        if end_nm <= start_nm {
            return Err(invalid("end must be greater than start"));
        }
        if start_nm < MIN_WAVELENGTH_NM || end_nm > MAX_WAVELENGTH_NM {
            return Err(invalid("wavelengths must lie within 300-1000 nm"));
        }
        let steps = (end_nm - start_nm) / step_nm;
        if (steps - steps.round()).abs() * step_nm > 1e-6 {
            return Err(invalid("end - start must be a whole number of steps"));
        }
        // Checked before the cast: a tiny step gives a step count beyond usize (fuzzing found
        // `400:700:1e-20` overflowing `as usize + 1`).
        if steps.round() + 1.0 > MAX_GRID_SAMPLES as f64 {
            return Err(invalid(
                "more than 2001 samples (the limit of every sharp tool: a basis and its \
                 evaluation hold n x n matrices)",
            ));
        }
        let len = steps.round() as usize + 1;
        Ok(Grid {
            start_nm,
            step_nm,
            len,
        })
    }

    /// The project's default grid: 400-700 nm every 5 nm, 61 samples.
    pub fn visible_5nm() -> Self {
        Grid {
            start_nm: 400.0,
            step_nm: 5.0,
            len: 61,
        }
    }

    /// First wavelength (nm).
    pub fn start_nm(&self) -> f64 {
        self.start_nm
    }

    /// Last wavelength (nm).
    pub fn end_nm(&self) -> f64 {
        self.start_nm + self.step_nm * (self.len - 1) as f64
    }

    /// Spacing between samples (nm).
    pub fn step_nm(&self) -> f64 {
        self.step_nm
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false: a grid has at least two samples.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The `i`-th wavelength (nm).
    pub fn wavelength(&self, i: usize) -> f64 {
        self.start_nm + self.step_nm * i as f64
    }

    /// All wavelengths, in increasing order.
    pub fn wavelengths(&self) -> Vec<f64> {
        (0..self.len).map(|i| self.wavelength(i)).collect()
    }

    /// Index of the sample at `nm`, if `nm` is (to 1e-6 nm) one of the grid's wavelengths.
    pub fn index_of(&self, nm: f64) -> Option<usize> {
        let k = (nm - self.start_nm) / self.step_nm;
        let r = k.round();
        if r < 0.0 || r as usize >= self.len || (k - r).abs() * self.step_nm > 1e-6 {
            None
        } else {
            Some(r as usize)
        }
    }

    /// The bin of sample `i`: `[λ_i - step/2, λ_i + step/2]`, the interval whose mean a
    /// sample represents when a finer spectrum is integrated onto this grid.
    pub fn bin(&self, i: usize) -> (f64, f64) {
        let c = self.wavelength(i);
        (c - 0.5 * self.step_nm, c + 0.5 * self.step_nm)
    }
}

impl Default for Grid {
    /// 400-700 nm every 5 nm.
    fn default() -> Self {
        Grid::visible_5nm()
    }
}

impl fmt::Display for Grid {
    /// Formats as `START:END:STEP`, the form [`Grid::from_str`] parses.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.start_nm, self.end_nm(), self.step_nm)
    }
}

impl FromStr for Grid {
    type Err = GridError;

    /// Parses `START:END:STEP` in nm, e.g. `400:700:5`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let parts: Vec<&str> = s.trim().split(':').collect();
        if parts.len() != 3 {
            return Err(GridError::Syntax(s.to_string()));
        }
        let num = |t: &str| {
            t.trim()
                .parse::<f64>()
                .map_err(|_| GridError::Syntax(s.to_string()))
        };
        Grid::new(num(parts[0])?, num(parts[1])?, num(parts[2])?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_grid_is_61_samples_400_to_700() {
        let g = Grid::default();
        assert_eq!(g.len(), 61);
        assert_eq!(g.start_nm(), 400.0);
        assert_eq!(g.end_nm(), 700.0);
        assert_eq!(g.to_string(), "400:700:5");
        assert_eq!(g.index_of(555.0), Some(31));
        assert_eq!(g.index_of(556.0), None);
    }

    #[test]
    fn parse_rejects_bad_grids() {
        assert!("400:700".parse::<Grid>().is_err());
        assert!("400:700:0".parse::<Grid>().is_err());
        assert!("700:400:5".parse::<Grid>().is_err());
        assert!("400:703:5".parse::<Grid>().is_err());
        assert!("200:700:5".parse::<Grid>().is_err());
        assert!("a:b:c".parse::<Grid>().is_err());
        assert_eq!("380:780:1".parse::<Grid>().unwrap().len(), 401);
    }
}
