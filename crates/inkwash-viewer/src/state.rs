//! The viewer's UI state, with no window or GPU in it: the slider values, the per-effect
//! enable switches, the style switch, resets, and the mapping from a change of state to the
//! passes of the frame graph that must rerun.
//!
//! Everything here is pure and unit-tested; `app` only draws it and hands
//! [`UiState::effective`] to the renderer.

mod invalidation;
mod keys;

pub use invalidation::{camera_hash, changed_inputs, plan, FrameInputs, Plan};
pub use keys::ParamKey;

use inkwash_math::{Params, Style};

/// A post effect that can be switched off, and the parameter that switches it (set to its
/// identity value while the effect is off).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Effect {
    /// Wobble: D = 0.
    Wobble,
    /// Edge darkening: d_edge = 1.
    Edge,
    /// Turbulence flow: β = 0.
    Turbulence,
    /// Pigment dispersion: β = 0.
    Dispersion,
    /// Paper lighting: s = 0.
    Paper,
}

impl Effect {
    /// Every effect, in pipeline order.
    pub const ALL: [Effect; 5] = [
        Effect::Wobble,
        Effect::Edge,
        Effect::Turbulence,
        Effect::Dispersion,
        Effect::Paper,
    ];

    /// The parameter that is set to its identity value while the effect is off.
    pub fn key(self) -> ParamKey {
        match self {
            Effect::Wobble => ParamKey::Wobble,
            Effect::Edge => ParamKey::EdgeDensity,
            Effect::Turbulence => ParamKey::TurbulenceBeta,
            Effect::Dispersion => ParamKey::DispersionBeta,
            Effect::Paper => ParamKey::PaperStrength,
        }
    }

    /// The identity value of [`Effect::key`] (the value that makes the pass a no-op, which the
    /// frame graph then skips).
    pub fn identity(self) -> f32 {
        match self {
            Effect::Edge => 1.0,
            _ => 0.0,
        }
    }

    fn slot(self, p: &mut Params) -> &mut f32 {
        match self {
            Effect::Wobble => &mut p.wobble,
            Effect::Edge => &mut p.edge_density,
            Effect::Turbulence => &mut p.turbulence_beta,
            Effect::Dispersion => &mut p.dispersion_beta,
            Effect::Paper => &mut p.paper_strength,
        }
    }

    fn value(self, p: &Params) -> f32 {
        let mut q = *p;
        *self.slot(&mut q)
    }

    /// Checkbox label.
    pub fn label(self) -> &'static str {
        match self {
            Effect::Wobble => "wobble",
            Effect::Edge => "edge darkening",
            Effect::Turbulence => "turbulence flow",
            Effect::Dispersion => "pigment dispersion",
            Effect::Paper => "paper",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// Everything the side panel edits.
#[derive(Clone, Debug, PartialEq)]
pub struct UiState {
    /// The slider values (a disabled effect keeps its value here, so re-enabling restores it).
    pub params: Params,
    /// Per-effect switches, indexed like [`Effect::ALL`].
    pub enabled: [bool; 5],
}

impl UiState {
    /// The state showing `params`: an effect whose parameter is already its identity value
    /// starts switched off, with its slider at the style's default, so that switching it on
    /// shows something.
    pub fn new(params: Params) -> UiState {
        let mut s = UiState {
            params,
            enabled: [true; 5],
        };
        let defaults = Params::for_style(params.style);
        for e in Effect::ALL {
            if e.value(&params) == e.identity() {
                s.enabled[e.index()] = false;
                let d = e.value(&defaults);
                *e.slot(&mut s.params) = if d == e.identity() { e.identity() } else { d };
            }
        }
        s
    }

    /// The parameters to render with: the sliders, with every disabled effect at its identity
    /// value.
    pub fn effective(&self) -> Params {
        let mut p = self.params;
        for e in Effect::ALL {
            if !self.enabled[e.index()] {
                *e.slot(&mut p) = e.identity();
            }
        }
        p
    }

    /// Whether `e` is switched on.
    pub fn is_enabled(&self, e: Effect) -> bool {
        self.enabled[e.index()]
    }

    /// Switches `e` on or off.
    pub fn set_enabled(&mut self, e: Effect, on: bool) {
        self.enabled[e.index()] = on;
    }

    /// The defaults that the reset buttons restore: those of the current style.
    pub fn defaults(&self) -> Params {
        Params::for_style(self.params.style)
    }

    /// True when `key` differs from the current style's default (its reset button is live).
    pub fn is_modified(&self, key: ParamKey) -> bool {
        let eff = self.effective();
        let d = self.defaults();
        key.differs(&eff, &d)
    }

    /// Resets `key` to the current style's default (and switches its effect back on).
    pub fn reset(&mut self, key: ParamKey) {
        let d = self.defaults();
        key.copy(&d, &mut self.params);
        if let Some(e) = Effect::ALL.into_iter().find(|e| e.key() == key) {
            self.enabled[e.index()] = true;
        }
    }

    /// Resets every parameter to the current style's defaults.
    pub fn reset_all(&mut self) {
        *self = UiState::new(self.defaults());
    }

    /// Switches the style. Every parameter still at the old style's default moves to the new
    /// style's default (so switching to ink gives ink colours and edges); parameters the user
    /// has changed keep their values.
    pub fn set_style(&mut self, style: Style) {
        if style == self.params.style {
            return;
        }
        let old = Params::for_style(self.params.style);
        let new = Params::for_style(style);
        for key in ParamKey::ALL {
            if !key.differs(&self.params, &old) {
                key.copy(&new, &mut self.params);
            }
        }
        self.params.style = style;
    }
}

#[cfg(test)]
mod tests;
