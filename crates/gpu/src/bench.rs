//! The quad bench: every requested representation rendered on one adapter in one run,
//! timed, read back and compared with the f64 reference.

use crate::GpuError;
use crate::carriers::{self, Carrier};
use crate::device::{AdapterSummary, Gpu};
use crate::pipeline::{FramePass, FrameTimes, MaterialBinding, QuadPass, time_interleaved};
use crate::reference::{DeStats, Reference, model_stats};
use crate::representation::{Packing, Representation, Storage, TexelFormat, texture_bytes};
use crate::scene::{Lighting, QuadScene, SceneSpectra};
use crate::shaders::{ShaderLights, quad_module};
use crate::storage::BufferLayout;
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
    /// Lighting (quad only; the box is lit by its area light).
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
    /// `rgba32f-3` (alpha reserved), `rgba32f-4`, `rgba16f-3`, `rgba16f-4`, `rgba32ui-h8`
    /// (eight half floats per `rgba32uint` texel); `buffer-` before it when the values are in
    /// storage buffers.
    pub packing: String,
    /// `texture` or `buffer`: where the material values live.
    pub storage: Storage,
    /// The packing's texel format (what `relative_to` is chosen by).
    #[serde(skip)]
    pub texel_format: TexelFormat,
    /// Texture layers.
    pub layers: usize,
    /// Bytes of the material texture.
    pub texture_bytes: u64,
    /// Median milliseconds per frame (timestamp or wall, per the report's `timing`).
    pub ms_per_frame: f64,
    /// Median wall milliseconds per frame (submit to idle).
    pub wall_ms_per_frame: f64,
    /// Every timed frame's milliseconds, in the order rendered (the source of
    /// `ms_per_frame`; frame k of every row was rendered in the same round).
    pub frame_ms: Vec<f64>,
    /// Every timed frame's wall milliseconds (replaces `frame_ms` when the table falls back
    /// to wall time).
    #[serde(skip)]
    pub wall_frame_ms: Vec<f64>,
    /// `ms_per_frame` over the RGB row named by `relative_to`.
    pub relative_cost: f64,
    /// The row `relative_cost` divides by, as `rgb <packing>`: the RGB row with the same
    /// texel format for the float packings; for `rgba32ui-h8` rows the RGB row with the
    /// cheapest RGB texel format in the run (rgba16f, the RGB, when it is there; then
    /// rgba32f; else the RGB row in `rgba32ui-h8`). Empty when there is no such row.
    pub relative_to: String,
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
    /// `quad` or `cornell_box`.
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
    /// The Cornell box's light samples, shadow maps and compared pixels (box only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cornell_box: Option<crate::box_bench::BoxInfo>,
}

impl BenchReport {
    /// The report as the text table `sharp bench gpu` prints.
    pub fn to_text(&self) -> String {
        let r = self;
        let mut out = String::new();
        out += &format!(
            "adapter: {} | backend {} | {} | driver {}\n",
            r.adapter.name, r.adapter.backend, r.adapter.device_type, r.adapter.driver
        );
        out += &format!(
            "scene: {} {}x{}, {} ({}), {} materials, {} frames, timing: {}\n",
            r.scene,
            r.size[0],
            r.size[1],
            r.lighting,
            r.lights.join(", "),
            r.materials,
            r.frames,
            match r.timing {
                TimingSource::Timestamp => "GPU timestamps (median)",
                TimingSource::Wall => "submit-and-wait wall time (median)",
            }
        );
        out += &format!("bases: {}\n", r.bases);
        out += &format!(
            "{:<9} {:>3} {:<11} {:>6} {:>12} {:>9} {:>7}   {:>22}   {:>22}\n",
            "repr",
            "m",
            "packing",
            "layers",
            "tex bytes",
            "ms/frame",
            "vs RGB",
            "dE00 GPU med/p99/max",
            "dE00 CPU f64 med/p99/max"
        );
        for row in &r.rows {
            out += &format!(
                "{:<9} {:>3} {:<11} {:>6} {:>12} {:>9.3} {:>6.2}x   {:>6.3} {:>7.3} {:>7.3}   {:>6.3} {:>7.3} {:>7.3}\n",
                row.representation,
                row.m,
                row.packing,
                row.layers,
                row.texture_bytes,
                row.ms_per_frame,
                row.relative_cost,
                row.de00.median,
                row.de00.p99,
                row.de00.max,
                row.de00_cpu_f64.median,
                row.de00_cpu_f64.p99,
                row.de00_cpu_f64.max
            );
        }
        let mut bases: Vec<&str> = Vec::new();
        for row in r
            .rows
            .iter()
            .filter(|row| row.packing == Packing::H8.to_string())
        {
            if !row.relative_to.is_empty() && !bases.contains(&row.relative_to.as_str()) {
                bases.push(&row.relative_to);
            }
        }
        if !bases.is_empty() {
            out += &format!(
                "vs RGB: float rows over the RGB row of their texel format; {} rows over {}\n",
                Packing::H8,
                bases.join(", ")
            );
        }
        if let Some(b) = &r.cornell_box {
            out += &format!(
                "cornell box: {} | light {} | {} light samples, {}^2 shadow maps | atlas {}x{} | \
                     {} pixels compared ({} emitter, {} background, {} unlit left out)\n",
                b.scene_file,
                b.light,
                b.light_samples,
                b.shadow_map_size,
                b.atlas[0],
                b.atlas[1],
                b.pixels_compared,
                b.pixels_emitter,
                b.pixels_background,
                b.pixels_unlit
            );
        }
        out
    }
}

/// One representation ready to render: its pass (which owns nothing the texture needs after
/// binding, so the texture is kept alongside) and what its row reports.
struct Prepared {
    pass: QuadPass,
    // The texture or buffers the pass reads, kept alive while it runs.
    _texture: Option<wgpu::Texture>,
    _buffers: Vec<wgpu::Buffer>,
    rep: Representation,
    packing: Packing,
    storage: Storage,
    layers: usize,
    bytes: u64,
}

/// The storage-buffer layout of the spectral rows in `format` on `gpu` (buffers of at most
/// `cap` bytes, or of the adapter's binding limit), or why there is none.
fn spectral_buffer_layout(
    gpu: &Gpu,
    scene: &QuadScene,
    format: TexelFormat,
    cap: Option<u64>,
) -> Result<BufferLayout, String> {
    let limits = gpu.device.limits();
    let max_binding = limits
        .max_storage_buffer_binding_size
        .min(limits.max_buffer_size)
        .min(cap.unwrap_or(u64::MAX));
    BufferLayout::new(
        scene.width,
        scene.height,
        Representation::Spectral.layers(Packing::full(format)),
        format,
        max_binding,
    )
}

/// Where a row with this buffer layout (none: a texture) keeps its materials.
fn storage_of(buffer_layout: Option<&BufferLayout>) -> Storage {
    match buffer_layout {
        None => Storage::Texture,
        Some(_) => Storage::Buffer,
    }
}

/// Uploads the materials of `carrier` under `packing` (a texture, or storage buffers of
/// `buffer_layout`) and compiles its pass.
fn prepare(
    gpu: &Gpu,
    scene: &QuadScene,
    carrier: &Carrier,
    packing: Packing,
    buffer_layout: Option<BufferLayout>,
) -> Result<Prepared, GpuError> {
    let rep = carrier.rep;
    let layers = rep.layers(packing);
    let limits = gpu.device.limits();
    let storage = storage_of(buffer_layout.as_ref());
    if storage == Storage::Texture && layers as u32 > limits.max_texture_array_layers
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
    let lights = ShaderLights {
        count: scene.lights.len(),
        ambient: scene.lighting == Lighting::Ambient,
    };
    let wgsl = quad_module(
        rep,
        packing,
        lights,
        carrier.generated.as_deref(),
        buffer_layout.as_ref(),
    );
    let uniform = carriers::uniform(scene, carrier);
    let (pass, texture, buffers) = match buffer_layout {
        None => {
            let (texture, view) = upload(
                &gpu.device,
                &gpu.queue,
                packing.format,
                scene.width,
                scene.height,
                layers,
                &data,
            );
            drop(data);
            let binding = MaterialBinding::Texture {
                view: &view,
                sample_type: packing.format.sample_type(),
            };
            let pass = QuadPass::new(gpu, &wgsl, binding, &uniform, scene.width, scene.height)?;
            (pass, Some(texture), Vec::new())
        }
        Some(layout) => {
            let buffers = layout.upload(&gpu.device, &data);
            drop(data);
            let binding = MaterialBinding::Buffers(&buffers);
            let pass = QuadPass::new(gpu, &wgsl, binding, &uniform, scene.width, scene.height)?;
            (pass, None, buffers)
        }
    };
    Ok(Prepared {
        pass,
        _texture: texture,
        _buffers: buffers,
        rep,
        packing,
        storage,
        layers,
        bytes,
    })
}

/// The row of a prepared representation, from its times and read-back image.
fn finish_row(
    scene: &QuadScene,
    reference: &Reference,
    carrier: &Carrier,
    p: &Prepared,
    times: &FrameTimes,
    image: &[[f32; 4]],
) -> Row {
    let de00 = crate::reference::image_stats(reference, image);
    let cpu = model_stats(scene, reference, &carrier.model);
    let mut row = measured_row(&p.rep, p.packing, p.layers, p.bytes, times, de00, cpu);
    if p.storage == Storage::Buffer {
        row.storage = Storage::Buffer;
        row.packing = Storage::Buffer.packing_name(p.packing);
    }
    row
}

/// A row from what was measured: the representation and its texture, the frame times, the
/// read-back image's dE00 and the same shading's f64 dE00 (`relative_cost` is filled in by
/// [`finish_rows`]), with the materials in a texture. Shared by every scene of the bench.
pub(crate) fn measured_row(
    rep: &Representation,
    packing: Packing,
    layers: usize,
    bytes: u64,
    times: &FrameTimes,
    de00: DeStats,
    cpu: DeStats,
) -> Row {
    Row {
        representation: rep.kind(),
        m: rep.values(),
        packing: packing.to_string(),
        storage: Storage::Texture,
        texel_format: packing.format,
        layers,
        texture_bytes: bytes,
        ms_per_frame: times.median_ms(),
        wall_ms_per_frame: median(&times.wall_ms),
        frame_ms: times.ms.clone(),
        wall_frame_ms: times.wall_ms.clone(),
        relative_cost: 0.0,
        relative_to: String::new(),
        de00,
        de00_cpu_f64: cpu,
        de00_added_by_gpu: de00.minus(&cpu),
        basis: None,
    }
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
    let p = prepare(gpu, scene, carrier, packing, None)?;
    let times = time_interleaved(gpu, &[&p.pass as &dyn FramePass], frames)?.remove(0);
    let image = p.pass.read_back(gpu)?;
    let row = finish_row(scene, reference, carrier, &p, &times, &image);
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
    let (carriers_list, texture_plan) = plan_rows(&scene, opts, bundles)?;
    let mut plan: Vec<(usize, Packing, Option<BufferLayout>)> =
        texture_plan.iter().map(|&(c, p)| (c, p, None)).collect();
    // Spectral also from storage buffers (the 32-bit float and half-float packings), so the
    // table shows which of the two is faster on this adapter.
    for &(c, p) in &texture_plan {
        if carriers_list[c].0.rep == Representation::Spectral && p.format != TexelFormat::Rgba16f {
            match spectral_buffer_layout(gpu, &scene, p.format, None) {
                Ok(layout) => plan.push((c, p, Some(layout))),
                Err(why) => progress(&format!(
                    "no spectral {} row: {why}",
                    Storage::Buffer.packing_name(p)
                )),
            }
        }
    }
    let mut prepared = Vec::with_capacity(plan.len());
    for &(c, p, layout) in &plan {
        let carrier = &carriers_list[c].0;
        let storage = storage_of(layout.as_ref());
        progress(&format!(
            "preparing {} {} {}",
            carrier.rep.kind(),
            carrier.rep.values(),
            storage.packing_name(p)
        ));
        prepared.push(prepare(gpu, &scene, carrier, p, layout)?);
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
    for ((&(c, _, _), p), t) in plan.iter().zip(&prepared).zip(&times) {
        let (carrier, basis) = &carriers_list[c];
        let image = p.pass.read_back(gpu)?;
        let mut row = finish_row(&scene, &reference, carrier, p, t, &image);
        row.basis = basis.clone();
        rows.push(row);
        sources.push(t.source);
    }
    let timing = finish_rows(&mut rows, &sources);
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
        cornell_box: None,
    })
}

/// The carriers of a run (RGB, one per bundle, spectral if asked) and the rows to render:
/// (carrier index, packing), RGB once per texel format in use, each sharp basis in every
/// packing, spectral four per texel in each format.
#[allow(clippy::type_complexity)]
pub(crate) fn plan_rows(
    scene: &impl SceneSpectra,
    opts: &BenchOptions,
    bundles: &[NamedBundle],
) -> Result<(Vec<(Carrier, Option<String>)>, Vec<(usize, Packing)>), GpuError> {
    let mut formats: Vec<TexelFormat> = Vec::new();
    for p in &opts.packings {
        if !formats.contains(&p.format) {
            formats.push(p.format);
        }
    }
    // Every representation is prepared first and the frames are interleaved (frame f of
    // every representation, then frame f + 1), so that load from other processes on a shared
    // machine (lavapipe runs on the CPU) drifts into every row alike.
    let mut carriers_list: Vec<(Carrier, Option<String>)> = vec![(carriers::rgb(scene), None)];
    let mut plan: Vec<(usize, Packing)> = formats
        .iter()
        .map(|&format| (0, Packing::rgb(format)))
        .collect();
    for b in bundles {
        carriers_list.push((
            carriers::sharp(scene, &b.bundle, &b.name)?,
            Some(b.name.clone()),
        ));
        let c = carriers_list.len() - 1;
        plan.extend(opts.packings.iter().map(|&p| (c, p)));
    }
    if opts.spectral {
        carriers_list.push((carriers::spectral(scene)?, None));
        let c = carriers_list.len() - 1;
        plan.extend(formats.iter().map(|&format| (c, Packing::full(format))));
    }
    Ok((carriers_list, plan))
}

/// One timing source for the whole table (wall if any row fell back to it) and each row's
/// cost over its baseline RGB row (see [`Row::relative_to`]).
pub(crate) fn finish_rows(rows: &mut [Row], sources: &[TimingSource]) -> TimingSource {
    // One source for the whole table: wall if any row fell back to it.
    let timing = if sources.iter().all(|s| *s == TimingSource::Timestamp) {
        TimingSource::Timestamp
    } else {
        for r in rows.iter_mut() {
            r.ms_per_frame = r.wall_ms_per_frame;
            r.frame_ms = r.wall_frame_ms.clone();
        }
        TimingSource::Wall
    };
    let base: Vec<(TexelFormat, String, f64)> = rows
        .iter()
        .filter(|r| r.representation == "rgb" && r.storage == Storage::Texture)
        .map(|r| (r.texel_format, r.packing.clone(), r.ms_per_frame))
        .collect();
    let cheapest = base.iter().min_by_key(|(f, _, _)| f.baseline_rank());
    for r in rows.iter_mut() {
        let baseline = match r.texel_format {
            TexelFormat::Rgba32uiH8 => cheapest,
            f => base.iter().find(|(bf, _, _)| *bf == f),
        };
        (r.relative_cost, r.relative_to) = match baseline {
            Some((_, name, ms)) => (
                if *ms > 0.0 { r.ms_per_frame / ms } else { 0.0 },
                format!("rgb {name}"),
            ),
            None => (0.0, String::new()),
        };
    }
    timing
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

/// Renders the spectral `carrier` once from storage buffers of at most `max_binding` bytes each
/// (the adapter's limit when `None`) and returns its row (timed over `frames` frames) and the
/// read-back image; for tests and tools.
pub fn render_spectral_from_buffers(
    gpu: &Gpu,
    scene: &QuadScene,
    carrier: &Carrier,
    packing: Packing,
    max_binding: Option<u64>,
    frames: u32,
) -> Result<(Row, Vec<[f32; 4]>), GpuError> {
    if carrier.rep != Representation::Spectral {
        return Err(GpuError::Input(format!(
            "storage buffers hold spectral materials only, not {}",
            carrier.rep.kind()
        )));
    }
    let layout =
        spectral_buffer_layout(gpu, scene, packing.format, max_binding).map_err(GpuError::Input)?;
    let reference = Reference::new(scene);
    let p = prepare(gpu, scene, carrier, packing, Some(layout))?;
    let times = time_interleaved(gpu, &[&p.pass as &dyn FramePass], frames)?.remove(0);
    let image = p.pass.read_back(gpu)?;
    Ok((
        finish_row(scene, &reference, carrier, &p, &times, &image),
        image,
    ))
}
