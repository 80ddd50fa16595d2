//! Colorimetry for sharp: CIE observers, spectrum to XYZ, xyY, CIELAB, colour differences
//! (CIEDE2000, CIE76), chromatic adaptation (Bradford, CAT02, von Kries), linear RGB spaces
//! (sRGB, Rec. 2020, ACEScg) with matrices derived from their primaries, the sRGB transfer
//! function, and the RGB convention shared by sharp's RGB baselines.
//!
//! Names follow colour-science: a conversion is named by its endpoints (`xyz_to_lab`,
//! `delta_e_2000`). Every formula cites its standard; the tests compare with colour-science
//! 0.4.7 and with the published CIEDE2000 test data of Sharma et al. (2005).
//!
//! ```
//! use sharp_colour::{delta_e_2000, xyz_to_lab, Xyz};
//! let white = Xyz::new(95.047, 100.0, 108.883);
//! let a = xyz_to_lab(Xyz::new(41.24, 21.26, 1.93), white); // sRGB red
//! let b = xyz_to_lab(Xyz::new(40.0, 21.0, 2.0), white);
//! assert!(a.l > 53.0 && a.a > 80.0);
//! assert!(delta_e_2000(a, b) > 0.0 && delta_e_2000(a, b) < 2.0);
//! ```

pub mod adaptation;
pub mod delta_e;
pub mod lab;
pub mod observer;
pub mod renderer_rgb;
pub mod rgb_space;
pub mod spectrum_colour;
pub mod transfer;
pub mod xyz;

pub use adaptation::{Cat, adapt, cat_matrix};
pub use delta_e::{delta_e_76, delta_e_2000, delta_e_2000_parametric};
pub use lab::{Lab, lab_to_xyz, xyz_to_lab};
pub use observer::{OBSERVER_NAMES, Observer, UnknownObserver};
pub use renderer_rgb::{RendererRgb, albedo_rgb, emission_rgb, signal_rgb};
pub use rgb_space::RgbSpace;
pub use spectrum_colour::{
    SpectrumColour, SpectrumColourError, light_colours, reflectance_colours,
};
pub use transfer::{srgb_decode, srgb_encode};
pub use xyz::{BLACK_CHROMATICITY, Xyy, Xyz, xy_to_xyz, xyy_to_xyz, xyz_to_xy, xyz_to_xyy};

/// CIE D65 from the bundled library on `grid` (constant extension beyond its 300-780 nm table).
fn bundled_d65(grid: &sharp_spectra::Grid) -> Vec<f64> {
    // Embedded data, tested by sharp-spectra: failing here is a broken build, not user input.
    sharp_spectra::library::illuminant("D65", grid)
        .expect("bundled D65 is readable")
        .values
}
