//! The Jakob-Hanika spectrum model: a reflectance `s(c0 t^2 + c1 t + c2)` with the sigmoid
//! `s(x) = 1/2 + x / (2 sqrt(1 + x^2))`, which is smooth, bounded in (0, 1) and reaches every
//! colour of sRGB (Jakob & Hanika, "A Low-Dimensional Function Space for Efficient Spectral
//! Upsampling", Computer Graphics Forum 38(2), 2019).
//!
//! `t` is the wavelength normalised to [0, 1] over [`LAMBDA_MIN_NM`, `LAMBDA_MAX_NM`], which
//! keeps the three coefficients of similar magnitude for the solver.

/// Shortest wavelength of the normalised domain (nm).
pub const LAMBDA_MIN_NM: f64 = 380.0;
/// Longest wavelength of the normalised domain (nm).
pub const LAMBDA_MAX_NM: f64 = 780.0;

/// The sigmoid `1/2 + x / (2 sqrt(1 + x^2))` (infinite x gives 0 or 1).
pub fn sigmoid(x: f64) -> f64 {
    if x.is_infinite() {
        return if x > 0.0 { 1.0 } else { 0.0 };
    }
    0.5 + x / (2.0 * (1.0 + x * x).sqrt())
}

/// Three polynomial coefficients (in normalised wavelength) of one reflectance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SigmoidPolynomial {
    /// Quadratic, linear and constant coefficients.
    pub c: [f64; 3],
}

impl SigmoidPolynomial {
    /// Reflectance at `lambda_nm` (any wavelength; the polynomial extends smoothly).
    pub fn reflectance(&self, lambda_nm: f64) -> f64 {
        let t = (lambda_nm - LAMBDA_MIN_NM) / (LAMBDA_MAX_NM - LAMBDA_MIN_NM);
        sigmoid((self.c[0] * t + self.c[1]) * t + self.c[2])
    }

    /// Reflectance sampled at each wavelength.
    pub fn sample(&self, wavelengths_nm: &[f64]) -> Vec<f64> {
        wavelengths_nm
            .iter()
            .map(|&l| self.reflectance(l))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sigmoid_is_bounded_and_centred() {
        assert_eq!(sigmoid(0.0), 0.5);
        assert!((sigmoid(1.0) - (0.5 + 1.0 / (2.0 * 2f64.sqrt()))).abs() < 1e-15);
        assert!(sigmoid(1e6) < 1.0 && sigmoid(1e6) > 0.999_999);
        assert!(sigmoid(-1e6) > 0.0 && sigmoid(-1e6) < 1e-6);
        assert_eq!(sigmoid(f64::INFINITY), 1.0);
    }
}
