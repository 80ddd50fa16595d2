//! Chromatic adaptation transforms of the von Kries type: XYZ is taken to a cone-like
//! response space by a fixed matrix, scaled channel by channel by the ratio of the two whites'
//! responses, and brought back (CIE 160:2004 §2; M. D. Fairchild, *Color Appearance Models*,
//! 3rd ed., ch. 9). The response matrices are published constants; the matrix between any two
//! whites is computed from them.

use crate::Xyz;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// Which cone-response (sharpened or physiological) space the adaptation scales in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Cat {
    /// Bradford (K. M. Lam, PhD thesis, University of Bradford, 1985; linearised form as in
    /// CIE 159:2004 / ICC.1 Annex E): the common default for ICC profile connection.
    Bradford,
    /// CAT02, the transform of CIECAM02 (CIE 159:2004, eq. 7).
    Cat02,
    /// von Kries with the Hunt-Pointer-Estevez cone fundamentals normalised to equal-energy
    /// (Fairchild 2013, eq. 9.4; the `Von Kries` transform of colour-science).
    VonKries,
}

impl Cat {
    /// The XYZ-to-response matrix M_A of this transform, as published.
    pub fn response_matrix(self) -> Matrix3<f64> {
        match self {
            // Lam 1985; CIE 159:2004.
            Cat::Bradford => Matrix3::new(
                0.8951, 0.2664, -0.1614, //
                -0.7502, 1.7135, 0.0367, //
                0.0389, -0.0685, 1.0296,
            ),
            // CIE 159:2004 (CIECAM02), M_CAT02.
            Cat::Cat02 => Matrix3::new(
                0.7328, 0.4296, -0.1624, //
                -0.7036, 1.6975, 0.0061, //
                0.0030, 0.0136, 0.9834,
            ),
            // Hunt-Pointer-Estevez, equal-energy normalised (Fairchild 2013, eq. 9.4).
            Cat::VonKries => Matrix3::new(
                0.40024, 0.70760, -0.08081, //
                -0.22630, 1.16532, 0.04570, //
                0.0, 0.0, 0.91822,
            ),
        }
    }

    /// The transform called `name`: `bradford`, `cat02` or `von-kries` (case-insensitive,
    /// `_` or space for `-`).
    pub fn by_name(name: &str) -> Option<Cat> {
        match name.to_ascii_lowercase().replace(['_', ' '], "-").as_str() {
            "bradford" => Some(Cat::Bradford),
            "cat02" => Some(Cat::Cat02),
            "von-kries" | "vonkries" => Some(Cat::VonKries),
            _ => None,
        }
    }
}

/// The 3x3 matrix that takes XYZ seen under `from_white` to the corresponding colour under
/// `to_white`: M_A⁻¹ · diag(M_A·to / M_A·from) · M_A (CIE 160:2004 eq. 2.1 form). The whites
/// may have any common scale; only their ratio per channel matters.
///
/// ```
/// use sharp_colour::{cat_matrix, xy_to_xyz, Cat};
/// let d65 = xy_to_xyz([0.3127, 0.3290], 1.0);
/// let a = xy_to_xyz([0.44757, 0.40745], 1.0);
/// let m = cat_matrix(Cat::Bradford, d65, a);
/// let w = m * nalgebra::Vector3::new(d65.x, d65.y, d65.z);
/// assert!((w[0] - a.x).abs() < 1e-12 && (w[2] - a.z).abs() < 1e-12);
/// ```
pub fn cat_matrix(cat: Cat, from_white: Xyz, to_white: Xyz) -> Matrix3<f64> {
    let m = cat.response_matrix();
    // The published matrices are all well conditioned (det > 0.3), so the inverse exists.
    let m_inv = m
        .try_inverse()
        .expect("published CAT matrices are invertible");
    let from = m * Vector3::from(from_white);
    let to = m * Vector3::from(to_white);
    let gain = Matrix3::from_diagonal(&to.component_div(&from));
    m_inv * gain * m
}

/// `xyz` seen under `from_white`, adapted to `to_white` with transform `cat`.
///
/// ```
/// use sharp_colour::{adapt, xy_to_xyz, Cat, Xyz};
/// let d65 = xy_to_xyz([0.3127, 0.3290], 1.0);
/// let same = adapt(Xyz::new(0.2, 0.3, 0.4), d65, d65, Cat::Cat02);
/// assert!((same.y - 0.3).abs() < 1e-14);
/// ```
pub fn adapt(xyz: Xyz, from_white: Xyz, to_white: Xyz, cat: Cat) -> Xyz {
    Xyz::from(cat_matrix(cat, from_white, to_white) * Vector3::from(xyz))
}
