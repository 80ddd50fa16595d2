//! The evaluation checked against independent references: a brute-force per-colour loop
//! written with the plain sharp_colour API (no folding of matrices), the m = n identity, the
//! RGB convention on greys, and a case computed with colour-science in Python.

use nalgebra::{DMatrix, DVector, Vector3};
use sharp_basis::evaluate::{Baseline, EvalOptions, LabReference, evaluate};
use sharp_basis::pairs::two_bounce_pairs;
use sharp_basis::{ErrorStats, SharpBasis};
use sharp_colour::{Cat, Observer, RgbSpace, Xyz, adapt, delta_e_2000, renderer_rgb, xyz_to_lab};
use sharp_model::error_stats;
use sharp_spectra::{Grid, SampledSpectrum, SpectrumKind, SpectrumSet};

fn planck(nm: f64, t: f64) -> f64 {
    let c2 = 1.4388e-2;
    let l = nm * 1e-9;
    l.powi(-5) / ((c2 / (l * t)).exp() - 1.0)
}

fn set(grid: Grid, kind: SpectrumKind, spectra: Vec<(&str, Vec<f64>)>) -> SpectrumSet {
    SpectrumSet {
        grid,
        kind,
        spectra: spectra
            .into_iter()
            .map(|(n, v)| SampledSpectrum::new(n, grid, v))
            .collect(),
    }
}

/// The three analytic reflectances of `scripts/eval_reference_case.py`.
fn analytic_materials(grid: Grid) -> SpectrumSet {
    let wl = grid.wavelengths();
    set(
        grid,
        SpectrumKind::Reflectance,
        vec![
            (
                "gauss450",
                wl.iter()
                    .map(|&l| 0.2 + 0.6 * (-((l - 450.0) / 30.0).powi(2)).exp())
                    .collect(),
            ),
            (
                "sigmoid600",
                wl.iter()
                    .map(|&l| 0.1 + 0.7 / (1.0 + (-(l - 600.0) / 15.0).exp()))
                    .collect(),
            ),
            (
                "sine",
                wl.iter().map(|&l| 0.5 + 0.3 * (l / 40.0).sin()).collect(),
            ),
        ],
    )
}

fn planck_light(grid: Grid) -> SpectrumSet {
    let v = grid
        .wavelengths()
        .iter()
        .map(|&l| planck(l, 2856.0) / planck(560.0, 2856.0))
        .collect();
    set(grid, SpectrumKind::Illuminant, vec![("planck2856", v)])
}

/// Box-function Q over sample ranges, times T: the basis of the Python case when
/// `ranges = [(0,20),(20,40),(40,61)]`.
fn box_basis(grid: Grid, ranges: &[(usize, usize)], t: DMatrix<f64>) -> SharpBasis {
    let n = grid.len();
    let m = ranges.len();
    let mut q = DMatrix::zeros(n, m);
    for (c, &(a, b)) in ranges.iter().enumerate() {
        for i in a..b {
            q[(i, c)] = 1.0 / ((b - a) as f64).sqrt();
        }
    }
    let basis = &q * &t;
    let pinv = basis.clone().pseudo_inverse(1e-14).unwrap();
    SharpBasis {
        grid,
        q,
        t,
        basis,
        pinv,
    }
}

fn python_case_basis(grid: Grid) -> SharpBasis {
    let t = DMatrix::from_row_slice(3, 3, &[1.0, 0.2, 0.0, 0.0, 1.0, 0.1, 0.05, 0.0, 1.0]);
    box_basis(grid, &[(0, 20), (20, 40), (40, 61)], t)
}

fn close(a: ErrorStats, b: ErrorStats, tol: f64) {
    assert_eq!(a.count, b.count);
    for (x, y, what) in [
        (a.median, b.median, "median"),
        (a.p99, b.p99, "p99"),
        (a.max, b.max, "max"),
    ] {
        assert!((x - y).abs() <= tol, "{what}: {x} vs {y}");
    }
}

// Values printed by `/work/main/.venv/bin/python scripts/eval_reference_case.py`
// (colour-science 0.4.7, numpy 2.3.5): the same analytic light, materials and basis, CMFs
// from colour.MSDS_CMFS sampled every 5 nm, colour.XYZ_to_Lab and colour.delta_E(CIE 2000).
#[test]
fn matches_colour_science_reference_case() {
    let grid = Grid::default();
    let obs = Observer::cie1931_2(&grid);
    let opts = EvalOptions {
        baselines: vec![],
        ..EvalOptions::default()
    };
    let r = evaluate(
        &python_case_basis(grid),
        &planck_light(grid),
        &analytic_materials(grid),
        &obs,
        &opts,
    )
    .unwrap();
    let one = r[0].sharp.one_bounce;
    let two = r[0].sharp.two_bounce.unwrap();
    close(
        one,
        ErrorStats {
            median: 31.573772860617,
            p99: 38.618929913253,
            max: 38.762708628613,
            count: 3,
        },
        1e-6,
    );
    close(
        two,
        ErrorStats {
            median: 59.975444730338,
            p99: 73.108538518222,
            max: 73.413567417725,
            count: 6,
        },
        1e-6,
    );
}

/// Per-colour reference written with the plain sharp_colour API.
struct Brute<'a> {
    obs: &'a Observer,
    reference: LabReference,
    d65: Xyz,
}

impl Brute<'_> {
    fn lab(&self, xyz: Xyz, light: &[f64]) -> sharp_colour::Lab {
        let white = self.obs.signal_to_xyz(light, light);
        match self.reference {
            LabReference::LightWhite => xyz_to_lab(xyz, white),
            LabReference::D65Adapted => {
                xyz_to_lab(adapt(xyz, white, self.d65, Cat::Bradford), self.d65)
            }
        }
    }

    /// dE00 lists (one bounce, two bounces) of `predict` against the exact product.
    fn errors(
        &self,
        light: &[f64],
        mats: &SpectrumSet,
        pairs: &[(usize, usize)],
        predict_one: &dyn Fn(usize) -> Xyz,
        predict_two: &dyn Fn(usize, usize) -> Xyz,
    ) -> (Vec<f64>, Vec<f64>) {
        let s = |j: usize| &mats.spectra[j].values;
        let one = (0..mats.len())
            .map(|j| {
                let exact: Vec<f64> = light.iter().zip(s(j)).map(|(e, r)| e * r).collect();
                let exact = self.lab(self.obs.signal_to_xyz(&exact, light), light);
                delta_e_2000(self.lab(predict_one(j), light), exact)
            })
            .collect();
        let two = pairs
            .iter()
            .map(|&(j, k)| {
                let exact: Vec<f64> = (0..light.len())
                    .map(|i| light[i] * s(j)[i] * s(k)[i])
                    .collect();
                let exact = self.lab(self.obs.signal_to_xyz(&exact, light), light);
                delta_e_2000(self.lab(predict_two(j, k), light), exact)
            })
            .collect();
        (one, two)
    }
}

fn spiky_light(grid: Grid) -> Vec<f64> {
    // A fluorescent-like light: a smooth base plus narrow lines at 435, 545 and 610 nm.
    grid.wavelengths()
        .iter()
        .map(|&l| {
            0.3 + 0.002 * (l - 400.0)
                + 3.0 * (-((l - 435.0) / 4.0).powi(2)).exp()
                + 5.0 * (-((l - 545.0) / 4.0).powi(2)).exp()
                + 2.0 * (-((l - 610.0) / 6.0).powi(2)).exp()
        })
        .collect()
}

fn many_materials(grid: Grid, count: usize) -> SpectrumSet {
    let wl = grid.wavelengths();
    let spectra = (0..count)
        .map(|i| {
            let c = 400.0 + 300.0 * (i as f64 + 0.5) / count as f64;
            let w = 20.0 + 7.0 * (i % 5) as f64;
            let v = wl
                .iter()
                .map(|&l| {
                    0.05 + 0.8 * (-((l - c) / w).powi(2)).exp()
                        + 0.1 * (l / 70.0 + i as f64).sin().abs()
                })
                .collect();
            SampledSpectrum::new(format!("m{i}"), grid, v)
        })
        .collect();
    SpectrumSet {
        grid,
        kind: SpectrumKind::Reflectance,
        spectra,
    }
}

#[test]
fn vectorised_evaluation_equals_brute_force_for_every_representation() {
    let grid = Grid::default();
    let obs = Observer::cie1931_2(&grid);
    let lights = set(
        grid,
        SpectrumKind::Illuminant,
        vec![
            ("planck2856", planck_light(grid).spectra[0].values.clone()),
            ("spiky", spiky_light(grid)),
        ],
    );
    let mats = many_materials(grid, 12);
    let t = DMatrix::from_fn(4, 4, |r, c| {
        if r == c {
            1.0
        } else {
            0.1 * ((r * 4 + c) as f64).sin()
        }
    });
    let basis = box_basis(grid, &[(0, 15), (15, 30), (30, 45), (45, 61)], t);
    let other = python_case_basis(grid);
    let d65 = sharp_basis::evaluate::d65_white(&obs, &grid).unwrap();
    let space = RgbSpace::srgb();
    // 78 unordered pairs exist; ask for 40 so the sampled branch is the one tested.
    let pairs = two_bounce_pairs(mats.len(), 40, 3);
    assert_eq!(pairs.len(), 40);

    for reference in [LabReference::LightWhite, LabReference::D65Adapted] {
        let opts = EvalOptions {
            lab_reference: reference,
            two_bounce_pairs: 40,
            pair_seed: 3,
            explicit_pairs: None,
            baselines: vec![
                Baseline::Rgb,
                Baseline::Pca,
                Baseline::PcaLightMatrix,
                Baseline::Full,
                Baseline::Basis {
                    name: "other".into(),
                    basis: other.clone(),
                },
            ],
        };
        let got = evaluate(&basis, &lights, &mats, &obs, &opts).unwrap();
        let brute = Brute {
            obs: &obs,
            reference,
            d65,
        };
        for (li, light) in lights.spectra.iter().enumerate() {
            let e = &light.values;
            let sig = |v: DVector<f64>| obs.signal_to_xyz(v.as_slice(), e);
            let s = |j: usize| DVector::from_column_slice(&mats.spectra[j].values);
            let ev = DVector::from_column_slice(e);
            let check = |name: &str, b: &SharpBasis, got: &sharp_basis::BounceErrors| {
                let ce = &b.pinv * &ev;
                let (one, two) = brute.errors(
                    e,
                    &mats,
                    &pairs,
                    &|j| sig(&b.basis * ce.component_mul(&(&b.pinv * s(j)))),
                    &|j, k| {
                        sig(&b.basis
                            * ce.component_mul(&(&b.pinv * s(j)))
                                .component_mul(&(&b.pinv * s(k))))
                    },
                );
                close(got.one_bounce, error_stats(&one).unwrap(), 1e-9);
                close(got.two_bounce.unwrap(), error_stats(&two).unwrap(), 1e-9);
                eprintln!("{name} ok under {}", light.name);
            };
            check("sharp", &basis, &got[li].sharp);
            check("other", &other, &got[li].baselines["other"]);

            // Peercy: light l = Q^T E, surfaces R(S) = Q^T diag(S) Q; R(S_k) R(S_j) l.
            let q = &basis.q;
            let surface = |j: usize| q.transpose() * DMatrix::from_diagonal(&s(j)) * q;
            let l = q.transpose() * &ev;
            let (one, two) = brute.errors(
                e,
                &mats,
                &pairs,
                &|j| sig(q * (surface(j) * &l)),
                &|j, k| sig(q * (surface(k) * (surface(j) * &l))),
            );
            close(
                got[li].baselines["pca"].one_bounce,
                error_stats(&one).unwrap(),
                1e-9,
            );
            close(
                got[li].baselines["pca"].two_bounce.unwrap(),
                error_stats(&two).unwrap(),
                1e-9,
            );

            // Light-matrix form: Λ(E) = Q^T diag(E) Q on coefficients Q^T S; the second bounce
            // projects the product of the reflected light and the reconstructed material.
            let lambda = q.transpose() * DMatrix::from_diagonal(&ev) * q;
            let c1 = |j: usize| &lambda * (q.transpose() * s(j));
            let (one, two) = brute.errors(e, &mats, &pairs, &|j| sig(q * c1(j)), &|j, k| {
                sig(q * (q.transpose() * (q * c1(j)).component_mul(&(q * (q.transpose() * s(k))))))
            });
            close(
                got[li].baselines["pca-light-matrix"].one_bounce,
                error_stats(&one).unwrap(),
                1e-9,
            );
            close(
                got[li].baselines["pca-light-matrix"].two_bounce.unwrap(),
                error_stats(&two).unwrap(),
                1e-9,
            );

            // RGB: emission_rgb(E) .* albedo_rgb(S) in linear sRGB, back to XYZ, scaled so that
            // albedo (1,1,1) is the light's white (Y = 100).
            let em = renderer_rgb::emission_rgb(&obs, &space, e);
            let to_xyz = space.rgb_to_xyz_matrix();
            let white = to_xyz * Vector3::new(em[0], em[1], em[2]);
            let rgb_xyz = |rgb: [f64; 3]| {
                let v = to_xyz * Vector3::new(rgb[0], rgb[1], rgb[2]) * (100.0 / white.y);
                Xyz {
                    x: v.x,
                    y: v.y,
                    z: v.z,
                }
            };
            let alb =
                |j: usize| renderer_rgb::albedo_rgb(&obs, &space, &mats.spectra[j].values).unwrap();
            let (one, two) = brute.errors(
                e,
                &mats,
                &pairs,
                &|j| rgb_xyz([em[0] * alb(j)[0], em[1] * alb(j)[1], em[2] * alb(j)[2]]),
                &|j, k| {
                    let (a, b) = (alb(j), alb(k));
                    rgb_xyz([
                        em[0] * a[0] * b[0],
                        em[1] * a[1] * b[1],
                        em[2] * a[2] * b[2],
                    ])
                },
            );
            close(
                got[li].baselines["rgb"].one_bounce,
                error_stats(&one).unwrap(),
                1e-9,
            );
            close(
                got[li].baselines["rgb"].two_bounce.unwrap(),
                error_stats(&two).unwrap(),
                1e-9,
            );

            // The identity basis reproduces the exact product.
            let full = &got[li].baselines["full"];
            assert!(
                full.one_bounce.max < 1e-9 && full.two_bounce.unwrap().max < 1e-9,
                "{full:?}"
            );
        }
    }
}

#[test]
fn full_rank_pca_basis_sharpened_to_the_identity_has_no_error() {
    // m = n: Q from the SVD of real-looking colour signals, T = Q^T so Q~ = I up to rounding.
    let grid = Grid::default();
    let obs = Observer::cie1931_2(&grid);
    let lights = set(
        grid,
        SpectrumKind::Illuminant,
        vec![("spiky", spiky_light(grid))],
    );
    let mats = many_materials(grid, 80);
    let n = grid.len();
    let signals = DMatrix::from_fn(n, mats.len(), |i, j| {
        lights.spectra[0].values[i] * mats.spectra[j].values[i]
    });
    let q = signals.svd(true, false).u.unwrap();
    assert_eq!(q.shape(), (n, n));
    let t = q.transpose();
    let basis = &q * &t;
    let pinv = basis.clone().pseudo_inverse(1e-14).unwrap();
    let b = SharpBasis {
        grid,
        q,
        t,
        basis,
        pinv,
    };
    let r = evaluate(&b, &lights, &mats, &obs, &EvalOptions::default()).unwrap();
    let s = &r[0].sharp;
    assert!(
        s.one_bounce.max < 1e-6 && s.two_bounce.unwrap().max < 1e-6,
        "{s:?}"
    );
    // Both forms of the linear model with a complete orthonormal Q are exact too.
    for name in ["pca", "pca-light-matrix"] {
        let p = &r[0].baselines[name];
        assert!(
            p.one_bounce.max < 1e-6 && p.two_bounce.unwrap().max < 1e-6,
            "{name}: {p:?}"
        );
    }
}

#[test]
fn rgb_baseline_is_exact_on_greys() {
    // A grey has albedo g(1,1,1) and the RGB product g * emission is the light's own XYZ
    // times g, which is the exact product: ~0 under D65 (and under any light).
    let grid = Grid::default();
    let obs = Observer::cie1931_2(&grid);
    let d65 = sharp_spectra::library::illuminant("D65", &grid).unwrap();
    let a = sharp_spectra::library::illuminant("A", &grid).unwrap();
    let lights = SpectrumSet {
        grid,
        kind: SpectrumKind::Illuminant,
        spectra: vec![d65, a],
    };
    let greys = set(
        grid,
        SpectrumKind::Reflectance,
        vec![
            ("g18", vec![0.18; grid.len()]),
            ("g50", vec![0.5; grid.len()]),
            ("g90", vec![0.9; grid.len()]),
        ],
    );
    let b = python_case_basis(grid);
    for reference in [LabReference::LightWhite, LabReference::D65Adapted] {
        let opts = EvalOptions {
            lab_reference: reference,
            baselines: vec![Baseline::Rgb],
            ..EvalOptions::default()
        };
        let r = evaluate(&b, &lights, &greys, &obs, &opts).unwrap();
        for l in &r {
            let rgb = &l.baselines["rgb"];
            assert!(
                rgb.one_bounce.max < 1e-9 && rgb.two_bounce.unwrap().max < 1e-9,
                "{}: {rgb:?}",
                l.light
            );
        }
    }
}

#[test]
fn deterministic_and_independent_of_thread_count() {
    let grid = Grid::default();
    let obs = Observer::cie1931_2(&grid);
    let lights = set(
        grid,
        SpectrumKind::Illuminant,
        vec![("spiky", spiky_light(grid))],
    );
    let mats = many_materials(grid, 300);
    let b = python_case_basis(grid);
    let opts = EvalOptions {
        two_bounce_pairs: 5000,
        ..EvalOptions::default()
    };
    let a = evaluate(&b, &lights, &mats, &obs, &opts).unwrap();
    let one_thread = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let c = one_thread.install(|| evaluate(&b, &lights, &mats, &obs, &opts).unwrap());
    assert_eq!(a, c);
    assert_eq!(a[0].sharp.two_bounce.unwrap().count, 5000);
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let grid = Grid::default();
    let obs = Observer::cie1931_2(&grid);
    let b = python_case_basis(grid);
    let mats = analytic_materials(grid);
    let empty = SpectrumSet::new(grid, SpectrumKind::Illuminant);
    assert!(evaluate(&b, &empty, &mats, &obs, &EvalOptions::default()).is_err());
    let dark = set(
        grid,
        SpectrumKind::Illuminant,
        vec![("dark", vec![0.0; grid.len()])],
    );
    let e = evaluate(&b, &dark, &mats, &obs, &EvalOptions::default()).unwrap_err();
    assert!(e.to_string().contains("dark"), "{e}");
    let other_grid: Grid = "400:700:10".parse().unwrap();
    let e = evaluate(
        &b,
        &planck_light(other_grid),
        &mats,
        &obs,
        &EvalOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("grid"), "{e}");
    let mut nan = python_case_basis(grid);
    nan.pinv[(0, 0)] = f64::NAN;
    let e = evaluate(
        &nan,
        &planck_light(grid),
        &mats,
        &obs,
        &EvalOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("non-finite"), "{e}");
}

#[test]
fn explicit_pairs_replace_the_sample_and_are_checked() {
    let grid = Grid::default();
    let obs = Observer::cie1931_2(&grid);
    let b = python_case_basis(grid);
    let mats = analytic_materials(grid);
    let opts = EvalOptions {
        explicit_pairs: Some(vec![(0, 1), (2, 2)]),
        ..EvalOptions::default()
    };
    let r = evaluate(&b, &planck_light(grid), &mats, &obs, &opts).unwrap();
    // The Python case's dE00 of pairs (0, 1) and (2, 2): 67.3130 and 59.8914, so max and median.
    let two = r[0].sharp.two_bounce.unwrap();
    assert_eq!(two.count, 2);
    assert!(
        (two.max - 67.31298942768174).abs() < 1e-6
            && (two.median - (67.31298942768174 + 59.89136448770586) / 2.0).abs() < 1e-6
    );
    let bad = EvalOptions {
        explicit_pairs: Some(vec![(0, 3)]),
        ..EvalOptions::default()
    };
    assert!(
        evaluate(&b, &planck_light(grid), &mats, &obs, &bad)
            .unwrap_err()
            .to_string()
            .contains("out of range")
    );
}

/// A light name from a file cannot start a line of its own in an error message.
#[test]
fn names_in_errors_cannot_break_the_line() {
    let e = sharp_basis::evaluate::EvalError::DarkLight("lamp\nerror: forged".into()).to_string();
    assert!(
        !e.contains('\n') && e.contains("lamp\\x0aerror: forged"),
        "{e}"
    );
}
