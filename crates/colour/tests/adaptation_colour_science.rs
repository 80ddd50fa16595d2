//! Chromatic adaptation matrices D65 -> A against colour-science 0.4.7:
//!   W65 = colour.xy_to_XYZ([0.3127, 0.3290]); WA = colour.xy_to_XYZ([0.44757, 0.40745])
//!   colour.adaptation.matrix_chromatic_adaptation_VonKries(W65, WA, transform=T)
//! for T in 'Bradford', 'CAT02', 'Von Kries', printed with numpy repr at 17 digits.

use sharp_colour::{Cat, Xyz, adapt, cat_matrix, xy_to_xyz};

fn check(cat: Cat, want: [[f64; 3]; 3]) {
    let d65 = xy_to_xyz([0.3127, 0.3290], 1.0);
    let a = xy_to_xyz([0.44757, 0.40745], 1.0);
    let m = cat_matrix(cat, d65, a);
    for r in 0..3 {
        for c in 0..3 {
            assert!(
                (m[(r, c)] - want[r][c]).abs() < 1e-12,
                "{cat:?} [{r}][{c}]: {} vs {}",
                m[(r, c)],
                want[r][c]
            );
        }
    }
}

#[test]
fn bradford_d65_to_a() {
    check(
        Cat::Bradford,
        [
            [1.216490208097672, 0.1109998141383292, -0.1549542005930921],
            [0.1533444458227261, 0.9152429740855652, -0.05600264215159761],
            [
                -0.02395098237819848,
                0.03590510877575678,
                0.31465920378309586,
            ],
        ],
    );
}

#[test]
fn cat02_d65_to_a() {
    check(
        Cat::Cat02,
        [
            [1.1715979300344639, 0.1608878056498244, -0.16158365595707938],
            [0.1146205745312541, 0.9618205047015029, -0.06497571784180171],
            [
                -0.00413023720728489,
                -0.00912739254935959,
                0.33871096465671746,
            ],
        ],
    );
}

#[test]
fn von_kries_d65_to_a() {
    check(
        Cat::VonKries,
        [
            [
                1.0710831480372898,
                0.24412865165211275,
                -0.15029497609170547,
            ],
            [
                0.02681580086644322,
                0.9804052921701453,
                -0.00541066719205858,
            ],
            [0.0, 0.0, 0.3267253734664933],
        ],
    );
}

#[test]
fn adapting_a_colour_matches_colour_science() {
    // colour.adaptation.chromatic_adaptation_VonKries([0.2, 0.3, 0.4], W65, WA, 'Bradford').
    let d65 = xy_to_xyz([0.3127, 0.3290], 1.0);
    let a = xy_to_xyz([0.44757, 0.40745], 1.0);
    let got = adapt(Xyz::new(0.2, 0.3, 0.4), d65, a, Cat::Bradford);
    let want = [0.21461630562379633, 0.28284072452957576, 0.1318450176703257];
    for (g, w) in got.to_array().iter().zip(want) {
        assert!((g - w).abs() < 1e-12, "{got:?}");
    }
}

#[test]
fn adaptation_there_and_back_is_the_identity() {
    let d65 = xy_to_xyz([0.3127, 0.3290], 1.0);
    let a = xy_to_xyz([0.44757, 0.40745], 1.0);
    for cat in [Cat::Bradford, Cat::Cat02, Cat::VonKries] {
        let m = cat_matrix(cat, a, d65) * cat_matrix(cat, d65, a);
        assert!(
            (m - nalgebra::Matrix3::identity()).abs().max() < 1e-12,
            "{cat:?}"
        );
    }
}
