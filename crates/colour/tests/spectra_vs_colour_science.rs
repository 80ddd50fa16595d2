//! Spectrum-to-colour functions against colour-science 0.4.7 on the same 5 nm data.
//!
//! Reference values: the bundled ColorChecker, D65 and F2 brought to 400:700:5 by
//! `sharp spectra import` (the same resampling the library uses), read into colour-science
//! SpectralDistributions, then
//!   cmfs = colour.MSDS_CMFS['CIE 1931 2 Degree Standard Observer'].copy().align(SpectralShape(400, 700, 5))
//!   XYZ  = colour.sd_to_XYZ(sd, cmfs, illuminant, method='Integration')
//!   W    = colour.sd_to_XYZ(colour.sd_ones(shape), cmfs, illuminant, method='Integration')
//!   Lab  = colour.XYZ_to_Lab(XYZ / 100, colour.XYZ_to_xy(W / 100))
//!   sRGB albedo = inv(NPM) @ (XYZ / 100) / (inv(NPM) @ (W / 100)), NPM from
//!                 colour.normalised_primary_matrix(sRGB primaries, whitepoint)
//! printed with numpy repr at 17 digits and pasted here.

use sharp_colour::{Observer, RendererRgb, RgbSpace, reflectance_colours};
use sharp_spectra::{Grid, SpectrumSet, library};

fn close(got: &[f64], want: &[f64], tol: f64, what: &str) {
    for (g, w) in got.iter().zip(want) {
        assert!(
            (g - w).abs() < tol,
            "{what}: {got:?} vs colour-science {want:?}"
        );
    }
}

fn patches(names: &[&str]) -> SpectrumSet {
    let all = library::reflectances("colorchecker24", &Grid::default()).unwrap();
    let mut set = SpectrumSet::new(all.grid, all.kind);
    for n in names {
        set.spectra.push(all.get(n).unwrap().clone());
    }
    set
}

#[test]
fn colorchecker_xyz_and_lab_under_d65_and_f2() {
    let g = Grid::default();
    let obs = Observer::cie1931_2(&g);
    let set = patches(&["dark skin", "red", "white 9.5 (.05 D)"]);
    let d65 = library::illuminant("D65", &g).unwrap();
    let f2 = library::illuminant("F2", &g).unwrap();
    let c = reflectance_colours(&obs, &set, &d65).unwrap();
    close(
        &c[0].xyz.to_array(),
        &[10.942135457599175, 9.695291779580181, 6.044910029751805],
        1e-10,
        "dark skin XYZ",
    );
    close(
        &c[0].lab.to_array(),
        &[37.28990554407572, 13.6281077995688, 15.541014515699626],
        1e-10,
        "dark skin Lab",
    );
    close(
        &c[1].xyz.to_array(),
        &[20.113782213426013, 11.805480942831554, 5.190288228636119],
        1e-10,
        "red XYZ",
    );
    close(
        &c[1].lab.to_array(),
        &[40.90527817965628, 52.78914987077668, 25.556201068420638],
        1e-10,
        "red Lab",
    );
    close(
        &c[2].lab.to_array(),
        &[95.46513544801506, -0.3066198934150166, 0.6933664972220921],
        1e-10,
        "white Lab",
    );
    let c = reflectance_colours(&obs, &set, &f2).unwrap();
    close(
        &c[0].lab.to_array(),
        &[38.17643001057193, 9.86629684498183, 16.896040442993577],
        1e-10,
        "dark skin F2",
    );
    close(
        &c[1].lab.to_array(),
        &[39.6219338844804, 40.06996073304417, 23.17510136272246],
        1e-10,
        "red F2",
    );
    close(
        &c[2].lab.to_array(),
        &[95.46058503510797, -0.1457222285279891, 0.633951990531445],
        1e-10,
        "white F2",
    );
}

#[test]
fn d65_white_and_light_xyz() {
    let g = Grid::default();
    let obs = Observer::cie1931_2(&g);
    let d65 = library::illuminant("D65", &g).unwrap();
    close(
        &obs.illuminant_white(&d65.values).to_array(),
        &[94.9394420057121, 100.00000000000001, 108.7064281819107],
        1e-10,
        "D65 white",
    );
    // colour.sd_to_XYZ(D65, cmfs, method='Integration'): no illuminant, k = 100 / Σ ȳ.
    close(
        &obs.light_to_xyz(&d65.values).to_array(),
        &[9390.11052910095, 9890.631681336385, 10751.752425409248],
        1e-8,
        "D65 light",
    );
}

#[test]
fn renderer_albedo_and_emission_in_srgb() {
    let g = Grid::default();
    let obs = Observer::cie1931_2(&g);
    let conv = RendererRgb::new(&obs, &RgbSpace::srgb()).unwrap();
    let set = patches(&["dark skin", "red", "white 9.5 (.05 D)"]);
    let want = [
        [
            0.17586719671323991,
            0.07826249929442598,
            0.05031291681096044,
        ],
        [0.4455969068172944, 0.02864516011856846, 0.04205982558483763],
        [0.8872070570211223, 0.8883730313933577, 0.8761362127131933],
    ];
    for (s, w) in set.spectra.iter().zip(want) {
        close(&conv.albedo_rgb(&s.values), &w, 1e-12, &s.name);
        close(
            &sharp_colour::albedo_rgb(&obs, &RgbSpace::srgb(), &s.values).unwrap(),
            &w,
            1e-12,
            &s.name,
        );
    }
    // inv(NPM) @ (colour.sd_to_XYZ(D65, cmfs, method='Integration') / 100): k = 1 / Σ ȳ.
    let d65 = library::illuminant("D65", &g).unwrap();
    let e = [98.66435762233527, 98.99988418530162, 98.6920766709686];
    close(&conv.emission_rgb(&d65.values), &e, 1e-9, "D65 emission");
    close(
        &sharp_colour::emission_rgb(&obs, &RgbSpace::srgb(), &d65.values),
        &e,
        1e-9,
        "D65 emission (fn)",
    );
}

#[test]
fn perfect_diffuser_is_unit_albedo_in_every_space_and_grid() {
    for grid in ["400:700:5", "380:780:1", "400:700:10"] {
        let g: Grid = grid.parse().unwrap();
        let obs = Observer::cie1931_2(&g);
        for name in RgbSpace::names() {
            let conv = RendererRgb::new(&obs, &RgbSpace::by_name(name).unwrap()).unwrap();
            let w = conv.albedo_rgb(&vec![1.0; g.len()]);
            assert!(
                w.iter().all(|c| (c - 1.0).abs() < 1e-12),
                "{grid} {name}: {w:?}"
            );
            // The matrix form is the same map.
            let m = conv.albedo_matrix() * nalgebra::DVector::from_element(g.len(), 0.5);
            assert!((m[1] - 0.5).abs() < 1e-12);
        }
    }
}

#[test]
fn a_light_without_luminance_is_an_error_not_nan() {
    let g = Grid::default();
    let obs = Observer::cie1931_2(&g);
    let dark = sharp_spectra::SampledSpectrum::constant("dark", g, 0.0);
    let e = reflectance_colours(&obs, &patches(&["red"]), &dark).unwrap_err();
    assert!(e.to_string().contains("dark"), "{e}");
    assert!(RendererRgb::with_white(&obs, &RgbSpace::srgb(), &dark.values).is_err());
}
