//! Material textures: the values of each palette entry packed into texture layers (value i
//! in slot i % p of layer i / p, unused slots zero) and uploaded as one 2D array texture,
//! layer-major. Float formats have one value per channel; the half-float packing
//! (`rgba32ui-h8`) has eight per texel, slot s in channel s / 2 (low 16 bits for even s, high
//! for odd), as `unpack2x16float` / `unpackHalf2x16` read them.

use crate::representation::{Packing, TexelFormat};
use wgpu::util::DeviceExt;

/// The IEEE half-float bits of `x`, rounded to nearest, ties to even (the `half` crate).
pub fn f16_bits(x: f32) -> u16 {
    half::f16::from_f32(x).to_bits()
}

/// Two values as one `u32` of the half-float packing: `lo` in bits 0..16, `hi` in 16..32.
pub fn pack_half2(lo: f32, hi: f32) -> u32 {
    u32::from(f16_bits(lo)) | (u32::from(f16_bits(hi)) << 16)
}

/// The bytes of one texel of `format` holding `slots` (at most `format.max_per_texel()`
/// values; missing slots are zero).
fn texel_bytes(format: TexelFormat, slots: &[f32], out: &mut Vec<u8>) {
    let slot = |i: usize| slots.get(i).copied().unwrap_or(0.0);
    match format {
        TexelFormat::Rgba32f => {
            for c in 0..4 {
                out.extend_from_slice(&slot(c).to_le_bytes());
            }
        }
        TexelFormat::Rgba16f => {
            for c in 0..4 {
                out.extend_from_slice(&f16_bits(slot(c)).to_le_bytes());
            }
        }
        TexelFormat::Rgba32uiH8 => {
            for c in 0..4 {
                out.extend_from_slice(&pack_half2(slot(2 * c), slot(2 * c + 1)).to_le_bytes());
            }
        }
    }
}

/// The texel data of a `width` x `height` texture whose texel t shows palette entry
/// `texels[t]`, with `values[e]` the values of entry e (all of one length). Returns the
/// layer-major bytes in the packing's format.
pub fn pack_layers(
    values: &[Vec<f64>],
    texels: &[u32],
    packing: Packing,
    layers: usize,
) -> Vec<u8> {
    let p = packing.per_texel.min(packing.format.max_per_texel());
    let bpt = packing.format.bytes_per_texel() as usize;
    // Each palette entry's texels, converted once: layers x bytes per texel.
    let packed: Vec<Vec<u8>> = values
        .iter()
        .map(|v| {
            let mut bytes = Vec::with_capacity(layers * bpt);
            for l in 0..layers {
                let slots: Vec<f32> = (0..p)
                    .map(|c| v.get(l * p + c).map_or(0.0, |x| *x as f32))
                    .collect();
                texel_bytes(packing.format, &slots, &mut bytes);
            }
            bytes
        })
        .collect();
    let mut out = Vec::with_capacity(layers * texels.len() * bpt);
    for l in 0..layers {
        for &e in texels {
            out.extend_from_slice(&packed[e as usize][l * bpt..(l + 1) * bpt]);
        }
    }
    out
}

/// The value a texel of `format` stores for `x` (f16 rounding for `rgba16f` and the
/// half-float packing).
pub fn stored_value(format: TexelFormat, x: f64) -> f64 {
    match format {
        TexelFormat::Rgba32f => f64::from(x as f32),
        TexelFormat::Rgba16f | TexelFormat::Rgba32uiH8 => {
            f64::from(half::f16::from_f32(x as f32).to_f32())
        }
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

    #[test]
    fn half_bits_round_to_nearest_even() {
        // Known IEEE binary16 bit patterns.
        assert_eq!(f16_bits(1.0), 0x3c00);
        assert_eq!(f16_bits(-2.0), 0xc000);
        assert_eq!(f16_bits(0.5), 0x3800);
        assert_eq!(f16_bits(65504.0), 0x7bff);
        assert_eq!(f16_bits(1.0 / 3.0), 0x3555);
        assert_eq!(f16_bits(2.0f32.powi(-24)), 0x0001); // smallest subnormal
        // 1 + 2^-11 is halfway between 1 and 1 + 2^-10: ties to even (1.0); 1 + 3 * 2^-11
        // is halfway between 1 + 2^-10 (odd) and 1 + 2^-9 (even).
        assert_eq!(f16_bits(1.0 + 2.0f32.powi(-11)), 0x3c00);
        assert_eq!(f16_bits(1.0 + 3.0 * 2.0f32.powi(-11)), 0x3c02);
        assert_eq!(f16_bits(65520.0), 0x7c00); // rounds to infinity
        assert_eq!(pack_half2(1.0, -2.0), 0xc000_3c00);
    }

    #[test]
    fn half_float_packing_layout() {
        // Nine values: layer 0 holds 0..8 (two per channel, low half first), layer 1 value 8.
        let values = vec![(0..9).map(|i| i as f64).collect::<Vec<_>>()];
        let bytes = pack_layers(&values, &[0], Packing::H8, 2);
        assert_eq!(bytes.len(), 32);
        let words: Vec<u32> = bytes
            .chunks(4)
            .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        let h = |x: f32| u32::from(half::f16::from_f32(x).to_bits());
        for c in 0..4 {
            let (lo, hi) = ((2 * c) as f32, (2 * c + 1) as f32);
            assert_eq!(words[c], h(lo) | (h(hi) << 16), "channel {c}");
        }
        assert_eq!(&words[4..], &[h(8.0), 0, 0, 0]);
    }
}
