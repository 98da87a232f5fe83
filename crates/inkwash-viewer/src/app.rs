//! The window: winit events, the wgpu surface, egui, and the viewer's UI.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{anyhow, Context as _, Result};
use egui::{Color32, RichText};
use inkwash_gpu::{GpuContext, IntermediateFormat, Variant};
use inkwash_math::Style;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowId};

use crate::camera::CameraController;
use crate::hud::{gpu_ms, pass_lines, FpsCounter};
use crate::painter::{Painter, PipelineChoice, SceneMesh};
use crate::presets;
use crate::reload::ShaderWatcher;
use crate::state::{Effect, ParamKey, UiState};
use crate::views::View;
use crate::ViewerConfig;

/// Width of the side panel, in points.
pub const PANEL_WIDTH: f32 = 330.0;

/// Runs the viewer until its window closes (or `--exit-after-frames` frames were shown).
pub fn run(cfg: ViewerConfig) -> Result<()> {
    let mesh = inkwash_scene::load_scene(&cfg.scene).map_err(anyhow::Error::new)?;
    let scene = SceneMesh::new(mesh, cfg.scene.clone());
    let event_loop = EventLoop::new().map_err(|e| {
        anyhow!("cannot open a window ({e}); `inkwash view` needs a display (DISPLAY or WAYLAND_DISPLAY)")
    })?;
    let mut app = App {
        cfg,
        scene: Some(scene),
        running: None,
        error: None,
    };
    event_loop
        .run_app(&mut app)
        .map_err(|e| anyhow!("the window's event loop failed: {e}"))?;
    match app.error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

struct App {
    cfg: ViewerConfig,
    scene: Option<SceneMesh>,
    running: Option<Running>,
    error: Option<anyhow::Error>,
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.running.is_some() {
            return;
        }
        let Some(scene) = self.scene.take() else { return };
        match Running::new(event_loop, &self.cfg, scene) {
            Ok(r) => {
                r.window.request_redraw();
                self.running = Some(r);
            }
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(r) = &mut self.running else { return };
        if let Err(e) = r.window_event(event_loop, &self.cfg, event) {
            self.error = Some(e);
            event_loop.exit();
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(r) = &mut self.running else { return };
        r.about_to_wait(event_loop, &self.cfg);
    }
}

/// A message in the viewport's status line.
struct Status {
    text: String,
    error: bool,
    at: Instant,
}

/// Everything the UI edits and shows (no window handles, so the UI code borrows it alone).
struct Model {
    painter: Painter,
    ui: UiState,
    launch: UiState,
    camera: CameraController,
    scene: SceneMesh,
    view: View,
    texture: Option<egui::TextureHandle>,
    /// The viewport rectangle in physical pixels: (x, y, width, height).
    viewport_px: (u32, u32, u32, u32),
    fps: FpsCounter,
    show_hud: bool,
    continuous: bool,
    status: Option<Status>,
    loading: Option<(String, Receiver<Result<inkwash_scene::Mesh, String>>)>,
    hovering: Option<PathBuf>,
    preset_dir: PathBuf,
    preset_path: String,
    screenshot_dir: String,
    shot_size: (u32, u32),
    shots: u32,
    render_error: Option<String>,
    watch: Option<ShaderWatcher>,
}

struct Running {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    ctx: GpuContext,
    egui_ctx: egui::Context,
    egui_state: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
    model: Model,
    minimized: bool,
    presented: u64,
    window_shot: Option<PathBuf>,
    repaint_at: Option<Instant>,
}

impl Running {
    fn new(event_loop: &ActiveEventLoop, cfg: &ViewerConfig, scene: SceneMesh) -> Result<Running> {
        let title = format!("inkwash — {}", scene.name);
        let attrs = Window::default_attributes()
            .with_title(title)
            .with_inner_size(winit::dpi::LogicalSize::new(cfg.width.max(64), cfg.height.max(64)));
        let window = Arc::new(
            event_loop
                .create_window(attrs)
                .map_err(|e| anyhow!("cannot create a window: {e}"))?,
        );
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_with_display_handle_from_env(Box::new(
            event_loop.owned_display_handle(),
        )));
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| anyhow!("cannot create a drawing surface for the window: {e}"))?;
        let ctx = GpuContext::from_instance(instance, Some(&surface))?;
        eprintln!("inkwash view: adapter {}", ctx.adapter_report());
        let caps = surface.get_capabilities(&ctx.adapter);
        let format = egui_wgpu::preferred_framebuffer_format(&caps.formats)
            .ok()
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| {
                anyhow!(
                    "the window surface offers no texture format on {}",
                    ctx.adapter_report().name
                )
            })?;
        let size = window.inner_size();
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            color_space: wgpu::SurfaceColorSpace::Auto,
            width: size.width.max(1),
            height: size.height.max(1),
            desired_maximum_frame_latency: 2,
            present_mode: wgpu::PresentMode::AutoVsync,
            alpha_mode: wgpu::CompositeAlphaMode::Auto,
            view_formats: vec![],
        };
        surface.configure(&ctx.device, &config);

        let choice = PipelineChoice {
            variant: cfg.variant,
            format: cfg.intermediate_format,
        };
        let shader_dir = cfg
            .watch_shaders
            .then(|| cfg.shader_dir.clone().unwrap_or_else(crate::reload::default_shader_dir));
        let mut startup_error = None;
        let painter = match Painter::new(&ctx, choice, shader_dir.clone(), cfg.textures.clone()) {
            Ok(p) => p,
            Err(e @ inkwash_gpu::GpuError::Shader { .. }) if shader_dir.is_some() => {
                // A broken file on disk at startup: run the embedded shaders, show the error.
                let text = crate::reload::diagnostic_text(&e);
                eprintln!("inkwash view: shader error, running the built-in shaders until it is fixed:\n{text}");
                startup_error = Some(text);
                let mut p = Painter::new(&ctx, choice, None, cfg.textures.clone())?;
                p.set_shader_dir(shader_dir.clone());
                p
            }
            Err(e) => return Err(e.into()),
        };
        let mut painter = painter;
        if let Some(e) = startup_error {
            painter.set_shader_error(e);
        }

        let egui_ctx = egui::Context::default();
        egui_ctx.set_fonts(fonts());
        egui_ctx.set_visuals(egui::Visuals::light());
        let max_side = ctx.device.limits().max_texture_dimension_2d as usize;
        let egui_state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(max_side),
        );
        let egui_renderer = egui_wgpu::Renderer::new(&ctx.device, format, egui_wgpu::RendererOptions::default());

        let camera = CameraController::new(&scene.mesh, size.width.max(1), size.height.max(1));
        let ui = UiState::new(cfg.params);
        let preset_dir = cfg.preset_dir.clone().unwrap_or_else(presets::default_dir);
        let watch = shader_dir.map(ShaderWatcher::new);
        if let Some(w) = &watch {
            eprintln!("inkwash view: watching {} for shader changes", w.dir().display());
        }
        let model = Model {
            painter,
            launch: ui.clone(),
            ui,
            camera,
            scene,
            view: View::Final,
            texture: None,
            viewport_px: (0, 0, 1, 1),
            fps: FpsCounter::default(),
            show_hud: true,
            continuous: false,
            status: None,
            loading: None,
            hovering: None,
            preset_path: (if preset_dir.is_absolute() {
                std::fs::canonicalize(&preset_dir).ok()
            } else {
                None
            })
            .unwrap_or_else(|| preset_dir.clone())
            .join("my-preset.toml")
            .display()
            .to_string(),
            preset_dir,
            screenshot_dir: ".".into(),
            shot_size: (1920, 1080),
            shots: 0,
            render_error: None,
            watch,
        };
        Ok(Running {
            window,
            surface,
            config,
            ctx,
            egui_ctx,
            egui_state,
            egui_renderer,
            model,
            minimized: false,
            presented: 0,
            window_shot: cfg.window_screenshot.clone(),
            repaint_at: None,
        })
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, cfg: &ViewerConfig, event: WindowEvent) -> Result<()> {
        let response = self.egui_state.on_window_event(&self.window, &event);
        if response.repaint {
            self.window.request_redraw();
        }
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                self.minimized = size.width == 0 || size.height == 0;
                if !self.minimized {
                    self.config.width = size.width;
                    self.config.height = size.height;
                    self.surface.configure(&self.ctx.device, &self.config);
                    self.window.request_redraw();
                }
            }
            WindowEvent::Occluded(false) => self.window.request_redraw(),
            WindowEvent::DroppedFile(path) => {
                self.model.hovering = None;
                self.model.dropped(&path);
                self.window.request_redraw();
            }
            WindowEvent::HoveredFile(path) => {
                self.model.hovering = Some(path);
                self.window.request_redraw();
            }
            WindowEvent::HoveredFileCancelled => {
                self.model.hovering = None;
                self.window.request_redraw();
            }
            WindowEvent::RedrawRequested => self.redraw(event_loop, cfg)?,
            _ => {}
        }
        Ok(())
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop, cfg: &ViewerConfig) {
        let now = Instant::now();
        let mut wake: Option<Instant> = None;
        if let Some(changed) = self.model.watch.as_mut().map(|w| w.poll(now)) {
            if !changed.is_empty() {
                eprintln!("inkwash view: {} changed, rebuilding the pipelines", changed.join(", "));
                match self.model.painter.reload_shaders() {
                    Ok(()) => self
                        .model
                        .say(format!("shaders reloaded ({})", changed.join(", ")), false),
                    Err(e) => eprintln!("inkwash view: shader error, keeping the last good pipeline:\n{e}"),
                }
                self.window.request_redraw();
            }
        }
        if let Some(w) = &self.model.watch {
            wake = Some(w.next_poll());
        }
        if let Some(t) = self.repaint_at {
            if now >= t {
                self.repaint_at = None;
                self.window.request_redraw();
            } else {
                wake = Some(wake.map_or(t, |w| w.min(t)));
            }
        }
        if self.model.loading.is_some() {
            wake = Some(wake.map_or(now + Duration::from_millis(50), |w| {
                w.min(now + Duration::from_millis(50))
            }));
            self.window.request_redraw();
        }
        if cfg.exit_after_frames.is_some() || self.model.continuous {
            self.window.request_redraw();
        }
        event_loop.set_control_flow(match wake {
            Some(t) => ControlFlow::WaitUntil(t),
            None => ControlFlow::Wait,
        });
    }

    fn redraw(&mut self, event_loop: &ActiveEventLoop, cfg: &ViewerConfig) -> Result<()> {
        if self.minimized {
            return Ok(());
        }
        let raw = self.egui_state.take_egui_input(&self.window);
        let model = &mut self.model;
        let mut full = self.egui_ctx.run_ui(raw, |ui| model.ui(ui));
        self.egui_state
            .handle_platform_output(&self.window, std::mem::take(&mut full.platform_output));
        let ppp = full.pixels_per_point;
        let jobs = self.egui_ctx.tessellate(std::mem::take(&mut full.shapes), ppp);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [self.config.width, self.config.height],
            pixels_per_point: ppp,
        };
        let mut textures = std::mem::take(&mut full.textures_delta);
        for (id, deltas) in textures.set.drain() {
            for delta in &deltas {
                self.egui_renderer
                    .update_texture(&self.ctx.device, &self.ctx.queue, id, delta);
            }
        }

        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) => Some(t),
            wgpu::CurrentSurfaceTexture::Suboptimal(t) => {
                // Present this one, then reconfigure for the next.
                self.surface.configure(&self.ctx.device, &self.config);
                Some(t)
            }
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => None,
            wgpu::CurrentSurfaceTexture::Outdated => {
                self.surface.configure(&self.ctx.device, &self.config);
                None
            }
            wgpu::CurrentSurfaceTexture::Lost => {
                // Recreate the surface from the window.
                eprintln!("inkwash view: the window surface was lost; recreating it");
                self.surface = self
                    .ctx
                    .instance
                    .create_surface(self.window.clone())
                    .context("cannot recreate the lost window surface")?;
                self.surface.configure(&self.ctx.device, &self.config);
                None
            }
            other => {
                eprintln!("inkwash view: could not get the next window image ({other:?}); skipping a frame");
                None
            }
        };
        let Some(frame) = frame else {
            for id in textures.free.drain() {
                self.egui_renderer.free_texture(&id);
            }
            self.window.request_redraw();
            return Ok(());
        };
        let view = frame.texture.create_view(&wgpu::TextureViewDescriptor::default());
        self.paint_egui(&view, &jobs, &screen);
        self.ctx.queue.present(frame);
        self.presented += 1;
        self.model.fps.frame(Instant::now());

        let limit = cfg.exit_after_frames;
        if let Some(n) = limit {
            if self.model.painter.last.is_none() && self.presented >= n.max(1) + 100 {
                let why = self
                    .model
                    .render_error
                    .clone()
                    .unwrap_or_else(|| "no reason given".into());
                return Err(anyhow!("--exit-after-frames {n}: no frame could be painted ({why})"));
            }
        }
        let done = limit.is_some_and(|n| self.presented >= n.max(1)) && self.model.painter.last.is_some();
        if done {
            self.finish(cfg, &jobs, &screen)?;
            event_loop.exit();
        }
        for id in textures.free.drain() {
            self.egui_renderer.free_texture(&id);
        }
        // egui asks to be repainted now (an animation, a popup opening) or after a delay.
        let delay = full
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .map_or(Duration::MAX, |v| v.repaint_delay);
        if delay.is_zero() {
            self.window.request_redraw();
        } else if delay < Duration::from_secs(3600) {
            let at = Instant::now() + delay;
            self.repaint_at = Some(self.repaint_at.map_or(at, |t| t.min(at)));
        }
        Ok(())
    }

    fn paint_egui(
        &mut self,
        view: &wgpu::TextureView,
        jobs: &[egui::ClippedPrimitive],
        screen: &egui_wgpu::ScreenDescriptor,
    ) {
        let device = &self.ctx.device;
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("egui") });
        let extra = self
            .egui_renderer
            .update_buffers(device, &self.ctx.queue, &mut encoder, jobs, screen);
        {
            let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("egui"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    resolve_target: None,
                    depth_slice: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            let mut pass = pass.forget_lifetime();
            self.egui_renderer.render(&mut pass, jobs, screen);
        }
        self.ctx
            .queue
            .submit(extra.into_iter().chain(std::iter::once(encoder.finish())));
    }

    /// `--exit-after-frames`: writes the screenshots and reports the viewport.
    fn finish(
        &mut self,
        cfg: &ViewerConfig,
        jobs: &[egui::ClippedPrimitive],
        screen: &egui_wgpu::ScreenDescriptor,
    ) -> Result<()> {
        let (x, y, w, h) = self.model.viewport_px;
        println!(
            "inkwash view: viewport {w}x{h} at {x},{y} in a {}x{} window, {} frames",
            self.config.width, self.config.height, self.presented
        );
        if let Some(path) = &cfg.screenshot {
            let last = self.model.painter.last.as_ref().expect("a frame was painted");
            write_png(path, &last.image)?;
            println!(
                "inkwash view: wrote {} ({}x{})",
                path.display(),
                last.image.width(),
                last.image.height()
            );
        }
        if let Some(path) = self.window_shot.take() {
            let img = self.capture_window(jobs, screen)?;
            write_png(&path, &img)?;
            println!(
                "inkwash view: wrote {} ({}x{})",
                path.display(),
                img.width(),
                img.height()
            );
        }
        Ok(())
    }

    /// Renders the UI once more into an offscreen texture of the surface's format and reads
    /// it back: the whole window, panel and painting.
    fn capture_window(
        &mut self,
        jobs: &[egui::ClippedPrimitive],
        screen: &egui_wgpu::ScreenDescriptor,
    ) -> Result<image::RgbaImage> {
        let (w, h) = (self.config.width, self.config.height);
        let format = self.config.format;
        let tex = self.ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("window capture"),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = tex.create_view(&wgpu::TextureViewDescriptor::default());
        self.paint_egui(&view, jobs, screen);
        let bpp = 4u32;
        let padded = (w * bpp).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let buf = self.ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("window capture readback"),
            size: u64::from(padded) * u64::from(h),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("capture") });
        enc.copy_texture_to_buffer(
            tex.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buf,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        self.ctx.queue.submit([enc.finish()]);
        let slice = buf.slice(..);
        let (tx, rx) = mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.ctx.wait_idle()?;
        rx.recv()
            .map_err(|_| anyhow!("the window capture was not mapped"))?
            .map_err(|e| anyhow!("cannot read the window capture back: {e}"))?;
        let data = slice
            .get_mapped_range()
            .map_err(|e| anyhow!("cannot read the window capture back: {e}"))?;
        let bgra = matches!(
            format,
            wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
        );
        let mut img = image::RgbaImage::new(w, h);
        for (y, row) in data.chunks(padded as usize).take(h as usize).enumerate() {
            for x in 0..w as usize {
                let p = &row[x * 4..x * 4 + 4];
                let px = if bgra {
                    [p[2], p[1], p[0], 255]
                } else {
                    [p[0], p[1], p[2], 255]
                };
                img.put_pixel(x as u32, y as u32, image::Rgba(px));
            }
        }
        drop(data);
        buf.unmap();
        Ok(img)
    }
}

/// What a file dropped on the window is loaded as.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DropAction {
    /// An `.obj`: the new scene.
    Mesh,
    /// A `.toml`: a preset.
    Preset,
    /// Anything else: the message to show.
    Refuse(String),
}

/// Classifies a dropped file by its extension (case-insensitive).
pub fn drop_action(path: &Path) -> DropAction {
    match path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .as_deref()
    {
        Some("obj") => DropAction::Mesh,
        Some("toml") => DropAction::Preset,
        _ => DropAction::Refuse(format!(
            "{}: not an .obj mesh or a .toml preset; drop one of those",
            path.display()
        )),
    }
}

/// Loads a scene on a thread; the result (or the loader's one-line error, naming the file)
/// arrives on the channel. A panic in the loader arrives as a disconnected channel.
pub fn load_in_background(spec: String) -> Receiver<Result<inkwash_scene::Mesh, String>> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(inkwash_scene::load_scene(&spec).map_err(|e| e.to_string()));
    });
    rx
}

/// egui's own fonts (what its `default_fonts` feature installs): Ubuntu Light for text, Hack
/// for monospace, then the icon and emoji fonts as fallbacks.
fn fonts() -> egui::FontDefinitions {
    use egui::{FontData, FontFamily, FontTweak};
    use epaint_default_fonts as f;
    let mut defs = egui::FontDefinitions::empty();
    let scaled = |bytes: &'static [u8], scale: f32| {
        Arc::new(FontData::from_static(bytes).tweak(FontTweak {
            scale,
            ..Default::default()
        }))
    };
    defs.font_data
        .insert("Hack".into(), Arc::new(FontData::from_static(f::HACK_REGULAR)));
    defs.font_data
        .insert("Ubuntu-Light".into(), Arc::new(FontData::from_static(f::UBUNTU_LIGHT)));
    defs.font_data.insert("egui-icons".into(), scaled(f::EGUI_ICONS, 0.9));
    defs.font_data
        .insert("NotoEmoji-Regular".into(), scaled(f::NOTO_EMOJI_REGULAR, 0.81));
    defs.font_data
        .insert("emoji-icon-font".into(), scaled(f::EMOJI_ICON, 0.9));
    let fallback = ["egui-icons", "NotoEmoji-Regular", "emoji-icon-font"];
    let family = |first: &[&str]| {
        first
            .iter()
            .chain(&fallback)
            .map(|s| (*s).to_string())
            .collect::<Vec<_>>()
    };
    defs.families
        .insert(FontFamily::Monospace, family(&["Hack", "Ubuntu-Light"]));
    defs.families
        .insert(FontFamily::Proportional, family(&["Ubuntu-Light"]));
    defs
}

/// Writes an image as an RGB PNG (its directory created if missing) atomically, through the
/// engine's [`inkwash_engine::output::write_png_atomic`] (a temporary file and a rename).
fn write_png(path: &Path, img: &image::RgbaImage) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let rgb = image::DynamicImage::ImageRgba8(img.clone()).into_rgb8();
    inkwash_engine::output::write_png_atomic(path, &image::DynamicImage::ImageRgb8(rgb))
}

fn reset_button(ui: &mut egui::Ui, state: &mut UiState, key: ParamKey) {
    let live = state.is_modified(key);
    if ui
        .add_enabled(live, egui::Button::new("↺").small())
        .on_hover_text("Reset to the style's default")
        .clicked()
    {
        state.reset(key);
    }
}

/// A labelled control row: reset button, label, widget; the tooltip on label and widget.
fn row(
    ui: &mut egui::Ui,
    state: &mut UiState,
    key: ParamKey,
    label: &str,
    add: impl FnOnce(&mut egui::Ui, &mut inkwash_math::Params) -> egui::Response,
) {
    ui.horizontal(|ui| {
        reset_button(ui, state, key);
        ui.label(label).on_hover_text(key.tooltip());
        add(ui, &mut state.params).on_hover_text(key.tooltip());
    });
}

fn slider(v: &mut f32, range: std::ops::RangeInclusive<f32>) -> egui::Slider<'_> {
    egui::Slider::new(v, range).clamping(egui::SliderClamping::Never)
}

fn vec3(ui: &mut egui::Ui, v: &mut [f32; 3], speed: f64) -> egui::Response {
    let mut r = ui.add(
        egui::DragValue::new(&mut v[0])
            .speed(speed)
            .prefix("x ")
            .max_decimals(3),
    );
    r |= ui.add(
        egui::DragValue::new(&mut v[1])
            .speed(speed)
            .prefix("y ")
            .max_decimals(3),
    );
    r |= ui.add(
        egui::DragValue::new(&mut v[2])
            .speed(speed)
            .prefix("z ")
            .max_decimals(3),
    );
    r
}

fn effect_toggle(ui: &mut egui::Ui, state: &mut UiState, e: Effect, what: &str) {
    let mut on = state.is_enabled(e);
    if ui
        .checkbox(&mut on, format!("{} on", e.label()))
        .on_hover_text(format!(
            "Switch {} off: its parameter is set to the identity ({}) and the pass is skipped. {what}",
            e.label(),
            e.identity()
        ))
        .changed()
    {
        state.set_enabled(e, on);
    }
}

impl Model {
    fn say(&mut self, text: impl Into<String>, error: bool) {
        let text = text.into();
        if error {
            eprintln!("inkwash view: {text}");
        }
        self.status = Some(Status {
            text,
            error,
            at: Instant::now(),
        });
    }

    /// A file dropped on the window: an OBJ loads as the scene (in the background), a TOML
    /// as a preset; anything else, or a failure, is an error in the status line.
    fn dropped(&mut self, path: &Path) {
        match drop_action(path) {
            DropAction::Mesh => self.load_mesh(path.display().to_string()),
            DropAction::Preset => self.load_preset(path),
            DropAction::Refuse(why) => self.say(why, true),
        }
    }

    fn load_mesh(&mut self, spec: String) {
        self.say(format!("loading {spec} …"), false);
        self.loading = Some((spec.clone(), load_in_background(spec)));
    }

    fn poll_loading(&mut self) {
        let Some((spec, rx)) = &self.loading else { return };
        let result = match rx.try_recv() {
            Ok(r) => r,
            Err(mpsc::TryRecvError::Empty) => return,
            Err(mpsc::TryRecvError::Disconnected) => Err(format!("{spec}: the loader stopped unexpectedly")),
        };
        let spec = spec.clone();
        self.loading = None;
        match result {
            Ok(mesh) => {
                let tris = mesh.triangle_count();
                self.camera.set_mesh(&mesh);
                self.scene = SceneMesh::new(mesh, spec.clone());
                self.say(format!("loaded {spec} ({tris} triangles)"), false);
            }
            Err(e) => self.say(format!("could not load the mesh: {e}"), true),
        }
    }

    fn load_preset(&mut self, path: &Path) {
        match presets::load(path) {
            Ok(p) => {
                self.ui = presets::apply(&self.ui, &p);
                self.say(format!("loaded preset {}", path.display()), false);
            }
            Err(e) => self.say(format!("{e:#}"), true),
        }
    }

    fn load_shipped(&mut self, s: &presets::Shipped) {
        match presets::parse(s.text) {
            Ok(p) => {
                self.ui = presets::apply(&self.ui, &p);
                self.say(format!("preset {}", s.name), false);
            }
            Err(e) => self.say(format!("preset {}: {e}", s.name), true),
        }
    }

    /// `S`: the viewport's image (the painting or the debug view) at window resolution.
    fn screenshot(&mut self) {
        let Some(last) = &self.painter.last else { return };
        self.shots += 1;
        let stamp = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        let path = Path::new(&self.screenshot_dir).join(format!("inkwash-{stamp}-{}.png", self.shots));
        let img = last.image.clone();
        match write_png(&path, &img) {
            Ok(()) => self.say(
                format!("wrote {} ({}×{})", path.display(), img.width(), img.height()),
                false,
            ),
            Err(e) => self.say(format!("{e:#}"), true),
        }
    }

    /// The headless path at a chosen size.
    fn screenshot_at_size(&mut self) {
        let (w, h) = self.shot_size;
        self.shots += 1;
        let stamp = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        let path = Path::new(&self.screenshot_dir).join(format!("inkwash-{stamp}-{}-{w}x{h}.png", self.shots));
        let params = self.ui.effective();
        let result = self
            .painter
            .render_headless(&self.scene, &self.camera, (w, h), &params)
            .map_err(anyhow::Error::new)
            .and_then(|img| write_png(&path, &img));
        match result {
            Ok(()) => self.say(format!("wrote {} ({w}×{h}, headless)", path.display()), false),
            Err(e) => self.say(format!("{e:#}"), true),
        }
    }

    fn ui(&mut self, ui: &mut egui::Ui) {
        self.poll_loading();
        egui::Panel::left("controls")
            .exact_size(PANEL_WIDTH)
            .resizable(false)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.panel(ui));
            });
        egui::CentralPanel::no_frame().show(ui, |ui| self.viewport(ui));
    }

    fn panel(&mut self, ui: &mut egui::Ui) {
        ui.spacing_mut().interact_size.x = 36.0;
        ui.spacing_mut().slider_width = 120.0;
        ui.add_space(4.0);
        ui.heading("inkwash");
        ui.label(
            RichText::new("drag: orbit · right/shift-drag: pan · scroll: zoom · F: frame · S: screenshot").small(),
        );
        ui.separator();

        // Scene.
        ui.horizontal(|ui| {
            ui.label(RichText::new("scene").strong());
            ui.label(format!(
                "{} ({} triangles)",
                self.scene.name,
                self.scene.mesh.triangle_count()
            ));
        });
        ui.horizontal(|ui| {
            for name in inkwash_scene::BUILTIN_SCENES {
                if ui.button(*name).on_hover_text("Load this built-in scene").clicked() {
                    self.load_mesh((*name).to_string());
                }
            }
            if ui
                .button("frame (F)")
                .on_hover_text("Frame the scene from the current direction")
                .clicked()
            {
                self.camera.frame();
            }
        });
        ui.label(RichText::new("Drop an .obj (or a preset .toml) onto the window to load it.").small());
        ui.separator();

        // Presets.
        ui.label(RichText::new("presets").strong());
        ui.horizontal_wrapped(|ui| {
            for s in presets::SHIPPED {
                if ui
                    .button(s.name)
                    .on_hover_text(
                        s.text
                            .lines()
                            .take_while(|l| l.starts_with('#'))
                            .map(|l| l.trim_start_matches('#').trim())
                            .collect::<Vec<_>>()
                            .join(" "),
                    )
                    .clicked()
                {
                    self.load_shipped(s);
                }
            }
        });
        let files: Vec<PathBuf> = presets::list(&self.preset_dir)
            .into_iter()
            .filter(|p| {
                !presets::SHIPPED
                    .iter()
                    .any(|s| p.file_stem().is_some_and(|n| n == s.name))
            })
            .collect();
        if !files.is_empty() {
            ui.horizontal_wrapped(|ui| {
                for f in files {
                    let name = f
                        .file_stem()
                        .map(|s| s.to_string_lossy().into_owned())
                        .unwrap_or_default();
                    if ui.button(name).on_hover_text(f.display().to_string()).clicked() {
                        self.load_preset(&f);
                    }
                }
            });
        }
        ui.add(egui::TextEdit::singleline(&mut self.preset_path).desired_width(f32::INFINITY))
            .on_hover_text("Preset file (the TOML of `inkwash render --preset`)");
        ui.horizontal(|ui| {
            if ui
                .button("save")
                .on_hover_text("Save every parameter to this file")
                .clicked()
            {
                let path = PathBuf::from(&self.preset_path);
                match presets::save(&path, &self.ui) {
                    Ok(()) => self.say(format!("saved {}", path.display()), false),
                    Err(e) => self.say(format!("{e:#}"), true),
                }
            }
            if ui
                .button("load")
                .on_hover_text("Load the parameters from this file")
                .clicked()
            {
                let path = PathBuf::from(&self.preset_path);
                self.load_preset(&path);
            }
            ui.separator();
            if ui
                .button("reset all")
                .on_hover_text("Every parameter to the style's defaults")
                .clicked()
            {
                self.ui.reset_all();
            }
            if ui
                .button("revert")
                .on_hover_text("Back to the parameters the viewer started with")
                .clicked()
            {
                self.ui = self.launch.clone();
            }
        });
        ui.separator();

        // Debug view.
        ui.horizontal(|ui| {
            ui.label(RichText::new("show").strong()).on_hover_text(
                "Show any intermediate buffer in place of the painting: the geometry pass's colour, normals, \
                 positions and depth, and the output of each pass.",
            );
            let fused = self.painter.choice().variant == Variant::Fused;
            let gbuffer = self.painter.has_gbuffer();
            egui::ComboBox::from_id_salt("view")
                .selected_text(self.view.label())
                .show_ui(ui, |ui| {
                    for v in View::ALL.into_iter().filter(|v| v.exists_for(fused)) {
                        let enabled = !v.is_gbuffer() || gbuffer;
                        ui.add_enabled_ui(enabled, |ui| ui.selectable_value(&mut self.view, v, v.label()));
                    }
                });
            if !self.view.exists_for(fused) {
                self.view = View::Final;
            }
        });
        ui.separator();

        self.params_ui(ui);

        // Pipeline.
        egui::CollapsingHeader::new("pipeline")
            .default_open(true)
            .show(ui, |ui| {
                let mut choice = self.painter.choice();
                ui.horizontal(|ui| {
                    ui.label("post chain").on_hover_text(
                        "multipass: one pass per effect, each writing an image you can inspect; \
                     fused: all four effects in one pass",
                    );
                    for v in Variant::ALL {
                        ui.radio_value(&mut choice.variant, v, v.name());
                    }
                });
                ui.horizontal(|ui| {
                    ui.label("intermediates").on_hover_text(
                        "Texel format of the images between passes: rgba8unorm rounds to 1/255 after every pass; \
                     the float formats keep what the shaders computed",
                    );
                    egui::ComboBox::from_id_salt("format")
                        .selected_text(choice.format.name())
                        .show_ui(ui, |ui| {
                            for f in IntermediateFormat::ALL {
                                ui.selectable_value(&mut choice.format, f, f.name());
                            }
                        });
                });
                if choice != self.painter.choice() {
                    if let Err(e) = self.painter.set_choice(choice) {
                        self.say(e, true);
                    }
                }
                if let Some(dir) = self.painter.shader_dir() {
                    ui.label(RichText::new(format!("watching {} for shader edits", dir.display())).small());
                }
                ui.checkbox(&mut self.show_hud, "HUD")
                    .on_hover_text("Frames per second and per-pass times");
                ui.checkbox(&mut self.continuous, "redraw continuously")
                    .on_hover_text("Redraw every frame even when nothing changed (to watch the frame rate)");
            });

        // Screenshots.
        egui::CollapsingHeader::new("screenshot")
            .default_open(false)
            .show(ui, |ui| {
                ui.horizontal(|ui| {
                    ui.label("folder");
                    ui.text_edit_singleline(&mut self.screenshot_dir);
                });
                if ui
                    .button("save the view (S)")
                    .on_hover_text("The viewport's image, at window resolution")
                    .clicked()
                {
                    self.screenshot();
                }
                ui.horizontal(|ui| {
                    ui.add(
                        egui::DragValue::new(&mut self.shot_size.0)
                            .range(1..=16384)
                            .suffix(" px"),
                    );
                    ui.label("×");
                    ui.add(
                        egui::DragValue::new(&mut self.shot_size.1)
                            .range(1..=16384)
                            .suffix(" px"),
                    );
                    if ui
                        .button("render")
                        .on_hover_text("Render this view at this size through the headless path")
                        .clicked()
                    {
                        self.screenshot_at_size();
                    }
                });
            });
    }

    fn params_ui(&mut self, ui: &mut egui::Ui) {
        let s = &mut self.ui;
        egui::CollapsingHeader::new("style").default_open(true).show(ui, |ui| {
            ui.horizontal(|ui| {
                reset_button(ui, s, ParamKey::Style);
                let mut style = s.params.style;
                ui.radio_value(&mut style, Style::Watercolour, "watercolour")
                    .on_hover_text(ParamKey::Style.tooltip());
                ui.radio_value(&mut style, Style::Ink, "ink")
                    .on_hover_text(ParamKey::Style.tooltip());
                if style != s.params.style {
                    s.set_style(style);
                }
            });
            ui.horizontal(|ui| {
                reset_button(ui, s, ParamKey::Color);
                let label = if s.params.style == Style::Ink {
                    "ink colour"
                } else {
                    "paint colour"
                };
                ui.label(label).on_hover_text(ParamKey::Color.tooltip());
                let mut c = s.params.color.map(inkwash_math::reference::to_unorm8);
                if ui
                    .color_edit_button_srgb(&mut c)
                    .on_hover_text(ParamKey::Color.tooltip())
                    .changed()
                {
                    s.params.color = c.map(|v| f32::from(v) / 255.0);
                }
            });
            row(ui, s, ParamKey::Light, "light", |ui, p| vec3(ui, &mut p.light, 0.01));
        });
        let ink = s.params.style == Style::Ink;
        egui::CollapsingHeader::new(if ink { "ink shading" } else { "cel shading" })
            .default_open(true)
            .show(ui, |ui| {
                if ink {
                    row(ui, s, ParamKey::SilhouetteWidth, "outline width", |ui, p| {
                        ui.add(slider(&mut p.silhouette_width, 0.01..=1.0))
                    });
                    row(ui, s, ParamKey::InkDarkness, "ink darkness", |ui, p| {
                        ui.add(slider(&mut p.ink_darkness, 0.0..=1.0))
                    });
                } else {
                    row(ui, s, ParamKey::CelThresholds, "band edges", |ui, p| {
                        let [a, b, c] = &mut p.cel_thresholds;
                        let mut r = ui.add(egui::DragValue::new(a).speed(0.005).range(-1.0..=1.0).max_decimals(3));
                        r |= ui.add(egui::DragValue::new(b).speed(0.005).range(-1.0..=1.0).max_decimals(3));
                        r |= ui.add(egui::DragValue::new(c).speed(0.005).range(-1.0..=1.0).max_decimals(3));
                        r
                    });
                    row(ui, s, ParamKey::CelScales, "tones", |ui, p| {
                        ui.spacing_mut().item_spacing.x = 3.0;
                        let [a, b, c, d] = &mut p.cel_scales;
                        let mut r = ui.add(egui::DragValue::new(a).speed(0.005).range(0.0..=2.0).max_decimals(3));
                        for v in [b, c, d] {
                            r |= ui.add(egui::DragValue::new(v).speed(0.005).range(0.0..=2.0).max_decimals(3));
                        }
                        r
                    });
                }
            });
        egui::CollapsingHeader::new("wobble").default_open(true).show(ui, |ui| {
            effect_toggle(
                ui,
                s,
                Effect::Wobble,
                "Crisp lines, exactly where the geometry put them.",
            );
            ui.add_enabled_ui(s.is_enabled(Effect::Wobble), |ui| {
                row(ui, s, ParamKey::Wobble, "distortion D", |ui, p| {
                    ui.add(slider(&mut p.wobble, 0.0..=0.03).max_decimals(4))
                });
                row(ui, s, ParamKey::WobbleCentred, "centred", |ui, p| {
                    ui.checkbox(&mut p.wobble_centred, "")
                });
            });
        });
        egui::CollapsingHeader::new("edge darkening")
            .default_open(true)
            .show(ui, |ui| {
                effect_toggle(ui, s, Effect::Edge, "No dark rims where washes meet.");
                ui.add_enabled_ui(s.is_enabled(Effect::Edge), |ui| {
                    row(ui, s, ParamKey::EdgeThreshold, "threshold", |ui, p| {
                        ui.add(slider(&mut p.edge_threshold, 0.0..=0.2).max_decimals(3))
                    });
                    row(ui, s, ParamKey::EdgeDensity, "density", |ui, p| {
                        ui.add(slider(&mut p.edge_density, 0.0..=4.0))
                    });
                });
            });
        egui::CollapsingHeader::new("pigment")
            .default_open(true)
            .show(ui, |ui| {
                effect_toggle(ui, s, Effect::Turbulence, "An even wash, no pooling.");
                ui.add_enabled_ui(s.is_enabled(Effect::Turbulence), |ui| {
                    row(ui, s, ParamKey::TurbulenceBeta, "turbulence β", |ui, p| {
                        ui.add(slider(&mut p.turbulence_beta, 0.0..=2.0))
                    });
                });
                effect_toggle(ui, s, Effect::Dispersion, "No granulation in the paper's grain.");
                ui.add_enabled_ui(s.is_enabled(Effect::Dispersion), |ui| {
                    row(ui, s, ParamKey::DispersionBeta, "dispersion β", |ui, p| {
                        ui.add(slider(&mut p.dispersion_beta, 0.0..=2.0))
                    });
                });
                row(ui, s, ParamKey::PigmentSpace, "on the object", |ui, p| {
                    let mut object = p.pigment_space == inkwash_math::params::PigmentSpace::Object;
                    let r = ui.checkbox(&mut object, "");
                    p.pigment_space = if object {
                        inkwash_math::params::PigmentSpace::Object
                    } else {
                        inkwash_math::params::PigmentSpace::Screen
                    };
                    r
                });
            });
        egui::CollapsingHeader::new("paper").default_open(true).show(ui, |ui| {
            effect_toggle(ui, s, Effect::Paper, "A flat, untextured sheet.");
            ui.add_enabled_ui(s.is_enabled(Effect::Paper), |ui| {
                row(ui, s, ParamKey::PaperStrength, "strength", |ui, p| {
                    ui.add(slider(&mut p.paper_strength, 0.0..=1.5))
                });
                row(ui, s, ParamKey::PaperLight, "paper light", |ui, p| {
                    vec3(ui, &mut p.paper_light, 0.01)
                });
            });
        });
        egui::CollapsingHeader::new("textures")
            .default_open(true)
            .show(ui, |ui| {
                row(ui, s, ParamKey::TextureScale, "scale", |ui, p| {
                    ui.add(slider(&mut p.texture_scale, 0.25..=8.0).logarithmic(true))
                });
                row(ui, s, ParamKey::Seed, "seed", |ui, p| {
                    let r = ui.add(egui::DragValue::new(&mut p.seed).speed(0.2));
                    let n = ui.button("new sheet");
                    if n.clicked() {
                        p.seed = p
                            .seed
                            .wrapping_mul(6364136223846793005)
                            .wrapping_add(1442695040888963407)
                            >> 16;
                    }
                    r | n
                });
            });
    }

    fn viewport(&mut self, ui: &mut egui::Ui) {
        let ppp = ui.ctx().pixels_per_point();
        let full = ui.max_rect();
        // Snap to whole pixels so the painting maps 1:1 onto the screen.
        let min = (full.min.to_vec2() * ppp).round();
        let max = (full.max.to_vec2() * ppp).round();
        let (x, y) = (min.x.max(0.0) as u32, min.y.max(0.0) as u32);
        let (w, h) = ((max.x - min.x).max(1.0) as u32, (max.y - min.y).max(1.0) as u32);
        let rect = egui::Rect::from_min_max((min / ppp).to_pos2(), (max / ppp).to_pos2());
        self.viewport_px = (x, y, w, h);

        // Camera input.
        let resp = ui.interact(rect, egui::Id::unique("viewport"), egui::Sense::click_and_drag());
        let delta = resp.drag_delta() * ppp;
        let shift = ui.input(|i| i.modifiers.shift);
        if resp.dragged_by(egui::PointerButton::Primary) && !shift {
            self.camera.orbit_drag(delta.x, delta.y);
        } else if resp.dragged_by(egui::PointerButton::Secondary)
            || resp.dragged_by(egui::PointerButton::Middle)
            || (resp.dragged_by(egui::PointerButton::Primary) && shift)
        {
            self.camera.pan_drag(delta.x, delta.y, h as f32);
        }
        if resp.hovered() {
            let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
            self.camera.scroll(scroll);
            if zoom != 1.0 {
                self.camera.zoom(1.0 / zoom);
            }
        }
        if !ui.ctx().egui_wants_keyboard_input() {
            let (f, s) = ui.input(|i| (i.key_pressed(egui::Key::F), i.key_pressed(egui::Key::S)));
            if f {
                self.camera.frame();
            }
            if s {
                self.screenshot();
            }
        }
        self.camera.resize(w, h);

        // Paint (only when something changed) and show.
        let params = self.ui.effective();
        match self
            .painter
            .paint(&self.scene, &self.camera, (w, h), &params, self.view)
        {
            Ok(true) => {
                self.render_error = None;
                if let Some(last) = &self.painter.last {
                    let img = egui::ColorImage::from_rgba_unmultiplied(
                        [last.image.width() as usize, last.image.height() as usize],
                        last.image.as_raw(),
                    );
                    match &mut self.texture {
                        Some(t) => t.set(img, egui::TextureOptions::NEAREST),
                        None => {
                            self.texture = Some(ui.ctx().load_texture("painting", img, egui::TextureOptions::NEAREST))
                        }
                    }
                }
            }
            Ok(false) => {}
            Err(e) => {
                let text = format!("{e}");
                if self.render_error.as_deref() != Some(text.as_str()) {
                    eprintln!("inkwash view: render failed: {text}");
                }
                self.render_error = Some(text);
            }
        }
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, Color32::WHITE);
        if let (Some(t), Some(last)) = (&self.texture, &self.painter.last) {
            let size = egui::vec2(last.image.width() as f32, last.image.height() as f32) / ppp;
            let img_rect = egui::Rect::from_min_size(rect.min, size);
            let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
            painter.image(t.id(), img_rect, uv, Color32::WHITE);
        }

        self.overlays(ui, rect);
    }

    fn overlays(&mut self, ui: &mut egui::Ui, rect: egui::Rect) {
        let ctx = ui.ctx().clone();
        if self.show_hud {
            if let Some(last) = &self.painter.last {
                let fps = self.fps.fps();
                let lines = pass_lines(&last.timings, &last.report);
                egui::Area::new(egui::Id::unique("hud"))
                    .fixed_pos(rect.min + egui::vec2(8.0, 8.0))
                    .order(egui::Order::Foreground)
                    .interactable(false)
                    .show(&ctx, |ui| {
                        egui::Frame::popup(ui.style())
                            .fill(Color32::from_rgba_unmultiplied(255, 255, 255, 215))
                            .show(ui, |ui| {
                                ui.spacing_mut().item_spacing.y = 1.0;
                                let mono =
                                    |t: String| egui::Label::new(RichText::new(t).monospace().size(10.5)).extend();
                                ui.add(mono(format!(
                                    "{fps:5.1} fps  {}×{}  {}",
                                    last.image.width(),
                                    last.image.height(),
                                    self.painter.choice().variant.name(),
                                )));
                                ui.add(mono(format!(
                                    "GPU {:.2} ms, {:.1} ms + readback",
                                    gpu_ms(&lines),
                                    last.wall_ms,
                                )))
                                .on_hover_text(format!(
                                    "Per-pass times from {}; the second figure is the whole render call \
                                     (submission, GPU work, readback of the image)",
                                    last.timings.timer
                                ));
                                for (name, status) in &lines {
                                    ui.add(mono(format!("{:<11}{status}", name.replace('_', " "))));
                                }
                                if last.view != View::Final {
                                    ui.add(mono(format!("showing: {}", last.view.label())));
                                }
                            });
                    });
            }
        }
        let mut bottom = rect.left_bottom() + egui::vec2(8.0, -8.0);
        if let Some(err) = self.painter.shader_error().map(str::to_string) {
            egui::Area::new(egui::Id::unique("shader error"))
                .pivot(egui::Align2::LEFT_BOTTOM)
                .fixed_pos(bottom)
                .order(egui::Order::Foreground)
                .show(&ctx, |ui| {
                    egui::Frame::popup(ui.style())
                        .fill(Color32::from_rgb(255, 240, 240))
                        .stroke(egui::Stroke::new(1.5, Color32::from_rgb(200, 30, 30)))
                        .show(ui, |ui| {
                            ui.set_max_width(rect.width() - 40.0);
                            ui.label(
                                RichText::new("Shader error: keeping the last good pipeline until it is fixed")
                                    .strong()
                                    .color(Color32::from_rgb(170, 0, 0)),
                            );
                            ui.label(RichText::new(err).monospace().size(11.0).color(Color32::BLACK));
                        });
                });
            bottom.y -= 8.0;
            ui.ctx().request_repaint_after(Duration::from_millis(250));
        }
        let status = self
            .render_error
            .as_ref()
            .map(|e| (format!("render failed: {e}"), true))
            .or_else(|| {
                self.status
                    .as_ref()
                    .filter(|s| s.error || s.at.elapsed() < Duration::from_secs(6))
                    .map(|s| (s.text.clone(), s.error))
            });
        if let Some((text, error)) = status {
            if self.painter.shader_error().is_none() {
                egui::Area::new(egui::Id::unique("status"))
                    .pivot(egui::Align2::LEFT_BOTTOM)
                    .fixed_pos(bottom)
                    .order(egui::Order::Foreground)
                    .show(&ctx, |ui| {
                        egui::Frame::popup(ui.style()).show(ui, |ui| {
                            ui.set_max_width(rect.width() - 40.0);
                            ui.horizontal(|ui| {
                                let color = if error {
                                    Color32::from_rgb(170, 0, 0)
                                } else {
                                    Color32::DARK_GRAY
                                };
                                ui.label(RichText::new(&text).color(color));
                                if error && ui.small_button("×").on_hover_text("Dismiss").clicked() {
                                    self.status = None;
                                }
                            });
                        });
                    });
                if !error {
                    ui.ctx().request_repaint_after(Duration::from_secs(1));
                }
            }
        }
        if let Some(path) = &self.hovering {
            let text = format!(
                "drop to load {}",
                path.file_name()
                    .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
            );
            ui.painter_at(rect)
                .rect_filled(rect.shrink(12.0), 8.0, Color32::from_rgba_unmultiplied(60, 90, 160, 60));
            ui.painter_at(rect).text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                text,
                egui::FontId::proportional(20.0),
                Color32::from_rgb(30, 50, 110),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dropped_files_are_classified() {
        assert_eq!(drop_action(Path::new("a/b/ogre.OBJ")), DropAction::Mesh);
        assert_eq!(drop_action(Path::new("wet.toml")), DropAction::Preset);
        match drop_action(Path::new("photo.png")) {
            DropAction::Refuse(m) => assert!(m.starts_with("photo.png: not an .obj"), "{m}"),
            other => panic!("{other:?}"),
        }
        assert!(matches!(drop_action(Path::new("noext")), DropAction::Refuse(_)));
    }

    #[test]
    fn a_broken_obj_is_an_error_message_not_a_crash() {
        let dir = std::env::temp_dir().join(format!("inkwash-viewer-drop-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bad = dir.join("bad.obj");
        std::fs::write(&bad, "v 0 0 0\nv 1 0 0\nf 1 2 9\n").unwrap();
        let r = load_in_background(bad.display().to_string()).recv().unwrap();
        let e = r.unwrap_err();
        assert!(e.contains("bad.obj") && e.contains("line 3"), "{e}");
        let missing = load_in_background(dir.join("none.obj").display().to_string())
            .recv()
            .unwrap();
        assert!(missing.unwrap_err().contains("cannot read"));
        let good = dir.join("tri.obj");
        std::fs::write(&good, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        let mesh = load_in_background(good.display().to_string()).recv().unwrap().unwrap();
        assert_eq!(mesh.triangle_count(), 1);
        std::fs::remove_dir_all(&dir).ok();
    }
}
