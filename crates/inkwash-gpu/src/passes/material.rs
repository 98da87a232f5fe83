//! Art direction per material: the composition of a post pass's run for one directed
//! material into the pass's output, at the pixels of the control buffer that hold its slot.
//!
//! Shader: `shaders/material.wgsl` (`fs_compose`). CPU mirror:
//! `inkwash_math::material::compose` (the semantics are documented there).

use super::{post_pass, texture, BindingKind, BindingLayout, PassLayout, Pipelines, Res, Target};
use crate::error::GpuError;

/// Bindings: `input` (the pass run with the material's parameters), `control` (the
/// geometry's control buffer, `r8uint`), `material` (the slot, [`SlotUniforms`]).
pub const LAYOUT: PassLayout = PassLayout {
    name: "material",
    file: "material.wgsl",
    vertex_entry: "vs_fullscreen",
    fragment_entries: &["fs_compose"],
    bindings: &[
        texture(0, "input"),
        BindingLayout {
            binding: 1,
            name: "control",
            kind: BindingKind::Uint,
        },
        BindingLayout {
            binding: 2,
            name: "material",
            kind: BindingKind::Uniform {
                size: std::mem::size_of::<SlotUniforms>() as u64,
            },
        },
    ],
};

/// WGSL `MaterialSlot`: the slot a composition draw writes.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct SlotUniforms {
    /// `[slot, 0, 0, 0]`.
    pub slot: [u32; 4],
}

/// Records one composition: `input`'s texels written into `target` (whose load op must be
/// `Load`, so its other texels are kept) where `control` holds the slot in `slot_ubo`.
pub(crate) fn encode_compose(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    input: &wgpu::TextureView,
    control: &wgpu::TextureView,
    slot_ubo: &wgpu::Buffer,
    target: Target<'_>,
) -> Result<(), GpuError> {
    post_pass(
        encoder,
        pipes,
        &LAYOUT,
        "fs_compose",
        &[Res::View(input), Res::View(control), Res::Buffer(slot_ubo)],
        target,
        None,
    )
}
