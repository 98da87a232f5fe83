//! Rendering a scene or stylizing an image on a backend, returning the final image and, on
//! request, every intermediate buffer under its stable name.
//!
//! An [`Engine`] is created once and renders many frames (`--repeat`, turntables, batches,
//! goldens), so the GPU pipelines, the uploaded mesh and the textures are reused.

use anyhow::{Context, Result};
use inkwash_gpu::{
    GpuContext, GpuError, GpuFrame, GpuRenderer, IntermediateFormat, RenderOptions, RendererPhases, Timings, Variant,
};
use inkwash_math::image::Image;
use inkwash_math::params::Preset;
use inkwash_math::raster::{RasterParams, Triangles};
use inkwash_math::reference::{self, PostImages, Textures};
use inkwash_math::texture::ProceduralTextures;
use inkwash_math::Params;
use std::collections::BTreeMap;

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
    /// The material control slot of each vertex (empty: no material is directed), set by
    /// [`Scene::direct`]: slot `s ≥ 1` for the vertices of `directions[s - 1]`'s material.
    pub control: Vec<u8>,
    /// The directed materials, by slot: each material's name and its preset table.
    pub directions: Directions,
}

impl Scene {
    /// Loads `spec` (an OBJ path or a built-in name) and frames it for `width × height`.
    pub fn load(spec: &str, width: u32, height: u32) -> Result<Scene> {
        Scene::load_with(spec, &inkwash_scene::GltfOptions::default(), width, height)
    }

    /// [`Scene::load`] with the options of a glTF file (`--gltf-scene`). The materials are
    /// directed by the file's own tables (a glTF material's `extras.inkwash`), until
    /// [`Scene::direct`] adds a preset's.
    ///
    /// # Errors
    /// The file cannot be loaded, or its material tables are not valid tables (naming the
    /// file and the material).
    pub fn load_with(spec: &str, gltf: &inkwash_scene::GltfOptions, width: u32, height: u32) -> Result<Scene> {
        let mesh = inkwash_scene::load_scene_with(spec, gltf).map_err(anyhow::Error::new)?;
        let aspect = width as f32 / height as f32;
        let camera = inkwash_scene::framed_camera(&mesh, aspect);
        let mut scene = Scene::with_camera(mesh, camera, width, height);
        scene.direct(&BTreeMap::new()).with_context(|| spec.to_string())?;
        Ok(scene)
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
        Scene {
            mesh,
            camera,
            raster,
            control: Vec::new(),
            directions: Vec::new(),
        }
    }

    /// Looks through the scene file's camera `choice` (its index, else its name; see
    /// [`inkwash_scene::Mesh::cameras`]) instead of the framed one: the camera's view, and its
    /// projection with its vertical extent kept and the horizontal one following the output's
    /// aspect ratio (so an output wider than the camera's aspect shows more at the sides, a
    /// narrower one crops them).
    ///
    /// # Errors
    /// The file has no such camera (the cameras it has are listed).
    pub fn look_through(&mut self, choice: &str) -> Result<()> {
        let cam = find_camera(&self.mesh.cameras, choice)?;
        let aspect = f64::from(self.raster.width) / f64::from(self.raster.height);
        self.raster.view = cam.world.inverse();
        self.raster.proj = match cam.projection {
            inkwash_scene::Projection::Perspective { yfov, znear, zfar } => match zfar {
                Some(far) => glam::DMat4::perspective_rh(yfov, aspect, znear, far),
                None => glam::DMat4::perspective_infinite_rh(yfov, aspect, znear),
            },
            inkwash_scene::Projection::Orthographic { ymag, znear, zfar } => {
                glam::DMat4::orthographic_rh(-ymag * aspect, ymag * aspect, -ymag, ymag, znear, zfar)
            }
        };
        Ok(())
    }

    /// Directs the scene's materials with a preset's `[material."NAME"]` tables
    /// ([`inkwash_math::material`]) over the file's own ([`file_tables`]): each material of
    /// the mesh that has a table gets a slot, in the mesh's order of materials, and its
    /// vertices that slot in [`Scene::control`]. Replaces any earlier direction.
    ///
    /// # Errors
    /// A table naming a material the mesh does not have (with the closest name), or more
    /// than [`inkwash_math::material::MAX_SLOTS`] directed materials.
    pub fn direct(&mut self, tables: &BTreeMap<String, Preset>) -> Result<()> {
        let (control, directions) = direct_mesh(&self.mesh, tables)?;
        self.control = control;
        self.directions = directions;
        Ok(())
    }

    /// The parameters of each directed material at the frame's `params`: `params` with its
    /// table applied (slot `s` is element `s - 1`); empty when nothing is directed.
    pub fn material_params(&self, params: &Params) -> Vec<Params> {
        material_params(&self.directions, params)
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
        self.mesh.triangles()
    }
}

/// The directed materials of a scene, by slot: each material's name and its preset table.
pub type Directions = Vec<(String, Preset)>;

/// The direction of `mesh`'s materials by `tables` ([`Scene::direct`]): the control slot of
/// each vertex (empty when no material is directed) and the directed materials by slot,
/// each with its table. Each material of the mesh that has a table gets a slot, in the
/// mesh's order of materials.
///
/// # Errors
/// A table naming a material the mesh does not have (with the closest name), or more than
/// [`inkwash_math::material::MAX_SLOTS`] directed materials.
pub fn direct_mesh(mesh: &inkwash_scene::Mesh, tables: &BTreeMap<String, Preset>) -> Result<(Vec<u8>, Directions)> {
    let mut combined = file_tables(mesh)?;
    crate::setup::merge_tables(&mut combined, tables);
    let tables = &combined;
    let materials = &mesh.materials;
    for name in tables.keys() {
        if !materials.contains(name) {
            if materials.is_empty() {
                anyhow::bail!(
                    "[material.{name:?}]: the scene has no materials (an OBJ names them with \
                     `usemtl`, from its `mtllib`)"
                );
            }
            let hint = crate::setup::closest(name, materials.iter().map(String::as_str))
                .map_or_else(String::new, |b| format!("; did you mean {b:?}?"));
            anyhow::bail!(
                "[material.{name:?}]: the scene has no material {name:?} (its materials: {}){hint}",
                materials.join(", ")
            );
        }
    }
    let directed: Vec<usize> = (0..materials.len())
        .filter(|&i| tables.contains_key(&materials[i]))
        .collect();
    if directed.len() > inkwash_math::material::MAX_SLOTS {
        anyhow::bail!(
            "{} materials have tables; at most {} can be directed in one scene",
            directed.len(),
            inkwash_math::material::MAX_SLOTS
        );
    }
    let mut slot_of = vec![0u8; materials.len()];
    for (s, &i) in directed.iter().enumerate() {
        slot_of[i] = s as u8 + 1;
    }
    let directions = directed
        .iter()
        .map(|&i| (materials[i].clone(), tables[&materials[i]].clone()))
        .collect();
    let control = if directed.is_empty() {
        Vec::new()
    } else {
        let slot = |m: u32| slot_of.get(m as usize).copied().unwrap_or(0);
        mesh.material.iter().map(|&m| slot(m)).collect()
    };
    Ok((control, directions))
}

/// The material tables a scene file gives its materials ([`inkwash_scene::Mesh::material_presets`],
/// a glTF material's `extras.inkwash`), by material name: the tables below a preset's
/// `[material."NAME"]` tables, checked as those are.
///
/// # Errors
/// A table that is not a preset table (unknown keys, wrong types) or that sets what a
/// material table may not ([`crate::setup::table_problem`]), naming the material.
pub fn file_tables(mesh: &inkwash_scene::Mesh) -> Result<BTreeMap<String, Preset>> {
    let mut tables = BTreeMap::new();
    for (name, json) in mesh.materials.iter().zip(&mesh.material_presets) {
        if json.is_empty() {
            continue;
        }
        let table: Preset =
            serde_json::from_str(json).map_err(|e| anyhow::anyhow!("material {name:?}: extras.inkwash: {e}"))?;
        if let Some(problem) = crate::setup::table_problem(&table) {
            anyhow::bail!("material {name:?}: extras.inkwash: {problem}");
        }
        tables.insert(name.clone(), table);
    }
    Ok(tables)
}

/// The parameters of each directed material (`directions`, by slot) at the frame's
/// `params`: `params` with the material's table applied.
pub fn material_params(directions: &[(String, Preset)], params: &Params) -> Vec<Params> {
    directions
        .iter()
        .map(|(_, table)| {
            let mut p = *params;
            table.apply(&mut p);
            p
        })
        .collect()
}

impl Scene {
    /// The mesh as borrowed triangle arrays, with its material control slots.
    pub fn directed_triangles(&self) -> Triangles<'_> {
        Triangles {
            control: &self.control,
            ..self.mesh.triangles()
        }
    }
}

/// The camera `choice` names among a scene file's `cams`: an index when it is a number,
/// else a name (`--camera NAME|INDEX`).
///
/// # Errors
/// No such camera, with the list of the file's cameras.
pub fn find_camera<'a>(cams: &'a [inkwash_scene::FileCamera], choice: &str) -> Result<&'a inkwash_scene::FileCamera> {
    let found = match choice.trim().parse::<usize>() {
        Ok(i) => cams.get(i),
        Err(_) => cams.iter().find(|c| c.name == choice),
    };
    found.ok_or_else(|| {
        let names: Vec<String> = cams
            .iter()
            .enumerate()
            .map(|(i, c)| format!("{i}: {}", c.name))
            .collect();
        anyhow::anyhow!(
            "--camera {choice}: no such camera ({})",
            if names.is_empty() {
                "the scene has no cameras".to_string()
            } else {
                format!("its cameras: {}", names.join(", "))
            }
        )
    })
}

/// How to build an [`Engine`].
#[derive(Clone, Copy, Debug)]
pub struct EngineOptions {
    /// `auto`, `gpu` or `cpu`.
    pub backend: Backend,
    /// GPU post-chain variant; `None`: [`default_variant`].
    pub variant: Option<Variant>,
    /// GPU intermediate format; `None`: rgba32float, or the most precise one the adapter
    /// renders to ([`IntermediateFormat::best_supported`]).
    pub intermediate_format: Option<IntermediateFormat>,
    /// Read back every intermediate buffer.
    pub collect_buffers: bool,
    /// Measure the copy floor after each GPU frame (for `--timings`).
    pub measure_copy_floor: bool,
}

impl Default for EngineOptions {
    fn default() -> Self {
        EngineOptions {
            backend: Backend::Auto,
            variant: None,
            intermediate_format: None,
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
        let intermediate_format = match opts.intermediate_format {
            Some(f) => f,
            None => IntermediateFormat::best_supported(&ctx).ok_or_else(|| {
                anyhow::anyhow!(
                    "--backend gpu: the GPU adapter {} renders to none of rgba8unorm, rgba16float, rgba32float",
                    ctx.adapter_report().name
                )
            })?,
        };
        let ropts = RenderOptions {
            variant: opts.variant.unwrap_or(default_variant(opts.collect_buffers)),
            intermediate_format,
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

    /// Where the GPU renderer's host time went so far (its share of `--timings`' `phases`);
    /// `None` on the CPU.
    pub fn phases(&self) -> Option<RendererPhases> {
        match self {
            Engine::Cpu { .. } => None,
            Engine::Gpu(r) => Some(r.phases()),
        }
    }

    /// Renders `scene` seen with `raster` (usually `scene.raster`) with `params` and
    /// `textures` (sized like the output), each directed material with its table over
    /// `params` ([`Scene::direct`]).
    pub fn render(
        &mut self,
        scene: &Scene,
        raster: &RasterParams,
        params: &Params,
        textures: &ProceduralTextures,
    ) -> Result<Rendered> {
        let materials = scene.material_params(params);
        match self {
            Engine::Cpu { collect } => {
                let tex = Textures::<f32>::from_procedural(textures);
                let tris = scene.directed_triangles();
                let frame = reference::render_with_materials::<f32>(tris, raster, params, &materials, &tex);
                let output = rgb8(frame.output()).into_rgb8();
                let mut buffers = Vec::new();
                if *collect {
                    buffers.push(("geometry_color", Buffer::Rgb(frame.geometry)));
                    buffers.push(("normals", Buffer::Rgb(frame.gbuffer.normal.map(encode_normal))));
                    buffers.push(("depth", Buffer::Grey(frame.gbuffer.depth)));
                    if params.pigment_space == inkwash_math::params::PigmentSpace::Object {
                        buffers.push(("object_position", Buffer::Rgb(frame.gbuffer.object_position)));
                    }
                    if !materials.is_empty() {
                        let control = frame.gbuffer.control.map(|s| f32::from(s) / 255.0);
                        buffers.push(("control", Buffer::Grey(control)));
                    }
                    buffers.extend(post_buffers(frame.post));
                }
                Ok(cpu_rendered(output, buffers))
            }
            Engine::Gpu(r) => {
                let frame = r
                    .render_with_materials(scene.directed_triangles(), raster, params, &materials, textures)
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
            // The depth again, as the passes read it: r + g.
            "depth_split" => Buffer::Grey(buf.rgb().map(|t| t[0] + t[1])),
            // The slot number as the grey byte.
            "control" => Buffer::Grey(buf.channel(0).map(|s| s / 255.0)),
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

/// The GPU post chain the command line runs without `--variant`: [`Variant::Fused`] (its
/// split kernel), the fastest combination within 1/255 of the f64 reference (0.50 LSB, as
/// multipass; see the README's Performance), which writes the 8-bit output directly. With
/// `collect_buffers` (`--dump-passes`), [`Variant::Multipass`], so every pass has its own
/// buffer.
pub fn default_variant(collect_buffers: bool) -> Variant {
    if collect_buffers {
        Variant::Multipass
    } else {
        Variant::Fused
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
