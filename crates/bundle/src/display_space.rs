//! The spaces a bundle carries a 3 x m output matrix for.

use std::fmt;

/// A colour space that sharp coefficients can be mapped to with one 3 x m matrix.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum DisplaySpace {
    /// Linear sRGB (Rec.709 primaries, D65 white).
    SrgbLinear,
    /// Linear Rec.2020 (ITU-R BT.2020 primaries, D65 white).
    Rec2020,
    /// ACEScg (AP1 primaries, ACES white, about D60).
    Acescg,
    /// CIE XYZ of the bundle's observer, not adapted, with `k = 1 / sum(y_bar)`.
    Xyz,
}

impl DisplaySpace {
    /// Every space, in the order the `DISP` section stores them.
    pub const ALL: [DisplaySpace; 4] = [
        DisplaySpace::SrgbLinear,
        DisplaySpace::Rec2020,
        DisplaySpace::Acescg,
        DisplaySpace::Xyz,
    ];

    /// The name used in the file, the JSON and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            DisplaySpace::SrgbLinear => "srgb-linear",
            DisplaySpace::Rec2020 => "rec2020",
            DisplaySpace::Acescg => "acescg",
            DisplaySpace::Xyz => "xyz",
        }
    }

    /// The space called `name` (case-insensitive; `srgb` is accepted for `srgb-linear`).
    pub fn from_name(name: &str) -> Option<DisplaySpace> {
        match name.to_ascii_lowercase().as_str() {
            "srgb-linear" | "srgb" | "linear-srgb" => Some(DisplaySpace::SrgbLinear),
            "rec2020" | "rec.2020" | "bt2020" => Some(DisplaySpace::Rec2020),
            "acescg" => Some(DisplaySpace::Acescg),
            "xyz" => Some(DisplaySpace::Xyz),
            _ => None,
        }
    }

    /// Position in [`DisplaySpace::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
}

impl fmt::Display for DisplaySpace {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}
