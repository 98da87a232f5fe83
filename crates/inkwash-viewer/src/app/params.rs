//! The parameter controls of the panel: every effect parameter, grouped, each with its
//! tooltip and a reset to the style's default, and the per-effect switches.

use inkwash_math::Style;

use super::Model;
use crate::state::{Effect, ParamKey, UiState};

fn reset_button(ui: &mut egui::Ui, state: &mut UiState, key: ParamKey) {
    let live = state.is_modified(key);
    if ui
        .add_enabled(live, egui::Button::new("↺").small())
        .on_hover_text("Reset to the style's default")
        .clicked()
    {
        state.reset(key);
    }
}

/// A labelled control row: reset button, label, widget; the tooltip on label and widget.
fn row(
    ui: &mut egui::Ui,
    state: &mut UiState,
    key: ParamKey,
    label: &str,
    add: impl FnOnce(&mut egui::Ui, &mut inkwash_math::Params) -> egui::Response,
) {
    ui.horizontal(|ui| {
        reset_button(ui, state, key);
        ui.label(label).on_hover_text(key.tooltip());
        add(ui, &mut state.params).on_hover_text(key.tooltip());
    });
}

fn slider(v: &mut f32, range: std::ops::RangeInclusive<f32>) -> egui::Slider<'_> {
    egui::Slider::new(v, range).clamping(egui::SliderClamping::Never)
}

fn vec3(ui: &mut egui::Ui, v: &mut [f32; 3], speed: f64) -> egui::Response {
    let mut r = ui.add(
        egui::DragValue::new(&mut v[0])
            .speed(speed)
            .prefix("x ")
            .max_decimals(3),
    );
    r |= ui.add(
        egui::DragValue::new(&mut v[1])
            .speed(speed)
            .prefix("y ")
            .max_decimals(3),
    );
    r |= ui.add(
        egui::DragValue::new(&mut v[2])
            .speed(speed)
            .prefix("z ")
            .max_decimals(3),
    );
    r
}

fn effect_toggle(ui: &mut egui::Ui, state: &mut UiState, e: Effect, what: &str) {
    let mut on = state.is_enabled(e);
    if ui
        .checkbox(&mut on, format!("{} on", e.label()))
        .on_hover_text(format!(
            "Switch {} off: its parameter is set to the identity ({}) and the pass is skipped. {what}",
            e.label(),
            e.identity()
        ))
        .changed()
    {
        state.set_enabled(e, on);
    }
}

impl Model {
    pub(super) fn params_ui(&mut self, ui: &mut egui::Ui) {
        let s = &mut self.ui;
        egui::CollapsingHeader::new("style").default_open(true).show(ui, |ui| {
            ui.horizontal(|ui| {
                reset_button(ui, s, ParamKey::Style);
                let mut style = s.params.style;
                ui.radio_value(&mut style, Style::Watercolour, "watercolour")
                    .on_hover_text(ParamKey::Style.tooltip());
                ui.radio_value(&mut style, Style::Ink, "ink")
                    .on_hover_text(ParamKey::Style.tooltip());
                if style != s.params.style {
                    s.set_style(style);
                }
            });
            ui.horizontal(|ui| {
                reset_button(ui, s, ParamKey::Color);
                let label = if s.params.style == Style::Ink {
                    "ink colour"
                } else {
                    "paint colour"
                };
                ui.label(label).on_hover_text(ParamKey::Color.tooltip());
                let mut c = s.params.color.map(inkwash_math::reference::to_unorm8);
                if ui
                    .color_edit_button_srgb(&mut c)
                    .on_hover_text(ParamKey::Color.tooltip())
                    .changed()
                {
                    s.params.color = c.map(|v| f32::from(v) / 255.0);
                }
            });
            row(ui, s, ParamKey::Light, "light", |ui, p| vec3(ui, &mut p.light, 0.01));
        });
        let ink = s.params.style == Style::Ink;
        egui::CollapsingHeader::new(if ink { "ink shading" } else { "cel shading" })
            .default_open(true)
            .show(ui, |ui| {
                if ink {
                    row(ui, s, ParamKey::SilhouetteWidth, "outline width", |ui, p| {
                        ui.add(slider(&mut p.silhouette_width, 0.01..=1.0))
                    });
                    row(ui, s, ParamKey::InkDarkness, "ink darkness", |ui, p| {
                        ui.add(slider(&mut p.ink_darkness, 0.0..=1.0))
                    });
                } else {
                    row(ui, s, ParamKey::CelThresholds, "band edges", |ui, p| {
                        let [a, b, c] = &mut p.cel_thresholds;
                        let mut r = ui.add(egui::DragValue::new(a).speed(0.005).range(-1.0..=1.0).max_decimals(3));
                        r |= ui.add(egui::DragValue::new(b).speed(0.005).range(-1.0..=1.0).max_decimals(3));
                        r |= ui.add(egui::DragValue::new(c).speed(0.005).range(-1.0..=1.0).max_decimals(3));
                        r
                    });
                    row(ui, s, ParamKey::CelScales, "tones", |ui, p| {
                        ui.spacing_mut().item_spacing.x = 3.0;
                        let [a, b, c, d] = &mut p.cel_scales;
                        let mut r = ui.add(egui::DragValue::new(a).speed(0.005).range(0.0..=2.0).max_decimals(3));
                        for v in [b, c, d] {
                            r |= ui.add(egui::DragValue::new(v).speed(0.005).range(0.0..=2.0).max_decimals(3));
                        }
                        r
                    });
                }
            });
        egui::CollapsingHeader::new("wobble").default_open(true).show(ui, |ui| {
            effect_toggle(
                ui,
                s,
                Effect::Wobble,
                "Crisp lines, exactly where the geometry put them.",
            );
            ui.add_enabled_ui(s.is_enabled(Effect::Wobble), |ui| {
                row(ui, s, ParamKey::Wobble, "distortion D", |ui, p| {
                    ui.add(slider(&mut p.wobble, 0.0..=0.03).max_decimals(4))
                });
                row(ui, s, ParamKey::WobbleCentred, "centred", |ui, p| {
                    ui.checkbox(&mut p.wobble_centred, "")
                });
            });
        });
        egui::CollapsingHeader::new("edge darkening")
            .default_open(true)
            .show(ui, |ui| {
                effect_toggle(ui, s, Effect::Edge, "No dark rims where washes meet.");
                ui.add_enabled_ui(s.is_enabled(Effect::Edge), |ui| {
                    row(ui, s, ParamKey::EdgeThreshold, "threshold", |ui, p| {
                        ui.add(slider(&mut p.edge_threshold, 0.0..=0.2).max_decimals(3))
                    });
                    row(ui, s, ParamKey::EdgeDensity, "density", |ui, p| {
                        ui.add(slider(&mut p.edge_density, 0.0..=4.0))
                    });
                });
            });
        egui::CollapsingHeader::new("pigment")
            .default_open(true)
            .show(ui, |ui| {
                effect_toggle(ui, s, Effect::Turbulence, "An even wash, no pooling.");
                ui.add_enabled_ui(s.is_enabled(Effect::Turbulence), |ui| {
                    row(ui, s, ParamKey::TurbulenceBeta, "turbulence β", |ui, p| {
                        ui.add(slider(&mut p.turbulence_beta, 0.0..=2.0))
                    });
                });
                effect_toggle(ui, s, Effect::Dispersion, "No granulation in the paper's grain.");
                ui.add_enabled_ui(s.is_enabled(Effect::Dispersion), |ui| {
                    row(ui, s, ParamKey::DispersionBeta, "dispersion β", |ui, p| {
                        ui.add(slider(&mut p.dispersion_beta, 0.0..=2.0))
                    });
                });
                row(ui, s, ParamKey::PigmentSpace, "on the object", |ui, p| {
                    let mut object = p.pigment_space == inkwash_math::params::PigmentSpace::Object;
                    let r = ui.checkbox(&mut object, "");
                    p.pigment_space = if object {
                        inkwash_math::params::PigmentSpace::Object
                    } else {
                        inkwash_math::params::PigmentSpace::Screen
                    };
                    r
                });
            });
        egui::CollapsingHeader::new("paper").default_open(true).show(ui, |ui| {
            effect_toggle(ui, s, Effect::Paper, "A flat, untextured sheet.");
            ui.add_enabled_ui(s.is_enabled(Effect::Paper), |ui| {
                row(ui, s, ParamKey::PaperStrength, "strength", |ui, p| {
                    ui.add(slider(&mut p.paper_strength, 0.0..=1.5))
                });
                row(ui, s, ParamKey::PaperLight, "paper light", |ui, p| {
                    vec3(ui, &mut p.paper_light, 0.01)
                });
            });
        });
        egui::CollapsingHeader::new("textures")
            .default_open(true)
            .show(ui, |ui| {
                row(ui, s, ParamKey::TextureScale, "scale", |ui, p| {
                    ui.add(slider(&mut p.texture_scale, 0.25..=8.0).logarithmic(true))
                });
                row(ui, s, ParamKey::Seed, "seed", |ui, p| {
                    let r = ui.add(egui::DragValue::new(&mut p.seed).speed(0.2));
                    let n = ui.button("new sheet");
                    if n.clicked() {
                        p.seed = p
                            .seed
                            .wrapping_mul(6364136223846793005)
                            .wrapping_add(1442695040888963407)
                            >> 16;
                    }
                    r | n
                });
            });
    }
}
