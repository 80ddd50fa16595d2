//! Property tests: CIELAB round trip and CIEDE2000 symmetry over wide random inputs.

use proptest::prelude::*;
use sharp_colour::{Lab, Xyz, delta_e_76, delta_e_2000, lab_to_xyz, xyz_to_lab};

fn white() -> impl Strategy<Value = Xyz> {
    (50.0..150.0f64, 50.0..150.0f64, 20.0..150.0f64).prop_map(|(x, y, z)| Xyz::new(x, y, z))
}

proptest! {
    #[test]
    fn xyz_lab_xyz_round_trip(x in 0.0..200.0f64, y in 0.0..200.0f64, z in 0.0..200.0f64, w in white()) {
        let c = Xyz::new(x, y, z);
        let back = lab_to_xyz(xyz_to_lab(c, w), w);
        prop_assert!((back.x - x).abs() < 1e-9 * (1.0 + x));
        prop_assert!((back.y - y).abs() < 1e-9 * (1.0 + y));
        prop_assert!((back.z - z).abs() < 1e-9 * (1.0 + z));
    }

    #[test]
    fn lab_xyz_lab_round_trip(l in 0.0..100.0f64, a in -150.0..150.0f64, b in -150.0..150.0f64, w in white()) {
        let c = Lab::new(l, a, b);
        let back = xyz_to_lab(lab_to_xyz(c, w), w);
        prop_assert!((back.l - l).abs() < 1e-9 && (back.a - a).abs() < 1e-9 && (back.b - b).abs() < 1e-9);
    }

    #[test]
    fn delta_e_2000_is_symmetric_and_non_negative(
        l1 in 0.0..100.0f64, a1 in -128.0..128.0f64, b1 in -128.0..128.0f64,
        l2 in 0.0..100.0f64, a2 in -128.0..128.0f64, b2 in -128.0..128.0f64,
    ) {
        let p = Lab::new(l1, a1, b1);
        let q = Lab::new(l2, a2, b2);
        let d = delta_e_2000(p, q);
        prop_assert!(d.is_finite() && d >= 0.0);
        prop_assert!((d - delta_e_2000(q, p)).abs() < 1e-10);
        prop_assert!((delta_e_76(p, q) - delta_e_76(q, p)).abs() < 1e-12);
    }

    #[test]
    fn delta_e_2000_symmetric_on_the_neutral_axis_and_hue_seams(
        l1 in 0.0..100.0f64, l2 in 0.0..100.0f64, c in 0.0..1e-3f64, s in prop::bool::ANY,
    ) {
        // Near-neutral pairs and pairs either side of the a* axis exercise the branches
        // where h' wraps or the chroma product vanishes.
        let p = Lab::new(l1, if s { c } else { -c }, 1e-4);
        let q = Lab::new(l2, 0.0, -1e-4);
        let d = delta_e_2000(p, q);
        prop_assert!(d.is_finite());
        prop_assert!((d - delta_e_2000(q, p)).abs() < 1e-10);
    }
}
