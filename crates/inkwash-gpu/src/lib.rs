//! # inkwash-gpu
//!
//! The GPU pipeline of inkwash on wgpu 30: every pass of `inkwash_math` in WGSL, headless
//! (and, for the viewer, on a window surface), with a frame graph that skips what a scene
//! doesn't need, readback of every intermediate, and per-pass timings.
//!
//! **The contract.** Each WGSL function mirrors its Rust twin in `inkwash_math` (same name,
//! same operation order, constants and loop shapes); effect passes read with `textureLoad`
//! and filter by hand, so the GPU and the CPU mirror agree to float precision. The tests in
//! `tests/` compare them pass by pass.
//!
//! ## Code map
//!
//! | module | what |
//! |---|---|
//! | [`context`] | [`GpuContext`] (instance from `WGPU_BACKEND`, adapter by `WGPU_ADAPTER_NAME`, device with only the features/limits used), [`test_context`] for every GPU test |
//! | [`shader`] | the embedded `shaders/*.wgsl`, the `//#include` composition with its source map, naga validation with diagnostics in the original file |
//! | [`passes`] | one module per pass (`geometry`, `wobble`, `edge`, `pigment`, `paper`, plus `fused`, `copy`): bind group layouts as data ([`passes::LAYOUTS`]), uniform blocks, pipeline cache, encoding |
//! | [`graph`] | the frame graph: passes as functions of handles, identity skips, the painted region, dependency tracking and output reuse, counters |
//! | [`renderer`] | [`GpuRenderer`]: `render`, `stylize`, `run_pass`, timings, counters |
//! | [`readback`] | texture → buffer with row padding, decoding to [`PassBuffer`] / `image::RgbaImage` |
//! | [`timing`] | timestamp queries or wall clock; [`Timings`], the `--timings` JSON |
//! | [`format`](mod@format) | [`IntermediateFormat`], [`Variant`] |
//! | [`error`] | [`GpuError`] |
//!
//! ## A frame
//!
//! ```text
//! geometry (cel/ink, depth; G-buffer when collecting)      shaders/geometry.wgsl
//!   → wobble → edge (of the wobbled image) → pigment (+ wobbled, for the white test)
//!   → paper                                     shaders/{wobble,edge,pigment,paper}.wgsl
//!     (or fused, one f32 computation — FusedKernel::Split: the wobble once into rgba32float
//!      plus its intensities, then fused.wgsl fs_after_wobble; ::Compute: fused_compute.wgsl,
//!      4×4 blocks per invocation; ::Fragment: fused.wgsl fs_main)
//!   → output: clamp to [0,1], Rgba8Unorm         shaders/copy.wgsl (fs_output)
//! ```
//!
//! **Performance notes (lavapipe).** Texture loads dominate; only `Rgba8Unorm` has a fast
//! load path there (the effect textures are uploaded as Rgba8Unorm); at texture scale 1 the
//! repeat-addressed bilinear samples are single loads (`TEXTURE_SCALE_ONE`, exact); CPU
//! rasterisers run both sides of every branch, so specialised entry points and pipeline
//! overrides replace uniform tests; workgroup memory is far slower than the loads it would
//! save. `cargo xtask bench` measures every variant against the f64 reference.
//!
//! Identity passes are not run (their input handle is passed through), post passes draw
//! only inside the painted region (the rest is white, or the cached blank paper), and with
//! [`RenderOptions::reuse_outputs`] only the passes downstream of a changed parameter rerun.
//!
//! ## Example
//!
//! ```no_run
//! use inkwash_gpu::{GpuContext, GpuRenderer, RenderOptions};
//! # fn main() -> Result<(), inkwash_gpu::GpuError> {
//! let ctx = GpuContext::new()?;
//! let mut r = GpuRenderer::new(&ctx, RenderOptions::default())?;
//! let params = inkwash_math::Params::default();
//! let textures = inkwash_math::texture::ProceduralTextures::tile(params.seed);
//! let img = inkwash_math::Image::filled(640, 480, [0.5f32, 0.4, 0.3]);
//! let frame = r.stylize(&img, &params, &textures)?;
//! frame.output.save("out.png").ok();
//! # Ok(()) }
//! ```

pub mod context;
pub mod custom;
pub mod error;
pub mod format;
pub mod graph;
pub mod passes;
pub mod readback;
pub mod renderer;
pub(crate) mod resources;
pub mod shader;
pub mod timing;

pub use context::{test_context, AdapterReport, GpuContext};
pub use custom::CustomPass;
pub use error::GpuError;
pub use format::{EdgeNeighbours, FusedKernel, IntermediateFormat, Variant};
pub use graph::{FrameReport, GraphCounters};
pub use readback::PassBuffer;
pub use renderer::{GpuFrame, GpuRenderer, PostPass, RenderOptions};
pub use timing::{PassTiming, Phases, RendererPhases, Timings};
