//! # inkwash-viewer
//!
//! `inkwash view`: the interactive viewer. A winit window with egui (0.38, on wgpu 30 through
//! egui-wgpu), a side panel with every parameter of the painting, and the GPU pipeline of
//! `inkwash-gpu` behind the viewport.
//!
//! - **Orbit camera**: drag to orbit, scroll to zoom, right-drag or shift-drag to pan, `F`
//!   frames the scene ([`camera`]).
//! - **Every parameter live**, grouped, each with a painter's-terms tooltip and a reset to
//!   its default; per-effect switches set the identity value ([`state`]).
//! - **Only what changed reruns**: the renderer keeps pass outputs between frames
//!   (`RenderOptions::reuse_outputs`) and the frame graph reruns only the passes downstream of
//!   a change; [`state::plan`] (`inkwash_math::registry::plan`) is the same mapping computed without a GPU, and the
//!   tests check that the two agree ([`painter`]).
//! - **HUD**: fps and per-pass times from the timestamp queries, skipped and cached passes
//!   shown as such ([`hud`]).
//! - **Debug views** of every intermediate buffer ([`views`]).
//! - **Presets**: the TOML of `render --preset`, saved and loaded, and the named presets of
//!   `assets/presets/` ([`presets`]).
//! - **Drag and drop** of an OBJ (or a preset) onto the window; errors show in the UI.
//! - **Screenshots**: `S` writes the viewport at window resolution; the panel renders any
//!   size through the headless path.
//! - **Shader hot reload** with `--watch-shaders` ([`reload`]).
//!
//! The display path: each painted frame's 8-bit output stays on the GPU
//! (`RenderOptions::read_back_output` off); its texture (`GpuFrame::output_texture`) is bound
//! to an egui native texture id and drawn 1:1 into the viewport, with no CPU readback. A
//! debug view is converted on the CPU from its collected buffer and uploaded; screenshots
//! read the painting back once (`Painter::output_image`).

pub mod app;
pub mod camera;
pub mod hud;
pub mod painter;
pub mod presets;
pub mod reload;
pub mod state;
pub mod views;

use std::path::PathBuf;

pub use painter::TextureOverrides;

/// How `inkwash view` starts.
#[derive(Clone, Debug)]
pub struct ViewerConfig {
    /// The scene: an OBJ, glTF or GLB path or a built-in name (`teapot`, `sphere`, `torus`,
    /// `still-life`).
    pub scene: String,
    /// Which scene of a glTF file (`--gltf-scene`).
    pub gltf: inkwash_scene::GltfOptions,
    /// Start looking through this camera of the file (`--camera NAME|INDEX`), as an orbit
    /// camera ([`inkwash_scene::looking_through`]).
    pub camera: Option<String>,
    /// The initial parameters (style defaults, preset, flags: as `render` builds them).
    pub params: inkwash_math::Params,
    /// The initial material overrides (the preset's `[material."NAME"]` tables).
    pub materials: std::collections::BTreeMap<String, inkwash_math::params::Preset>,
    /// The post-chain variant to start with.
    pub variant: inkwash_gpu::Variant,
    /// The intermediate format to start with; `None`: rgba32float, or the most precise one
    /// the adapter renders to (`IntermediateFormat::best_supported`: rgba16float on GL), as
    /// the CLI chooses.
    pub intermediate_format: Option<inkwash_gpu::IntermediateFormat>,
    /// User textures replacing the procedural ones.
    pub textures: TextureOverrides,
    /// Watch the shader directory and rebuild the pipelines when a file changes.
    pub watch_shaders: bool,
    /// The shader directory to watch (default: `shaders/` here, else the source tree's).
    pub shader_dir: Option<PathBuf>,
    /// The preset directory listed in the panel (default: `assets/presets/` here, else the
    /// source tree's).
    pub preset_dir: Option<PathBuf>,
    /// Exit after this many frames have been shown (with at least one painting).
    pub exit_after_frames: Option<u64>,
    /// With `exit_after_frames`: write the viewport's image (the 3D view, not the panel) here.
    pub screenshot: Option<PathBuf>,
    /// With `exit_after_frames`: write the whole window (panel and painting) here.
    pub window_screenshot: Option<PathBuf>,
    /// Initial window width, in logical pixels.
    pub width: u32,
    /// Initial window height, in logical pixels.
    pub height: u32,
    /// PNG compression of the screenshots (`--png-compression`).
    pub png_compression: inkwash_engine::output::PngCompression,
}

impl Default for ViewerConfig {
    fn default() -> Self {
        ViewerConfig {
            scene: "teapot".into(),
            gltf: inkwash_scene::GltfOptions::default(),
            camera: None,
            params: inkwash_math::Params::default(),
            materials: Default::default(),
            variant: inkwash_gpu::Variant::Multipass,
            intermediate_format: None,
            textures: TextureOverrides::default(),
            watch_shaders: false,
            shader_dir: None,
            preset_dir: None,
            exit_after_frames: None,
            screenshot: None,
            window_screenshot: None,
            width: 1280,
            height: 800,
            png_compression: inkwash_engine::output::PngCompression::Fast,
        }
    }
}

/// Opens the viewer and runs it until the window is closed.
///
/// # Errors
/// The scene cannot be loaded, there is no display or no GPU adapter, a screenshot cannot
/// be written. (Errors while running — a broken shader, an OBJ that fails to load — show in
/// the window instead.)
pub fn run(cfg: ViewerConfig) -> anyhow::Result<()> {
    app::run(cfg)
}
