//! Why a GPU run failed.

/// Errors of the GPU renderer and bench.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No usable adapter on this machine: none at all (no GPU and no software Vulkan such as
    /// lavapipe), or only adapters that cannot render the bench's formats (an OpenGL
    /// llvmpipe cannot render to `rgba32float`).
    #[error(
        "no GPU adapter found ({0}); on Linux without a GPU install Mesa's lavapipe: \
         apt-get install -y mesa-vulkan-drivers libvulkan1"
    )]
    NoAdapter(String),
    /// Device creation, submission or read-back failed.
    #[error("GPU device error: {0}")]
    Device(String),
    /// A shader or pipeline did not validate.
    #[error("shader or pipeline error: {0}")]
    Shader(String),
    /// A user-supplied value is out of range or a file is unusable.
    #[error("{0}")]
    Input(String),
    /// The in-process fit failed.
    #[error("fit failed: {0}")]
    Fit(String),
}
