//! CIE 1976 L*a*b* (CIELAB), CIE 15:2004 §8.2.1, with the exact rational constants of the
//! standard's (6/29)^3 threshold so that the forward and inverse maps are continuous and
//! invert each other exactly.

use crate::Xyz;
use serde::{Deserialize, Serialize};

/// CIELAB coordinates L*, a*, b* (CIE 15:2004 §8.2.1).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Lab {
    /// Lightness L* (0 for black, 100 for the reference white).
    pub l: f64,
    /// Red-green opponent coordinate a*.
    pub a: f64,
    /// Yellow-blue opponent coordinate b*.
    pub b: f64,
}

impl Lab {
    /// Coordinates from their three components.
    pub const fn new(l: f64, a: f64, b: f64) -> Self {
        Lab { l, a, b }
    }

    /// The values as an array `[L*, a*, b*]`.
    pub fn to_array(self) -> [f64; 3] {
        [self.l, self.a, self.b]
    }

    /// Chroma C*ab = sqrt(a*² + b*²) (CIE 15:2004 eq. 8.9).
    pub fn chroma(self) -> f64 {
        self.a.hypot(self.b)
    }
}

/// (6/29)^3: below this relative luminance CIELAB uses its linear segment (CIE 15:2004 eq. 8.3).
const EPSILON: f64 = 216.0 / 24389.0;
/// (29/3)^3: slope of the linear segment of L* against Y/Yn.
const KAPPA: f64 = 24389.0 / 27.0;

fn f(t: f64) -> f64 {
    if t > EPSILON {
        t.cbrt()
    } else {
        (KAPPA * t + 16.0) / 116.0
    }
}

fn f_inverse(v: f64) -> f64 {
    let t = v * v * v;
    if t > EPSILON {
        t
    } else {
        (116.0 * v - 16.0) / KAPPA
    }
}

/// XYZ to CIELAB relative to the reference `white` (CIE 15:2004 eqs. 8.1-8.4). XYZ and white
/// must share their scale (both Y = 100 or both Y = 1). A white with a zero component has no
/// CIELAB and gives non-finite values; callers with user data check the white first.
///
/// ```
/// use sharp_colour::{xyz_to_lab, Xyz};
/// let white = Xyz::new(95.047, 100.0, 108.883);
/// let lab = xyz_to_lab(white, white);
/// assert!((lab.l - 100.0).abs() < 1e-12 && lab.a.abs() < 1e-12 && lab.b.abs() < 1e-12);
/// // Y/Yn = (66/116)^3 is exactly L* = 50.
/// let grey = white.scale((66.0f64 / 116.0).powi(3));
/// assert!((xyz_to_lab(grey, white).l - 50.0).abs() < 1e-12);
/// ```
pub fn xyz_to_lab(xyz: Xyz, white: Xyz) -> Lab {
    let fx = f(xyz.x / white.x);
    let fy = f(xyz.y / white.y);
    let fz = f(xyz.z / white.z);
    Lab {
        l: 116.0 * fy - 16.0,
        a: 500.0 * (fx - fy),
        b: 200.0 * (fy - fz),
    }
}

/// CIELAB to XYZ relative to the reference `white` (the inverse of [`xyz_to_lab`],
/// CIE 15:2004 §8.2.1 note).
///
/// ```
/// use sharp_colour::{lab_to_xyz, xyz_to_lab, Xyz};
/// let white = Xyz::new(95.047, 100.0, 108.883);
/// let c = Xyz::new(20.0, 30.0, 40.0);
/// let back = lab_to_xyz(xyz_to_lab(c, white), white);
/// assert!((back.x - c.x).abs() < 1e-12 && (back.y - c.y).abs() < 1e-12);
/// ```
pub fn lab_to_xyz(lab: Lab, white: Xyz) -> Xyz {
    let fy = (lab.l + 16.0) / 116.0;
    let fx = fy + lab.a / 500.0;
    let fz = fy - lab.b / 200.0;
    Xyz {
        x: white.x * f_inverse(fx),
        y: white.y * f_inverse(fy),
        z: white.z * f_inverse(fz),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::xy_to_xyz;

    fn close(a: Lab, b: [f64; 3], tol: f64) {
        let d = [a.l - b[0], a.a - b[1], a.b - b[2]];
        assert!(d.iter().all(|v| v.abs() < tol), "{a:?} vs {b:?}");
    }

    #[test]
    fn matches_colour_science_xyz_to_lab() {
        // colour.XYZ_to_Lab(XYZ, illuminant=xy) with colour-science 0.4.7 (XYZ on the Y = 1
        // scale, white from xy with Y = 1), printed with repr() and pasted here.
        let d65 = xy_to_xyz([0.3127, 0.3290], 1.0);
        let a = xy_to_xyz([0.44757, 0.40745], 1.0);
        let cases = [
            (
                [0.2, 0.3, 0.4],
                d65,
                [61.65422220953167, -37.31986864758225, -9.343090335101522],
            ),
            (
                [0.9, 0.05, 0.01],
                d65,
                [26.73476538422849, 306.7894042577286, 31.8000173741629],
            ),
            // Every component below (6/29)^3: the linear segment.
            (
                [0.001, 0.002, 0.0005],
                d65,
                [1.8065925925925939, -3.6905624844543876, 2.3997896445147324],
            ),
            (
                [0.5, 0.5, 0.5],
                d65,
                [76.06926101415557, 6.779030762982419, 4.450609201056954],
            ),
            (
                [0.2, 0.3, 0.4],
                a,
                [61.65422220953167, -51.32651886459777, -74.06970355361995],
            ),
        ];
        for (xyz, white, want) in cases {
            close(xyz_to_lab(Xyz::from(xyz), white), want, 1e-10);
        }
    }

    #[test]
    fn the_two_segments_meet_at_the_threshold() {
        let below = f(EPSILON);
        let above = EPSILON.cbrt();
        assert!((below - above).abs() < 1e-15);
    }
}
