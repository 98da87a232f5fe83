//! The GPU context: instance, adapter, device and queue, plus the test-support entry point
//! [`test_context`] that every GPU test in the workspace uses.
//!
//! Adapter selection honours the standard wgpu environment variables: `WGPU_BACKEND`
//! (e.g. `vulkan`), `WGPU_ADAPTER_NAME` (a case-insensitive substring of the adapter name),
//! `WGPU_POWER_PREF`. The device asks only for what the pipeline uses: `TIMESTAMP_QUERY` when
//! the adapter has it, the adapter's maximum 2D texture size, and enough colour-attachment
//! bytes per sample for the geometry pass's G-buffer.

use crate::error::GpuError;
use crate::format::IntermediateFormat;
use std::sync::{Arc, Mutex, OnceLock};

/// What adapter is in use, for logs, `--timings` and reports.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct AdapterReport {
    /// Adapter name, e.g. `llvmpipe (LLVM 15.0.6, 256 bits)`.
    pub name: String,
    /// Backend, lowercase: `vulkan`, `gl`, `metal`, `dx12`.
    pub backend: String,
    /// Device type as wgpu spells it: `Cpu`, `IntegratedGpu`, `DiscreteGpu`, `VirtualGpu`,
    /// `Other`.
    pub device_type: String,
    /// Driver name, e.g. `llvmpipe`.
    pub driver: String,
    /// Driver version details, e.g. `Mesa 22.3.6 (LLVM 15.0.6)`.
    pub driver_info: String,
}

impl std::fmt::Display for AdapterReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} ({}, {}, driver {} {})",
            self.name, self.backend, self.device_type, self.driver, self.driver_info
        )
    }
}

/// A device ready to render: instance, adapter, device and queue.
///
/// Cheap to clone (wgpu handles are reference-counted); clones share the device.
///
/// See also: [`crate::GpuRenderer::new`], [`test_context`].
#[derive(Clone, Debug)]
pub struct GpuContext {
    /// The instance (from the environment: `WGPU_BACKEND` etc.).
    pub instance: wgpu::Instance,
    /// The chosen adapter.
    pub adapter: wgpu::Adapter,
    /// The device, created with [`requested_features`] and [`requested_limits`].
    pub device: wgpu::Device,
    /// The device's queue.
    pub queue: wgpu::Queue,
    report: AdapterReport,
    /// Why the device was lost, once it is (set by the device-lost callback).
    lost: Arc<Mutex<Option<String>>>,
}

/// Creates an instance configured from the environment (`WGPU_BACKEND`, `WGPU_DEBUG`,
/// `WGPU_VALIDATION`, …), without a display handle.
///
/// The viewer creates its window surface from this instance and passes it to
/// [`GpuContext::from_instance`].
pub fn instance_from_env() -> wgpu::Instance {
    wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env())
}

/// The optional features the pipeline uses, out of those `adapter_features` offers:
/// `TIMESTAMP_QUERY` (per-pass GPU timings) when available, nothing else. `rgba32float` render
/// targets need no feature on Vulkan/Metal/DX12; the renderer checks
/// `Adapter::get_texture_format_features` instead.
pub fn requested_features(adapter_features: wgpu::Features) -> wgpu::Features {
    adapter_features & wgpu::Features::TIMESTAMP_QUERY
}

/// The limits the pipeline requests: the downlevel defaults (it needs at most 5 sampled
/// textures, 6 vertex buffers, one 240-byte uniform block and one storage buffer per stage),
/// raised to the adapter's maximum texture size, to its largest storage buffer binding and
/// buffer (the geometry pass's paint textures), and to 48 colour-attachment bytes per sample
/// (the G-buffer: a colour target of up to 16 bytes plus two `rgba32float`) where the adapter
/// allows it.
pub fn requested_limits(adapter: &wgpu::Limits) -> wgpu::Limits {
    let mut l = wgpu::Limits::downlevel_defaults().using_resolution(adapter.clone());
    l.max_storage_buffer_binding_size = adapter.max_storage_buffer_binding_size;
    l.max_buffer_size = adapter.max_buffer_size;
    l.max_color_attachment_bytes_per_sample = adapter
        .max_color_attachment_bytes_per_sample
        .min(48)
        .max(l.max_color_attachment_bytes_per_sample);
    l.max_color_attachments = l.max_color_attachments.max(3).min(adapter.max_color_attachments);
    l
}

impl GpuContext {
    /// A headless context: instance from the environment, adapter chosen by
    /// `WGPU_ADAPTER_NAME` when set (else the default adapter), device with only the
    /// features and limits the pipeline uses.
    ///
    /// # Errors
    /// [`GpuError::NoAdapter`] (the message says how to install lavapipe) or
    /// [`GpuError::Device`] if the device cannot be created.
    pub fn new() -> Result<Self, GpuError> {
        Self::from_instance(instance_from_env(), None)
    }

    /// A context on `instance`, with an adapter that can present to `compatible_surface`
    /// when one is given (the viewer).
    ///
    /// # Errors
    /// As [`GpuContext::new`].
    pub fn from_instance(
        instance: wgpu::Instance,
        compatible_surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Self, GpuError> {
        let adapter = pollster::block_on(select_adapter(&instance, compatible_surface))?;
        let info = adapter.get_info();
        let features = requested_features(adapter.features());
        let limits = requested_limits(&adapter.limits());
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("inkwash"),
            required_features: features,
            required_limits: limits,
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|e| GpuError::Device(format!("cannot create a device on {}: {e}", info.name)))?;
        let report = AdapterReport {
            name: info.name.clone(),
            backend: info.backend.to_str().to_string(),
            device_type: format!("{:?}", info.device_type),
            driver: info.driver.clone(),
            driver_info: info.driver_info.clone(),
        };
        let lost = Arc::new(Mutex::new(None));
        let slot = Arc::clone(&lost);
        device.set_device_lost_callback(move |reason, message| {
            if let Ok(mut slot) = slot.lock() {
                slot.get_or_insert(match reason {
                    wgpu::DeviceLostReason::Destroyed => "the device was destroyed".to_string(),
                    wgpu::DeviceLostReason::Unknown => message.replace('\n', " "),
                });
            }
        });
        Ok(GpuContext {
            instance,
            adapter,
            device,
            queue,
            report,
            lost,
        })
    }

    /// The adapter in use.
    pub fn adapter_report(&self) -> &AdapterReport {
        &self.report
    }

    /// True when per-pass GPU timestamps are available (`TIMESTAMP_QUERY` was granted).
    pub fn has_timestamps(&self) -> bool {
        self.device.features().contains(wgpu::Features::TIMESTAMP_QUERY)
    }

    /// Why the device was lost (a driver reset, a crash, `Device::destroy`), or `None` while
    /// it is alive. Once lost, every operation fails; the renderer reports this reason
    /// instead of the symptom (a failed map).
    pub fn lost(&self) -> Option<String> {
        self.lost.lock().ok().and_then(|s| s.clone())
    }

    /// The largest width or height of an image the device can render.
    pub fn max_texture_dimension(&self) -> u32 {
        self.device.limits().max_texture_dimension_2d
    }

    /// True when `format` can be rendered to and read with `textureLoad` on this device.
    ///
    /// Asks the adapter, then confirms by creating a 1×1 texture with those usages inside an
    /// error scope: on downlevel backends (GL) the device can refuse what the adapter lists.
    pub fn supports_format(&self, format: IntermediateFormat) -> bool {
        self.renders_to(format.wgpu())
    }

    /// True when the texture format `format` can be rendered to and read with
    /// `textureLoad` on this device ([`GpuContext::supports_format`] for any format: the
    /// scratch images and the depth copy ask it too).
    pub fn renders_to(&self, format: wgpu::TextureFormat) -> bool {
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC
            | wgpu::TextureUsages::COPY_DST;
        let f = self.adapter.get_texture_format_features(format);
        if !f.allowed_usages.contains(usage) {
            return false;
        }
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let _probe = self.texture_2d("format probe", (1, 1), format, usage);
        pollster::block_on(scope.pop()).is_none()
    }

    /// A `width × height` 2D texture of `format` with `usage`, one mip level, one sample (a
    /// format probe, the viewer's placeholder and window capture, a test target).
    pub fn texture_2d(
        &self,
        label: &str,
        (width, height): (u32, u32),
        format: wgpu::TextureFormat,
        usage: wgpu::TextureUsages,
    ) -> wgpu::Texture {
        self.device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        })
    }

    /// Waits until the device is idle.
    ///
    /// # Errors
    /// [`GpuError::Device`] if the device is lost or the wait fails.
    pub fn wait_idle(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| GpuError::Device(format!("waiting for the GPU failed: {e}")))
    }
}

async fn select_adapter(
    instance: &wgpu::Instance,
    surface: Option<&wgpu::Surface<'_>>,
) -> Result<wgpu::Adapter, GpuError> {
    let wanted = std::env::var("WGPU_ADAPTER_NAME").ok().filter(|s| !s.trim().is_empty());
    let backend_env = std::env::var("WGPU_BACKEND").unwrap_or_else(|_| "(unset)".into());
    if let Some(wanted) = wanted {
        let adapters = instance.enumerate_adapters(wgpu::Backends::all()).await;
        let names: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
        let needle = wanted.to_lowercase();
        return adapters
            .into_iter()
            .filter(|a| surface.is_none_or(|s| a.is_surface_supported(s)))
            .find(|a| a.get_info().name.to_lowercase().contains(&needle))
            .ok_or_else(|| GpuError::NoAdapter {
                reason: format!(
                    "WGPU_ADAPTER_NAME={wanted:?} matches none of [{}] (WGPU_BACKEND={backend_env})",
                    names.join(", ")
                ),
            });
    }
    instance
        .request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::from_env().unwrap_or_default(),
            force_fallback_adapter: false,
            compatible_surface: surface,
            apply_limit_buckets: false,
        })
        .await
        .map_err(|e| GpuError::NoAdapter {
            reason: format!("{e}; WGPU_BACKEND={backend_env}"),
        })
}

/// Environment variable that turns a missing adapter in GPU tests from a skip into a failure.
/// `.ci/run` sets it to `1`.
pub const REQUIRE_GPU_ENV: &str = "INKWASH_REQUIRE_GPU";

/// The shared GPU context for tests, or `None` when there is no adapter.
///
/// - With an adapter: returns a clone of one process-wide context (created on first use),
///   and prints the adapter to stderr once per process.
/// - Without one: prints a loud `SKIPPED (no GPU adapter): <test_name> …` notice to stderr
///   and returns `None`, so the test returns early.
/// - Without one and with `INKWASH_REQUIRE_GPU=1`: panics, so CI cannot pass silently.
///
/// Usage: `let Some(ctx) = inkwash_gpu::test_context("my_test") else { return };`
pub fn test_context(test_name: &str) -> Option<GpuContext> {
    static CONTEXT: OnceLock<Result<GpuContext, String>> = OnceLock::new();
    let ctx = CONTEXT.get_or_init(|| match GpuContext::new() {
        Ok(ctx) => {
            eprintln!("inkwash-gpu tests: using adapter {}", ctx.adapter_report());
            Ok(ctx)
        }
        Err(e) => Err(e.to_string()),
    });
    match ctx {
        Ok(ctx) => Some(ctx.clone()),
        Err(e) => {
            let required = std::env::var(REQUIRE_GPU_ENV).is_ok_and(|v| v.trim() == "1");
            if required {
                panic!("{REQUIRE_GPU_ENV}=1 but there is no GPU adapter for test {test_name}: {e}");
            }
            eprintln!(
                "\n************************************************************\n\
                 SKIPPED (no GPU adapter): {test_name}\n  {e}\n  \
                 (set {REQUIRE_GPU_ENV}=1 to make this a failure)\n\
                 ************************************************************\n"
            );
            None
        }
    }
}
