//! Shared helpers of the tests that run the `inkwash` binary: building its command line,
//! running it, and reading what it wrote.
#![allow(dead_code, missing_docs)]

use std::ffi::OsStr;
use std::path::Path;
use std::process::{Command, Output};

pub const EXE: &str = env!("CARGO_BIN_EXE_inkwash");

/// A command line written as one string, split at white space (no quoting: for literal
/// arguments without spaces).
pub fn argv(line: &str) -> Vec<&str> {
    line.split_whitespace().collect()
}

/// The binary with `args`, run in `cwd` with a runtime directory (as a desktop session has
/// one; see `main.rs`).
pub fn command<S: AsRef<OsStr>>(args: &[S], cwd: &Path) -> Command {
    in_dir(Command::new(EXE), args, cwd)
}

/// [`command`], run by `sh -c` after the shell command `setup` (a `ulimit`, say).
pub fn command_after<S: AsRef<OsStr>>(setup: &str, args: &[S], cwd: &Path) -> Command {
    let mut sh = Command::new("sh");
    sh.arg("-c").arg(format!("{setup} && exec \"$0\" \"$@\"")).arg(EXE);
    in_dir(sh, args, cwd)
}

fn in_dir<S: AsRef<OsStr>>(mut cmd: Command, args: &[S], cwd: &Path) -> Command {
    cmd.args(args)
        .current_dir(cwd)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir());
    cmd
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn assert_ok(o: &Output) {
    assert!(o.status.success(), "exit {:?}, stderr: {}", o.status.code(), stderr(o));
}

pub fn tempdir() -> tempfile::TempDir {
    tempfile::tempdir().expect("temp dir")
}

pub fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

/// The `passes` array of a `passes.json` listing or a `--timings` file.
pub fn passes(listing: &serde_json::Value) -> &[serde_json::Value] {
    listing["passes"].as_array().unwrap()
}

/// The names of [`passes`], in order.
pub fn pass_names(listing: &serde_json::Value) -> Vec<&str> {
    fn name(pass: &serde_json::Value) -> &str {
        pass["name"].as_str().unwrap()
    }
    passes(listing).iter().map(name).collect()
}

/// A deterministic photo-like test image with flat regions, gradients and pure white (paper
/// white above, paint below), written to `path`.
pub fn write_test_photo(path: &Path, w: u32, h: u32) -> image::RgbImage {
    let img = image::RgbImage::from_fn(w, h, |x, y| {
        if y < h / 4 {
            image::Rgb([255, 255, 255])
        } else if (x / 8 + y / 8) % 3 == 0 {
            image::Rgb([40, 90, 200])
        } else {
            image::Rgb([(x * 255 / w) as u8, (y * 255 / h) as u8, 128])
        }
    });
    img.save(path).unwrap();
    img
}
