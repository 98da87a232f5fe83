//! The painter: the GPU renderer behind the viewport, driven by the UI state. No window:
//! the viewer and the tests share it.
//!
//! It renders only when something the frame depends on changed, with the frame graph's
//! output reuse on (`RenderOptions::reuse_outputs`), so a parameter change reruns only the
//! passes downstream of it; [`Painted::report`] says what ran and [`Painted::predicted`] what
//! [`crate::state::plan`] expected.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use inkwash_gpu::{
    FrameReport, GpuContext, GpuError, GpuRenderer, IntermediateFormat, PassBuffer, RenderOptions, Timings, Variant,
};
use inkwash_math::image::Image;
use inkwash_math::raster::Triangles;
use inkwash_math::texture::ProceduralTextures;
use inkwash_math::Params;
use inkwash_scene::Mesh;

use crate::camera::CameraController;
use crate::reload::{build_renderer, Reloadable};
use crate::state::{camera_hash, plan, Direction, FrameInputs, Plan};
use crate::views::{to_display, View};

/// User texture files that replace the procedural ones (the CLI's `--paper-texture`,
/// `--turbulence-texture`, `--paper-normal`), already decoded.
#[derive(Clone, Debug, Default)]
pub struct TextureOverrides {
    /// Grey paper grain.
    pub paper: Option<Image<u8>>,
    /// Grey turbulence.
    pub turbulence: Option<Image<u8>>,
    /// Paper normal map (rgba, `n·0.5 + 0.5`).
    pub normals: Option<Image<[u8; 4]>>,
}

impl TextureOverrides {
    fn is_empty(&self) -> bool {
        self.paper.is_none() && self.turbulence.is_none() && self.normals.is_none()
    }
}

/// A mesh with an identity (so a reload of another file is seen as a change).
#[derive(Clone, Debug)]
pub struct SceneMesh {
    /// The mesh.
    pub mesh: Arc<Mesh>,
    /// What it was loaded from (a path or a built-in name).
    pub name: String,
    /// Changes with every load.
    pub id: u64,
}

impl SceneMesh {
    /// Wraps a loaded mesh.
    pub fn new(mesh: Mesh, name: String) -> SceneMesh {
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        SceneMesh {
            mesh: Arc::new(mesh),
            name,
            id: NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
        }
    }

    /// The mesh as borrowed triangle arrays.
    pub fn triangles(&self) -> Triangles<'_> {
        self.mesh.triangles()
    }
}

/// The renderer's per-lifetime options the UI can change.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PipelineChoice {
    /// Multipass or fused.
    pub variant: Variant,
    /// Intermediate texel format.
    pub format: IntermediateFormat,
}

/// The last frame painted.
#[derive(Clone, Debug)]
pub struct Painted {
    /// The painting on the GPU (`Rgba8Unorm`, the renderer's output target): what the
    /// viewport draws for [`View::Final`], with no readback.
    pub texture: wgpu::Texture,
    /// Width and height of the painting (and of every view).
    pub size: (u32, u32),
    /// The debug view shown, as an image (`None` for [`View::Final`], which is drawn from
    /// `texture`).
    pub view_image: Option<image::RgbaImage>,
    /// The frame's collected intermediates (only while a debug view is shown).
    pub passes: Vec<(String, PassBuffer)>,
    /// What the frame graph ran, skipped and reused.
    pub report: FrameReport,
    /// What the UI-state mapping predicted (for the HUD and the tests).
    pub predicted: Plan,
    /// This frame's per-pass timings.
    pub timings: Timings,
    /// Wall time of the render call (submission and GPU work; no readback of the painting).
    pub wall_ms: f64,
    /// The view shown.
    pub view: View,
    /// The painting read back, once [`Painter::output_image`] asked for it.
    output: Option<image::RgbaImage>,
}

/// The GPU side of the viewer.
pub struct Painter {
    ctx: GpuContext,
    reload: Reloadable,
    choice: PipelineChoice,
    collect: bool,
    shader_dir: Option<PathBuf>,
    overrides: TextureOverrides,
    custom_textures: Option<(u64, Arc<ProceduralTextures>)>,
    last_inputs: Option<FrameInputs>,
    last_direction: Direction,
    last_view: View,
    /// The last frame, if any.
    pub last: Option<Painted>,
    /// Frames painted (renders that ran).
    pub frames: u64,
}

fn options(choice: PipelineChoice, collect: bool) -> RenderOptions {
    RenderOptions {
        variant: choice.variant,
        intermediate_format: choice.format,
        collect_passes: collect,
        reuse_outputs: true,
        // The viewport draws the output texture itself.
        read_back_output: false,
        ..RenderOptions::default()
    }
}

impl Painter {
    /// A painter on `ctx`. With `shader_dir`, shaders are read from that directory (hot
    /// reload) instead of the embedded copies.
    ///
    /// # Errors
    /// The renderer's: an unsupported format, a shader error.
    pub fn new(
        ctx: &GpuContext,
        choice: PipelineChoice,
        shader_dir: Option<PathBuf>,
        overrides: TextureOverrides,
    ) -> Result<Painter, GpuError> {
        let renderer = build_renderer(ctx, options(choice, false), shader_dir.as_deref())?;
        Ok(Painter {
            ctx: ctx.clone(),
            reload: Reloadable::new(renderer),
            choice,
            collect: false,
            shader_dir,
            overrides,
            custom_textures: None,
            last_inputs: None,
            last_direction: Direction::default(),
            last_view: View::Final,
            last: None,
            frames: 0,
        })
    }

    /// The renderer in use.
    pub fn renderer(&self) -> &GpuRenderer {
        &self.reload.renderer
    }

    /// Its context.
    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// The pipeline options in use.
    pub fn choice(&self) -> PipelineChoice {
        self.choice
    }

    /// The shader directory when hot reload is on.
    pub fn shader_dir(&self) -> Option<&std::path::Path> {
        self.shader_dir.as_deref()
    }

    /// Sets the directory later reloads read the shaders from.
    pub fn set_shader_dir(&mut self, dir: Option<PathBuf>) {
        self.shader_dir = dir;
    }

    /// Shows `diagnostic` as the current shader error (until a build succeeds).
    pub fn set_shader_error(&mut self, diagnostic: String) {
        self.reload.error = Some(diagnostic);
    }

    /// The diagnostic of the last failed shader build, until one succeeds.
    pub fn shader_error(&self) -> Option<&str> {
        self.reload.error.as_deref()
    }

    /// True when the device renders the G-buffer debug views.
    pub fn has_gbuffer(&self) -> bool {
        // Only a collecting renderer knows; the answer depends on the device and the format.
        let r = &self.reload.renderer;
        if r.options().collect_passes {
            r.has_gbuffer()
        } else {
            let need = self.choice.format.bytes_per_texel() + 32;
            need <= self.ctx.device.limits().max_color_attachment_bytes_per_sample
        }
    }

    fn rebuild(&mut self, choice: PipelineChoice, collect: bool) -> Result<(), String> {
        self.reload
            .rebuild(&self.ctx, options(choice, collect), self.shader_dir.as_deref())?;
        self.choice = choice;
        self.collect = collect;
        self.last_inputs = None;
        Ok(())
    }

    /// Switches variant or format (a new renderer; on error the old one stays).
    ///
    /// # Errors
    /// The message to show (e.g. an unsupported format).
    pub fn set_choice(&mut self, choice: PipelineChoice) -> Result<(), String> {
        if choice == self.choice {
            return Ok(());
        }
        self.rebuild(choice, self.collect)
    }

    /// Rebuilds the renderer from the shader directory (after a file changed). On error the
    /// last good renderer stays and [`Painter::shader_error`] holds the diagnostic.
    ///
    /// # Errors
    /// The diagnostic.
    pub fn reload_shaders(&mut self) -> Result<(), String> {
        self.rebuild(self.choice, self.collect)
    }

    /// Forces the next [`Painter::paint`] to render.
    pub fn invalidate(&mut self) {
        self.last_inputs = None;
    }

    fn textures(&mut self, seed: u64) -> Arc<ProceduralTextures> {
        let procedural = ProceduralTextures::tile(seed);
        if self.overrides.is_empty() {
            return procedural;
        }
        if let Some((key, t)) = &self.custom_textures {
            if *key == seed {
                return t.clone();
            }
        }
        let mut t = (*procedural).clone();
        if let Some(p) = &self.overrides.paper {
            t.paper = p.clone();
            t.normals = inkwash_math::texture::paper_normals(p);
        }
        if let Some(p) = &self.overrides.turbulence {
            t.turbulence = p.clone();
        }
        if let Some(p) = &self.overrides.normals {
            t.normals = p.clone();
        }
        let t = Arc::new(t);
        self.custom_textures = Some((seed, t.clone()));
        t
    }

    /// Paints `scene` through `camera` at `width × height` with `params` and its materials
    /// directed by `direction` ([`crate::state::UiState::directed`]), showing `view`; does
    /// nothing when none of these changed since the last frame. Returns whether it rendered.
    ///
    /// # Errors
    /// The renderer's (too large, device errors); the last frame stays.
    pub fn paint(
        &mut self,
        scene: &SceneMesh,
        camera: &CameraController,
        (width, height): (u32, u32),
        params: &Params,
        direction: &Direction,
        view: View,
    ) -> Result<bool, GpuError> {
        let collect = view != View::Final;
        if collect != self.collect {
            self.rebuild(self.choice, collect).map_err(|message| GpuError::Shader {
                file: "shaders/".into(),
                message,
            })?;
        }
        let raster = camera.raster(width, height);
        let inputs = FrameInputs {
            params: *params,
            camera: camera_hash(&raster.view, &raster.proj),
            mesh: scene.id,
            size: (width, height),
            fused: self.choice.variant == inkwash_gpu::Variant::Fused,
        };
        if self.last_inputs.as_ref() == Some(&inputs) && self.last_direction == *direction {
            if let Some(last) = &mut self.last {
                if self.last_view == view {
                    return Ok(false);
                }
                // Another view of the same frame: its buffer was collected, no render needed.
                let buf = view.buffer().and_then(|b| last.passes.iter().find(|(n, _)| n == b));
                if view == View::Final || buf.is_some() {
                    last.view_image = buf.map(|b| to_display(view, &b.1));
                    last.view = view;
                    self.last_view = view;
                    return Ok(true);
                }
            }
        }
        let predicted = plan(&inputs, self.last_inputs.as_ref());
        let textures = self.textures(params.seed);
        let r = &mut self.reload.renderer;
        r.reset_timings();
        let start = Instant::now();
        let tris = Triangles {
            control: &direction.control,
            ..scene.triangles()
        };
        let frame = r.render_with_materials(tris, &raster, params, &direction.materials, &textures)?;
        let wall_ms = start.elapsed().as_secs_f64() * 1e3;
        let timings = r.timings();
        let view_image = view
            .buffer()
            .and_then(|b| frame.pass(b))
            .map(|buf| to_display(view, buf));
        self.last_inputs = Some(inputs);
        self.last_direction = direction.clone();
        self.last_view = view;
        self.frames += 1;
        self.last = Some(Painted {
            texture: frame.output_texture,
            size: (width, height),
            view_image,
            output: None,
            passes: frame.passes,
            report: frame.report,
            predicted,
            timings,
            wall_ms,
            view,
        });
        Ok(true)
    }

    /// The last painting, read back from its texture (one readback per frame, kept until the
    /// next; the viewport never needs it, screenshots and tests do). `None` before the first
    /// frame.
    ///
    /// # Errors
    /// The readback's.
    pub fn output_image(&mut self) -> Result<Option<image::RgbaImage>, GpuError> {
        let Some(last) = &mut self.last else { return Ok(None) };
        if last.output.is_none() {
            last.output = Some(inkwash_gpu::readback::read_rgba8_texture(
                &self.ctx.device,
                &self.ctx.queue,
                &last.texture,
            )?);
        }
        Ok(last.output.clone())
    }

    /// What the viewport shows, as an image: the debug view, or the painting read back.
    ///
    /// # Errors
    /// The readback's.
    pub fn shown_image(&mut self) -> Result<Option<image::RgbaImage>, GpuError> {
        match self.last.as_ref().and_then(|l| l.view_image.clone()) {
            Some(img) => Ok(Some(img)),
            None => self.output_image(),
        }
    }

    /// Renders one frame at `width × height` on a fresh headless renderer (no reuse, no
    /// readback of intermediates), for screenshots at a chosen size.
    ///
    /// # Errors
    /// The renderer's.
    pub fn render_headless(
        &mut self,
        scene: &SceneMesh,
        camera: &CameraController,
        (width, height): (u32, u32),
        params: &Params,
        direction: &Direction,
    ) -> Result<image::RgbaImage, GpuError> {
        let opts = RenderOptions {
            variant: self.choice.variant,
            intermediate_format: self.choice.format,
            ..RenderOptions::default()
        };
        let mut r = build_renderer(&self.ctx, opts, self.shader_dir.as_deref())?;
        let textures = self.textures(params.seed);
        let raster = camera.raster(width, height);
        let tris = Triangles {
            control: &direction.control,
            ..scene.triangles()
        };
        Ok(
            r.render_with_materials(tris, &raster, params, &direction.materials, &textures)?
                .output,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::{Effect, UiState};

    fn setup(test: &str) -> Option<(Painter, SceneMesh, CameraController)> {
        let ctx = inkwash_gpu::test_context(test)?;
        let choice = PipelineChoice {
            variant: Variant::Multipass,
            format: IntermediateFormat::Rgba16Float,
        };
        let painter = Painter::new(&ctx, choice, None, TextureOverrides::default()).unwrap();
        let scene = SceneMesh::new(inkwash_scene::teapot(4), "teapot".into());
        let camera = CameraController::new(&scene.mesh, 96, 72);
        Some((painter, scene, camera))
    }

    /// An edit of a material's overrides alone repaints (the direction is part of what the
    /// painter compares), the directed painting differs from the plain one, and painting the
    /// same direction again does nothing.
    #[test]
    fn material_override_edits_repaint() {
        let Some((mut p, _, _)) = setup("material_override_edits_repaint") else {
            return;
        };
        let scene = SceneMesh::new(inkwash_scene::still_life(), "still-life".into());
        let cam = CameraController::new(&scene.mesh, 96, 72);
        let size = (96, 72);
        let mut ui = UiState::new(Params::default());
        let plain = ui.directed(&scene.mesh);
        assert!(p
            .paint(&scene, &cam, size, &ui.effective(), &plain, View::Final)
            .unwrap());
        let before = p.output_image().unwrap().unwrap();
        ui.set_material_override("apple", crate::state::ParamKey::Granulation, true);
        let mut m = ui.material_params("apple");
        m.granulation = 3.0;
        ui.set_material_params("apple", &m);
        let directed = ui.directed(&scene.mesh);
        assert!(p
            .paint(&scene, &cam, size, &ui.effective(), &directed, View::Final)
            .unwrap());
        assert!(
            p.output_image().unwrap().unwrap() != before,
            "the override changed nothing"
        );
        assert!(!p
            .paint(&scene, &cam, size, &ui.effective(), &directed, View::Final)
            .unwrap());
        // The directed-materials view: the apple's pixels coloured, the rest white.
        assert!(p
            .paint(&scene, &cam, size, &ui.effective(), &directed, View::Control)
            .unwrap());
        let shown = &p.shown_image().unwrap().unwrap();
        let coloured = shown.pixels().filter(|px| px.0 != [255, 255, 255, 255]).count();
        assert!(coloured > 100 && coloured < shown.pixels().count() / 2, "{coloured}");
    }

    /// The exported glTF scene: its textured table shows in the uv view (red and green
    /// coordinates), the ball (no texture) and the paper white; the painting is unchanged.
    #[test]
    fn uv_view_shows_a_textured_scene() {
        let Some((mut p, _, _)) = setup("uv_view_shows_a_textured_scene") else {
            return;
        };
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/gltf/scene.gltf");
        let scene = SceneMesh::new(inkwash_scene::load_scene(path).unwrap(), "scene".into());
        let cam = CameraController::new(&scene.mesh, 96, 72);
        let (size, params) = ((96, 72), Params::default());
        assert!(p
            .paint(&scene, &cam, size, &params, &Direction::default(), View::Final)
            .unwrap());
        let painting = p.output_image().unwrap().unwrap();
        assert!(
            p.last.as_ref().unwrap().view_image.is_none(),
            "the final view is drawn from the texture"
        );
        if !p.has_gbuffer() {
            return;
        }
        assert!(p
            .paint(&scene, &cam, size, &params, &Direction::default(), View::Uv)
            .unwrap());
        assert_eq!(p.output_image().unwrap().unwrap(), painting);
        let shown = p
            .last
            .as_ref()
            .unwrap()
            .view_image
            .clone()
            .expect("the uv view's image");
        let tinted = shown
            .pixels()
            .filter(|px| px.0[2] == 0 && px.0 != [0, 0, 0, 255])
            .count();
        let white = shown.pixels().filter(|px| px.0 == [255; 4]).count();
        assert!(tinted > 500 && white > 500, "{tinted} coordinates, {white} white");
    }

    /// A paper-strength change reruns only the paper pass: the GPU renderer's counters and
    /// frame report agree with the UI-state mapping.
    #[test]
    fn paper_strength_reruns_only_paper_on_the_gpu() {
        let Some((mut p, scene, cam)) = setup("paper_strength_reruns_only_paper_on_the_gpu") else {
            return;
        };
        let size = (96, 72);
        let mut ui = UiState::new(Params::default());
        assert!(p
            .paint(&scene, &cam, size, &ui.effective(), &Direction::default(), View::Final)
            .unwrap());
        assert!(
            !p.paint(&scene, &cam, size, &ui.effective(), &Direction::default(), View::Final)
                .unwrap(),
            "unchanged: no render"
        );
        let before = p.renderer().counters().clone();
        ui.params.paper_strength = 0.9;
        assert!(p
            .paint(&scene, &cam, size, &ui.effective(), &Direction::default(), View::Final)
            .unwrap());
        let after = p.renderer().counters();
        for pass in ["geometry", "wobble", "edge", "pigment"] {
            assert_eq!(after.runs(pass), before.runs(pass), "{pass} must not rerun");
            assert_eq!(after.reused(pass), before.reused(pass) + 1, "{pass} reused");
        }
        assert_eq!(after.runs("paper"), before.runs("paper") + 1);
        let last = p.last.as_ref().unwrap();
        assert_eq!(last.predicted.ran, vec!["paper"]);
        assert!(last.report.ran.contains(&"paper"));
        assert!(!last.report.ran.contains(&"geometry"));
        let t = last.timings.pass("geometry").unwrap();
        assert_eq!((t.runs, t.reused), (0, 1), "the HUD shows geometry as cached");
    }

    /// For a series of UI changes, what the frame graph runs, skips and reuses is what the
    /// UI-state mapping predicts.
    #[test]
    fn predictions_match_the_frame_graph() {
        let Some((mut p, scene, mut cam)) = setup("predictions_match_the_frame_graph") else {
            return;
        };
        let size = (96, 72);
        let mut ui = UiState::new(Params::default());
        type Step = Box<dyn Fn(&mut UiState, &mut CameraController)>;
        let steps: Vec<(&str, Step)> = vec![
            ("first frame", Box::new(|_, _| {})),
            ("edge density", Box::new(|u, _| u.params.edge_density = 2.5)),
            ("turbulence", Box::new(|u, _| u.params.turbulence_beta = 1.2)),
            ("wobble", Box::new(|u, _| u.params.wobble = 0.006)),
            (
                "paper off",
                Box::new(|u, _| u.set_enabled(Effect(crate::state::ParamKey::PaperStrength), false)),
            ),
            (
                "pigment off",
                Box::new(|u, _| {
                    u.set_enabled(Effect(crate::state::ParamKey::TurbulenceBeta), false);
                    u.set_enabled(Effect(crate::state::ParamKey::DispersionBeta), false);
                }),
            ),
            (
                "paper on",
                Box::new(|u, _| u.set_enabled(Effect(crate::state::ParamKey::PaperStrength), true)),
            ),
            ("light", Box::new(|u, _| u.params.light = [0.3, 0.5, 0.8])),
            ("seed", Box::new(|u, _| u.params.seed = 5)),
            ("ink", Box::new(|u, _| u.set_style(inkwash_math::Style::Ink))),
            ("orbit", Box::new(|_, c| c.orbit_drag(30.0, 10.0))),
            ("paper light", Box::new(|u, _| u.params.paper_light = [0.5, 0.5, 0.7])),
        ];
        for (what, step) in &steps {
            step(&mut ui, &mut cam);
            assert!(
                p.paint(&scene, &cam, size, &ui.effective(), &Direction::default(), View::Final)
                    .unwrap(),
                "{what}"
            );
            let last = p.last.as_ref().unwrap();
            let main = |v: &[&'static str]| -> Vec<&'static str> {
                v.iter()
                    .copied()
                    .filter(|n| !matches!(*n, "output" | "blank_paper"))
                    .collect()
            };
            assert_eq!(main(&last.report.ran), last.predicted.ran, "{what}: ran");
            assert_eq!(main(&last.report.skipped), last.predicted.skipped, "{what}: skipped");
            assert_eq!(main(&last.report.reused), last.predicted.reused, "{what}: reused");
        }
    }

    /// Debug views show every intermediate, and the final painting is unchanged by them.
    #[test]
    fn debug_views_show_the_intermediates() {
        let Some((mut p, scene, cam)) = setup("debug_views_show_the_intermediates") else {
            return;
        };
        let size = (96, 72);
        let params = Params::default();
        p.paint(&scene, &cam, size, &params, &Direction::default(), View::Final)
            .unwrap();
        let final_image = p.output_image().unwrap().unwrap();
        let frames = p.frames;
        for view in View::all()
            .into_iter()
            .filter(|v| v.exists_for(false) && *v != View::Final)
        {
            // The control buffer exists with a directed material only
            // (`material_override_edits_repaint` shows it), the uv with a paint texture only
            // (`uv_view_shows_a_textured_scene`).
            if (view.is_gbuffer() && !p.has_gbuffer()) || view == View::Control || view == View::Uv {
                continue;
            }
            assert!(
                p.paint(&scene, &cam, size, &params, &Direction::default(), view)
                    .unwrap(),
                "{view:?}"
            );
            assert_eq!(
                p.output_image().unwrap().unwrap(),
                final_image,
                "{view:?} leaves the painting alone"
            );
            let last = p.last.as_ref().unwrap();
            assert!(
                last.passes.iter().any(|(n, _)| Some(n.as_str()) == view.buffer()),
                "{view:?}"
            );
            let shown = last.view_image.as_ref().expect("a debug view's image");
            assert_eq!(shown.dimensions(), size);
            if view != View::Post(&inkwash_math::registry::PAPER) {
                assert_ne!(shown, &final_image, "{view:?} differs from the painting");
            }
        }
        // One render collected every buffer; switching between the views needed no other.
        assert_eq!(p.frames, frames + 1);
        // The headless path at another size.
        let big = p
            .render_headless(&scene, &cam, (120, 90), &params, &Direction::default())
            .unwrap();
        assert_eq!(big.dimensions(), (120, 90));
    }
}
