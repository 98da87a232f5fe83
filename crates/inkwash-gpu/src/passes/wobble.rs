//! The wobble pass: the colour image resampled at `uv + paper(uv)·D`.
//!
//! Shader: `shaders/wobble.wgsl` (math in `common.wgsl`: `wobble_offset`, `wobble_pixel`).
//! CPU mirror: `inkwash_math::wobble::wobble_pixel`. Identity (skipped) when `D = 0`.

use super::{post_pass, texture, PassLayout, Pipelines, Res, Target, POST_UNIFORMS};
use crate::error::GpuError;

/// Bindings: `params`, `input` (the colour image), `paper_tex` (R8Unorm grain).
pub const LAYOUT: PassLayout = PassLayout {
    name: "wobble",
    file: "wobble.wgsl",
    vertex_entry: "vs_fullscreen",
    fragment_entries: &["fs_main"],
    bindings: &[POST_UNIFORMS, texture(1, "input"), texture(2, "paper_tex")],
};

/// Records the pass: `input` wobbled by `paper` into `target`.
pub(crate) fn encode(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    params: &wgpu::Buffer,
    input: &wgpu::TextureView,
    paper: &wgpu::TextureView,
    target: Target<'_>,
) -> Result<(), GpuError> {
    post_pass(
        encoder,
        pipes,
        &LAYOUT,
        "fs_main",
        &[Res::Buffer(params), Res::View(input), Res::View(paper)],
        target,
    )
}
