//! Bind group layouts as data: what each shader module's `@group(0)` holds, as the Rust
//! side creates it ([`LAYOUTS`], [`COMPUTE_LAYOUTS`]), checked against naga's reflection.

use super::*;

/// What one binding of a pass's bind group 0 is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BindingKind {
    /// `var<uniform>` of a struct of `size` bytes.
    Uniform {
        /// The struct's size in bytes (WGSL layout).
        size: u64,
    },
    /// `texture_2d<f32>`, read with `textureLoad` only (unfilterable-float sample type, so
    /// `rgba32float` works without `FLOAT32_FILTERABLE`).
    Texture,
    /// `texture_depth_2d`, read with `textureLoad` only (`depth.wgsl`'s depth buffer).
    Depth,
    /// `texture_2d<u32>`, read with `textureLoad` (`material.wgsl`'s control buffer).
    Uint,
    /// `var<storage, read>` of an array (`geometry.wgsl`'s paint textures), fragment stage.
    Storage,
}

/// One binding of group 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BindingLayout {
    /// `@binding(N)`.
    pub binding: u32,
    /// The WGSL variable name.
    pub name: &'static str,
    /// Its type.
    pub kind: BindingKind,
}

/// A shader module's interface as the Rust side creates it: entry points, colour targets and
/// the bindings of `@group(0)` (the only group used).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PassLayout {
    /// Pass name (`"wobble"`, …; `"copy"` and `"fused"` for the extra modules).
    pub name: &'static str,
    /// Shader file, e.g. `"wobble.wgsl"`.
    pub file: &'static str,
    /// Vertex entry point.
    pub vertex_entry: &'static str,
    /// Fragment entry points.
    pub fragment_entries: &'static [&'static str],
    /// Group 0, in binding order.
    pub bindings: &'static [BindingLayout],
}

/// Every module's layout, in pipeline order: the geometry pass, the post passes (derived
/// from the registry, [`post::layout`]), the split fused kernel's first pass, the fused
/// pass and the output copy.
pub static LAYOUTS: std::sync::LazyLock<Vec<PassLayout>> = std::sync::LazyLock::new(|| {
    let mut v = vec![geometry::LAYOUT];
    v.extend(post::POST_LAYOUTS.iter().copied());
    v.extend([
        *fused::split_wobble_layout(),
        fused::LAYOUT,
        copy::LAYOUT,
        copy::DEPTH_LAYOUT,
        material::LAYOUT,
    ]);
    v
});

/// A compute module's interface as the Rust side creates it: the entry point, the bindings
/// of `@group(0)` read by it (uniforms, sampled textures) and its write-only storage
/// textures, whose format is the intermediate format (substituted into the source, see
/// [`storage_format_source`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ComputeLayout {
    /// Pass name (`"fused"`).
    pub name: &'static str,
    /// Shader file, e.g. `"fused_compute.wgsl"`.
    pub file: &'static str,
    /// Compute entry point.
    pub entry: &'static str,
    /// `@workgroup_size` (x, y) of the entry point.
    pub workgroup_size: (u32, u32),
    /// Pixels per invocation (x, y): each invocation shades a block.
    pub block: (u32, u32),
    /// Uniform and sampled-texture bindings, in binding order.
    pub bindings: &'static [BindingLayout],
    /// Write-only storage textures `(binding, name)`, declared in the file as
    /// `texture_storage_2d<rgba16float, write>`.
    pub storage_textures: &'static [(u32, &'static str)],
}

/// Every compute module's layout.
pub const COMPUTE_LAYOUTS: &[ComputeLayout] = &[fused::COMPUTE_LAYOUT];

/// The post passes' uniform binding (binding 0 of every post pass).
pub(crate) const POST_UNIFORMS: BindingLayout = BindingLayout {
    binding: 0,
    name: "params",
    kind: BindingKind::Uniform {
        size: POST_UNIFORMS_SIZE,
    },
};

/// A `texture_2d<f32>` binding.
pub(crate) const fn texture(binding: u32, name: &'static str) -> BindingLayout {
    BindingLayout {
        binding,
        name,
        kind: BindingKind::Texture,
    }
}
