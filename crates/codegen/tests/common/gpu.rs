//! Running a WGSL compute shader through wgpu (lavapipe in CI) and reading its output back.

#![allow(dead_code)]

use wgpu::util::DeviceExt;

/// Outcome of a GPU run.
pub enum GpuRun {
    /// One vec4 per job, as the shader wrote it.
    Output(Vec<[f32; 4]>, String),
    /// No adapter on this machine: the caller reports a skip.
    NoAdapter,
}

/// Runs entry point `main` of `wgsl` (workgroup size 64) with `jobs` bound at binding 0
/// (read-only storage, one `vec4<u32>` per job) and a `vec4<f32>` output per job at binding 1.
/// Shader or pipeline errors are returned as `Err` (they are test failures, not skips).
pub fn run_jobs(wgsl: &str, jobs: &[[u32; 4]]) -> Result<GpuRun, String> {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        // SAFETY: set before any thread of ours reads the environment (wgpu reads it while
        // enumerating adapters, below); silences a loader warning on headless machines.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", "/tmp") };
    }
    pollster::block_on(run_async(wgpu::ShaderSource::Wgsl(wgsl.into()), jobs))
}

/// [`run_jobs`] for a SPIR-V module (entry point `main`), e.g. one glslang compiled from HLSL.
pub fn run_jobs_spirv(spirv: &[u32], jobs: &[[u32; 4]]) -> Result<GpuRun, String> {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        // SAFETY: as in run_jobs.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", "/tmp") };
    }
    pollster::block_on(run_async(wgpu::ShaderSource::SpirV(spirv.into()), jobs))
}

async fn run_async(source: wgpu::ShaderSource<'_>, jobs: &[[u32; 4]]) -> Result<GpuRun, String> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter = match instance
        .request_adapter(&wgpu::RequestAdapterOptions::default())
        .await
    {
        Ok(a) => a,
        Err(_) => return Ok(GpuRun::NoAdapter),
    };
    let info = adapter.get_info();
    let adapter_name = format!(
        "{} ({:?}, driver {} {})",
        info.name, info.backend, info.driver, info.driver_info
    );
    let (device, queue) = adapter
        .request_device(&wgpu::DeviceDescriptor::default())
        .await
        .map_err(|e| format!("request_device: {e}"))?;
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("sharp generated"),
        source,
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("sharp test"),
        layout: None,
        module: &module,
        entry_point: Some("main"),
        compilation_options: Default::default(),
        cache: None,
    });
    if let Some(e) = scope.pop().await {
        return Err(format!("shader/pipeline error: {e}"));
    }
    let jobs_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("jobs"),
        contents: bytemuck::cast_slice(jobs),
        usage: wgpu::BufferUsages::STORAGE,
    });
    let size = (jobs.len() * 16) as u64;
    let out_buf = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("out"),
        size,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let read_buf = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: jobs_buf.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: out_buf.as_entire_binding(),
            },
        ],
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        pass.dispatch_workgroups((jobs.len() as u32).div_ceil(64), 1, 1);
    }
    encoder.copy_buffer_to_buffer(&out_buf, 0, &read_buf, 0, size);
    queue.submit([encoder.finish()]);
    let (tx, rx) = std::sync::mpsc::channel();
    read_buf.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| format!("poll: {e}"))?;
    rx.recv()
        .map_err(|e| e.to_string())?
        .map_err(|e| format!("map: {e}"))?;
    let data = read_buf
        .get_mapped_range(..)
        .map_err(|e| format!("mapped range: {e:?}"))?;
    let out: Vec<[f32; 4]> = bytemuck::cast_slice(&data).to_vec();
    Ok(GpuRun::Output(out, adapter_name))
}

/// The resources of one run of [`run_pipeline_once`]: jobs, the uniform blob (binding 2) and
/// the coefficient table blob (binding 3).
pub struct BufferRun<'a> {
    /// One `vec4<u32>` per job (binding 0).
    pub jobs: &'a [[u32; 4]],
    /// `SharpUniforms` bytes (binding 2, uniform).
    pub uniform: &'a [u8],
    /// `array<SharpCoefficients>` bytes (binding 3, read-only storage).
    pub table: &'a [u8],
}

/// Compiles `source` into ONE compute pipeline, then dispatches it once per run with that run's
/// buffers (bindings 0..3 of group 0; output vec4<f32> per job at binding 1). Returns the
/// outputs in run order.
pub fn run_pipeline_once(
    source: wgpu::ShaderSource<'_>,
    runs: &[BufferRun<'_>],
) -> Result<Option<Vec<Vec<[f32; 4]>>>, String> {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        // SAFETY: as in run_jobs.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", "/tmp") };
    }
    pollster::block_on(async {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let Ok(adapter) = instance
            .request_adapter(&wgpu::RequestAdapterOptions::default())
            .await
        else {
            return Ok(None);
        };
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor::default())
            .await
            .map_err(|e| format!("request_device: {e}"))?;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("sharp uniform"),
            source,
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("one pipeline"),
            layout: None,
            module: &module,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        });
        if let Some(e) = scope.pop().await {
            return Err(format!("shader/pipeline error: {e}"));
        }
        let mut outputs = Vec::new();
        for run in runs {
            let init = |label, contents: &[u8], usage| {
                device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(label),
                    contents,
                    usage,
                })
            };
            let jobs = init(
                "jobs",
                bytemuck::cast_slice(run.jobs),
                wgpu::BufferUsages::STORAGE,
            );
            let uniform = init("uniform", run.uniform, wgpu::BufferUsages::UNIFORM);
            let table = init("table", run.table, wgpu::BufferUsages::STORAGE);
            let size = (run.jobs.len() * 16) as u64;
            let out_buf = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("out"),
                size,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let read_buf = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("readback"),
                size,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: None,
                layout: &pipeline.get_bind_group_layout(0),
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: jobs.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: out_buf.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: uniform.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 3,
                        resource: table.as_entire_binding(),
                    },
                ],
            });
            let mut encoder = device.create_command_encoder(&Default::default());
            {
                let mut pass = encoder.begin_compute_pass(&Default::default());
                pass.set_pipeline(&pipeline);
                pass.set_bind_group(0, &bind_group, &[]);
                pass.dispatch_workgroups((run.jobs.len() as u32).div_ceil(64), 1, 1);
            }
            encoder.copy_buffer_to_buffer(&out_buf, 0, &read_buf, 0, size);
            queue.submit([encoder.finish()]);
            if let Some(e) = scope.pop().await {
                return Err(format!("bind group / dispatch error: {e}"));
            }
            let (tx, rx) = std::sync::mpsc::channel();
            read_buf.map_async(wgpu::MapMode::Read, .., move |r| {
                let _ = tx.send(r);
            });
            device
                .poll(wgpu::PollType::wait_indefinitely())
                .map_err(|e| format!("poll: {e}"))?;
            rx.recv()
                .map_err(|e| e.to_string())?
                .map_err(|e| format!("map: {e}"))?;
            let data = read_buf
                .get_mapped_range(..)
                .map_err(|e| format!("mapped range: {e:?}"))?;
            outputs.push(bytemuck::cast_slice::<u8, [f32; 4]>(&data).to_vec());
        }
        Ok(Some(outputs))
    })
}
