//! Triangles: the only primitive. Quads and polygons from OBJ files are fanned into triangles.

use crate::math::{Ray, Vec3};

/// One triangle with its material and texture coordinates.
#[derive(Clone, Copy, Debug)]
pub struct Triangle {
    /// First vertex.
    pub p0: Vec3,
    /// Edge p1 - p0.
    pub e1: Vec3,
    /// Edge p2 - p0.
    pub e2: Vec3,
    /// Unit geometric normal (e1 x e2), oriented as the scene decides.
    pub normal: Vec3,
    /// Index into the scene's materials.
    pub material: u32,
    /// Texture coordinates of the three vertices.
    pub uv: [[f32; 2]; 3],
}

/// A ray-triangle intersection: distance and barycentric coordinates.
#[derive(Clone, Copy, Debug)]
pub struct TriHit {
    /// Ray parameter of the hit.
    pub t: f32,
    /// Barycentric weight of p1.
    pub b1: f32,
    /// Barycentric weight of p2.
    pub b2: f32,
}

impl Triangle {
    /// The triangle (a, b, c) with material `material` and per-vertex uv.
    pub fn new(a: Vec3, b: Vec3, c: Vec3, material: u32, uv: [[f32; 2]; 3]) -> Self {
        let e1 = b - a;
        let e2 = c - a;
        Self {
            p0: a,
            e1,
            e2,
            normal: e1.cross(e2).normalized(),
            material,
            uv,
        }
    }

    /// The three vertices.
    pub fn vertices(&self) -> [Vec3; 3] {
        [self.p0, self.p0 + self.e1, self.p0 + self.e2]
    }

    /// Surface area.
    pub fn area(&self) -> f32 {
        0.5 * self.e1.cross(self.e2).length()
    }

    /// Centroid.
    pub fn centroid(&self) -> Vec3 {
        self.p0 + (self.e1 + self.e2) * (1.0 / 3.0)
    }

    /// Möller-Trumbore intersection for t in (t_min, t_max); two-sided.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<TriHit> {
        let pvec = ray.dir.cross(self.e2);
        let det = self.e1.dot(pvec);
        if det.abs() < 1e-12 {
            return None;
        }
        let inv = 1.0 / det;
        let tvec = ray.origin - self.p0;
        let b1 = tvec.dot(pvec) * inv;
        if !(0.0..=1.0).contains(&b1) {
            return None;
        }
        let qvec = tvec.cross(self.e1);
        let b2 = ray.dir.dot(qvec) * inv;
        if b2 < 0.0 || b1 + b2 > 1.0 {
            return None;
        }
        let t = self.e2.dot(qvec) * inv;
        if t > t_min && t < t_max {
            Some(TriHit { t, b1, b2 })
        } else {
            None
        }
    }

    /// Point at barycentrics (b1, b2).
    #[inline]
    pub fn point(&self, b1: f32, b2: f32) -> Vec3 {
        self.p0 + self.e1 * b1 + self.e2 * b2
    }

    /// Texture coordinates at barycentrics (b1, b2).
    #[inline]
    pub fn uv_at(&self, b1: f32, b2: f32) -> [f32; 2] {
        let b0 = 1.0 - b1 - b2;
        [
            b0 * self.uv[0][0] + b1 * self.uv[1][0] + b2 * self.uv[2][0],
            b0 * self.uv[0][1] + b1 * self.uv[1][1] + b2 * self.uv[2][1],
        ]
    }
}
