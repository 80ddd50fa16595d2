//! Renders a small quad on the machine's adapter (lavapipe in CI) and checks the read-back
//! against an independent f64 computation: the bundle's own `project` / `coeffs_to` for the
//! sharp image, and the 61-sample spectral shading integrated with the CIE observer for the
//! colour error. Skips (prints SKIPPED) when there is no adapter.

use sharp_bundle::{Bundle, DisplaySpace, mul};
use sharp_colour::{Observer, RgbSpace, Xyz, delta_e_2000, xyz_to_lab};
use sharp_gpu::{Gpu, GpuError, Lighting, Packing, QuadScene, TexelFormat, bases, bench, carriers};

const W: u32 = 24;
const H: u32 = 16;

fn gpu() -> Option<Gpu> {
    match Gpu::new() {
        Ok(g) => Some(g),
        Err(GpuError::NoAdapter(why)) => {
            println!("SKIPPED: no GPU adapter ({why})");
            None
        }
        Err(e) => panic!("device: {e}"),
    }
}

/// Light weights at pixel (x, y), written out again from the documented formula.
fn weights(scene: &QuadScene, x: u32, y: u32) -> Vec<f64> {
    if scene.lighting == Lighting::Ambient {
        return vec![1.0];
    }
    let n = scene.lights.len() as f64;
    let u = (x as f64 + 0.5) / scene.width as f64;
    let v = (y as f64 + 0.5) / scene.height as f64;
    scene
        .lights
        .iter()
        .map(|l| {
            let d2 = (u - l.position[0]).powi(2) + (v - l.position[1]).powi(2);
            2.0 / n / (1.0 + 8.0 * d2)
        })
        .collect()
}

/// Sharp display RGB of a pixel by the bundle's API: sum over lights of w * (c_L o c_R), M.
fn sharp_pixel(scene: &QuadScene, bundle: &Bundle, x: u32, y: u32) -> [f64; 3] {
    let r = &scene.palette[scene.texels[(y * scene.width + x) as usize] as usize];
    let cr = bundle.project(r);
    let mut c = vec![0.0; bundle.m()];
    for (l, w) in scene.lights.iter().zip(weights(scene, x, y)) {
        for (a, b) in c.iter_mut().zip(mul(&bundle.project(&l.spd), &cr)) {
            *a += w * b;
        }
    }
    bundle.coeffs_to(DisplaySpace::SrgbLinear, &c)
}

/// Reference Lab of a pixel (61 samples, CIE 1931, the pixel's own white) and the Lab of a
/// display RGB at that pixel.
fn labs(
    scene: &QuadScene,
    x: u32,
    y: u32,
    rgb: [f64; 3],
) -> (sharp_colour::Lab, sharp_colour::Lab) {
    let obs = Observer::cie1931_2(&scene.grid);
    let r = &scene.palette[scene.texels[(y * scene.width + x) as usize] as usize];
    let w = weights(scene, x, y);
    let n = scene.grid.len();
    let signal: Vec<f64> = (0..n)
        .map(|s| {
            scene
                .lights
                .iter()
                .zip(&w)
                .map(|(l, wi)| wi * l.spd[s] * r[s])
                .sum()
        })
        .collect();
    let white: Vec<f64> = (0..n)
        .map(|s| {
            scene
                .lights
                .iter()
                .zip(&w)
                .map(|(l, wi)| wi * l.spd[s])
                .sum()
        })
        .collect();
    let k = 1.0 / obs.y_bar.iter().sum::<f64>();
    let xyz = obs.integrate(&signal).scale(k);
    let wxyz = obs.integrate(&white).scale(k);
    let got = RgbSpace::srgb().rgb_to_xyz(rgb);
    (
        xyz_to_lab(xyz, wxyz),
        xyz_to_lab(Xyz::new(got.x, got.y, got.z), wxyz),
    )
}

#[test]
fn quad_matches_the_f64_reference() {
    let Some(gpu) = gpu() else { return };
    println!("adapter: {:?}", gpu.adapter);
    let scene = QuadScene::new(W, H, Lighting::Lights(4)).unwrap();
    let bundle = bases::fit_bundle(&scene, 6).unwrap();
    let f32_3 = Packing {
        format: TexelFormat::Rgba32f,
        per_texel: 3,
    };
    let f32_4 = Packing {
        format: TexelFormat::Rgba32f,
        per_texel: 4,
    };

    // Sharp m = 6, alpha reserved: two rgba32f layers.
    let c = carriers::sharp(&scene, &bundle, "fit-m6").unwrap();
    let (row, image) = bench::render_once(&gpu, &scene, &c, f32_3, 2).unwrap();
    assert_eq!(row.layers, 2);
    assert_eq!(row.texture_bytes, u64::from(W * H) * 2 * 16);
    let mut worst_rgb: f64 = 0.0;
    let mut worst_added: f64 = 0.0;
    for y in 0..H {
        for x in 0..W {
            let want = sharp_pixel(&scene, &bundle, x, y);
            let got = image[(y * W + x) as usize];
            for ch in 0..3 {
                worst_rgb = worst_rgb.max((f64::from(got[ch]) - want[ch]).abs());
            }
            let (reference, cpu) = labs(&scene, x, y, want);
            let (_, gpu_lab) = labs(&scene, x, y, got.map(f64::from)[..3].try_into().unwrap());
            let added = delta_e_2000(gpu_lab, reference) - delta_e_2000(cpu, reference);
            worst_added = worst_added.max(added.abs());
        }
    }
    println!("sharp m=6: max |GPU - CPU| = {worst_rgb:e}, max added dE00 = {worst_added:e}");
    assert!(
        worst_rgb < 1e-4,
        "GPU differs from the bundle's f64 shading by {worst_rgb}"
    );
    assert!(worst_added < 0.01, "GPU adds {worst_added} dE00");
    assert!(
        row.de00_added_by_gpu.iter().all(|d| d.abs() < 0.01),
        "{row:?}"
    );

    // Four per texel: still two layers at m = 6, m = 8 too.
    let (row4, _) = bench::render_once(&gpu, &scene, &c, f32_4, 1).unwrap();
    assert_eq!(row4.texture_bytes, u64::from(W * H) * 2 * 16);

    // Spectral, rgba32f, 16 layers: matches the reference to well under 0.01 dE00.
    let s = carriers::spectral(&scene).unwrap();
    let (srow, simage) = bench::render_once(&gpu, &scene, &s, f32_4, 1).unwrap();
    assert_eq!(srow.layers, 16);
    assert_eq!(srow.texture_bytes, u64::from(W * H) * 16 * 16);
    let mut worst: f64 = 0.0;
    for y in 0..H {
        for x in 0..W {
            let g = simage[(y * W + x) as usize];
            let (reference, got) = labs(&scene, x, y, [g[0], g[1], g[2]].map(f64::from));
            worst = worst.max(delta_e_2000(reference, got));
        }
    }
    println!("spectral: max dE00 = {worst:e}");
    assert!(
        worst < 0.01,
        "spectral GPU image is {worst} dE00 from the reference"
    );

    // RGB, rgba16f: one layer of 8 bytes; finite everywhere.
    let rgb = carriers::rgb(&scene);
    let half = Packing {
        format: TexelFormat::Rgba16f,
        per_texel: 3,
    };
    let (rrow, rimage) = bench::render_once(&gpu, &scene, &rgb, half, 1).unwrap();
    assert_eq!(rrow.texture_bytes, u64::from(W * H) * 8);
    assert!(rimage.iter().all(|p| p.iter().all(|v| v.is_finite())));
    assert_eq!(rrow.de00.nonfinite, 0);
}

#[test]
fn ambient_sharp_m8_half_floats() {
    let Some(gpu) = gpu() else { return };
    let scene = QuadScene::new(16, 8, Lighting::Ambient).unwrap();
    let bundle = bases::fit_bundle(&scene, 8).unwrap();
    let c = carriers::sharp(&scene, &bundle, "fit-m8").unwrap();
    let p = Packing {
        format: TexelFormat::Rgba16f,
        per_texel: 4,
    };
    let (row, image) = bench::render_once(&gpu, &scene, &c, p, 1).unwrap();
    assert_eq!(row.texture_bytes, 16 * 8 * 2 * 8);
    for y in 0..8 {
        for x in 0..16 {
            let want = sharp_pixel(&scene, &bundle, x, y);
            let got = image[(y * 16 + x) as usize];
            for ch in 0..3 {
                // Half-float coefficients: about 1e-3 relative.
                assert!(
                    (f64::from(got[ch]) - want[ch]).abs() < 5e-3 * want[ch].abs().max(0.05),
                    "pixel ({x}, {y}) channel {ch}: {} vs {}",
                    got[ch],
                    want[ch]
                );
            }
        }
    }
}

/// The value an IEEE half float stores for `x` (the `half` crate's round to nearest even,
/// not sharp-gpu's packer).
fn half_rounded(x: f64) -> f64 {
    f64::from(half::f16::from_f64(x).to_f32())
}

/// Sharp display RGB of a pixel with the material's coefficients rounded to half floats (what
/// the `rgba32ui-h8` texture stores; the lights stay f32 uniforms).
fn sharp_pixel_half(scene: &QuadScene, bundle: &Bundle, x: u32, y: u32) -> [f64; 3] {
    let r = &scene.palette[scene.texels[(y * scene.width + x) as usize] as usize];
    let cr: Vec<f64> = bundle
        .project(r)
        .iter()
        .map(|v| half_rounded(f64::from(*v as f32)))
        .collect();
    let mut c = vec![0.0; bundle.m()];
    for (l, w) in scene.lights.iter().zip(weights(scene, x, y)) {
        for (a, b) in c.iter_mut().zip(mul(&bundle.project(&l.spd), &cr)) {
            *a += w * b;
        }
    }
    bundle.coeffs_to(DisplaySpace::SrgbLinear, &c)
}

/// numpy's linear-interpolation percentile of `v` (sorted here).
fn percentile(mut v: Vec<f64>, q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    let pos = q / 100.0 * (v.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    v[lo] + (v[hi] - v[lo]) * (pos - lo as f64)
}

/// `rgba32ui-h8`: eight half floats per rgba32uint texel, read by the generated
/// `sharp_fetch_h8`. m = 4 and 8 take one layer (one fetch), ambient and 4 lights; the image
/// equals the f64 shading of the half-rounded coefficients within f32 tolerance, and what the
/// GPU path adds to the basis's own dE00 is within 0.01 at p99.
#[test]
fn half_float_packing_one_fetch_matches_half_rounded_model() {
    let Some(gpu) = gpu() else { return };
    let h8 = Packing::H8;
    assert_eq!(h8.to_string(), "rgba32ui-h8");
    for lighting in [Lighting::Ambient, Lighting::Lights(4)] {
        let scene = QuadScene::new(W, H, lighting).unwrap();
        for m in [4usize, 8] {
            let bundle = bases::fit_bundle(&scene, m).unwrap();
            let c = carriers::sharp(&scene, &bundle, &format!("fit-m{m}")).unwrap();
            let (row, image) = bench::render_once(&gpu, &scene, &c, h8, 1).unwrap();
            assert_eq!(row.packing, "rgba32ui-h8");
            assert_eq!(row.layers, 1, "m = {m}: one texel");
            assert_eq!(row.texture_bytes, u64::from(W * H) * 16);
            let mut worst_rgb: f64 = 0.0;
            let (mut de_gpu, mut de_cpu) = (Vec::new(), Vec::new());
            for y in 0..H {
                for x in 0..W {
                    let want = sharp_pixel_half(&scene, &bundle, x, y);
                    let got = image[(y * W + x) as usize];
                    for ch in 0..3 {
                        worst_rgb = worst_rgb.max((f64::from(got[ch]) - want[ch]).abs());
                    }
                    let exact = sharp_pixel(&scene, &bundle, x, y);
                    let (reference, cpu) = labs(&scene, x, y, exact);
                    let (_, gpu_lab) = labs(&scene, x, y, [got[0], got[1], got[2]].map(f64::from));
                    de_gpu.push(delta_e_2000(gpu_lab, reference));
                    de_cpu.push(delta_e_2000(cpu, reference));
                }
            }
            let added_p99 = percentile(de_gpu, 99.0) - percentile(de_cpu, 99.0);
            println!(
                "{lighting:?} m={m} rgba32ui-h8: max |GPU - CPU(half)| = {worst_rgb:e}, \
                 added dE00 p99 = {added_p99:+.5}, row {:?}",
                row.de00_added_by_gpu
            );
            assert!(
                worst_rgb < 1e-4,
                "{lighting:?} m = {m}: GPU differs from the half-rounded f64 shading by {worst_rgb}"
            );
            assert!(added_p99.abs() <= 0.01, "p99 added {added_p99}");
            assert!(
                (row.de00_added_by_gpu[1] - added_p99).abs() < 1e-6,
                "row p99 added {} vs {added_p99}",
                row.de00_added_by_gpu[1]
            );
        }
    }
}

/// RGB and spectral in `rgba32ui-h8` (one texel for RGB, 8 layers for 61 samples): the images
/// equal the shading of the half-rounded values.
#[test]
fn half_float_packing_rgb_and_spectral_rows() {
    let Some(gpu) = gpu() else { return };
    let scene = QuadScene::new(W, H, Lighting::Lights(4)).unwrap();
    let rgb = carriers::rgb(&scene);
    let (row, image) = bench::render_once(&gpu, &scene, &rgb, Packing::H8, 1).unwrap();
    assert_eq!((row.layers, row.texture_bytes), (1, u64::from(W * H) * 16));
    let mut worst: f64 = 0.0;
    for y in 0..H {
        for x in 0..W {
            let albedo = &rgb.materials[scene.texels[(y * W + x) as usize] as usize];
            let got = image[(y * W + x) as usize];
            for ch in 0..3 {
                let want: f64 = rgb
                    .lights
                    .iter()
                    .zip(weights(&scene, x, y))
                    .map(|(l, w)| w * f64::from(l[0][ch] as f32) * half_rounded(albedo[ch]))
                    .sum();
                worst = worst.max((f64::from(got[ch]) - want).abs());
            }
        }
    }
    println!("rgb rgba32ui-h8: max |GPU - CPU(half)| = {worst:e}");
    assert!(worst < 1e-4, "RGB half-float image off by {worst}");

    let s = carriers::spectral(&scene).unwrap();
    let (srow, simage) = bench::render_once(&gpu, &scene, &s, Packing::H8, 1).unwrap();
    assert_eq!(srow.layers, 8);
    assert_eq!(srow.texture_bytes, u64::from(W * H) * 8 * 16);
    let obs = Observer::cie1931_2(&scene.grid);
    let k = 1.0 / obs.y_bar.iter().sum::<f64>();
    let mut worst: f64 = 0.0;
    for y in 0..H {
        for x in 0..W {
            let r = &scene.palette[scene.texels[(y * W + x) as usize] as usize];
            let w = weights(&scene, x, y);
            let signal: Vec<f64> = (0..scene.grid.len())
                .map(|i| {
                    scene
                        .lights
                        .iter()
                        .zip(&w)
                        .map(|(l, wi)| wi * l.spd[i] * half_rounded(r[i]))
                        .sum()
                })
                .collect();
            let xyz = obs.integrate(&signal).scale(k);
            let g = simage[(y * W + x) as usize];
            let got = RgbSpace::srgb().rgb_to_xyz([g[0], g[1], g[2]].map(f64::from));
            for (a, b) in [(got.x, xyz.x), (got.y, xyz.y), (got.z, xyz.z)] {
                worst = worst.max((a - b).abs() / b.abs().max(1e-2));
            }
        }
    }
    println!("spectral rgba32ui-h8: max relative |XYZ GPU - XYZ(half)| = {worst:e}");
    assert!(worst < 1e-3, "spectral half-float image off by {worst}");
}

/// Spectral from storage buffers, split over several bindings (a binding cap of three planes):
/// the image equals the one from the array texture, in 32-bit floats and in half floats.
#[test]
fn spectral_from_storage_buffers_equals_the_texture_image() {
    let Some(gpu) = gpu() else { return };
    let scene = QuadScene::new(W, H, Lighting::Lights(4)).unwrap();
    let s = carriers::spectral(&scene).unwrap();
    let f32_4 = Packing::full(TexelFormat::Rgba32f);
    for packing in [f32_4, Packing::H8] {
        let (_, texture_image) = bench::render_once(&gpu, &scene, &s, packing, 1).unwrap();
        let plane = u64::from(W * H) * 16;
        for cap in [None, Some(3 * plane)] {
            let (row, image) =
                bench::render_spectral_from_buffers(&gpu, &scene, &s, packing, cap, 1).unwrap();
            assert_eq!(row.packing, format!("buffer-{packing}"));
            assert_eq!(row.storage, sharp_gpu::Storage::Buffer);
            assert_eq!(row.texture_bytes, plane * row.layers as u64);
            let worst = image
                .iter()
                .zip(&texture_image)
                .flat_map(|(a, b)| (0..3).map(move |c| (a[c] - b[c]).abs() / b[c].abs().max(1e-3)))
                .fold(0.0f32, f32::max);
            println!("spectral {packing} buffers (cap {cap:?}): max relative difference {worst:e}");
            assert!(
                worst < 1e-6,
                "{packing} cap {cap:?}: buffers differ by {worst}"
            );
            assert!(row.de00.max < 0.02, "{row:?}");
        }
    }
    // Storage buffers hold spectral materials only.
    let rgb = carriers::rgb(&scene);
    assert!(bench::render_spectral_from_buffers(&gpu, &scene, &rgb, f32_4, None, 1).is_err());
}
