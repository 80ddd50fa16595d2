//! The published figures the demo compares against.
//!
//! Source: C. A. Waddle, "Real-Time Spectral Rendering", CIC 2013, and "Fast spectral
//! multiplication for real-time rendering" (thesis, 2018): path-tracer cost relative to RGB, and
//! the Cornell box with about 17,000 reflectance spectra (mostly indirect light), dE00
//! median / p99 / max against full spectral rendering.

use crate::model::{DeStats, Published};

/// Published path-tracer cost relative to RGB for a representation with `m` coefficients
/// (`None` for RGB itself, which is 1.0 by definition).
pub fn published_cost(representation: &str, m: Option<usize>) -> Option<f64> {
    match (representation, m) {
        ("rgb", _) => Some(1.0),
        ("sharp", Some(4)) => Some(1.0),
        ("sharp", Some(5..=8)) => Some(1.1),
        ("sharp", Some(9)) => Some(1.4),
        ("spectral", _) => Some(3.1),
        _ => None,
    }
}

/// Published dE00 of the sharp basis for a light, at the m the publication used.
pub fn published_de(light: &str, m: usize) -> Option<DeStats> {
    let (pm, median, p99, max) = match light {
        "D65" => (8, 0.16, 0.67, 5.7),
        // Lab after adaptation to D65, as sharp measures (in the light's own white the
        // paper gives 0.16 / 0.8 / 4.9).
        "A" => (7, 0.13, 0.58, 2.7),
        "F2" => (8, 0.22, 0.72, 6.8),
        "mix" => (7, 0.33, 1.2, 2.3),
        _ => return None,
    };
    (pm == m).then_some(DeStats {
        median,
        p99,
        max,
        // The publication does not give the number of colour pairs.
        count: 0,
    })
}

/// The published figures for a row, if the publication gives any.
pub fn published_for(light: &str, representation: &str, m: Option<usize>) -> Option<Published> {
    let relative_cost = published_cost(representation, m);
    let de00 = match (representation, m) {
        ("sharp", Some(m)) => published_de(light, m),
        _ => None,
    };
    (relative_cost.is_some() || de00.is_some()).then_some(Published {
        relative_cost,
        de00,
    })
}
