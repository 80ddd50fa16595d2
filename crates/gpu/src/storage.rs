//! Material values in storage buffers instead of an array texture: the texture's layers as
//! planes of `width * height` four-lane elements (row-major, the bytes
//! [`crate::textures::pack_layers`] makes), split over as few buffers as the adapter's
//! binding limit allows (lavapipe binds at most 128 MiB: 61 samples in f32 at 1024 x 768 take
//! two buffers, in halves one). Buffer k is bound at binding `FIRST_BINDING + k` and holds
//! planes `k * planes_per_buffer ..`.

use crate::representation::TexelFormat;
use std::fmt::Write;
use wgpu::util::DeviceExt;

/// Binding of the first material buffer (0 is the texture's, 1 the scene uniform's).
pub const FIRST_BINDING: u32 = 2;

/// Most storage buffers one fragment shader may bind (WebGPU's default limit).
const MAX_BUFFERS: usize = 8;

/// How the planes of one material set are split over storage buffers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BufferLayout {
    /// Frame width (elements per plane row).
    pub width: u32,
    /// Frame height.
    pub height: u32,
    /// Planes (texture layers) in all.
    pub planes: usize,
    /// Planes in each buffer (the last may hold fewer).
    pub planes_per_buffer: usize,
    /// Element format (16 bytes per element for `rgba32f` and the half-float packing).
    pub format: TexelFormat,
}

impl BufferLayout {
    /// The layout of `planes` planes of `width x height` elements of `format` under a binding
    /// limit of `max_binding` bytes, or why there is none (a plane larger than a binding, or
    /// more buffers than a shader may bind).
    pub fn new(
        width: u32,
        height: u32,
        planes: usize,
        format: TexelFormat,
        max_binding: u64,
    ) -> Result<BufferLayout, String> {
        let plane = u64::from(width) * u64::from(height) * format.bytes_per_texel();
        let per = usize::try_from(max_binding / plane.max(1)).unwrap_or(usize::MAX);
        if per == 0 {
            return Err(format!(
                "one {width}x{height} plane of {format:?} is {plane} bytes, more than the \
                 {max_binding} bytes a storage buffer binding may hold on this adapter"
            ));
        }
        let layout = BufferLayout {
            width,
            height,
            planes,
            planes_per_buffer: per.min(planes.max(1)),
            format,
        };
        if layout.buffers() > MAX_BUFFERS {
            return Err(format!(
                "{planes} planes of {plane} bytes need {} storage buffers, more than {MAX_BUFFERS}",
                layout.buffers()
            ));
        }
        Ok(layout)
    }

    /// Number of buffers.
    pub fn buffers(&self) -> usize {
        self.planes.div_ceil(self.planes_per_buffer)
    }

    /// Elements in one plane.
    pub fn plane_len(&self) -> u64 {
        u64::from(self.width) * u64::from(self.height)
    }

    /// Creates the buffers from the layer-major bytes of [`crate::textures::pack_layers`].
    pub fn upload(&self, device: &wgpu::Device, data: &[u8]) -> Vec<wgpu::Buffer> {
        let chunk =
            (self.plane_len() * self.format.bytes_per_texel()) as usize * self.planes_per_buffer;
        data.chunks(chunk.max(1))
            .map(|bytes| {
                device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("materials"),
                    contents: bytes,
                    usage: wgpu::BufferUsages::STORAGE,
                })
            })
            .collect()
    }

    /// WGSL declarations of the buffers, `materials_0`, `materials_1`, ...
    pub fn wgsl_declarations(&self) -> String {
        let mut s = String::new();
        for k in 0..self.buffers() {
            let _ = writeln!(
                s,
                "@group(0) @binding({}) var<storage, read> materials_{k}: array<vec4<{}>>;",
                FIRST_BINDING + k as u32,
                self.format.wgsl_sampled_type()
            );
        }
        s
    }

    /// The WGSL expression of plane `plane`'s element at index `index` (a `u32` expression).
    pub fn wgsl_element(&self, plane: usize, index: &str) -> String {
        let k = plane / self.planes_per_buffer;
        let offset = (plane % self.planes_per_buffer) as u64 * self.plane_len();
        if offset == 0 {
            format!("materials_{k}[{index}]")
        } else {
            format!("materials_{k}[{offset}u + {index}]")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spectral_planes_split_under_lavapipe_limit() {
        // 16 rgba32f planes at 1024 x 768 are 12,582,912 bytes each; 128 MiB holds 10.
        let l = BufferLayout::new(1024, 768, 16, TexelFormat::Rgba32f, 128 << 20).unwrap();
        assert_eq!((l.planes_per_buffer, l.buffers()), (10, 2));
        assert_eq!(l.wgsl_element(3, "i"), "materials_0[2359296u + i]");
        assert_eq!(l.wgsl_element(10, "i"), "materials_1[i]");
        let h = BufferLayout::new(1024, 768, 8, TexelFormat::Rgba32uiH8, 128 << 20).unwrap();
        assert_eq!((h.planes_per_buffer, h.buffers()), (8, 1));
        assert!(h.wgsl_declarations().contains("array<vec4<u32>>"));
    }

    #[test]
    fn a_plane_larger_than_a_binding_is_refused() {
        let e = BufferLayout::new(4096, 4096, 16, TexelFormat::Rgba32f, 128 << 20).unwrap_err();
        assert!(e.contains("more than the 134217728 bytes"), "{e}");
        let e = BufferLayout::new(2048, 2048, 16, TexelFormat::Rgba32f, 64 << 20).unwrap_err();
        assert!(e.contains("need 16 storage buffers"), "{e}");
    }
}
