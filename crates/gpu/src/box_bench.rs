//! The Cornell box bench: every representation rasterised on one adapter in one run, timed
//! (interleaved, as the quad), read back and compared with an f64 spectral reference shaded
//! on the CPU from the GPU's own G-buffer.
//!
//! The reference shares with the GPU only *what is seen and how much light reaches it*: per
//! pixel the atlas texel the rasteriser picked and the geometric factor `g` (the sum over light
//! samples of shadow-map visibility x area weight x cosines / distance², over π), read back
//! from `fs_gbuffer`. Every colour operation is its own, in f64: the texel's reflectance
//! spectrum times the light's spectrum on 61 samples, integrated with the CIE 1931 2° observer
//! (k = 1 / Σ ȳ) to XYZ, times `g`; Lab against one white for the image (the light's
//! chromaticity at the 99th-percentile luminance of the compared pixels, the rule of
//! `sharp_report::compare::reference_white`); CIEDE2000. Pixels showing the emitter, no
//! surface, or a surface that receives no direct light (`g = 0`: every representation gives
//! exactly 0) are left out and counted.

use crate::GpuError;
use crate::bench::{
    BenchOptions, BenchReport, NamedBundle, Row, finish_rows, measured_row, plan_rows,
};
use crate::box_pass::{BoxPass, BoxShared};
use crate::box_shaders::box_module;
use crate::carriers::Carrier;
use crate::cornell::{BoxScene, SHADOW_HALF_FOV_DEG};
use crate::device::Gpu;
use crate::pipeline::{FramePass, FrameTimes, time_interleaved};
use crate::reference::{CpuModel, DeStats, Reference, xyz_to_display};
use crate::representation::{Packing, Representation, TexelFormat, texture_bytes};
use crate::textures::{pack_layers, upload};
use serde::Serialize;
use sharp_colour::{Observer, Xyz, xyz_to_lab};

/// What the box adds to the report.
#[derive(Clone, Debug, Serialize)]
pub struct BoxInfo {
    /// The scene file.
    pub scene_file: String,
    /// Light choice of the scene file.
    pub light: String,
    /// Fixed light samples per pixel (one shadow map each).
    pub light_samples: usize,
    /// Shadow-map side in texels.
    pub shadow_map_size: u32,
    /// Half field of view of the shadow maps in degrees.
    pub shadow_half_fov_deg: f64,
    /// Material atlas [width, height] in texels.
    pub atlas: [u32; 2],
    /// Pixels in the statistics.
    pub pixels_compared: usize,
    /// Pixels showing the emitter.
    pub pixels_emitter: usize,
    /// Pixels with no surface.
    pub pixels_background: usize,
    /// Surface pixels without direct light (g = 0).
    pub pixels_unlit: usize,
    /// Luminance Y of the Lab white.
    pub white_y: f64,
}

/// The f64 reference of the box, built from a read-back G-buffer.
pub struct BoxReference {
    /// Image index of each compared pixel.
    pub pixels: Vec<usize>,
    /// Palette entry of each compared pixel.
    pub palette: Vec<u32>,
    /// Geometric factor of each compared pixel.
    pub g: Vec<f64>,
    /// Lab of the compared pixels (one white for all).
    pub reference: Reference,
    /// Counts and the white, for the report.
    pub info: BoxInfo,
}

impl BoxReference {
    /// Shades `gbuffer` (from `fs_gbuffer`: g, texel x, texel y, kind) in f64.
    pub fn new(scene: &BoxScene, gbuffer: &[[f32; 4]]) -> Result<BoxReference, GpuError> {
        let obs = Observer::cie1931_2(&scene.grid);
        let k = 1.0 / obs.y_bar.iter().sum::<f64>();
        let integrate = |s: &dyn Fn(usize) -> f64| {
            [&obs.x_bar, &obs.y_bar, &obs.z_bar]
                .map(|bar| bar.iter().enumerate().map(|(l, b)| b * s(l)).sum::<f64>() * k)
        };
        let light_xyz = integrate(&|l| scene.light[l]);
        let xyz: Vec<[f64; 3]> = scene
            .palette
            .iter()
            .map(|r| integrate(&|l| scene.light[l] * r[l]))
            .collect();
        let (mut emitter, mut background, mut unlit) = (0, 0, 0);
        let mut pixels = Vec::new();
        let mut palette = Vec::new();
        let mut g = Vec::new();
        for (i, p) in gbuffer.iter().enumerate() {
            let bad = || {
                GpuError::Device(format!(
                    "G-buffer pixel {i} holds {p:?}, not (g, texel x, texel y, kind)"
                ))
            };
            match p[3] {
                0.0 => background += 1,
                2.0 => emitter += 1,
                1.0 => {
                    let (x, y) = (p[1], p[2]);
                    let ok = x >= 0.0
                        && y >= 0.0
                        && x.fract() == 0.0
                        && y.fract() == 0.0
                        && (x as u32) < scene.atlas.width
                        && (y as u32) < scene.atlas.height
                        && p[0].is_finite()
                        && p[0] >= 0.0;
                    if !ok {
                        return Err(bad());
                    }
                    if p[0] == 0.0 {
                        unlit += 1;
                        continue;
                    }
                    pixels.push(i);
                    palette.push(
                        scene.atlas.texels[(y as u32 * scene.atlas.width + x as u32) as usize],
                    );
                    g.push(f64::from(p[0]));
                }
                _ => return Err(bad()),
            }
        }
        let signal: Vec<[f64; 3]> = palette
            .iter()
            .zip(&g)
            .map(|(&e, &gi)| xyz[e as usize].map(|v| v * gi))
            .collect();
        let mut ys: Vec<f64> = signal.iter().map(|s| s[1]).collect();
        ys.sort_by(f64::total_cmp);
        let y = sharp_model::percentile_sorted(&ys, 99.0).unwrap_or(1.0);
        let y = if y > 0.0 { y } else { 1.0 };
        let scale = y / light_xyz[1].max(1e-30);
        let white = Xyz::new(
            light_xyz[0] * scale,
            light_xyz[1] * scale,
            light_xyz[2] * scale,
        );
        let lab = signal
            .iter()
            .map(|s| xyz_to_lab(Xyz::new(s[0], s[1], s[2]), white))
            .collect();
        let display_to_xyz = xyz_to_display()
            .try_inverse()
            .ok_or_else(|| GpuError::Device("the display matrix has no inverse".into()))?;
        let info = BoxInfo {
            scene_file: scene.path.display().to_string(),
            light: scene.light_name.clone(),
            light_samples: scene.samples.len(),
            shadow_map_size: scene.shadow_size,
            shadow_half_fov_deg: SHADOW_HALF_FOV_DEG,
            atlas: [scene.atlas.width, scene.atlas.height],
            pixels_compared: pixels.len(),
            pixels_emitter: emitter,
            pixels_background: background,
            pixels_unlit: unlit,
            white_y: y,
        };
        Ok(BoxReference {
            reference: Reference {
                lab,
                white: vec![white; pixels.len()],
                display_to_xyz,
            },
            pixels,
            palette,
            g,
            info,
        })
    }

    /// dE00 statistics of a read-back colour image over the compared pixels.
    pub fn image_stats(&self, image: &[[f32; 4]]) -> DeStats {
        DeStats::of(self.pixels.iter().enumerate().map(|(j, &i)| {
            let p = image[i];
            self.reference
                .delta_e(j, [f64::from(p[0]), f64::from(p[1]), f64::from(p[2])])
        }))
    }

    /// Display RGB of compared pixel `j` under a CPU model (one light: `g * rgb[palette]`).
    pub fn model_pixel(&self, model: &CpuModel, j: usize) -> [f64; 3] {
        model.rgb[self.palette[j] as usize].map(|v| v * self.g[j])
    }

    /// dE00 statistics of a CPU model over the compared pixels.
    pub fn model_stats(&self, model: &CpuModel) -> DeStats {
        DeStats::of(
            (0..self.pixels.len()).map(|j| self.reference.delta_e(j, self.model_pixel(model, j))),
        )
    }
}

struct Prepared {
    pass: BoxPass,
    _texture: wgpu::Texture,
    rep: Representation,
    packing: Packing,
    layers: usize,
    bytes: u64,
}

/// The `Shading` uniform of a carrier: its (one) light, then the extra `vec4`s.
fn shading_uniform(carrier: &Carrier) -> Vec<f32> {
    carrier
        .lights
        .iter()
        .take(1)
        .flatten()
        .chain(&carrier.extra)
        .flat_map(|v| v.map(|x| x as f32))
        .collect()
}

fn prepare(
    gpu: &Gpu,
    scene: &BoxScene,
    shared: &BoxShared,
    carrier: &Carrier,
    packing: Packing,
    entry: &str,
) -> Result<Prepared, GpuError> {
    let rep = carrier.rep;
    let layers = rep.layers(packing);
    let (w, h) = (scene.atlas.width, scene.atlas.height);
    if layers as u32 > gpu.device.limits().max_texture_array_layers {
        return Err(GpuError::Input(format!(
            "{layers} texture layers exceed this adapter's limit"
        )));
    }
    let data = pack_layers(&carrier.materials, &scene.atlas.texels, packing, layers);
    let bytes = data.len() as u64;
    debug_assert_eq!(bytes, texture_bytes(rep, packing, w, h));
    let (texture, view) = upload(&gpu.device, &gpu.queue, packing.format, w, h, layers, &data);
    let wgsl = box_module(
        rep,
        packing,
        scene.samples.len(),
        carrier.generated.as_deref(),
    );
    let pass = BoxPass::new(
        gpu,
        shared,
        &wgsl,
        entry,
        &view,
        packing.format.sample_type(),
        &shading_uniform(carrier),
    )?;
    Ok(Prepared {
        pass,
        _texture: texture,
        rep,
        packing,
        layers,
        bytes,
    })
}

fn row(
    reference: &BoxReference,
    carrier: &Carrier,
    p: &Prepared,
    times: &FrameTimes,
    image: &[[f32; 4]],
) -> Row {
    let de00 = reference.image_stats(image);
    let cpu = reference.model_stats(&carrier.model);
    measured_row(&p.rep, p.packing, p.layers, p.bytes, times, de00, cpu)
}

/// Renders the G-buffer once (representation-independent) and builds the f64 reference.
pub fn reference(
    gpu: &Gpu,
    scene: &BoxScene,
    shared: &BoxShared,
) -> Result<BoxReference, GpuError> {
    let rgb = crate::carriers::rgb(scene);
    let packing = Packing {
        format: TexelFormat::Rgba32f,
        per_texel: 3,
    };
    let g = prepare(gpu, scene, shared, &rgb, packing, "fs_gbuffer")?;
    let gbuffer = g.pass.read_back(gpu)?;
    BoxReference::new(scene, &gbuffer)
}

/// Runs the box bench on `gpu`: RGB per texel format, each bundle in every packing, spectral
/// (if asked) four per texel; `opts.lighting` is not used (the box has its area light).
pub fn run_box(
    gpu: &Gpu,
    scene: &BoxScene,
    opts: &BenchOptions,
    bundles: &[NamedBundle],
    bases: &str,
    progress: &mut dyn FnMut(&str),
) -> Result<BenchReport, GpuError> {
    if opts.packings.is_empty() {
        return Err(GpuError::Input("no packing selected".into()));
    }
    progress(&format!(
        "{} shadow maps of {}^2",
        scene.samples.len(),
        scene.shadow_size
    ));
    let shared = BoxShared::new(gpu, scene)?;
    progress("G-buffer and the f64 spectral reference");
    let reference = reference(gpu, scene, &shared)?;
    let (carriers_list, plan) = plan_rows(scene, opts, bundles)?;
    let mut prepared = Vec::with_capacity(plan.len());
    for &(c, p) in &plan {
        let carrier = &carriers_list[c].0;
        progress(&format!(
            "preparing {} {} {p}",
            carrier.rep.kind(),
            carrier.rep.values()
        ));
        prepared.push(prepare(gpu, scene, &shared, carrier, p, "fs_main")?);
    }
    progress(&format!(
        "timing {} frames of {} representations, interleaved",
        opts.frames,
        prepared.len()
    ));
    let passes: Vec<&dyn FramePass> = prepared.iter().map(|p| &p.pass as &dyn FramePass).collect();
    let times = time_interleaved(gpu, &passes, opts.frames)?;
    let mut rows = Vec::new();
    let mut sources = Vec::new();
    for ((&(c, _), p), t) in plan.iter().zip(&prepared).zip(&times) {
        let (carrier, basis) = &carriers_list[c];
        let image = p.pass.read_back(gpu)?;
        let mut r = row(&reference, carrier, p, t, &image);
        r.basis = basis.clone();
        rows.push(r);
        sources.push(t.source);
    }
    let timing = finish_rows(&mut rows, &sources);
    Ok(BenchReport {
        scene: "cornell_box",
        size: [scene.width, scene.height],
        frames: opts.frames,
        timing,
        adapter: gpu.adapter.clone(),
        lighting: format!("area light, {} samples", scene.samples.len()),
        lights: vec![scene.light_name.clone()],
        materials: scene.palette.len(),
        bases: bases.to_string(),
        rows,
        cornell_box: Some(reference.info),
    })
}

/// Renders one representation of the box and returns its row (timed over `frames` frames),
/// the read-back image and the reference; for tests and tools.
pub fn render_box_once(
    gpu: &Gpu,
    scene: &BoxScene,
    carrier: &Carrier,
    packing: Packing,
    frames: u32,
) -> Result<(Row, Vec<[f32; 4]>, BoxReference), GpuError> {
    let shared = BoxShared::new(gpu, scene)?;
    let reference = reference(gpu, scene, &shared)?;
    let p = prepare(gpu, scene, &shared, carrier, packing, "fs_main")?;
    let times = time_interleaved(gpu, &[&p.pass as &dyn FramePass], frames)?.remove(0);
    let image = p.pass.read_back(gpu)?;
    let r = row(&reference, carrier, &p, &times, &image);
    Ok((r, image, reference))
}

/// Reads the G-buffer of the box (g, texel x, texel y, kind per pixel); for tests.
pub fn read_gbuffer(gpu: &Gpu, scene: &BoxScene) -> Result<Vec<[f32; 4]>, GpuError> {
    let shared = BoxShared::new(gpu, scene)?;
    let rgb = crate::carriers::rgb(scene);
    let packing = Packing {
        format: TexelFormat::Rgba32f,
        per_texel: 3,
    };
    prepare(gpu, scene, &shared, &rgb, packing, "fs_gbuffer")?
        .pass
        .read_back(gpu)
}
