//! The frame graph: each pass is a function of its input [`Handle`]s and parameters that
//! returns its output handle (kajiya's style).
//!
//! Skipping is part of the design:
//!
//! 1. **Identity passes** are a plain `if` that returns the input handle (wobble `D = 0`,
//!    edge density 1, both β = 0, paper strength 0), exactly as
//!    `inkwash_math::reference::post_process` does.
//! 2. **The painted region.** Post passes draw only inside the painted tiles: the 32-px
//!    tiles the geometry's projected triangles can cover, grown by the margin (see
//!    [`painted_tiles`]), one scissored draw per span of them. Every intermediate is cleared
//!    to white outside them, which is what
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
use crate::passes::{self, copy, fused, pigment, ComputeTarget, Pipelines, Rect, RegionUniforms, Target, WHITE};
use crate::resources::{GpuImage, GpuTextures};
use crate::timing::Recorder;
use inkwash_math::post::PostParams;
use inkwash_math::raster::TileMask;
use inkwash_math::registry::{self, Pass};
use std::collections::{BTreeMap, HashMap};
use std::hash::{Hash, Hasher};

mod steps;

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
    /// A second given image ([`GpuRenderer::run_pass`](crate::GpuRenderer::run_pass)'s
    /// `wobbled`), `Rgba32Float` like `Input`.
    Given,
    /// The output of the post pass of this index in [`inkwash_math::registry::PASSES`].
    Post(usize),
    Fused,
    /// User passes ([`crate::CustomPass`]), alternating between two images.
    Custom0,
    Custom1,
    /// The draws before the last of a post pass of several
    /// [`steps`](inkwash_math::registry::Pass::steps), alternating between two images.
    Scratch0,
    Scratch1,
    /// A post pass's run with a directed material's parameters, before its composition
    /// into the pass's output ([`inkwash_math::material`]).
    Material,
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
    /// The smallest rectangle holding the painted region the post passes were restricted to
    /// (`[x0, y0, x1, y1]`), `None` when nothing is painted.
    pub region: Option<Rect>,
    /// The painted region's tiles ([`inkwash_math::raster::TILE`] px square).
    pub tiles: usize,
    /// The pixels the post passes shade: the painted region's area.
    pub shaded: u64,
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
    /// The format of the scratch images between the draws of one pass: `Rgba32Float`
    /// where the device renders to it, else `Rgba16Float` (GL), else the intermediate.
    scratch_format: wgpu::TextureFormat,
    /// How the depth copy is stored ([`passes::copy::DepthCopy`]): split in two half floats
    /// where the device cannot render to `R32Float` (GL).
    depth_copy_kind: passes::copy::DepthCopy,
    slots: HashMap<Slot, SlotState>,
    next_version: u64,
    /// The geometry pass's G-buffer targets (normal, position), created when first wanted.
    pub gbuffer: Option<(GpuImage, GpuImage)>,
    /// The geometry pass's depth buffer.
    pub depth: Option<GpuImage>,
    /// The depth as the `r32float` image the passes binding `depth` read, and the version of
    /// the geometry result it was copied from (`None`: uploaded, or not yet copied).
    depth_copy: Option<(GpuImage, Option<u64>)>,
    /// The geometry pass's object-space position target (`--pigment-space object`).
    pub object: Option<GpuImage>,
    /// The geometry pass's control buffer (the material slot of each pixel), when a
    /// material is directed.
    pub control: Option<GpuImage>,
    /// The geometry pass's uv target, while the geometry result it holds was drawn with the
    /// G-buffer of a textured mesh (`None` otherwise).
    pub uv: Option<GpuImage>,
    /// A 1×1 placeholder bound as the pigment pass's object positions in screen space.
    placeholder: Option<GpuImage>,
    /// (key, blank paper in the intermediate format, blank paper as rgba8).
    blank: Option<(u64, GpuImage, GpuImage)>,
    white: Option<GpuImage>,
    /// The split fused kernel's wobbled image (internal, `rgba32float` where supported) and
    /// its intensities.
    split: Option<(GpuImage, GpuImage)>,
    /// The split kernel's static factors (`rgba32float`), the key of what they were computed
    /// from, and the tiles where they hold it.
    factors: Option<(GpuImage, u64, TileMask)>,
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

impl FrameGraph {
    /// A graph of images in the intermediate `format` (storage textures too when `storage`),
    /// with scratch images of `scratch_format` and the depth copy `depth_copy`.
    pub fn new(
        format: wgpu::TextureFormat,
        storage: bool,
        scratch_format: wgpu::TextureFormat,
        depth_copy: passes::copy::DepthCopy,
    ) -> Self {
        FrameGraph {
            size: (0, 0),
            format,
            storage,
            scratch_format,
            depth_copy_kind: depth_copy,
            slots: HashMap::new(),
            next_version: 1,
            gbuffer: None,
            depth: None,
            depth_copy: None,
            object: None,
            control: None,
            uv: None,
            placeholder: None,
            blank: None,
            white: None,
            split: None,
            factors: None,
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
            self.depth_copy = None;
            self.object = None;
            self.control = None;
            self.uv = None;
            self.blank = None;
            self.white = None;
            self.split = None;
            self.factors = None;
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

    /// The static factors image (`rgba32float`) for `key`, and the tiles of it that already
    /// hold the factors of `key` (none when the key changed; the caller draws the rest and
    /// adds them with [`Self::factors_hold`]).
    pub fn factors_image(&mut self, device: &wgpu::Device, key: u64) -> (GpuImage, TileMask) {
        let (w, h) = self.size;
        let fresh = || TileMask::empty(w, h, inkwash_math::raster::TILE);
        let f = self.factors.get_or_insert_with(|| {
            let img = GpuImage::target(device, "static factors", w, h, wgpu::TextureFormat::Rgba32Float);
            (img, key, fresh())
        });
        if f.1 != key {
            f.1 = key;
            f.2 = fresh();
        }
        (f.0.clone(), f.2.clone())
    }

    /// Records that the static factors image holds its key's factors in `tiles` too.
    pub fn factors_hold(&mut self, tiles: &TileMask) {
        if let Some(f) = &mut self.factors {
            f.2.add(tiles);
        }
    }

    /// Forgets every cached result (the images are kept).
    pub fn invalidate(&mut self) {
        for s in self.slots.values_mut() {
            s.key = None;
        }
        self.blank = None;
        self.factors = None;
        if let Some(d) = &mut self.depth_copy {
            d.1 = None;
        }
        if let Some(o) = &mut self.output {
            o.1 = None;
        }
    }

    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// The format of the scratch images between the draws of one pass.
    pub fn scratch_format(&self) -> wgpu::TextureFormat {
        self.scratch_format
    }

    /// How the depth copy is stored.
    pub fn depth_copy_kind(&self) -> passes::copy::DepthCopy {
        self.depth_copy_kind
    }

    /// The image of slot `slot`, created on first use (`Input` and `Given` are `Rgba32Float`
    /// uploads; `Scratch0` and `Scratch1`, between the draws of one pass, targets of the
    /// scratch format, `Rgba32Float` where the device renders to it, so a draw's output
    /// reaches the next draw unrounded whatever the intermediate format; the others the
    /// intermediate format).
    pub fn slot_image(&mut self, device: &wgpu::Device, slot: Slot) -> GpuImage {
        let (w, h) = self.size;
        let (format, usage) = if matches!(slot, Slot::Input | Slot::Given) {
            (wgpu::TextureFormat::Rgba32Float, crate::resources::INPUT_USAGE)
        } else if matches!(slot, Slot::Scratch0 | Slot::Scratch1) {
            (self.scratch_format, crate::resources::TARGET_USAGE)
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

    /// The control buffer target ([`passes::geometry::CONTROL_FORMAT`]), created when first
    /// wanted.
    pub fn control_image(&mut self, device: &wgpu::Device) -> GpuImage {
        let (w, h) = self.size;
        self.control
            .get_or_insert_with(|| GpuImage::target(device, "control", w, h, passes::geometry::CONTROL_FORMAT))
            .clone()
    }

    /// The uv target ([`passes::geometry::GBUFFER_FORMAT`]), created when first wanted.
    pub fn uv_image(&mut self, device: &wgpu::Device) -> GpuImage {
        let (w, h) = self.size;
        self.uv
            .get_or_insert_with(|| GpuImage::target(device, "uv", w, h, passes::geometry::GBUFFER_FORMAT))
            .clone()
    }

    /// The 1×1 placeholder for the pigment pass's object positions in screen space.
    pub fn placeholder_image(&mut self, device: &wgpu::Device) -> GpuImage {
        self.placeholder
            .get_or_insert_with(|| {
                // Only ever bound, never drawn to: every device can make it (GL renders to no
                // `Rgba32Float` target).
                GpuImage::new(
                    device,
                    "placeholder",
                    1,
                    1,
                    passes::geometry::GBUFFER_FORMAT,
                    crate::resources::INPUT_USAGE,
                )
            })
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
                    wgpu::TextureUsages::RENDER_ATTACHMENT
                        | wgpu::TextureUsages::COPY_SRC
                        | wgpu::TextureUsages::TEXTURE_BINDING,
                )
            })
            .clone()
    }

    /// The depth copy image, if one was made (by [`FrameGraph::depth_copy_image`]), without
    /// making one.
    pub fn depth_copy_image_if_any(&self) -> Option<GpuImage> {
        self.depth_copy.as_ref().map(|(img, _)| img.clone())
    }

    /// The depth image the passes binding `depth` read ([`passes::copy::DEPTH_COPY_FORMAT`]),
    /// created when first wanted, and the geometry version its contents were copied from.
    pub fn depth_copy_image(&mut self, device: &wgpu::Device) -> (GpuImage, Option<u64>) {
        let (w, h) = self.size;
        self.depth_copy
            .get_or_insert_with(|| {
                (
                    GpuImage::target(device, "depth copy", w, h, self.depth_copy_kind.format()),
                    None,
                )
            })
            .clone()
    }

    /// Records that the depth image holds the depth of geometry version `version` (`None`:
    /// an upload).
    pub fn set_depth_copied(&mut self, version: Option<u64>) {
        if let Some(d) = &mut self.depth_copy {
            d.1 = version;
        }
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

/// The painted region: the tiles the geometry can cover (`covered`,
/// [`inkwash_math::raster::covered_tiles`]; every tile for `stylize`) grown by
/// [`registry::painted_margin`]: `spread` (how far the passes before the wobble paint onto
/// the paper: [`registry::spread_px`], the ink diffusion's radius), the wobble reach
/// `|D|·max(W, H)` rounded up, and 2 texels.
///
/// Why it is enough: outside the covered tiles the geometry colour is pure white, and it
/// stays white farther than `spread` from them through the passes before the wobble. A
/// wobbled pixel reads the bilinear taps `floor(q − ½ + o·size)` and `+1`, at most `reach` + 1
/// texels away; the edge pass reads 1 more texel around; pigment and paper are per pixel. So
/// a pixel farther than the margin (in x or in y) from every covered tile is white after
/// wobble, edge and pigment (white is their fixed point), and after paper it is the blank
/// paper. [`inkwash_math::raster::TileMask::grown`] holds every pixel within the margin.
pub fn painted_tiles(covered: &TileMask, spread: u32, wobble: f32) -> TileMask {
    covered.grown(registry::painted_margin(spread, wobble, covered.width, covered.height))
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
    /// The smallest rectangle holding the painted region (what the compute passes dispatch
    /// over); `None` = nothing painted.
    pub region: Option<Rect>,
    /// The painted region as disjoint rectangles ([`TileMask::spans`]): where the post passes
    /// draw. Empty = nothing painted.
    pub spans: Vec<Rect>,
    /// The region is the whole image (no clearing outside it needed).
    pub full: bool,
    /// The painted tiles, whose spans are `spans`.
    pub painted: TileMask,
    pub skip_identity: bool,
    pub reuse: bool,
    /// Every intermediate must be valid over the whole image (for reading them back).
    pub whole_intermediates: bool,
    /// Where the depth that the passes binding `depth` read comes from.
    pub depth_source: DepthSource,
    /// The geometry wrote its G-buffer normals this frame (or `run_pass` uploaded some), which
    /// the passes binding `normal` read.
    pub normals_written: bool,
    /// The directed materials of the frame, by slot (empty: none): each post pass runs once
    /// more for those that override what it reads ([`inkwash_math::material`]).
    pub materials: Vec<MaterialRun<'a>>,
    pub report: FrameReport,
}

/// One directed material of a frame: its slot in the control buffer, its parameters and
/// their uniforms.
pub(crate) struct MaterialRun<'a> {
    pub slot: u8,
    pub params: inkwash_math::Params,
    pub post: PostParams<f32>,
    /// Its post uniforms (the frame's `post_ubo` for this slot).
    pub post_ubo: &'a wgpu::Buffer,
    /// Its [`passes::material::SlotUniforms`].
    pub slot_ubo: &'a wgpu::Buffer,
}

/// Where the depth bound as `depth_tex` comes from (see
/// [`inkwash_math::registry::Pass::binds`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum DepthSource {
    /// No geometry (`stylize`): the 1×1 zero placeholder, depth 0 everywhere.
    Placeholder,
    /// The geometry pass's depth buffer, for its result of this version: copied into the
    /// depth image when it does not hold it yet.
    Geometry(u64),
    /// Uploaded into the depth image (`GpuRenderer::run_pass`).
    Given,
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
