//! The panel's materials: the scene's materials (OBJ `usemtl` names), each with its
//! overrides, the `[material."NAME"]` tables of a preset (`inkwash_math::material`), edited
//! live: a checkbox per parameter a table may set (`registry::per_material`) switches its
//! override on at the current value, and the control beside it edits it.

use egui::RichText;
use inkwash_math::registry::per_material;

use super::Model;
use crate::state::ParamKey;

impl Model {
    pub(super) fn materials_ui(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new("materials")
            .default_open(true)
            .show(ui, |ui| {
                let names = self.scene.mesh.materials.clone();
                if names.is_empty() {
                    ui.label(
                        RichText::new(
                            "This scene names no materials: load an OBJ whose faces use MTL materials, \
                             or the still-life.",
                        )
                        .small(),
                    );
                    return;
                }
                ui.label(RichText::new("Tick a parameter to paint this material's faces with its own value.").small());
                for name in &names {
                    let n = self.ui.materials.get(name).map_or(0, |t| t.keys_set().len());
                    let title = match n {
                        0 => name.clone(),
                        n => format!("{name} ({n} overridden)"),
                    };
                    egui::CollapsingHeader::new(title)
                        .id_salt(("material", name))
                        .default_open(n > 0)
                        .show(ui, |ui| self.material_rows(ui, name));
                }
            });
    }

    /// One row per parameter a material table may set: the override switch, the label and
    /// the control (live while overridden).
    fn material_rows(&mut self, ui: &mut egui::Ui, name: &str) {
        for key in ParamKey::ALL.iter().copied().filter(|k| per_material(*k)) {
            ui.horizontal(|ui| {
                let mut on = self.ui.material_override(name, key);
                let what = format!("Paint {name} with its own {}", key.label());
                if ui.checkbox(&mut on, "").on_hover_text(what).changed() {
                    self.ui.set_material_override(name, key, on);
                }
                ui.label(key.label()).on_hover_text(key.tooltip());
                ui.add_enabled_ui(on, |ui| {
                    let mut p = self.ui.material_params(name);
                    if super::params::widget(ui, key, &mut p)
                        .on_hover_text(key.tooltip())
                        .changed()
                    {
                        self.ui.set_material_params(name, &p);
                    }
                });
            });
        }
    }
}
