//! The Cornell box on the GPU: the resources every representation shares (vertex buffer,
//! `Geometry` uniform, the shadow maps, rendered once: the scene is static), and one shading
//! pass per representation (depth-tested triangles into an `rgba32float` target, timed and
//! read back like the quad's).

use crate::GpuError;
use crate::box_shaders::shadow_module;
use crate::cornell::{BoxScene, Vertex};
use crate::device::Gpu;
use crate::pipeline::{FramePass, TARGET_FORMAT, read_target};
use crate::timing::wait;
use wgpu::util::DeviceExt;

const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// What every representation's pass shares.
pub struct BoxShared {
    vertices: wgpu::Buffer,
    vertex_count: u32,
    geometry: wgpu::Buffer,
    _shadow: wgpu::Texture,
    shadow_view: wgpu::TextureView,
    width: u32,
    height: u32,
}

fn vertex_layout() -> [wgpu::VertexAttribute; 5] {
    wgpu::vertex_attr_array![
        0 => Float32x3,
        1 => Float32,
        2 => Float32x3,
        3 => Float32x2,
        4 => Float32x4,
    ]
    .map(|mut a| {
        // The Vertex struct's offsets: position 0, kind 12, normal 16, uv 32, region 48.
        a.offset = match a.shader_location {
            0 => 0,
            1 => 12,
            2 => 16,
            3 => 32,
            _ => 48,
        };
        a
    })
}

fn texture_2d(
    device: &wgpu::Device,
    label: &str,
    size: (u32, u32, u32),
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: size.2,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

fn uniform_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn array_texture_entry(
    binding: u32,
    sample_type: wgpu::TextureSampleType,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type,
            view_dimension: wgpu::TextureViewDimension::D2Array,
            multisampled: false,
        },
        count: None,
    }
}

fn depth_state() -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format: DEPTH_FORMAT,
        depth_write_enabled: Some(true),
        depth_compare: Some(wgpu::CompareFunction::Less),
        stencil: wgpu::StencilState::default(),
        bias: wgpu::DepthBiasState::default(),
    }
}

impl BoxShared {
    /// Uploads the geometry and renders one shadow map per light sample.
    pub fn new(gpu: &Gpu, scene: &BoxScene) -> Result<BoxShared, GpuError> {
        let device = &gpu.device;
        let limits = device.limits();
        let n = scene.samples.len() as u32;
        let size = scene.shadow_size;
        if size > limits.max_texture_dimension_2d
            || n > limits.max_texture_array_layers
            || scene.width > limits.max_texture_dimension_2d
            || scene.height > limits.max_texture_dimension_2d
        {
            return Err(GpuError::Input(format!(
                "frame {}x{} or {n} shadow maps of {size}^2 exceed this adapter's texture limits",
                scene.width, scene.height
            )));
        }
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("box vertices"),
            contents: bytemuck::cast_slice(&scene.vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let geometry = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("box geometry"),
            contents: bytemuck::cast_slice(&scene.geometry_uniform()),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let shadow = texture_2d(
            device,
            "shadow maps",
            (size, size, n),
            DEPTH_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("box shadow"),
            source: wgpu::ShaderSource::Wgsl(shadow_module(scene.samples.len()).into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("box shadow"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT),
                uniform_entry(1, wgpu::ShaderStages::VERTEX),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("box shadow"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let attributes = vertex_layout();
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("box shadow"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_shadow"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: size_of::<Vertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attributes,
                })],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(depth_state()),
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_shadow"),
                compilation_options: Default::default(),
                targets: &[],
            }),
            multiview_mask: None,
            cache: None,
        });
        let mut encoder = device.create_command_encoder(&Default::default());
        let mut keep = Vec::new();
        for s in 0..n {
            let index = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("shadow pass index"),
                contents: bytemuck::cast_slice(&[s, 0, 0, 0]),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("box shadow"),
                layout: &layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: geometry.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: index.as_entire_binding(),
                    },
                ],
            });
            let layer = shadow.create_view(&wgpu::TextureViewDescriptor {
                dimension: Some(wgpu::TextureViewDimension::D2),
                base_array_layer: s,
                array_layer_count: Some(1),
                ..Default::default()
            });
            {
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("shadow"),
                    color_attachments: &[],
                    depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                        view: &layer,
                        depth_ops: Some(wgpu::Operations {
                            // Empty texels hold the far plane: nothing in the way.
                            load: wgpu::LoadOp::Clear(1.0),
                            store: wgpu::StoreOp::Store,
                        }),
                        stencil_ops: None,
                    }),
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                pass.set_pipeline(&pipeline);
                pass.set_bind_group(0, &bind, &[]);
                pass.set_vertex_buffer(0, vertices.slice(..));
                // Emitters are last in the buffer and cast no shadow.
                pass.draw(0..scene.surface_vertices, 0..1);
            }
            keep.push((index, bind));
        }
        gpu.queue.submit([encoder.finish()]);
        wait(device)?;
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Shader(e.to_string()));
        }
        let shadow_view = shadow.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        Ok(BoxShared {
            vertices,
            vertex_count: scene.vertices.len() as u32,
            geometry,
            _shadow: shadow,
            shadow_view,
            width: scene.width,
            height: scene.height,
        })
    }
}

/// One compiled shading pass of the box (a representation's `fs_main`, or `fs_gbuffer`).
pub struct BoxPass {
    pipeline: wgpu::RenderPipeline,
    bind_group: wgpu::BindGroup,
    target: wgpu::Texture,
    target_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
    vertices: wgpu::Buffer,
    vertex_count: u32,
    width: u32,
    height: u32,
}

impl BoxPass {
    /// Compiles `wgsl` with fragment entry point `entry` and binds the atlas `materials` (of
    /// sample type `materials_type`: float, or uint for the half-float packing), the shared
    /// geometry and shadow maps, and the `shading` uniform (f32 words).
    pub fn new(
        gpu: &Gpu,
        shared: &BoxShared,
        wgsl: &str,
        entry: &str,
        materials: &wgpu::TextureView,
        materials_type: wgpu::TextureSampleType,
        shading: &[f32],
    ) -> Result<BoxPass, GpuError> {
        let device = &gpu.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("sharp-gpu box"),
            source: wgpu::ShaderSource::Wgsl(wgsl.into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("box"),
            entries: &[
                array_texture_entry(0, materials_type),
                uniform_entry(1, wgpu::ShaderStages::VERTEX_FRAGMENT),
                array_texture_entry(2, wgpu::TextureSampleType::Depth),
                uniform_entry(3, wgpu::ShaderStages::FRAGMENT),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("box"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let attributes = vertex_layout();
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("box"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: size_of::<Vertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attributes,
                })],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(depth_state()),
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some(entry),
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
            label: Some("box shading"),
            contents: bytemuck::cast_slice(shading),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("box"),
            layout: &layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(materials),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: shared.geometry.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(&shared.shadow_view),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: uniform.as_entire_binding(),
                },
            ],
        });
        let (w, h) = (shared.width, shared.height);
        let target = texture_2d(
            device,
            "box colour",
            (w, h, 1),
            TARGET_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let depth = texture_2d(
            device,
            "box depth",
            (w, h, 1),
            DEPTH_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Shader(e.to_string()));
        }
        Ok(BoxPass {
            pipeline,
            bind_group,
            target_view: target.create_view(&Default::default()),
            depth_view: depth.create_view(&Default::default()),
            target,
            vertices: shared.vertices.clone(),
            vertex_count: shared.vertex_count,
            width: w,
            height: h,
        })
    }

    /// Renders one frame and reads the target back (row-major RGBA from the top-left).
    pub fn read_back(&self, gpu: &Gpu) -> Result<Vec<[f32; 4]>, GpuError> {
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        self.encode(&mut encoder, None);
        read_target(gpu, encoder, &self.target, self.width, self.height)
    }
}

impl FramePass for BoxPass {
    fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("box"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &self.target_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: timestamps,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.draw(0..self.vertex_count, 0..1);
    }
}
