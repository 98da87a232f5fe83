//! Paper normal-map lighting.
//!
//! Shader: `shaders/paper.wgsl` (math in `paper.lib.wgsl`: `paper_light`, `paper_pixel`). CPU
//! mirror: `inkwash_math::paper::paper_pixel`. Identity (skipped) when the strength is 0.

use super::{post_pass, texture, PassLayout, Pipelines, Res, Target, POST_UNIFORMS};
use crate::error::GpuError;

/// Bindings: `params`, `input` (pigment output), `normals_tex` (Rgba8Unorm normal map).
pub const LAYOUT: PassLayout = PassLayout {
    name: "paper",
    file: "paper.wgsl",
    vertex_entry: "vs_fullscreen",
    fragment_entries: &["fs_main"],
    bindings: &[POST_UNIFORMS, texture(1, "input"), texture(2, "normals_tex")],
};

/// Records the pass.
pub(crate) fn encode(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    params: &wgpu::Buffer,
    input: &wgpu::TextureView,
    normals: &wgpu::TextureView,
    target: Target<'_>,
) -> Result<(), GpuError> {
    post_pass(
        encoder,
        pipes,
        &LAYOUT,
        "fs_main",
        &[Res::Buffer(params), Res::View(input), Res::View(normals)],
        target,
    )
}
