//! The representations an evaluation compares, each as a predictor of the XYZ a renderer would
//! compute for one bounce (light -> material j) and two bounces (light -> j -> k).
//!
//! - **sharp** (any [`SharpBasis`], also Drew-Finlayson and the identity `full` basis): light
//!   and materials are m coefficients `pinv * x`; a bounce multiplies them componentwise and the
//!   result is `basis * (e~ .* s~_j [.* s~_k])`.
//! - **pca** (Peercy 1993, "Linear color representations for full spectral rendering"): the
//!   orthonormal Q of the fit; light is a vector of m coefficients `l = Q^T E` and a surface is
//!   the m x m matrix `R(S)_{ab} = sum_λ Q_a(λ) S(λ) Q_b(λ)` that maps incident to reflected
//!   light coefficients: one bounce `R(S_j) l`, two bounces `R(S_k) R(S_j) l`. Costs m^2 per
//!   bounce (and m^2 numbers per material) instead of m. Q is fitted to colour signals, i.e. to
//!   light as it travels, which is what this form keeps in the basis.
//! - **pca-light-matrix**: the same linear model with the roles swapped, as a renderer that
//!   stores m coefficients per material would run it: a material is `s = Q^T S`, the light the
//!   m x m matrix `Λ(E) = Q^T diag(E) Q`, so one bounce is `Λ(E) s_j` (light-specific); the
//!   second bounce applies the reflected light `Q c1` the same way, `c2 = Q^T ((Q c1) .* (Q s_k))`.
//!   Reflectances are then only as good as their projection onto a basis fitted to colour
//!   signals, which under spiky or strongly coloured lights is poor.
//! - **rgb**: the usual renderer convention of `sharp_colour::renderer_rgb`, in linear sRGB:
//!   `emission_rgb(E) .* albedo_rgb(S_j) [.* albedo_rgb(S_k)]` (albedo: the material's colour
//!   under D65 with the perfect diffuser at (1, 1, 1); emission: the light's XYZ in linear
//!   sRGB), taken back to XYZ with the space's RGB -> XYZ matrix and scaled so that the perfect
//!   diffuser (albedo (1, 1, 1)) gives the light's own white, exactly as the exact product does.
//! - **full**: the identity basis (m = n), whose coefficient product *is* the n-sample product:
//!   its error must be ~0 and checks the evaluation itself.

use crate::SharpBasis;
use crate::evaluate::Readout;
use nalgebra::{DMatrix, Matrix3, Vector3};
use sharp_colour::{Observer, RgbSpace, renderer_rgb::RendererRgb};
use sharp_spectra::{Grid, SpectrumSet};

/// XYZ predictions of one representation under one light (already normalised and adapted by
/// the light's [`Readout`], so that they compare directly with the exact XYZ).
pub(crate) trait Predictor: Sync {
    /// XYZ of light -> material `j` -> eye.
    fn one_bounce(&self, j: usize) -> [f64; 3];
    /// XYZ of light -> material `j` -> material `k` -> eye.
    fn two_bounce(&self, j: usize, k: usize) -> [f64; 3];
}

/// The identity sharp basis on `grid` (m = n): one delta function per sample. Its coefficient
/// product is the exact n-sample product, so its evaluation error must be ~0.
pub fn identity_basis(grid: Grid) -> SharpBasis {
    let n = grid.len();
    let eye = DMatrix::<f64>::identity(n, n);
    SharpBasis {
        grid,
        q: eye.clone(),
        t: eye.clone(),
        basis: eye.clone(),
        pinv: eye,
    }
}

/// Materials as rows of a dense q x n array (row j = material j), for cache-friendly loops.
pub(crate) fn material_rows(materials: &SpectrumSet) -> Vec<f64> {
    materials
        .spectra
        .iter()
        .flat_map(|s| s.values.iter().copied())
        .collect()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `rows (3 x n, row-major) * v`.
fn apply3(rows: &[f64], v: &[f64]) -> [f64; 3] {
    let n = v.len();
    [
        dot(&rows[..n], v),
        dot(&rows[n..2 * n], v),
        dot(&rows[2 * n..3 * n], v),
    ]
}

/// `rows (3 x n) * (a .* b)`.
fn apply3_product(rows: &[f64], a: &[f64], b: &[f64]) -> [f64; 3] {
    let n = a.len();
    let mut out = [0.0; 3];
    for i in 0..n {
        let ab = a[i] * b[i];
        out[0] += rows[i] * ab;
        out[1] += rows[n + i] * ab;
        out[2] += rows[2 * n + i] * ab;
    }
    out
}

/// The exact n-sample product, the reference every representation is compared with.
pub(crate) struct ExactLight<'a> {
    /// Readout rows times the light, 3 x n.
    weighted: Vec<f64>,
    rows: &'a [f64],
    n: usize,
}

impl<'a> ExactLight<'a> {
    pub(crate) fn new(readout: &Readout, light: &[f64], material_rows: &'a [f64]) -> Self {
        let n = light.len();
        let mut weighted = readout.rows.clone();
        for c in 0..3 {
            for i in 0..n {
                weighted[c * n + i] *= light[i];
            }
        }
        ExactLight {
            weighted,
            rows: material_rows,
            n,
        }
    }
}

impl Predictor for ExactLight<'_> {
    fn one_bounce(&self, j: usize) -> [f64; 3] {
        apply3(&self.weighted, &self.rows[j * self.n..(j + 1) * self.n])
    }
    fn two_bounce(&self, j: usize, k: usize) -> [f64; 3] {
        let n = self.n;
        apply3_product(
            &self.weighted,
            &self.rows[j * n..(j + 1) * n],
            &self.rows[k * n..(k + 1) * n],
        )
    }
}

/// Light-independent part of a sharp basis: the materials' sharp coefficients.
pub(crate) struct SharpModel<'a> {
    basis: &'a SharpBasis,
    /// q x m, row j = `pinv * S_j`.
    coeffs: Vec<f64>,
}

impl<'a> SharpModel<'a> {
    pub(crate) fn new(basis: &'a SharpBasis, materials: &SpectrumSet) -> Self {
        let mut coeffs = Vec::with_capacity(materials.len() * basis.m());
        for s in &materials.spectra {
            coeffs.extend(basis.project(&s.values).iter());
        }
        SharpModel { basis, coeffs }
    }

    pub(crate) fn for_light(&self, readout: &Readout, light: &[f64]) -> SharpLight<'_> {
        let m = self.basis.m();
        let e = self.basis.project(light);
        // XYZ = readout * basis * (e~ .* s~): fold readout, basis and e~ into one 3 x m matrix.
        let r = readout.matrix();
        let w = r * &self.basis.basis;
        let mut weights = vec![0.0; 3 * m];
        for c in 0..3 {
            for a in 0..m {
                weights[c * m + a] = w[(c, a)] * e[a];
            }
        }
        SharpLight {
            weights,
            coeffs: &self.coeffs,
            m,
        }
    }
}

/// A sharp basis under one light.
pub(crate) struct SharpLight<'a> {
    weights: Vec<f64>,
    coeffs: &'a [f64],
    m: usize,
}

impl Predictor for SharpLight<'_> {
    fn one_bounce(&self, j: usize) -> [f64; 3] {
        apply3(&self.weights, &self.coeffs[j * self.m..(j + 1) * self.m])
    }
    fn two_bounce(&self, j: usize, k: usize) -> [f64; 3] {
        let m = self.m;
        apply3_product(
            &self.weights,
            &self.coeffs[j * m..(j + 1) * m],
            &self.coeffs[k * m..(k + 1) * m],
        )
    }
}

/// Light-independent part of Peercy's linear model: each material's m x m surface matrix.
pub(crate) struct PeercySurfaceModel<'a> {
    q: &'a DMatrix<f64>,
    /// One m x m matrix `Q^T diag(S_j) Q` per material.
    surfaces: Vec<DMatrix<f64>>,
}

impl<'a> PeercySurfaceModel<'a> {
    pub(crate) fn new(q: &'a DMatrix<f64>, materials: &SpectrumSet) -> Self {
        let (n, m) = q.shape();
        let surfaces = materials
            .spectra
            .iter()
            .map(|s| {
                let qs = DMatrix::from_fn(n, m, |i, a| q[(i, a)] * s.values[i]);
                q.transpose() * qs
            })
            .collect();
        PeercySurfaceModel { q, surfaces }
    }

    pub(crate) fn for_light(&self, readout: &Readout, light: &[f64]) -> PeercySurfaceLight {
        let m = self.q.ncols();
        let l = self.q.transpose() * nalgebra::DVector::from_column_slice(light);
        let w = readout.matrix() * self.q; // 3 x m: light coefficients to XYZ
        let mut reflected = Vec::with_capacity(self.surfaces.len() * m);
        let mut display_after = Vec::with_capacity(self.surfaces.len() * 3 * m);
        for r in &self.surfaces {
            reflected.extend((r * &l).iter());
            display_after.extend(row_major(&(&w * r)));
        }
        PeercySurfaceLight {
            w: row_major(&w),
            reflected,
            display_after,
            m,
        }
    }
}

/// Peercy's linear model under one light.
pub(crate) struct PeercySurfaceLight {
    /// 3 x m, row-major.
    w: Vec<f64>,
    /// q x m: `R(S_j) l`.
    reflected: Vec<f64>,
    /// q blocks of 3 x m: `W R(S_k)`, the second surface folded into the display matrix.
    display_after: Vec<f64>,
    m: usize,
}

impl Predictor for PeercySurfaceLight {
    fn one_bounce(&self, j: usize) -> [f64; 3] {
        apply3(&self.w, &self.reflected[j * self.m..(j + 1) * self.m])
    }
    fn two_bounce(&self, j: usize, k: usize) -> [f64; 3] {
        let m = self.m;
        apply3(
            &self.display_after[k * 3 * m..(k + 1) * 3 * m],
            &self.reflected[j * m..(j + 1) * m],
        )
    }
}

/// Light-independent part of the light-matrix form of the linear model: material
/// coefficients in Q and the reflectances they reconstruct.
pub(crate) struct PeercyModel<'a> {
    q: &'a DMatrix<f64>,
    /// q x m, row j = `Q^T S_j`.
    coeffs: Vec<f64>,
    /// q x n, row j = `Q Q^T S_j` (the reflectance as the renderer holds it).
    projected: Vec<f64>,
}

impl<'a> PeercyModel<'a> {
    pub(crate) fn new(q: &'a DMatrix<f64>, materials: &SpectrumSet) -> Self {
        let mut coeffs = Vec::new();
        let mut projected = Vec::new();
        for s in &materials.spectra {
            let c = q.transpose() * nalgebra::DVector::from_column_slice(&s.values);
            projected.extend((q * &c).iter());
            coeffs.extend(c.iter());
        }
        PeercyModel {
            q,
            coeffs,
            projected,
        }
    }

    pub(crate) fn for_light(&self, readout: &Readout, light: &[f64]) -> PeercyLight<'_> {
        let q = self.q;
        let (n, m) = q.shape();
        let materials = self.coeffs.len() / m;
        // Λ(E) = Q^T diag(E) Q, the light-specific m x m matrix.
        let mut qe = q.clone();
        for i in 0..n {
            for a in 0..m {
                qe[(i, a)] *= light[i];
            }
        }
        let lambda = q.transpose() * qe;
        // First-bounce reflected light of each material, as spectra Q Λ(E) s_j (q x n).
        let q_lambda = q * &lambda; // n x m
        let mut reflected = vec![0.0; materials * n];
        for j in 0..materials {
            let s = &self.coeffs[j * m..(j + 1) * m];
            for i in 0..n {
                let mut acc = 0.0;
                for a in 0..m {
                    acc += q_lambda[(i, a)] * s[a];
                }
                reflected[j * n + i] = acc;
            }
        }
        let r = readout.matrix();
        let one_rows = row_major(&r);
        // The second bounce projects (Q c1) .* (Q s_k) onto Q before display: fold Q Q^T in.
        let two = r * q * q.transpose();
        PeercyLight {
            one_rows,
            two_rows: row_major(&two),
            reflected,
            projected: &self.projected,
            n,
        }
    }
}

fn row_major(mat: &DMatrix<f64>) -> Vec<f64> {
    let mut v = Vec::with_capacity(mat.len());
    for r in 0..mat.nrows() {
        for c in 0..mat.ncols() {
            v.push(mat[(r, c)]);
        }
    }
    v
}

/// The light-matrix form of the linear model under one light.
pub(crate) struct PeercyLight<'a> {
    one_rows: Vec<f64>,
    two_rows: Vec<f64>,
    reflected: Vec<f64>,
    projected: &'a [f64],
    n: usize,
}

impl Predictor for PeercyLight<'_> {
    fn one_bounce(&self, j: usize) -> [f64; 3] {
        apply3(
            &self.one_rows,
            &self.reflected[j * self.n..(j + 1) * self.n],
        )
    }
    fn two_bounce(&self, j: usize, k: usize) -> [f64; 3] {
        let n = self.n;
        apply3_product(
            &self.two_rows,
            &self.reflected[j * n..(j + 1) * n],
            &self.projected[k * n..(k + 1) * n],
        )
    }
}

/// Light-independent part of the RGB baseline: each material's albedo RGB.
pub(crate) struct RgbModel {
    space: RgbSpace,
    convention: RendererRgb,
    albedo: Vec<[f64; 3]>,
}

impl RgbModel {
    pub(crate) fn new(
        observer: &Observer,
        space: RgbSpace,
        materials: &SpectrumSet,
    ) -> Result<Self, crate::evaluate::EvalError> {
        let convention = RendererRgb::new(observer, &space).map_err(|e| {
            crate::evaluate::EvalError::BadWhite {
                grid: observer.grid,
                message: e.to_string(),
            }
        })?;
        let albedo = materials
            .spectra
            .iter()
            .map(|s| convention.albedo_rgb(&s.values))
            .collect();
        Ok(RgbModel {
            space,
            convention,
            albedo,
        })
    }

    pub(crate) fn for_light(&self, readout: &Readout, light: &[f64]) -> RgbLight<'_> {
        let e = self.convention.emission_rgb(light);
        let to_xyz = self.space.rgb_to_xyz_matrix();
        // Scale so the perfect diffuser (albedo (1,1,1)) lands on the light's white, Y = 100,
        // before the readout's adaptation, exactly like the exact product.
        let white = to_xyz * Vector3::new(e[0], e[1], e[2]);
        let scale = if white.y != 0.0 {
            100.0 / white.y
        } else {
            f64::NAN
        };
        let matrix: Matrix3<f64> = readout.cat * to_xyz * scale;
        RgbLight {
            matrix,
            emission: e,
            albedo: &self.albedo,
        }
    }
}

/// The RGB baseline under one light.
pub(crate) struct RgbLight<'a> {
    matrix: Matrix3<f64>,
    emission: [f64; 3],
    albedo: &'a [[f64; 3]],
}

impl RgbLight<'_> {
    fn to_xyz(&self, rgb: [f64; 3]) -> [f64; 3] {
        let v = self.matrix * Vector3::new(rgb[0], rgb[1], rgb[2]);
        [v.x, v.y, v.z]
    }
}

impl Predictor for RgbLight<'_> {
    fn one_bounce(&self, j: usize) -> [f64; 3] {
        let (e, a) = (self.emission, self.albedo[j]);
        self.to_xyz([e[0] * a[0], e[1] * a[1], e[2] * a[2]])
    }
    fn two_bounce(&self, j: usize, k: usize) -> [f64; 3] {
        let (e, a, b) = (self.emission, self.albedo[j], self.albedo[k]);
        self.to_xyz([e[0] * a[0] * b[0], e[1] * a[1] * b[1], e[2] * a[2] * b[2]])
    }
}
