//! The fused post pass: wobble, edge, pigment and paper in one pass.
//!
//! Shader: `shaders/fused.wgsl`, built from the same `common.wgsl` functions as the separate
//! passes and making the same identity skips (the `enabled` bits of
//! [`super::PostUniforms`]), so it equals the multipass chain by construction. CPU mirror:
//! `inkwash_math::reference::post_process` (before its final clamp).

use super::{post_pass, texture, PassLayout, Pipelines, Res, Target, POST_UNIFORMS};
use crate::error::GpuError;

/// Bindings: `params`, `input` (the colour image), `paper_tex`, `turbulence_tex`,
/// `normals_tex`.
pub const LAYOUT: PassLayout = PassLayout {
    name: "fused",
    file: "fused.wgsl",
    vertex_entry: "vs_fullscreen",
    fragment_entries: &["fs_main"],
    bindings: &[
        POST_UNIFORMS,
        texture(1, "input"),
        texture(2, "paper_tex"),
        texture(3, "turbulence_tex"),
        texture(4, "normals_tex"),
    ],
};

/// Records the pass.
#[allow(clippy::too_many_arguments)]
pub(crate) fn encode(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    params: &wgpu::Buffer,
    input: &wgpu::TextureView,
    paper: &wgpu::TextureView,
    turbulence: &wgpu::TextureView,
    normals: &wgpu::TextureView,
    target: Target<'_>,
) -> Result<(), GpuError> {
    post_pass(
        encoder,
        pipes,
        &LAYOUT,
        "fs_main",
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
