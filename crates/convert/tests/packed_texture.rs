//! The packed coefficient texture (`--texture-layout rgba`) holds, lane by lane, what the
//! generated `sharp_fetch` assembles: the layer each `SharpCoefficients` field is fetched from
//! is read from the generated WGSL and GLSL text (not assumed), the texture is decoded channel
//! by channel, and the coefficients rebuilt through that mapping must equal the input exactly.

use exr::prelude::{ReadChannels as _, ReadLayers as _};
use sharp_codegen::{CodegenInput, GlslVersion, Language, Options, generate_with};
use sharp_convert::texture::{CoefficientImage, encode_packed_exr};
use sharp_spectra::Grid;

/// Field declaration order of `struct SharpCoefficients` and, per constructor argument of
/// `sharp_fetch`, the array layer it fetches.
fn fetch_layout(text: &str, fetch_prefix: &str) -> (Vec<String>, Vec<usize>) {
    let body = &text[text.find("struct SharpCoefficients").expect("struct")..];
    let body = &body[..body.find('}').expect("struct end")];
    let fields: Vec<String> = body
        .lines()
        .skip(1)
        .filter_map(|l| {
            let l = l.trim().trim_end_matches([',', ';']);
            // WGSL `c0: vec4<f32>` or GLSL `vec4 c0`.
            l.split_once(':')
                .map(|(n, _)| n.trim().to_string())
                .or_else(|| l.split_whitespace().nth(1).map(str::to_string))
        })
        .collect();
    let f = &text[text.find("sharp_fetch(").expect("fetch helper")..];
    let ret = &f[f.find("return SharpCoefficients(").expect("return")..];
    let ret = &ret[..ret.find(";\n").expect("end")];
    let layers = ret
        .match_indices(fetch_prefix)
        .map(|(i, _)| {
            let args = &ret[i + fetch_prefix.len()..];
            let args = &args[..args.find(')').expect("call end")];
            let layer = args.split(',').nth(2).expect("layer argument");
            layer
                .trim()
                .trim_end_matches(')')
                .parse()
                .expect("layer index")
        })
        .collect();
    (fields, layers)
}

fn input(m: usize) -> CodegenInput {
    CodegenInput {
        bundle_name: "t".into(),
        checksum_hex: "00000000".into(),
        format_version: "1.0".into(),
        grid: Grid::default(),
        space: "srgb-linear".into(),
        to_rgb: [0, 1, 2].map(|r| (0..m).map(|c| (r * m + c) as f64 * 0.01).collect()),
        lights: vec![],
        materials: vec![],
    }
}

#[test]
fn packed_texture_matches_the_generated_fetch_helper_lane_by_lane() {
    for m in [3usize, 4, 5, 6, 8, 9, 12] {
        let (w, h) = (5, 3);
        // Distinct non-zero values: coefficient j of pixel p.
        let data: Vec<f32> = (0..w * h * m)
            .map(|i| (i / m) as f32 * 100.0 + (i % m) as f32 + 1.5)
            .collect();
        let img = CoefficientImage {
            width: w,
            height: h,
            m,
            data: data.clone(),
        };
        let bytes = encode_packed_exr(&img).unwrap();
        let decoded = exr::prelude::read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .first_valid_layer()
            .all_attributes()
            .from_buffered(std::io::Cursor::new(bytes))
            .unwrap();
        let layer = &decoded.layer_data;
        assert_eq!((layer.size.width(), layer.size.height()), (w, h));
        let k = m.div_ceil(4);
        assert_eq!(
            layer.channel_data.list.len(),
            4 * k,
            "m = {m}: 4 channels per layer"
        );
        let channel = |name: &str| -> Vec<f32> {
            layer
                .channel_data
                .list
                .iter()
                .find(|c| c.name.to_string() == name)
                .unwrap_or_else(|| panic!("m = {m}: no channel {name}"))
                .sample_data
                .values_as_f32()
                .collect()
        };
        let wgsl = generate_with(
            &input(m),
            &Options {
                texture_fetch: true,
                ..Options::new(Language::Wgsl)
            },
        )
        .unwrap();
        let glsl = generate_with(
            &input(m),
            &Options {
                texture_fetch: true,
                ..Options::new(Language::Glsl(GlslVersion::Core450))
            },
        )
        .unwrap();
        for (lang, text, call) in [
            ("WGSL", &wgsl, "textureLoad("),
            ("GLSL", &glsl, "texelFetch("),
        ] {
            let (fields, layers) = fetch_layout(text, call);
            assert_eq!(fields.len(), k, "{lang} m = {m}: fields {fields:?}");
            assert_eq!(layers.len(), k, "{lang} m = {m}: fetches {layers:?}");
            for p in 0..w * h {
                // What sharp_fetch returns: argument f (field fields[f]) = RGBA of layer
                // layers[f]; coefficient i = field i / 4 (c<i/4>), lane i % 4.
                let mut lanes = vec![f32::NAN; 4 * k];
                for (f, name) in fields.iter().enumerate() {
                    let j: usize = name.trim_start_matches('c').parse().unwrap();
                    for (l, lane) in ["R", "G", "B", "A"].iter().enumerate() {
                        lanes[4 * j + l] = channel(&format!("c{}.{lane}", layers[f]))[p];
                    }
                }
                assert_eq!(
                    &lanes[..m],
                    &data[p * m..(p + 1) * m],
                    "{lang} m = {m} pixel {p}"
                );
                assert!(
                    lanes[m..].iter().all(|&v| v == 0.0),
                    "{lang} m = {m}: padding"
                );
            }
        }
    }
}

/// IEEE binary16 bits to their value, written out here (not the `half` crate the encoder
/// uses): sign, 5-bit exponent (bias 15), 10-bit fraction, subnormals, infinities.
fn half_value(bits: u16) -> f64 {
    let sign = if bits & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exp = i32::from((bits >> 10) & 0x1f);
    let frac = f64::from(bits & 0x3ff);
    match exp {
        0 => sign * frac * 2f64.powi(-24),
        31 if frac == 0.0 => sign * f64::INFINITY,
        31 => f64::NAN,
        e => sign * (1.0 + frac / 1024.0) * 2f64.powi(e - 15),
    }
}

/// `bits` is the half float nearest to `x`, ties to the even fraction: no neighbour
/// (bits - 1, bits + 1 in the same sign) is closer.
fn assert_nearest_half(bits: u16, x: f32, what: &str) {
    let x = f64::from(x);
    let d = half_value(bits);
    let err = (d - x).abs();
    for n in [bits.wrapping_sub(1), bits.wrapping_add(1)] {
        if (n ^ bits) & 0x8000 != 0 || (n & 0x7fff) >= 0x7c00 {
            continue;
        }
        let en = (half_value(n) - x).abs();
        assert!(
            err < en || (err == en && bits & 1 == 0),
            "{what}: {x} stored as {bits:#06x} = {d}, but {n:#06x} = {} is nearer",
            half_value(n)
        );
    }
}

/// Per constructor argument of `sharp_fetch_h8`, the (array layer, channel index) of its two
/// `unpack` calls, read from the generated text: `let h<v> = textureLoad(t, texel, <layer>,
/// level)` (GLSL `uvec4 h<v> = texelFetch(t, ivec3(texel, <layer>), level)`) and
/// `unpack2x16float(h<v>.<x|y|z|w>)` (GLSL `unpackHalf2x16`).
fn h8_fetch_layout(text: &str, unpack: &str) -> Vec<[(usize, usize); 2]> {
    let f = &text[text.find("sharp_fetch_h8(").expect("h8 helper")..];
    let f = &f[..f.find("\n}").expect("helper end")];
    let mut layer_of = std::collections::HashMap::new();
    for line in f.lines() {
        let line = line.trim();
        if let Some(rest) = line
            .strip_prefix("let h")
            .or_else(|| line.strip_prefix("uvec4 h"))
        {
            let var: usize = rest[..rest.find(' ').unwrap()].parse().unwrap();
            // The layer: the number before the last ", level)" (WGSL) or "), level)" (GLSL).
            let before = &rest[..rest.rfind("level)").unwrap()];
            let digits: String = before
                .trim_end_matches([',', ' ', ')'])
                .chars()
                .rev()
                .take_while(|c| c.is_ascii_digit())
                .collect::<Vec<_>>()
                .into_iter()
                .rev()
                .collect();
            layer_of.insert(var, digits.parse::<usize>().unwrap());
        }
    }
    let ret = &f[f.find("return SharpCoefficients(").expect("return")..];
    let calls: Vec<(usize, usize)> = ret
        .match_indices(unpack)
        .map(|(i, _)| {
            let arg = &ret[i + unpack.len()..];
            let arg = &arg[..arg.find(')').unwrap()];
            let (var, ch) = arg.trim_start_matches('h').split_once('.').unwrap();
            let channel = "xyzw".find(ch).expect("channel");
            (layer_of[&var.parse::<usize>().unwrap()], channel)
        })
        .collect();
    calls.chunks(2).map(|c| [c[0], c[1]]).collect()
}

#[test]
fn half_float_texture_holds_half_rounded_coefficients_in_the_fetch_helpers_lane_order() {
    use sharp_convert::texture::{H8_LAYOUT_NAME, TextureLayout, encode_coefficient_texture};
    assert_eq!(H8_LAYOUT_NAME, sharp_codegen::H8_LAYOUT_NAME);
    assert_eq!(TextureLayout::Rgba32uiH8.name(), "rgba32ui-h8");
    for m in 3usize..=12 {
        let (w, h) = (5, 3);
        // Distinct values that half floats cannot hold exactly, both signs, some tiny.
        let data: Vec<f32> = (0..w * h * m)
            .map(|i| {
                let (p, j) = ((i / m) as f32, (i % m) as f32);
                let v = 0.013 + p * 0.377 + j * 0.0917;
                match i % 5 {
                    0 => -v,
                    1 => v * 1e-5,
                    _ => v,
                }
            })
            .collect();
        let img = CoefficientImage {
            width: w,
            height: h,
            m,
            data: data.clone(),
        };
        let bytes = encode_coefficient_texture(&img, TextureLayout::Rgba32uiH8).unwrap();
        let decoded = exr::prelude::read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .first_valid_layer()
            .all_attributes()
            .from_buffered(std::io::Cursor::new(bytes))
            .unwrap();
        let layer = &decoded.layer_data;
        let layers = m.div_ceil(8);
        assert_eq!(layer.channel_data.list.len(), 4 * layers, "m = {m}");
        let channel = |name: &str| -> Vec<u32> {
            let c = layer
                .channel_data
                .list
                .iter()
                .find(|c| c.name.to_string() == name)
                .unwrap_or_else(|| panic!("m = {m}: no channel {name}"));
            match &c.sample_data {
                exr::prelude::FlatSamples::U32(v) => v.clone(),
                other => panic!("m = {m}: {name} is not UINT: {other:?}"),
            }
        };
        let k = m.div_ceil(4);
        for (lang, language, unpack) in [
            ("WGSL", Language::Wgsl, "unpack2x16float("),
            (
                "GLSL",
                Language::Glsl(GlslVersion::Core450),
                "unpackHalf2x16(",
            ),
        ] {
            let text = generate_with(
                &input(m),
                &Options {
                    texture_fetch: true,
                    ..Options::new(language)
                },
            )
            .unwrap();
            let (fields, _) = fetch_layout(&text, "textureLoad(");
            let args = h8_fetch_layout(&text, unpack);
            assert_eq!(args.len(), k, "{lang} m = {m}: {args:?}");
            for p in 0..w * h {
                // Field fields[f] = vec4(unpack(arg f call 0), unpack(arg f call 1)): lanes
                // 0, 1 the low and high half of the first channel, lanes 2, 3 of the second.
                let mut lanes = vec![u16::MAX; 4 * k];
                for (f, name) in fields.iter().enumerate() {
                    let j: usize = name.trim_start_matches('c').parse().unwrap();
                    for (half_index, (l, c)) in args[f].iter().enumerate() {
                        let word = channel(&format!("h{l}.{}", ["R", "G", "B", "A"][*c]))[p];
                        lanes[4 * j + 2 * half_index] = (word & 0xffff) as u16;
                        lanes[4 * j + 2 * half_index + 1] = (word >> 16) as u16;
                    }
                }
                for i in 0..m {
                    assert_nearest_half(
                        lanes[i],
                        data[p * m + i],
                        &format!("{lang} m = {m} pixel {p} coefficient {i}"),
                    );
                }
                assert!(
                    lanes[m..].iter().all(|&b| b == 0),
                    "{lang} m = {m}: padding {:?}",
                    &lanes[m..]
                );
            }
        }
    }
}
