//! Presets: the TOML format of `inkwash render --preset` ([`inkwash_math::params::Preset`]),
//! saved and loaded by the viewer, and the named presets shipped in `assets/presets/`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use inkwash_math::params::Preset;
use inkwash_math::Params;

use crate::state::UiState;

/// A named preset shipped with inkwash (embedded, so it is there whatever the directory).
#[derive(Clone, Copy, Debug)]
pub struct Shipped {
    /// The name, = the file stem in `assets/presets/`.
    pub name: &'static str,
    /// The TOML text.
    pub text: &'static str,
}

/// The presets in `assets/presets/`.
pub const SHIPPED: &[Shipped] = &[
    Shipped {
        name: "wet-wash",
        text: include_str!("../../../assets/presets/wet-wash.toml"),
    },
    Shipped {
        name: "dry-brush-paper",
        text: include_str!("../../../assets/presets/dry-brush-paper.toml"),
    },
    Shipped {
        name: "sumi-e",
        text: include_str!("../../../assets/presets/sumi-e.toml"),
    },
    Shipped {
        name: "wet-in-wet",
        text: include_str!("../../../assets/presets/wet-in-wet.toml"),
    },
    Shipped {
        name: "xuan-ink",
        text: include_str!("../../../assets/presets/xuan-ink.toml"),
    },
];

/// Parses preset text: the engine's parser ([`inkwash_engine::setup::parse_preset`]), the
/// one `render --preset` uses. Unknown keys (with the closest valid key suggested),
/// non-finite numbers and a `texture_scale` ≤ 0 are errors, one line each, with the line
/// number where there is one.
pub use inkwash_engine::setup::parse_preset as parse;

/// Reads and parses a preset file; errors name the file: the engine's
/// [`inkwash_engine::setup::load_preset`], as for `render --preset`.
pub use inkwash_engine::setup::load_preset as load;

/// Rejects what no render can use: non-finite values, `texture_scale` ≤ 0 (see
/// [`Params::check`], shared with `render --preset`).
pub fn check(p: &Params) -> Result<(), String> {
    p.check().map_err(|e| e.to_string())
}

/// The state a preset gives, as `render --preset` does: the preset's style (or the current
/// one) with its defaults, then the preset's values, and its material tables.
pub fn apply(current: &UiState, preset: &Preset) -> UiState {
    let style = preset.style.unwrap_or(current.params.style);
    let mut p = Params::for_style(style);
    preset.apply(&mut p);
    p.style = style;
    let mut state = UiState::new(p);
    state.materials = preset.material.clone();
    state
}

/// The preset TOML of a state: every parameter, as rendered (disabled effects at their
/// identity values), so `render --preset` paints the same picture.
pub fn to_toml(state: &UiState) -> String {
    let header = "# inkwash preset: `inkwash render --preset FILE` or load it in `inkwash view`.\n";
    let preset = Preset {
        material: state.materials.clone(),
        ..Preset::from_params(&state.effective())
    };
    let body = toml::to_string(&preset).expect("a preset serialises");
    format!("{header}{body}")
}

/// Writes [`to_toml`] to `path` (its directory created if missing) atomically, through the
/// engine's [`inkwash_engine::output::write_atomic`] (a temporary file and a rename).
pub fn save(path: &Path, state: &UiState) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    inkwash_engine::output::write_atomic(path, to_toml(state).as_bytes())
}

/// Where the preset files live: `assets/presets` under the current directory if it exists,
/// else the source tree's.
pub fn default_dir() -> PathBuf {
    let local = PathBuf::from("assets/presets");
    if local.is_dir() {
        return local;
    }
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/presets"))
}

/// The `*.toml` files in `dir`, sorted (none if it cannot be read).
pub fn list(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::Effect;
    use inkwash_math::Style;

    #[test]
    fn preset_round_trips() {
        for style in [Style::Watercolour, Style::Ink] {
            let mut ui = UiState::new(Params::for_style(style));
            ui.params.color = [0.9, 0.3, 0.1];
            ui.params.light = [-0.2, 0.8, 0.1];
            ui.params.cel_scales = [1.0, 0.7, 0.35, 0.1];
            ui.params.wobble = 0.0071;
            ui.params.wobble_centred = true;
            ui.params.texture_scale = 2.5;
            ui.params.seed = 12345678901;
            ui.set_enabled(Effect(crate::state::ParamKey::DispersionBeta), false);
            let text = to_toml(&ui);
            let back = apply(&UiState::new(Params::default()), &parse(&text).unwrap());
            assert_eq!(back.effective(), ui.effective(), "{text}");
            // Bit-exact floats through TOML.
            assert_eq!(back.effective().wobble.to_bits(), 0.0071f32.to_bits());
            // A disabled effect is saved as its identity and loads switched off.
            assert!(!back.is_enabled(Effect(crate::state::ParamKey::DispersionBeta)));
            assert!(text.contains("dispersion_beta = 0.0"), "{text}");
            // And saving again gives the same file.
            assert_eq!(to_toml(&back), text);
        }
    }

    #[test]
    fn save_and_load_files() {
        let dir = std::env::temp_dir().join(format!("inkwash-viewer-presets-{}", std::process::id()));
        let path = dir.join("sub/mine.toml");
        let mut ui = UiState::new(Params::for_style(Style::Ink));
        ui.params.edge_density = 2.75;
        save(&path, &ui).unwrap();
        assert_eq!(list(&dir.join("sub")), vec![path.clone()]);
        let back = apply(&UiState::new(Params::default()), &load(&path).unwrap());
        assert_eq!(back.effective(), ui.effective());
        std::fs::write(&path, "edge_densty = 2\n").unwrap();
        let e = load(&path).unwrap_err().to_string();
        assert!(
            e.contains("mine.toml")
                && e.contains("line 1")
                && e.contains("edge_densty")
                && e.contains("did you mean `edge_density`"),
            "{e}"
        );
        std::fs::write(&path, "texture_scale = 0\n").unwrap();
        assert!(load(&path).unwrap_err().to_string().contains("texture_scale"));
        std::fs::write(&path, "wobble = nan\n").unwrap();
        assert!(load(&path).unwrap_err().to_string().contains("finite"));
        let e = load(&dir.join("missing.toml")).unwrap_err().to_string();
        assert!(e.contains("cannot read preset"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_partial_preset_keeps_the_style_defaults() {
        let ui = apply(
            &UiState::new(Params::default()),
            &parse("style = \"ink\"\nwobble = 0.01\n").unwrap(),
        );
        let want = Params {
            wobble: 0.01,
            ..Params::for_style(Style::Ink)
        };
        assert_eq!(ui.effective(), want);
    }

    #[test]
    fn shipped_presets_parse_and_are_in_the_directory() {
        let dir = default_dir();
        let files = list(&dir);
        for s in SHIPPED {
            let p = parse(s.text).unwrap_or_else(|e| panic!("{}: {e}", s.name));
            assert!(p.style.is_some(), "{} names its style", s.name);
            let path = dir.join(format!("{}.toml", s.name));
            assert!(files.contains(&path), "{} in {}", s.name, dir.display());
            assert_eq!(std::fs::read_to_string(&path).unwrap(), s.text);
            // Loading it and saving it again gives the same painting.
            let ui = apply(&UiState::new(Params::default()), &p);
            let again = apply(&ui, &parse(&to_toml(&ui)).unwrap());
            assert_eq!(again.effective(), ui.effective(), "{}", s.name);
        }
        assert_eq!(
            SHIPPED.iter().map(|s| s.name).collect::<Vec<_>>(),
            ["wet-wash", "dry-brush-paper", "sumi-e", "wet-in-wet", "xuan-ink"]
        );
    }

    /// A preset with material tables survives save and load, tables included.
    #[test]
    fn material_tables_round_trip() {
        let mut ui = UiState::new(Params::default());
        ui.set_material_override("apple", crate::state::ParamKey::Granulation, true);
        let mut p = ui.material_params("apple");
        p.granulation = 2.5;
        ui.set_material_params("apple", &p);
        let text = to_toml(&ui);
        assert!(text.contains("[material.apple]"), "{text}");
        let back = apply(&UiState::new(Params::default()), &parse(&text).unwrap());
        assert_eq!(back.materials, ui.materials);
        assert_eq!(back.effective(), ui.effective());
    }
}
