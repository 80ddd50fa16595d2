//! The in-memory bundle: everything a renderer needs for one fitted sharp basis.

use crate::display_space::DisplaySpace;
use crate::error::{BundleError, DecodeError};
use crate::layout::{FORMAT_MAJOR, FORMAT_MINOR};
use nalgebra::DMatrix;
use sharp_model::{FitReport, SharpBasis};
use std::collections::HashSet;

/// The white the display matrices assume and how XYZ is adapted to each space's white.
#[derive(Clone, Debug, PartialEq)]
pub struct WhiteAdaptation {
    /// Where the source white comes from: `d65` (the sRGB/Rec.709 D65 chromaticity
    /// x = 0.3127, y = 0.3290), `first-light:<name>` (the XYZ of the fit's first light), or
    /// `none` (XYZ goes to RGB without adaptation).
    pub reference: String,
    /// The source white's XYZ, normalised to Y = 1 (for `none`: the D65 white, unused).
    pub white_xyz: [f64; 3],
    /// The chromatic adaptation transform from the source white to each RGB space's white:
    /// `bradford`, `cat02`, `von-kries`, or `none`.
    pub cat: String,
    /// k of `XYZ = k * CMF^T * spectrum`: `1 / sum(y_bar)` over the grid samples, so that an
    /// equal-energy spectrum of value 1 has Y = 1.
    pub xyz_scale: f64,
}

/// The sharp coefficients of one named spectrum.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedCoefficients {
    /// The spectrum's name as given to the fit.
    pub name: String,
    /// m coefficients `pinv * spectrum`.
    pub coeffs: Vec<f64>,
}

/// The exact sampled spectra the fit used (optional `SPEC` section): lets any reader recompute
/// the report's errors from the bundle alone.
#[derive(Clone, Debug, PartialEq)]
pub struct FitSpectra {
    /// One row of n values per fitted light, in the order of the light table.
    pub lights: Vec<Vec<f64>>,
    /// One row of n values per fitted material, in the order of the material table.
    pub materials: Vec<Vec<f64>>,
}

/// The contents of a bundle, before validation. [`Bundle::new`] checks them.
#[derive(Clone, Debug, PartialEq)]
pub struct BundleParts {
    /// Version of the tool that made the bundle (e.g. `sharp 0.1.0`).
    pub tool_version: String,
    /// Observer name (`cie1931-2`, `cie1964-10`).
    pub observer: String,
    /// The observer's x̄, ȳ, z̄ sampled on the grid: n x 3.
    pub cmfs: DMatrix<f64>,
    /// White and adaptation of the display matrices.
    pub white: WhiteAdaptation,
    /// Q, T, Q~ and pinv(Q~) on the grid.
    pub basis: SharpBasis,
    /// 3 x m output matrices, indexed by [`DisplaySpace::index`].
    pub display: [DMatrix<f64>; 4],
    /// Coefficients of the fitted lights, in fit order.
    pub lights: Vec<NamedCoefficients>,
    /// Coefficients of the fitted materials, in fit order.
    pub materials: Vec<NamedCoefficients>,
    /// Material index pairs (j, k) of the two-bounce evaluation (empty if none).
    pub two_bounce_pairs: Vec<(u32, u32)>,
    /// The exact fitted spectra, if embedded.
    pub spectra: Option<FitSpectra>,
    /// The fit report.
    pub report: FitReport,
}

/// A validated `.sharp` bundle.
///
/// Build one with [`Bundle::from_fit`] (or [`Bundle::new`] from parts), write it with
/// [`Bundle::write_atomic`], read it back with [`Bundle::read`]. Every number in a `Bundle` is
/// finite and every size agrees with m and the grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Bundle {
    pub(crate) format_version: (u16, u16),
    pub(crate) parts: BundleParts,
    pub(crate) checksum: u32,
}

/// Componentwise product of two coefficient vectors: the coefficients of the product of the
/// two spectra they represent (the whole point of a sharp basis). Panics if lengths differ.
pub fn mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    assert_eq!(
        a.len(),
        b.len(),
        "sharp_bundle::mul: coefficient vectors of different lengths"
    );
    a.iter().zip(b).map(|(x, y)| x * y).collect()
}

impl Bundle {
    /// Validates `parts` and makes a bundle of the current format version.
    pub fn new(parts: BundleParts) -> Result<Bundle, BundleError> {
        validate(&parts).map_err(|e| BundleError::Build(e.to_string()))?;
        let mut bundle = Bundle {
            format_version: (FORMAT_MAJOR, FORMAT_MINOR),
            parts,
            checksum: 0,
        };
        let bytes = crate::encode::encode(&bundle);
        bundle.checksum = crate::checksum::stored_crc(&bytes);
        Ok(bundle)
    }

    /// The format version (major, minor) of the file this bundle was read from, or of this
    /// writer for a bundle built in memory.
    pub fn format_version(&self) -> (u16, u16) {
        self.format_version
    }

    /// The CRC-32 of the bundle's bytes as 8 lowercase hex digits (the value stored in the
    /// file's last four bytes).
    pub fn checksum_hex(&self) -> String {
        format!("{:08x}", self.checksum)
    }

    /// The stored CRC-32.
    pub fn checksum(&self) -> u32 {
        self.checksum
    }

    /// All contents.
    pub fn parts(&self) -> &BundleParts {
        &self.parts
    }

    /// Version string of the tool that wrote the bundle.
    pub fn tool_version(&self) -> &str {
        &self.parts.tool_version
    }

    /// The wavelength grid.
    pub fn grid(&self) -> sharp_spectra::Grid {
        self.parts.basis.grid
    }

    /// Observer name.
    pub fn observer(&self) -> &str {
        &self.parts.observer
    }

    /// The observer's colour-matching functions on the grid (n x 3: x̄, ȳ, z̄).
    pub fn cmfs(&self) -> &DMatrix<f64> {
        &self.parts.cmfs
    }

    /// White and adaptation of the display matrices.
    pub fn white(&self) -> &WhiteAdaptation {
        &self.parts.white
    }

    /// The sharp basis (Q, T, Q~, pinv).
    pub fn basis(&self) -> &SharpBasis {
        &self.parts.basis
    }

    /// Number of coefficients.
    pub fn m(&self) -> usize {
        self.parts.basis.m()
    }

    /// The 3 x m matrix mapping coefficients to `space`.
    pub fn to_rgb(&self, space: DisplaySpace) -> &DMatrix<f64> {
        &self.parts.display[space.index()]
    }

    /// Maps coefficients `c` (length m) to the three components of `space`.
    ///
    /// Panics if `c.len() != m` (a programming error); [`Bundle::try_coeffs_to`] returns an
    /// error instead.
    pub fn coeffs_to(&self, space: DisplaySpace, c: &[f64]) -> [f64; 3] {
        self.try_coeffs_to(space, c).expect("Bundle::coeffs_to")
    }

    /// [`Bundle::coeffs_to`] with a length error instead of a panic.
    pub fn try_coeffs_to(&self, space: DisplaySpace, c: &[f64]) -> Result<[f64; 3], BundleError> {
        self.check_len("coefficients", self.m(), c.len())?;
        let m = self.to_rgb(space);
        let mut out = [0.0; 3];
        for (r, o) in out.iter_mut().enumerate() {
            *o = (0..c.len()).map(|j| m[(r, j)] * c[j]).sum();
        }
        Ok(out)
    }

    /// Sharp coefficients of a spectrum sampled on the bundle's grid (`pinv * spectrum`).
    ///
    /// Panics if `spectrum.len()` is not the grid's n; [`Bundle::try_project`] returns an
    /// error instead.
    pub fn project(&self, spectrum: &[f64]) -> Vec<f64> {
        self.try_project(spectrum).expect("Bundle::project")
    }

    /// [`Bundle::project`] with a length error instead of a panic.
    pub fn try_project(&self, spectrum: &[f64]) -> Result<Vec<f64>, BundleError> {
        let n = self.grid().len();
        self.check_len("spectrum samples on the bundle grid", n, spectrum.len())?;
        let p = &self.parts.basis.pinv;
        Ok((0..self.m())
            .map(|i| (0..n).map(|k| p[(i, k)] * spectrum[k]).sum())
            .collect())
    }

    /// The coefficients of the fitted light `name`, or `None` if the light was not in the fit
    /// (a tool must then warn: the bundle's accuracy claims do not cover it).
    pub fn in_fit_light(&self, name: &str) -> Option<&[f64]> {
        self.parts
            .lights
            .iter()
            .find(|l| l.name == name)
            .map(|l| l.coeffs.as_slice())
    }

    /// The coefficients of the fitted material `name`, or `None` if it was not in the fit.
    pub fn in_fit_material(&self, name: &str) -> Option<&[f64]> {
        self.parts
            .materials
            .iter()
            .find(|l| l.name == name)
            .map(|l| l.coeffs.as_slice())
    }

    /// Coefficient table of the fitted lights, in fit order.
    pub fn lights(&self) -> &[NamedCoefficients] {
        &self.parts.lights
    }

    /// Coefficient table of the fitted materials, in fit order.
    pub fn materials(&self) -> &[NamedCoefficients] {
        &self.parts.materials
    }

    /// Material index pairs of the two-bounce evaluation (empty if the bundle has none).
    pub fn two_bounce_pairs(&self) -> &[(u32, u32)] {
        &self.parts.two_bounce_pairs
    }

    /// The exact fitted spectra, if the bundle embeds them.
    pub fn spectra(&self) -> Option<&FitSpectra> {
        self.parts.spectra.as_ref()
    }

    /// The fit report.
    pub fn report(&self) -> &FitReport {
        &self.parts.report
    }

    fn check_len(&self, what: &str, expected: usize, got: usize) -> Result<(), BundleError> {
        if expected == got {
            Ok(())
        } else {
            Err(BundleError::Length {
                what: what.to_string(),
                expected,
                got,
            })
        }
    }
}

fn inconsistent(section: &str, problem: impl Into<String>) -> DecodeError {
    DecodeError::Inconsistent {
        section: section.to_string(),
        problem: problem.into(),
    }
}

fn check_finite<'a>(
    section: &str,
    what: &str,
    values: impl IntoIterator<Item = &'a f64>,
) -> Result<(), DecodeError> {
    for (i, &v) in values.into_iter().enumerate() {
        if !v.is_finite() {
            return Err(DecodeError::NonFinite {
                section: section.to_string(),
                what: format!("{what}[{i}]"),
                value: v,
            });
        }
    }
    Ok(())
}

fn check_shape(
    section: &str,
    what: &str,
    m: &DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), DecodeError> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(inconsistent(
            section,
            format!(
                "{what} is {} x {}, expected {rows} x {cols}",
                m.nrows(),
                m.ncols()
            ),
        ));
    }
    check_finite(section, what, m.iter())
}

fn check_table(section: &str, table: &[NamedCoefficients], m: usize) -> Result<(), DecodeError> {
    let mut seen = HashSet::new();
    for (i, e) in table.iter().enumerate() {
        if e.name.is_empty() {
            return Err(inconsistent(
                section,
                format!("entry {i} has an empty name"),
            ));
        }
        if !seen.insert(e.name.as_str()) {
            return Err(inconsistent(
                section,
                format!("name '{}' appears twice", e.name),
            ));
        }
        if e.coeffs.len() != m {
            return Err(inconsistent(
                section,
                format!(
                    "'{}' has {} coefficients, expected m = {m}",
                    e.name,
                    e.coeffs.len()
                ),
            ));
        }
        check_finite(section, &format!("coefficients of '{}'", e.name), &e.coeffs)?;
    }
    Ok(())
}

/// Largest absolute entry of `a - b`.
fn max_abs_diff(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    a.iter()
        .zip(b.iter())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Checks every invariant a bundle promises; shared by the builder and the reader so that a
/// file another program wrote is held to the same rules as our own.
pub(crate) fn validate(p: &BundleParts) -> Result<(), DecodeError> {
    let b = &p.basis;
    let n = b.grid.len();
    let m = b.q.ncols();
    if m == 0 || m > n {
        return Err(inconsistent(
            "BASE",
            format!("m = {m} must be between 1 and n = {n}"),
        ));
    }
    if p.observer.is_empty() {
        return Err(inconsistent("INFO", "observer name is empty"));
    }
    check_shape("CMFS", "colour-matching functions", &p.cmfs, n, 3)?;
    check_shape("BASE", "Q", &b.q, n, m)?;
    check_shape("BASE", "T", &b.t, m, m)?;
    check_shape("BASE", "sharp basis", &b.basis, n, m)?;
    check_shape("BASE", "pseudoinverse", &b.pinv, m, n)?;
    // The basis must be Q T and pinv its left inverse: catches a writer that stored a matrix
    // column-major or transposed, which sizes alone would not reveal when n = m.
    let qt = &b.q * &b.t;
    let scale = 1.0 + qt.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let d = max_abs_diff(&qt, &b.basis);
    if d > 1e-8 * scale {
        return Err(inconsistent(
            "BASE",
            format!("sharp basis differs from Q T by {d:.3e}"),
        ));
    }
    let eye = DMatrix::<f64>::identity(m, m);
    let d = max_abs_diff(&(&b.pinv * &b.basis), &eye);
    if d > 1e-6 {
        return Err(inconsistent(
            "BASE",
            format!("pseudoinverse times basis differs from the identity by {d:.3e}"),
        ));
    }
    check_finite("INFO", "white XYZ", &p.white.white_xyz)?;
    crate::decode::check_semantics(p)?;
    check_finite("INFO", "XYZ scale", [&p.white.xyz_scale])?;
    if p.white.xyz_scale <= 0.0 {
        return Err(inconsistent("INFO", "XYZ scale must be positive"));
    }
    for s in DisplaySpace::ALL {
        check_shape("DISP", s.name(), &p.display[s.index()], 3, m)?;
    }
    check_table("LGHT", &p.lights, m)?;
    check_table("MATL", &p.materials, m)?;
    let q = p.materials.len();
    if let Some(&(j, k)) = p
        .two_bounce_pairs
        .iter()
        .find(|(j, k)| *j as usize >= q || *k as usize >= q)
    {
        return Err(inconsistent(
            "PAIR",
            format!("pair ({j}, {k}) refers past the {q} materials"),
        ));
    }
    if let Some(s) = &p.spectra {
        if s.lights.len() != p.lights.len() || s.materials.len() != q {
            return Err(inconsistent(
                "SPEC",
                format!(
                    "{} light and {} material spectra for {} lights and {q} materials",
                    s.lights.len(),
                    s.materials.len(),
                    p.lights.len()
                ),
            ));
        }
        for (kind, rows) in [("light", &s.lights), ("material", &s.materials)] {
            for (i, r) in rows.iter().enumerate() {
                if r.len() != n {
                    return Err(inconsistent(
                        "SPEC",
                        format!("{kind} spectrum {i} has {} samples, grid has {n}", r.len()),
                    ));
                }
                check_finite("SPEC", &format!("{kind} spectrum {i}"), r)?;
            }
        }
    }
    validate_report(&p.report, p, m)
}

fn validate_report(r: &FitReport, p: &BundleParts, m: usize) -> Result<(), DecodeError> {
    let s = "REPT";
    if r.m != m {
        return Err(inconsistent(
            s,
            format!("report says m = {} but the basis has m = {m}", r.m),
        ));
    }
    let names = |t: &[NamedCoefficients]| t.iter().map(|e| e.name.clone()).collect::<Vec<_>>();
    if r.lights != names(&p.lights) {
        return Err(inconsistent(
            s,
            "report's light names differ from the light table",
        ));
    }
    if r.materials != names(&p.materials) {
        return Err(inconsistent(
            s,
            "report's material names differ from the material table",
        ));
    }
    let mut nums: Vec<(String, f64)> = vec![
        ("cond_t".into(), r.cond_t),
        ("two_bounce_weight".into(), r.two_bounce_weight),
        ("cost".into(), r.cost),
    ];
    if let Some(t) = r.seconds {
        nums.push(("seconds".into(), t));
    }
    for le in &r.per_light {
        let mut push = |label: String, e: &sharp_model::BounceErrors| {
            for (b, st) in [
                ("one_bounce", Some(&e.one_bounce)),
                ("two_bounce", e.two_bounce.as_ref()),
            ] {
                if let Some(st) = st {
                    for (f, v) in [("median", st.median), ("p99", st.p99), ("max", st.max)] {
                        nums.push((format!("{}/{label}/{b}/{f}", le.light), v));
                    }
                }
            }
        };
        push("sharp".into(), &le.sharp);
        for (name, e) in &le.baselines {
            push(name.clone(), e);
        }
    }
    if let Some(a) = &r.auto_m {
        nums.push(("auto_m/target_de".into(), a.target_de));
        for (mm, v) in &a.tried {
            nums.push((format!("auto_m/tried m={mm}"), *v));
        }
    }
    for (what, v) in nums {
        if !v.is_finite() {
            return Err(DecodeError::NonFinite {
                section: s.into(),
                what,
                value: v,
            });
        }
    }
    Ok(())
}
