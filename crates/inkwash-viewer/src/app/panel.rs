//! The side panel: scene, presets, debug view, pipeline and screenshots (the parameter
//! controls are in `params`).

use std::path::PathBuf;

use egui::RichText;
use inkwash_gpu::{IntermediateFormat, Variant};

use super::{Model, PANEL_WIDTH};
use crate::presets;
use crate::views::View;

impl Model {
    pub(super) fn ui(&mut self, ui: &mut egui::Ui) {
        self.poll_loading();
        egui::Panel::left("controls")
            .exact_size(PANEL_WIDTH)
            .resizable(false)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.panel(ui));
            });
        egui::CentralPanel::no_frame().show(ui, |ui| self.viewport(ui));
    }

    pub(super) fn panel(&mut self, ui: &mut egui::Ui) {
        ui.spacing_mut().interact_size.x = 36.0;
        ui.spacing_mut().slider_width = 120.0;
        ui.add_space(4.0);
        ui.heading("inkwash");
        ui.label(
            RichText::new("drag: orbit · right/shift-drag: pan · scroll: zoom · F: frame · S: screenshot").small(),
        );
        ui.separator();

        // Scene.
        ui.horizontal(|ui| {
            ui.label(RichText::new("scene").strong());
            ui.label(format!(
                "{} ({} triangles)",
                self.scene.name,
                self.scene.mesh.triangle_count()
            ));
        });
        ui.horizontal(|ui| {
            for name in inkwash_scene::BUILTIN_SCENES {
                if ui.button(*name).on_hover_text("Load this built-in scene").clicked() {
                    self.load_mesh((*name).to_string());
                }
            }
            if ui
                .button("frame (F)")
                .on_hover_text("Frame the scene from the current direction")
                .clicked()
            {
                self.camera.frame();
            }
        });
        ui.label(RichText::new("Drop an .obj, .gltf or .glb (or a preset .toml) onto the window to load it.").small());
        ui.separator();

        // Presets.
        ui.label(RichText::new("presets").strong());
        ui.horizontal_wrapped(|ui| {
            for s in presets::SHIPPED {
                if ui
                    .button(s.name)
                    .on_hover_text(
                        s.text
                            .lines()
                            .take_while(|l| l.starts_with('#'))
                            .map(|l| l.trim_start_matches('#').trim())
                            .collect::<Vec<_>>()
                            .join(" "),
                    )
                    .clicked()
                {
                    self.load_shipped(s);
                }
            }
        });
        let files: Vec<PathBuf> = presets::list(&self.preset_dir)
            .into_iter()
            .filter(|p| {
                !presets::SHIPPED
                    .iter()
                    .any(|s| p.file_stem().is_some_and(|n| n == s.name))
            })
            .collect();
        if !files.is_empty() {
            ui.horizontal_wrapped(|ui| {
                for f in files {
                    let name = f
                        .file_stem()
                        .map(|s| s.to_string_lossy().into_owned())
                        .unwrap_or_default();
                    if ui.button(name).on_hover_text(f.display().to_string()).clicked() {
                        self.load_preset(&f);
                    }
                }
            });
        }
        ui.add(egui::TextEdit::singleline(&mut self.preset_path).desired_width(f32::INFINITY))
            .on_hover_text("Preset file (the TOML of `inkwash render --preset`)");
        ui.horizontal(|ui| {
            if ui
                .button("save")
                .on_hover_text("Save every parameter to this file")
                .clicked()
            {
                let path = PathBuf::from(&self.preset_path);
                match presets::save(&path, &self.ui) {
                    Ok(()) => self.say(format!("saved {}", path.display()), false),
                    Err(e) => self.say(format!("{e:#}"), true),
                }
            }
            if ui
                .button("load")
                .on_hover_text("Load the parameters from this file")
                .clicked()
            {
                let path = PathBuf::from(&self.preset_path);
                self.load_preset(&path);
            }
            ui.separator();
            if ui
                .button("reset all")
                .on_hover_text("Every parameter to the style's defaults")
                .clicked()
            {
                self.ui.reset_all();
            }
            if ui
                .button("revert")
                .on_hover_text("Back to the parameters the viewer started with")
                .clicked()
            {
                self.ui = self.launch.clone();
            }
        });
        ui.separator();

        // Debug view.
        ui.horizontal(|ui| {
            ui.label(RichText::new("show").strong()).on_hover_text(
                "Show any intermediate buffer in place of the painting: the geometry pass's colour, normals, \
                 positions and depth, and the output of each pass.",
            );
            let fused = self.painter.choice().variant == Variant::Fused;
            let gbuffer = self.painter.has_gbuffer();
            egui::ComboBox::from_id_salt("view")
                .selected_text(self.view.label())
                .show_ui(ui, |ui| {
                    for v in View::all().into_iter().filter(|v| v.exists_for(fused)) {
                        let enabled = !v.is_gbuffer() || gbuffer;
                        ui.add_enabled_ui(enabled, |ui| ui.selectable_value(&mut self.view, v, v.label()));
                    }
                });
            if !self.view.exists_for(fused) {
                self.view = View::Final;
            }
        });
        ui.separator();

        self.params_ui(ui);
        self.materials_ui(ui);

        // Pipeline.
        egui::CollapsingHeader::new("pipeline")
            .default_open(true)
            .show(ui, |ui| {
                let mut choice = self.painter.choice();
                ui.horizontal(|ui| {
                    ui.label("post chain").on_hover_text(
                        "multipass: one pass per effect, each writing an image you can inspect; \
                     fused: all four effects in one pass",
                    );
                    for v in Variant::ALL {
                        ui.radio_value(&mut choice.variant, v, v.name());
                    }
                });
                ui.horizontal(|ui| {
                    ui.label("intermediates").on_hover_text(
                        "Texel format of the images between passes: rgba8unorm rounds to 1/255 after every pass; \
                     the float formats keep what the shaders computed",
                    );
                    egui::ComboBox::from_id_salt("format")
                        .selected_text(choice.format.name())
                        .show_ui(ui, |ui| {
                            for f in IntermediateFormat::ALL {
                                ui.selectable_value(&mut choice.format, f, f.name());
                            }
                        });
                });
                if choice != self.painter.choice() {
                    if let Err(e) = self.painter.set_choice(choice) {
                        self.say(e, true);
                    }
                }
                if let Some(dir) = self.painter.shader_dir() {
                    ui.label(RichText::new(format!("watching {} for shader edits", dir.display())).small());
                }
                ui.checkbox(&mut self.show_hud, "HUD")
                    .on_hover_text("Frames per second and per-pass times");
                ui.checkbox(&mut self.continuous, "redraw continuously")
                    .on_hover_text("Redraw every frame even when nothing changed (to watch the frame rate)");
            });

        // Screenshots.
        egui::CollapsingHeader::new("screenshot")
            .default_open(false)
            .show(ui, |ui| {
                ui.horizontal(|ui| {
                    ui.label("folder");
                    ui.text_edit_singleline(&mut self.screenshot_dir);
                });
                if ui
                    .button("save the view (S)")
                    .on_hover_text("The viewport's image, at window resolution")
                    .clicked()
                {
                    self.screenshot();
                }
                ui.horizontal(|ui| {
                    ui.add(
                        egui::DragValue::new(&mut self.shot_size.0)
                            .range(1..=16384)
                            .suffix(" px"),
                    );
                    ui.label("×");
                    ui.add(
                        egui::DragValue::new(&mut self.shot_size.1)
                            .range(1..=16384)
                            .suffix(" px"),
                    );
                    if ui
                        .button("render")
                        .on_hover_text("Render this view at this size through the headless path")
                        .clicked()
                    {
                        self.screenshot_at_size();
                    }
                });
            });
    }
}
