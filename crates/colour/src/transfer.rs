//! The sRGB transfer functions of IEC 61966-2-1:1999 (§5.2 encoding, §5.3 decoding).

/// Linear value to sRGB-encoded value (IEC 61966-2-1 inverse EOTF: 12.92·L below 0.0031308,
/// 1.055·L^(1/2.4) − 0.055 above). Values below the threshold, negatives included, use the
/// linear segment (as colour-science's `eotf_inverse_sRGB` does), so out-of-gamut negatives
/// stay finite and monotone.
///
/// ```
/// use sharp_colour::{srgb_decode, srgb_encode};
/// assert_eq!(srgb_encode(0.0), 0.0);
/// assert!((srgb_encode(1.0) - 1.0).abs() < 1e-15);
/// assert!((srgb_encode(0.18) - 0.461356).abs() < 1e-6);
/// assert!((srgb_decode(srgb_encode(0.5)) - 0.5).abs() < 1e-15);
/// ```
pub fn srgb_encode(linear: f64) -> f64 {
    if linear <= 0.0031308 {
        12.92 * linear
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    }
}

/// sRGB-encoded value to linear (IEC 61966-2-1 EOTF: V/12.92 up to 0.04045,
/// ((V + 0.055)/1.055)^2.4 above). Negatives use the linear segment.
pub fn srgb_decode(encoded: f64) -> f64 {
    if encoded <= 0.04045 {
        encoded / 12.92
    } else {
        ((encoded + 0.055) / 1.055).powf(2.4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_colour_science_eotf_inverse_srgb() {
        // colour.models.eotf_inverse_sRGB / eotf_sRGB, colour-science 0.4.7.
        let cases = [
            (0.001, 0.01292),
            (0.18, 0.46135612950044164),
            (0.5, 0.7353569830524495),
        ];
        for (l, v) in cases {
            assert!((srgb_encode(l) - v).abs() < 1e-12, "{l}");
            assert!((srgb_decode(v) - l).abs() < 1e-12, "{v}");
        }
    }

    #[test]
    fn the_segments_nearly_meet() {
        // IEC 61966-2-1 rounds its constants; the published curve has a 1e-8 step at the knee.
        let a = 12.92 * 0.0031308;
        let b = 1.055 * 0.0031308f64.powf(1.0 / 2.4) - 0.055;
        assert!((a - b).abs() < 1e-7);
    }
}
