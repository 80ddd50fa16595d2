//! Thin-film interference (Airy summation of the multiply reflected waves in a film between
//! two media): the reflectance of a soap film or oil slick, by wavelength, thickness and angle.
//! Born & Wolf, Principles of Optics, section 7.6.1.

/// A film of index `film_ior` and thickness `thickness_nm` between air (index 1) and a
/// substrate of index `substrate_ior`: unpolarised reflectance at `wavelength_nm` for light
/// arriving at `cos_incidence` (cosine of the angle to the normal, in air).
pub fn airy_reflectance(
    wavelength_nm: f32,
    thickness_nm: f32,
    cos_incidence: f32,
    film_ior: f32,
    substrate_ior: f32,
) -> f32 {
    let n0 = 1.0f32;
    let (n1, n2) = (film_ior, substrate_ior);
    let c0 = cos_incidence.clamp(0.0, 1.0);
    let s0 = (1.0 - c0 * c0).max(0.0).sqrt();
    let c1 = (1.0 - (n0 * s0 / n1).powi(2)).max(0.0).sqrt();
    let s2 = n0 * s0 / n2;
    if s2 >= 1.0 {
        // Total internal reflection at the film's lower face.
        return 1.0;
    }
    let c2 = (1.0 - s2 * s2).sqrt();
    // Fresnel amplitude coefficients (s and p) at the two interfaces.
    let r01s = (n0 * c0 - n1 * c1) / (n0 * c0 + n1 * c1);
    let r12s = (n1 * c1 - n2 * c2) / (n1 * c1 + n2 * c2);
    let r01p = (n1 * c0 - n0 * c1) / (n1 * c0 + n0 * c1);
    let r12p = (n2 * c1 - n1 * c2) / (n2 * c1 + n1 * c2);
    // Phase difference of one round trip through the film.
    let delta = 4.0 * std::f32::consts::PI * n1 * thickness_nm * c1 / wavelength_nm;
    let cd = delta.cos();
    let airy = |a: f32, b: f32| {
        (a * a + b * b + 2.0 * a * b * cd) / (1.0 + a * a * b * b + 2.0 * a * b * cd)
    };
    (0.5 * (airy(r01s, r12s) + airy(r01p, r12p))).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_thickness_is_bare_interface() {
        // A vanishing film leaves the air/substrate interface: R = ((1-n)/(1+n))^2 at normal
        // incidence, 0.04 for n = 1.5.
        let r = airy_reflectance(550.0, 0.0, 1.0, 1.33, 1.5);
        assert!((r - 0.04).abs() < 1e-5, "{r}");
    }

    #[test]
    fn quarter_wave_film_extremes_match_closed_form() {
        // Soap film (n = 1.33) in air at normal incidence: R = 4 r^2 sin^2(δ/2) / (1 + r^4 -
        // 2 r^2 cos δ)... at δ = π (n d = λ/4) R = 4r^2/(1+r^2)^2, the maximum; at δ = 2π, 0.
        let n = 1.33f32;
        let r = (1.0 - n) / (1.0 + n);
        let rmax = 4.0 * r * r / (1.0 + r * r).powi(2);
        let d_quarter = 550.0 / (4.0 * n);
        let got = airy_reflectance(550.0, d_quarter, 1.0, n, 1.0);
        assert!((got - rmax).abs() < 1e-5, "{got} vs {rmax}");
        let got = airy_reflectance(550.0, 2.0 * d_quarter, 1.0, n, 1.0);
        assert!(got.abs() < 1e-6, "{got}");
    }

    #[test]
    fn reflectance_shifts_blue_with_angle() {
        // The first maximum moves to shorter wavelengths as the angle grows (cos θ1 < 1).
        let d = 300.0;
        let peak = |c: f32| {
            (400..=700).step_by(2).max_by(|&a, &b| {
                airy_reflectance(a as f32, d, c, 1.33, 1.0)
                    .total_cmp(&airy_reflectance(b as f32, d, c, 1.33, 1.0))
            })
        };
        assert!(peak(0.5).unwrap() < peak(1.0).unwrap());
    }
}
