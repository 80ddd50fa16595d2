//! The quad bench: every requested representation rendered on one adapter in one run,
//! timed, read back and compared with the f64 reference.

use crate::GpuError;
use crate::carriers::{self, Carrier};
use crate::device::{AdapterSummary, Gpu};
use crate::pipeline::QuadPass;
use crate::reference::{DeStats, Reference, model_stats};
use crate::representation::{Packing, TexelFormat, texture_bytes};
use crate::scene::{Lighting, QuadScene};
use crate::shaders::{ShaderLights, quad_module};
use crate::textures::{pack_layers, upload};
use crate::timing::{TimingSource, median};
use serde::Serialize;
use sharp_bundle::Bundle;

/// What to run.
#[derive(Clone, Debug)]
pub struct BenchOptions {
    /// Frame width.
    pub width: u32,
    /// Frame height.
    pub height: u32,
    /// Timed frames per representation.
    pub frames: u32,
    /// Lighting.
    pub lighting: Lighting,
    /// Packings of the sharp rows (RGB and spectral rows use each packing's format).
    pub packings: Vec<Packing>,
    /// Include the 61-sample spectral rows.
    pub spectral: bool,
}

/// One sharp basis to bench, with the name the generated header gives it.
pub struct NamedBundle {
    /// Name (file stem, or `fit-m8`).
    pub name: String,
    /// The bundle.
    pub bundle: Bundle,
}

/// One line of the table.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    /// `rgb`, `sharp` or `spectral`.
    pub representation: &'static str,
    /// Values per texel: 3 (RGB), m, or 61.
    pub m: usize,
    /// `rgba32f-3` (alpha reserved), `rgba32f-4`, `rgba16f-3`, `rgba16f-4`.
    pub packing: String,
    /// Texture layers.
    pub layers: usize,
    /// Bytes of the material texture.
    pub texture_bytes: u64,
    /// Median milliseconds per frame (timestamp or wall, per the report's `timing`).
    pub ms_per_frame: f64,
    /// Median wall milliseconds per frame (submit to idle).
    pub wall_ms_per_frame: f64,
    /// `ms_per_frame` over the RGB row with the same texel format.
    pub relative_cost: f64,
    /// dE00 of the read-back image against the f64 spectral reference.
    pub de00: DeStats,
    /// dE00 of the same representation shaded on the CPU in f64 with the same (unrounded)
    /// values: the representation's own error (the basis's, for sharp).
    pub de00_cpu_f64: DeStats,
    /// `de00 - de00_cpu_f64` (median, p99, max): what the GPU path (f32 arithmetic, texel
    /// rounding) adds.
    pub de00_added_by_gpu: [f64; 3],
    /// Name of the basis (sharp rows).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub basis: Option<String>,
}

/// The whole bench result (the `--json` output).
#[derive(Clone, Debug, Serialize)]
pub struct BenchReport {
    /// `quad`.
    pub scene: &'static str,
    /// [width, height].
    pub size: [u32; 2],
    /// Timed frames per row.
    pub frames: u32,
    /// Source of `ms_per_frame`.
    pub timing: TimingSource,
    /// The adapter.
    pub adapter: AdapterSummary,
    /// `ambient` or `N lights`.
    pub lighting: String,
    /// Names of the lights.
    pub lights: Vec<String>,
    /// Distinct reflectances on the quad.
    pub materials: usize,
    /// Where the bases came from.
    pub bases: String,
    /// The rows.
    pub rows: Vec<Row>,
}

/// Renders and measures one representation.
fn run_row(
    gpu: &Gpu,
    scene: &QuadScene,
    reference: &Reference,
    carrier: &Carrier,
    packing: Packing,
    frames: u32,
) -> Result<(Row, TimingSource, Vec<[f32; 4]>), GpuError> {
    let rep = carrier.rep;
    let layers = rep.layers(packing);
    let limits = gpu.device.limits();
    if layers as u32 > limits.max_texture_array_layers
        || scene.width > limits.max_texture_dimension_2d
        || scene.height > limits.max_texture_dimension_2d
    {
        return Err(GpuError::Input(format!(
            "{}x{} x {layers} layers exceeds this adapter's texture limits",
            scene.width, scene.height
        )));
    }
    let data = pack_layers(&carrier.materials, &scene.texels, packing, layers);
    let bytes = data.len() as u64;
    debug_assert_eq!(
        bytes,
        texture_bytes(rep, packing, scene.width, scene.height)
    );
    let (_texture, view) = upload(
        &gpu.device,
        &gpu.queue,
        packing.format,
        scene.width,
        scene.height,
        layers,
        &data,
    );
    drop(data);
    let lights = ShaderLights {
        count: scene.lights.len(),
        ambient: scene.lighting == Lighting::Ambient,
    };
    let wgsl = quad_module(rep, packing, lights, carrier.generated.as_deref());
    let uniform = carriers::uniform(scene, carrier);
    let pass = QuadPass::new(gpu, &wgsl, &view, &uniform, scene.width, scene.height)?;
    let times = pass.time_frames(gpu, frames)?;
    let image = pass.read_back(gpu)?;
    let de00 = crate::reference::image_stats(reference, &image);
    let cpu = model_stats(scene, reference, &carrier.model);
    let row = Row {
        representation: rep.kind(),
        m: rep.values(),
        packing: packing.to_string(),
        layers,
        texture_bytes: bytes,
        ms_per_frame: times.median_ms(),
        wall_ms_per_frame: median(&times.wall_ms),
        relative_cost: 0.0,
        de00,
        de00_cpu_f64: cpu,
        de00_added_by_gpu: de00.minus(&cpu),
        basis: None,
    };
    Ok((row, times.source, image))
}

/// Runs the quad bench on `gpu` for `bundles` (one sharp row per bundle and packing), plus
/// RGB (one row per texel format in use) and, if asked, spectral (four values per texel).
/// `progress` is called with a line before each row.
pub fn run_quad(
    gpu: &Gpu,
    opts: &BenchOptions,
    bundles: &[NamedBundle],
    bases: &str,
    progress: &mut dyn FnMut(&str),
) -> Result<BenchReport, GpuError> {
    if opts.packings.is_empty() {
        return Err(GpuError::Input("no packing selected".into()));
    }
    let scene = QuadScene::new(opts.width, opts.height, opts.lighting)?;
    progress("computing the f64 spectral reference");
    let reference = Reference::new(&scene);
    let mut formats: Vec<TexelFormat> = Vec::new();
    for p in &opts.packings {
        if !formats.contains(&p.format) {
            formats.push(p.format);
        }
    }
    let mut rows = Vec::new();
    let mut sources = Vec::new();
    let rgb = carriers::rgb(&scene);
    for &format in &formats {
        progress(&format!("rgb {}", format.name()));
        let p = Packing {
            format,
            per_texel: 3,
        };
        let (row, src, _) = run_row(gpu, &scene, &reference, &rgb, p, opts.frames)?;
        rows.push(row);
        sources.push(src);
    }
    drop(rgb);
    for b in bundles {
        let c = carriers::sharp(&scene, &b.bundle, &b.name)?;
        for &p in &opts.packings {
            progress(&format!("sharp m = {} {p} ({})", b.bundle.m(), b.name));
            let (mut row, src, _) = run_row(gpu, &scene, &reference, &c, p, opts.frames)?;
            row.basis = Some(b.name.clone());
            rows.push(row);
            sources.push(src);
        }
    }
    if opts.spectral {
        let c = carriers::spectral(&scene)?;
        for &format in &formats {
            progress(&format!("spectral 61 {}", format.name()));
            let p = Packing {
                format,
                per_texel: 4,
            };
            let (row, src, _) = run_row(gpu, &scene, &reference, &c, p, opts.frames)?;
            rows.push(row);
            sources.push(src);
        }
    }
    // One source for the whole table: wall if any row fell back to it.
    let timing = if sources.iter().all(|s| *s == TimingSource::Timestamp) {
        TimingSource::Timestamp
    } else {
        for r in &mut rows {
            r.ms_per_frame = r.wall_ms_per_frame;
        }
        TimingSource::Wall
    };
    let base: Vec<(String, f64)> = rows
        .iter()
        .filter(|r| r.representation == "rgb")
        .map(|r| (r.packing[..7].to_string(), r.ms_per_frame))
        .collect();
    for r in &mut rows {
        let fmt = &r.packing[..7];
        r.relative_cost = base
            .iter()
            .find(|(f, _)| f == fmt)
            .map(|(_, ms)| if *ms > 0.0 { r.ms_per_frame / ms } else { 0.0 })
            .unwrap_or(0.0);
    }
    Ok(BenchReport {
        scene: "quad",
        size: [opts.width, opts.height],
        frames: opts.frames,
        timing,
        adapter: gpu.adapter.clone(),
        lighting: opts.lighting.label(),
        lights: scene.lights.iter().map(|l| l.name.clone()).collect(),
        materials: scene.palette.len(),
        bases: bases.to_string(),
        rows,
    })
}

/// Renders one representation once and returns the read-back image (row-major RGBA) and its
/// row (timed over `frames` frames); for tests and tools.
pub fn render_once(
    gpu: &Gpu,
    scene: &QuadScene,
    carrier: &Carrier,
    packing: Packing,
    frames: u32,
) -> Result<(Row, Vec<[f32; 4]>), GpuError> {
    let reference = Reference::new(scene);
    let (row, _, image) = run_row(gpu, scene, &reference, carrier, packing, frames)?;
    Ok((row, image))
}
