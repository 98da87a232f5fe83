//! Where things are: the workspace root, the target directory, the shared models.

use std::path::PathBuf;

/// The workspace root (the directory holding the top-level `Cargo.toml`).
pub fn root() -> PathBuf {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    manifest.parent().map(PathBuf::from).unwrap_or(manifest)
}

/// Cargo's target directory: `$CARGO_TARGET_DIR` when set, else `<root>/target`.
pub fn target_dir() -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(dir) if !dir.is_empty() => {
            let dir = PathBuf::from(dir);
            if dir.is_absolute() {
                dir
            } else {
                root().join(dir)
            }
        }
        _ => root().join("target"),
    }
}

/// The shared test meshes: `<root>/../shared/models`. They are read from there and never
/// copied into the repository.
pub fn shared_models() -> PathBuf {
    root().join("..").join("shared").join("models")
}

/// A path relative to the root, for messages (`goldens/teapot.toml`); absolute if outside.
pub fn display(path: &std::path::Path) -> String {
    let root = root();
    match path.strip_prefix(&root) {
        Ok(rel) => rel.display().to_string(),
        Err(_) => path.display().to_string(),
    }
}
