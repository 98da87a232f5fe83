//! The fused post pass: wobble, edge, pigment and paper in one pass.
//!
//! Two implementations of one computation, both built from the same `common.wgsl` functions
//! as the separate passes and making the same identity skips (the `enabled` bits of
//! [`super::PostUniforms`]), so they equal the multipass chain by construction:
//!
//! - the split kernel (`FusedKernel::Split`, the default): `wobble.wgsl` into an internal
//!   `rgba32float` image (exact f32), then `shaders/fused.wgsl`'s `fs_after_wobble`, which is
//!   `fs_main` with the wobble bit off: the wobble once per pixel instead of 9 times.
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
/// `normals_tex`, `intensity_tex` (read by `fs_after_wobble` only).
pub const LAYOUT: PassLayout = PassLayout {
    name: "fused",
    file: "fused.wgsl",
    vertex_entry: "vs_fullscreen",
    fragment_entries: &["fs_main", "fs_after_wobble", "fs_after_input"],
    bindings: &[
        POST_UNIFORMS,
        texture(1, "input"),
        texture(2, "paper_tex"),
        texture(3, "turbulence_tex"),
        texture(4, "normals_tex"),
        texture(5, "intensity_tex"),
    ],
};

/// Records the pass: entry `fs_main` (the whole chain), or the split kernel's second pass:
/// `fs_after_wobble` (`input` and `intensity` are the wobble pass's `fs_with_intensity`
/// images) or `fs_after_input` (the wobble is the identity). `intensity` is bound only for
/// `fs_after_wobble` (the others get `input` there and do not read it).
#[allow(clippy::too_many_arguments)]
pub(crate) fn encode(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    entry: &'static str,
    params: &wgpu::Buffer,
    input: &wgpu::TextureView,
    paper: &wgpu::TextureView,
    turbulence: &wgpu::TextureView,
    normals: &wgpu::TextureView,
    intensity: Option<&wgpu::TextureView>,
    direct: bool,
    target: Target<'_>,
) -> Result<(), GpuError> {
    let overrides = super::Overrides {
        direct_output: direct,
        ..pipes.overrides_now()
    };
    super::post_pass(
        encoder,
        pipes,
        &LAYOUT,
        entry,
        &[
            Res::Buffer(params),
            Res::View(input),
            Res::View(paper),
            Res::View(turbulence),
            Res::View(normals),
            Res::View(intensity.unwrap_or(input)),
        ],
        target,
        Some(overrides),
    )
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

/// Records the compute implementation over `target.rect`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn encode_compute(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    params: &wgpu::Buffer,
    input: &wgpu::TextureView,
    paper: &wgpu::TextureView,
    turbulence: &wgpu::TextureView,
    normals: &wgpu::TextureView,
    target: ComputeTarget<'_>,
) -> Result<(), GpuError> {
    compute_pass(
        encoder,
        pipes,
        &COMPUTE_LAYOUT,
        &[
            Res::Buffer(params),
            Res::View(input),
            Res::View(paper),
            Res::View(turbulence),
            Res::View(normals),
        ],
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

/// Records `wobble.wgsl`'s entry `fs_with_intensity`, the split fused kernel's first pass: the wobbled colour
/// into `color` (rgba32float) and its intensity, an f32 carried by an Rgba8Unorm texel, into
/// `intensity`, inside `scissor`; each starts with its load op of `loads` (outside the
/// region, white and [`intensity_one`]).
#[allow(clippy::too_many_arguments)]
pub(crate) fn encode_split_wobble(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    params: &wgpu::Buffer,
    input: &wgpu::TextureView,
    paper: &wgpu::TextureView,
    color: (&wgpu::TextureView, wgpu::TextureFormat),
    intensity: &wgpu::TextureView,
    loads: [wgpu::LoadOp<wgpu::Color>; 2],
    scissor: &[super::Rect],
    timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> Result<(), GpuError> {
    let layout = split_wobble_layout();
    let pipeline = pipes.pipeline(
        layout,
        "fs_with_intensity",
        &[color.1, wgpu::TextureFormat::Rgba8Unorm],
        Depth::Off,
        false,
        None,
    )?;
    let bgl = pipes.bind_group_layout(layout);
    let bg = super::bind_group(
        &pipes.ctx.device,
        &bgl,
        layout,
        &[Res::Buffer(params), Res::View(input), Res::View(paper)],
    );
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
