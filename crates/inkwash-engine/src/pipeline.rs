//! Rendering a scene or stylizing an image on a backend, returning the final image and, on
//! request, every intermediate buffer under its stable name.
//!
//! An [`Engine`] is created once and renders many frames (`--repeat`, turntables, batches,
//! goldens), so the GPU pipelines, the uploaded mesh and the textures are reused.

use anyhow::{Context, Result};
use inkwash_gpu::{GpuContext, GpuError, GpuFrame, GpuRenderer, IntermediateFormat, RenderOptions, Timings, Variant};
use inkwash_math::image::Image;
use inkwash_math::raster::{RasterParams, Triangles};
use inkwash_math::reference::{self, PostImages, Textures};
use inkwash_math::texture::ProceduralTextures;
use inkwash_math::Params;

use crate::cli::Backend;
use crate::output::{rgb8, Buffer};

/// The result of a render: the final 8-bit image, and the intermediates when asked for.
pub struct Rendered {
    /// The final image, 8-bit RGB.
    pub output: image::RgbImage,
    /// `(name, image)` for every intermediate buffer, in pipeline order, when requested:
    /// `geometry_color`, `normals`, `depth` (render only; `input` for stylize), then `wobble`,
    /// `edge`, `pigment`, `paper` (or `fused` for the fused GPU variant).
    pub buffers: Vec<(&'static str, Buffer)>,
    /// The backend that ran, after `auto` was resolved: `cpu` or `gpu`.
    pub backend: &'static str,
}

/// A scene loaded and framed for an output size.
pub struct Scene {
    /// The mesh.
    pub mesh: inkwash_scene::Mesh,
    /// The camera it was framed with.
    pub camera: inkwash_scene::OrbitCamera,
    /// Camera matrices and raster settings.
    pub raster: RasterParams,
}

impl Scene {
    /// Loads `spec` (an OBJ path or a built-in name) and frames it for `width × height`.
    pub fn load(spec: &str, width: u32, height: u32) -> Result<Scene> {
        let mesh = inkwash_scene::load_scene(spec).map_err(anyhow::Error::new)?;
        let aspect = width as f32 / height as f32;
        let camera = inkwash_scene::framed_camera(&mesh, aspect);
        Ok(Scene::with_camera(mesh, camera, width, height))
    }

    /// A scene seen through `camera` at `width × height`.
    pub fn with_camera(
        mesh: inkwash_scene::Mesh,
        camera: inkwash_scene::OrbitCamera,
        width: u32,
        height: u32,
    ) -> Scene {
        let aspect = width as f32 / height as f32;
        let raster = RasterParams {
            view: camera.view().as_dmat4(),
            proj: camera.proj(aspect).as_dmat4(),
            width,
            height,
            cull_back_faces: false,
        };
        Scene { mesh, camera, raster }
    }

    /// The same scene with the camera orbited by `yaw` radians (turntables). The depth range
    /// is widened to the bounding sphere, which contains the mesh from every direction.
    pub fn orbited(&self, yaw: f32) -> RasterParams {
        let mut camera = self.camera;
        camera.orbit(yaw, 0.0);
        let r = self.mesh.bounds().radius();
        if r.is_finite() && r > 0.0 {
            camera.far = camera.far.max(camera.distance + r * 1.01);
            camera.near = camera
                .near
                .min((camera.distance - r * 1.01).max(camera.distance * 1e-3));
        }
        let aspect = self.raster.width as f32 / self.raster.height as f32;
        RasterParams {
            view: camera.view().as_dmat4(),
            proj: camera.proj(aspect).as_dmat4(),
            ..self.raster
        }
    }

    /// The mesh as borrowed triangle arrays.
    pub fn triangles(&self) -> Triangles<'_> {
        mesh_triangles(&self.mesh)
    }
}

/// A loaded mesh as the renderers' borrowed triangle arrays.
pub fn mesh_triangles(mesh: &inkwash_scene::Mesh) -> Triangles<'_> {
    Triangles {
        positions: &mesh.positions,
        normals: &mesh.normals,
        colors: &mesh.colors,
        indices: &mesh.indices,
    }
}

/// How to build an [`Engine`].
#[derive(Clone, Copy, Debug)]
pub struct EngineOptions {
    /// `auto`, `gpu` or `cpu`.
    pub backend: Backend,
    /// GPU post-chain variant.
    pub variant: Variant,
    /// GPU intermediate format.
    pub intermediate_format: IntermediateFormat,
    /// Read back every intermediate buffer.
    pub collect_buffers: bool,
    /// Measure the copy floor after each GPU frame (for `--timings`).
    pub measure_copy_floor: bool,
}

impl Default for EngineOptions {
    fn default() -> Self {
        EngineOptions {
            backend: Backend::Auto,
            variant: Variant::Multipass,
            intermediate_format: IntermediateFormat::default(),
            collect_buffers: false,
            measure_copy_floor: false,
        }
    }
}

/// A renderer on a resolved backend: the CPU reference (f32) or the wgpu pipeline.
pub enum Engine {
    /// The CPU reference renderer.
    Cpu {
        /// Read back every intermediate.
        collect: bool,
    },
    /// The GPU pipeline.
    Gpu(Box<GpuRenderer>),
}

impl Engine {
    /// Resolves the backend: `gpu` needs an adapter (an error says how to get one); `auto`
    /// uses one if there is one, else the CPU with a one-line notice on stderr.
    pub fn new(opts: EngineOptions) -> Result<Engine> {
        let cpu = Engine::Cpu {
            collect: opts.collect_buffers,
        };
        if opts.backend == Backend::Cpu {
            return Ok(cpu);
        }
        let ctx = match GpuContext::new() {
            Ok(ctx) => ctx,
            Err(GpuError::NoAdapter { reason }) if opts.backend == Backend::Auto => {
                eprintln!("notice: no GPU adapter ({reason}); using the CPU reference renderer");
                return Ok(cpu);
            }
            Err(e) => return Err(anyhow::Error::new(e).context("--backend gpu")),
        };
        let ropts = RenderOptions {
            variant: opts.variant,
            intermediate_format: opts.intermediate_format,
            collect_passes: opts.collect_buffers,
            measure_copy_floor: opts.measure_copy_floor,
            ..RenderOptions::default()
        };
        Ok(Engine::Gpu(Box::new(GpuRenderer::new(&ctx, ropts)?)))
    }

    /// `cpu` or `gpu`.
    pub fn name(&self) -> &'static str {
        match self {
            Engine::Cpu { .. } => "cpu",
            Engine::Gpu(_) => "gpu",
        }
    }

    /// The GPU's accumulated per-pass timings; `None` on the CPU.
    pub fn timings(&self) -> Option<Timings> {
        match self {
            Engine::Cpu { .. } => None,
            Engine::Gpu(r) => Some(r.timings()),
        }
    }

    /// Renders `scene` seen with `raster` (usually `scene.raster`) with `params` and
    /// `textures` (sized like the output).
    pub fn render(
        &mut self,
        scene: &Scene,
        raster: &RasterParams,
        params: &Params,
        textures: &ProceduralTextures,
    ) -> Result<Rendered> {
        match self {
            Engine::Cpu { collect } => {
                let tex = Textures::<f32>::from_procedural(textures);
                let frame = reference::render::<f32>(scene.triangles(), raster, params, &tex);
                let output = rgb8(frame.output()).into_rgb8();
                let mut buffers = Vec::new();
                if *collect {
                    buffers.push(("geometry_color", Buffer::Rgb(frame.geometry)));
                    buffers.push(("normals", Buffer::Rgb(frame.gbuffer.normal.map(encode_normal))));
                    buffers.push(("depth", Buffer::Grey(frame.gbuffer.depth)));
                    if params.pigment_space == inkwash_math::params::PigmentSpace::Object {
                        buffers.push(("object_position", Buffer::Rgb(frame.gbuffer.object_position)));
                    }
                    buffers.extend(post_buffers(frame.post));
                }
                Ok(cpu_rendered(output, buffers))
            }
            Engine::Gpu(r) => {
                let frame = r
                    .render(scene.triangles(), raster, params, textures)
                    .context("GPU render")?;
                Ok(gpu_rendered(frame))
            }
        }
    }

    /// Applies the post passes to `input` (RGB in \[0,1\]).
    pub fn stylize(
        &mut self,
        input: &Image<[f32; 3]>,
        params: &Params,
        textures: &ProceduralTextures,
    ) -> Result<Rendered> {
        match self {
            Engine::Cpu { collect } => {
                let tex = Textures::<f32>::from_procedural(textures);
                let post = reference::post_process(input, &tex, params);
                let output = rgb8(&post.output).into_rgb8();
                let mut buffers = Vec::new();
                if *collect {
                    buffers.push(("input", Buffer::Rgb(input.clone())));
                    buffers.extend(post_buffers(post));
                }
                Ok(cpu_rendered(output, buffers))
            }
            Engine::Gpu(r) => {
                let frame = r.stylize(input, params, textures).context("GPU stylize")?;
                Ok(gpu_rendered(frame))
            }
        }
    }
}

/// The GPU frame's buffers under the stable dump names.
fn gpu_rendered(frame: GpuFrame) -> Rendered {
    let mut buffers = Vec::new();
    for (name, buf) in &frame.passes {
        let stable: &'static str = match inkwash_math::registry::dump_name(name) {
            Some(stable) => stable,
            None if inkwash_math::registry::UNDUMPED.contains(&name.as_str()) => continue,
            None => panic!(
                "GPU frame image {name:?} has no dump name: declare it in inkwash_math::registry \
                 (Pass::outputs, OTHER_OUTPUTS or UNDUMPED)"
            ),
        };
        let img = match stable {
            "normals" => Buffer::Rgb(buf.rgb().map(encode_normal)),
            "depth" => Buffer::Grey(buf.channel(0)),
            _ => Buffer::Rgb(buf.rgb()),
        };
        buffers.push((stable, img));
    }
    let output = image::DynamicImage::ImageRgba8(frame.output).into_rgb8();
    Rendered {
        output,
        buffers,
        backend: "gpu",
    }
}

/// The CPU backend's result.
fn cpu_rendered(output: image::RgbImage, buffers: Vec<(&'static str, Buffer)>) -> Rendered {
    Rendered {
        output,
        buffers,
        backend: "cpu",
    }
}

/// Renders `scene` on a one-off engine for `backend` (convenience for single images).
pub fn render_scene(
    scene: &Scene,
    params: &Params,
    textures: &ProceduralTextures,
    backend: Backend,
    collect_buffers: bool,
) -> Result<Rendered> {
    one_off(backend, collect_buffers)?.render(scene, &scene.raster, params, textures)
}

/// Stylizes `input` on a one-off engine for `backend`.
pub fn stylize_image(
    input: &Image<[f32; 3]>,
    params: &Params,
    textures: &ProceduralTextures,
    backend: Backend,
    collect_buffers: bool,
) -> Result<Rendered> {
    one_off(backend, collect_buffers)?.stylize(input, params, textures)
}

/// An engine for one image on `backend`.
fn one_off(backend: Backend, collect_buffers: bool) -> Result<Engine> {
    Engine::new(EngineOptions {
        backend,
        collect_buffers,
        ..EngineOptions::default()
    })
}

/// A view-space normal as a colour: `n·0.5 + 0.5` of the normalised normal (zero stays grey).
pub fn encode_normal(n: [f32; 3]) -> [f32; 3] {
    let n = inkwash_math::common::normalize_or(n, [0.0, 0.0, 0.0]);
    n.map(|v| v * 0.5 + 0.5)
}

/// Each post pass's image under its dump name, the last pass's being the clamped final
/// image ([`PostImages::get`]).
fn post_buffers(post: PostImages<f32>) -> Vec<(&'static str, Buffer)> {
    inkwash_math::registry::post_passes()
        .map(|p| {
            let dump = p.outputs[0].1;
            (dump, Buffer::Rgb(post.get(p.name).clone()))
        })
        .collect()
}
