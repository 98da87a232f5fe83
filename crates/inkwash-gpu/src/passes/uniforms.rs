//! The uniform blocks, as `#[repr(C)]` structs laid out like their WGSL twins, and the
//! `ENABLE_*` bits (from the pass registry).

use super::*;

/// `PostUniforms.enabled` bit: the wobble is not the identity. WGSL: `ENABLE_WOBBLE`.
pub const ENABLE_WOBBLE: u32 = registry::WOBBLE.enable_bit;
/// `PostUniforms.enabled` bit: edge darkening is not the identity. WGSL: `ENABLE_EDGE`.
pub const ENABLE_EDGE: u32 = registry::EDGE.enable_bit;
/// `PostUniforms.enabled` bit: pigment is not the identity. WGSL: `ENABLE_PIGMENT`.
pub const ENABLE_PIGMENT: u32 = registry::PIGMENT.enable_bit;
/// `PostUniforms.enabled` bit: paper lighting is not the identity. WGSL: `ENABLE_PAPER`.
pub const ENABLE_PAPER: u32 = registry::PAPER.enable_bit;

/// The post passes' uniform block (WGSL `PostUniforms` in `common.wgsl`, 48 bytes): exactly
/// the sanitised [`PostParams<f32>`], plus the `enabled` bits.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PostUniforms {
    /// D.
    pub wobble: f32,
    /// 1 when centred.
    pub wobble_centred: u32,
    /// Edge threshold.
    pub edge_threshold: f32,
    /// Edge density.
    pub edge_density: f32,
    /// Turbulence β.
    pub turbulence_beta: f32,
    /// Dispersion β.
    pub dispersion_beta: f32,
    /// Paper strength s.
    pub paper_strength: f32,
    /// Sanitised texture scale.
    pub texture_scale: f32,
    /// Normalised paper light.
    pub paper_light: [f32; 3],
    /// `ENABLE_*` bits: which post passes run (the fused pass tests them).
    pub enabled: u32,
}

impl PostUniforms {
    /// The block for `p` with the given `ENABLE_*` bits.
    pub fn new(p: &PostParams<f32>, enabled: u32) -> Self {
        PostUniforms {
            wobble: p.wobble,
            wobble_centred: u32::from(p.wobble_centred),
            edge_threshold: p.edge_threshold,
            edge_density: p.edge_density,
            turbulence_beta: p.turbulence_beta,
            dispersion_beta: p.dispersion_beta,
            paper_strength: p.paper_strength,
            texture_scale: p.texture_scale,
            paper_light: p.paper_light,
            enabled,
        }
    }
}

/// The `ENABLE_*` bits of the passes that are not the identity under `p` (each pass's
/// [`registry::Pass::is_identity`]).
pub fn enabled_bits(p: &PostParams<f32>) -> u32 {
    registry::enabled_bits(p)
}

/// The region uniform of compute passes (`struct Region` in the compute shaders): the
/// rectangle `[origin, end)` to shade.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct RegionUniforms {
    /// Top-left pixel.
    pub origin: [u32; 2],
    /// One past the bottom-right pixel.
    pub end: [u32; 2],
}
