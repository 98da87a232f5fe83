//! The pigment pass's object-space binding: the noise frame uniform ([`ObjectUniforms`],
//! WGSL `ObjectUniforms` in `shaders/pigment.wgsl`) and the object positions bound with it.
//! The pass itself (turbulence flow then dispersion, eq. 3.1 at the density of eq. 3.2) is
//! derived from the registry like every post pass ([`super::post`]): `fs_main` in screen
//! space (`pigment.lib.wgsl`'s `pigment_pixel`), `fs_object` in object space
//! (`pigment_object_pixel` and its solid noise in `pigment.wgsl`). CPU mirrors:
//! `inkwash_math::pigment::pigment_pixel` and `pigment_object_pixel`. Identity (skipped)
//! when both β are 0. It binds the wobble pass's output too (`wobble_out`): pixels whose
//! *wobbled* colour is pure white are left alone.

use inkwash_math::pigment::ObjectFrame;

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
