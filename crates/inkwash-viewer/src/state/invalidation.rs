//! What a change of state reruns: [`FrameInputs`], the inputs that changed, and
//! [`predict`], the frame graph's invalidation computed from the UI state.

use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};

use inkwash_gpu::Variant;
use inkwash_math::post::PostParams;
use inkwash_math::Params;

use super::ParamKey;

/// Everything a frame depends on, for predicting what the frame graph reruns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameInputs {
    /// The effective parameters ([`UiState::effective`]).
    pub params: Params,
    /// A hash of the camera (view and projection).
    pub camera: u64,
    /// The mesh's identity (changes when another mesh is loaded).
    pub mesh: u64,
    /// The frame size in pixels.
    pub size: (u32, u32),
    /// Multipass or fused.
    pub variant: Variant,
}

/// The graph's input names that differ between two frames' inputs, as named in
/// [`inkwash_gpu::graph::PASS_DEPENDENCIES`] (`camera`, `mesh`, `size`, `textures` for the
/// seed, and the parameter names).
pub fn changed_inputs(old: &FrameInputs, new: &FrameInputs) -> Vec<&'static str> {
    let mut out: Vec<&'static str> = Vec::new();
    for key in ParamKey::ALL {
        if key.differs(&old.params, &new.params) {
            out.push(key.graph_input());
        }
    }
    if old.camera != new.camera {
        out.push("camera");
    }
    if old.mesh != new.mesh {
        out.push("mesh");
    }
    if old.size != new.size {
        out.push("size");
        // New procedural textures are generated at the new size.
        out.push("textures");
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// What a frame does with each pass, as predicted by [`predict`] and as reported by the GPU
/// renderer (`inkwash_gpu::FrameReport`).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Invalidation {
    /// Passes that rerun (their inputs or parameters changed).
    pub rerun: Vec<&'static str>,
    /// Passes skipped because their parameters make them the identity.
    pub skipped: Vec<&'static str>,
    /// Passes whose cached output is reused.
    pub reused: Vec<&'static str>,
}

impl Invalidation {
    /// A pass that reruns.
    pub fn reruns(&self, pass: &str) -> bool {
        self.rerun.contains(&pass)
    }
}

fn hash_of(parts: &[u64]) -> u64 {
    let mut h = DefaultHasher::new();
    parts.hash(&mut h);
    h.finish()
}

fn bits(x: f32) -> u64 {
    u64::from(x.to_bits())
}

/// The cache key of each pass output (or `None` for a skipped pass) and the handle it leaves
/// for the next pass, mirroring `inkwash_gpu::graph`: each key covers the pass's input
/// handles and exactly the parameters listed in `PASS_DEPENDENCIES`; a skipped pass passes
/// its input handle through.
fn pass_keys(f: &FrameInputs) -> Vec<(&'static str, Option<u64>)> {
    let p = &f.params;
    let post = PostParams::<f32>::new(p);
    let size = (u64::from(f.size.0) << 32) | u64::from(f.size.1);
    let textures = hash_of(&[p.seed, size]);
    let geo = hash_of(&[
        1,
        p.style as u64,
        hash_of(&p.color.map(bits)),
        hash_of(&p.light.map(bits)),
        hash_of(&p.cel_thresholds.map(bits)),
        hash_of(&p.cel_scales.map(bits)),
        bits(p.silhouette_width),
        bits(p.ink_darkness),
        // Object space adds the object-position target.
        u64::from(p.pigment_space == inkwash_math::params::PigmentSpace::Object),
        f.camera,
        f.mesh,
        size,
    ]);
    // The painted region: the geometry's screen bounds grown by the wobble reach.
    let region = hash_of(&[f.camera, f.mesh, size, bits(post.wobble)]);
    let paper_key = hash_of(&[
        bits(post.paper_strength),
        hash_of(&post.paper_light.map(bits)),
        bits(post.texture_scale),
        textures,
    ]);
    let mut out = vec![("geometry", Some(geo))];
    // In object space the fused variant falls back to the multipass chain.
    let object = p.pigment_space == inkwash_math::params::PigmentSpace::Object;
    let variant = if object { Variant::Multipass } else { f.variant };
    match variant {
        Variant::Multipass => {
            let wobble = (!post.wobble_is_identity()).then(|| {
                hash_of(&[
                    2,
                    geo,
                    bits(post.wobble),
                    u64::from(post.wobble_centred),
                    bits(post.texture_scale),
                    textures,
                    region,
                ])
            });
            let wob_h = wobble.unwrap_or(geo);
            let edge = (!post.edge_is_identity())
                .then(|| hash_of(&[3, wob_h, bits(post.edge_threshold), bits(post.edge_density), region]));
            let edge_h = edge.unwrap_or(wob_h);
            let pigment = (!post.pigment_is_identity()).then(|| {
                hash_of(&[
                    4,
                    edge_h,
                    wob_h,
                    bits(post.turbulence_beta),
                    bits(post.dispersion_beta),
                    bits(post.texture_scale),
                    textures,
                    region,
                    u64::from(object),
                ])
            });
            let pig_h = pigment.unwrap_or(edge_h);
            let paper = (!post.paper_is_identity()).then(|| hash_of(&[5, pig_h, paper_key, region]));
            out.extend([
                ("wobble", wobble),
                ("edge", edge),
                ("pigment", pigment),
                ("paper", paper),
            ]);
        }
        Variant::Fused => {
            let all_identity = post.wobble_is_identity()
                && post.edge_is_identity()
                && post.pigment_is_identity()
                && post.paper_is_identity();
            let fused = (!all_identity).then(|| {
                hash_of(&[
                    6,
                    geo,
                    u64::from(post.wobble_is_identity()),
                    u64::from(post.edge_is_identity()),
                    u64::from(post.pigment_is_identity()),
                    u64::from(post.paper_is_identity()),
                    bits(post.wobble),
                    u64::from(post.wobble_centred),
                    bits(post.edge_threshold),
                    bits(post.edge_density),
                    bits(post.turbulence_beta),
                    bits(post.dispersion_beta),
                    paper_key,
                    region,
                ])
            });
            out.push(("fused", fused));
        }
    }
    out
}

/// Predicts what the frame graph does when the inputs go from `old` (the previous frame;
/// `None` for the first frame or after the renderer was rebuilt) to `new`: which passes
/// rerun, which are skipped as the identity, and which keep their cached output.
///
/// A slider drag on paper strength, for example, reruns only `paper`: the geometry and the
/// other post passes are reused. (The final 8-bit conversion, `output`, follows whatever
/// changed and is not listed.)
pub fn predict(old: Option<&FrameInputs>, new: &FrameInputs) -> Invalidation {
    let before = old.map(pass_keys);
    let mut inv = Invalidation::default();
    for (i, (name, key)) in pass_keys(new).into_iter().enumerate() {
        match key {
            None => inv.skipped.push(name),
            Some(k) => {
                let was = before
                    .as_ref()
                    .and_then(|b| b.get(i))
                    .and_then(|(n, k)| (*n == name).then_some(*k));
                if was == Some(Some(k)) {
                    inv.reused.push(name)
                } else {
                    inv.rerun.push(name)
                }
            }
        }
    }
    inv
}

/// A stable hash of a camera's matrices (for [`FrameInputs::camera`]).
pub fn camera_hash(view: &glam::DMat4, proj: &glam::DMat4) -> u64 {
    let v: Vec<u64> = view
        .to_cols_array()
        .iter()
        .chain(proj.to_cols_array().iter())
        .map(|x| x.to_bits())
        .collect();
    hash_of(&v)
}
