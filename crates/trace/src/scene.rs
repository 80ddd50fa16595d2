//! A scene ready to render: geometry in a BVH, materials, emitters and a camera. Everything
//! here is independent of the colour carrier; colours are ids into a [`SpectrumTable`].
//!
//! [`SpectrumTable`]: crate::carrier::SpectrumTable

use crate::bvh::Bvh;
use crate::camera::Camera;
use crate::math::Vec3;
use crate::mesh::Triangle;

/// A texture of reflectance spectra: each texel is a spectrum id (nearest-texel lookup).
#[derive(Clone, Debug)]
pub struct SpectralTexture {
    /// Texels across.
    pub width: u32,
    /// Texels down.
    pub height: u32,
    /// Spectrum id per texel, row-major.
    pub texels: Vec<u32>,
    /// The carrier-independent roulette albedo of each texel (max reflectance).
    pub rr_albedo: Vec<f32>,
}

impl SpectralTexture {
    /// Texel index at texture coordinates (u, v) in [0, 1] (wrapping).
    #[inline]
    pub fn texel(&self, uv: [f32; 2]) -> usize {
        let x = ((uv[0].rem_euclid(1.0) * self.width as f32) as u32).min(self.width - 1);
        let y = ((uv[1].rem_euclid(1.0) * self.height as f32) as u32).min(self.height - 1);
        (y * self.width + x) as usize
    }
}

/// A thin film over a diffuse substrate: reflectance from the Airy formula at the hit's
/// incidence angle, thickness varying smoothly over the surface.
#[derive(Clone, Copy, Debug)]
pub struct ThinFilm {
    /// Refractive index of the film (1.33 for soapy water).
    pub film_ior: f32,
    /// Refractive index below the film (1.0 for a soap bubble).
    pub substrate_ior: f32,
    /// Thinnest film in nm.
    pub thickness_min_nm: f32,
    /// Thickest film in nm.
    pub thickness_max_nm: f32,
    /// Diffuse reflectance of the substrate (spectrally flat), seen through the film.
    pub base_reflectance: f32,
}

impl ThinFilm {
    /// Film thickness at texture coordinates uv: a smooth swirl between min and max.
    #[inline]
    pub fn thickness_at(&self, uv: [f32; 2]) -> f32 {
        let (u, v) = (uv[0] * std::f32::consts::TAU, uv[1] * std::f32::consts::TAU);
        let s = 0.5 + 0.25 * ((1.3 * u + 0.7 * v).sin() + (1.7 * v - 0.6 * u + 0.5).sin());
        self.thickness_min_nm + (self.thickness_max_nm - self.thickness_min_nm) * s.clamp(0.0, 1.0)
    }

    /// Reflectance at a wavelength for a given thickness and incidence cosine.
    #[inline]
    pub fn reflectance(&self, wavelength_nm: f32, thickness_nm: f32, cos_incidence: f32) -> f32 {
        let r = crate::thin_film::airy_reflectance(
            wavelength_nm,
            thickness_nm,
            cos_incidence,
            self.film_ior,
            self.substrate_ior,
        );
        r + (1.0 - r) * self.base_reflectance
    }

    /// The carrier-independent roulette albedo: the largest possible reflectance.
    pub fn rr_albedo(&self) -> f32 {
        1.0f32.min(0.2 + self.base_reflectance)
    }
}

/// How a surface reflects.
#[derive(Clone, Debug)]
pub enum Surface {
    /// Lambertian with one reflectance spectrum.
    Diffuse {
        /// Spectrum id.
        albedo: u32,
    },
    /// Lambertian with a spectral texture.
    Textured {
        /// Index into `Scene::textures`.
        texture: u32,
    },
    /// Lambertian with a thin-film reflectance computed per hit.
    ThinFilm(ThinFilm),
    /// Reflects nothing (emitters).
    Black,
}

/// A material: a surface and optional emission.
#[derive(Clone, Debug)]
pub struct Material {
    /// Name (from the OBJ or scene file).
    pub name: String,
    /// Reflection.
    pub surface: Surface,
    /// Emission spectrum id (one-sided, along the triangle normal).
    pub emission: Option<u32>,
    /// Carrier-independent scalar used by Russian roulette: the largest reflectance over the
    /// grid (for textures, per texel instead).
    pub rr_albedo: f32,
}

/// One emitting triangle.
#[derive(Clone, Copy, Debug)]
pub struct Emitter {
    /// Index into the BVH's triangles.
    pub triangle: u32,
    /// Emission spectrum id.
    pub emission: u32,
}

/// A renderable scene.
pub struct Scene {
    /// Geometry.
    pub bvh: Bvh,
    /// Materials indexed by `Triangle::material`.
    pub materials: Vec<Material>,
    /// Spectral textures.
    pub textures: Vec<SpectralTexture>,
    /// Emitting triangles.
    pub emitters: Vec<Emitter>,
    /// Cumulative emitter areas (for sampling a point on the lights by area).
    pub emitter_cdf: Vec<f32>,
    /// Total emitting area.
    pub emitter_area: f32,
    /// Camera.
    pub camera: Camera,
    /// Ray offset distance (scaled to the scene's size).
    pub epsilon: f32,
}

impl Scene {
    /// Builds a scene. Emitter normals are turned to face the centre of the scene's bounds, as
    /// OBJ winding is not reliable.
    pub fn new(
        mut triangles: Vec<Triangle>,
        materials: Vec<Material>,
        textures: Vec<SpectralTexture>,
        camera: Camera,
    ) -> Self {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for t in &triangles {
            for v in t.vertices() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        let centre = (lo + hi) * 0.5;
        for t in &mut triangles {
            if materials[t.material as usize].emission.is_some()
                && (centre - t.centroid()).dot(t.normal) < 0.0
            {
                t.normal = -t.normal;
            }
        }
        let bvh = Bvh::build(triangles);
        let mut emitters = Vec::new();
        let mut emitter_cdf = Vec::new();
        let mut area = 0.0f32;
        for (i, t) in bvh.triangles.iter().enumerate() {
            if let Some(e) = materials[t.material as usize].emission {
                emitters.push(Emitter {
                    triangle: i as u32,
                    emission: e,
                });
                area += t.area();
                emitter_cdf.push(area);
            }
        }
        let extent = (hi - lo).length().max(1e-3);
        Self {
            bvh,
            materials,
            textures,
            emitters,
            emitter_cdf,
            emitter_area: area,
            camera,
            epsilon: extent * 1e-5,
        }
    }

    /// Picks an emitter with probability proportional to its area from a uniform `u`.
    #[inline]
    pub fn pick_emitter(&self, u: f32) -> &Emitter {
        let target = u * self.emitter_area;
        let i = self
            .emitter_cdf
            .partition_point(|&c| c <= target)
            .min(self.emitters.len() - 1);
        &self.emitters[i]
    }
}
