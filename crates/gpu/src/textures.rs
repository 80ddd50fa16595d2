//! Material textures: the values of each palette entry packed into texture layers (value i
//! in channel i % p of layer i / p, unused channels zero) and uploaded as one 2D array
//! texture, layer-major.

use crate::representation::{Packing, TexelFormat};
use wgpu::util::DeviceExt;

/// The texel data of a `width` x `height` texture whose texel t shows palette entry
/// `texels[t]`, with `values[e]` the values of entry e (all of one length). Returns the
/// layer-major bytes in the packing's format and the number of layers.
pub fn pack_layers(
    values: &[Vec<f64>],
    texels: &[u32],
    packing: Packing,
    layers: usize,
) -> Vec<u8> {
    let p = packing.per_texel;
    // Each palette entry's texels, converted once: layers x 4 channels.
    let packed: Vec<Vec<[f32; 4]>> = values
        .iter()
        .map(|v| {
            (0..layers)
                .map(|l| {
                    let mut t = [0.0f32; 4];
                    for (c, slot) in t.iter_mut().enumerate().take(p) {
                        if let Some(x) = v.get(l * p + c) {
                            *slot = *x as f32;
                        }
                    }
                    t
                })
                .collect()
        })
        .collect();
    let bpt = packing.format.bytes_per_texel() as usize;
    let mut out = Vec::with_capacity(layers * texels.len() * bpt);
    for l in 0..layers {
        for &e in texels {
            let t = packed[e as usize][l];
            match packing.format {
                TexelFormat::Rgba32f => out.extend_from_slice(bytemuck::cast_slice(&t)),
                TexelFormat::Rgba16f => {
                    for x in t {
                        out.extend_from_slice(&half::f16::from_f32(x).to_bits().to_le_bytes());
                    }
                }
            }
        }
    }
    out
}

/// The value a texel of `format` stores for `x` (f16 rounding for `rgba16f`).
pub fn stored_value(format: TexelFormat, x: f64) -> f64 {
    match format {
        TexelFormat::Rgba32f => f64::from(x as f32),
        TexelFormat::Rgba16f => f64::from(half::f16::from_f32(x as f32).to_f32()),
    }
}

/// Uploads layer-major `data` as a `width` x `height` x `layers` array texture and returns the
/// texture and its `D2Array` view.
pub fn upload(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    format: TexelFormat,
    width: u32,
    height: u32,
    layers: usize,
    data: &[u8],
) -> (wgpu::Texture, wgpu::TextureView) {
    let texture = device.create_texture_with_data(
        queue,
        &wgpu::TextureDescriptor {
            label: Some("materials"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: layers as u32,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: format.wgpu(),
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        data,
    );
    let view = texture.create_view(&wgpu::TextureViewDescriptor {
        dimension: Some(wgpu::TextureViewDimension::D2Array),
        ..Default::default()
    });
    (texture, view)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alpha_reserved_layout() {
        let p = Packing {
            format: TexelFormat::Rgba32f,
            per_texel: 3,
        };
        let values = vec![vec![1.0, 2.0, 3.0, 4.0, 5.0]];
        let bytes = pack_layers(&values, &[0, 0], p, 2);
        let f: &[f32] = bytemuck::cast_slice(&bytes);
        // Layer 0, both texels; then layer 1.
        assert_eq!(&f[..8], &[1.0, 2.0, 3.0, 0.0, 1.0, 2.0, 3.0, 0.0]);
        assert_eq!(&f[8..], &[4.0, 5.0, 0.0, 0.0, 4.0, 5.0, 0.0, 0.0]);
    }

    #[test]
    fn half_bytes() {
        let p = Packing {
            format: TexelFormat::Rgba16f,
            per_texel: 4,
        };
        let bytes = pack_layers(&[vec![1.0]], &[0], p, 1);
        assert_eq!(bytes.len(), 8);
        assert_eq!(u16::from_le_bytes([bytes[0], bytes[1]]), 0x3c00);
        assert_eq!(
            stored_value(TexelFormat::Rgba16f, 1.0 / 3.0),
            0.333251953125
        );
    }
}
