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
    /// Four 32-bit unsigned integers per texel (16 bytes), each holding two IEEE half floats:
    /// eight values per texel (`sharp_codegen::H8_LAYOUT_NAME`, read by `sharp_fetch_h8`).
    #[serde(rename = "rgba32ui-h8")]
    Rgba32uiH8,
}

impl TexelFormat {
    /// Bytes of one texel.
    pub fn bytes_per_texel(self) -> u64 {
        match self {
            TexelFormat::Rgba16f => 8,
            TexelFormat::Rgba32f | TexelFormat::Rgba32uiH8 => 16,
        }
    }

    /// Most values one texel holds: 4, or 8 for the half-float packing.
    pub fn max_per_texel(self) -> usize {
        match self {
            TexelFormat::Rgba16f | TexelFormat::Rgba32f => 4,
            TexelFormat::Rgba32uiH8 => 8,
        }
    }

    /// The bind group's sample type: unfilterable float, or unsigned integer for the
    /// half-float packing.
    pub fn sample_type(self) -> wgpu::TextureSampleType {
        match self {
            TexelFormat::Rgba16f | TexelFormat::Rgba32f => {
                wgpu::TextureSampleType::Float { filterable: false }
            }
            TexelFormat::Rgba32uiH8 => wgpu::TextureSampleType::Uint,
        }
    }

    /// The WGSL sampled type of the material texture: `f32`, or `u32`.
    pub fn wgsl_sampled_type(self) -> &'static str {
        match self {
            TexelFormat::Rgba16f | TexelFormat::Rgba32f => "f32",
            TexelFormat::Rgba32uiH8 => "u32",
        }
    }

    /// Rank of "cheapest RGB" for the cost baseline: fewer bytes per texel first, float
    /// formats before the integer one at equal bytes.
    pub(crate) fn baseline_rank(self) -> u8 {
        match self {
            TexelFormat::Rgba16f => 0,
            TexelFormat::Rgba32f => 1,
            TexelFormat::Rgba32uiH8 => 2,
        }
    }

    /// The wgpu format.
    pub fn wgpu(self) -> wgpu::TextureFormat {
        match self {
            TexelFormat::Rgba16f => wgpu::TextureFormat::Rgba16Float,
            TexelFormat::Rgba32f => wgpu::TextureFormat::Rgba32Float,
            TexelFormat::Rgba32uiH8 => wgpu::TextureFormat::Rgba32Uint,
        }
    }

    /// `rgba16f`, `rgba32f` or `rgba32ui`.
    pub fn name(self) -> &'static str {
        match self {
            TexelFormat::Rgba16f => "rgba16f",
            TexelFormat::Rgba32f => "rgba32f",
            TexelFormat::Rgba32uiH8 => "rgba32ui",
        }
    }
}

/// How values are laid out in texture layers: the format and how many values per texel
/// (3: the seed's layout, alpha reserved; 4: every channel used; 8: two half floats per
/// channel of an `rgba32uint` texel, [`Packing::H8`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Packing {
    /// Texel format.
    pub format: TexelFormat,
    /// Values per texel: 3 (alpha reserved) or 4; 8 for [`TexelFormat::Rgba32uiH8`].
    pub per_texel: usize,
}

impl Packing {
    /// The half-float packing `rgba32ui-h8`: eight IEEE halves per `rgba32uint` texel,
    /// value `8l + 2c` in the low and `8l + 2c + 1` in the high 16 bits of channel c of
    /// layer l (what `unpack2x16float` returns as `.x` / `.y`).
    pub const H8: Packing = Packing {
        format: TexelFormat::Rgba32uiH8,
        per_texel: 8,
    };

    /// The packing of the RGB rows in `format`: three values (alpha unused), or the
    /// half-float packing.
    pub fn rgb(format: TexelFormat) -> Packing {
        match format {
            TexelFormat::Rgba32uiH8 => Packing::H8,
            _ => Packing {
                format,
                per_texel: 3,
            },
        }
    }

    /// Every value slot of `format` used (four per float texel, eight per half-float texel):
    /// the packing of the spectral rows.
    pub fn full(format: TexelFormat) -> Packing {
        Packing {
            format,
            per_texel: format.max_per_texel(),
        }
    }

    /// Every packing the bench knows, in the order it reports them.
    pub const ALL: [Packing; 5] = [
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
        Packing::H8,
    ];

    /// The packings `sharp bench gpu` and the demo's GPU section run unless told otherwise:
    /// the seed's layout (alpha reserved), four floats per texel, four halves per texel (so
    /// half-float rows have RGB in rgba16f to compare with), eight halves per texel.
    pub const DEFAULT: [Packing; 4] = [
        Packing::ALL[0],
        Packing::ALL[1],
        Packing::ALL[3],
        Packing::H8,
    ];

    /// Parses `rgba32f-3`, `rgba16f-4`, `rgba32ui-h8`, ...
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
        match self.format {
            TexelFormat::Rgba32uiH8 => write!(f, "{}-h{}", self.format.name(), self.per_texel),
            _ => write!(f, "{}-{}", self.format.name(), self.per_texel),
        }
    }
}

/// Where a row's material values live: the layers of an array texture, or the same layers
/// in storage buffers (a layer is a plane of `width * height` elements, row-major; see
/// [`crate::storage`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Storage {
    /// A `texture_2d_array`, read with `textureLoad`.
    Texture,
    /// `array<vec4<f32>>` (or `array<vec4<u32>>` for the half-float packing) storage buffers.
    Buffer,
}

impl Storage {
    /// The name a row gives `packing` stored this way: `rgba32f-4`, or `buffer-rgba32f-4`.
    pub fn packing_name(self, packing: Packing) -> String {
        match self {
            Storage::Texture => packing.to_string(),
            Storage::Buffer => format!("buffer-{packing}"),
        }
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
        assert_eq!(Packing::H8.to_string(), sharp_codegen::H8_LAYOUT_NAME);
        assert_eq!(Packing::rgb(TexelFormat::Rgba32uiH8), Packing::H8);
        assert_eq!(Packing::rgb(TexelFormat::Rgba16f).to_string(), "rgba16f-3");
        assert_eq!(Packing::full(TexelFormat::Rgba32f).to_string(), "rgba32f-4");
    }

    #[test]
    fn half_float_packing_takes_one_texel_for_eight_values() {
        let l = |m| Representation::Sharp { m }.layers(Packing::H8);
        assert_eq!(
            (3..=12).map(l).collect::<Vec<_>>(),
            [1, 1, 1, 1, 1, 1, 2, 2, 2, 2]
        );
        assert_eq!(Representation::Spectral.layers(Packing::H8), 8);
        assert_eq!(
            texture_bytes(Representation::Sharp { m: 8 }, Packing::H8, 4, 2),
            4 * 2 * 16
        );
    }
}
