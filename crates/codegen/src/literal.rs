//! Float literals that both WGSL and GLSL parse to exactly the f32 the renderer would compute
//! with: 9 significant digits always round-trip an f32, and the exponent form never hits the
//! 1e38 overflow or a locale-dependent separator.

use crate::CodegenError;

/// Formats `value` as an f32 literal valid in WGSL and GLSL (`-1.23456791e-2`).
///
/// The value is first rounded to f32 (what the shader stores), subnormals are flushed to zero
/// (GPUs may flush them anyway, and flushing here keeps the output identical everywhere) and
/// `-0` is written as `0`. `what` names the constant in the error for a value that is NaN,
/// infinite, or too large for f32.
pub fn f32_literal(value: f64, what: &str) -> Result<String, CodegenError> {
    if !value.is_finite() {
        return Err(CodegenError::NonFinite {
            what: what.to_string(),
            value,
        });
    }
    let v = value as f32;
    if !v.is_finite() {
        return Err(CodegenError::OutOfF32Range {
            what: what.to_string(),
            value,
        });
    }
    let v = if v.abs() < f32::MIN_POSITIVE {
        0.0f32
    } else {
        v
    };
    Ok(format!("{v:.8e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals_round_trip_f32_exactly() {
        // A spread of magnitudes and signs, including values whose shortest f32 representation
        // needs all 9 digits.
        let mut x = 1.000_000_1f64;
        for i in 0..2000 {
            let v = if i % 2 == 0 { x } else { -x / 3.0 };
            let s = f32_literal(v, "t").unwrap();
            let back: f32 = s.parse().unwrap();
            assert_eq!(back, v as f32, "{v} -> {s}");
            x *= 1.037;
            if x > 1e30 {
                x = 1e-30;
            }
        }
        assert_eq!(f32_literal(0.1, "t").unwrap(), "1.00000001e-1");
    }

    #[test]
    fn zero_and_negative_zero_and_subnormals() {
        assert_eq!(f32_literal(0.0, "t").unwrap(), "0.00000000e0");
        assert_eq!(f32_literal(-0.0, "t").unwrap(), "0.00000000e0");
        assert_eq!(f32_literal(1e-40, "t").unwrap(), "0.00000000e0");
    }

    #[test]
    fn non_finite_and_overflow_are_errors() {
        assert!(matches!(
            f32_literal(f64::NAN, "M[0][1]"),
            Err(CodegenError::NonFinite { .. })
        ));
        assert!(matches!(
            f32_literal(f64::INFINITY, "x"),
            Err(CodegenError::NonFinite { .. })
        ));
        let e = f32_literal(1e39, "M[2][3]").unwrap_err();
        assert!(e.to_string().contains("M[2][3]"), "{e}");
    }
}
