//! Error estimates for spectra the bundle was not fitted on: how far the sharp colour of one
//! bounce is from the exact colour, in CIEDE2000, against the bundle's own partners.
//!
//! Exact: XYZ = Σ cmf(λ) E(λ) S(λ). Sharp: XYZ = Σ cmf(λ) [Q~ (e~ .* s~)](λ). Both in Lab
//! relative to the exact white of the light (Σ cmf E, scaled to Y = 100).

use crate::entry::FitEstimate;
use sharp_bundle::Bundle;
use sharp_colour::{Xyz, delta_e_2000, xyz_to_lab};
use sharp_spectra::library;

/// Spectra of the bundle's partners on its grid, and whether any was reconstructed.
pub struct Partners {
    /// Names, in bundle order.
    pub names: Vec<String>,
    /// Spectra on the bundle grid.
    pub spectra: Vec<Vec<f64>>,
    /// Their sharp coefficients (from the bundle's table).
    pub coefficients: Vec<Vec<f64>>,
    /// True if some spectrum is `Q~ c` rather than measured data.
    pub reconstructed: bool,
}

fn reconstruct(bundle: &Bundle, c: &[f64]) -> Vec<f64> {
    let b = &bundle.basis().basis;
    (0..b.nrows())
        .map(|w| (0..c.len()).map(|j| b[(w, j)] * c[j]).sum())
        .collect()
}

/// The bundle's lights: embedded spectra, else the library illuminant of the same name, else
/// the reconstruction from coefficients.
pub fn bundle_lights(bundle: &Bundle) -> Partners {
    let grid = bundle.grid();
    let mut p = Partners {
        names: vec![],
        spectra: vec![],
        coefficients: vec![],
        reconstructed: false,
    };
    for (i, l) in bundle.lights().iter().enumerate() {
        let spectrum = if let Some(s) = bundle.spectra() {
            s.lights[i].clone()
        } else if let Some(v) = library::canonical_illuminant_name(&l.name)
            .and_then(|n| library::illuminant(n, &grid).ok())
        {
            v.values
        } else {
            p.reconstructed = true;
            reconstruct(bundle, &l.coeffs)
        };
        p.names.push(l.name.clone());
        p.spectra.push(spectrum);
        p.coefficients.push(l.coeffs.clone());
    }
    p
}

/// The bundle's materials: embedded spectra, else reconstructions from coefficients.
pub fn bundle_materials(bundle: &Bundle) -> Partners {
    let mut p = Partners {
        names: vec![],
        spectra: vec![],
        coefficients: vec![],
        reconstructed: false,
    };
    for (i, s) in bundle.materials().iter().enumerate() {
        let spectrum = match bundle.spectra() {
            Some(f) => f.materials[i].clone(),
            None => {
                p.reconstructed = true;
                reconstruct(bundle, &s.coeffs)
            }
        };
        p.names.push(s.name.clone());
        p.spectra.push(spectrum);
        p.coefficients.push(s.coeffs.clone());
    }
    p
}

fn xyz(bundle: &Bundle, signal: &[f64]) -> Xyz {
    let c = bundle.cmfs();
    let mut v = [0.0; 3];
    for (w, s) in signal.iter().enumerate() {
        for (k, out) in v.iter_mut().enumerate() {
            *out += c[(w, k)] * s;
        }
    }
    Xyz {
        x: v[0],
        y: v[1],
        z: v[2],
    }
}

/// ΔE00 of one bounce of light `e` on material `s` (spectra and coefficients).
pub fn one_bounce_de00(bundle: &Bundle, e: &[f64], ec: &[f64], s: &[f64], sc: &[f64]) -> f64 {
    let white = xyz(bundle, e);
    if !(white.y > 0.0) {
        return 0.0;
    }
    let k = 100.0 / white.y;
    let exact: Vec<f64> = e.iter().zip(s).map(|(a, b)| a * b).collect();
    let product: Vec<f64> = ec.iter().zip(sc).map(|(a, b)| a * b).collect();
    let sharp = reconstruct(bundle, &product);
    let w = white.scale(k);
    delta_e_2000(
        xyz_to_lab(xyz(bundle, &exact).scale(k), w),
        xyz_to_lab(xyz(bundle, &sharp).scale(k), w),
    )
}

fn summarise(errors: Vec<(f64, &str)>, reconstructed: bool) -> FitEstimate {
    let n = errors.len();
    let (max, worst) = errors.iter().fold(
        (0.0f64, ""),
        |acc, (e, name)| if *e > acc.0 { (*e, name) } else { acc },
    );
    FitEstimate {
        max_de00: max,
        mean_de00: if n > 0 {
            errors.iter().map(|e| e.0).sum::<f64>() / n as f64
        } else {
            0.0
        },
        partners: n,
        worst_partner: worst.to_string(),
        partners_reconstructed: reconstructed,
    }
}

/// Estimate for a material (spectrum `s`, coefficients `sc`) under every bundle light.
pub fn material_estimate(bundle: &Bundle, lights: &Partners, s: &[f64], sc: &[f64]) -> FitEstimate {
    let errors = (0..lights.names.len())
        .map(|i| {
            (
                one_bounce_de00(bundle, &lights.spectra[i], &lights.coefficients[i], s, sc),
                lights.names[i].as_str(),
            )
        })
        .collect();
    summarise(errors, lights.reconstructed)
}

/// Estimate for a light (spectrum `e`, coefficients `ec`) on every bundle material.
pub fn light_estimate(bundle: &Bundle, materials: &Partners, e: &[f64], ec: &[f64]) -> FitEstimate {
    let errors = (0..materials.names.len())
        .map(|i| {
            (
                one_bounce_de00(
                    bundle,
                    e,
                    ec,
                    &materials.spectra[i],
                    &materials.coefficients[i],
                ),
                materials.names[i].as_str(),
            )
        })
        .collect();
    summarise(errors, materials.reconstructed)
}
