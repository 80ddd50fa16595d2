//! The path tracer: one function, generic over the colour carrier.
//!
//! Unidirectional path tracing with next-event estimation and multiple importance sampling
//! (power heuristic) between light sampling and cosine-weighted BSDF sampling, Lambertian
//! surfaces, one-sided area lights. Every random number is drawn in a fixed order, and the
//! only quantities that steer a path (sampling, roulette) come from geometry and a scalar
//! albedo stored per material or texel, so all carriers trace identical paths.

use crate::carrier::Carrier;
use crate::math::{Ray, Vec3};
use crate::rng::PathRng;
use crate::scene::{Scene, Surface};
use std::f32::consts::{FRAC_1_PI, PI};

/// Path-length and sampling settings.
#[derive(Clone, Copy, Debug)]
pub struct PathSettings {
    /// Maximum number of path segments, Mitsuba's convention: 1 = only emitters seen
    /// directly, 2 = direct lighting, ... (6 = five bounces).
    pub max_depth: u32,
    /// Bounces before Russian roulette may end a path.
    pub rr_start: u32,
}

impl Default for PathSettings {
    fn default() -> Self {
        Self {
            max_depth: 6,
            rr_start: 3,
        }
    }
}

/// Receives every surface point a path visits, in order (for the carrier-independence test).
pub trait HitRecorder {
    /// Called for each surface hit (and each light sample point that passes visibility).
    fn record(&mut self, p: Vec3);
}

/// A recorder that does nothing (compiled away).
pub struct NoRecorder;
impl HitRecorder for NoRecorder {
    #[inline(always)]
    fn record(&mut self, _: Vec3) {}
}

impl HitRecorder for Vec<[f32; 3]> {
    fn record(&mut self, p: Vec3) {
        self.push(p.to_array());
    }
}

/// One path's result.
pub struct PathSample<C: Carrier> {
    /// Radiance estimate.
    pub radiance: C,
    /// The path's carrier state (hero wavelengths), needed to convert to XYZ.
    pub path: C::Path,
    /// True if the camera ray hit an emitter directly.
    pub primary_hit_emitter: bool,
}

#[inline]
fn power_heuristic(a: f32, b: f32) -> f32 {
    let (a2, b2) = (a * a, b * b);
    if a2 + b2 > 0.0 { a2 / (a2 + b2) } else { 0.0 }
}

/// Cosine-weighted direction around `n` from two uniforms (concentric-free, Malley's method).
#[inline]
fn sample_cosine(n: Vec3, u1: f32, u2: f32) -> (Vec3, f32) {
    let r = u1.sqrt();
    let phi = 2.0 * PI * u2;
    let (s, c) = phi.sin_cos();
    let z = (1.0 - u1).max(0.0).sqrt();
    let (t, b) = n.orthonormal_basis();
    let d = (t * (r * c) + b * (r * s) + n * z).normalized();
    (d, z * FRAC_1_PI)
}

/// Traces one camera ray and returns its radiance estimate in carrier `C`.
#[allow(clippy::too_many_arguments)]
pub fn trace_path<C: Carrier, R: HitRecorder>(
    scene: &Scene,
    tables: &C::Tables,
    camera_ray: Ray,
    u_wavelength: f32,
    rng: &mut PathRng,
    settings: &PathSettings,
    recorder: &mut R,
) -> PathSample<C> {
    let path = C::start_path(tables, u_wavelength);
    let mut radiance = C::zero();
    let mut beta = C::one();
    // Carrier-independent throughput for roulette decisions.
    let mut rr_beta = 1.0f32;
    let mut ray = camera_ray;
    let mut prev_bsdf_pdf = 0.0f32;
    let mut primary_hit_emitter = false;
    let eps = scene.epsilon;

    for depth in 0..settings.max_depth {
        let Some(hit) = scene.bvh.intersect(&ray, 0.0, f32::INFINITY) else {
            break;
        };
        let tri = &scene.bvh.triangles[hit.triangle as usize];
        let p = tri.point(hit.tri.b1, hit.tri.b2);
        recorder.record(p);
        let mat = &scene.materials[tri.material as usize];
        let wo = -ray.dir;

        if let Some(e) = mat.emission {
            let cos_l = tri.normal.dot(wo);
            if cos_l > 0.0 {
                let le = C::lookup(tables, &path, e);
                if depth == 0 {
                    primary_hit_emitter = true;
                    radiance = radiance + beta * le;
                } else {
                    let light_pdf = hit.tri.t * hit.tri.t / (cos_l * scene.emitter_area);
                    radiance = radiance + beta * le * power_heuristic(prev_bsdf_pdf, light_pdf);
                }
            }
        }
        if depth + 1 >= settings.max_depth {
            break;
        }
        // Two-sided shading normal facing the incoming ray.
        let n = if tri.normal.dot(wo) < 0.0 {
            -tri.normal
        } else {
            tri.normal
        };
        let cos_o = n.dot(wo);
        let (albedo, rr_albedo): (C, f32) = match &mat.surface {
            Surface::Black => break,
            Surface::Diffuse { albedo } => (C::lookup(tables, &path, *albedo), mat.rr_albedo),
            Surface::Textured { texture } => {
                let tex = &scene.textures[*texture as usize];
                let i = tex.texel(tri.uv_at(hit.tri.b1, hit.tri.b2));
                (C::lookup(tables, &path, tex.texels[i]), tex.rr_albedo[i])
            }
            Surface::ThinFilm(film) => {
                let d = film.thickness_at(tri.uv_at(hit.tri.b1, hit.tri.b2));
                (
                    C::reflectance_fn(tables, &path, |l| film.reflectance(l, d, cos_o)),
                    film.rr_albedo(),
                )
            }
        };
        let origin = p + n * eps;

        // Next-event estimation: a point on the lights, chosen by area.
        let u_light = rng.next_f32();
        let (u1, u2) = (rng.next_f32(), rng.next_f32());
        if !scene.emitters.is_empty() {
            let em = scene.pick_emitter(u_light);
            let lt = &scene.bvh.triangles[em.triangle as usize];
            let su = u1.sqrt();
            let y = lt.point(su * (1.0 - u2), su * u2);
            let d = y - origin;
            let dist2 = d.dot(d);
            let dist = dist2.sqrt();
            let wi = d / dist;
            let cos_x = n.dot(wi);
            let cos_y = -lt.normal.dot(wi);
            if cos_x > 0.0
                && cos_y > 0.0
                && !scene
                    .bvh
                    .occluded(&Ray { origin, dir: wi }, 0.0, dist * (1.0 - 1e-4))
            {
                recorder.record(y);
                let light_pdf = dist2 / (cos_y * scene.emitter_area);
                let bsdf_pdf = cos_x * FRAC_1_PI;
                let w = power_heuristic(light_pdf, bsdf_pdf);
                let le = C::lookup(tables, &path, em.emission);
                radiance = radiance + beta * albedo * le * (bsdf_pdf / light_pdf * w);
            }
        }

        // Continue by cosine-weighted sampling: f cos / pdf = albedo.
        let (v1, v2) = (rng.next_f32(), rng.next_f32());
        let (wi, pdf) = sample_cosine(n, v1, v2);
        beta = beta * albedo;
        rr_beta *= rr_albedo;
        prev_bsdf_pdf = pdf;

        let u_rr = rng.next_f32();
        if depth + 1 >= settings.rr_start && rr_beta < 1.0 {
            let survive = rr_beta.max(0.05);
            if u_rr >= survive {
                break;
            }
            beta = beta * (1.0 / survive);
            rr_beta /= survive;
        }
        if rr_beta <= 0.0 {
            break;
        }
        ray = Ray { origin, dir: wi };
    }
    PathSample {
        radiance,
        path,
        primary_hit_emitter,
    }
}
