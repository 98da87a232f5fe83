//! The viewport: camera input, painting (only when something changed) and showing the
//! image 1:1, with the overlays on top (HUD, shader error, status line, drop target).

use std::time::Duration;

use egui::{Color32, RichText};

use super::Model;
use crate::hud::{gpu_ms, pass_lines};
use crate::views::View;

impl Model {
    pub(super) fn viewport(&mut self, ui: &mut egui::Ui) {
        let ppp = ui.ctx().pixels_per_point();
        let full = ui.max_rect();
        // Snap to whole pixels so the painting maps 1:1 onto the screen.
        let min = (full.min.to_vec2() * ppp).round();
        let max = (full.max.to_vec2() * ppp).round();
        let (x, y) = (min.x.max(0.0) as u32, min.y.max(0.0) as u32);
        let (w, h) = ((max.x - min.x).max(1.0) as u32, (max.y - min.y).max(1.0) as u32);
        let rect = egui::Rect::from_min_max((min / ppp).to_pos2(), (max / ppp).to_pos2());
        self.viewport_px = (x, y, w, h);

        // Camera input.
        let resp = ui.interact(rect, egui::Id::unique("viewport"), egui::Sense::click_and_drag());
        let delta = resp.drag_delta() * ppp;
        let shift = ui.input(|i| i.modifiers.shift);
        if resp.dragged_by(egui::PointerButton::Primary) && !shift {
            self.camera.orbit_drag(delta.x, delta.y);
        } else if resp.dragged_by(egui::PointerButton::Secondary)
            || resp.dragged_by(egui::PointerButton::Middle)
            || (resp.dragged_by(egui::PointerButton::Primary) && shift)
        {
            self.camera.pan_drag(delta.x, delta.y, h as f32);
        }
        if resp.hovered() {
            let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
            self.camera.scroll(scroll);
            if zoom != 1.0 {
                self.camera.zoom(1.0 / zoom);
            }
        }
        if !ui.ctx().egui_wants_keyboard_input() {
            let (f, s) = ui.input(|i| (i.key_pressed(egui::Key::F), i.key_pressed(egui::Key::S)));
            if f {
                self.camera.frame();
            }
            if s {
                self.screenshot();
            }
        }
        self.camera.resize(w, h);

        // Paint (only when something changed) and show.
        let params = self.ui.effective();
        let direction = self.ui.directed(&self.scene.mesh);
        match self
            .painter
            .paint(&self.scene, &self.camera, (w, h), &params, &direction, self.view)
        {
            Ok(true) => {
                self.render_error = None;
                // A debug view is an image; the painting is drawn from its GPU texture.
                if let Some(shown) = self.painter.last.as_ref().and_then(|l| l.view_image.as_ref()) {
                    let img = egui::ColorImage::from_rgba_unmultiplied(
                        [shown.width() as usize, shown.height() as usize],
                        shown.as_raw(),
                    );
                    match &mut self.texture {
                        Some(t) => t.set(img, egui::TextureOptions::NEAREST),
                        None => {
                            self.texture = Some(ui.ctx().load_texture("painting", img, egui::TextureOptions::NEAREST))
                        }
                    }
                }
            }
            Ok(false) => {}
            Err(e) => {
                let text = format!("{e}");
                if self.render_error.as_deref() != Some(text.as_str()) {
                    eprintln!("inkwash view: render failed: {text}");
                }
                self.render_error = Some(text);
            }
        }
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, Color32::WHITE);
        let shown = self.painter.last.as_ref().and_then(|last| {
            let id = match &last.view_image {
                Some(_) => self.texture.as_ref()?.id(),
                None => self.painting_id,
            };
            Some((id, last.size))
        });
        if let Some((id, (sw, sh))) = shown {
            let size = egui::vec2(sw as f32, sh as f32) / ppp;
            let img_rect = egui::Rect::from_min_size(rect.min, size);
            let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
            painter.image(id, img_rect, uv, Color32::WHITE);
        }

        self.overlays(ui, rect);
    }

    pub(super) fn overlays(&mut self, ui: &mut egui::Ui, rect: egui::Rect) {
        let ctx = ui.ctx().clone();
        if self.show_hud {
            if let Some(last) = &self.painter.last {
                let fps = self.fps.fps();
                let lines = pass_lines(&last.timings, &last.report);
                egui::Area::new(egui::Id::unique("hud"))
                    .fixed_pos(rect.min + egui::vec2(8.0, 8.0))
                    .order(egui::Order::Foreground)
                    .interactable(false)
                    .show(&ctx, |ui| {
                        egui::Frame::popup(ui.style())
                            .fill(Color32::from_rgba_unmultiplied(255, 255, 255, 215))
                            .show(ui, |ui| {
                                ui.spacing_mut().item_spacing.y = 1.0;
                                let mono =
                                    |t: String| egui::Label::new(RichText::new(t).monospace().size(10.5)).extend();
                                ui.add(mono(format!(
                                    "{fps:5.1} fps  {}×{}  {}",
                                    last.size.0,
                                    last.size.1,
                                    self.painter.choice().variant.name(),
                                )));
                                ui.add(mono(format!(
                                    "GPU {:.2} ms, {:.1} ms render call",
                                    gpu_ms(&lines),
                                    last.wall_ms,
                                )))
                                .on_hover_text(format!(
                                    "Per-pass times from {}; the second figure is the whole render call \
                                     (submission and GPU work; the painting is drawn from its GPU texture, never read back)",
                                    last.timings.timer
                                ));
                                for (name, status) in &lines {
                                    ui.add(mono(format!("{:<11}{status}", name.replace('_', " "))));
                                }
                                if last.view != View::Final {
                                    ui.add(mono(format!("showing: {}", last.view.label())));
                                }
                            });
                    });
            }
        }
        let mut bottom = rect.left_bottom() + egui::vec2(8.0, -8.0);
        if let Some(err) = self.painter.shader_error().map(str::to_string) {
            egui::Area::new(egui::Id::unique("shader error"))
                .pivot(egui::Align2::LEFT_BOTTOM)
                .fixed_pos(bottom)
                .order(egui::Order::Foreground)
                .show(&ctx, |ui| {
                    egui::Frame::popup(ui.style())
                        .fill(Color32::from_rgb(255, 240, 240))
                        .stroke(egui::Stroke::new(1.5, Color32::from_rgb(200, 30, 30)))
                        .show(ui, |ui| {
                            ui.set_max_width(rect.width() - 40.0);
                            ui.label(
                                RichText::new("Shader error: keeping the last good pipeline until it is fixed")
                                    .strong()
                                    .color(Color32::from_rgb(170, 0, 0)),
                            );
                            ui.label(RichText::new(err).monospace().size(11.0).color(Color32::BLACK));
                        });
                });
            bottom.y -= 8.0;
            ui.ctx().request_repaint_after(Duration::from_millis(250));
        }
        let status = self
            .render_error
            .as_ref()
            .map(|e| (format!("render failed: {e}"), true))
            .or_else(|| {
                self.status
                    .as_ref()
                    .filter(|s| s.error || s.at.elapsed() < Duration::from_secs(6))
                    .map(|s| (s.text.clone(), s.error))
            });
        if let Some((text, error)) = status {
            if self.painter.shader_error().is_none() {
                egui::Area::new(egui::Id::unique("status"))
                    .pivot(egui::Align2::LEFT_BOTTOM)
                    .fixed_pos(bottom)
                    .order(egui::Order::Foreground)
                    .show(&ctx, |ui| {
                        egui::Frame::popup(ui.style()).show(ui, |ui| {
                            ui.set_max_width(rect.width() - 40.0);
                            ui.horizontal(|ui| {
                                let color = if error {
                                    Color32::from_rgb(170, 0, 0)
                                } else {
                                    Color32::DARK_GRAY
                                };
                                ui.label(RichText::new(&text).color(color));
                                if error && ui.small_button("×").on_hover_text("Dismiss").clicked() {
                                    self.status = None;
                                }
                            });
                        });
                    });
                if !error {
                    ui.ctx().request_repaint_after(Duration::from_secs(1));
                }
            }
        }
        if let Some(path) = &self.hovering {
            let text = format!(
                "drop to load {}",
                path.file_name()
                    .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
            );
            ui.painter_at(rect)
                .rect_filled(rect.shrink(12.0), 8.0, Color32::from_rgba_unmultiplied(60, 90, 160, 60));
            ui.painter_at(rect).text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                text,
                egui::FontId::proportional(20.0),
                Color32::from_rgb(30, 50, 110),
            );
        }
    }
}
