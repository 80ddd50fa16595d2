//! What a texel carries (RGB, m sharp coefficients, 61 samples), how it is packed into
//! texture layers, and the texture bytes that costs.

use serde::Serialize;
use std::fmt;

/// Number of samples of the full spectral representation (400-700 nm every 5 nm).
pub const SPECTRAL_SAMPLES: usize = 61;

/// Texel format of the material textures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TexelFormat {
    /// Four 16-bit floats per texel (8 bytes).
    Rgba16f,
    /// Four 32-bit floats per texel (16 bytes).
    Rgba32f,
}

impl TexelFormat {
    /// Bytes of one texel.
    pub fn bytes_per_texel(self) -> u64 {
        match self {
            TexelFormat::Rgba16f => 8,
            TexelFormat::Rgba32f => 16,
        }
    }

    /// The wgpu format.
    pub fn wgpu(self) -> wgpu::TextureFormat {
        match self {
            TexelFormat::Rgba16f => wgpu::TextureFormat::Rgba16Float,
            TexelFormat::Rgba32f => wgpu::TextureFormat::Rgba32Float,
        }
    }

    /// `rgba16f` or `rgba32f`.
    pub fn name(self) -> &'static str {
        match self {
            TexelFormat::Rgba16f => "rgba16f",
            TexelFormat::Rgba32f => "rgba32f",
        }
    }
}

/// How values are laid out in texture layers: the format and how many channels per texel
/// hold values (3: the seed's layout, alpha reserved; 4: every channel used).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Packing {
    /// Texel format.
    pub format: TexelFormat,
    /// Values per texel: 3 (alpha reserved) or 4.
    pub per_texel: usize,
}

impl Packing {
    /// Every packing the bench knows, in the order it reports them.
    pub const ALL: [Packing; 4] = [
        Packing {
            format: TexelFormat::Rgba32f,
            per_texel: 3,
        },
        Packing {
            format: TexelFormat::Rgba32f,
            per_texel: 4,
        },
        Packing {
            format: TexelFormat::Rgba16f,
            per_texel: 3,
        },
        Packing {
            format: TexelFormat::Rgba16f,
            per_texel: 4,
        },
    ];

    /// Parses `rgba32f-3`, `rgba16f-4`, ...
    pub fn from_name(name: &str) -> Option<Packing> {
        Packing::ALL
            .into_iter()
            .find(|p| p.to_string() == name.trim().to_ascii_lowercase())
    }

    /// Texture layers needed for `values` values per texel.
    pub fn layers(self, values: usize) -> usize {
        values.div_ceil(self.per_texel)
    }
}

impl fmt::Display for Packing {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}-{}", self.format.name(), self.per_texel)
    }
}

/// What each texel (and each light) carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Representation {
    /// Linear RGB: albedo per texel, emission per light (alpha unused).
    Rgb,
    /// m sharp coefficients, shaded with the generated `sharp_mul` / `sharp_to_rgb`.
    Sharp {
        /// Number of coefficients.
        m: usize,
    },
    /// 61 spectral samples, shaded sample by sample and integrated with a 3 x 61 matrix.
    Spectral,
}

impl Representation {
    /// `rgb`, `sharp` or `spectral`.
    pub fn kind(self) -> &'static str {
        match self {
            Representation::Rgb => "rgb",
            Representation::Sharp { .. } => "sharp",
            Representation::Spectral => "spectral",
        }
    }

    /// Values per texel: 3, m or 61.
    pub fn values(self) -> usize {
        match self {
            Representation::Rgb => 3,
            Representation::Sharp { m } => m,
            Representation::Spectral => SPECTRAL_SAMPLES,
        }
    }

    /// Texture layers under `packing` (RGB always takes one layer).
    pub fn layers(self, packing: Packing) -> usize {
        match self {
            Representation::Rgb => 1,
            _ => packing.layers(self.values()),
        }
    }
}

/// Bytes of the material texture: `width * height * layers * bytes_per_texel`, with
/// `layers = ceil(values / per_texel)` (one for RGB).
///
/// ```
/// use sharp_gpu::{texture_bytes, Packing, Representation, TexelFormat};
/// let p = Packing { format: TexelFormat::Rgba32f, per_texel: 3 };
/// // m = 8 with alpha reserved: three rgba32f layers of 16 bytes.
/// assert_eq!(texture_bytes(Representation::Sharp { m: 8 }, p, 1024, 768), 1024 * 768 * 3 * 16);
/// ```
pub fn texture_bytes(rep: Representation, packing: Packing, width: u32, height: u32) -> u64 {
    u64::from(width)
        * u64::from(height)
        * rep.layers(packing) as u64
        * packing.format.bytes_per_texel()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layer_counts_follow_the_seed() {
        let alpha = Packing::ALL[0];
        let four = Packing::ALL[1];
        let l = |m, p| Representation::Sharp { m }.layers(p);
        assert_eq!((4..=6).map(|m| l(m, alpha)).collect::<Vec<_>>(), [2, 2, 2]);
        assert_eq!((7..=9).map(|m| l(m, alpha)).collect::<Vec<_>>(), [3, 3, 3]);
        assert_eq!(
            (5..=8).map(|m| l(m, four)).collect::<Vec<_>>(),
            [2, 2, 2, 2]
        );
        assert_eq!(Representation::Spectral.layers(four), 16);
        assert_eq!(Representation::Rgb.layers(alpha), 1);
    }

    #[test]
    fn packing_names_round_trip() {
        for p in Packing::ALL {
            assert_eq!(Packing::from_name(&p.to_string()), Some(p));
        }
        assert_eq!(Packing::from_name("rgba8-4"), None);
    }
}
