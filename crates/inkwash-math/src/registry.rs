//! The pass registry: one declaration per pass, from which every list of passes is derived.
//!
//! A pass's [`Pass::name`] is the name it has everywhere: `shaders/<name>.wgsl`, the mirror
//! module `inkwash_math::<name>`, the goldens that exercise it, the frame graph's step, the
//! `--timings` entry, the viewer's HUD row and debug view. The GPU crate's enable bits, the
//! frame graph's dependency keys, the timing and HUD order, the dump names, the golden
//! `passes` derivation, the prop suite's pass list and the bench's variants are all read
//! from [`PASSES`]; `cargo xtask tidy` checks that each pass has its three places (WGSL,
//! mirror, golden).
//!
//! Adding a post pass starts here: a `const` [`Pass`] and an entry in [`PASSES`] (see
//! ARCHITECTURE.md, "Adding a pass").

use crate::float::Float;
use crate::image::Image;
use crate::params::{ParamKey, Params, PigmentSpace};
use crate::pigment::ObjectInputs;
use crate::post::PostParams;
use crate::reference::Textures;
use std::hash::{Hash, Hasher};

/// `cpu!(module::step)`: the [`Cpu`] of a generic step function.
macro_rules! cpu {
    ($step:path) => {
        Cpu { f32: $step, f64: $step }
    };
}

/// One pass of the pipeline, declared once.
#[derive(Clone, Copy, Debug)]
pub struct Pass {
    /// The shared name (see the module docs).
    pub name: &'static str,
    /// One line: what the pass does.
    pub summary: &'static str,
    /// The `PostUniforms.enabled` bit (WGSL `ENABLE_<NAME>`) set while the pass is not its
    /// identity; 0 for the geometry pass, which always runs.
    pub enable_bit: u32,
    /// What it reads besides its input images: parameter names (fields of
    /// [`crate::Params`]) and the frame's other inputs (`camera`, `mesh`, `size`,
    /// `cull_back_faces`, and `textures`, the procedural or user textures). The frame graph
    /// keys the pass's output on exactly these.
    pub reads: &'static [&'static str],
    /// Its input images, by the name of the pass that writes them. A skipped pass's output
    /// is its first input's.
    pub inputs: &'static [&'static str],
    /// What its shader binds after its input images, in binding order: the effect textures
    /// `paper`, `turbulence` and `normals` (WGSL `<name>_tex`), `depth`, the geometry's NDC
    /// depth as `r32float` (`depth_tex`; one texel of 0 with no geometry, so the shader
    /// reads it with clamp-to-edge), `normal`, the geometry's view-space normal (`normal_tex`,
    /// its G-buffer target, written when a pass that binds it is on; one texel of 0 with no
    /// geometry), and `object`, the geometry's
    /// object positions and the object-space noise frame (`object_tex`, `object_frame`; the
    /// entry `fs_object` is then used in object space). The GPU crate derives the pass's
    /// bind group layout and its encoder from [`Pass::inputs`] and these: binding 0 is the
    /// post uniforms `params`, binding 1 the first input `input`, then one
    /// `<pass>_out` per further input.
    pub binds: &'static [&'static str],
    /// The images it writes: `(GPU frame name, dump name)`, the dump name being the stable
    /// file name of `--dump-passes`.
    pub outputs: &'static [(&'static str, &'static str)],
    /// The pass is part of the fused kernel (`fused.wgsl`, `fused_compute.wgsl`), which
    /// computes these passes in one go for `--variant fused`. The fused passes are
    /// contiguous in [`PASSES`]; a post pass outside the kernel runs as its own step before
    /// or after it, in both variants alike.
    pub fused: bool,
    /// The CPU mirror as a step of the reference chain (`None` for the geometry pass, which
    /// `reference::render` runs itself): `<pass>::step`, a function of the pass's input
    /// images, the textures, the object-space inputs and the sanitised parameters
    /// ([`StepArgs`]). `reference::post_process` runs the registered passes through it.
    pub cpu: Option<Cpu>,
    /// Pure white (blank paper) is a fixed point of the pass, so outside the painted region
    /// its output is white. False for paper lighting, which lights the blank paper too
    /// (the frame graph then takes the outside from the cached blank paper). True for ink
    /// diffusion, which spreads ink onto the paper near a stroke but leaves the paper
    /// farther than its radius white: the painted region grows by that radius
    /// ([`spread_px`]).
    pub keeps_white: bool,
    /// The pass's draws, in order, by fragment entry: empty for one draw of `fs_main` (or
    /// `fs_object`), else each entry runs once over the previous draw's output (the first
    /// over the pass's first input; its other inputs and binds are the same for every
    /// draw), and the last draw writes the pass's output. The abstraction's four
    /// morphological steps are its `fs_erode`, `fs_dilate`, `fs_dilate` and `fs_erode`.
    pub steps: &'static [&'static str],
}

impl Pass {
    /// True when this pass is a post pass (anything but the geometry pass).
    pub fn is_post(&self) -> bool {
        self.enable_bit != 0
    }

    /// True when the pass is its identity under `p`: it reads at least one parameter with an
    /// identity value (a `(clamp v)` row of the parameter table) and every such parameter is
    /// at it (D = 0; d_edge = 1; both β = 0; s = 0). It is then skipped, and skipping is
    /// byte-identical to running it. Never true for the geometry pass.
    pub fn is_identity<F: Float>(&self, p: &PostParams<F>) -> bool {
        let mut any = false;
        for read in self.reads {
            match p.at_identity(read) {
                Some(false) => return false,
                Some(true) => any = true,
                None => {}
            }
        }
        any
    }
}

/// Rasterises and shades the mesh (cel or ink): `shaders/geometry.wgsl`, [`crate::geometry`].
pub const GEOMETRY: Pass = Pass {
    name: "geometry",
    summary: "rasterise the mesh and shade it (cel bands or ink tones), with normals, depth and object positions",
    enable_bit: 0,
    reads: &[
        "style",
        "color",
        "light",
        "cel_thresholds",
        "cel_scales",
        "silhouette_width",
        "ink_darkness",
        "camera",
        "mesh",
        "size",
        "cull_back_faces",
        // Object space needs the geometry's object positions (another target).
        "pigment_space",
    ],
    inputs: &[],
    binds: &[],
    fused: false,
    cpu: None,
    outputs: &[
        ("geometry", "geometry_color"),
        ("geometry.normal", "normals"),
        ("geometry.depth", "depth"),
        // The depth split over two half floats (r + g), where the geometry writes it (devices
        // that cannot render r32float, or `RenderOptions::split_depth`).
        ("geometry.depth_split", "depth_split"),
        ("geometry.object", "object_position"),
        // The material control slot of each pixel, when a material is directed.
        ("geometry.control", "control"),
        // The interpolated uv, with the G-buffer of a mesh with a paint texture.
        ("geometry.uv", "uv"),
    ],
    keeps_white: true,
    steps: &[],
};

/// Abstraction, the morphological smoothing of the geometry colour (an opening then a
/// closing with a disk of radius `K`), before everything else: `shaders/abstraction.wgsl`,
/// [`crate::abstraction`]. Outside the fused kernel; four draws.
pub const ABSTRACTION: Pass = Pass {
    name: "abstraction",
    summary: "remove details smaller than the brush: an opening then a closing with a disk of radius K, per channel (K = 0: identity)",
    enable_bit: 256,
    reads: &["abstraction"],
    inputs: &["geometry"],
    binds: &[],
    fused: false,
    cpu: Some(cpu!(crate::abstraction::step)),
    outputs: &[("abstraction", "abstraction")],
    keeps_white: true,
    steps: &["fs_erode", "fs_dilate", "fs_dilate", "fs_erode"],
};

/// Colour bleeding, wet washes running into each other and onto the paper (a depth-aware
/// separable blur, the nearer paint onto the farther), on the colour after the
/// abstraction: `shaders/bleeding.wgsl`, [`crate::bleeding`]. Outside the fused kernel; two
/// draws, the second blending into the pass's input (its second input, the same image).
pub const BLEEDING: Pass = Pass {
    name: "bleeding",
    summary: "let wet washes run into each other and onto the paper within R px, the nearer over the farther: a separable blur blended by saturate(5·α) (R = 0: identity)",
    enable_bit: 512,
    // The depth it binds is the geometry's, which changes only with its input's version.
    reads: &["bleeding"],
    // The first input runs through the two draws; the second is the colour the last draw
    // blends into.
    inputs: &["abstraction", "abstraction"],
    binds: &["depth"],
    fused: false,
    cpu: Some(cpu!(crate::bleeding::step)),
    outputs: &[("bleeding", "bleeding")],
    keeps_white: true,
    steps: &["fs_horizontal", "fs_vertical"],
};

/// Gaps and overlaps where two washes meet (paper between them for `K < 0`, the darker
/// wash glazed over the lighter for `K > 0`), on the geometry colour after the
/// abstraction: `shaders/gaps_overlaps.wgsl`, [`crate::gaps_overlaps`]. Outside the fused kernel.
pub const GAPS_OVERLAPS: Pass = Pass {
    name: "gaps_overlaps",
    summary:
        "leave paper between two washes (K < 0) or overlap them (K > 0) within |K| px of their seam (K = 0: identity)",
    enable_bit: 64,
    reads: &["gaps_overlaps"],
    inputs: &["bleeding"],
    binds: &[],
    fused: false,
    cpu: Some(cpu!(crate::gaps_overlaps::step)),
    outputs: &[("gaps_overlaps", "gaps_overlaps")],
    keeps_white: true,
    steps: &[],
};

/// Ink diffusion, ink spreading from the strokes into the paper within a reach that the
/// paper's absorbency sets (at most `R` px), on the colour after gaps and overlaps:
/// `shaders/ink_diffusion.wgsl`, [`crate::ink_diffusion`]. Outside the fused kernel.
pub const INK_DIFFUSION: Pass = Pass {
    name: "ink_diffusion",
    summary:
        "spread the ink into the paper: the darkest of C and each neighbour's ink diluted by saturate(1 − d²/a²), a the paper's reach (R = 0: identity)",
    enable_bit: 128,
    reads: &["ink_diffusion", "texture_scale", "textures"],
    inputs: &["gaps_overlaps"],
    binds: &["paper", "turbulence"],
    fused: false,
    cpu: Some(cpu!(crate::ink_diffusion::step)),
    outputs: &[("ink_diffusion", "ink_diffusion")],
    keeps_white: true,
    steps: &[],
};

/// Granulation, pigment settling in the paper's valleys (eq. 3.1 at `d = 1 + G·(1 − h)·I`),
/// on the geometry colour before the wobble: `shaders/granulation.wgsl`,
/// [`crate::granulation`]. Outside the fused kernel.
pub const GRANULATION: Pass = Pass {
    name: "granulation",
    summary: "darken the paint in the paper's valleys, eq. 3.1 at d = 1 + G·(1 − h)·I (G = 0: identity)",
    enable_bit: 16,
    reads: &["granulation", "texture_scale", "textures"],
    inputs: &["ink_diffusion"],
    binds: &["paper"],
    fused: false,
    cpu: Some(cpu!(crate::granulation::step)),
    outputs: &[("granulation", "granulation")],
    keeps_white: true,
    steps: &[],
};

/// Dry brush, the paper showing through where its grain is low (`C·(1 − k) + k`,
/// `k = saturate((B − h)·15)`), on the colour before the wobble; in the ink style the
/// flying white, the grain read in streaks along the stroke the normals give:
/// `shaders/dry_brush.wgsl`, [`crate::dry_brush`]. Outside the fused kernel.
pub const DRY_BRUSH: Pass = Pass {
    name: "dry_brush",
    summary:
        "let the paper show where its grain is below B, C·(1 − k) + k with k = saturate((B − h)·15) (B = 0: identity)",
    enable_bit: 32,
    // The style: in ink, the flying white reads the grain along the stroke that the
    // geometry's normals give.
    reads: &["dry_brush", "style", "texture_scale", "textures"],
    inputs: &["granulation"],
    binds: &["paper", "normal"],
    fused: false,
    cpu: Some(cpu!(crate::dry_brush::step)),
    outputs: &[("dry_brush", "dry_brush")],
    keeps_white: true,
    steps: &[],
};

/// Paper wobble, `uv + paper·D`: `shaders/wobble.wgsl`, [`crate::wobble`].
pub const WOBBLE: Pass = Pass {
    name: "wobble",
    summary: "resample the colour at uv + paper·D (D = 0: identity)",
    enable_bit: 1,
    reads: &["wobble", "wobble_centred", "texture_scale", "textures"],
    inputs: &["dry_brush"],
    binds: &["paper"],
    fused: true,
    cpu: Some(cpu!(crate::wobble::step)),
    outputs: &[("wobble", "wobble")],
    keeps_white: true,
    steps: &[],
};

/// Edge darkening, eq. 3.1 on edges: `shaders/edge.wgsl`, [`crate::edge`].
pub const EDGE: Pass = Pass {
    name: "edge",
    summary: "darken edges with eq. 3.1 at d_edge (d_edge = 1: identity)",
    enable_bit: 2,
    reads: &["edge_threshold", "edge_density"],
    inputs: &["wobble"],
    binds: &[],
    fused: true,
    cpu: Some(cpu!(crate::edge::step)),
    outputs: &[("edge", "edge")],
    keeps_white: true,
    steps: &[],
};

/// Turbulence flow and pigment dispersion, eq. 3.2 + 3.1: `shaders/pigment.wgsl`,
/// [`crate::pigment`].
pub const PIGMENT: Pass = Pass {
    name: "pigment",
    summary: "turbulence flow and pigment dispersion, d = 1 + β(I − 0.5) (both β = 0: identity)",
    enable_bit: 4,
    reads: &[
        "turbulence_beta",
        "dispersion_beta",
        "pigment_space",
        "texture_scale",
        "textures",
    ],
    // The edge output, and the wobbled image for the paper-white test.
    inputs: &["edge", "wobble"],
    binds: &["turbulence", "paper", "object"],
    fused: true,
    cpu: Some(cpu!(crate::pigment::step)),
    outputs: &[("pigment", "pigment")],
    keeps_white: true,
    steps: &[],
};

/// Paper normal-map lighting: `shaders/paper.wgsl`, [`crate::paper`].
pub const PAPER: Pass = Pass {
    name: "paper",
    summary:
        "light the paper normal map, lerp(1, max(N·L, 0), s), and tint by the paper colour (s = 0 and white paper: identity)",
    enable_bit: 8,
    reads: &["paper_strength", "paper_light", "paper_color", "texture_scale", "textures"],
    inputs: &["pigment"],
    binds: &["normals"],
    fused: true,
    cpu: Some(cpu!(crate::paper::step)),
    outputs: &[("paper", "paper")],
    keeps_white: false,
    steps: &[],
};

/// Every pass, in pipeline order: the geometry pass, then the post passes.
pub const PASSES: &[Pass] = &[
    GEOMETRY,
    ABSTRACTION,
    BLEEDING,
    GAPS_OVERLAPS,
    INK_DIFFUSION,
    GRANULATION,
    DRY_BRUSH,
    WOBBLE,
    EDGE,
    PIGMENT,
    PAPER,
];

/// How far the painted region reaches past the geometry's projected bounds, in pixels:
/// `spread` (how far the passes before the wobble paint onto the paper, [`spread_px`]), the
/// wobble reach `|D|·max(W, H)` rounded up, and 2 texels (the wobble's bilinear tap and the
/// edge pass's ring), capped far inside `u32`. `wobble` is `|D|`, the largest over the
/// frame's material slots. The GPU's `inkwash_gpu::graph::painted_tiles` grows the covered tiles
/// by it, and [`plan`] keys every post step on it, as the frame graph does.
pub fn painted_margin(spread: u32, wobble: f32, width: u32, height: u32) -> u32 {
    let reach = (f64::from(wobble.abs()) * f64::from(width.max(height))).ceil();
    if reach.is_finite() {
        (reach + 2.0 + f64::from(spread)).min(f64::from(u32::MAX / 4)) as u32
    } else {
        u32::MAX / 4
    }
}

/// How far, in px, the post passes at `p` can paint outside the geometry's bounds before the
/// wobble: the abstraction's radius ([`crate::abstraction::abstraction_radius`]: the
/// opening fills a gap of paper narrower than its disk, which may reach past the geometry),
/// plus the colour bleeding's ([`crate::bleeding::bleeding_radius`]: paint runs onto the
/// paper), plus the ink diffusion's ([`crate::ink_diffusion::ink_diffusion_radius`]), each
/// 0 when its pass is off. The painted region grows by it.
pub fn spread_px<F: Float>(p: &PostParams<F>) -> u32 {
    let abstraction = if ABSTRACTION.is_identity(p) {
        0
    } else {
        crate::abstraction::abstraction_radius(p.abstraction).max(0) as u32
    };
    let bleeding = if BLEEDING.is_identity(p) {
        0
    } else {
        crate::bleeding::bleeding_radius(p.bleeding).max(0) as u32
    };
    let ink = if INK_DIFFUSION.is_identity(p) {
        0
    } else {
        crate::ink_diffusion::ink_diffusion_radius(p.ink_diffusion).max(0) as u32
    };
    abstraction + bleeding + ink
}

/// True when `pass` reads a parameter that differs between `a` and `b` (its declared
/// [`Pass::reads`] that are parameters, compared by [`ParamKey::differs`]): a material slot
/// at `b` then runs the pass again (see [`crate::material`]). The frame's other inputs
/// (camera, mesh, textures) are the same for every slot.
pub fn reads_differ(pass: &Pass, a: &Params, b: &Params) -> bool {
    pass.reads
        .iter()
        .filter_map(|r| ParamKey::from_name(r))
        .any(|k| k.differs(a, b))
}

/// True when a `[material."NAME"]` table may set `key`: a parameter that post passes read
/// and the geometry pass does not (the style, the paint colour and the lighting shade the
/// geometry once for the whole mesh; a material's own colour is its `Kd`), other than the
/// seed and the texture scale, which make the one sheet of paper under the whole picture
/// (the texture scale is also a pipeline constant). See [`crate::material`].
pub fn per_material(key: ParamKey) -> bool {
    let name = key.name();
    !matches!(key, ParamKey::Seed | ParamKey::TextureScale)
        && !GEOMETRY.reads.contains(&name)
        && post_passes().any(|p| p.reads.contains(&name))
}

/// True when a frame at `params` reads the geometry's normals: a pass that binds `normal`
/// is on, in the ink style (the dry brush's flying white; in watercolour it reads the grain
/// as it lies). The GPU's geometry pass then writes its G-buffer normals.
pub fn needs_normals(params: &Params) -> bool {
    let post = PostParams::<f32>::new(params);
    params.style == crate::params::Style::Ink
        && post_passes().any(|pass| pass.binds.contains(&"normal") && !pass.is_identity(&post))
}

/// The names of [`PASSES`], in order.
pub const PASS_NAMES: [&str; PASSES.len()] = {
    let mut names = [""; PASSES.len()];
    let mut i = 0;
    while i < PASSES.len() {
        names[i] = PASSES[i].name;
        i += 1;
    }
    names
};

/// The frame's steps that are not passes of the chain, in the order they are timed after
/// the passes: the split fused kernel's static factors (drawn only where they are not held
/// yet) and its wobble, the fused chain, the 8-bit output, the blank paper outside the
/// painted region.
pub const OTHER_STEPS: &[&str] = &["fused.factors", "fused.wobble", "fused", "output", "blank_paper"];

/// Images of a frame that no pass of [`PASSES`] writes: `(GPU frame name, dump name)` —
/// the `stylize` input and the fused chain's output.
pub const OTHER_OUTPUTS: &[(&str, &str)] = &[("input", "input"), ("fused", "fused")];

/// Images a GPU frame collects that `--dump-passes` does not write: the geometry's
/// view-space positions (its G-buffer, read by the prop suite) and the user passes
/// (`GpuRenderer::add_pass`), which have no stable name.
pub const UNDUMPED: &[&str] = &["geometry.position", "custom"];

/// The post passes ([`PASSES`] without the geometry pass), in order.
pub fn post_passes() -> impl Iterator<Item = &'static Pass> {
    PASSES.iter().filter(|p| p.is_post())
}

/// The passes of the fused kernel ([`Pass::fused`]), in order.
pub fn fused_passes() -> impl Iterator<Item = &'static Pass> {
    post_passes().filter(|p| p.fused)
}

/// The post passes that run as their own steps before the fused kernel (`before`) and after
/// it (`after`) in `--variant fused`: those outside the kernel, on either side of it.
pub fn around_fused() -> (Vec<&'static Pass>, Vec<&'static Pass>) {
    let first = post_passes().position(|p| p.fused).unwrap_or(0);
    post_passes()
        .enumerate()
        .filter(|(_, p)| !p.fused)
        .map(|(i, p)| (i < first, p))
        .fold((Vec::new(), Vec::new()), |(mut b, mut a), (before, p)| {
            if before {
                b.push(p);
            } else {
                a.push(p);
            }
            (b, a)
        })
}

/// The enable bits of the fused kernel's passes.
pub fn fused_bits() -> u32 {
    fused_passes().fold(0, |bits, p| bits | p.enable_bit)
}

/// The pass called `name`.
pub fn pass(name: &str) -> Option<&'static Pass> {
    PASSES.iter().find(|p| p.name == name)
}

/// The enable bits of every post pass: `ENABLE_WOBBLE | ENABLE_EDGE | …`.
pub fn all_enabled_bits() -> u32 {
    post_passes().fold(0, |bits, p| bits | p.enable_bit)
}

/// The enable bits of the post passes that are not their identity under `p`. WGSL: the
/// `enabled` field of `PostUniforms`.
pub fn enabled_bits(p: &PostParams<f32>) -> u32 {
    post_passes()
        .filter(|pass| !pass.is_identity(p))
        .fold(0, |bits, pass| bits | pass.enable_bit)
}

/// Every timed step, in the order `--timings` lists them: [`PASSES`], then [`OTHER_STEPS`].
pub fn timed_steps() -> impl Iterator<Item = &'static str> {
    PASSES.iter().map(|p| p.name).chain(OTHER_STEPS.iter().copied())
}

/// The stable dump name of the GPU frame's image `gpu_name` (see [`Pass::outputs`] and
/// [`OTHER_OUTPUTS`]).
pub fn dump_name(gpu_name: &str) -> Option<&'static str> {
    PASSES
        .iter()
        .flat_map(|p| p.outputs.iter())
        .chain(OTHER_OUTPUTS)
        .find(|(g, _)| *g == gpu_name)
        .map(|(_, d)| *d)
}

/// The passes that read `input` (a parameter name or a frame input such as `textures`).
pub fn readers_of(input: &str) -> impl Iterator<Item = &'static Pass> + '_ {
    PASSES.iter().filter(move |p| p.reads.contains(&input))
}

/// The frame's inputs that are not parameters, as cache-key words (see
/// [`dependency_words`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FrameWords {
    /// The camera (view and projection).
    pub camera: u64,
    /// The mesh's identity.
    pub mesh: u64,
    /// The frame size.
    pub size: u64,
    /// Back-face culling.
    pub cull_back_faces: u64,
    /// The content ids of the paper, turbulence and normal-map textures.
    pub textures: [u64; 3],
    /// The pigment runs in object space, and the fingerprint of its noise frame.
    pub object: (bool, u64),
}

/// Appends the cache-key words of `read`, one of a pass's declared [`Pass::reads`], to `out`:
/// a post parameter as the sanitised value the GPU uniforms carry (`post`), any other
/// parameter as its value in `params`, a frame input from `frame`. False for a name that is
/// neither (a test checks every registered pass's reads). The frame graph keys each post
/// step on these words, and [`plan`] predicts from the same words.
pub fn dependency_words(
    read: &str,
    params: &Params,
    post: &PostParams<f32>,
    frame: &FrameWords,
    out: &mut Vec<u64>,
) -> bool {
    if post.words(read, out) {
        return true;
    }
    match read {
        "pigment_space" => out.extend([u64::from(frame.object.0), frame.object.1]),
        "textures" => out.extend(frame.textures),
        "camera" => out.push(frame.camera),
        "mesh" => out.push(frame.mesh),
        "size" => out.push(frame.size),
        "cull_back_faces" => out.push(frame.cull_back_faces),
        other => match ParamKey::from_name(other) {
            Some(key) => out.extend(key.words(params)),
            None => return false,
        },
    }
    true
}

/// What a pass's CPU step reads: its input images (in the order of [`Pass::inputs`]), the
/// effect textures, the object-space inputs (`Some` only in object space), the geometry's
/// depth and the sanitised parameters.
pub struct StepArgs<'a, F> {
    /// The input images.
    pub inputs: Vec<&'a Image<[F; 3]>>,
    /// The effect textures.
    pub tex: &'a Textures<F>,
    /// The geometry's object positions and noise frame, in object space.
    pub object: Option<&'a ObjectInputs<'a, F>>,
    /// The geometry's depth and normals, for the passes that bind `depth` or `normal`
    /// (`None` with no geometry, `stylize`).
    pub geometry: Option<&'a GeometryBuffers<'a, F>>,
    /// The sanitised post parameters.
    pub post: &'a PostParams<F>,
}

/// The geometry's buffers that post passes read ([`StepArgs::geometry`]).
#[derive(Clone, Copy, Debug)]
pub struct GeometryBuffers<'a, F> {
    /// NDC depth, 1 where not covered (the `depth` bind).
    pub depth: &'a Image<F>,
    /// View-space normal, not renormalised, 0 where not covered (the `normal` bind).
    pub normal: &'a Image<[F; 3]>,
}

/// A CPU step in one float type.
pub type StepFn<F> = for<'a, 'b> fn(&'b StepArgs<'a, F>) -> Image<[F; 3]>;

/// A pass's CPU step in both float types (see [`Pass::cpu`]; made by `cpu!(module::step)`).
#[derive(Clone, Copy)]
pub struct Cpu {
    /// In `f32`, as the GPU computes.
    pub f32: StepFn<f32>,
    /// In `f64`, the reference that error is measured against.
    pub f64: StepFn<f64>,
}

impl std::fmt::Debug for Cpu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Cpu")
    }
}

/// The float types the CPU reference runs in: picks a [`Cpu`] step's instance.
pub trait CpuFloat: Float {
    /// The step in `Self`.
    fn step(cpu: &Cpu) -> StepFn<Self>;
}

impl CpuFloat for f32 {
    fn step(cpu: &Cpu) -> StepFn<f32> {
        cpu.f32
    }
}

impl CpuFloat for f64 {
    fn step(cpu: &Cpu) -> StepFn<f64> {
        cpu.f64
    }
}

fn hash_words(words: &[u64]) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    words.hash(&mut h);
    h.finish()
}

/// Everything a frame depends on, for [`plan`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameInputs {
    /// The parameters.
    pub params: Params,
    /// A hash of the camera (view and projection).
    pub camera: u64,
    /// The mesh's identity (changes when another mesh is loaded).
    pub mesh: u64,
    /// The frame size in pixels.
    pub size: (u32, u32),
    /// The post chain runs as the fused kernel (in object space the fused variant runs the
    /// multipass chain, as the GPU renderer does).
    pub fused: bool,
}

impl FrameInputs {
    fn words(&self) -> FrameWords {
        let size = (u64::from(self.size.0) << 32) | u64::from(self.size.1);
        // The procedural textures are the seed's tile (`ProceduralTextures::tile`), whatever
        // the frame's size.
        let textures = hash_words(&[self.params.seed]);
        let object = self.params.pigment_space == PigmentSpace::Object;
        FrameWords {
            camera: self.camera,
            mesh: self.mesh,
            size,
            cull_back_faces: 0,
            textures: [textures; 3],
            // The object-space noise frame follows the mesh and the camera.
            object: (
                object,
                if object {
                    hash_words(&[self.camera, self.mesh])
                } else {
                    0
                },
            ),
        }
    }
}

/// What a frame does with each step, as [`plan`] predicts it and as the GPU renderer
/// reports it (`inkwash_gpu::FrameReport`).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Plan {
    /// Steps that run (their inputs or declared reads changed), in order.
    pub ran: Vec<&'static str>,
    /// Passes skipped because their parameters make them the identity.
    pub skipped: Vec<&'static str>,
    /// Steps whose cached output is reused.
    pub reused: Vec<&'static str>,
}

impl Plan {
    /// True when `step` runs.
    pub fn runs(&self, step: &str) -> bool {
        self.ran.contains(&step)
    }
}

/// The cache key of each step (`None` for a skipped pass), computed as the frame graph
/// computes it but from keys instead of versions: a step's key covers its declared reads,
/// its inputs' keys and the painted region.
fn step_keys(f: &FrameInputs) -> Vec<(&'static str, Option<u64>)> {
    let post = PostParams::<f32>::new(&f.params);
    let frame = f.words();
    let words_of = |pass: &Pass| {
        let mut w: Vec<u64> = pass.name.bytes().map(u64::from).collect();
        for read in pass.reads {
            dependency_words(read, &f.params, &post, &frame, &mut w);
        }
        w
    };
    // The painted region: the geometry's screen bounds (camera, mesh, size) grown by the
    // margin, as the GPU's frame graph keys it.
    let margin = painted_margin(spread_px(&post), post.wobble.abs(), f.size.0, f.size.1);
    let region = hash_words(&[frame.camera, frame.mesh, frame.size, u64::from(margin)]);
    let geometry = hash_words(&words_of(&GEOMETRY));
    let mut out: Vec<(&'static str, Option<u64>)> = vec![(GEOMETRY.name, Some(geometry))];
    let mut handles: Vec<(&'static str, u64)> = vec![(GEOMETRY.name, geometry)];
    // Each post pass of `passes` on the handles of its declared inputs (the last handle for
    // an input the kernel computed), as the frame graph's `post_step`.
    let steps = |passes: &[&'static Pass], out: &mut Vec<_>, handles: &mut Vec<(&'static str, u64)>| {
        for pass in passes {
            let inputs: Vec<u64> = pass
                .inputs
                .iter()
                .map(|name| handles.iter().rfind(|(n, _)| n == name).map_or(0, |h| h.1))
                .collect();
            if pass.is_identity(&post) {
                out.push((pass.name, None));
                handles.push((pass.name, inputs[0]));
                continue;
            }
            let mut w = words_of(pass);
            w.extend(&inputs);
            w.push(region);
            let key = hash_words(&w);
            out.push((pass.name, Some(key)));
            handles.push((pass.name, key));
        }
    };
    if f.fused && !frame.object.0 {
        // The passes outside the kernel as their own steps, and one step for the kernel:
        // the union of its passes' reads.
        let (before, after) = around_fused();
        steps(&before, &mut out, &mut handles);
        let start = handles.last().map_or(0, |h| h.1);
        let enabled = enabled_bits(&post) & fused_bits();
        let key = (enabled != 0).then(|| {
            let mut w = vec![start, u64::from(enabled), region];
            for pass in fused_passes() {
                w.extend(words_of(pass));
            }
            hash_words(&w)
        });
        out.push(("fused", key));
        for pass in fused_passes() {
            handles.push((pass.name, key.unwrap_or(start)));
        }
        steps(&after, &mut out, &mut handles);
        return out;
    }
    let all: Vec<&'static Pass> = post_passes().collect();
    steps(&all, &mut out, &mut handles);
    out
}

/// Predicts what the frame graph does when the inputs go from `previous` (the previous
/// frame; `None` for the first frame or after the renderer was rebuilt) to `now`: which steps
/// run, which passes are skipped as the identity, and which keep their cached output. GPU
/// free; the viewer shows it, and the tests hold it to the GPU renderer's own report.
///
/// A slider drag on paper strength, for example, reruns only `paper`: the geometry and the
/// other post passes are reused. (The final 8-bit conversion, `output`, follows whatever
/// changed and is not listed.)
pub fn plan(now: &FrameInputs, previous: Option<&FrameInputs>) -> Plan {
    let before = previous.map(step_keys);
    let mut plan = Plan::default();
    for (i, (name, key)) in step_keys(now).into_iter().enumerate() {
        match key {
            None => plan.skipped.push(name),
            Some(k) => {
                let was = before
                    .as_ref()
                    .and_then(|b| b.get(i))
                    .and_then(|(n, k)| (*n == name).then_some(*k));
                if was == Some(Some(k)) {
                    plan.reused.push(name);
                } else {
                    plan.ran.push(name);
                }
            }
        }
    }
    plan
}

#[cfg(test)]
mod tests;
