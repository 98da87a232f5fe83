//! Edge darkening of the wobbled image.
//!
//! Shader: `shaders/edge.wgsl` (math in `edge.lib.wgsl`: `edge_measure`, `edge_darken`,
//! `edge_pixel`). CPU mirror: `inkwash_math::edge::edge_pixel`. Identity (skipped) when
//! `edge_density = 1`.

use super::{post_pass, texture, PassLayout, Pipelines, Res, Target, POST_UNIFORMS};
use crate::error::GpuError;

/// Bindings: `params`, `input` (the wobble pass's output).
pub const LAYOUT: PassLayout = PassLayout {
    name: "edge",
    file: "edge.wgsl",
    vertex_entry: "vs_fullscreen",
    fragment_entries: &["fs_main"],
    bindings: &[POST_UNIFORMS, texture(1, "input")],
};

/// Records the pass: `input` edge-darkened into `target`.
pub(crate) fn encode(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    params: &wgpu::Buffer,
    input: &wgpu::TextureView,
    target: Target<'_>,
) -> Result<(), GpuError> {
    post_pass(
        encoder,
        pipes,
        &LAYOUT,
        "fs_main",
        &[Res::Buffer(params), Res::View(input)],
        target,
    )
}
