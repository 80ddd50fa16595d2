//! Bringing a [`TabulatedSpectrum`] from its source wavelengths onto a [`Grid`].
//!
//! The method depends on how the source spacing compares with the grid step:
//!
//! * **Same step, same wavelengths** ([`Method::Copy`]): the grid wavelengths are source
//!   wavelengths, the values are taken as they are (any interpolation passes through its
//!   nodes, so this is what every method below would give there).
//! * **Source finer than the grid** (median source spacing at most the step,
//!   [`Method::BinIntegral`]): each grid value is the mean of the piecewise-linear source over
//!   the grid sample's bin `[λ - step/2, λ + step/2]`. This conserves energy: `step * sum` of
//!   the result equals the integral of the source over `[start - step/2, end + step/2]`, so a
//!   0.1 nm-wide mercury line at 546.1 nm keeps its whole energy in the 545 nm bin instead of
//!   falling between two 5 nm samples (point sampling would lose it or double it).
//! * **Source coarser than the grid**, uniformly spaced with at least 6 samples
//!   ([`Method::Sprague`]): the Sprague (1880) fifth-order interpolation that CIE 15:2018
//!   §7.2.1 recommends for uniformly spaced spectral data, with the CIE end-point extension
//!   coefficients (the same as colour-science's `SpragueInterpolator`). It passes through the
//!   data and keeps continuous first and second derivatives, where linear interpolation puts
//!   kinks at every source sample.
//! * **Source coarser and irregular (or fewer than 6 samples)** ([`Method::Linear`]): linear
//!   interpolation; Sprague needs uniform spacing.
//!
//! Outside the source range the first or last value is extended as a constant (CIE 15 practice)
//! with a warning, or an error when strict. A gap larger than [`MAX_HOLE_NM`] between two source
//! samples where the grid needs data is an error: no interpolation can be trusted across it.

use crate::{Diagnostic, Grid, SampledSpectrum, TabulatedSpectrum};

/// The largest gap between two source samples that resampling bridges (nm).
pub const MAX_HOLE_NM: f64 = 20.0;

/// Tolerance for "the same wavelength" (nm): decimal wavelengths such as 400.1 are not exact
/// in binary, and sums of steps drift by far less than this.
const WAVELENGTH_TOLERANCE_NM: f64 = 1e-6;

/// The Sprague end-point extension coefficients of CIE 15:2018 Table 4 (divided by 209): they
/// give two extra points before the first and after the last sample, from the first or last
/// six.
pub const SPRAGUE_EXTENSION_COEFFICIENTS: [[f64; 6]; 4] = [
    [884.0, -1960.0, 3033.0, -2648.0, 1080.0, -180.0],
    [508.0, -540.0, 488.0, -367.0, 144.0, -24.0],
    [-24.0, 144.0, -367.0, 488.0, -540.0, 508.0],
    [-180.0, 1080.0, -2648.0, 3033.0, -1960.0, 884.0],
];

/// Options for [`to_grid`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResampleOptions {
    /// When the grid reaches beyond the source, fail instead of extending with a warning.
    pub strict: bool,
    /// Largest gap between source samples that is bridged (nm); default [`MAX_HOLE_NM`].
    pub max_hole_nm: f64,
}

impl Default for ResampleOptions {
    /// Not strict, 20 nm holes.
    fn default() -> Self {
        ResampleOptions {
            strict: false,
            max_hole_nm: MAX_HOLE_NM,
        }
    }
}

/// How [`to_grid`] brings a source onto a grid (see the module docs for the rule).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// The grid wavelengths are source wavelengths at the same step: values copied.
    Copy,
    /// Mean of the piecewise-linear source over each grid bin (source finer than the grid).
    BinIntegral,
    /// Sprague interpolation (uniform source coarser than the grid, at least 6 samples).
    Sprague,
    /// Linear interpolation (irregular or short source coarser than the grid).
    Linear,
}

/// Largest magnitude a resampled value may have. Reflectances are near 0..1 (percent up to
/// 100) and light powers in any common unit far below this; the bound keeps every product a
/// fit or a render forms (three spectra and an observer) inside f32.
pub const MAX_VALUE: f64 = 1e12;

/// Why a spectrum could not be brought onto a grid.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ResampleError {
    /// The source is not a valid tabulated spectrum.
    #[error("spectrum '{name}': {why}")]
    InvalidSource {
        /// Spectrum name.
        name: String,
        /// What is wrong.
        why: String,
    },
    /// The source and the grid do not overlap at all.
    #[error("spectrum '{name}' covers {from}-{to} nm, which does not overlap the grid {grid}")]
    NoOverlap {
        /// Spectrum name.
        name: String,
        /// First source wavelength.
        from: f64,
        /// Last source wavelength.
        to: f64,
        /// The grid.
        grid: Grid,
    },
    /// Strict mode: the grid reaches beyond the source.
    #[error(
        "spectrum '{name}' covers {from}-{to} nm but the grid {grid} needs data beyond it (strict: no extension)"
    )]
    NotCovered {
        /// Spectrum name.
        name: String,
        /// First source wavelength.
        from: f64,
        /// Last source wavelength.
        to: f64,
        /// The grid.
        grid: Grid,
    },
    /// A gap between source samples is too wide to bridge.
    #[error("spectrum '{name}' has no data between {from} and {to} nm, a hole of {} nm (more than {max} nm)", .to - .from)]
    Hole {
        /// Spectrum name.
        name: String,
        /// Wavelength before the hole.
        from: f64,
        /// Wavelength after the hole.
        to: f64,
        /// The largest gap allowed.
        max: f64,
    },
    /// A value is larger than [`MAX_VALUE`] in magnitude.
    #[error(
        "spectrum '{name}': a value of magnitude {value:e} is more than {max:e}; products of \
         such spectra (light x material x material) would overflow",
        max = MAX_VALUE
    )]
    TooLarge {
        /// Spectrum name.
        name: String,
        /// The largest value's magnitude.
        value: f64,
    },
    /// The values are so large that resampling overflowed.
    #[error("spectrum '{name}': resampled values are not finite (values too large)")]
    NotFinite {
        /// Spectrum name.
        name: String,
    },
}

impl ResampleError {
    /// The error as a [`Diagnostic`] (without location).
    pub fn to_diagnostic(&self) -> Diagnostic {
        Diagnostic::error(self.to_string())
    }
}

/// The method [`to_grid`] uses for `spec` on `grid` (the source must be valid).
pub fn choose_method(spec: &TabulatedSpectrum, grid: &Grid) -> Method {
    let x = &spec.wavelengths_nm;
    let h = grid.step_nm();
    let spacing = uniform_spacing(x);
    if let Some(s) = spacing {
        let offset = (grid.start_nm() - x[0]) / h;
        if (s - h).abs() <= WAVELENGTH_TOLERANCE_NM
            && (offset - offset.round()).abs() * h <= WAVELENGTH_TOLERANCE_NM
        {
            return Method::Copy;
        }
    }
    if median_spacing(x) <= h + WAVELENGTH_TOLERANCE_NM {
        Method::BinIntegral
    } else if spacing.is_some() && x.len() >= 6 {
        Method::Sprague
    } else {
        Method::Linear
    }
}

/// Brings `spec` onto `grid`; returns the sampled spectrum and any warnings.
///
/// ```
/// use sharp_spectra::{Grid, TabulatedSpectrum, resample::{to_grid, ResampleOptions}};
/// // A 1 nm spectrum with a 0.1 nm-wide line, brought to 5 nm: the energy stays.
/// let wavelengths_nm: Vec<f64> = (0..=3000).map(|i| 400.0 + 0.1 * i as f64).collect();
/// let values = wavelengths_nm.iter().map(|&w| if (w - 546.1).abs() < 0.05 { 100.0 } else { 1.0 }).collect();
/// let s = TabulatedSpectrum { name: "Hg".into(), wavelengths_nm, values };
/// let (out, warnings) = to_grid(&s, &Grid::default(), &ResampleOptions::default()).unwrap();
/// assert!(warnings.is_empty());
/// assert!(out.values[29] > 2.0); // the 545 nm bin holds the line's energy
/// ```
pub fn to_grid(
    spec: &TabulatedSpectrum,
    grid: &Grid,
    opts: &ResampleOptions,
) -> Result<(SampledSpectrum, Vec<Diagnostic>), ResampleError> {
    check_source(spec)?;
    let x = &spec.wavelengths_nm;
    let y = &spec.values;
    let (first, last) = (x[0], x[x.len() - 1]);
    let name = || spec.name.clone();
    if last < grid.start_nm() - WAVELENGTH_TOLERANCE_NM
        || first > grid.end_nm() + WAVELENGTH_TOLERANCE_NM
    {
        return Err(ResampleError::NoOverlap {
            name: name(),
            from: first,
            to: last,
            grid: *grid,
        });
    }
    let h = grid.step_nm();
    let (need_lo, need_hi) = (grid.start_nm() - 0.5 * h, grid.end_nm() + 0.5 * h);
    for w in x.windows(2) {
        if w[1] - w[0] > opts.max_hole_nm + WAVELENGTH_TOLERANCE_NM
            && w[1] > need_lo
            && w[0] < need_hi
        {
            return Err(ResampleError::Hole {
                name: name(),
                from: w[0],
                to: w[1],
                max: opts.max_hole_nm,
            });
        }
    }
    let mut warnings = Vec::new();
    let below = grid.start_nm() < first - WAVELENGTH_TOLERANCE_NM;
    let above = grid.end_nm() > last + WAVELENGTH_TOLERANCE_NM;
    if below || above {
        if opts.strict {
            return Err(ResampleError::NotCovered {
                name: name(),
                from: first,
                to: last,
                grid: *grid,
            });
        }
        let mut parts = Vec::new();
        if below {
            parts.push(format!("{}-{first} nm with {}", grid.start_nm(), y[0]));
        }
        if above {
            parts.push(format!(
                "{last}-{} nm with {}",
                grid.end_nm(),
                y[y.len() - 1]
            ));
        }
        warnings.push(Diagnostic::warning(format!(
            "spectrum '{}' covers {first}-{last} nm; the grid {grid} was extended with constant values ({}) as CIE 15 does; --strict makes this an error",
            spec.name,
            parts.join(" and ")
        )));
    }
    let method = choose_method(spec, grid);
    let centres = grid.wavelengths();
    let mut values: Vec<f64> = match method {
        Method::Copy => centres.iter().map(|&c| linear_at(x, y, c)).collect(),
        Method::BinIntegral => {
            let cumulative = cumulative_integral(x, y);
            let edges: Vec<f64> = (0..=grid.len())
                .map(|k| grid.start_nm() + (k as f64 - 0.5) * h)
                .collect();
            let at: Vec<f64> = edges
                .iter()
                .map(|&e| integral_to(x, y, &cumulative, e))
                .collect();
            at.windows(2).map(|w| (w[1] - w[0]) / h).collect()
        }
        Method::Sprague => {
            let sp = Sprague::new(x, y);
            centres
                .iter()
                .map(|&c| {
                    if c <= first {
                        y[0]
                    } else if c >= last {
                        y[y.len() - 1]
                    } else {
                        sp.at(c)
                    }
                })
                .collect()
        }
        Method::Linear => centres.iter().map(|&c| linear_at(x, y, c)).collect(),
    };
    if values.iter().any(|v| !v.is_finite()) {
        return Err(ResampleError::NotFinite { name: name() });
    }
    if let Some(big) = values.iter().map(|v| v.abs()).find(|v| *v > MAX_VALUE) {
        return Err(ResampleError::TooLarge {
            name: name(),
            value: big,
        });
    }
    if method == Method::Sprague && y.iter().all(|&v| v >= 0.0) {
        // A fifth-order polynomial can undershoot next to a steep edge; a negative power or
        // reflectance would be meaningless downstream.
        let n = values.iter().filter(|&&v| v < 0.0).count();
        if n > 0 {
            warnings.push(Diagnostic::warning(format!(
                "spectrum '{}': Sprague interpolation undershot below 0 at {n} grid sample(s); clamped to 0",
                spec.name
            )));
            for v in &mut values {
                *v = v.max(0.0);
            }
        }
    }
    for v in &mut values {
        if *v == 0.0 {
            *v = 0.0; // no -0.0 in outputs
        }
    }
    Ok((
        SampledSpectrum::new(spec.name.clone(), *grid, values),
        warnings,
    ))
}

/// Rejects sources that ingest would have rejected (for spectra built in code).
fn check_source(spec: &TabulatedSpectrum) -> Result<(), ResampleError> {
    let bad = |why: &str| {
        Err(ResampleError::InvalidSource {
            name: spec.name.clone(),
            why: why.to_string(),
        })
    };
    let x = &spec.wavelengths_nm;
    if x.len() != spec.values.len() {
        return bad("wavelengths and values differ in length");
    }
    if x.len() < 2 {
        return bad("fewer than two samples");
    }
    if x.iter().chain(&spec.values).any(|v| !v.is_finite()) {
        return bad("non-finite wavelength or value");
    }
    if x.windows(2).any(|w| w[1] <= w[0]) {
        return bad("wavelengths are not strictly increasing");
    }
    Ok(())
}

/// The common spacing of `x` if every spacing equals the first to [`WAVELENGTH_TOLERANCE_NM`]
/// (scaled by the number of samples, for decimal wavelengths such as 380.1).
fn uniform_spacing(x: &[f64]) -> Option<f64> {
    let s = (x[x.len() - 1] - x[0]) / (x.len() - 1) as f64;
    x.windows(2)
        .all(|w| ((w[1] - w[0]) - s).abs() <= WAVELENGTH_TOLERANCE_NM)
        .then_some(s)
}

fn median_spacing(x: &[f64]) -> f64 {
    let mut d: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    d.sort_by(f64::total_cmp);
    d[d.len() / 2]
}

/// Linear interpolation in `(x, y)` at `t`, constant outside.
pub fn linear_at(x: &[f64], y: &[f64], t: f64) -> f64 {
    let n = x.len();
    if t <= x[0] {
        return y[0];
    }
    if t >= x[n - 1] {
        return y[n - 1];
    }
    let j = x.partition_point(|&v| v <= t) - 1;
    let f = (t - x[j]) / (x[j + 1] - x[j]);
    y[j] + f * (y[j + 1] - y[j])
}

/// `c[j]` = integral of the piecewise-linear `(x, y)` from `x[0]` to `x[j]` (trapezoids).
fn cumulative_integral(x: &[f64], y: &[f64]) -> Vec<f64> {
    let mut c = Vec::with_capacity(x.len());
    let mut acc = 0.0;
    c.push(0.0);
    for j in 1..x.len() {
        acc += 0.5 * (y[j] + y[j - 1]) * (x[j] - x[j - 1]);
        c.push(acc);
    }
    c
}

/// Integral of the piecewise-linear `(x, y)`, extended by constants, from `x[0]` to `t`
/// (negative for `t < x[0]`).
fn integral_to(x: &[f64], y: &[f64], c: &[f64], t: f64) -> f64 {
    let n = x.len();
    if t <= x[0] {
        return -(x[0] - t) * y[0];
    }
    if t >= x[n - 1] {
        return c[n - 1] + (t - x[n - 1]) * y[n - 1];
    }
    let j = x.partition_point(|&v| v <= t) - 1;
    let yt = linear_at(x, y, t);
    c[j] + 0.5 * (y[j] + yt) * (t - x[j])
}

/// Integral over `[a, b]` of the piecewise-linear spectrum through `(x, y)`, extended by
/// constants outside `[x[0], x[n-1]]`: the quantity [`Method::BinIntegral`] conserves.
pub fn integrate_piecewise_linear(x: &[f64], y: &[f64], a: f64, b: f64) -> f64 {
    let c = cumulative_integral(x, y);
    integral_to(x, y, &c, b) - integral_to(x, y, &c, a)
}

/// Sprague interpolation of uniformly spaced data, as in CIE 15:2018 §7.2.1 and
/// colour-science's `SpragueInterpolator`: the data padded by two CIE extension points at each
/// end, then a quintic per interval from the six surrounding values.
pub struct Sprague {
    x0: f64,
    h: f64,
    n: usize,
    /// `r[k + 2]` = `y[k]`; two extension points on each side.
    r: Vec<f64>,
}

impl Sprague {
    /// Interpolator through uniformly spaced `(x, y)`; `x.len() >= 6`.
    pub fn new(x: &[f64], y: &[f64]) -> Self {
        let n = x.len();
        assert!(
            n >= 6 && y.len() == n,
            "Sprague needs at least 6 uniformly spaced samples"
        );
        let dot =
            |c: &[f64; 6], v: &[f64]| c.iter().zip(v).map(|(a, b)| a * b).sum::<f64>() / 209.0;
        let k = &SPRAGUE_EXTENSION_COEFFICIENTS;
        let mut r = Vec::with_capacity(n + 4);
        r.push(dot(&k[0], &y[..6]));
        r.push(dot(&k[1], &y[..6]));
        r.extend_from_slice(y);
        r.push(dot(&k[2], &y[n - 6..]));
        r.push(dot(&k[3], &y[n - 6..]));
        Sprague {
            x0: x[0],
            h: (x[n - 1] - x[0]) / (n - 1) as f64,
            n,
            r,
        }
    }

    /// The interpolated value at `t` (clamped to the data range).
    pub fn at(&self, t: f64) -> f64 {
        let u = ((t - self.x0) / self.h).clamp(0.0, (self.n - 1) as f64);
        let j = (u.floor() as usize).min(self.n - 2);
        let xx = u - j as f64;
        let i = j + 2;
        let r = &self.r;
        let (rm2, rm1, r0, r1, r2, r3) = (r[i - 2], r[i - 1], r[i], r[i + 1], r[i + 2], r[i + 3]);
        let a0 = r0;
        let a1 = (2.0 * rm2 - 16.0 * rm1 + 16.0 * r1 - 2.0 * r2) / 24.0;
        let a2 = (-rm2 + 16.0 * rm1 - 30.0 * r0 + 16.0 * r1 - r2) / 24.0;
        let a3 = (-9.0 * rm2 + 39.0 * rm1 - 70.0 * r0 + 66.0 * r1 - 33.0 * r2 + 7.0 * r3) / 24.0;
        let a4 = (13.0 * rm2 - 64.0 * rm1 + 126.0 * r0 - 124.0 * r1 + 61.0 * r2 - 12.0 * r3) / 24.0;
        let a5 = (-5.0 * rm2 + 25.0 * rm1 - 50.0 * r0 + 50.0 * r1 - 25.0 * r2 + 5.0 * r3) / 24.0;
        a0 + xx * (a1 + xx * (a2 + xx * (a3 + xx * (a4 + xx * a5))))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(x: Vec<f64>, y: Vec<f64>) -> TabulatedSpectrum {
        TabulatedSpectrum {
            name: "s".into(),
            wavelengths_nm: x,
            values: y,
        }
    }

    #[test]
    fn values_beyond_the_bound_are_refused_on_every_path() {
        let g = Grid::default();
        let mut y = vec![0.5; 61];
        y[10] = 1e13;
        let e = to_grid(&spec(g.wavelengths(), y), &g, &ResampleOptions::default()).unwrap_err();
        assert_eq!(
            e,
            ResampleError::TooLarge {
                name: "s".into(),
                value: 1e13
            }
        );
        assert!(e.to_string().contains("more than 1e12"), "{e}");
        let fine = spec((380..=780).map(f64::from).collect(), vec![1e308; 401]);
        assert!(to_grid(&fine, &g, &ResampleOptions::default()).is_err());
        // At the bound is fine.
        let ok = spec(g.wavelengths(), vec![MAX_VALUE; 61]);
        assert!(to_grid(&ok, &g, &ResampleOptions::default()).is_ok());
    }

    #[test]
    fn same_grid_is_copied() {
        let g = Grid::default();
        let s = spec(g.wavelengths(), (0..61).map(|i| (i * i) as f64).collect());
        assert_eq!(choose_method(&s, &g), Method::Copy);
        let (out, w) = to_grid(&s, &g, &ResampleOptions::default()).unwrap();
        assert!(w.is_empty());
        assert_eq!(out.values, s.values);
    }

    #[test]
    fn methods_by_spacing() {
        let g = Grid::default();
        let fine = spec((380..=780).map(f64::from).collect(), vec![1.0; 401]);
        assert_eq!(choose_method(&fine, &g), Method::BinIntegral);
        let coarse = spec((38..=78).map(|i| 10.0 * i as f64).collect(), vec![1.0; 41]);
        assert_eq!(choose_method(&coarse, &g), Method::Sprague);
        let irregular = spec(
            vec![
                380.0, 395.0, 410.0, 430.0, 450.0, 470.0, 490.0, 510.0, 530.0, 550.0, 570.0, 590.0,
                610.0, 630.0, 650.0, 670.0, 690.0, 710.0,
            ],
            vec![1.0; 18],
        );
        assert_eq!(choose_method(&irregular, &g), Method::Linear);
    }

    #[test]
    fn sprague_reproduces_a_quintic_free_polynomial_exactly_inside() {
        // Sprague interpolation is exact for polynomials of degree <= 5 away from the ends.
        let x: Vec<f64> = (0..20).map(|i| 400.0 + 10.0 * i as f64).collect();
        let p = |t: f64| {
            let u = (t - 400.0) / 100.0;
            1.0 + u - 2.0 * u * u + 0.5 * u.powi(3)
        };
        let y: Vec<f64> = x.iter().map(|&t| p(t)).collect();
        let s = Sprague::new(&x, &y);
        for t in [425.0, 433.3, 512.5, 555.0] {
            assert!(
                (s.at(t) - p(t)).abs() < 1e-12,
                "{t}: {} vs {}",
                s.at(t),
                p(t)
            );
        }
        for (xi, yi) in x.iter().zip(&y) {
            assert!((s.at(*xi) - yi).abs() < 1e-12);
        }
    }

    #[test]
    fn holes_and_coverage() {
        let g = Grid::default();
        let s = spec(vec![380.0, 500.0, 800.0], vec![1.0, 1.0, 1.0]);
        assert!(matches!(
            to_grid(&s, &g, &ResampleOptions::default()),
            Err(ResampleError::Hole { .. })
        ));
        let s = spec((42..=68).map(|i| 10.0 * i as f64).collect(), vec![0.5; 27]);
        let (out, w) = to_grid(&s, &g, &ResampleOptions::default()).unwrap();
        assert_eq!(w.len(), 1);
        assert!(
            w[0].message.contains("400-420 nm with 0.5"),
            "{}",
            w[0].message
        );
        assert_eq!(out.values[0], 0.5);
        let strict = ResampleOptions {
            strict: true,
            ..Default::default()
        };
        assert!(matches!(
            to_grid(&s, &g, &strict),
            Err(ResampleError::NotCovered { .. })
        ));
        let far = spec(vec![800.0, 900.0], vec![1.0, 1.0]);
        assert!(matches!(
            to_grid(&far, &g, &Default::default()),
            Err(ResampleError::NoOverlap { .. })
        ));
    }
}
