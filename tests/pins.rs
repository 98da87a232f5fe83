//! Pinned renders: the default teapot, the ogre in ink and a `stylize`, on both backends,
//! must equal pixel for pixel the PNGs in `tests/pins/`.
//!
//! The pins were first rendered by the tree at e44ee24, before the pass-registry refactor,
//! and re-rendered when the look was retuned (the fine paper tooth and the painted defaults:
//! warm paper, bleeding, granulation, ink diffusion), and again when the textures moved to
//! one fixed 1024 tile with the turbulence read magnified (22 Dec 2026: the same look, the
//! turbulence's blotches a little larger at 1280×720), and looked at each time. They hold a
//! refactor to being behaviour-preserving: a
//! change that alters a single output byte fails here. They change only when an output is
//! meant to change; then re-render them with the commands in [`PINS`] and look at the diff.

use std::path::{Path, PathBuf};
use std::process::Command;

/// One pinned render: its PNG under `tests/pins/` (`{name}-{backend}.png`) and the
/// arguments of the `inkwash` command that makes it (`-o` and `--backend` are added).
struct Pin {
    name: &'static str,
    args: &'static [&'static str],
}

const PINS: &[Pin] = &[
    Pin {
        name: "teapot",
        args: &["render"],
    },
    Pin {
        name: "ogre-ink",
        args: &["render", "../shared/models/ogre.obj", "--style", "ink"],
    },
    Pin {
        name: "stylize-landscape",
        args: &["stylize", "goldens/inputs/landscape.png"],
    },
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn rgba(path: &Path) -> image::RgbaImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgba8()
}

fn check(backend: &str) {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut failures = Vec::new();
    for pin in PINS {
        let out = dir.path().join(format!("{}-{backend}.png", pin.name));
        let o = Command::new(env!("CARGO_BIN_EXE_inkwash"))
            .args(pin.args)
            .arg("-o")
            .arg(&out)
            .args(["--backend", backend])
            .current_dir(root())
            .env("XDG_RUNTIME_DIR", std::env::temp_dir())
            .output()
            .expect("the binary runs");
        assert!(
            o.status.success(),
            "{} ({backend}): exit {:?}: {}",
            pin.name,
            o.status.code(),
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(
            o.stdout.is_empty() && o.stderr.is_empty(),
            "{}: prints nothing",
            pin.name
        );
        let pinned = root().join("tests/pins").join(format!("{}-{backend}.png", pin.name));
        let (want, got) = (rgba(&pinned), rgba(&out));
        if want.dimensions() != got.dimensions() {
            failures.push(format!(
                "{}: size {:?}, pinned {:?}",
                pin.name,
                got.dimensions(),
                want.dimensions()
            ));
            continue;
        }
        let differing = want.pixels().zip(got.pixels()).filter(|(a, b)| a != b).count();
        let max = want
            .as_raw()
            .iter()
            .zip(got.as_raw())
            .map(|(a, b)| a.abs_diff(*b))
            .max()
            .unwrap_or(0);
        if differing > 0 {
            failures.push(format!(
                "{} ({backend}): {differing} pixels differ from {} (max {max}/255)",
                pin.name,
                pinned.display()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn cpu_renders_equal_the_pins() {
    check("cpu");
}

#[test]
fn gpu_renders_equal_the_pins() {
    if inkwash_gpu::test_context("pins: gpu_renders_equal_the_pins").is_none() {
        return;
    }
    check("gpu");
}
