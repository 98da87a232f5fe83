//! [`GpuRenderer`]: the high-level API the CLI and the viewer call.

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::format::{EdgeNeighbours, FusedKernel, IntermediateFormat, Variant};
use crate::graph::{
    key_of, painted_tiles, DepthSource, FrameBuilder, FrameGraph, FrameReport, GraphCounters, Handle, MaterialRun,
};
use crate::passes::{self, copy, fused, geometry, pigment, Pipelines, Target};
use crate::readback::{self, PassBuffer, Pending};
use crate::resources::{FingerprintMemo, GpuImage, TextureCache};
use crate::timing::{CopyFloors, Recorder, RendererPhases, TimingAccumulator, Timings};
use inkwash_math::geometry::ShadeParams;
use inkwash_math::image::Image;
use inkwash_math::params::{Params, PigmentSpace};
use inkwash_math::post::PostParams;
use inkwash_math::raster::{RasterParams, TileMask, Triangles};
use inkwash_math::texture::ProceduralTextures;
use std::sync::Arc;
use std::time::Instant;
use wgpu::util::DeviceExt;

mod build;
mod frame;
use frame::FrameIn;
mod single;

/// Options fixed for a renderer's lifetime.
///
/// See also: [`GpuRenderer::new`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderOptions {
    /// Multipass (default) or fused post chain.
    pub variant: Variant,
    /// Format of the intermediate images (default `Rgba32Float`).
    pub intermediate_format: IntermediateFormat,
    /// Read back every intermediate into [`GpuFrame::passes`] (and write the geometry
    /// pass's G-buffer where the device can, see [`GpuRenderer::has_gbuffer`]). For
    /// `--dump-passes` and the verification tests. Default off.
    pub collect_passes: bool,
    /// Skip passes whose parameters make them the identity (default on). Off forces every
    /// pass to run (the output is identical; tests prove it).
    pub skip_identity: bool,
    /// Restrict post passes to the painted region (default on). Off runs them full-screen
    /// (the output is identical; tests prove it).
    pub painted_region: bool,
    /// Keep pass outputs between frames and rerun only the passes whose inputs or
    /// parameters changed (the viewer). Default off, so `--repeat N` times N full frames.
    pub reuse_outputs: bool,
    /// After each frame, time a plain full-screen copy at the same size and format (the
    /// copy floor of `--timings`). Default off.
    pub measure_copy_floor: bool,
    /// Which implementation runs [`Variant::Fused`] (default [`FusedKernel::Split`]). All
    /// give the same values.
    pub fused_kernel: FusedKernel,
    /// The edge measure (default [`EdgeNeighbours::Eight`], the design's; `Four` is an
    /// approximation with fewer loads, for the time-vs-error table).
    pub edge_neighbours: EdgeNeighbours,
    /// Read the 8-bit output back into [`GpuFrame::output`] (default on). Off (the viewer,
    /// which draws [`GpuFrame::output_texture`] directly): `output` is an empty 0×0 image and
    /// the painting stays on the GPU. Intermediates are still read back with
    /// [`RenderOptions::collect_passes`].
    pub read_back_output: bool,
    /// With [`RenderOptions::collect_passes`], also write and collect the view-space
    /// G-buffer where the device can (default on; see [`GpuRenderer::has_gbuffer`]). Off, the
    /// geometry pass draws as a frame that collects nothing does (`fs_color`, or `fs_object`
    /// with object-space pigment), so its colour can be checked on the default path itself.
    pub collect_gbuffer: bool,
    /// Store the depth copy split over two half floats ([`crate::passes::copy::DepthCopy::SplitF16`],
    /// written by the geometry pass's `fs_depth_split` draw) on any device, as the devices
    /// that cannot render to `R32Float` (GL) must: so that path is checked where the others
    /// are. Default off (the device decides). With [`RenderOptions::collect_passes`] the split
    /// image is collected as `geometry.depth_split`.
    pub split_depth: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            variant: Variant::Multipass,
            intermediate_format: IntermediateFormat::default(),
            collect_passes: false,
            skip_identity: true,
            painted_region: true,
            reuse_outputs: false,
            measure_copy_floor: false,
            fused_kernel: FusedKernel::Split,
            edge_neighbours: EdgeNeighbours::Eight,
            read_back_output: true,
            collect_gbuffer: true,
            split_depth: false,
        }
    }
}

/// A rendered frame.
#[derive(Clone, Debug)]
pub struct GpuFrame {
    /// The final image (clamped, rounded to 8 bits), row 0 at the top, alpha 255. Empty (0×0)
    /// when [`RenderOptions::read_back_output`] is off.
    pub output: image::RgbaImage,
    /// The same image on the GPU: an `Rgba8Unorm` texture (`TEXTURE_BINDING | COPY_SRC`),
    /// the renderer's output target, valid until its next frame. The viewer draws it without a
    /// readback; `inkwash_gpu::readback::read_rgba8_texture` reads it back.
    pub output_texture: wgpu::Texture,
    /// With [`RenderOptions::collect_passes`]: every intermediate, in pipeline order:
    /// `geometry` (colour; `input` for stylize), `geometry.normal` (w = coverage),
    /// `geometry.position` (w = depth), `geometry.depth` (the depth buffer, in r; these three
    /// only where [`GpuRenderer::has_gbuffer`] and this frame wrote them), `geometry.object`
    /// (object-space pigment), `geometry.control` (a directed material), `geometry.uv` (uv,
    /// texture index or −1, w = coverage; with the G-buffer, when the mesh has a paint
    /// texture), `geometry.depth_split` (the depth split over two half floats, r + g, where
    /// the geometry draws it: GL, or [`RenderOptions::split_depth`]), then
    /// `wobble`, `edge`, `pigment`, `paper` (multipass; a skipped pass's image is its input's,
    /// as in `reference::PostImages`) or `fused`. Empty otherwise.
    pub passes: Vec<(String, PassBuffer)>,
    /// Passes skipped as the identity this frame.
    pub skipped: Vec<&'static str>,
    /// What ran, was skipped or reused, and the painted region.
    pub report: FrameReport,
}

impl GpuFrame {
    /// The collected intermediate named `name`, if any.
    pub fn pass(&self, name: &str) -> Option<&PassBuffer> {
        self.passes.iter().find(|(n, _)| n == name).map(|(_, b)| b)
    }
}

/// One post pass, for [`GpuRenderer::run_pass`]: a post pass of the registry, or the fused
/// kernel. Equal when the names are.
#[derive(Clone, Copy, Debug)]
pub enum PostPass {
    /// `shaders/<pass>.wgsl` of a registered post pass.
    Step(&'static inkwash_math::registry::Pass),
    /// `fused.wgsl`: the fused kernel's passes, with the identity skips of the parameters.
    Fused,
}

impl PartialEq for PostPass {
    fn eq(&self, other: &Self) -> bool {
        self.name() == other.name()
    }
}

impl Eq for PostPass {}

impl std::hash::Hash for PostPass {
    fn hash<H: std::hash::Hasher>(&self, h: &mut H) {
        self.name().hash(h);
    }
}

impl PostPass {
    /// Every post pass of the registry, then the fused kernel.
    pub fn all() -> Vec<PostPass> {
        inkwash_math::registry::post_passes()
            .map(PostPass::Step)
            .chain([PostPass::Fused])
            .collect()
    }

    /// The post pass (or `fused`) called `name`.
    pub fn named(name: &str) -> Option<PostPass> {
        PostPass::all().into_iter().find(|p| p.name() == name)
    }

    /// Its name (= its shader file's stem).
    pub fn name(self) -> &'static str {
        self.registered().map_or("fused", |p| p.name)
    }

    /// Its declaration in the pass registry (`None` for the fused chain, which is a kernel
    /// of the whole chain, not a pass).
    pub fn registered(self) -> Option<&'static inkwash_math::registry::Pass> {
        match self {
            PostPass::Step(p) => Some(p),
            PostPass::Fused => None,
        }
    }
}

struct UploadedMesh {
    id: u64,
    mesh: geometry::GpuMesh,
}

/// The GPU renderer: owns the pipelines, the uploaded mesh and textures, the frame graph's
/// images and cached pass outputs, and the accumulated timings.
///
/// See also: [`crate::graph`] (skipping and reuse), `shaders/` (the passes).
pub struct GpuRenderer {
    ctx: GpuContext,
    opts: RenderOptions,
    pipes: Pipelines,
    graph: FrameGraph,
    rec: Recorder,
    textures: TextureCache,
    mesh: Option<UploadedMesh>,
    mesh_memos: [FingerprintMemo; 7],
    /// One per paint texture of the last mesh, for its id.
    texture_memos: Vec<FingerprintMemo>,
    input_memo: FingerprintMemo,
    /// The tiles the last mesh can cover, under the geometry key it was binned for.
    covered: Option<(u64, Arc<TileMask>)>,
    geo_ubo: wgpu::Buffer,
    post_ubo: wgpu::Buffer,
    object_ubo: wgpu::Buffer,
    region_ubo: wgpu::Buffer,
    /// Per directed material slot (index `s - 1`): its post uniforms and its
    /// [`passes::material::SlotUniforms`], created when first wanted.
    material_ubos: Vec<(wgpu::Buffer, wgpu::Buffer)>,
    /// `Variant::Fused` runs as the compute shader.
    fused_compute: bool,
    /// `Variant::Fused` runs as the split kernel, with the wobbled image in this format.
    fused_split: Option<IntermediateFormat>,
    timings: TimingAccumulator,
    mesh_uploads: u64,
    /// The copy floors' targets: `Rgba8Unorm`, then the intermediate format.
    scratch: [Option<GpuImage>; 2],
    /// Where the host time went (`--timings`' `phases`), less the pipelines, which
    /// [`Pipelines::created_ms`] counts.
    host: RendererPhases,
    gbuffer: bool,
    /// The device can render the G-buffer beside the colour target (and, `gbuffer_object_fits`,
    /// beside the object-position target too, `fs_main_object`): the frames whose passes read the normals
    /// (`registry::needs_normals`) write it even when the passes are not collected.
    gbuffer_fits: bool,
    gbuffer_object_fits: bool,
    /// User passes, run after the post chain in this order.
    custom: Vec<crate::CustomPass>,
}

/// The cause of a frame's failure `symptom`: a lost device, else the error the frame's
/// out-of-memory or validation scope caught (out-of-memory first; popped in stack order), else
/// `symptom` itself.
fn frame_error(
    ctx: &GpuContext,
    oom: wgpu::ErrorScopeGuard,
    validation: wgpu::ErrorScopeGuard,
    symptom: GpuError,
) -> GpuError {
    let oom = pollster::block_on(oom.pop());
    let validation = pollster::block_on(validation.pop());
    if let Some(why) = ctx.lost() {
        return GpuError::Device(format!("the GPU device was lost: {why}"));
    }
    match oom.or(validation) {
        Some(e) => GpuError::Device(format!("{e}").replace('\n', " ")),
        None => symptom,
    }
}

/// True when the device can render the geometry G-buffer next to a colour target of
/// `format`: two `Rgba32Float` targets, within the colour-attachment bytes per sample.
fn gbuffer_supported(ctx: &GpuContext, format: IntermediateFormat, extra: u32) -> bool {
    let need = format.bytes_per_texel() + 32 + extra;
    let have = ctx.device.limits().max_color_attachment_bytes_per_sample;
    need <= have && ctx.supports_format(IntermediateFormat::Rgba32Float)
}

/// True when the device can run the compute passes writing intermediates of `format`:
/// compute shaders, write-only storage textures of the format, 8×8 workgroups.
pub fn compute_supported(ctx: &GpuContext, format: IntermediateFormat) -> bool {
    let flags = ctx.adapter.get_downlevel_capabilities().flags;
    let usages = ctx.adapter.get_texture_format_features(format.wgpu()).allowed_usages;
    let l = ctx.device.limits();
    flags.contains(wgpu::DownlevelFlags::COMPUTE_SHADERS)
        && usages.contains(wgpu::TextureUsages::STORAGE_BINDING)
        && l.max_storage_textures_per_shader_stage >= 1
        && l.max_compute_invocations_per_workgroup >= 64
        && l.max_compute_workgroup_size_x >= 8
        && l.max_compute_workgroup_size_y >= 8
}

impl GpuRenderer {
    /// A renderer on `ctx` with `opts`. Validates (with naga) and compiles the pipelines the
    /// options need.
    ///
    /// # Errors
    /// - [`GpuError::Unsupported`] if the intermediate format cannot be rendered to.
    /// - [`GpuError::Shader`] if a shader fails to validate (a rendered naga diagnostic).
    pub fn new(ctx: &GpuContext, opts: RenderOptions) -> Result<Self, GpuError> {
        Self::build(ctx, opts, None)
    }

    /// Like [`GpuRenderer::new`], but the WGSL is read from `dir/*.wgsl` at run time instead
    /// of the copies embedded at build time: the viewer's shader hot reload and
    /// `cargo xtask mutate` use it. Every module is composed, validated with naga and
    /// compiled here, so a broken file is reported now, as a [`GpuError::Shader`] whose
    /// message is naga's rendered diagnostic (file, line, caret).
    ///
    /// # Errors
    /// As [`GpuRenderer::new`]; a file that cannot be read is a [`GpuError::Shader`] too.
    pub fn with_shader_dir(ctx: &GpuContext, opts: RenderOptions, dir: &std::path::Path) -> Result<Self, GpuError> {
        Self::build(ctx, opts, Some(dir.to_path_buf()))
    }

    /// The split fused kernel writes the final output itself (no fused intermediate is kept
    /// and no output pass runs): frames that neither collect intermediates nor reuse
    /// outputs, with an intermediate format whose rounding changes nothing there (rgba32float
    /// holds the value exactly; rgba8unorm rounds as the output does). Not rgba16float: its
    /// rounding mode is the driver's (lavapipe's is not round-to-nearest), so the output pass
    /// after the real intermediate stays.
    fn direct_output(&self) -> bool {
        self.opts.variant == Variant::Fused
            && self.fused_split.is_some()
            && !self.opts.collect_passes
            && !self.opts.reuse_outputs
            && self.opts.intermediate_format != IntermediateFormat::Rgba16Float
    }

    /// True when [`Variant::Fused`] runs as the compute shader on this renderer (see
    /// [`RenderOptions::fused_kernel`]).
    pub fn fused_runs_compute(&self) -> bool {
        self.fused_compute
    }

    /// True when [`RenderOptions::collect_passes`] also collects the geometry G-buffer
    /// (`geometry.normal`, `geometry.position`, `geometry.depth`): the device must render two
    /// `Rgba32Float` targets beside the colour (Vulkan, Metal, DX12 do; GL does not).
    pub fn has_gbuffer(&self) -> bool {
        self.gbuffer
    }

    /// True when [`GpuRenderer::has_gbuffer`] holds for object-space frames too: the device
    /// fits the G-buffer beside the object-position target (`fs_main_object`). Where it does
    /// not, an object-space frame goes without the view-space G-buffer (`fs_object`).
    pub fn has_gbuffer_with_object(&self) -> bool {
        self.gbuffer && self.gbuffer_object_fits
    }

    /// Adds a user pass to the frame graph: it runs after the post chain (and after the
    /// passes added before it), before the final clamp; see [`crate::custom`]. While any is
    /// installed the post passes run over the whole image.
    ///
    /// # Errors
    /// [`GpuError::InvalidInput`] if `pass` was compiled for another intermediate format.
    pub fn add_pass(&mut self, pass: crate::CustomPass) -> Result<(), GpuError> {
        if pass.format != self.opts.intermediate_format.wgpu() {
            return Err(GpuError::InvalidInput(format!(
                "user pass {} was compiled for {:?}, this renderer renders {}",
                pass.name,
                pass.format,
                self.opts.intermediate_format.name()
            )));
        }
        self.custom.push(pass);
        Ok(())
    }

    /// Removes every user pass.
    pub fn clear_passes(&mut self) {
        self.custom.clear();
    }

    /// The options this renderer was created with.
    pub fn options(&self) -> &RenderOptions {
        &self.opts
    }

    /// The context it renders on.
    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    fn check_size(&self, width: u32, height: u32) -> Result<(), GpuError> {
        if width == 0 || height == 0 {
            return Err(GpuError::InvalidInput(format!(
                "cannot render an empty {width}×{height} image"
            )));
        }
        let max = self.ctx.max_texture_dimension();
        if width > max || height > max {
            return Err(GpuError::TooLarge { width, height, max });
        }
        Ok(())
    }

    fn mesh_id(&mut self, tris: &Triangles<'_>) -> u64 {
        let parts = [
            self.mesh_memos[0].get(bytemuck::cast_slice(tris.positions)),
            self.mesh_memos[1].get(bytemuck::cast_slice(tris.normals)),
            self.mesh_memos[2].get(bytemuck::cast_slice(tris.colors)),
            self.mesh_memos[3].get(bytemuck::cast_slice(tris.indices)),
            self.mesh_memos[4].get(tris.control),
            self.mesh_memos[5].get(bytemuck::cast_slice(tris.uvs)),
            self.mesh_memos[6].get(bytemuck::cast_slice(tris.texture)),
        ];
        self.texture_memos
            .resize_with(tris.textures.len(), FingerprintMemo::default);
        let textures: Vec<u64> = tris
            .textures
            .iter()
            .zip(&mut self.texture_memos)
            .map(|(t, memo)| {
                key_of(&[
                    memo.get(bytemuck::cast_slice(&t.texels)),
                    u64::from(t.width) << 32 | u64::from(t.height),
                    t.wrap[0] as u64,
                    t.wrap[1] as u64,
                    t.filter as u64,
                ])
            })
            .collect();
        key_of(&[key_of(&parts), key_of(&textures)])
    }

    /// Renders a frame: the geometry pass, the post chain, the output.
    ///
    /// The mesh is uploaded only when its contents change (compared by a fingerprint, so
    /// repeated calls with the same slices are cheap); the textures are uploaded once per
    /// content and cached. `raster.cull_back_faces` selects culling.
    ///
    /// # Errors
    /// [`GpuError::InvalidInput`] for an empty size or texture, or paint textures larger than
    /// the device binds, [`GpuError::TooLarge`] above the device's texture size,
    /// [`GpuError::Device`] if the device reports an error.
    pub fn render(
        &mut self,
        tris: Triangles<'_>,
        raster: &RasterParams,
        params: &Params,
        textures: &ProceduralTextures,
    ) -> Result<GpuFrame, GpuError> {
        self.render_with_materials(tris, raster, params, &[], textures)
    }

    /// [`GpuRenderer::render`] with art direction per material
    /// ([`inkwash_math::material`]): `materials[s - 1]` are the parameters of the faces whose
    /// control slot ([`Triangles::control`]) is `s`. The geometry pass then writes the
    /// control buffer (`r8uint`), and each post pass runs again for the slots that override
    /// what it reads, composed at their pixels. The fused kernel is left out of a frame in
    /// which a material overrides what it reads (the frame runs the multipass chain, whose
    /// output it is). With no slots this is `render`.
    ///
    /// See also: `inkwash_math::reference::render_with_materials`, the CPU twin.
    ///
    /// # Errors
    /// As [`GpuRenderer::render`]; [`GpuError::InvalidInput`] for more than
    /// [`inkwash_math::material::MAX_SLOTS`] materials.
    pub fn render_with_materials(
        &mut self,
        tris: Triangles<'_>,
        raster: &RasterParams,
        params: &Params,
        materials: &[Params],
        textures: &ProceduralTextures,
    ) -> Result<GpuFrame, GpuError> {
        if materials.len() > inkwash_math::material::MAX_SLOTS {
            return Err(GpuError::InvalidInput(format!(
                "{} directed materials; the control buffer carries at most {}",
                materials.len(),
                inkwash_math::material::MAX_SLOTS
            )));
        }
        let (w, h) = (raster.width, raster.height);
        self.check_size(w, h)?;
        let id = self.mesh_id(&tris);
        if self.mesh.as_ref().map(|m| m.id) != Some(id) {
            let limits = self.ctx.device.limits();
            let max = limits.max_storage_buffer_binding_size.min(limits.max_buffer_size);
            let need = geometry::paint_bytes(tris.textures);
            if need > max {
                return Err(GpuError::InvalidInput(format!(
                    "the paint textures take {} MiB; this device binds at most {} MiB in one buffer",
                    need.div_ceil(1 << 20),
                    max >> 20
                )));
            }
            let start = Instant::now();
            self.mesh = Some(UploadedMesh {
                id,
                mesh: geometry::GpuMesh::upload(&self.ctx.device, &tris),
            });
            self.host.upload_ms += start.elapsed().as_secs_f64() * 1e3;
            self.mesh_uploads += 1;
        }
        let shade = ShadeParams::<f32>::new(params);
        let uniforms = geometry::GeometryUniforms::new(raster, &shade);
        let object = params.pigment_space == PigmentSpace::Object;
        let object_key = if object {
            let frame = inkwash_math::reference::object_frame::<f32>(&tris, raster, params);
            let block = pigment::ObjectUniforms::new(&frame);
            self.ctx
                .queue
                .write_buffer(&self.object_ubo, 0, bytemuck::bytes_of(&block));
            crate::resources::fingerprint(bytemuck::bytes_of(&block))
        } else {
            0
        };
        self.ctx
            .queue
            .write_buffer(&self.geo_ubo, 0, bytemuck::bytes_of(&uniforms));
        let geo_key = key_of(&[
            id,
            crate::resources::fingerprint(bytemuck::bytes_of(&uniforms)),
            u64::from(raster.cull_back_faces),
            u64::from(w) << 32 | u64::from(h),
        ]);
        let mesh = self.mesh.take().expect("uploaded above");
        let covered = match &self.covered {
            Some((k, c)) if *k == geo_key => c.clone(),
            _ => {
                let start = Instant::now();
                let c = Arc::new(inkwash_math::raster::covered_tiles(
                    &tris,
                    raster.proj * raster.view,
                    w,
                    h,
                    inkwash_math::raster::TILE,
                ));
                self.host.upload_ms += start.elapsed().as_secs_f64() * 1e3;
                self.covered = Some((geo_key, c.clone()));
                c
            }
        };
        let cull = raster.cull_back_faces;
        // With the object target the G-buffer needs 16 more bytes per sample; where they do
        // not fit, the object-space frame goes without the view-space G-buffer. A pass that
        // reads the normals (the ink style's flying white) wants it too; where it does not
        // fit, that pass reads no stroke direction.
        let want = self.gbuffer
            || std::iter::once(params)
                .chain(materials)
                .any(inkwash_math::registry::needs_normals);
        let gbuffer = want && self.gbuffer_fits && (!object || self.gbuffer_object_fits);
        let frame_in = FrameIn {
            size: (w, h),
            params,
            materials,
            textures,
            covered,
            object: object.then_some(object_key),
        };
        let result = self.frame(frame_in, |fb| fb.geometry(&mesh.mesh, geo_key, cull, gbuffer, object));
        self.mesh = Some(mesh);
        result
    }

    /// Runs the post chain on an image (`inkwash stylize`): the image is uploaded bit-exactly
    /// as `Rgba32Float` and takes the geometry pass's place; the painted region is the whole
    /// image.
    ///
    /// # Errors
    /// As [`GpuRenderer::render`].
    pub fn stylize(
        &mut self,
        input: &Image<[f32; 3]>,
        params: &Params,
        textures: &ProceduralTextures,
    ) -> Result<GpuFrame, GpuError> {
        let (w, h) = (input.width, input.height);
        self.check_size(w, h)?;
        if input.data.len() != w as usize * h as usize {
            return Err(GpuError::InvalidInput(format!(
                "image data has {} texels, expected {w}×{h}",
                input.data.len()
            )));
        }
        let id = self.input_memo.get(bytemuck::cast_slice(&input.data));
        let queue = self.ctx.queue.clone();
        let frame_in = FrameIn {
            size: (w, h),
            params,
            materials: &[],
            textures,
            covered: Arc::new(TileMask::full(w, h, inkwash_math::raster::TILE)),
            object: None,
        };
        let upload = std::cell::Cell::new(0.0);
        let frame = self.frame(frame_in, |fb| {
            let start = Instant::now();
            let h = fb.input(&queue, input, id);
            upload.set(start.elapsed().as_secs_f64() * 1e3);
            Ok(h)
        });
        // The upload ran inside the frame: move its time from the frames to the uploads.
        self.host.frames_ms -= upload.get();
        self.host.upload_ms += upload.get();
        frame
    }

    /// Writes the post uniforms.
    fn write_post_uniforms(&self, post: &PostParams<f32>, enabled: u32) {
        self.ctx
            .queue
            .write_buffer(&self.post_ubo, 0, passes::PostUniforms::new(post, enabled).bytes());
    }

    /// Times the two copy floors of a frame, in one submission: a full-screen `textureLoad`
    /// copy of the 8-bit output `out` into a scratch `Rgba8Unorm` image (the fixed
    /// denominator, `copy_floor_median_ms`), then of `src` (the geometry's colour) into one of
    /// the intermediate format (`copy_floor_format_median_ms`). Returns their ms in that order.
    fn copy_floors(&mut self, out: &GpuImage, src: Handle) -> Result<CopyFloors, GpuError> {
        let srcimg = self.graph.image(src);
        let fmt = self.graph.format();
        let (w, h) = (srcimg.width, srcimg.height);
        let device = self.ctx.device.clone();
        let scratch = |slot: &mut Option<GpuImage>, format: wgpu::TextureFormat| match slot {
            Some(s) if s.width == w && s.height == h && s.format == format => s.clone(),
            _ => {
                let s = GpuImage::target(&device, "copy floor", w, h, format);
                *slot = Some(s.clone());
                s
            }
        };
        let unorm = scratch(&mut self.scratch[0], wgpu::TextureFormat::Rgba8Unorm);
        let intermediate = scratch(&mut self.scratch[1], fmt);
        let full = [[0, 0, w, h]];
        self.rec.begin();
        let pipes = &mut self.pipes;
        let start = Instant::now();
        for (name, from, to) in [("copy", out, &unorm), ("copy.format", &srcimg, &intermediate)] {
            self.rec.pass(name, |enc, ts| {
                let t = Target::of(to, wgpu::LoadOp::Load, &full, ts);
                copy::encode_copy(enc, pipes, &from.view, t)
            })?;
        }
        let m = self.rec.finish()?;
        let wall = start.elapsed().as_secs_f64() * 1e3;
        let of = |name: &str| m.durations.iter().find(|d| d.0 == name).map(|d| d.1);
        Ok(CopyFloors {
            unorm8_ms: of("copy").unwrap_or(wall),
            format_ms: of("copy.format").unwrap_or(wall),
            wall_ms: wall,
        })
    }

    /// Timings accumulated over the frames since creation or [`GpuRenderer::reset_timings`],
    /// in the `--timings` schema.
    pub fn timings(&self) -> Timings {
        self.timings.report(
            self.ctx.adapter_report(),
            self.opts.variant.name(),
            self.opts.intermediate_format,
            self.rec.timer_name(),
        )
    }

    /// Where the host time went since this renderer was created, in ms: the renderer's share
    /// of `--timings`' `phases`. Never reset.
    pub fn phases(&self) -> RendererPhases {
        RendererPhases {
            pipelines_ms: self.pipes.created_ms(),
            ..self.host
        }
    }

    /// Forgets the accumulated timings (e.g. after warm-up frames).
    pub fn reset_timings(&mut self) {
        self.timings = TimingAccumulator::default();
    }

    /// How often each pass ran, was skipped or reused.
    pub fn counters(&self) -> &GraphCounters {
        &self.graph.counters
    }

    /// Resets the counters.
    pub fn reset_counters(&mut self) {
        self.graph.counters = GraphCounters::default();
    }

    /// Forgets every cached pass output and fingerprint, so the next frame re-uploads the
    /// mesh and reruns every pass (for callers that modify slices in place).
    pub fn invalidate(&mut self) {
        self.graph.invalidate();
        self.mesh = None;
        for m in &mut self.mesh_memos {
            m.clear();
        }
        self.texture_memos.clear();
        self.input_memo.clear();
        self.textures.clear_memos();
    }

    /// Mesh uploads so far (a repeated `render` of the same mesh does not upload).
    pub fn mesh_uploads(&self) -> u64 {
        self.mesh_uploads
    }

    /// Effect-texture uploads so far (each (kind, size, content) is uploaded once).
    pub fn texture_uploads(&self) -> u64 {
        self.textures.uploads
    }
}
