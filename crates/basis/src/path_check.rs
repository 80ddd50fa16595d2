//! A render-like check of a candidate transform: colours of multi-bounce light paths, computed
//! with the sharp coefficients exactly as a renderer's carrier computes them, against the
//! same colours computed on the full spectra.
//!
//! The fit's objectives see one and two bounces; a path tracer multiplies up to five
//! reflectances. A transform can be good on two bounces and still let a coefficient grow
//! bounce after bounce (seen on the textured Cornell box under F2 at m = 6: render p99 88
//! dE00 from a T whose two-bounce p99 was 1.7). This check scores a T on pixel-like colours
//!
//! ```text
//! c = b E o S_1 o (1 + r S_2 o (1 + r S_3 o (1 + r S_4 o (1 + r S_5))))
//! ```
//!
//! (the sum of the paths of one to five reflections that start at the seen material S_1,
//! with an interreflection factor r drawn in [`INTERREFLECTION`] and a brightness b drawn in
//! [`BRIGHTNESS`] per sequence: pixels of a rendered image are mostly darker than its white),
//! for sequences of materials drawn in proportion to their weights, in the evaluation's Lab. The fitter uses it to choose among
//! candidate transforms (spectral, perceptual) without ever rendering.

use crate::evaluate::{LabReference, d65_white};
use nalgebra::{DMatrix, DVector, Matrix3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sharp_colour::{Cat, Lab, Observer, Xyz, cat_matrix, delta_e_2000, xyz_to_lab};
use sharp_model::{ErrorStats, error_stats};
use sharp_spectra::Grid;

/// Reflections per path of the check (the seen material and four more): a depth-6 path of
/// the tracer.
pub const PATH_REFLECTIONS: usize = 5;

/// Weight of each further reflection in the pixel-like sum (the share of light a diffuse
/// surface receives back from the rest of a closed room is of this order): each sequence
/// draws its own factor uniformly in this range.
pub const INTERREFLECTION: (f64, f64) = (0.2, 0.8);

/// Brightness of a pixel-like colour relative to the light's white: each sequence draws its
/// own, log-uniformly in this range (a rendered image's pixels are mostly darker than its
/// white, where CIEDE2000 is most sensitive to relative error).
pub const BRIGHTNESS: (f64, f64) = (0.05, 1.0);

/// Material sequences the check draws per light.
pub const PATH_SAMPLES: usize = 2000;

/// The check's data: lights, materials, the drawn sequences and the exact Lab of every
/// pixel-like colour.
#[derive(Clone, Debug)]
pub struct PathCheck {
    lights: Vec<DVector<f64>>,
    materials: DMatrix<f64>,
    sequences: Vec<PathSample>,
    /// Per light: XYZ readout (3 x n, adapted and scaled) and the Lab white.
    readouts: Vec<(DMatrix<f64>, Xyz)>,
    exact: Vec<Vec<Lab>>,
}

/// One drawn pixel-like colour: the materials met, the interreflection factor and the
/// brightness.
#[derive(Clone, Copy, Debug)]
struct PathSample {
    materials: [usize; PATH_REFLECTIONS],
    r: f64,
    brightness: f64,
}

/// The pixel-like colour of one sequence from per-sample (or per-coefficient) factors:
/// Horner's form of the path sum, times the brightness.
fn path_sum(light: &[f64], s: &[&[f64]; PATH_REFLECTIONS], r: f64, brightness: f64) -> Vec<f64> {
    let len = light.len();
    let mut acc = vec![1.0; len];
    for k in (1..PATH_REFLECTIONS).rev() {
        for i in 0..len {
            acc[i] = 1.0 + r * s[k][i] * acc[i];
        }
    }
    (0..len)
        .map(|i| brightness * light[i] * s[0][i] * acc[i])
        .collect()
}

impl PathCheck {
    /// Draws [`PATH_SAMPLES`] sequences per light (material j with probability proportional
    /// to `weights[j]`, uniform without weights; seeded) and computes their exact colours.
    /// `lights` and `materials` are columns on `grid`.
    pub fn new(
        grid: &Grid,
        lights: &DMatrix<f64>,
        materials: &DMatrix<f64>,
        weights: Option<&[f64]>,
        lab_reference: LabReference,
        seed: u64,
    ) -> Option<PathCheck> {
        let q = materials.ncols();
        if q == 0 || lights.ncols() == 0 {
            return None;
        }
        let observer = Observer::cie1931_2(grid);
        let n = grid.len();
        let cmf = DMatrix::from_fn(3, n, |r, c| match r {
            0 => observer.x_bar[c],
            1 => observer.y_bar[c],
            _ => observer.z_bar[c],
        });
        let d65 = match lab_reference {
            LabReference::LightWhite => None,
            LabReference::D65Adapted => Some(d65_white(&observer, grid).ok()?),
        };
        let mut readouts = Vec::new();
        let mut light_vecs = Vec::new();
        for e in lights.column_iter() {
            let raw = &cmf * e;
            if !(raw[1] > 0.0 && raw[1].is_finite()) {
                return None;
            }
            let k = 100.0 / raw[1];
            let white = Xyz {
                x: k * raw[0],
                y: 100.0,
                z: k * raw[2],
            };
            let (cat, lab_white) = match d65 {
                Some(to) => (cat_matrix(Cat::Bradford, white, to), to),
                None => (Matrix3::identity(), white),
            };
            let cat = DMatrix::from_fn(3, 3, |r, c| cat[(r, c)] * k);
            readouts.push((&cat * &cmf, lab_white));
            light_vecs.push(e.into_owned());
        }
        let cdf: Vec<f64> = {
            let w: Vec<f64> = match weights {
                Some(w) => w.to_vec(),
                None => vec![1.0; q],
            };
            let total: f64 = w.iter().sum();
            let mut acc = 0.0;
            w.iter()
                .map(|x| {
                    acc += x / total;
                    acc
                })
                .collect()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x9A7C_11E5);
        let sequences: Vec<PathSample> = (0..PATH_SAMPLES)
            .map(|_| {
                let materials = std::array::from_fn(|_| {
                    let u: f64 = rng.random_range(0.0..1.0);
                    cdf.partition_point(|&c| c <= u).min(q - 1)
                });
                let r = rng.random_range(INTERREFLECTION.0..INTERREFLECTION.1);
                let (lo, hi) = (BRIGHTNESS.0.ln(), BRIGHTNESS.1.ln());
                let brightness = rng.random_range(lo..hi).exp();
                PathSample {
                    materials,
                    r,
                    brightness,
                }
            })
            .collect();
        let mut check = PathCheck {
            lights: light_vecs,
            materials: materials.clone(),
            sequences,
            readouts,
            exact: Vec::new(),
        };
        check.exact = (0..check.lights.len())
            .map(|l| {
                let light = check.lights[l].as_slice();
                check
                    .sequences
                    .iter()
                    .map(|seq| {
                        let cols: [&[f64]; PATH_REFLECTIONS] =
                            std::array::from_fn(|k| check.column(seq.materials[k]));
                        let c = path_sum(light, &cols, seq.r, seq.brightness);
                        check.lab(l, &DVector::from_vec(c))
                    })
                    .collect()
            })
            .collect();
        Some(check)
    }

    fn column(&self, j: usize) -> &[f64] {
        let n = self.materials.nrows();
        &self.materials.as_slice()[j * n..(j + 1) * n]
    }

    fn lab(&self, light: usize, spectrum: &DVector<f64>) -> Lab {
        let (readout, white) = &self.readouts[light];
        let xyz = readout * spectrum;
        xyz_to_lab(
            Xyz {
                x: xyz[0],
                y: xyz[1],
                z: xyz[2],
            },
            *white,
        )
    }

    /// dE00 statistics (over every light and sequence) of the sharp basis `basis` (n x m,
    /// `Q T`) with projection `pinv` (m x n): coefficients multiplied and added componentwise,
    /// as the renderer's carrier does. `None` when a colour is not finite.
    pub fn errors(&self, basis: &DMatrix<f64>, pinv: &DMatrix<f64>) -> Option<ErrorStats> {
        let coeffs = pinv * &self.materials; // m x q
        let m = coeffs.nrows();
        let mut de = Vec::with_capacity(self.lights.len() * self.sequences.len());
        for (l, light) in self.lights.iter().enumerate() {
            let e = pinv * light;
            for (seq, exact) in self.sequences.iter().zip(&self.exact[l]) {
                let cols: [&[f64]; PATH_REFLECTIONS] = std::array::from_fn(|k| {
                    let j = seq.materials[k];
                    &coeffs.as_slice()[j * m..(j + 1) * m]
                });
                let c = DVector::from_vec(path_sum(e.as_slice(), &cols, seq.r, seq.brightness));
                de.push(delta_e_2000(*exact, self.lab(l, &(basis * c))));
            }
        }
        error_stats(&de)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sharp_spectra::{SpectrumKind, SpectrumSet, library};

    fn data() -> (Grid, DMatrix<f64>, DMatrix<f64>) {
        let grid = Grid::default();
        let mut lights = SpectrumSet::new(grid, SpectrumKind::Illuminant);
        lights
            .spectra
            .push(library::illuminant("A", &grid).unwrap());
        let mats = library::reflectances("colorchecker24", &grid).unwrap();
        let e = DMatrix::from_fn(grid.len(), 1, |r, c| lights.spectra[c].values[r]);
        let s = DMatrix::from_fn(grid.len(), mats.len(), |r, c| mats.spectra[c].values[r]);
        (grid, e, s)
    }

    /// The identity "basis" of all 61 samples multiplies exactly: the check reports zero
    /// error, and a basis of a few box functions (RGB-like) reports a large one.
    #[test]
    fn the_full_spectral_basis_has_no_path_error_and_three_boxes_have_a_large_one() {
        let (grid, e, s) = data();
        let check = PathCheck::new(&grid, &e, &s, None, LabReference::D65Adapted, 1).unwrap();
        let n = grid.len();
        let id = DMatrix::<f64>::identity(n, n);
        let exact = check.errors(&id, &id).unwrap();
        assert!(exact.max < 1e-9, "{exact:?}");
        // three box functions (400-500, 500-600, 600-700 nm), least-squares projection
        let boxes = DMatrix::from_fn(n, 3, |r, c| ((r * 3 / n) == c) as u8 as f64);
        let pinv = boxes.clone().pseudo_inverse(1e-12).unwrap();
        let rgb_like = check.errors(&boxes, &pinv).unwrap();
        assert!(rgb_like.p99 > 3.0, "{rgb_like:?}");
    }

    /// The Horner form equals the explicit sum of the five path lengths.
    #[test]
    fn path_sum_is_the_sum_of_paths_of_one_to_five_reflections() {
        let light = [2.0];
        let s = [[0.5], [0.4], [0.3], [0.2], [0.1]];
        let cols: [&[f64]; PATH_REFLECTIONS] = std::array::from_fn(|k| &s[k][..]);
        let r = 0.5;
        let mut explicit = 0.0;
        let mut prod = 2.0;
        for (k, sk) in s.iter().enumerate() {
            prod *= sk[0] * if k > 0 { r } else { 1.0 };
            explicit += prod;
        }
        assert!((path_sum(&light, &cols, r, 0.25)[0] - 0.25 * explicit).abs() < 1e-15);
    }
}
