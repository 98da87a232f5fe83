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

use inkwash_math::params::Preset;
use inkwash_math::{Params, Style};
use std::collections::BTreeMap;

/// A post effect that can be switched off: a parameter with an identity value in the
/// parameter table (a `(clamp v)` row: D, d_edge, both β, s, and whatever a new pass
/// declares), set to that value while the effect is off.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Effect(pub ParamKey);

impl Effect {
    /// Every effect, in table order.
    pub fn all() -> impl Iterator<Item = Effect> {
        inkwash_math::params::PARAMS
            .iter()
            .filter(|i| i.identity.is_some())
            .map(|i| Effect(i.key))
    }

    /// The parameter that is set to its identity value while the effect is off.
    pub fn key(self) -> ParamKey {
        self.0
    }

    /// The identity value of [`Effect::key`] (the value that makes the pass a no-op, which the
    /// frame graph then skips).
    pub fn identity(self) -> f32 {
        self.0.info().identity.unwrap_or(0.0)
    }

    fn value(self, p: &Params) -> f32 {
        self.0.floats(p).first().copied().unwrap_or(0.0)
    }

    fn set(self, p: &mut Params, v: f32) {
        if let inkwash_math::params::ParamMut::F32(x) = self.0.value_mut(p) {
            *x = v;
        }
    }

    /// Checkbox label: the pass the parameter switches, or the parameter's own label when
    /// the pass has several effects (the pigment's two β).
    pub fn label(self) -> &'static str {
        let name = self.0.name();
        let mut readers = inkwash_math::registry::readers_of(name).filter(|p| p.is_post());
        match readers.next() {
            Some(pass) if Effect::all().filter(|e| pass.reads.contains(&e.0.name())).count() == 1 => pass.name,
            _ => self.0.label(),
        }
    }

    fn index(self) -> usize {
        Effect::all().position(|e| e == self).expect("an effect of the table")
    }
}

/// How a frame directs the scene's materials ([`UiState::directed`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Direction {
    /// Each vertex's control slot (empty: nothing directed).
    pub control: Vec<u8>,
    /// Each directed material's parameters, by slot (`materials[s - 1]`).
    pub materials: Vec<Params>,
}

/// Everything the side panel edits.
#[derive(Clone, Debug, PartialEq)]
pub struct UiState {
    /// The slider values (a disabled effect keeps its value here, so re-enabling restores it).
    pub params: Params,
    /// Per-effect switches, indexed like [`Effect::all`].
    pub enabled: Vec<bool>,
    /// The overrides of each directed material, by material name: the `[material."NAME"]`
    /// tables of a preset ([`inkwash_math::material`]). A table for a material the scene
    /// lacks is kept (for the next scene) and directs nothing.
    pub materials: BTreeMap<String, Preset>,
}

impl UiState {
    /// The state showing `params`: an effect whose parameter is already its identity value
    /// starts switched off, with its slider at the style's default, so that switching it on
    /// shows something.
    pub fn new(params: Params) -> UiState {
        let mut s = UiState {
            params,
            enabled: vec![true; Effect::all().count()],
            materials: BTreeMap::new(),
        };
        let defaults = Params::for_style(params.style);
        for e in Effect::all() {
            if e.value(&params) == e.identity() {
                s.enabled[e.index()] = false;
                let d = e.value(&defaults);
                e.set(&mut s.params, if d == e.identity() { e.identity() } else { d });
            }
        }
        s
    }

    /// The parameters to render with: the sliders, with every disabled effect at its identity
    /// value.
    pub fn effective(&self) -> Params {
        let mut p = self.params;
        for e in Effect::all() {
            if !self.enabled[e.index()] {
                e.set(&mut p, e.identity());
            }
        }
        p
    }

    /// The direction of `mesh` by the material overrides: each vertex's control slot (empty
    /// when none of its materials has overrides) and each directed material's parameters
    /// (the effective parameters with its table applied), by slot; as `inkwash render` directs
    /// a scene with the same tables (`inkwash_engine::pipeline::direct_mesh`).
    pub fn directed(&self, mesh: &inkwash_scene::Mesh) -> Direction {
        let present: BTreeMap<String, Preset> = self
            .materials
            .iter()
            .filter(|(name, table)| mesh.materials.contains(name) && !table.keys_set().is_empty())
            .map(|(n, t)| (n.clone(), t.clone()))
            .collect();
        match inkwash_engine::pipeline::direct_mesh(mesh, &present) {
            Ok((control, directions)) => Direction {
                control,
                materials: inkwash_engine::pipeline::material_params(&directions, &self.effective()),
            },
            // Only more than 255 directed materials: render undirected.
            Err(_) => Direction::default(),
        }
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
        if let Some(e) = Effect::all().find(|e| e.key() == key) {
            self.enabled[e.index()] = true;
        }
    }

    /// Resets every parameter to the current style's defaults.
    pub fn reset_all(&mut self) {
        *self = UiState::new(self.defaults());
    }

    /// The override of `key` for material `name`, if it has one.
    pub fn material_override(&self, name: &str, key: ParamKey) -> bool {
        self.materials.get(name).is_some_and(|t| t.keys_set().contains(&key))
    }

    /// Overrides `key` for material `name` (at the current effective value, to edit from
    /// there), or removes the override.
    pub fn set_material_override(&mut self, name: &str, key: ParamKey, on: bool) {
        let current = Preset::from_params(&self.material_params(name));
        let table = self.materials.entry(name.to_string()).or_default();
        if on {
            table.copy_field(key, &current);
        } else {
            table.clear_field(key);
        }
        if table.keys_set().is_empty() {
            self.materials.remove(name);
        }
    }

    /// The parameters material `name` paints with: the effective ones with its overrides.
    pub fn material_params(&self, name: &str) -> Params {
        let mut p = self.effective();
        if let Some(t) = self.materials.get(name) {
            t.apply(&mut p);
        }
        p
    }

    /// Sets material `name`'s overrides from `p`: every key it overrides takes `p`'s value
    /// (what the panel's controls edit).
    pub fn set_material_params(&mut self, name: &str, p: &Params) {
        if let Some(t) = self.materials.get_mut(name) {
            let all = Preset::from_params(p);
            for k in t.keys_set() {
                t.copy_field(k, &all);
            }
        }
    }

    /// Switches the style. Every parameter still at the old style's default moves to the new
    /// style's default (so switching to ink gives ink colours and edges); parameters the user
    /// has changed keep their values. So does each effect's switch: one the user has not
    /// touched (its switch and slider as the old style starts them, [`UiState::new`]) is
    /// switched as the new style starts it, so the ink's diffusion comes on and the
    /// watercolour's bleeding goes off.
    pub fn set_style(&mut self, style: Style) {
        if style == self.params.style {
            return;
        }
        let old = Params::for_style(self.params.style);
        let new = Params::for_style(style);
        let (old_ui, new_ui) = (UiState::new(old), UiState::new(new));
        let untouched: Vec<bool> = Effect::all()
            .map(|e| {
                let i = e.index();
                self.enabled[i] == old_ui.enabled[i] && e.value(&self.params) == e.value(&old_ui.params)
            })
            .collect();
        for key in ParamKey::ALL {
            if !key.differs(&self.params, &old) {
                key.copy(&new, &mut self.params);
            }
        }
        for e in Effect::all().filter(|e| untouched[e.index()]) {
            self.enabled[e.index()] = new_ui.enabled[e.index()];
            e.set(&mut self.params, e.value(&new_ui.params));
        }
        self.params.style = style;
    }
}

#[cfg(test)]
mod tests;
