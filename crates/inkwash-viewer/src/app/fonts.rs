//! The viewer's fonts.

use std::sync::Arc;

/// egui's own fonts (what its `default_fonts` feature installs): Ubuntu Light for text, Hack
/// for monospace, then the icon and emoji fonts as fallbacks.
pub(super) fn fonts() -> egui::FontDefinitions {
    use egui::{FontData, FontFamily, FontTweak};
    use epaint_default_fonts as f;
    let mut defs = egui::FontDefinitions::empty();
    let scaled = |bytes: &'static [u8], scale: f32| {
        Arc::new(FontData::from_static(bytes).tweak(FontTweak {
            scale,
            ..Default::default()
        }))
    };
    defs.font_data
        .insert("Hack".into(), Arc::new(FontData::from_static(f::HACK_REGULAR)));
    defs.font_data
        .insert("Ubuntu-Light".into(), Arc::new(FontData::from_static(f::UBUNTU_LIGHT)));
    defs.font_data.insert("egui-icons".into(), scaled(f::EGUI_ICONS, 0.9));
    defs.font_data
        .insert("NotoEmoji-Regular".into(), scaled(f::NOTO_EMOJI_REGULAR, 0.81));
    defs.font_data
        .insert("emoji-icon-font".into(), scaled(f::EMOJI_ICON, 0.9));
    let fallback = ["egui-icons", "NotoEmoji-Regular", "emoji-icon-font"];
    let family = |first: &[&str]| {
        first
            .iter()
            .chain(&fallback)
            .map(|s| (*s).to_string())
            .collect::<Vec<_>>()
    };
    defs.families
        .insert(FontFamily::Monospace, family(&["Hack", "Ubuntu-Light"]));
    defs.families
        .insert(FontFamily::Proportional, family(&["Ubuntu-Light"]));
    defs
}
