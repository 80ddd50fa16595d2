//! A pinhole camera.

use crate::math::{Ray, Vec3};

/// A pinhole camera looking from `position` towards `look_at`.
#[derive(Clone, Copy, Debug)]
pub struct Camera {
    position: Vec3,
    forward: Vec3,
    right: Vec3,
    up: Vec3,
    /// tan(vertical fov / 2).
    tan_half: f32,
}

impl Camera {
    /// A camera at `position` looking at `look_at` with vertical field of view `vfov_deg`.
    pub fn new(position: Vec3, look_at: Vec3, up: Vec3, vfov_deg: f32) -> Self {
        let forward = (look_at - position).normalized();
        // Right-handed: image right = forward x up.
        let right = forward.cross(up).normalized();
        let up = right.cross(forward);
        Self {
            position,
            forward,
            right,
            up,
            tan_half: (0.5 * vfov_deg.to_radians()).tan(),
        }
    }

    /// The ray through film position (sx, sy) in pixels (origin top-left) of a w x h image.
    #[inline]
    pub fn ray(&self, sx: f32, sy: f32, w: u32, h: u32) -> Ray {
        let aspect = w as f32 / h as f32;
        let px = (2.0 * sx / w as f32 - 1.0) * self.tan_half * aspect;
        let py = (1.0 - 2.0 * sy / h as f32) * self.tan_half;
        let dir = (self.forward + self.right * px + self.up * py).normalized();
        Ray {
            origin: self.position,
            dir,
        }
    }
}
