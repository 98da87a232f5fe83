//! The parameter controls of the panel: every effect parameter, grouped, each with its
//! tooltip and a reset to the style's default, and the per-effect switches.
//!
//! The thesis's passes have hand-laid groups; every parameter of the table that they do not
//! draw (a new pass's) gets a generic control in a group named for the pass that reads it
//! ([`generic_groups`]): its label, range and tooltip from the table, an effect switch when
//! it has an identity value. So a new parameter needs no edit here.

use inkwash_math::params::{ParamMut, PARAMS};
use inkwash_math::Style;

use super::Model;
use crate::state::{Effect, ParamKey, UiState};

/// The state being edited and the parameters drawn so far this frame.
struct Panel<'a> {
    state: &'a mut UiState,
    drawn: Vec<ParamKey>,
}

impl std::ops::Deref for Panel<'_> {
    type Target = UiState;
    fn deref(&self) -> &UiState {
        self.state
    }
}

impl std::ops::DerefMut for Panel<'_> {
    fn deref_mut(&mut self) -> &mut UiState {
        self.state
    }
}

fn reset_button(ui: &mut egui::Ui, state: &mut Panel<'_>, key: ParamKey) {
    state.drawn.push(key);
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
    state: &mut Panel<'_>,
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

/// The generic control of `key` in `p`: a slider over its range, a vector's three drags,
/// a checkbox, or a note for what only a preset sets.
pub(super) fn widget(ui: &mut egui::Ui, key: ParamKey, p: &mut inkwash_math::Params) -> egui::Response {
    match key.value_mut(p) {
        ParamMut::F32(v) => {
            let (lo, hi) = key.info().range.unwrap_or((0.0, 1.0));
            ui.add(slider(v, lo..=hi))
        }
        ParamMut::Vec3(v) => vec3(ui, v, 0.01),
        ParamMut::Bool(v) => ui.checkbox(v, ""),
        ParamMut::Other => ui.label("(set it in a preset)"),
    }
}

/// A control for every parameter of the table the hand-laid groups did not draw, grouped by
/// the post pass that reads it (the others under "other"), with an effect switch for each
/// parameter that has an identity value.
fn generic_groups(ui: &mut egui::Ui, s: &mut Panel<'_>) {
    let left: Vec<ParamKey> = PARAMS.iter().map(|i| i.key).filter(|k| !s.drawn.contains(k)).collect();
    let mut groups: Vec<(&str, &str, Vec<ParamKey>)> = Vec::new();
    for key in left {
        let pass = inkwash_math::registry::readers_of(key.graph_input()).find(|p| p.is_post());
        let (name, summary) = pass.map_or(("other", ""), |p| (p.name, p.summary));
        match groups.iter_mut().find(|g| g.0 == name) {
            Some(g) => g.2.push(key),
            None => groups.push((name, summary, vec![key])),
        }
    }
    for (name, summary, keys) in groups {
        egui::CollapsingHeader::new(name).default_open(true).show(ui, |ui| {
            for key in keys {
                let effect = Effect(key);
                let is_effect = Effect::all().any(|e| e == effect);
                if is_effect {
                    effect_toggle(ui, s, effect, summary);
                }
                let on = !is_effect || s.is_enabled(effect);
                ui.add_enabled_ui(on, |ui| {
                    row(ui, s, key, key.label(), |ui, p| widget(ui, key, p));
                });
            }
        });
    }
}

impl Model {
    pub(super) fn params_ui(&mut self, ui: &mut egui::Ui) {
        let mut panel = Panel {
            state: &mut self.ui,
            drawn: Vec::new(),
        };
        let s = &mut panel;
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
        // Both shading groups' parameters are the hand-laid panel's, shown or not.
        s.drawn.extend([
            ParamKey::SilhouetteWidth,
            ParamKey::InkDarkness,
            ParamKey::CelThresholds,
            ParamKey::CelScales,
        ]);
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
                Effect(ParamKey::Wobble),
                "Crisp lines, exactly where the geometry put them.",
            );
            ui.add_enabled_ui(s.is_enabled(Effect(ParamKey::Wobble)), |ui| {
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
                effect_toggle(ui, s, Effect(ParamKey::EdgeDensity), "No dark rims where washes meet.");
                ui.add_enabled_ui(s.is_enabled(Effect(ParamKey::EdgeDensity)), |ui| {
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
                effect_toggle(ui, s, Effect(ParamKey::TurbulenceBeta), "An even wash, no pooling.");
                ui.add_enabled_ui(s.is_enabled(Effect(ParamKey::TurbulenceBeta)), |ui| {
                    row(ui, s, ParamKey::TurbulenceBeta, "turbulence β", |ui, p| {
                        ui.add(slider(&mut p.turbulence_beta, 0.0..=2.0))
                    });
                });
                effect_toggle(
                    ui,
                    s,
                    Effect(ParamKey::DispersionBeta),
                    "No speckle in the paper's grain.",
                );
                ui.add_enabled_ui(s.is_enabled(Effect(ParamKey::DispersionBeta)), |ui| {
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
            effect_toggle(ui, s, Effect(ParamKey::PaperStrength), "A flat, untextured sheet.");
            ui.add_enabled_ui(s.is_enabled(Effect(ParamKey::PaperStrength)), |ui| {
                row(ui, s, ParamKey::PaperStrength, "strength", |ui, p| {
                    ui.add(slider(&mut p.paper_strength, 0.0..=1.5))
                });
                row(ui, s, ParamKey::PaperLight, "paper light", |ui, p| {
                    vec3(ui, &mut p.paper_light, 0.01)
                });
            });
            row(ui, s, ParamKey::PaperColor, "paper colour", |ui, p| {
                ui.color_edit_button_rgb(&mut p.paper_color)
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
        generic_groups(ui, s);
    }
}
