//! The carrier-independent colour inputs: scene spectra on the grid, observer, RGB conventions
//! and (for the sharp carrier) the basis. Each carrier builds its own tables from these.

use sharp_model::SharpBasis;
pub use sharp_spectra::SpectrumKind;

/// Every spectrum the scene refers to, sampled on the grid (f32, n values each).
#[derive(Clone, Debug, Default)]
pub struct SpectrumTable {
    /// Samples per spectrum.
    pub n: usize,
    /// Flat values, `n` per spectrum.
    pub values: Vec<f32>,
    /// The kind of each spectrum.
    pub kinds: Vec<SpectrumKind>,
    /// A name for each spectrum (for diagnostics).
    pub names: Vec<String>,
}

impl SpectrumTable {
    /// An empty table of spectra with `n` samples.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            ..Default::default()
        }
    }
    /// Adds a spectrum and returns its id. `values.len()` must be `n`.
    pub fn push(&mut self, name: impl Into<String>, kind: SpectrumKind, values: &[f64]) -> u32 {
        assert_eq!(
            values.len(),
            self.n,
            "spectrum length differs from the grid"
        );
        self.values.extend(values.iter().map(|&v| v as f32));
        self.kinds.push(kind);
        self.names.push(name.into());
        (self.kinds.len() - 1) as u32
    }
    /// Number of spectra.
    pub fn len(&self) -> usize {
        self.kinds.len()
    }
    /// True if the table holds no spectra.
    pub fn is_empty(&self) -> bool {
        self.kinds.is_empty()
    }
    /// The samples of spectrum `id`.
    pub fn get(&self, id: u32) -> &[f32] {
        let i = id as usize * self.n;
        &self.values[i..i + self.n]
    }
}

/// The sharp basis as the sharp carrier uses it.
#[derive(Clone, Debug)]
pub struct SharpInputs {
    /// Number of coefficients m.
    pub m: usize,
    /// Pseudoinverse of the sharp basis, m x n row-major (spectrum -> coefficients).
    pub pinv: Vec<f32>,
    /// The sharp basis Q~, n x m row-major (coefficients -> spectrum).
    pub basis: Vec<f32>,
}

impl SharpInputs {
    /// The carrier's f32 row-major copy of a basis.
    pub fn from_basis(b: &SharpBasis) -> SharpInputs {
        let (n, m) = b.basis.shape();
        SharpInputs {
            m,
            pinv: (0..m)
                .flat_map(|k| (0..n).map(move |i| b.pinv[(k, i)] as f32))
                .collect(),
            basis: (0..n)
                .flat_map(|i| (0..m).map(move |k| b.basis[(i, k)] as f32))
                .collect(),
        }
    }
}

/// Everything carriers need, independent of which carrier is used.
#[derive(Clone, Debug)]
pub struct CarrierInputs {
    /// Grid wavelengths in nm (n values, uniform spacing).
    pub wavelengths: Vec<f32>,
    /// Grid spacing in nm.
    pub step_nm: f32,
    /// Colour matching functions x̄, ȳ, z̄ sampled at the grid wavelengths.
    pub cmf: [Vec<f32>; 3],
    /// The scene's spectra.
    pub spectra: SpectrumTable,
    /// RGB carrier: linear working-space RGB of a reflectance = `albedo_rgb * refl`
    /// (3 x n row-major; `renderer_rgb::albedo_rgb` applied to unit spectra, it is linear).
    pub albedo_rgb: Vec<f32>,
    /// RGB carrier: linear RGB of an emission = `emission_rgb * spd` (3 x n row-major).
    pub emission_rgb: Vec<f32>,
    /// Working RGB space to XYZ (3 x 3 row-major).
    pub rgb_to_xyz: [[f32; 3]; 3],
    /// The sharp basis (required by the sharp carrier only).
    pub sharp: Option<SharpInputs>,
}

impl CarrierInputs {
    /// Number of grid samples n.
    pub fn n(&self) -> usize {
        self.wavelengths.len()
    }
    /// Σ ȳ over the grid: XYZ = Σ cmf L / Σ ȳ (Y = 1 for the unit equal-energy emitter, the
    /// `emission_rgb` convention with k = 1 / Σ ȳ).
    pub fn y_sum(&self) -> f32 {
        self.cmf[1].iter().sum()
    }
}

/// Applies a 3 x n row-major matrix to `v`.
pub(crate) fn mat3n(m: &[f32], v: &[f32]) -> [f32; 3] {
    let n = v.len();
    let mut out = [0.0f32; 3];
    for (r, o) in out.iter_mut().enumerate() {
        *o = m[r * n..(r + 1) * n]
            .iter()
            .zip(v)
            .map(|(a, b)| a * b)
            .sum();
    }
    out
}
