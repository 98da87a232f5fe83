//! The window: winit events, the wgpu surface and egui around the viewer's `Model` (what
//! the UI edits and shows). The UI itself is in the submodules: the side panel (`panel`),
//! its parameter controls (`params`), the viewport with its overlays (`overlays`), what the
//! UI does with files and screenshots (`model`), the fonts (`fonts`) and the whole-window
//! capture of `--screenshot-window` (`capture`).

mod capture;
mod fonts;
mod materials;
mod model;
mod overlays;
mod panel;
mod params;

use std::path::PathBuf;
use std::sync::mpsc::Receiver;
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{anyhow, Context as _, Result};
use inkwash_gpu::GpuContext;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowId};

use crate::camera::CameraController;
use crate::hud::FpsCounter;
use crate::painter::{Painter, PipelineChoice, SceneMesh};
use crate::presets;
use crate::reload::ShaderWatcher;
use crate::state::UiState;
use crate::views::View;
use crate::ViewerConfig;
use fonts::fonts;
use model::write_png;
pub use model::{drop_action, load_in_background, DropAction};

/// Width of the side panel, in points.
pub const PANEL_WIDTH: f32 = 330.0;

/// Runs the viewer until its window closes (or `--exit-after-frames` frames were shown).
pub fn run(cfg: ViewerConfig) -> Result<()> {
    let mesh = inkwash_scene::load_scene_with(&cfg.scene, &cfg.gltf).map_err(anyhow::Error::new)?;
    // `--camera`: the orbit camera through the file's camera, checked before a window opens.
    let start_camera = match &cfg.camera {
        None => None,
        Some(choice) => {
            let cam = inkwash_engine::pipeline::find_camera(&mesh.cameras, choice)
                .map_err(|e| anyhow!("{}: {e}", cfg.scene))?;
            Some(inkwash_scene::looking_through(cam, mesh.bounds()).ok_or_else(|| {
                anyhow!(
                    "{}: --camera {choice}: camera {:?} is orthographic or looks straight up or down, which the viewer's orbit camera cannot be (`inkwash render --camera` renders through it)",
                    cfg.scene,
                    cam.name
                )
            })?)
        }
    };
    let scene = SceneMesh::new(mesh, cfg.scene.clone());
    let event_loop = EventLoop::new().map_err(|e| {
        anyhow!("cannot open a window ({e}); `inkwash view` needs a display (DISPLAY or WAYLAND_DISPLAY)")
    })?;
    let mut app = App {
        cfg,
        start_camera,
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
    /// The camera to start from (`--camera`), else the framed one.
    start_camera: Option<inkwash_scene::OrbitCamera>,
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
        match Running::new(event_loop, &self.cfg, scene, self.start_camera) {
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
    /// A debug view's image, uploaded (the painting itself is drawn from its GPU texture).
    texture: Option<egui::TextureHandle>,
    /// The egui id of the painting's GPU texture ([`Running::bind_painting`] points it at
    /// each new frame's output before egui draws).
    painting_id: egui::TextureId,
    /// The painter's frame count when `painting_id` was last bound.
    painting_bound: Option<u64>,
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
    /// `--png-compression` for every screenshot.
    png_compression: inkwash_engine::output::PngCompression,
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
    fn new(
        event_loop: &ActiveEventLoop,
        cfg: &ViewerConfig,
        scene: SceneMesh,
        start_camera: Option<inkwash_scene::OrbitCamera>,
    ) -> Result<Running> {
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
            format: cfg
                .intermediate_format
                .unwrap_or_else(|| inkwash_gpu::IntermediateFormat::best_supported(&ctx).unwrap_or_default()),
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
        let mut egui_renderer = egui_wgpu::Renderer::new(&ctx.device, format, egui_wgpu::RendererOptions::default());
        // The painting's id, bound to a blank texel until the first frame is painted.
        let blank = ctx.texture_2d(
            "painting placeholder",
            (1, 1),
            wgpu::TextureFormat::Rgba8Unorm,
            wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let painting_id = egui_renderer.register_native_texture(
            &ctx.device,
            &blank.create_view(&wgpu::TextureViewDescriptor::default()),
            wgpu::FilterMode::Nearest,
        );

        let mut camera = CameraController::new(&scene.mesh, size.width.max(1), size.height.max(1));
        if let Some(start) = start_camera {
            // Kept through resizes, as a camera the user has moved.
            camera.camera = start;
            camera.touched = true;
        }
        let mut ui = UiState::new(cfg.params);
        ui.materials = cfg.materials.clone();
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
            painting_id,
            painting_bound: None,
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
            png_compression: cfg.png_compression,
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
        self.bind_painting();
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

    /// Points the painting's egui id at the last frame's output texture, once per painted
    /// frame: the viewport draws it directly, with no readback.
    fn bind_painting(&mut self) {
        let m = &mut self.model;
        let Some(last) = &m.painter.last else { return };
        if m.painting_bound == Some(m.painter.frames) {
            return;
        }
        let view = last.texture.create_view(&wgpu::TextureViewDescriptor::default());
        self.egui_renderer.update_egui_texture_from_wgpu_texture(
            &self.ctx.device,
            &view,
            wgpu::FilterMode::Nearest,
            m.painting_id,
        );
        m.painting_bound = Some(m.painter.frames);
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
            let img = self.model.painter.shown_image()?.expect("a frame was painted");
            write_png(path, &img, cfg.png_compression)?;
            println!(
                "inkwash view: wrote {} ({}x{})",
                path.display(),
                img.width(),
                img.height()
            );
        }
        if let Some(path) = self.window_shot.take() {
            let img = self.capture_window(jobs, screen)?;
            write_png(&path, &img, cfg.png_compression)?;
            println!(
                "inkwash view: wrote {} ({}x{})",
                path.display(),
                img.width(),
                img.height()
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
