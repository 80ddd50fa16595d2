//! A bundle-like [`CodegenInput`] built in code: a PCA basis of synthetic colour signals, an
//! optional invertible T (so coefficients mix signs like a sharpened basis), and M from the
//! Wyman-Sloan-Shirley (2013) analytic CIE 1931 fit followed by the sRGB XYZ-to-linear matrix.
//! It needs no other crate of the workspace, so codegen is testable on its own.

#![allow(dead_code)]

use nalgebra::{DMatrix, DVector};
use sharp_codegen::{CodegenInput, NamedCoefficients};

/// Wyman, Sloan & Shirley 2013, "Simple Analytic Approximations to the CIE XYZ Color Matching
/// Functions", multi-lobe fit (their eq. 2-4).
fn cmf(lambda: f64) -> [f64; 3] {
    let g = |x: f64, mu: f64, s1: f64, s2: f64| {
        let t = (x - mu) / if x < mu { s1 } else { s2 };
        (-0.5 * t * t).exp()
    };
    let x = 1.056 * g(lambda, 599.8, 37.9, 31.0) + 0.362 * g(lambda, 442.0, 16.0, 26.7)
        - 0.065 * g(lambda, 501.1, 20.4, 26.2);
    let y = 0.821 * g(lambda, 568.8, 46.9, 40.5) + 0.286 * g(lambda, 530.9, 16.3, 31.1);
    let z = 1.217 * g(lambda, 437.0, 11.8, 36.0) + 0.681 * g(lambda, 459.0, 26.0, 13.8);
    [x, y, z]
}

fn planck(lambda_nm: f64, t: f64) -> f64 {
    let l = lambda_nm * 1e-9;
    let c2 = 1.4387769e-2;
    1.0 / (l.powi(5) * ((c2 / (l * t)).exp() - 1.0))
}

fn sigmoid(x: f64) -> f64 {
    0.5 + x / (2.0 * (1.0 + x * x).sqrt())
}

/// A spectrum with its name.
pub type NamedSpectrum = (String, Vec<f64>);

/// Lights and materials on 400:700:5.
pub fn spectra() -> (Vec<NamedSpectrum>, Vec<NamedSpectrum>) {
    let wl: Vec<f64> = (0..61).map(|i| 400.0 + 5.0 * i as f64).collect();
    let norm = |v: Vec<f64>| {
        let mx = v.iter().cloned().fold(0.0, f64::max);
        v.into_iter().map(|x| x / mx).collect::<Vec<_>>()
    };
    let mut lights = Vec::new();
    for t in [2700.0, 4000.0, 5000.0, 6500.0, 9000.0] {
        lights.push((
            format!("blackbody-{t}K"),
            norm(wl.iter().map(|&l| planck(l, t)).collect()),
        ));
    }
    // A three-band fluorescent-like and a blue-pumped white LED-like light.
    let gauss = |l: f64, mu: f64, s: f64| (-0.5 * ((l - mu) / s).powi(2)).exp();
    lights.push((
        "tri-band".into(),
        norm(
            wl.iter()
                .map(|&l| {
                    0.05 + gauss(l, 450.0, 6.0) + 1.2 * gauss(l, 545.0, 5.0) + gauss(l, 610.0, 7.0)
                })
                .collect(),
        ),
    ));
    lights.push((
        "led white".into(),
        norm(
            wl.iter()
                .map(|&l| gauss(l, 452.0, 10.0) + 0.6 * gauss(l, 570.0, 50.0))
                .collect(),
        ),
    ));
    let mut materials = Vec::new();
    let mut k = 0;
    for c0 in [-40.0, 0.0, 35.0] {
        for c1 in [-8.0, -2.0, 2.0, 8.0] {
            for c2 in [-1.5, 0.0, 1.0] {
                let r: Vec<f64> = wl
                    .iter()
                    .map(|&l| {
                        let x = (l - 550.0) / 300.0;
                        0.02 + 0.96 * sigmoid(c0 * x * x + c1 * x + c2)
                    })
                    .collect();
                materials.push((format!("sigmoid {k} ({c0},{c1},{c2})"), r));
                k += 1;
            }
        }
    }
    (lights, materials)
}

/// A bundle-like input with m coefficients; `sharpen` applies a fixed invertible T != I.
pub fn input(m: usize, sharpen: bool) -> CodegenInput {
    let (lights, materials) = spectra();
    let n = 61;
    let mut signals = DMatrix::zeros(n, lights.len() * materials.len());
    for (i, (_, e)) in lights.iter().enumerate() {
        for (j, (_, s)) in materials.iter().enumerate() {
            for w in 0..n {
                signals[(w, i * materials.len() + j)] = e[w] * s[w];
            }
        }
    }
    let svd = signals.svd(true, false);
    // nalgebra's SVD does not sort singular values: order them, largest first.
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|&a, &b| {
        svd.singular_values[b]
            .partial_cmp(&svd.singular_values[a])
            .unwrap()
    });
    let u = svd.u.unwrap();
    let mut q = DMatrix::zeros(n, m);
    for (c, &o) in order.iter().take(m).enumerate() {
        let mut col = u.column(o).into_owned();
        if col.sum() < 0.0 {
            col = -col;
        }
        q.set_column(c, &col);
    }
    let t = if sharpen {
        DMatrix::from_fn(m, m, |r, c| {
            if r == c {
                1.0
            } else {
                0.35 * (((r * 7 + c * 3) % 5) as f64 - 2.0) / 2.0
            }
        })
    } else {
        DMatrix::identity(m, m)
    };
    let basis = &q * &t;
    let pinv = t.clone().try_inverse().expect("T invertible") * q.transpose();
    let xyz_to_srgb = nalgebra::Matrix3::new(
        3.2404542, -1.5371385, -0.4985314, -0.9692660, 1.8760108, 0.0415560, 0.0556434, -0.2040259,
        1.0572252,
    );
    let cmfs = DMatrix::from_fn(3, n, |r, w| cmf(400.0 + 5.0 * w as f64)[r]);
    let k = 1.0 / cmfs.row(1).sum();
    let xyz_from_coeffs = (&cmfs * &basis) * k;
    let m_rgb = DMatrix::from_fn(3, 3, |r, c| xyz_to_srgb[(r, c)]) * xyz_from_coeffs;
    let project = |v: &Vec<f64>| {
        (&pinv * DVector::from_column_slice(v))
            .iter()
            .cloned()
            .collect::<Vec<f64>>()
    };
    CodegenInput {
        bundle_name: format!("synthetic-m{m}{}", if sharpen { "-sharpened" } else { "" }),
        checksum_hex: "0123456789abcdef".into(),
        format_version: "1.0".into(),
        grid: Default::default(),
        space: "srgb-linear".into(),
        to_rgb: [0, 1, 2].map(|r| m_rgb.row(r).iter().cloned().collect()),
        lights: lights
            .iter()
            .map(|(nm, v)| NamedCoefficients {
                name: nm.clone(),
                coefficients: project(v),
            })
            .collect(),
        materials: materials
            .iter()
            .map(|(nm, v)| NamedCoefficients {
                name: nm.clone(),
                coefficients: project(v),
            })
            .collect(),
    }
}
