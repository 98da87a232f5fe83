//! Post-pass parameters, converted to the computation's float type and sanitised once.

use crate::common::DEFAULT_DIRECTION;
use crate::common::{clamp_param, normalize_or, sanitize_texture_scale};
use crate::float::Float;
use crate::params::Params;

/// The post passes' parameters in float type `F`, sanitised: free parameters clamped to
/// `±PARAM_LIMIT` (NaN → identity value), the paper light normalised (zero/NaN → (0,0,1)),
/// the texture scale sanitised. The GPU uniform blocks carry exactly these values.
#[derive(Clone, Copy, Debug)]
pub struct PostParams<F> {
    /// Wobble D.
    pub wobble: F,
    /// Centred wobble.
    pub wobble_centred: bool,
    /// Edge threshold (NaN stays NaN: no pixel is then an edge).
    pub edge_threshold: F,
    /// Edge density.
    pub edge_density: F,
    /// Turbulence β.
    pub turbulence_beta: F,
    /// Dispersion β.
    pub dispersion_beta: F,
    /// Paper strength s.
    pub paper_strength: F,
    /// Normalised paper light.
    pub paper_light: [F; 3],
    /// Sanitised texture scale.
    pub texture_scale: F,
}

impl<F: Float> PostParams<F> {
    /// Converts and sanitises `p`.
    pub fn new(p: &Params) -> Self {
        let f = F::from_f32;
        PostParams {
            wobble: clamp_param(f(p.wobble), F::ZERO),
            wobble_centred: p.wobble_centred,
            edge_threshold: f(p.edge_threshold),
            edge_density: clamp_param(f(p.edge_density), F::ONE),
            turbulence_beta: clamp_param(f(p.turbulence_beta), F::ZERO),
            dispersion_beta: clamp_param(f(p.dispersion_beta), F::ZERO),
            paper_strength: clamp_param(f(p.paper_strength), F::ZERO),
            paper_light: normalize_or(p.paper_light.map(f), DEFAULT_DIRECTION.map(F::from_f64)),
            texture_scale: sanitize_texture_scale(f(p.texture_scale)),
        }
    }

    /// True when the wobble pass is the identity (D = 0) and is skipped.
    pub fn wobble_is_identity(&self) -> bool {
        self.wobble == F::ZERO
    }
    /// True when edge darkening is the identity (`d_edge = 1`) and is skipped.
    pub fn edge_is_identity(&self) -> bool {
        self.edge_density == F::ONE
    }
    /// True when both pigment layers are the identity (β = 0) and the pass is skipped.
    pub fn pigment_is_identity(&self) -> bool {
        self.turbulence_beta == F::ZERO && self.dispersion_beta == F::ZERO
    }
    /// True when paper lighting is the identity (s = 0) and is skipped.
    pub fn paper_is_identity(&self) -> bool {
        self.paper_strength == F::ZERO
    }
}
