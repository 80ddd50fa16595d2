//! Headless device setup: the first Vulkan, Metal or DX12 adapter wgpu offers (lavapipe on a
//! machine without a GPU; OpenGL only as a fallback, and only if it can render the bench's
//! formats), with timestamp queries when the adapter has them.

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
    /// Opens the adapter (`WGPU_BACKEND` if set, else Vulkan / Metal / DX12, else OpenGL);
    /// [`GpuError::NoAdapter`] when there is none that can render the bench's formats.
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

/// The backends sharp-gpu is written and measured for.
const PREFERRED_BACKENDS: wgpu::Backends = wgpu::Backends::VULKAN
    .union(wgpu::Backends::METAL)
    .union(wgpu::Backends::DX12);

/// Texture formats every bench row needs, with the usages it needs of them: the colour target
/// (rendered to, copied out), the material texel formats and the Cornell box's shadow maps.
const REQUIRED_FORMATS: [(wgpu::TextureFormat, wgpu::TextureUsages); 5] = [
    (
        crate::pipeline::TARGET_FORMAT,
        wgpu::TextureUsages::RENDER_ATTACHMENT.union(wgpu::TextureUsages::COPY_SRC),
    ),
    (
        wgpu::TextureFormat::Rgba32Float,
        wgpu::TextureUsages::TEXTURE_BINDING,
    ),
    (
        wgpu::TextureFormat::Rgba16Float,
        wgpu::TextureUsages::TEXTURE_BINDING,
    ),
    (
        wgpu::TextureFormat::Rgba32Uint,
        wgpu::TextureUsages::TEXTURE_BINDING,
    ),
    (
        wgpu::TextureFormat::Depth32Float,
        wgpu::TextureUsages::RENDER_ATTACHMENT.union(wgpu::TextureUsages::TEXTURE_BINDING),
    ),
];

/// Why `adapter` cannot run the bench's pipelines (a format it cannot render to or sample),
/// or `None` when it can.
fn unusable(adapter: &wgpu::Adapter) -> Option<String> {
    let info = adapter.get_info();
    for (format, usages) in REQUIRED_FORMATS {
        let have = adapter.get_texture_format_features(format).allowed_usages;
        if !have.contains(usages) {
            return Some(format!(
                "adapter {} ({:?}) does not support {format:?} for {:?} (it has {:?})",
                info.name,
                info.backend,
                usages.difference(have),
                have
            ));
        }
    }
    None
}

/// The first usable adapter of `backends` (high performance preferred), or why there is none.
async fn adapter_of(backends: wgpu::Backends) -> Result<wgpu::Adapter, String> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends,
        ..wgpu::InstanceDescriptor::new_without_display_handle_from_env()
    });
    let adapter = instance
        .request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            ..Default::default()
        })
        .await
        .map_err(|e| format!("{backends:?}: {e}"))?;
    match unusable(&adapter) {
        Some(why) => Err(why),
        None => Ok(adapter),
    }
}

/// The adapter: `WGPU_BACKEND`'s backends when it is set; else Vulkan, Metal or DX12, falling
/// back to an OpenGL adapter only when none of those exists. An adapter that cannot render
/// the bench's formats (an OpenGL llvmpipe cannot render to `rgba32float`) is no adapter:
/// [`GpuError::NoAdapter`], so the CLI exits 3 and the tests print SKIPPED instead of failing
/// on a pipeline error.
async fn choose_adapter() -> Result<wgpu::Adapter, GpuError> {
    if let Some(backends) = wgpu::Backends::from_env() {
        return adapter_of(backends)
            .await
            .map_err(|e| GpuError::NoAdapter(format!("WGPU_BACKEND: {e}")));
    }
    match adapter_of(PREFERRED_BACKENDS).await {
        Ok(a) => Ok(a),
        Err(preferred) => adapter_of(wgpu::Backends::GL).await.map_err(|gl| {
            GpuError::NoAdapter(format!("no usable adapter: {preferred}; fallback {gl}"))
        }),
    }
}

async fn open() -> Result<Gpu, GpuError> {
    let adapter = choose_adapter().await?;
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
            // Large frames with 16 spectral layers need more than the default limits (in a
            // texture, or in storage buffers of up to the adapter's binding size).
            required_limits: wgpu::Limits {
                max_texture_dimension_2d: limits.max_texture_dimension_2d,
                max_texture_array_layers: limits.max_texture_array_layers,
                max_buffer_size: limits.max_buffer_size,
                max_storage_buffer_binding_size: limits.max_storage_buffer_binding_size,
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
