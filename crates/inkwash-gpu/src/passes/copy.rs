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

/// How the depth image that the passes binding `depth` read is stored. They read it as
/// `r + g` (`shaders/bleeding.wgsl`'s `depth_at`), which is the depth itself either way.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DepthCopy {
    /// `R32Float`, the depth exactly (its `g` reads 0), copied from the depth buffer by
    /// [`encode_depth`] before the first pass that reads it. Every device that renders to it.
    R32,
    /// `Rgba16Float`, written by the geometry pass itself (its `fs_depth_split` draw, since
    /// GL's shaders cannot `textureLoad` a depth texture): `r` the depth cut to a half
    /// float's 11 significant bits (its low 13 mantissa bits cleared), `g` the remainder
    /// (below 2⁻¹¹ of the depth), rounded to a half float: their sum is within 2⁻²² of the
    /// depth. For devices that cannot render to `R32Float` (GL on llvmpipe).
    SplitF16,
}

impl DepthCopy {
    /// The one a device with `renders_r32` (can it render to `R32Float`?) uses.
    pub fn for_device(renders_r32: bool) -> DepthCopy {
        if renders_r32 {
            DepthCopy::R32
        } else {
            DepthCopy::SplitF16
        }
    }

    /// Its texture format.
    pub fn format(self) -> wgpu::TextureFormat {
        match self {
            DepthCopy::R32 => wgpu::TextureFormat::R32Float,
            DepthCopy::SplitF16 => wgpu::TextureFormat::Rgba16Float,
        }
    }

    /// Appends the texel bytes of depth `z` to `out` (an upload of a given depth).
    pub fn push_texel(self, z: f32, out: &mut Vec<u8>) {
        match self {
            DepthCopy::R32 => out.extend_from_slice(&z.to_le_bytes()),
            DepthCopy::SplitF16 => {
                let cut = f32::from_bits(z.to_bits() & 0xffff_e000);
                let parts = [cut, z - cut, 0.0, 1.0].map(half::f16::from_f32);
                out.extend(parts.iter().flat_map(|h| h.to_le_bytes()));
            }
        }
    }

    /// Bytes per texel of its format.
    pub fn texel_bytes(self) -> u32 {
        self.format().block_copy_size(None).expect("a colour format")
    }
}

/// Records the depth copy: the depth buffer `depth` written into `target`
/// ([`DepthCopy::R32`]), texel for texel.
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
