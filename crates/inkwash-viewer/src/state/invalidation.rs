//! What a change of state reruns: the inputs that changed, and the camera's fingerprint.
//! The prediction itself is [`inkwash_math::registry::plan`], the frame graph's own rule
//! computed without a GPU.

use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};

pub use inkwash_math::registry::{plan, FrameInputs, Plan};

use super::ParamKey;

fn hash_of(parts: &[u64]) -> u64 {
    let mut h = DefaultHasher::new();
    parts.hash(&mut h);
    h.finish()
}

/// The graph's input names that differ between two frames' inputs, as named in
/// the passes' declared reads (`inkwash_math::registry::Pass::reads`) (`camera`, `mesh`, `size`, `textures` for the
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
