//! Headless device setup: the first adapter wgpu offers (lavapipe on a machine without a GPU),
//! with timestamp queries when the adapter has them.

use crate::GpuError;
use serde::Serialize;

/// What the bench prints about the adapter.
#[derive(Clone, Debug, Serialize)]
pub struct AdapterSummary {
    /// Adapter name (e.g. `llvmpipe (LLVM 15.0.7, 256 bits)`).
    pub name: String,
    /// Backend (`Vulkan`, `Metal`, `Dx12`, `Gl`).
    pub backend: String,
    /// Device type (`Cpu`, `DiscreteGpu`, `IntegratedGpu`, ...).
    pub device_type: String,
    /// Driver name and version information.
    pub driver: String,
}

/// A device and queue ready to render.
pub struct Gpu {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// Adapter description.
    pub adapter: AdapterSummary,
    /// Whether render passes can write GPU timestamps.
    pub timestamps: bool,
}

impl Gpu {
    /// Opens the default adapter; [`GpuError::NoAdapter`] when there is none.
    ///
    /// Sets `XDG_RUNTIME_DIR=/tmp` when it is unset (silences a Vulkan loader warning on
    /// headless machines); call this before spawning threads that read the environment.
    pub fn new() -> Result<Gpu, GpuError> {
        if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
            // SAFETY: called before this process's renderer threads exist; wgpu reads the
            // variable only while enumerating adapters, below.
            unsafe { std::env::set_var("XDG_RUNTIME_DIR", "/tmp") };
        }
        pollster::block_on(open())
    }
}

async fn open() -> Result<Gpu, GpuError> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter = instance
        .request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            ..Default::default()
        })
        .await
        .map_err(|e| GpuError::NoAdapter(e.to_string()))?;
    let info = adapter.get_info();
    let timestamps = adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY);
    let required_features = if timestamps {
        wgpu::Features::TIMESTAMP_QUERY
    } else {
        wgpu::Features::empty()
    };
    let limits = adapter.limits();
    let (device, queue) = adapter
        .request_device(&wgpu::DeviceDescriptor {
            label: Some("sharp-gpu"),
            required_features,
            // Large frames with 16 spectral layers need more than the default limits.
            required_limits: wgpu::Limits {
                max_texture_dimension_2d: limits.max_texture_dimension_2d,
                max_texture_array_layers: limits.max_texture_array_layers,
                max_buffer_size: limits.max_buffer_size,
                ..wgpu::Limits::default()
            },
            ..Default::default()
        })
        .await
        .map_err(|e| GpuError::Device(format!("request_device: {e}")))?;
    let driver = if info.driver_info.is_empty() {
        info.driver.clone()
    } else {
        format!("{} {}", info.driver, info.driver_info)
    };
    Ok(Gpu {
        device,
        queue,
        adapter: AdapterSummary {
            name: info.name.clone(),
            backend: format!("{:?}", info.backend),
            device_type: format!("{:?}", info.device_type),
            driver,
        },
        timestamps,
    })
}
