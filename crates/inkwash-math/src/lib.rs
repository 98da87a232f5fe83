//! # inkwash-math
//!
//! The effect math of inkwash: one pure, total function per formula, the procedural
//! textures, and the CPU reference renderer.
//!
//! Every function here is generic over [`Float`] (`f32`, what the GPU computes; `f64`, the
//! reference that error is measured against) and has a WGSL twin of the same name in
//! `shaders/`. The modules are named like the passes: [`geometry`] ↔ `geometry.wgsl`,
//! [`abstraction`] ↔ `abstraction.wgsl`, [`bleeding`] ↔ `bleeding.wgsl`, [`gaps_overlaps`] ↔ `gaps_overlaps.wgsl`,
//! [`ink_diffusion`] ↔ `ink_diffusion.wgsl`, [`granulation`] ↔ `granulation.wgsl`,
//! [`dry_brush`] ↔ `dry_brush.wgsl`, [`wobble`] ↔ `wobble.wgsl`, [`edge`] ↔ `edge.wgsl`,
//! [`pigment`] ↔ `pigment.wgsl`, [`paper`] ↔ `paper.wgsl`, and [`common`] ↔ `common.wgsl`.
//!
//! **Architecture Invariant:** this crate never depends on wgpu. It depends on glam and
//! rayon only (serde behind the `serde` feature, for presets).
//!
//! See [`common`] for the exact conventions: texel centres, addressing, manual bilinear
//! filtering, and NaN handling.

pub mod abstraction;
pub mod bleeding;
pub mod common;
pub mod dry_brush;
pub mod edge;
pub mod factors;
pub mod flicker;
pub mod float;
pub mod gaps_overlaps;
pub mod geometry;
pub mod granulation;
pub mod image;
pub mod ink_diffusion;
pub mod material;
pub mod paper;
pub mod params;
pub mod pigment;
pub mod post;
pub mod raster;
pub mod reference;
pub mod registry;
pub mod texture;
pub mod wobble;

pub use common::{darken, density, intensity};
pub use edge::edge_measure;
pub use float::Float;
pub use geometry::{cel, ink};
pub use image::Image;
pub use paper::paper_light;
pub use params::{Params, Style};
pub use wobble::wobble_uv;

/// The names of the passes, in pipeline order (derived from [`registry::PASSES`]). Each has
/// `shaders/<name>.wgsl`, a module of this crate of the same name, and goldens.
pub const PASSES: &[&str] = &registry::PASS_NAMES;
