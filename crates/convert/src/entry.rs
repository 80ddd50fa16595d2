//! One converted light or material: where it came from, whether the bundle's fit covers it,
//! its coefficients, and (when it is outside the fit) its own error estimate.

use serde::Serialize;

/// Light or material.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// An emitter (illuminant).
    Light,
    /// A reflectance.
    Material,
}

impl Role {
    /// `light` or `material`.
    pub fn name(self) -> &'static str {
        match self {
            Role::Light => "light",
            Role::Material => "material",
        }
    }
}

/// The colour error a spectrum outside the fit gets from the bundle: CIEDE2000 between the
/// exact colour signal and the sharp one, one bounce, against every partner of the bundle
/// (its lights for a material, its materials for a light).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FitEstimate {
    /// Largest ΔE00 over the partners.
    pub max_de00: f64,
    /// Mean ΔE00 over the partners.
    pub mean_de00: f64,
    /// Number of partners.
    pub partners: usize,
    /// The partner with the largest error.
    pub worst_partner: String,
    /// True when the partners' spectra were reconstructed from their coefficients (the bundle
    /// does not embed its spectra and the library does not know them): then the "exact" side
    /// is itself an approximation.
    pub partners_reconstructed: bool,
}

/// One output row.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Entry {
    /// Light or material.
    pub role: Role,
    /// Output name.
    pub name: String,
    /// Where it came from: `bundle`, `file:PATH`, `library:SET`, `rgb:r,g,b`.
    pub source: String,
    /// Whether the bundle's fit (and so its accuracy claim) covers this spectrum.
    pub in_fit: bool,
    /// The m sharp coefficients.
    pub coefficients: Vec<f64>,
    /// For spectra outside the fit: the error the bundle gives them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub estimate: Option<FitEstimate>,
}
