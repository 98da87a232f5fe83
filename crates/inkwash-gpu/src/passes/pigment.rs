//! Pigment: turbulence flow then dispersion (eq. 3.1 at the density of eq. 3.2).
//!
//! Shader: `shaders/pigment.wgsl` (math in `common.wgsl`: `pigment_pixel`). CPU mirror:
//! `inkwash_math::pigment::pigment_pixel`. Identity (skipped) when both β are 0. It binds
//! the wobble pass's output too: pixels whose *wobbled* colour is pure white are left alone.

use super::{post_pass, texture, PassLayout, Pipelines, Res, Target, POST_UNIFORMS};
use crate::error::GpuError;

/// Bindings: `params`, `input` (edge output), `wobbled` (wobble output), `turbulence_tex`,
/// `paper_tex`.
pub const LAYOUT: PassLayout = PassLayout {
    name: "pigment",
    file: "pigment.wgsl",
    vertex_entry: "vs_fullscreen",
    fragment_entries: &["fs_main"],
    bindings: &[
        POST_UNIFORMS,
        texture(1, "input"),
        texture(2, "wobbled"),
        texture(3, "turbulence_tex"),
        texture(4, "paper_tex"),
    ],
};

/// Records the pass.
#[allow(clippy::too_many_arguments)]
pub(crate) fn encode(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    params: &wgpu::Buffer,
    input: &wgpu::TextureView,
    wobbled: &wgpu::TextureView,
    turbulence: &wgpu::TextureView,
    paper: &wgpu::TextureView,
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
            Res::View(wobbled),
            Res::View(turbulence),
            Res::View(paper),
        ],
        target,
    )
}
