//! White points of CIE illuminants D65 and A computed with our observers, against the values
//! CIE 15:2004 Table T.3 publishes (computed there from the 5 nm tables over 380-780 nm).
//!
//! The illuminant tables are the bundled 5 nm CIE data (`spectra/illuminants/`), used here at
//! their own samples on the grid 380:780:5, so no resampling enters: this checks the observer
//! tables, their sampling on a grid and the normalisation k = 100 / Σ S ȳ.
//!
//! Tolerance: CIE 15 prints XYZ to two decimals and xy to five, so a correct computation can
//! differ from the print by half a unit of the last digit (0.005 in X and Z, 5e-6 in x, y);
//! we allow 0.006 and 6e-6 for floating-point summation order.

use sharp_colour::{Observer, xyz_to_xy};
use sharp_spectra::Grid;

fn bundled_5nm(csv: &str, grid: &Grid) -> Vec<f64> {
    let rows: Vec<(f64, f64)> = csv
        .lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let mut it = l.split(',').map(|c| c.trim().parse::<f64>().unwrap());
            (it.next().unwrap(), it.next().unwrap())
        })
        .collect();
    grid.wavelengths()
        .iter()
        .map(|&nm| {
            rows.iter()
                .find(|r| (r.0 - nm).abs() < 1e-9)
                .unwrap_or_else(|| panic!("no sample at {nm}"))
                .1
        })
        .collect()
}

fn check(obs: &Observer, illum: &[f64], xyz: [f64; 3], xy: Option<[f64; 2]>, what: &str) {
    let w = obs.illuminant_white(illum);
    assert!((w.y - 100.0).abs() < 1e-12);
    assert!(
        (w.x - xyz[0]).abs() < 0.006,
        "{what}: X = {} vs CIE 15 {}",
        w.x,
        xyz[0]
    );
    assert!(
        (w.z - xyz[2]).abs() < 0.006,
        "{what}: Z = {} vs CIE 15 {}",
        w.z,
        xyz[2]
    );
    if let Some(xy) = xy {
        let c = xyz_to_xy(w);
        assert!(
            (c[0] - xy[0]).abs() < 6e-6 && (c[1] - xy[1]).abs() < 6e-6,
            "{what}: xy = {c:?} vs CIE 15 {xy:?}"
        );
    }
}

#[test]
fn d65_and_a_white_points_match_cie_15_table_t3() {
    let grid: Grid = "380:780:5".parse().unwrap();
    let d65 = bundled_5nm(include_str!("../../../spectra/illuminants/D65.csv"), &grid);
    let a = bundled_5nm(include_str!("../../../spectra/illuminants/A.csv"), &grid);
    let o2 = Observer::cie1931_2(&grid);
    let o10 = Observer::cie1964_10(&grid);
    check(
        &o2,
        &d65,
        [95.04, 100.0, 108.88],
        Some([0.31272, 0.32903]),
        "D65 2°",
    );
    check(
        &o2,
        &a,
        [109.85, 100.0, 35.58],
        Some([0.44757, 0.40745]),
        "A 2°",
    );
    // For 10° only XYZ is checked: the published 10° chromaticities (D65 0.31382, 0.33100)
    // are not those of the published 5 nm XYZ (94.81, 100, 107.32 gives x = 0.313805), so
    // they come from another computation (1 nm) and cannot be matched to 6e-6 at 5 nm.
    check(&o10, &d65, [94.81, 100.0, 107.32], None, "D65 10°");
    check(&o10, &a, [111.14, 100.0, 35.20], None, "A 10°");
}

#[test]
fn d65_white_is_within_0_01_of_the_common_95_047_108_883() {
    // 95.047 / 108.883 (the value the brief quotes, e.g. colour-science's sRGB white scaled)
    // are from ASTM E308 weighting tables, which fold a bandpass correction into the weights;
    // plain 5 nm summation, as here and in CIE 15, differs from them by a few thousandths.
    let grid: Grid = "380:780:5".parse().unwrap();
    let d65 = bundled_5nm(include_str!("../../../spectra/illuminants/D65.csv"), &grid);
    let w = Observer::cie1931_2(&grid).illuminant_white(&d65);
    assert!(
        (w.x - 95.047).abs() < 0.01 && (w.z - 108.883).abs() < 0.01,
        "{w:?}"
    );
}

#[test]
fn light_to_xyz_of_equal_energy_is_y_100_at_one_third() {
    let grid = Grid::default();
    let obs = Observer::cie1931_2(&grid);
    let e = vec![1.0; grid.len()];
    let xyz = obs.light_to_xyz(&e);
    assert!((xyz.y - 100.0).abs() < 1e-12);
    // Σx̄ = Σȳ = Σz̄ for the CIE 1931 tables only at 1 nm over the full range; on 400-700 nm
    // at 5 nm the equal-energy chromaticity is still within 0.005 of 1/3.
    let c = xyz_to_xy(xyz);
    assert!(
        (c[0] - 1.0 / 3.0).abs() < 0.005 && (c[1] - 1.0 / 3.0).abs() < 0.005,
        "{c:?}"
    );
}
