//! The sharpening objective shared by every solver, and its analytic gradient.
//!
//! The cost is the sharp-basis multiplication error of Drew & Finlayson (JOSA A 2003),
//! `sum_ij ||Q~ (e~_i o s~_j) - E_i o S_j||^2`, with the second-bounce term and the
//! conditioning penalty of Waddle (CIC 2013; thesis 2018), whose residual form this module
//! writes in Q coefficients.
//!
//! Everything happens in the m-dimensional coefficient space of the orthonormal basis Q
//! (`||Q x|| = ||x||`). With `P = T^-1`, a light's coefficients are `u = P Q^T E`, a
//! material's `v = P Q^T S`, and the sharp one-bounce residual is
//!
//! ```text
//! r = T (u o v) - Q^T (E o S)              (o = componentwise product)
//! ```
//!
//! A second bounce replaces `v` by `h = (P b_j) o (P b_k) = diag(P Y P^T)` with
//! `Y = sym(b_j b_k^T)`, so that compressed pair sets (any symmetric Y) use the same formula.
//! The cost is the residual energy relative to the target energy, per bounce:
//!
//! ```text
//! cost = sum ||r1||^2 / sum ||c1||^2  +  w2 * sum ||r2||^2 / sum ||c2||^2  +  penalty(cond T)
//! ```
//!
//! Gradient (derived by differentiating `dP = -P dT P`; `z = T^T r`, `w = u o h`):
//!
//! ```text
//! dC/dT = 2 r w^T - 2 P^T [ (z o h) u^T + X ],   X = (z o u o v) v^T          (one bounce)
//!                                                X = 2 diag(z o u) P Y P^T     (two bounces)
//! ```
//!
//! The penalty keeps T well conditioned: `rho * max(0, ln(cond T / max_cond))^2`, with
//! `d ln cond / dT = u_1 v_1^T / s_1 - u_m v_m^T / s_m` from the SVD `T = U S V^T`.

use super::perceptual::PerceptualBlock;
use nalgebra::{DMatrix, DVector};

/// One light's one-bounce data in Q coefficients. Columns of `materials` and `targets` are
/// paired: material `Q^T S_j` and target `Q^T (E o S_j)`. They may be real materials
/// (direct) or compressed virtual ones (reduced); the cost is the same.
#[derive(Clone, Debug)]
pub struct OneBounceBlock {
    /// `Q^T E` (m).
    pub light: DVector<f64>,
    /// Material coefficients, m x K.
    pub materials: DMatrix<f64>,
    /// Target coefficients, m x K.
    pub targets: DMatrix<f64>,
}

/// The material side of a light's second-bounce data.
#[derive(Clone, Debug)]
pub enum PairInputs {
    /// Explicit pairs: `Q^T S_j` and `Q^T S_k` as paired columns (m x N each).
    Explicit {
        /// First material of each pair.
        left: DMatrix<f64>,
        /// Second material of each pair.
        right: DMatrix<f64>,
    },
    /// Compressed pairs: one symmetric m x m matrix Y per virtual pair.
    Compressed {
        /// The matrices Y.
        ys: Vec<DMatrix<f64>>,
    },
}

/// One light's second-bounce data: pair inputs and targets `Q^T (E o S_j o S_k)` (m x N).
#[derive(Clone, Debug)]
pub struct TwoBounceBlock {
    /// `Q^T E` (m).
    pub light: DVector<f64>,
    /// Material pairs.
    pub inputs: PairInputs,
    /// Target coefficients, m x N.
    pub targets: DMatrix<f64>,
}

/// The full objective: blocks for every light and the weights that combine them.
#[derive(Clone, Debug)]
pub struct Objective {
    /// Basis size.
    pub m: usize,
    /// One-bounce blocks, one per light.
    pub one: Vec<OneBounceBlock>,
    /// Second-bounce blocks, one per light (empty for one-bounce fits).
    pub two: Vec<TwoBounceBlock>,
    /// `1 / sum ||targets||^2` over the one-bounce blocks.
    pub one_scale: f64,
    /// `1 / sum ||targets||^2` over the second-bounce blocks (0 when there are none).
    pub two_scale: f64,
    /// Weight of the relative second-bounce cost.
    pub two_bounce_weight: f64,
    /// cond(T) above which the penalty acts.
    pub max_cond: f64,
    /// Penalty strength rho.
    pub cond_penalty: f64,
    /// Metric factor H (m x m): residuals are measured as `H r`. `None` = identity (plain
    /// spectral least squares); see [`crate::sharpen::FitData::spectral_weight`].
    pub metric: Option<DMatrix<f64>>,
    /// Relative one-bounce energy outside the basis (a constant added to the one-bounce
    /// cost; 0 unless [`Objective::with_full_energy`] set it).
    pub one_offset: f64,
    /// Relative second-bounce energy outside the basis (as `one_offset`).
    pub two_offset: f64,
    /// Perceptual one-bounce blocks ([`super::perceptual`]), scaled by `one_scale`.
    pub perceptual_one: Vec<PerceptualBlock>,
    /// Perceptual second-bounce blocks, scaled by `two_scale`.
    pub perceptual_two: Vec<PerceptualBlock>,
}

/// The parts of the objective at one T.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Evaluation {
    /// Relative one-bounce residual energy.
    pub one_bounce: f64,
    /// Relative second-bounce residual energy (0 without second-bounce blocks).
    pub two_bounce: f64,
    /// Conditioning penalty.
    pub penalty: f64,
    /// 2-norm condition number of T.
    pub cond: f64,
    /// `one_bounce + w2 * two_bounce + penalty`.
    pub total: f64,
}

impl Objective {
    /// Assemble an objective from blocks; the scales are the inverse target energies.
    pub fn new(
        m: usize,
        one: Vec<OneBounceBlock>,
        two: Vec<TwoBounceBlock>,
        two_bounce_weight: f64,
        max_cond: f64,
        metric: Option<DMatrix<f64>>,
    ) -> Objective {
        let energy = |x: &DMatrix<f64>| match &metric {
            Some(h) => (h * x).norm_squared(),
            None => x.norm_squared(),
        };
        let e1: f64 = one.iter().map(|b| energy(&b.targets)).sum();
        let e2: f64 = two.iter().map(|b| energy(&b.targets)).sum();
        Objective {
            m,
            one,
            two,
            one_scale: if e1 > 0.0 { 1.0 / e1 } else { 0.0 },
            two_scale: if e2 > 0.0 { 1.0 / e2 } else { 0.0 },
            two_bounce_weight,
            max_cond,
            cond_penalty: DEFAULT_COND_PENALTY,
            metric,
            one_offset: 0.0,
            two_offset: 0.0,
            perceptual_one: Vec::new(),
            perceptual_two: Vec::new(),
        }
    }

    fn has_perceptual(&self) -> bool {
        !(self.perceptual_one.is_empty() && self.perceptual_two.is_empty())
    }

    /// Sum of `||A_y T w_y - t_y||^2` over a perceptual block, and (when `normal` is given)
    /// the block's columns of the relative-step Jacobian written into `normal`.
    fn perceptual_block(
        &self,
        block: &PerceptualBlock,
        t: &DMatrix<f64>,
        p: &DMatrix<f64>,
        weight: f64,
        mut normal: Option<(&mut Vec<f64>, &mut DVector<f64>)>,
    ) -> f64 {
        let m = self.m;
        let mm = m * m;
        let u = small_mul_vec(p, block.light.as_slice());
        let mut energy = 0.0;
        let mut bk = vec![0.0; mm];
        let s = weight.sqrt();
        for k in 0..block.left.ncols() {
            let v = small_mul_vec(p, block.left.column(k).as_slice());
            let vr = block
                .right
                .as_ref()
                .map(|r| small_mul_vec(p, r.column(k).as_slice()));
            let h: Vec<f64> = match &vr {
                Some(vr) => (0..m).map(|g| v[g] * vr[g]).collect(),
                None => v.clone(),
            };
            let w: Vec<f64> = (0..m).map(|g| u[g] * h[g]).collect();
            let at = &block.metrics[k] * t; // 3 x m
            let mut rho = [0.0; 3];
            for (c, rc) in rho.iter_mut().enumerate() {
                *rc = (0..m).map(|g| at[(c, g)] * w[g]).sum::<f64>() - block.targets[(c, k)];
            }
            energy += rho.iter().map(|x| x * x).sum::<f64>();
            if let Some((cols, jtr)) = normal.as_mut() {
                for g in 0..m {
                    for a in 0..m {
                        bk[g * m + a] = match &vr {
                            Some(vr) => w[a] - u[a] * h[g] - u[g] * (v[a] * vr[g] + v[g] * vr[a]),
                            None => w[a] - u[a] * v[g] - u[g] * v[a],
                        };
                    }
                }
                for c in 0..3 {
                    for g in 0..m {
                        let z = s * at[(c, g)];
                        for a in 0..m {
                            cols.push(z * bk[g * m + a]);
                        }
                    }
                }
                let js = jtr.as_mut_slice();
                for g in 0..m {
                    let z: f64 = weight * (0..3).map(|c| at[(c, g)] * rho[c]).sum::<f64>();
                    for a in 0..m {
                        js[g * m + a] += z * bk[g * m + a];
                    }
                }
            }
        }
        weight * energy
    }

    /// Measure each bounce relative to the energy of the *full* signals (`e1`, `e2`:
    /// `sum ||E o S||_w^2` over every one-bounce and second-bounce signal), and add the
    /// energy the basis cannot hold (`||(I - Q Q^T) (E o S)||_w^2`, a constant in T), so that
    /// the cost is the relative error of the reconstructed spectra themselves:
    /// `sum ||Q T (u o v) - E o S||_w^2 / sum ||E o S||_w^2` (by Pythagoras, the in-basis
    /// residual and the out-of-basis remainder are w-orthogonal). This cost is comparable
    /// across m, which the nested fit of [`crate::fit`] needs: its targets do not change
    /// with the basis.
    pub fn with_full_energy(mut self, e1: f64, e2: f64) -> Objective {
        let energy = |x: &DMatrix<f64>| match &self.metric {
            Some(h) => (h * x).norm_squared(),
            None => x.norm_squared(),
        };
        let p1: f64 = self.one.iter().map(|b| energy(&b.targets)).sum();
        let p2: f64 = self.two.iter().map(|b| energy(&b.targets)).sum();
        if e1 > 0.0 {
            self.one_scale = 1.0 / e1;
            self.one_offset = ((e1 - p1) / e1).max(0.0);
        }
        if e2 > 0.0 && !self.two.is_empty() {
            self.two_scale = 1.0 / e2;
            self.two_offset = ((e2 - p2) / e2).max(0.0);
        }
        self
    }

    /// The constant part of the cost: `one_offset + w2 two_offset`.
    pub fn offset(&self) -> f64 {
        self.one_offset + self.two_bounce_weight * self.two_offset
    }

    /// `(H^T H r, ||H r||^2)`: with a metric the gradient formulas hold with `r` replaced
    /// by `H^T H r` (since `d ||H r||^2 = 2 (H^T H r) . dr`).
    fn measured(&self, r: DMatrix<f64>) -> (DMatrix<f64>, f64) {
        match &self.metric {
            None => {
                let e = r.norm_squared();
                (r, e)
            }
            Some(h) => {
                let hr = h * &r;
                let e = hr.norm_squared();
                (h.transpose() * hr, e)
            }
        }
    }

    /// The objective at `t`, and its gradient when `want_gradient`. `None` when T is
    /// singular or anything is not finite (callers treat that as "infinitely bad").
    pub fn evaluate(
        &self,
        t: &DMatrix<f64>,
        want_gradient: bool,
    ) -> Option<(Evaluation, Option<DMatrix<f64>>)> {
        let m = self.m;
        if want_gradient && self.has_perceptual() {
            // d cost / dT = T^-T (d cost / dD) for the relative step dT = T D
            let (ev, _) = self.evaluate(t, false)?;
            let ne = self.normal_equations(t)?;
            let p = t.clone().try_inverse()?;
            let g = p.transpose() * DMatrix::from_row_slice(m, m, ne.jtr.as_slice()) * 2.0;
            return Some((ev, Some(g)));
        }
        let p = t.clone().try_inverse()?;
        let svd = t.clone().svd(want_gradient, want_gradient);
        let sv = &svd.singular_values;
        let (imax, imin) = (sv.imax(), sv.imin());
        let (smax, smin) = (sv[imax], sv[imin]);
        if !(smin > 0.0) || !smax.is_finite() {
            return None;
        }
        let cond = smax / smin;
        let mut ga = DMatrix::<f64>::zeros(m, m);
        let mut gb = DMatrix::<f64>::zeros(m, m);
        let w1 = self.one_scale;
        let w2 = self.two_scale * self.two_bounce_weight;

        let mut one_energy = 0.0;
        for block in &self.one {
            let u = &p * &block.light;
            let v = &p * &block.materials;
            let w = scale_rows(&v, &u);
            let (r, e) = self.measured(t * &w - &block.targets);
            one_energy += e;
            if want_gradient {
                let z = t.tr_mul(&r);
                let s = row_sums(&z.component_mul(&v));
                ga += (&r * w.transpose()) * w1;
                gb += (&s * u.transpose() + scale_rows(&z, &u) * v.transpose()) * w1;
            }
        }

        let mut two_energy = 0.0;
        for block in &self.two {
            let u = &p * &block.light;
            match &block.inputs {
                PairInputs::Explicit { left, right } => {
                    let vl = &p * left;
                    let vr = &p * right;
                    let h = vl.component_mul(&vr);
                    let w = scale_rows(&h, &u);
                    let (r, e) = self.measured(t * &w - &block.targets);
                    two_energy += e;
                    if want_gradient {
                        let z = t.tr_mul(&r);
                        let s = row_sums(&z.component_mul(&h));
                        let zu = scale_rows(&z, &u);
                        ga += (&r * w.transpose()) * w2;
                        gb += (&s * u.transpose()
                            + zu.component_mul(&vl) * vr.transpose()
                            + zu.component_mul(&vr) * vl.transpose())
                            * w2;
                    }
                }
                PairInputs::Compressed { ys } => {
                    let c = p_times_stack(&p, ys);
                    let h = sandwich_diagonals(&p, &c);
                    let w = scale_rows(&h, &u);
                    let (r, e) = self.measured(t * &w - &block.targets);
                    two_energy += e;
                    if want_gradient {
                        let py: Vec<DMatrix<f64>> = (0..ys.len())
                            .map(|k| c.columns(k * m, m).into_owned())
                            .collect();
                        let z = t.tr_mul(&r);
                        let s = row_sums(&z.component_mul(&h));
                        let zu = scale_rows(&z, &u);
                        let mut acc = DMatrix::<f64>::zeros(m, m);
                        for (k, pyk) in py.iter().enumerate() {
                            acc += scale_rows(pyk, &zu.column(k).into_owned());
                        }
                        ga += (&r * w.transpose()) * w2;
                        gb += (&s * u.transpose() + acc * p.transpose() * 2.0) * w2;
                    }
                }
            }
        }

        for block in &self.perceptual_one {
            one_energy += self.perceptual_block(block, t, &p, 1.0, None);
        }
        for block in &self.perceptual_two {
            two_energy += self.perceptual_block(block, t, &p, 1.0, None);
        }
        let excess = (cond / self.max_cond).ln();
        let penalty = if excess > 0.0 {
            self.cond_penalty * excess * excess
        } else {
            0.0
        };
        let one_bounce = one_energy * self.one_scale + self.one_offset;
        let two_bounce = two_energy * self.two_scale + self.two_offset;
        let total = one_bounce + self.two_bounce_weight * two_bounce + penalty;
        if !total.is_finite() {
            return None;
        }
        let grad = if want_gradient {
            let mut g = ga * 2.0 - p.transpose() * gb * 2.0;
            if excess > 0.0 {
                let (u, vt) = (svd.u.as_ref()?, svd.v_t.as_ref()?);
                let dlog =
                    u.column(imax) * vt.row(imax) / smax - u.column(imin) * vt.row(imin) / smin;
                g += dlog * (2.0 * self.cond_penalty * excess);
            }
            if g.iter().any(|x| !x.is_finite()) {
                return None;
            }
            Some(g)
        } else {
            None
        };
        Some((
            Evaluation {
                one_bounce,
                two_bounce,
                penalty,
                cond,
                total,
            },
            grad,
        ))
    }
}

impl Objective {
    /// Number of residuals of [`Objective::residuals`].
    pub fn residual_count(&self) -> usize {
        let one: usize = self.one.iter().map(|b| b.targets.ncols()).sum();
        let two: usize = self.two.iter().map(|b| b.targets.ncols()).sum();
        self.m * (one + two) + 2
    }

    /// The objective as a least-squares problem: a residual vector whose squared norm is
    /// `evaluate(t).total`, and (when asked) its Jacobian with respect to T flattened
    /// column-major (`T[(a, b)]` is parameter `a + b m`). Rows: every residual of every
    /// one-bounce block, scaled by `sqrt(one_scale)`, then every second-bounce residual scaled
    /// by `sqrt(w2 two_scale)`, then `sqrt(rho) max(0, ln(cond / max_cond))`, then the
    /// constant `sqrt(offset)` (energy outside the basis, zero Jacobian). `None` for a
    /// perceptual objective (use [`Objective::normal_equations`]).
    ///
    /// Column (a, b) of one residual's Jacobian (derivatives of `dP = -P dT P`):
    /// one bounce `e_a w_b - A[:, a] u_b - B[:, a] v_b` with `A = T diag(v) P`,
    /// `B = T diag(u) P`; second bounce (compressed) `e_a w_b - A[:, a] u_b -
    /// 2 T diag(u o P[:, a]) M[:, b]` with `A = T diag(h) P`, `M = P Y P^T`.
    pub fn residuals(
        &self,
        t: &DMatrix<f64>,
        want_jacobian: bool,
    ) -> Option<(DVector<f64>, Option<DMatrix<f64>>)> {
        if self.has_perceptual() {
            return None;
        }
        let m = self.m;
        let mm = m * m;
        let p = t.clone().try_inverse()?;
        let rows = self.residual_count();
        let mut res = DVector::<f64>::zeros(rows);
        let mut jac = if want_jacobian {
            Some(DMatrix::<f64>::zeros(rows, mm))
        } else {
            None
        };
        let mut row = 0;
        // Small m x m products are written as loops: for m <= 12 a general GEMM spends more
        // time packing than multiplying.
        let mut a_mat = DMatrix::<f64>::zeros(m, m);
        let mut b_mat = DMatrix::<f64>::zeros(m, m);
        let mut c_mat = DMatrix::<f64>::zeros(m, m);
        let s1 = self.one_scale.sqrt();
        for block in &self.one {
            let u = &p * &block.light;
            if want_jacobian {
                t_diag_p(t, u.as_slice(), &p, &mut b_mat);
            }
            for k in 0..block.materials.ncols() {
                let v = small_mul_vec(&p, block.materials.column(k).as_slice());
                let w: Vec<f64> = (0..m).map(|g| u[g] * v[g]).collect();
                let r = residual(t, &w, block.targets.column(k).as_slice());
                for g in 0..m {
                    res[row + g] = s1 * r[g];
                }
                if let Some(j) = jac.as_mut() {
                    t_diag_p(t, &v, &p, &mut a_mat);
                    let js = j.as_mut_slice();
                    let (am, bm) = (a_mat.as_slice(), b_mat.as_slice());
                    for b in 0..m {
                        for a in 0..m {
                            let col =
                                &mut js[(a + b * m) * rows + row..(a + b * m) * rows + row + m];
                            let (ama, bma) = (&am[a * m..(a + 1) * m], &bm[a * m..(a + 1) * m]);
                            for g in 0..m {
                                col[g] = -s1 * (ama[g] * u[b] + bma[g] * v[b]);
                            }
                            col[a] += s1 * w[b];
                        }
                    }
                }
                self.apply_metric(&mut res, jac.as_mut(), row);
                row += m;
            }
        }
        let s2 = (self.two_scale * self.two_bounce_weight).sqrt();
        let mut x = vec![0.0; m * mm];
        for block in &self.two {
            let u = &p * &block.light;
            match &block.inputs {
                PairInputs::Compressed { ys } => {
                    for (k, y) in ys.iter().enumerate() {
                        // M = P Y P^T, h = diag(M)
                        small_mul(&p, y, &mut c_mat);
                        let mut mk = DMatrix::<f64>::zeros(m, m);
                        for cc in 0..m {
                            for rr in 0..m {
                                let mut acc = 0.0;
                                for q in 0..m {
                                    acc += c_mat[(rr, q)] * p[(cc, q)];
                                }
                                mk[(rr, cc)] = acc;
                            }
                        }
                        let h: Vec<f64> = (0..m).map(|g| mk[(g, g)]).collect();
                        let w: Vec<f64> = (0..m).map(|g| u[g] * h[g]).collect();
                        let r = residual(t, &w, block.targets.column(k).as_slice());
                        for g in 0..m {
                            res[row + g] = s2 * r[g];
                        }
                        if let Some(j) = jac.as_mut() {
                            t_diag_p(t, &h, &p, &mut a_mat);
                            // X(g, a, b) = 2 sum_c T[g,c] u_c P[c,a] M[c,b]  (m^4, slices)
                            x.iter_mut().for_each(|v| *v = 0.0);
                            let (ts, ps, ms) = (t.as_slice(), p.as_slice(), mk.as_slice());
                            for c in 0..m {
                                let tc = &ts[c * m..(c + 1) * m];
                                let uc2 = 2.0 * u[c];
                                for b in 0..m {
                                    let mcb = uc2 * ms[c + b * m];
                                    for a in 0..m {
                                        let z = ps[c + a * m] * mcb;
                                        let xs = &mut x[(a + b * m) * m..(a + b * m + 1) * m];
                                        for (xv, tv) in xs.iter_mut().zip(tc) {
                                            *xv += tv * z;
                                        }
                                    }
                                }
                            }
                            let js = j.as_mut_slice();
                            let am = a_mat.as_slice();
                            for b in 0..m {
                                for a in 0..m {
                                    let base = (a + b * m) * m;
                                    let col = &mut js
                                        [(a + b * m) * rows + row..(a + b * m) * rows + row + m];
                                    let ama = &am[a * m..(a + 1) * m];
                                    for g in 0..m {
                                        col[g] = -s2 * (ama[g] * u[b] + x[base + g]);
                                    }
                                    col[a] += s2 * w[b];
                                }
                            }
                        }
                        self.apply_metric(&mut res, jac.as_mut(), row);
                        row += m;
                    }
                }
                PairInputs::Explicit { left, right } => {
                    for k in 0..left.ncols() {
                        let vl = small_mul_vec(&p, left.column(k).as_slice());
                        let vr = small_mul_vec(&p, right.column(k).as_slice());
                        let h: Vec<f64> = (0..m).map(|g| vl[g] * vr[g]).collect();
                        let w: Vec<f64> = (0..m).map(|g| u[g] * h[g]).collect();
                        let r = residual(t, &w, block.targets.column(k).as_slice());
                        for g in 0..m {
                            res[row + g] = s2 * r[g];
                        }
                        if let Some(j) = jac.as_mut() {
                            t_diag_p(t, &h, &p, &mut a_mat);
                            let ul: Vec<f64> = (0..m).map(|g| u[g] * vl[g]).collect();
                            let ur: Vec<f64> = (0..m).map(|g| u[g] * vr[g]).collect();
                            t_diag_p(t, &ul, &p, &mut b_mat);
                            t_diag_p(t, &ur, &p, &mut c_mat);
                            for b in 0..m {
                                for a in 0..m {
                                    let mut col = j.column_mut(a + b * m);
                                    for g in 0..m {
                                        col[row + g] = -s2
                                            * (a_mat[(g, a)] * u[b]
                                                + c_mat[(g, a)] * vl[b]
                                                + b_mat[(g, a)] * vr[b]);
                                    }
                                    col[row + a] += s2 * w[b];
                                }
                            }
                        }
                        self.apply_metric(&mut res, jac.as_mut(), row);
                        row += m;
                    }
                }
            }
        }
        // conditioning penalty as one more residual
        let svd = t.clone().svd(true, true);
        let sv = &svd.singular_values;
        let (imax, imin) = (sv.imax(), sv.imin());
        let (smax, smin) = (sv[imax], sv[imin]);
        if !(smin > 0.0) {
            return None;
        }
        let excess = (smax / smin / self.max_cond).ln();
        let sr = self.cond_penalty.sqrt();
        res[row + 1] = self.offset().sqrt();
        if excess > 0.0 {
            res[row] = sr * excess;
            if let Some(j) = jac.as_mut() {
                let (uu, vt) = (svd.u.as_ref()?, svd.v_t.as_ref()?);
                let dlog =
                    uu.column(imax) * vt.row(imax) / smax - uu.column(imin) * vt.row(imin) / smin;
                for (c, x) in dlog.iter().enumerate() {
                    j[(row, c)] = sr * x;
                }
            }
        }
        if res.iter().any(|x| !x.is_finite())
            || jac
                .as_ref()
                .is_some_and(|j| j.iter().any(|x| !x.is_finite()))
        {
            return None;
        }
        Some((res, jac))
    }
}

impl Objective {
    /// Replace rows `row..row + m` of the residuals (and Jacobian) by H times themselves.
    fn apply_metric(&self, res: &mut DVector<f64>, jac: Option<&mut DMatrix<f64>>, row: usize) {
        let Some(h) = &self.metric else { return };
        let m = self.m;
        let r = h * res.rows(row, m);
        res.rows_mut(row, m).copy_from(&r);
        if let Some(j) = jac {
            let block = h * j.rows(row, m);
            j.rows_mut(row, m).copy_from(&block);
        }
    }
}

/// `[P Y_1, ..., P Y_K]` (m x mK) by one GEMM.
fn p_times_stack(p: &DMatrix<f64>, ys: &[DMatrix<f64>]) -> DMatrix<f64> {
    let m = p.nrows();
    let mut stack = DMatrix::<f64>::zeros(m, m * ys.len());
    for (k, y) in ys.iter().enumerate() {
        stack.columns_mut(k * m, m).copy_from(y);
    }
    p * stack
}

/// `[P Y_1 P^T, ..., P Y_K P^T]` (m x mK) by two GEMMs, from `C = [P Y_1, ...]`: since each
/// Y is symmetric, `P Y P^T = P (P Y)^T`.
fn sandwich_stack(p: &DMatrix<f64>, c: &DMatrix<f64>) -> DMatrix<f64> {
    let m = p.nrows();
    let count = c.ncols() / m.max(1);
    let mut ct = DMatrix::<f64>::zeros(m, c.ncols());
    for k in 0..count {
        ct.columns_mut(k * m, m)
            .copy_from(&c.columns(k * m, m).transpose());
    }
    p * ct
}

/// `diag(P Y_k P^T)` for every k, from `C = [P Y_1, ...]`: `h_k[g] = sum_q C_k[g, q] P[g, q]`.
fn sandwich_diagonals(p: &DMatrix<f64>, c: &DMatrix<f64>) -> DMatrix<f64> {
    let m = p.nrows();
    let count = c.ncols() / m.max(1);
    let mut h = DMatrix::<f64>::zeros(m, count);
    for k in 0..count {
        for q in 0..m {
            let cq = c.column(k * m + q);
            let pq = p.column(q);
            for g in 0..m {
                h[(g, k)] += cq[g] * pq[g];
            }
        }
    }
    h
}

/// `out = T diag(d) P` (m x m, loops).
fn t_diag_p(t: &DMatrix<f64>, d: &[f64], p: &DMatrix<f64>, out: &mut DMatrix<f64>) {
    let m = t.nrows();
    out.fill(0.0);
    let (ts, ps, os) = (t.as_slice(), p.as_slice(), out.as_mut_slice());
    for a in 0..m {
        let oa = &mut os[a * m..(a + 1) * m];
        for c in 0..m {
            let z = d[c] * ps[c + a * m];
            for (o, tv) in oa.iter_mut().zip(&ts[c * m..(c + 1) * m]) {
                *o += tv * z;
            }
        }
    }
}

/// `out = A B` for small square matrices (loops).
fn small_mul(a: &DMatrix<f64>, b: &DMatrix<f64>, out: &mut DMatrix<f64>) {
    let m = a.nrows();
    out.fill(0.0);
    for c in 0..m {
        for k in 0..m {
            let z = b[(k, c)];
            for g in 0..m {
                out[(g, c)] += a[(g, k)] * z;
            }
        }
    }
}

/// `out = A x` for a small square A (loops, no allocation).
fn mul_vec_into(a: &DMatrix<f64>, x: &[f64], out: &mut [f64]) {
    let m = a.nrows();
    out.iter_mut().for_each(|o| *o = 0.0);
    let s = a.as_slice();
    for (k, &z) in x.iter().enumerate() {
        for (o, av) in out.iter_mut().zip(&s[k * m..(k + 1) * m]) {
            *o += av * z;
        }
    }
}

/// `A x` for a small square A (loops).
fn small_mul_vec(a: &DMatrix<f64>, x: &[f64]) -> Vec<f64> {
    let m = a.nrows();
    let mut out = vec![0.0; m];
    for (k, &z) in x.iter().enumerate() {
        for g in 0..m {
            out[g] += a[(g, k)] * z;
        }
    }
    out
}

/// `T w - c`.
fn residual(t: &DMatrix<f64>, w: &[f64], c: &[f64]) -> Vec<f64> {
    let mut r: Vec<f64> = c.iter().map(|x| -x).collect();
    for (k, &z) in w.iter().enumerate() {
        for g in 0..r.len() {
            r[g] += t[(g, k)] * z;
        }
    }
    r
}

/// Penalty strength rho. Costs are relative energies (typically 1e-5..1e-2), so rho = 10
/// makes exceeding `max_cond` by 1 % cost about 1e-3, more than any residual gain seen, while
/// leaving the objective smooth enough for Levenberg-Marquardt (and the L-BFGS reference).
pub const DEFAULT_COND_PENALTY: f64 = 10.0;

/// `diag(s) x`: row r of x times s[r].
fn scale_rows(x: &DMatrix<f64>, s: &DVector<f64>) -> DMatrix<f64> {
    let mut out = x.clone();
    for (r, mut row) in out.row_iter_mut().enumerate() {
        row *= s[r];
    }
    out
}

fn row_sums(x: &DMatrix<f64>) -> DVector<f64> {
    DVector::from_iterator(x.nrows(), x.row_iter().map(|r| r.sum()))
}

/// 2-norm condition number of a square matrix (infinity when singular).
pub fn condition_number(t: &DMatrix<f64>) -> f64 {
    let sv = t.clone().svd(false, false).singular_values;
    let (smax, smin) = (sv.max(), sv.min());
    if smin > 0.0 {
        smax / smin
    } else {
        f64::INFINITY
    }
}

/// The Gauss-Newton model of the objective at one T, in *relative* coordinates: the step is
/// `T -> T (I + D)`, and `D` (m x m) is flattened row-major (`D[(g, a)]` is parameter
/// `g m + a`). See [`Objective::normal_equations`].
#[derive(Clone, Debug)]
pub struct NormalEquations {
    /// The objective at T (`||r||^2`, i.e. [`Evaluation::total`]).
    pub cost: f64,
    /// `J^T J` (m^2 x m^2) of the residuals with respect to D.
    pub jtj: DMatrix<f64>,
    /// `J^T r` (m^2).
    pub jtr: DVector<f64>,
}

impl Objective {
    /// `J^T J`, `J^T r` and `||r||^2` of [`Objective::residuals`] with respect to a
    /// *relative* step `dT = T D`, without forming J.
    ///
    /// With `dT = T D` we get `dP = -D P`, and for every residual `r = T w - c` (one bounce
    /// `w = u o v`, second bounce `w = u o diag(M)`, `M = P Y P^T`):
    ///
    /// ```text
    /// dr = T z,   z_g = sum_a D[g, a] B[g, a],
    /// B[g, a] = w_a - u_a v_g - u_g v_a                  (one bounce)
    /// B[g, a] = w_a - u_a M_gg - 2 u_g M_ag              (second bounce, compressed)
    /// B[g, a] = w_a - u_a h_g - u_g (l_a r_g + l_g r_a)  (second bounce, explicit pair l, r)
    /// ```
    ///
    /// so a residual's Jacobian is `V S` with `V = H T` (H the metric) shared by every residual
    /// and `S` (m x m^2) nonzero only at `(g, (g, a)) = B[g, a]`. Hence
    /// `J^T J[(g, a), (g', a')] = (V^T V)[g, g'] sum_k s_k B_k[g, a] B_k[g', a']`: one
    /// GEMM of the stacked `vec B_k` (m^2 x K), O(K m^4) instead of the O(K m^5) of forming
    /// the m K x m^2 Jacobian and its normal matrix (K = number of residual columns).
    /// `J^T r[(g, a)] = sum_k s_k B_k[g, a] (V^T H r_k)_g`. The conditioning penalty adds
    /// its rank-one term with gradient `T^T d(ln cond)/dT`. Same point, same residuals: the
    /// Gauss-Newton step in D is the Gauss-Newton step in T mapped by `dT = T D`.
    pub fn normal_equations(&self, t: &DMatrix<f64>) -> Option<NormalEquations> {
        let m = self.m;
        let mm = m * m;
        let p = t.clone().try_inverse()?;
        let v = match &self.metric {
            Some(h) => h * t,
            None => t.clone(),
        };
        let hth: Option<DMatrix<f64>> = self.metric.as_ref().map(|h| h.transpose() * h);
        let vtv = v.transpose() * &v;
        let vt = t.transpose();
        let cols: usize = self
            .one
            .iter()
            .map(|b| b.targets.ncols())
            .chain(self.two.iter().map(|b| b.targets.ncols()))
            .sum();
        let mut bmat = DMatrix::<f64>::zeros(mm, cols);
        let mut jtr = DVector::<f64>::zeros(mm);
        let mut cost = 0.0;
        let mut col = 0;
        let mut bk = vec![0.0; mm];
        // one residual column: scale s = sqrt(weight); writes vec(B) and the gradient
        let mut hr = vec![0.0; m];
        let mut zr = vec![0.0; m];
        let mut emit = |bk: &[f64], r: &[f64], weight: f64, col: &mut usize| -> f64 {
            match &hth {
                Some(g) => mul_vec_into(g, r, &mut hr),
                None => hr.copy_from_slice(r),
            }
            // T^T (H^T H r), and ||H r||^2 = r . H^T H r
            mul_vec_into(&vt, &hr, &mut zr);
            let energy: f64 = r.iter().zip(&hr).map(|(a, b)| a * b).sum();
            let s = weight.sqrt();
            let out = &mut bmat.as_mut_slice()[*col * mm..(*col + 1) * mm];
            for (o, b) in out.iter_mut().zip(bk) {
                *o = s * b;
            }
            let js = jtr.as_mut_slice();
            for g in 0..m {
                let z = weight * zr[g];
                for a in 0..m {
                    js[g * m + a] += z * bk[g * m + a];
                }
            }
            *col += 1;
            weight * energy
        };
        let w1 = self.one_scale;
        for block in &self.one {
            let u = small_mul_vec(&p, block.light.as_slice());
            for k in 0..block.materials.ncols() {
                let vv = small_mul_vec(&p, block.materials.column(k).as_slice());
                let w: Vec<f64> = (0..m).map(|g| u[g] * vv[g]).collect();
                let r = residual(t, &w, block.targets.column(k).as_slice());
                for g in 0..m {
                    for a in 0..m {
                        bk[g * m + a] = w[a] - u[a] * vv[g] - u[g] * vv[a];
                    }
                }
                cost += emit(&bk, &r, w1, &mut col);
            }
        }
        let w2 = self.two_scale * self.two_bounce_weight;
        let mut mk = DMatrix::<f64>::zeros(m, m);
        for block in &self.two {
            let u = small_mul_vec(&p, block.light.as_slice());
            match &block.inputs {
                PairInputs::Compressed { ys } => {
                    let all_m = sandwich_stack(&p, &p_times_stack(&p, ys));
                    for k in 0..ys.len() {
                        mk.copy_from(&all_m.columns(k * m, m));
                        let h: Vec<f64> = (0..m).map(|g| mk[(g, g)]).collect();
                        let w: Vec<f64> = (0..m).map(|g| u[g] * h[g]).collect();
                        let r = residual(t, &w, block.targets.column(k).as_slice());
                        for g in 0..m {
                            for a in 0..m {
                                bk[g * m + a] = w[a] - u[a] * h[g] - 2.0 * u[g] * mk[(a, g)];
                            }
                        }
                        cost += emit(&bk, &r, w2, &mut col);
                    }
                }
                PairInputs::Explicit { left, right } => {
                    for k in 0..left.ncols() {
                        let vl = small_mul_vec(&p, left.column(k).as_slice());
                        let vr = small_mul_vec(&p, right.column(k).as_slice());
                        let h: Vec<f64> = (0..m).map(|g| vl[g] * vr[g]).collect();
                        let w: Vec<f64> = (0..m).map(|g| u[g] * h[g]).collect();
                        let r = residual(t, &w, block.targets.column(k).as_slice());
                        for g in 0..m {
                            for a in 0..m {
                                bk[g * m + a] =
                                    w[a] - u[a] * h[g] - u[g] * (vl[a] * vr[g] + vl[g] * vr[a]);
                            }
                        }
                        cost += emit(&bk, &r, w2, &mut col);
                    }
                }
            }
        }
        let mut pcols: Vec<f64> = Vec::new();
        for (blocks, weight) in [(&self.perceptual_one, w1), (&self.perceptual_two, w2)] {
            for block in blocks {
                cost += self.perceptual_block(block, t, &p, weight, Some((&mut pcols, &mut jtr)));
            }
        }
        let bt = bmat.transpose();
        let mut jtj = &bmat * &bt; // a GEMM (nalgebra's tr_mul is a dot loop)
        {
            let js = jtj.as_mut_slice();
            for gp in 0..m {
                for ap in 0..m {
                    let c = gp * m + ap;
                    let colv = &mut js[c * mm..(c + 1) * mm];
                    for g in 0..m {
                        let wv = vtv[(g, gp)];
                        for x in &mut colv[g * m..(g + 1) * m] {
                            *x *= wv;
                        }
                    }
                }
            }
        }
        if !pcols.is_empty() {
            let pm = DMatrix::from_vec(mm, pcols.len() / mm, pcols);
            jtj += &pm * pm.transpose();
        }
        // conditioning penalty, one more residual
        let svd = t.clone().svd(true, true);
        let sv = &svd.singular_values;
        let (imax, imin) = (sv.imax(), sv.imin());
        let (smax, smin) = (sv[imax], sv[imin]);
        if !(smin > 0.0) || !smax.is_finite() {
            return None;
        }
        let excess = (smax / smin / self.max_cond).ln();
        if excess > 0.0 {
            let sr = self.cond_penalty.sqrt();
            let (uu, vvt) = (svd.u.as_ref()?, svd.v_t.as_ref()?);
            let dlog =
                uu.column(imax) * vvt.row(imax) / smax - uu.column(imin) * vvt.row(imin) / smin;
            let rel = t.transpose() * dlog; // d/dD = T^T d/dT
            let jp: Vec<f64> = (0..mm).map(|i| sr * rel[(i / m, i % m)]).collect();
            let rp = sr * excess;
            cost += rp * rp;
            for i in 0..mm {
                jtr[i] += rp * jp[i];
                for j in 0..mm {
                    jtj[(i, j)] += jp[i] * jp[j];
                }
            }
        }
        cost += self.offset();
        if !cost.is_finite() || jtr.iter().any(|x| !x.is_finite()) {
            return None;
        }
        Some(NormalEquations { cost, jtj, jtr })
    }
}
