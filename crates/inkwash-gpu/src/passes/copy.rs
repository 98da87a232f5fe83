//! Plain `textureLoad` copies: the final float → `Rgba8Unorm` output conversion (with the
//! final clamp of `inkwash_math::reference::post_process`) and the copy floor that
//! performance is measured against.
//!
//! Shader: `shaders/copy.wgsl` (`fs_output`, `fs_copy`); `shaders/depth.wgsl` (`fs_depth`,
//! the depth buffer as the `r32float` image that the passes binding `depth` read).

use super::{post_pass, texture, PassLayout, Pipelines, Res, Target};
use crate::error::GpuError;

/// Bindings: `input`.
pub const LAYOUT: PassLayout = PassLayout {
    name: "copy",
    file: "copy.wgsl",
    vertex_entry: "vs_fullscreen",
    fragment_entries: &["fs_copy", "fs_output"],
    bindings: &[texture(0, "input")],
};

/// Bindings: `depth` (the geometry's `Depth32Float` buffer).
pub const DEPTH_LAYOUT: PassLayout = PassLayout {
    name: "depth",
    file: "depth.wgsl",
    vertex_entry: "vs_fullscreen",
    fragment_entries: &["fs_depth"],
    bindings: &[super::BindingLayout {
        binding: 0,
        name: "depth",
        kind: super::BindingKind::Depth,
    }],
};

/// The format of the depth image that `encode_depth` writes.
pub const DEPTH_COPY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;

/// Records the depth copy: the depth buffer `depth` written into `target`
/// ([`DEPTH_COPY_FORMAT`]), texel for texel.
pub(crate) fn encode_depth(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    depth: &wgpu::TextureView,
    target: Target<'_>,
) -> Result<(), GpuError> {
    post_pass(
        encoder,
        pipes,
        &DEPTH_LAYOUT,
        "fs_depth",
        &[Res::View(depth)],
        target,
        None,
    )
}

/// Records the output conversion: `clamp01_3(input)` written to `target` (normally
/// `Rgba8Unorm`, whose conversion rounds to nearest like `reference::to_unorm8`).
pub(crate) fn encode_output(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    input: &wgpu::TextureView,
    target: Target<'_>,
) -> Result<(), GpuError> {
    post_pass(encoder, pipes, &LAYOUT, "fs_output", &[Res::View(input)], target, None)
}

/// Records the copy floor: `input` copied texel for texel into `target`.
pub(crate) fn encode_copy(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    input: &wgpu::TextureView,
    target: Target<'_>,
) -> Result<(), GpuError> {
    post_pass(encoder, pipes, &LAYOUT, "fs_copy", &[Res::View(input)], target, None)
}
