//! Rendering a scene or stylizing an image on a backend, returning the final image and, on
//! request, every intermediate buffer under its stable name.

use anyhow::Result;
use inkwash_math::image::Image;
use inkwash_math::raster::{RasterParams, Triangles};
use inkwash_math::reference::{self, PostImages, Textures};
use inkwash_math::texture::ProceduralTextures;
use inkwash_math::Params;

use crate::cli::Backend;
use crate::output::{grey8, rgb8};

/// The result of a render: the final 8-bit image, and the intermediates when asked for.
pub struct Rendered {
    /// The final image, 8-bit RGB.
    pub output: image::RgbImage,
    /// `(name, image)` for every intermediate buffer, in pipeline order, when requested:
    /// `geometry_color`, `normals`, `depth` (render only), `wobble`, `edge`, `pigment`, `paper`.
    pub buffers: Vec<(&'static str, image::DynamicImage)>,
    /// The backend that ran, after `auto` was resolved.
    pub backend: &'static str,
}

/// A scene loaded and framed for an output size.
pub struct Scene {
    /// The mesh.
    pub mesh: inkwash_scene::Mesh,
    /// Camera matrices and raster settings.
    pub raster: RasterParams,
}

impl Scene {
    /// Loads `spec` (an OBJ path or a built-in name) and frames it for `width × height`.
    pub fn load(spec: &str, width: u32, height: u32) -> Result<Scene> {
        let mesh = inkwash_scene::load_scene(spec).map_err(anyhow::Error::new)?;
        let aspect = width as f32 / height as f32;
        let camera = inkwash_scene::framed_camera(&mesh, aspect);
        let raster = RasterParams {
            view: camera.view().as_dmat4(),
            proj: camera.proj(aspect).as_dmat4(),
            width,
            height,
            cull_back_faces: false,
        };
        Ok(Scene { mesh, raster })
    }

    /// The mesh as borrowed triangle arrays.
    pub fn triangles(&self) -> Triangles<'_> {
        Triangles {
            positions: &self.mesh.positions,
            normals: &self.mesh.normals,
            colors: &self.mesh.colors,
            indices: &self.mesh.indices,
        }
    }
}

/// Which renderer runs, after `--backend auto` is resolved.
enum Resolved {
    Cpu,
}

fn resolve_backend(b: Backend) -> Result<Resolved> {
    match b {
        Backend::Cpu => Ok(Resolved::Cpu),
        Backend::Auto => {
            eprintln!("notice: no GPU backend in this build; using the CPU reference renderer");
            Ok(Resolved::Cpu)
        }
        Backend::Gpu => anyhow::bail!("--backend gpu: this build has no GPU backend yet; use --backend cpu"),
    }
}

/// Renders `scene` with `params` and `textures` (sized like the output) on `backend`.
pub fn render_scene(
    scene: &Scene,
    params: &Params,
    textures: &ProceduralTextures,
    backend: Backend,
    collect_buffers: bool,
) -> Result<Rendered> {
    match resolve_backend(backend)? {
        Resolved::Cpu => {
            let tex = Textures::<f32>::from_procedural(textures);
            let frame = reference::render::<f32>(scene.triangles(), &scene.raster, params, &tex);
            let mut buffers = Vec::new();
            if collect_buffers {
                buffers.push(("geometry_color", rgb8(&frame.geometry)));
                buffers.push(("normals", rgb8(&frame.gbuffer.normal.map(encode_normal))));
                buffers.push(("depth", grey8(&frame.gbuffer.depth)));
                buffers.extend(post_buffers(&frame.post));
            }
            Ok(Rendered { output: rgb8(frame.output()).into_rgb8(), buffers, backend: "cpu" })
        }
    }
}

/// Applies the post passes to `input` (RGB in [0,1]) on `backend`.
pub fn stylize_image(
    input: &Image<[f32; 3]>,
    params: &Params,
    textures: &ProceduralTextures,
    backend: Backend,
    collect_buffers: bool,
) -> Result<Rendered> {
    match resolve_backend(backend)? {
        Resolved::Cpu => {
            let tex = Textures::<f32>::from_procedural(textures);
            let post = reference::post_process(input, &tex, params);
            let mut buffers = Vec::new();
            if collect_buffers {
                buffers.push(("input", rgb8(input)));
                buffers.extend(post_buffers(&post));
            }
            Ok(Rendered { output: rgb8(&post.paper).into_rgb8(), buffers, backend: "cpu" })
        }
    }
}

/// A view-space normal as a colour: `n·0.5 + 0.5` of the normalised normal (zero stays grey).
pub fn encode_normal(n: [f32; 3]) -> [f32; 3] {
    let n = inkwash_math::common::normalize_or(n, [0.0, 0.0, 0.0]);
    n.map(|v| v * 0.5 + 0.5)
}

fn post_buffers(post: &PostImages<f32>) -> Vec<(&'static str, image::DynamicImage)> {
    vec![
        ("wobble", rgb8(&post.wobble)),
        ("edge", rgb8(&post.edge)),
        ("pigment", rgb8(&post.pigment)),
        ("paper", rgb8(&post.paper)),
    ]
}
