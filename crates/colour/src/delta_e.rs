//! Colour differences in CIELAB: CIE76 (Euclidean, CIE 15:2004 eq. 8.11) and CIEDE2000
//! (CIE 142-2001, implemented as in G. Sharma, W. Wu, E. N. Dalal, "The CIEDE2000
//! color-difference formula: implementation notes, supplementary test data, and mathematical
//! observations", Color Res. Appl. 30(1), 21-30, 2005).

use crate::Lab;

/// CIE76 colour difference ΔE*ab: the Euclidean distance in CIELAB (CIE 15:2004 eq. 8.11).
///
/// ```
/// use sharp_colour::{delta_e_76, Lab};
/// assert_eq!(delta_e_76(Lab::new(50.0, 0.0, 0.0), Lab::new(50.0, 3.0, 4.0)), 5.0);
/// ```
pub fn delta_e_76(a: Lab, b: Lab) -> f64 {
    ((a.l - b.l).powi(2) + (a.a - b.a).powi(2) + (a.b - b.b).powi(2)).sqrt()
}

/// CIEDE2000 colour difference ΔE00 with the reference parametric factors kL = kC = kH = 1
/// (CIE 142-2001). Symmetric in its arguments; follows Sharma et al. 2005 eqs. (1)-(21),
/// including their hue-angle conventions (h = 0 when a' = b' = 0; the mean hue of a pair
/// whose chroma product is zero is the plain sum).
///
/// ```
/// use sharp_colour::{delta_e_2000, Lab};
/// // Sharma et al. 2005, Table 1, pair 1.
/// let d = delta_e_2000(Lab::new(50.0, 2.6772, -79.7751), Lab::new(50.0, 0.0, -82.7485));
/// assert!((d - 2.0425).abs() < 1e-4);
/// ```
pub fn delta_e_2000(a: Lab, b: Lab) -> f64 {
    delta_e_2000_parametric(a, b, 1.0, 1.0, 1.0)
}

/// CIEDE2000 with explicit parametric factors kL, kC, kH (CIE 142-2001 §3; all 1 under the
/// reference conditions, kL = 2 is common for textiles).
pub fn delta_e_2000_parametric(a: Lab, b: Lab, k_l: f64, k_c: f64, k_h: f64) -> f64 {
    use std::f64::consts::PI;
    let deg = PI / 180.0;
    let pow7_25 = 25f64.powi(7);

    // (2)-(6): rescale a* so that neutral colours get a hue metric closer to visual data.
    let c1 = a.a.hypot(a.b);
    let c2 = b.a.hypot(b.b);
    let c_mean = 0.5 * (c1 + c2);
    let c_mean7 = c_mean.powi(7);
    let g = 0.5 * (1.0 - (c_mean7 / (c_mean7 + pow7_25)).sqrt());
    let a1p = (1.0 + g) * a.a;
    let a2p = (1.0 + g) * b.a;
    let c1p = a1p.hypot(a.b);
    let c2p = a2p.hypot(b.b);
    let hue = |bb: f64, ap: f64| {
        if bb == 0.0 && ap == 0.0 {
            0.0
        } else {
            let h = bb.atan2(ap).to_degrees();
            if h < 0.0 { h + 360.0 } else { h }
        }
    };
    let h1p = hue(a.b, a1p);
    let h2p = hue(b.b, a2p);

    // (8)-(10): differences; the hue difference takes the short way round the circle.
    let dl = b.l - a.l;
    let dc = c2p - c1p;
    let cc = c1p * c2p;
    let dh_angle = if cc == 0.0 {
        0.0
    } else {
        let d = h2p - h1p;
        if d > 180.0 {
            d - 360.0
        } else if d < -180.0 {
            d + 360.0
        } else {
            d
        }
    };
    let dh = 2.0 * cc.sqrt() * (0.5 * dh_angle * deg).sin();

    // (12)-(14): means; the mean hue also goes the short way round.
    let l_mean = 0.5 * (a.l + b.l);
    let cp_mean = 0.5 * (c1p + c2p);
    let hp_mean = if cc == 0.0 {
        h1p + h2p
    } else if (h1p - h2p).abs() <= 180.0 {
        0.5 * (h1p + h2p)
    } else if h1p + h2p < 360.0 {
        0.5 * (h1p + h2p + 360.0)
    } else {
        0.5 * (h1p + h2p - 360.0)
    };

    // (15)-(21): weighting functions and the rotation term for the blue region.
    let t = 1.0 - 0.17 * ((hp_mean - 30.0) * deg).cos()
        + 0.24 * ((2.0 * hp_mean) * deg).cos()
        + 0.32 * ((3.0 * hp_mean + 6.0) * deg).cos()
        - 0.20 * ((4.0 * hp_mean - 63.0) * deg).cos();
    let d_theta = 30.0 * (-((hp_mean - 275.0) / 25.0).powi(2)).exp();
    let cp_mean7 = cp_mean.powi(7);
    let r_c = 2.0 * (cp_mean7 / (cp_mean7 + pow7_25)).sqrt();
    let l50 = (l_mean - 50.0).powi(2);
    let s_l = 1.0 + 0.015 * l50 / (20.0 + l50).sqrt();
    let s_c = 1.0 + 0.045 * cp_mean;
    let s_h = 1.0 + 0.015 * cp_mean * t;
    let r_t = -(2.0 * d_theta * deg).sin() * r_c;

    let tl = dl / (k_l * s_l);
    let tc = dc / (k_c * s_c);
    let th = dh / (k_h * s_h);
    (tl * tl + tc * tc + th * th + r_t * tc * th).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_colours_have_zero_difference() {
        let c = Lab::new(40.0, 20.0, -30.0);
        assert_eq!(delta_e_2000(c, c), 0.0);
        assert_eq!(delta_e_76(c, c), 0.0);
    }

    #[test]
    fn a_pure_lightness_step_is_weighted_by_s_l() {
        // At L' mean = 50, S_L = 1, so ΔE00 is the lightness step itself.
        let d = delta_e_2000(Lab::new(49.0, 0.0, 0.0), Lab::new(51.0, 0.0, 0.0));
        assert!((d - 2.0).abs() < 1e-12);
    }
}
