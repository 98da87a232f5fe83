//! Pigment: turbulence flow then dispersion (eq. 3.1 at the density of eq. 3.2).
//!
//! Shader: `shaders/pigment.wgsl` (`fs_main`: screen space, math in `pigment.lib.wgsl`:
//! `pigment_pixel`; `fs_object`: object space, `pigment_object_pixel` and its solid noise
//! in `pigment.wgsl`). CPU mirrors: `inkwash_math::pigment::pigment_pixel` and
//! `pigment_object_pixel`. Identity (skipped) when both β are 0. It binds the wobble pass's
//! output too: pixels whose *wobbled* colour is pure white are left alone.

use super::{post_pass, texture, BindingKind, BindingLayout, PassLayout, Pipelines, Res, Target, POST_UNIFORMS};
use crate::error::GpuError;
use inkwash_math::pigment::ObjectFrame;

/// Bindings: `params`, `input` (edge output), `wobbled` (wobble output), `turbulence_tex`,
/// `paper_tex`, `object_tex` (the geometry's object positions, `fs_object` only) and
/// `object_frame` (the [`ObjectUniforms`] block).
pub const LAYOUT: PassLayout = PassLayout {
    name: "pigment",
    file: "pigment.wgsl",
    vertex_entry: "vs_fullscreen",
    fragment_entries: &["fs_main", "fs_object"],
    bindings: &[
        POST_UNIFORMS,
        texture(1, "input"),
        texture(2, "wobbled"),
        texture(3, "turbulence_tex"),
        texture(4, "paper_tex"),
        texture(5, "object_tex"),
        BindingLayout {
            binding: 6,
            name: "object_frame",
            kind: BindingKind::Uniform {
                size: std::mem::size_of::<ObjectUniforms>() as u64,
            },
        },
    ],
};

/// The object-space noise frame (WGSL `ObjectUniforms` in `pigment.wgsl`, 32 bytes):
/// exactly [`ObjectFrame<f32>`].
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ObjectUniforms {
    /// Bounding-box centre.
    pub origin: [f32; 3],
    /// Texels per object unit.
    pub scale: f32,
    /// Turbulence noise seed.
    pub turbulence_seed: u32,
    /// Dispersion noise seed.
    pub dispersion_seed: u32,
    /// Padding to 16 bytes.
    pub pad: [u32; 2],
}

impl ObjectUniforms {
    /// The block of `f`.
    pub fn new(f: &ObjectFrame<f32>) -> Self {
        ObjectUniforms {
            origin: f.origin,
            scale: f.scale,
            turbulence_seed: f.turbulence_seed,
            dispersion_seed: f.dispersion_seed,
            pad: [0; 2],
        }
    }
}

/// The object-space inputs of the pass: the object position image and the frame uniform.
/// For the screen form (`fs_main`) any placeholder of the right kinds.
#[derive(Clone, Copy)]
pub(crate) struct ObjectBinding<'a> {
    /// `fs_object` (object space) instead of `fs_main`.
    pub object_space: bool,
    pub position: &'a wgpu::TextureView,
    pub frame: &'a wgpu::Buffer,
}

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
    object: ObjectBinding<'_>,
    target: Target<'_>,
) -> Result<(), GpuError> {
    post_pass(
        encoder,
        pipes,
        &LAYOUT,
        if object.object_space { "fs_object" } else { "fs_main" },
        &[
            Res::Buffer(params),
            Res::View(input),
            Res::View(wobbled),
            Res::View(turbulence),
            Res::View(paper),
            Res::View(object.position),
            Res::Buffer(object.frame),
        ],
        target,
    )
}
