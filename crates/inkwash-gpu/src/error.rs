//! [`GpuError`]: everything the GPU pipeline can fail with.

/// An error of the GPU pipeline.
///
/// Every variant's message says what went wrong and, where there is one, how to fix it.
#[derive(thiserror::Error, Debug)]
pub enum GpuError {
    /// No usable adapter: no GPU, no software rasteriser, or the one named by
    /// `WGPU_ADAPTER_NAME` / `WGPU_BACKEND` is absent.
    #[error(
        "no GPU adapter available ({reason}). Install a Vulkan driver; with no GPU, Mesa's \
         software rasteriser lavapipe works (Debian/Ubuntu: `apt-get install mesa-vulkan-drivers \
         libvulkan1`), then run with WGPU_BACKEND=vulkan"
    )]
    NoAdapter {
        /// Why: what was looked for and what was found.
        reason: String,
    },
    /// The adapter lacks something a requested option needs (e.g. a renderable
    /// `rgba32float`).
    #[error("the GPU adapter {adapter} does not support {what}")]
    Unsupported {
        /// The adapter's name.
        adapter: String,
        /// What is missing.
        what: String,
    },
    /// A WGSL file failed to compose, parse or validate. `message` is naga's rendered
    /// diagnostic (file, line, column, the source line and a caret).
    #[error("shader {file}: {message}")]
    Shader {
        /// The shader file the error is in (e.g. `shaders/common.wgsl`).
        file: String,
        /// The rendered diagnostic.
        message: String,
    },
    /// The device reported an error (validation, out of memory, lost device, failed map).
    #[error("GPU device error: {0}")]
    Device(String),
    /// The image is larger than the device's maximum 2D texture dimension.
    #[error(
        "{width}×{height} exceeds the GPU's maximum texture dimension of {max} pixels per side \
         (tiled rendering is not implemented yet; render at most {max}×{max}, or use the CPU backend)"
    )]
    TooLarge {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// The device limit (`max_texture_dimension_2d`).
        max: u32,
    },
    /// An input the pipeline cannot use (empty image or texture, mismatched sizes).
    #[error("invalid input: {0}")]
    InvalidInput(String),
}
