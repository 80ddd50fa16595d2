//! CIE 1931 tristimulus values and chromaticity (CIE 15:2004, sections 7.1-7.3).

use serde::{Deserialize, Serialize};

/// CIE XYZ tristimulus values (CIE 15:2004 §7.1). The scale is the caller's: the colorimetry
/// functions of this crate use Y = 100 for the white, the renderer conventions Y = 1.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Xyz {
    /// X tristimulus value.
    pub x: f64,
    /// Y tristimulus value (luminance factor when the white has Y = 100).
    pub y: f64,
    /// Z tristimulus value.
    pub z: f64,
}

/// CIE xyY: chromaticity coordinates x, y and the luminance Y (CIE 15:2004 §7.3).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Xyy {
    /// Chromaticity x = X / (X + Y + Z).
    pub x: f64,
    /// Chromaticity y = Y / (X + Y + Z).
    pub y: f64,
    /// Luminance Y, unchanged from XYZ.
    pub big_y: f64,
}

/// Chromaticity given to a colour with X + Y + Z = 0 (black), whose chromaticity is undefined:
/// the CIE 15:2004 D65 point, as colour-science does, so that no NaN leaves this crate.
pub const BLACK_CHROMATICITY: [f64; 2] = [0.3127, 0.3290];

impl Xyz {
    /// Tristimulus values from their three components.
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Xyz { x, y, z }
    }

    /// The values as an array `[X, Y, Z]`.
    pub fn to_array(self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }

    /// All three values multiplied by `k`.
    pub fn scale(self, k: f64) -> Xyz {
        Xyz::new(self.x * k, self.y * k, self.z * k)
    }

    /// True when every component is finite.
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
}

impl From<[f64; 3]> for Xyz {
    fn from(v: [f64; 3]) -> Self {
        Xyz::new(v[0], v[1], v[2])
    }
}

impl From<Xyz> for nalgebra::Vector3<f64> {
    fn from(v: Xyz) -> Self {
        nalgebra::Vector3::new(v.x, v.y, v.z)
    }
}

impl From<nalgebra::Vector3<f64>> for Xyz {
    fn from(v: nalgebra::Vector3<f64>) -> Self {
        Xyz::new(v[0], v[1], v[2])
    }
}

/// XYZ to xyY (CIE 15:2004 eq. 7.3). Black (X + Y + Z = 0) gets [`BLACK_CHROMATICITY`].
///
/// ```
/// use sharp_colour::{xyz_to_xyy, Xyz};
/// let v = xyz_to_xyy(Xyz::new(95.047, 100.0, 108.883));
/// assert!((v.x - 0.312727).abs() < 1e-6 && (v.y - 0.329023).abs() < 1e-6);
/// assert_eq!(v.big_y, 100.0);
/// ```
pub fn xyz_to_xyy(xyz: Xyz) -> Xyy {
    let [x, y] = xyz_to_xy(xyz);
    Xyy { x, y, big_y: xyz.y }
}

/// XYZ to chromaticity `[x, y]` (CIE 15:2004 eq. 7.3). Black gets [`BLACK_CHROMATICITY`].
pub fn xyz_to_xy(xyz: Xyz) -> [f64; 2] {
    let sum = xyz.x + xyz.y + xyz.z;
    if sum == 0.0 {
        BLACK_CHROMATICITY
    } else {
        [xyz.x / sum, xyz.y / sum]
    }
}

/// xyY to XYZ (inverse of CIE 15:2004 eq. 7.3). A chromaticity with y = 0 carries no
/// luminance information, so it maps to black rather than to infinities.
///
/// ```
/// use sharp_colour::{xyy_to_xyz, xyz_to_xyy, Xyz};
/// let c = Xyz::new(20.0, 30.0, 40.0);
/// let back = xyy_to_xyz(xyz_to_xyy(c));
/// assert!((back.x - 20.0).abs() < 1e-12 && (back.z - 40.0).abs() < 1e-12);
/// ```
pub fn xyy_to_xyz(xyy: Xyy) -> Xyz {
    if xyy.y == 0.0 {
        return Xyz::new(0.0, 0.0, 0.0);
    }
    let k = xyy.big_y / xyy.y;
    Xyz::new(xyy.x * k, xyy.big_y, (1.0 - xyy.x - xyy.y) * k)
}

/// The XYZ of chromaticity `[x, y]` at luminance `big_y` (a white point from its xy).
pub fn xy_to_xyz(xy: [f64; 2], big_y: f64) -> Xyz {
    xyy_to_xyz(Xyy {
        x: xy[0],
        y: xy[1],
        big_y,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn black_has_the_d65_chromaticity_not_nan() {
        assert_eq!(xyz_to_xy(Xyz::new(0.0, 0.0, 0.0)), BLACK_CHROMATICITY);
    }

    #[test]
    fn equal_energy_is_one_third() {
        let [x, y] = xyz_to_xy(Xyz::new(1.0, 1.0, 1.0));
        assert!((x - 1.0 / 3.0).abs() < 1e-15 && (y - 1.0 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn xy_to_xyz_matches_colour_science() {
        // colour.xy_to_XYZ([0.3127, 0.3290]) with colour-science 0.4.7.
        let w = xy_to_xyz([0.3127, 0.3290], 1.0);
        assert!((w.x - 0.9504559270516716).abs() < 1e-15);
        assert!((w.z - 1.0890577507598784).abs() < 1e-15);
    }
}
