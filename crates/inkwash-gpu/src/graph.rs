//! The frame graph: each pass is a function of its input [`Handle`]s and parameters that
//! returns its output handle (kajiya's style).
//!
//! Skipping is part of the design:
//!
//! 1. **Identity passes** are a plain `if` that returns the input handle (wobble `D = 0`,
//!    edge density 1, both β = 0, paper strength 0), exactly as
//!    `inkwash_math::reference::post_process` does.
//! 2. **The painted region.** Post passes draw only inside the scissor rectangle of the
//!    geometry's projected bounds, grown by the wobble reach plus 2 texels (see
//!    [`painted_region`]). Every intermediate is cleared to white outside it, which is what
//!    the passes compute there (white is a fixed point of wobble, edge and pigment). Only
//!    paper lighting changes white: the final output outside the region is copied from a
//!    cached *blank paper* image, the paper and output passes run once over a white image,
//!    so it equals the full-screen result exactly, by construction.
//! 3. **Dependency tracking.** Each pass output is keyed by a hash of its input handles'
//!    versions and of exactly the parameters it reads (see [`PASS_DEPENDENCIES`]); with
//!    reuse enabled, a pass whose key is unchanged keeps its cached output, so changing
//!    one parameter reruns only the passes downstream of it. [`GraphCounters`] counts what
//!    ran, was skipped and was reused.

use crate::error::GpuError;
use crate::passes::{
    self, copy, fused, paper, pigment, wobble, ComputeTarget, Pipelines, Rect, RegionUniforms, Target, WHITE,
};
use crate::resources::{GpuImage, GpuTextures};
use crate::timing::Recorder;
use inkwash_math::post::PostParams;
use inkwash_math::registry::{self, Pass};
use std::collections::{BTreeMap, HashMap};
use std::hash::{Hash, Hasher};

/// Which parameters each pass reads (besides its input images), the contract of the
/// dependency tracking: each pass's [`inkwash_math::registry::Pass::reads`]. `camera`,
/// `mesh` and `size` are the geometry's non-`Params` inputs.
pub const PASS_DEPENDENCIES: [(&str, &[&str]); inkwash_math::registry::PASSES.len()] = {
    use inkwash_math::registry::PASSES;
    let mut deps: [(&str, &[&str]); PASSES.len()] = [("", &[]); PASSES.len()];
    let mut i = 0;
    while i < PASSES.len() {
        deps[i] = (PASSES[i].name, PASSES[i].reads);
        i += 1;
    }
    deps
};

/// A pass output: which image slot holds it and the version written there.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Handle {
    pub(crate) slot: Slot,
    pub(crate) version: u64,
}

/// The graph's image slots, one per pass output.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) enum Slot {
    Geometry,
    Input,
    /// The output of the post pass of this index in [`inkwash_math::registry::PASSES`].
    Post(usize),
    Fused,
    /// User passes ([`crate::CustomPass`]), alternating between two images.
    Custom0,
    Custom1,
}

/// How often each pass ran, was skipped (identity) or reused (unchanged inputs), since the
/// renderer was created or the counters were reset.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct GraphCounters {
    /// Runs per pass name (`geometry`, `wobble`, …, `fused`, `output`, `blank_paper`).
    pub runs: BTreeMap<&'static str, u64>,
    /// Identity skips per pass name.
    pub skipped: BTreeMap<&'static str, u64>,
    /// Cache reuses per pass name.
    pub reused: BTreeMap<&'static str, u64>,
}

impl GraphCounters {
    /// Runs of `pass`.
    pub fn runs(&self, pass: &str) -> u64 {
        self.runs.get(pass).copied().unwrap_or(0)
    }
    /// Identity skips of `pass`.
    pub fn skipped(&self, pass: &str) -> u64 {
        self.skipped.get(pass).copied().unwrap_or(0)
    }
    /// Reuses of `pass`.
    pub fn reused(&self, pass: &str) -> u64 {
        self.reused.get(pass).copied().unwrap_or(0)
    }
}

/// What happened to each pass in one frame.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FrameReport {
    /// Passes that ran, in order.
    pub ran: Vec<&'static str>,
    /// Passes skipped as the identity.
    pub skipped: Vec<&'static str>,
    /// Passes whose cached output was reused.
    pub reused: Vec<&'static str>,
    /// The painted region the post passes were restricted to (`[x0, y0, x1, y1]`), `None`
    /// when nothing is painted.
    pub region: Option<Rect>,
}

struct SlotState {
    image: GpuImage,
    key: Option<u64>,
    version: u64,
}

/// The graph's persistent state: the slot images and their cache keys, the blank paper,
/// the counters.
pub(crate) struct FrameGraph {
    size: (u32, u32),
    format: wgpu::TextureFormat,
    /// The slot images are also storage textures (compute passes write them).
    storage: bool,
    slots: HashMap<Slot, SlotState>,
    next_version: u64,
    /// The geometry pass's G-buffer targets (normal, position), created when first wanted.
    pub gbuffer: Option<(GpuImage, GpuImage)>,
    /// The geometry pass's depth buffer.
    pub depth: Option<GpuImage>,
    /// The geometry pass's object-space position target (`--pigment-space object`).
    pub object: Option<GpuImage>,
    /// A 1×1 placeholder bound as the pigment pass's object positions in screen space.
    placeholder: Option<GpuImage>,
    /// (key, blank paper in the intermediate format, blank paper as rgba8).
    blank: Option<(u64, GpuImage, GpuImage)>,
    white: Option<GpuImage>,
    /// The split fused kernel's wobbled image (internal, `rgba32float` where supported) and
    /// its intensities.
    split: Option<(GpuImage, GpuImage)>,
    /// The rgba8 output and the key it was produced with.
    pub output: Option<(GpuImage, Option<u64>)>,
    pub counters: GraphCounters,
}

/// Hashes the parts of a cache key.
pub(crate) fn key_of(parts: &[u64]) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    parts.hash(&mut h);
    h.finish()
}

/// The bits of an f32, for keys.
pub(crate) fn bits(x: f32) -> u64 {
    u64::from(x.to_bits())
}

impl FrameGraph {
    pub fn new(format: wgpu::TextureFormat, storage: bool) -> Self {
        FrameGraph {
            size: (0, 0),
            format,
            storage,
            slots: HashMap::new(),
            next_version: 1,
            gbuffer: None,
            depth: None,
            object: None,
            placeholder: None,
            blank: None,
            white: None,
            split: None,
            output: None,
            counters: GraphCounters::default(),
        }
    }

    /// Drops every image (and cached result) when the frame size changes.
    pub fn ensure_size(&mut self, width: u32, height: u32) {
        if self.size != (width, height) {
            self.size = (width, height);
            self.slots.clear();
            self.gbuffer = None;
            self.depth = None;
            self.object = None;
            self.blank = None;
            self.white = None;
            self.split = None;
            self.output = None;
        }
    }

    /// The split fused kernel's wobbled image (in `format`) and its intensities (each f32 in
    /// an Rgba8Unorm texel).
    pub fn split_images(&mut self, device: &wgpu::Device, format: wgpu::TextureFormat) -> (GpuImage, GpuImage) {
        let (w, h) = self.size;
        if self.split.as_ref().is_none_or(|(i, _)| i.format != format) {
            self.split = Some((
                GpuImage::target(device, "fused wobble", w, h, format),
                GpuImage::target(device, "fused intensity", w, h, wgpu::TextureFormat::Rgba8Unorm),
            ));
        }
        self.split.clone().expect("set above")
    }

    /// Forgets every cached result (the images are kept).
    pub fn invalidate(&mut self) {
        for s in self.slots.values_mut() {
            s.key = None;
        }
        self.blank = None;
        if let Some(o) = &mut self.output {
            o.1 = None;
        }
    }

    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// The image of slot `slot`, created on first use (`Input` is `Rgba32Float`, the others
    /// the intermediate format).
    pub fn slot_image(&mut self, device: &wgpu::Device, slot: Slot) -> GpuImage {
        let (w, h) = self.size;
        let (format, usage) = if slot == Slot::Input {
            (wgpu::TextureFormat::Rgba32Float, crate::resources::INPUT_USAGE)
        } else if self.storage {
            (self.format, crate::resources::STORAGE_TARGET_USAGE)
        } else {
            (self.format, crate::resources::TARGET_USAGE)
        };
        self.slots
            .entry(slot)
            .or_insert_with(|| SlotState {
                image: GpuImage::new(device, &format!("{slot:?}"), w, h, format, usage),
                key: None,
                version: 0,
            })
            .image
            .clone()
    }

    /// The image holding `h`'s contents.
    pub fn image(&self, h: Handle) -> GpuImage {
        self.slots[&h.slot].image.clone()
    }

    pub fn gbuffer_images(&mut self, device: &wgpu::Device) -> (GpuImage, GpuImage) {
        let (w, h) = self.size;
        self.gbuffer
            .get_or_insert_with(|| {
                (
                    GpuImage::target(device, "normal", w, h, passes::geometry::GBUFFER_FORMAT),
                    GpuImage::target(device, "position", w, h, passes::geometry::GBUFFER_FORMAT),
                )
            })
            .clone()
    }

    /// The object-space position target, created when first wanted.
    pub fn object_image(&mut self, device: &wgpu::Device) -> GpuImage {
        let (w, h) = self.size;
        self.object
            .get_or_insert_with(|| GpuImage::target(device, "object position", w, h, passes::geometry::GBUFFER_FORMAT))
            .clone()
    }

    /// The 1×1 placeholder for the pigment pass's object positions in screen space.
    pub fn placeholder_image(&mut self, device: &wgpu::Device) -> GpuImage {
        self.placeholder
            .get_or_insert_with(|| GpuImage::target(device, "placeholder", 1, 1, passes::geometry::GBUFFER_FORMAT))
            .clone()
    }

    pub fn depth_image(&mut self, device: &wgpu::Device) -> GpuImage {
        let (w, h) = self.size;
        self.depth
            .get_or_insert_with(|| {
                GpuImage::new(
                    device,
                    "depth",
                    w,
                    h,
                    passes::geometry::DEPTH_FORMAT,
                    wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                )
            })
            .clone()
    }

    pub fn output_image(&mut self, device: &wgpu::Device) -> GpuImage {
        let (w, h) = self.size;
        self.output
            .get_or_insert_with(|| {
                (
                    GpuImage::target(device, "output", w, h, wgpu::TextureFormat::Rgba8Unorm),
                    None,
                )
            })
            .0
            .clone()
    }

    /// A cached result for `slot` under `key`, if reuse is on and it matches.
    pub fn cached(&self, slot: Slot, key: u64) -> Option<Handle> {
        let s = self.slots.get(&slot)?;
        (s.key == Some(key)).then_some(Handle {
            slot,
            version: s.version,
        })
    }

    /// Marks `slot` as holding a new result under `key`.
    pub fn commit(&mut self, slot: Slot, key: u64) -> Handle {
        let version = self.next_version;
        self.next_version += 1;
        let s = self.slots.get_mut(&slot).expect("slot allocated before commit");
        s.key = Some(key);
        s.version = version;
        Handle { slot, version }
    }
}

/// The painted region: `bounds` (the geometry's projected bounds) grown by the wobble reach
/// `|D|·max(W, H)` rounded up, plus 2 texels, clamped to the image; the full image when
/// `bounds` is the full image.
///
/// Why it is enough: outside the bounds the geometry colour is pure white. A wobbled pixel
/// reads the bilinear taps `floor(q − ½ + o·size)` and `+1`, at most `reach` + 1 texels
/// away; the edge pass reads 1 more texel around; pigment and paper are per pixel. So a
/// pixel outside the grown region is white after wobble, edge and pigment (white is their
/// fixed point), and after paper it is the blank paper.
pub fn painted_region(bounds: Option<Rect>, wobble: f32, width: u32, height: u32) -> Option<Rect> {
    let [x0, y0, x1, y1] = bounds?;
    let reach = (f64::from(wobble.abs()) * f64::from(width.max(height))).ceil();
    let margin = if reach.is_finite() {
        (reach + 2.0).min(f64::from(u32::MAX / 4)) as u32
    } else {
        u32::MAX / 4
    };
    Some([
        x0.saturating_sub(margin),
        y0.saturating_sub(margin),
        (x1 + margin).min(width),
        (y1 + margin).min(height),
    ])
}

/// One frame being recorded: borrows the graph, the pipelines, the recorder and the
/// frame's inputs.
pub(crate) struct FrameBuilder<'a> {
    pub device: &'a wgpu::Device,
    pub graph: &'a mut FrameGraph,
    pub pipes: &'a mut Pipelines,
    pub rec: &'a mut Recorder,
    pub tex: &'a GpuTextures,
    pub post_ubo: &'a wgpu::Buffer,
    pub geo_ubo: &'a wgpu::Buffer,
    /// The pigment pass's object-space frame ([`pigment::ObjectUniforms`]).
    pub object_ubo: &'a wgpu::Buffer,
    /// The pigment pass runs in object space (`fs_object`) on the geometry's object
    /// positions; `object_key` fingerprints its frame uniform.
    pub object_space: bool,
    pub object_key: u64,
    /// The compute passes' region uniform ([`RegionUniforms`]).
    pub region_ubo: &'a wgpu::Buffer,
    pub queue: &'a wgpu::Queue,
    /// Run the fused chain as the compute shader.
    pub fused_compute: bool,
    /// Run the fused chain as the split kernel, the wobbled image in this format.
    pub fused_split: Option<wgpu::TextureFormat>,
    pub post: PostParams<f32>,
    /// The frame's parameters (`post` is their sanitised form).
    pub params: inkwash_math::Params,
    /// Where post passes draw; `None` = nothing painted.
    pub region: Option<Rect>,
    /// The region is the whole image (no clearing outside it needed).
    pub full: bool,
    pub skip_identity: bool,
    pub reuse: bool,
    /// Every intermediate must be valid over the whole image (for reading them back).
    pub whole_intermediates: bool,
    pub report: FrameReport,
}

impl FrameBuilder<'_> {
    fn skip(&mut self, name: &'static str) {
        *self.graph.counters.skipped.entry(name).or_default() += 1;
        self.report.skipped.push(name);
    }

    fn ran(&mut self, name: &'static str) {
        *self.graph.counters.runs.entry(name).or_default() += 1;
        self.report.ran.push(name);
    }

    fn reused(&mut self, name: &'static str) {
        *self.graph.counters.reused.entry(name).or_default() += 1;
        self.report.reused.push(name);
    }

    fn region_key(&self) -> u64 {
        match self.region {
            Some(r) => key_of(&r.map(u64::from)),
            None => 0,
        }
    }

    /// Load op of a pass whose result outside the region is white.
    fn white_outside(&self) -> wgpu::LoadOp<wgpu::Color> {
        if self.full {
            wgpu::LoadOp::Load // every texel is drawn
        } else {
            wgpu::LoadOp::Clear(WHITE)
        }
    }

    /// Looks up a cached result.
    fn lookup(&mut self, slot: Slot, name: &'static str, key: u64) -> Option<Handle> {
        if !self.reuse {
            return None;
        }
        let h = self.graph.cached(slot, key)?;
        self.reused(name);
        Some(h)
    }

    /// Runs the declared post step `pass` on `inputs` (the handles of its declared
    /// [`Pass::inputs`], in order): the identity skip (its first input's handle is its
    /// output), the cache key from its declared [`Pass::reads`], the cached output, or the
    /// pass recorded into its slot through its [`passes::step_encoder`]. Outside the painted
    /// region the output is white for a pass that keeps white, and otherwise what
    /// [`Self::paper_outside`] says.
    pub fn post_step(&mut self, index: usize, pass: &'static Pass, inputs: &[Handle]) -> Result<Handle, GpuError> {
        if self.skip_identity && (pass.is_identity)(&self.post) {
            self.skip(pass.name);
            return Ok(inputs[0]);
        }
        let slot = Slot::Post(index);
        let key = self.step_key(pass, inputs);
        if let Some(h) = self.lookup(slot, pass.name, key) {
            return Ok(h);
        }
        let srcs: Vec<GpuImage> = inputs.iter().map(|h| self.graph.image(*h)).collect();
        let dst = self.graph.slot_image(self.device, slot);
        let load = if pass.keeps_white {
            self.white_outside()
        } else {
            self.paper_outside(&dst)?
        };
        let object_img = match (self.object_space, self.graph.object.clone()) {
            (true, Some(o)) => o,
            _ => self.graph.placeholder_image(self.device),
        };
        let scissor = self.region;
        let views: Vec<&wgpu::TextureView> = srcs.iter().map(|i| &i.view).collect();
        let bindings = passes::StepBindings {
            inputs: &views,
            params: self.post_ubo,
            paper: &self.tex.paper.view,
            turbulence: &self.tex.turbulence.view,
            normals: &self.tex.normals.view,
            object: pigment::ObjectBinding {
                object_space: self.object_space,
                position: &object_img.view,
                frame: self.object_ubo,
            },
        };
        let encode = passes::step_encoder(pass.name);
        let pipes = &mut *self.pipes;
        self.rec.pass(pass.name, |enc, ts| {
            let t = Target::of(&dst, load, scissor, ts);
            encode(enc, pipes, &bindings, t)
        })?;
        self.ran(pass.name);
        Ok(self.graph.commit(slot, key))
    }

    /// The cache key of a post step: its name, its inputs' versions, the values of its
    /// declared reads and the region (and, for a pass that does not keep white, whether the
    /// intermediates are whole).
    fn step_key(&self, pass: &Pass, inputs: &[Handle]) -> u64 {
        let mut parts: Vec<u64> = pass.name.bytes().map(u64::from).collect();
        parts.extend(inputs.iter().map(|h| h.version));
        let frame = registry::FrameWords {
            textures: self.tex.ids,
            object: (self.object_space, self.object_key),
            ..Default::default()
        };
        for read in pass.reads {
            let known = registry::dependency_words(read, &self.params, &self.post, &frame, &mut parts);
            debug_assert!(known, "{}: no value for {read}", pass.name);
        }
        parts.push(self.region_key());
        if !pass.keeps_white {
            // Its outside is the blank paper when the intermediates are whole, else left.
            parts.push(u64::from(self.whole_intermediates));
        }
        key_of(&parts)
    }

    fn paper_key(&self) -> u64 {
        let p = self.post;
        key_of(&[
            bits(p.paper_strength),
            bits(p.paper_light[0]),
            bits(p.paper_light[1]),
            bits(p.paper_light[2]),
            bits(p.texture_scale),
            self.tex.ids[2],
        ])
    }

    /// The effects the fused chain applies: those not at their identity, or all four
    /// without `skip_identity`.
    fn fused_bits(&self) -> u32 {
        if self.skip_identity {
            passes::enabled_bits(&self.post)
        } else {
            inkwash_math::registry::all_enabled_bits()
        }
    }

    /// The split kernel's first pass ("fused.wobble"): the wobble once per pixel into an
    /// exact image and its intensities (white outside the region, as the wobble pass). With
    /// the wobble off, the input itself and no intensities (`fs_after_input` reads both).
    fn split_wobble(
        &mut self,
        src: GpuImage,
        format: wgpu::TextureFormat,
        bits_enabled: u32,
    ) -> Result<(GpuImage, Option<GpuImage>), GpuError> {
        if bits_enabled & passes::ENABLE_WOBBLE == 0 {
            return Ok((src, None));
        }
        let (wob, inten) = self.graph.split_images(self.device, format);
        let (pipes, ubo, pt) = (&mut *self.pipes, self.post_ubo, &self.tex.paper.view);
        let (full, scissor) = (self.full, self.region);
        self.rec.pass("fused.wobble", |enc, ts| {
            let c = (&wob.view, wob.format);
            wobble::encode_with_intensity(enc, pipes, ubo, &src.view, pt, c, &inten.view, full, scissor, ts)
        })?;
        Ok((wob, Some(inten)))
    }

    /// The fused post chain (wobble, edge, pigment, paper in one pass, with the same skips).
    /// Skipped entirely when all four are the identity.
    pub fn fused(&mut self, input: Handle) -> Result<Handle, GpuError> {
        let p = self.post;
        let bits_enabled = self.fused_bits();
        if bits_enabled == 0 {
            self.skip("fused");
            return Ok(input);
        }
        let key = key_of(&[
            input.version,
            u64::from(bits_enabled),
            bits(p.wobble),
            u64::from(p.wobble_centred),
            bits(p.edge_threshold),
            bits(p.edge_density),
            bits(p.turbulence_beta),
            bits(p.dispersion_beta),
            self.paper_key(),
            self.tex.ids[0],
            self.tex.ids[1],
            self.region_key(),
            u64::from(self.whole_intermediates),
        ]);
        if let Some(h) = self.lookup(Slot::Fused, "fused", key) {
            return Ok(h);
        }
        let src = self.graph.image(input);
        let dst = self.graph.slot_image(self.device, Slot::Fused);
        let load = if bits_enabled & passes::ENABLE_PAPER != 0 {
            self.paper_outside(&dst)?
        } else {
            self.white_outside()
        };
        let (scissor, ubo) = (self.region, self.post_ubo);
        let (pt, tt, nt) = (&self.tex.paper.view, &self.tex.turbulence.view, &self.tex.normals.view);
        let pipes = &mut *self.pipes;
        if self.fused_compute {
            // A compute pass has no load op: the outside of the region is cleared (white)
            // or already holds what `paper_outside` put there.
            if let wgpu::LoadOp::Clear(c) = load {
                passes::clear(self.rec.encoder(), &dst.view, c);
            }
            let rect = scissor.unwrap_or([0, 0, 0, 0]);
            self.queue.write_buffer(
                self.region_ubo,
                0,
                bytemuck::bytes_of(&RegionUniforms {
                    origin: [rect[0], rect[1]],
                    end: [rect[2], rect[3]],
                }),
            );
            let region_ubo = self.region_ubo;
            self.rec.compute("fused", |enc, ts| {
                let t = ComputeTarget {
                    view: &dst.view,
                    format: dst.format,
                    rect,
                    region_ubo,
                    timestamps: ts,
                };
                fused::encode_compute(enc, pipes, ubo, &src.view, pt, tt, nt, t)
            })?;
        } else if let Some(split_format) = self.fused_split {
            // The split kernel: the wobble once per pixel into an exact f32 image and its
            // intensities (white outside the region, as the wobble pass), then fused.wgsl's
            // fs_after_wobble on them. Timed as "fused.wobble" and "fused".
            self.split_fused(src, &dst, load, split_format, bits_enabled, false)?;
        } else {
            self.rec.pass("fused", |enc, ts| {
                let t = Target::of(&dst, load, scissor, ts);
                fused::encode(enc, pipes, "fs_main", ubo, &src.view, pt, tt, nt, None, t)
            })?;
        }
        self.ran("fused");
        Ok(self.graph.commit(Slot::Fused, key))
    }

    /// The split fused kernel writing the final output directly (no fused intermediate, no
    /// output pass): byte for byte what `fused` then `output` give (`finish_output` applies
    /// the output conversion's clamp), for frames that neither collect intermediates nor
    /// reuse outputs, with rgba8unorm or rgba32float intermediates (whose rounding is none,
    /// or the output's own; see the renderer's `direct_output`). `None` when the chain is all identity (the
    /// caller then runs the output pass on `input`).
    pub fn fused_to_output(&mut self, input: Handle) -> Result<Option<GpuImage>, GpuError> {
        let Some(split_format) = self.fused_split else {
            return Ok(None);
        };
        let bits_enabled = self.fused_bits();
        if bits_enabled == 0 {
            return Ok(None);
        }
        let out = self.graph.output_image(self.device);
        let load = self.output_load(&out, bits_enabled & passes::ENABLE_PAPER != 0)?;
        let src = self.graph.image(input);
        self.split_fused(src, &out, load, split_format, bits_enabled, true)?;
        self.ran("fused");
        if let Some(o) = &mut self.graph.output {
            o.1 = None;
        }
        Ok(Some(out))
    }

    /// The split fused kernel, the one copy of it: the wobble once per pixel
    /// ("fused.wobble", see [`Self::split_wobble`]), then `fused.wgsl`'s second pass on the
    /// wobbled image and its intensities into `dst` ("fused"). With `direct` the pass applies
    /// the output conversion's clamp itself (the `DIRECT_OUTPUT` override, for
    /// [`Self::fused_to_output`]).
    fn split_fused(
        &mut self,
        src: GpuImage,
        dst: &GpuImage,
        load: wgpu::LoadOp<wgpu::Color>,
        split_format: wgpu::TextureFormat,
        bits_enabled: u32,
        direct: bool,
    ) -> Result<(), GpuError> {
        let (src, inten) = self.split_wobble(src, split_format, bits_enabled)?;
        let (scissor, ubo) = (self.region, self.post_ubo);
        let (pt, tt, nt) = (&self.tex.paper.view, &self.tex.turbulence.view, &self.tex.normals.view);
        let pipes = &mut *self.pipes;
        let entry = split_entry(bits_enabled);
        pipes.set_direct_output(direct);
        let r = self.rec.pass("fused", |enc, ts| {
            let t = Target::of(dst, load, scissor, ts);
            let iv = inten.as_ref().map(|i| &i.view);
            fused::encode(enc, pipes, entry, ubo, &src.view, pt, tt, nt, iv, t)
        });
        pipes.set_direct_output(false);
        r
    }

    /// How the 8-bit output starts outside the region: drawn everywhere (the region is the
    /// whole image), the blank paper copied in when paper lighting ran, or white.
    fn output_load(&mut self, out: &GpuImage, paper_lit: bool) -> Result<wgpu::LoadOp<wgpu::Color>, GpuError> {
        Ok(if self.full {
            wgpu::LoadOp::Load
        } else if paper_lit {
            let (_, blank) = self.blank_paper()?;
            out.copy_from(self.rec.encoder(), &blank);
            wgpu::LoadOp::Load
        } else {
            wgpu::LoadOp::Clear(WHITE)
        })
    }

    /// How a paper-lit target starts outside the region: when the intermediates must be
    /// whole, the blank paper is copied in (then `Load`); otherwise the outside is never
    /// read (the output takes the blank paper instead) and is left as it is.
    fn paper_outside(&mut self, dst: &GpuImage) -> Result<wgpu::LoadOp<wgpu::Color>, GpuError> {
        if self.full {
            return Ok(wgpu::LoadOp::Load);
        }
        if self.whole_intermediates {
            let (blank, _) = self.blank_paper()?;
            dst.copy_from(self.rec.encoder(), &blank);
        }
        Ok(wgpu::LoadOp::Load)
    }

    /// The blank paper: paper lighting of pure white over the whole image, in the
    /// intermediate format and converted to rgba8. Rebuilt only when the paper parameters,
    /// the normal map or the size change.
    fn blank_paper(&mut self) -> Result<(GpuImage, GpuImage), GpuError> {
        let key = key_of(&[self.paper_key(), u64::from(self.skip_identity)]);
        if let Some((k, f, o)) = &self.graph.blank {
            if *k == key {
                return Ok((f.clone(), o.clone()));
            }
        }
        let (w, h) = self.graph.size;
        let format = self.graph.format;
        let device = self.device;
        let white = self
            .graph
            .white
            .get_or_insert_with(|| GpuImage::target(device, "white", w, h, format))
            .clone();
        let (float, rgba8) = match self.graph.blank.take() {
            Some((_, f, o)) => (f, o),
            None => (
                GpuImage::target(device, "blank paper", w, h, format),
                GpuImage::target(device, "blank paper rgba8", w, h, wgpu::TextureFormat::Rgba8Unorm),
            ),
        };
        let full = Some([0, 0, w, h]);
        let ubo = self.post_ubo;
        let normals = &self.tex.normals.view;
        let pipes = &mut *self.pipes;
        self.rec.pass("blank_paper", |enc, ts| {
            // White everywhere (a clear), then paper lighting of it.
            passes::clear(enc, &white.view, WHITE);
            let t = Target {
                view: &float.view,
                format,
                load: wgpu::LoadOp::Load,
                scissor: full,
                timestamps: ts,
            };
            paper::encode(enc, pipes, ubo, &white.view, normals, t)
        })?;
        self.rec.pass("blank_paper", |enc, ts| {
            let t = Target {
                view: &rgba8.view,
                format: wgpu::TextureFormat::Rgba8Unorm,
                load: wgpu::LoadOp::Load,
                scissor: full,
                timestamps: ts,
            };
            copy::encode_output(enc, pipes, &float.view, t)
        })?;
        self.ran("blank_paper");
        self.graph.blank = Some((key, float.clone(), rgba8.clone()));
        Ok((float, rgba8))
    }

    /// The final output: `clamp01_3` of `input` into the rgba8 output image, with the blank
    /// paper (paper lit) or white (paper skipped) outside the region.
    pub fn output(&mut self, input: Handle, paper_ran: bool) -> Result<GpuImage, GpuError> {
        let key = key_of(&[input.version, u64::from(paper_ran), self.region_key(), self.paper_key()]);
        let out = self.graph.output_image(self.device);
        if self.reuse {
            if let Some((_, Some(k))) = &self.graph.output {
                if *k == key {
                    self.reused("output");
                    return Ok(out);
                }
            }
        }
        let load = self.output_load(&out, paper_ran)?;
        let src = self.graph.image(input);
        let scissor = self.region;
        let pipes = &mut *self.pipes;
        self.rec.pass("output", |enc, ts| {
            let t = Target::of(&out, load, scissor, ts);
            copy::encode_output(enc, pipes, &src.view, t)
        })?;
        self.ran("output");
        if let Some(o) = &mut self.graph.output {
            o.1 = Some(key);
        }
        Ok(out)
    }
}

impl FrameBuilder<'_> {
    /// The geometry pass: `mesh` rasterised and shaded into the geometry slot (and the
    /// G-buffer when `gbuffer`, the object positions when `object`). `key` covers everything
    /// it reads (mesh, camera, shading parameters, culling).
    pub fn geometry(
        &mut self,
        mesh: &crate::passes::geometry::GpuMesh,
        key: u64,
        cull_back_faces: bool,
        gbuffer: bool,
        object: bool,
    ) -> Result<Handle, GpuError> {
        let key = key_of(&[key, u64::from(gbuffer), u64::from(object)]);
        if let Some(h) = self.lookup(Slot::Geometry, "geometry", key) {
            return Ok(h);
        }
        let color = self.graph.slot_image(self.device, Slot::Geometry);
        let gb = gbuffer.then(|| self.graph.gbuffer_images(self.device));
        let ob = object.then(|| self.graph.object_image(self.device));
        let depth = self.graph.depth_image(self.device);
        let geo_ubo = self.geo_ubo;
        let pipes = &mut *self.pipes;
        self.rec.pass("geometry", |enc, ts| {
            let t = passes::geometry::GeometryTargets {
                color: &color.view,
                color_format: color.format,
                gbuffer: gb.as_ref().map(|(n, p)| (&n.view, &p.view)),
                object: ob.as_ref().map(|o| &o.view),
                depth: &depth.view,
                timestamps: ts,
            };
            passes::geometry::encode(enc, pipes, geo_ubo, mesh, cull_back_faces, t)
        })?;
        self.ran("geometry");
        Ok(self.graph.commit(Slot::Geometry, key))
    }

    /// The `i`-th user pass on `input` (see [`crate::custom`]): full screen, into the
    /// alternating custom slots. Reused when its input and shader are unchanged.
    pub fn custom(&mut self, input: Handle, pass: &crate::CustomPass, i: usize) -> Result<Handle, GpuError> {
        let slot = if i.is_multiple_of(2) {
            Slot::Custom0
        } else {
            Slot::Custom1
        };
        let key = key_of(&[input.version, pass.id, i as u64, 0xc057]);
        if let Some(h) = self.lookup(slot, "custom", key) {
            return Ok(h);
        }
        let src = self.graph.image(input);
        let dst = self.graph.slot_image(self.device, slot);
        let bg = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(&pass.name),
            layout: &pass.layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&src.view),
            }],
        });
        let full = Some([0, 0, dst.width, dst.height]);
        self.rec.pass("custom", |enc, ts| {
            passes::encode_fullscreen(
                enc,
                &pass.name,
                &pass.pipeline,
                &bg,
                &dst.view,
                wgpu::LoadOp::Load,
                full,
                ts,
            );
            Ok(())
        })?;
        self.ran("custom");
        Ok(self.graph.commit(slot, key))
    }

    /// True when `h` is the `stylize` input (not a geometry pass output).
    pub fn is_input(&self, h: Handle) -> bool {
        h.slot == Slot::Input
    }

    /// The `stylize` input: `img` written bit-exactly into the `Rgba32Float` input slot
    /// (`id` is its content fingerprint). Not a pass: an upload.
    pub fn input(&mut self, queue: &wgpu::Queue, img: &inkwash_math::image::Image<[f32; 3]>, id: u64) -> Handle {
        let key = key_of(&[id, 0x1a9u64]);
        if let Some(h) = self.graph.cached(Slot::Input, key) {
            return h;
        }
        let dst = self.graph.slot_image(self.device, Slot::Input);
        dst.write_rgb32(queue, img);
        self.graph.commit(Slot::Input, key)
    }

    /// The multipass post chain: every post pass of the registry in order, each on the
    /// outputs of its declared inputs (wobble → edge of the wobbled image → pigment, with the
    /// wobbled image for the white test → paper), as `reference::post_process`.
    pub fn multipass(&mut self, input: Handle) -> Result<PostHandles, GpuError> {
        let mut outputs: Vec<(&'static str, Handle)> = vec![(registry::GEOMETRY.name, input)];
        let mut lights_outside = false;
        for (index, pass) in registry::PASSES.iter().enumerate().filter(|(_, p)| p.is_post()) {
            let inputs: Vec<Handle> = pass
                .inputs
                .iter()
                .map(|name| {
                    outputs
                        .iter()
                        .find(|(n, _)| n == name)
                        .expect("registry: inputs are earlier passes")
                        .1
                })
                .collect();
            let out = self.post_step(index, pass, &inputs)?;
            lights_outside |= !pass.keeps_white && out != inputs[0];
            outputs.push((pass.name, out));
        }
        outputs.remove(0);
        Ok(PostHandles {
            outputs,
            paper_ran: lights_outside,
        })
    }
}

/// The split fused kernel's second-pass entry point: `fs_after_wobble` reads the wobbled
/// image with its intensities, `fs_after_input` the input when the wobble is the identity.
pub(crate) fn split_entry(bits_enabled: u32) -> &'static str {
    if bits_enabled & passes::ENABLE_WOBBLE != 0 {
        "fs_after_wobble"
    } else {
        "fs_after_input"
    }
}

/// The outputs of the multipass chain (a skipped pass's handle is its input's).
#[derive(Clone, Debug)]
pub(crate) struct PostHandles {
    /// Each post pass's output, in registry order.
    pub outputs: Vec<(&'static str, Handle)>,
    /// A pass that does not keep white (paper lighting) ran or was reused: the output needs
    /// the blank paper outside the region.
    pub paper_ran: bool,
}

impl PostHandles {
    /// The chain's last output.
    pub fn last(&self) -> Handle {
        self.outputs.last().expect("the registry has post passes").1
    }
}
