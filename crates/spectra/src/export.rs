//! Writing spectra: the wide CSV `sharp spectra import` produces.

use crate::SpectrumSet;

/// The shortest decimal text that reads back as exactly `v` (Rust's `Display` for `f64`,
/// with an exponent only for very small or large magnitudes so that `1e-20` does not become
/// twenty zeros). `-0` is written `0`. Deterministic: the same value always gives the same
/// text, on every platform.
pub fn format_value(v: f64) -> String {
    let v = if v == 0.0 { 0.0 } else { v };
    let a = v.abs();
    if a != 0.0 && !(1e-5..1e16).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// A wavelength as text, rounded to 1e-6 nm so that `400 + 3 * 0.1` prints `400.3`.
pub fn format_wavelength(nm: f64) -> String {
    format_value((nm * 1e6).round() / 1e6)
}

/// A CSV field: quoted (with `""` for quotes) when it holds a comma, quote, semicolon, line
/// break or leading/trailing space; otherwise as is.
pub fn csv_field(s: &str) -> String {
    let needs = s.contains([',', '"', ';', '\n', '\r'])
        || s.starts_with(' ')
        || s.ends_with(' ')
        || s.is_empty();
    if needs {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The set as a wide CSV: header `wavelength_nm,<name>,...`, one row per grid wavelength,
/// LF line ends.
///
/// ```
/// use sharp_spectra::{Grid, SampledSpectrum, SpectrumKind, SpectrumSet, export::to_wide_csv};
/// let g: Grid = "400:410:5".parse().unwrap();
/// let mut set = SpectrumSet::new(g, SpectrumKind::Reflectance);
/// set.spectra.push(SampledSpectrum::new("red, matte", g, vec![0.1, 0.25, 1.0 / 3.0]));
/// assert_eq!(to_wide_csv(&set), "wavelength_nm,\"red, matte\"\n400,0.1\n405,0.25\n410,0.3333333333333333\n");
/// ```
pub fn to_wide_csv(set: &SpectrumSet) -> String {
    let mut out = String::from("wavelength_nm");
    for s in &set.spectra {
        out.push(',');
        out.push_str(&csv_field(&s.name));
    }
    out.push('\n');
    for (i, nm) in set.grid.wavelengths().into_iter().enumerate() {
        out.push_str(&format_wavelength(nm));
        for s in &set.spectra {
            out.push(',');
            out.push_str(&format_value(s.values[i]));
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_round_trip_and_are_short() {
        for v in [
            0.1,
            1.0 / 3.0,
            1e-20,
            123456.789,
            5e-324,
            1.7976931348623157e308,
            0.0,
        ] {
            assert_eq!(format_value(v).parse::<f64>().unwrap(), v);
        }
        assert_eq!(format_value(-0.0), "0");
        assert_eq!(format_value(1.0), "1");
        assert_eq!(format_value(1e-20), "1e-20");
        assert_eq!(format_wavelength(400.0 + 3.0 * 0.1), "400.3");
    }

    #[test]
    fn quoting() {
        assert_eq!(csv_field("5R 4/14"), "5R 4/14");
        assert_eq!(csv_field("a \"b\""), "\"a \"\"b\"\"\"");
        assert_eq!(csv_field(" x"), "\" x\"");
    }
}
