//! Preset text → a preset or a one-line error, never a panic; what is accepted is usable.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // `load_preset` rejects non-UTF-8 before parsing; the parser only ever sees text.
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match inkwash_engine::setup::parse_preset(text) {
        Ok(preset) => {
            // Whatever parse_preset accepts, the parameter check accepts too.
            for style in [inkwash_math::Style::Watercolour, inkwash_math::Style::Ink] {
                let mut p = inkwash_math::Params::for_style(style);
                preset.apply(&mut p);
                if let Err(e) = inkwash_engine::setup::validate_params(&p) {
                    panic!("parse_preset accepted what validate_params rejects: {e:#}");
                }
            }
        }
        Err(msg) => assert!(!msg.contains('\n'), "a multi-line error: {msg:?}"),
    }
});
