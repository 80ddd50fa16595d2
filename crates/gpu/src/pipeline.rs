//! The render pipeline of the quad test: one material array texture and one uniform in, an
//! `rgba32float` colour target out (so the read-back carries the shader's f32 result), timed
//! frame by frame and read back once.

use crate::GpuError;
use crate::device::Gpu;
use crate::timing::{FrameTimer, TimingSource, map_read, median, wait};
use std::time::Instant;
use wgpu::util::DeviceExt;

/// Format of the colour target.
pub const TARGET_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// The materials a quad pass reads.
#[derive(Clone, Copy)]
pub enum MaterialBinding<'a> {
    /// An array texture at binding 0, of sample type float (uint for the half-float packing).
    Texture {
        /// Its `D2Array` view.
        view: &'a wgpu::TextureView,
        /// Its sample type.
        sample_type: wgpu::TextureSampleType,
    },
    /// Read-only storage buffers at bindings 2, 3, ... ([`crate::storage`]).
    Buffers(&'a [wgpu::Buffer]),
}

/// A compiled quad pass with its resources.
pub struct QuadPass {
    pipeline: wgpu::RenderPipeline,
    bind_group: wgpu::BindGroup,
    target: wgpu::Texture,
    target_view: wgpu::TextureView,
    width: u32,
    height: u32,
}

/// A frame the bench can time: one render pass recorded into an encoder.
pub trait FramePass {
    /// Records one frame, with the timestamp writes of the timer if given.
    fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    );
}

impl FramePass for QuadPass {
    fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        QuadPass::encode(self, encoder, timestamps);
    }
}

/// Renders one untimed warm-up frame of every pass, then `frames` rounds of one frame of each
/// pass in turn, each frame submitted alone and waited for. Returns the times of each pass.
pub fn time_interleaved(
    gpu: &Gpu,
    passes: &[&dyn FramePass],
    frames: u32,
) -> Result<Vec<FrameTimes>, GpuError> {
    let frames = frames.clamp(1, crate::timing::MAX_FRAMES);
    for p in passes {
        let mut warm = gpu.device.create_command_encoder(&Default::default());
        p.encode(&mut warm, None);
        gpu.queue.submit([warm.finish()]);
        wait(&gpu.device)?;
    }
    let timers: Vec<Option<FrameTimer>> = passes
        .iter()
        .map(|_| gpu.timestamps.then(|| FrameTimer::new(&gpu.device, frames)))
        .collect();
    let mut wall: Vec<Vec<f64>> = vec![Vec::with_capacity(frames as usize); passes.len()];
    for f in 0..frames {
        for (i, p) in passes.iter().enumerate() {
            let start = Instant::now();
            let mut encoder = gpu.device.create_command_encoder(&Default::default());
            p.encode(&mut encoder, timers[i].as_ref().map(|t| t.writes(f)));
            gpu.queue.submit([encoder.finish()]);
            wait(&gpu.device)?;
            wall[i].push(start.elapsed().as_secs_f64() * 1e3);
        }
    }
    let mut out = Vec::with_capacity(passes.len());
    for (timer, wall_ms) in timers.into_iter().zip(wall) {
        let gpu_ms = match timer {
            Some(t) => Some(t.read_ms(&gpu.device, &gpu.queue)?),
            None => None,
        };
        // A driver that reports zero-length passes has no usable timestamps.
        out.push(match gpu_ms {
            Some(ms) if ms.iter().all(|x| *x > 0.0 && x.is_finite()) => FrameTimes {
                source: TimingSource::Timestamp,
                ms,
                wall_ms,
            },
            _ => FrameTimes {
                source: TimingSource::Wall,
                ms: wall_ms.clone(),
                wall_ms,
            },
        });
    }
    Ok(out)
}

/// Per-frame times of one representation.
#[derive(Clone, Debug)]
pub struct FrameTimes {
    /// Where `ms` comes from.
    pub source: TimingSource,
    /// Milliseconds of each frame (GPU pass time or wall time, per `source`).
    pub ms: Vec<f64>,
    /// Wall milliseconds of each frame (submit to idle), whatever `source` is.
    pub wall_ms: Vec<f64>,
}

impl FrameTimes {
    /// Median of `ms`.
    pub fn median_ms(&self) -> f64 {
        median(&self.ms)
    }
}

impl QuadPass {
    /// Compiles `wgsl` (entry points `vs_main`, `fs_main`) and binds `materials` and the
    /// uniform `scene` (f32 words, laid out as the shader's `Scene`).
    pub fn new(
        gpu: &Gpu,
        wgsl: &str,
        materials: MaterialBinding<'_>,
        scene: &[f32],
        width: u32,
        height: u32,
    ) -> Result<QuadPass, GpuError> {
        let device = &gpu.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let fragment_entry = |binding, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty,
            count: None,
        };
        let mut layout_entries = vec![fragment_entry(
            1,
            wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
        )];
        match materials {
            MaterialBinding::Texture { sample_type, .. } => layout_entries.push(fragment_entry(
                0,
                wgpu::BindingType::Texture {
                    sample_type,
                    view_dimension: wgpu::TextureViewDimension::D2Array,
                    multisampled: false,
                },
            )),
            MaterialBinding::Buffers(buffers) => {
                for k in 0..buffers.len() as u32 {
                    layout_entries.push(fragment_entry(
                        crate::storage::FIRST_BINDING + k,
                        wgpu::BindingType::Buffer {
                            ty: wgpu::BufferBindingType::Storage { read_only: true },
                            has_dynamic_offset: false,
                            min_binding_size: None,
                        },
                    ));
                }
            }
        }
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("sharp-gpu quad"),
            source: wgpu::ShaderSource::Wgsl(wgsl.into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("quad"),
            entries: &layout_entries,
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("quad"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("quad"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: TARGET_FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("scene"),
            contents: bytemuck::cast_slice(scene),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let mut group_entries = vec![wgpu::BindGroupEntry {
            binding: 1,
            resource: uniform.as_entire_binding(),
        }];
        match materials {
            MaterialBinding::Texture { view, .. } => group_entries.push(wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(view),
            }),
            MaterialBinding::Buffers(buffers) => {
                for (k, b) in buffers.iter().enumerate() {
                    group_entries.push(wgpu::BindGroupEntry {
                        binding: crate::storage::FIRST_BINDING + k as u32,
                        resource: b.as_entire_binding(),
                    });
                }
            }
        }
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("quad"),
            layout: &layout,
            entries: &group_entries,
        });
        let target = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("colour target"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: TARGET_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let target_view = target.create_view(&Default::default());
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Shader(e.to_string()));
        }
        Ok(QuadPass {
            pipeline,
            bind_group,
            target,
            target_view,
            width,
            height,
        })
    }

    /// Records one frame: clear, draw the quad.
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("quad"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &self.target_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: timestamps,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.draw(0..6, 0..1);
    }

    /// Renders one frame and reads the colour target back: `width * height` RGBA values,
    /// row-major from the top-left.
    pub fn read_back(&self, gpu: &Gpu) -> Result<Vec<[f32; 4]>, GpuError> {
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        self.encode(&mut encoder, None);
        read_target(gpu, encoder, &self.target, self.width, self.height)
    }
}

/// Copies the `rgba32float` texture `target` (`width x height`) to the host after the work
/// already recorded in `encoder`: `width * height` RGBA values, row-major from the top-left.
pub fn read_target(
    gpu: &Gpu,
    mut encoder: wgpu::CommandEncoder,
    target: &wgpu::Texture,
    width: u32,
    height: u32,
) -> Result<Vec<[f32; 4]>, GpuError> {
    let row = u64::from(width) * 16;
    let padded = row.div_ceil(256) * 256;
    let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("read-back"),
        size: padded * u64::from(height),
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture: target,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded as u32),
                rows_per_image: Some(height),
            },
        },
        wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
    );
    gpu.queue.submit([encoder.finish()]);
    let bytes = map_read(&gpu.device, &buffer)?;
    let mut out = Vec::with_capacity(width as usize * height as usize);
    for y in 0..height as usize {
        let start = y * padded as usize;
        let texels: &[[f32; 4]] = bytemuck::cast_slice(&bytes[start..start + row as usize]);
        out.extend_from_slice(texels);
    }
    Ok(out)
}
