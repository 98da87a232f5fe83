//! The fused post pass: wobble, edge, pigment and paper in one pass.
//!
//! Two implementations of one computation, both built from the same `common.wgsl` functions
//! as the separate passes and making the same identity skips (the `enabled` bits of
//! [`super::PostUniforms`]), so they equal the multipass chain by construction:
//!
//! - the split kernel (`FusedKernel::Split`, the default): `wobble.wgsl` into an internal
//!   `rgba32float` image (exact f32), then `shaders/fused.wgsl`'s `fs_after_wobble`, which is
//!   `fs_main` with the wobble bit off: the wobble once per pixel instead of 9 times. Where
//!   the device renders to `rgba32float`, both read the static factors precomputed by
//!   `fs_factors` ([`encode_factors`], `inkwash_math::factors`): `fs_wobble_by_factors` takes
//!   the wobble pass's place, and the second pass runs with the `FACTORS` override.
//! - `shaders/fused_compute.wgsl` ([`COMPUTE_LAYOUT`], `FusedKernel::Compute`): each
//!   invocation shades a 4×4 block, computing the wobble once per block texel plus a 1-texel
//!   ring and reading the edge neighbourhoods from registers.
//! - `shaders/fused.wgsl`'s `fs_main` ([`LAYOUT`], `FusedKernel::Fragment`): one fragment
//!   per pixel, the wobble recomputed for each of the edge detector's 9 neighbours.
//!
//! CPU mirror: `inkwash_math::reference::post_process` (before its final clamp).

use super::{
    compute_pass, texture, BindingKind, BindingLayout, ComputeLayout, ComputeTarget, Depth, PassLayout, Pipelines,
    RegionUniforms, Res, Target, POST_UNIFORMS,
};
use crate::error::GpuError;

/// Bindings: `params`, `input` (the colour image), `paper_tex`, `turbulence_tex`,
/// `normals_tex`, `intensity_tex` (read by `fs_after_wobble` only), `factors_tex` (read by
/// `fs_wobble_by_factors`, and by the second pass with the `FACTORS` override).
pub const LAYOUT: PassLayout = PassLayout {
    name: "fused",
    file: "fused.wgsl",
    vertex_entry: "vs_fullscreen",
    fragment_entries: &[
        "fs_main",
        "fs_after_wobble",
        "fs_after_input",
        "fs_factors",
        "fs_wobble_by_factors",
    ],
    bindings: &[
        POST_UNIFORMS,
        texture(1, "input"),
        texture(2, "paper_tex"),
        texture(3, "turbulence_tex"),
        texture(4, "normals_tex"),
        texture(5, "intensity_tex"),
        texture(6, "factors_tex"),
    ],
};

/// The effect textures a fused entry samples, and the precomputed static factors
/// (`None`: the kernel computes them itself).
#[derive(Clone, Copy)]
pub(crate) struct FusedTextures<'a> {
    pub paper: &'a wgpu::TextureView,
    pub turbulence: &'a wgpu::TextureView,
    pub normals: &'a wgpu::TextureView,
    pub factors: Option<&'a wgpu::TextureView>,
}

/// Records the pass: entry `fs_main` (the whole chain), or the split kernel's second pass:
/// `fs_after_wobble` (`input` and `intensity` are the first pass's images) or
/// `fs_after_input` (the wobble is the identity), each reading the precomputed static
/// factors when `tex.factors` is given (the `FACTORS` override); or `fs_factors`, the
/// factors themselves. `intensity` is bound only for `fs_after_wobble` (the others get
/// `input` there and do not read it).
#[allow(clippy::too_many_arguments)]
pub(crate) fn encode(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    entry: &'static str,
    params: &wgpu::Buffer,
    input: &wgpu::TextureView,
    tex: FusedTextures<'_>,
    intensity: Option<&wgpu::TextureView>,
    direct: bool,
    target: Target<'_>,
) -> Result<(), GpuError> {
    let overrides = super::Overrides {
        direct_output: direct,
        factors: tex.factors.is_some(),
        ..pipes.overrides_now()
    };
    super::post_pass(
        encoder,
        pipes,
        &LAYOUT,
        entry,
        &resources(params, input, tex, intensity),
        target,
        Some(overrides),
    )
}

/// [`LAYOUT`]'s resources, in binding order (`input` where an image is not read).
fn resources<'a>(
    params: &'a wgpu::Buffer,
    input: &'a wgpu::TextureView,
    tex: FusedTextures<'a>,
    intensity: Option<&'a wgpu::TextureView>,
) -> [Res<'a>; 7] {
    [
        Res::Buffer(params),
        Res::View(input),
        Res::View(tex.paper),
        Res::View(tex.turbulence),
        Res::View(tex.normals),
        Res::View(intensity.unwrap_or(input)),
        Res::View(tex.factors.unwrap_or(input)),
    ]
}

/// Records `fs_factors`: the static factors (`inkwash_math::factors::static_factors`) into
/// `target` (`rgba32float`), inside its scissor. `input` is any texture of the frame (it
/// is bound, not read).
pub(crate) fn encode_factors(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    params: &wgpu::Buffer,
    input: &wgpu::TextureView,
    tex: FusedTextures<'_>,
    target: Target<'_>,
) -> Result<(), GpuError> {
    let tex = FusedTextures { factors: None, ..tex };
    encode(encoder, pipes, "fs_factors", params, input, tex, None, false, target)
}

/// The compute implementation: bindings `params`, `input`, `paper_tex`, `turbulence_tex`,
/// `normals_tex`, `region` ([`RegionUniforms`]) and the storage texture `output`.
pub const COMPUTE_LAYOUT: ComputeLayout = ComputeLayout {
    name: "fused",
    file: "fused_compute.wgsl",
    entry: "cs_main",
    workgroup_size: (8, 8),
    block: (4, 4),
    bindings: &[
        POST_UNIFORMS,
        texture(1, "input"),
        texture(2, "paper_tex"),
        texture(3, "turbulence_tex"),
        texture(4, "normals_tex"),
        BindingLayout {
            binding: 5,
            name: "region",
            kind: BindingKind::Uniform {
                size: std::mem::size_of::<RegionUniforms>() as u64,
            },
        },
    ],
    storage_textures: &[(6, "output")],
};

/// Records the compute implementation over `target.rect`: [`resources`]' first five, the
/// bindings it shares with [`LAYOUT`] (the kernel computes its factors itself).
pub(crate) fn encode_compute(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    params: &wgpu::Buffer,
    input: &wgpu::TextureView,
    tex: FusedTextures<'_>,
    target: ComputeTarget<'_>,
) -> Result<(), GpuError> {
    compute_pass(
        encoder,
        pipes,
        &COMPUTE_LAYOUT,
        &resources(params, input, tex, None)[..5],
        target,
    )
}

/// The split kernel's first pass: `wobble.wgsl` (the wobble pass's derived layout, see
/// [`super::post`]) with its entry `fs_with_intensity`.
pub fn split_wobble_layout() -> &'static PassLayout {
    static LAYOUT: std::sync::LazyLock<PassLayout> = std::sync::LazyLock::new(|| PassLayout {
        fragment_entries: &["fs_with_intensity"],
        ..*super::post::layout(&inkwash_math::registry::WOBBLE)
    });
    &LAYOUT
}

/// White's intensity 1.0 as the clear colour of the split kernel's intensity image: the bytes
/// 00 00 80 3f, as `encode_f32_unorm8` writes them.
pub(crate) fn intensity_one() -> wgpu::Color {
    let one = 1.0f32.to_bits().to_le_bytes().map(|b| (f64::from(b) + 0.25) / 255.0);
    wgpu::Color {
        r: one[0],
        g: one[1],
        b: one[2],
        a: one[3],
    }
}

/// Records the split fused kernel's first pass: the wobbled colour into `color`
/// (rgba32float) and its intensity, an f32 carried by an Rgba8Unorm texel, into
/// `intensity`, inside `scissor`; each starts with its load op of `loads` (outside the
/// region, white and [`intensity_one`]). It is `wobble.wgsl`'s entry `fs_with_intensity`,
/// or with `tex.factors` `fused.wgsl`'s `fs_wobble_by_factors`, which reads the wobble
/// offset precomputed.
#[allow(clippy::too_many_arguments)]
pub(crate) fn encode_split_wobble(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    params: &wgpu::Buffer,
    input: &wgpu::TextureView,
    tex: FusedTextures<'_>,
    color: (&wgpu::TextureView, wgpu::TextureFormat),
    intensity: &wgpu::TextureView,
    loads: [wgpu::LoadOp<wgpu::Color>; 2],
    scissor: &[super::Rect],
    timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> Result<(), GpuError> {
    let by_factors = tex.factors.is_some();
    let (layout, entry) = if by_factors {
        (&LAYOUT, "fs_wobble_by_factors")
    } else {
        (split_wobble_layout(), "fs_with_intensity")
    };
    let targets = [color.1, wgpu::TextureFormat::Rgba8Unorm];
    let pipeline = pipes.pipeline(layout, entry, &targets, Depth::Off, false, None)?;
    let bgl = pipes.bind_group_layout(layout);
    let all = resources(params, input, tex, None);
    let res: &[Res<'_>] = if by_factors {
        &all
    } else {
        &[Res::Buffer(params), Res::View(input), Res::View(tex.paper)]
    };
    let bg = super::bind_group(&pipes.ctx.device, &bgl, layout, res);
    let attachments = [
        Some(wgpu::RenderPassColorAttachment {
            view: color.0,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: loads[0],
                store: wgpu::StoreOp::Store,
            },
        }),
        Some(wgpu::RenderPassColorAttachment {
            view: intensity,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: loads[1],
                store: wgpu::StoreOp::Store,
            },
        }),
    ];
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("fused wobble"),
        color_attachments: &attachments,
        depth_stencil_attachment: None,
        timestamp_writes: timestamps,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    super::draw_in(&mut pass, &pipeline, &bg, scissor);
    Ok(())
}
