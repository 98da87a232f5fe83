//! Ctrl-C: the handler removes every temporary file in flight and exits at once with code
//! 130, so an interrupted render stops promptly, leaves no partial output and clobbers
//! nothing (outputs only ever replace their targets by rename).

use std::path::{Path, PathBuf};
use std::sync::Mutex;

static IN_FLIGHT: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Installs the handler.
///
/// The handler holds the registry of temporary files from its first step to the exit. Every
/// write path registers its temporary file before creating it and forgets it before returning
/// (on success or failure), so while the handler runs the main thread can neither start a new
/// temporary file nor report an error that the removal caused (a rename of a file just
/// removed): it waits, and the process exits with 130. A file registered an instant before
/// Ctrl-C may not exist yet at the first removal, so the handler waits [`SETTLE`] for such a
/// creation and removes again.
pub fn install() {
    let _ = ctrlc::set_handler(|| {
        let held = IN_FLIGHT.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        remove_all(&held);
        std::thread::sleep(SETTLE);
        remove_all(&held);
        eprintln!("error: interrupted");
        std::process::exit(130);
    });
}

/// How long the handler waits between its two removal passes.
pub const SETTLE: std::time::Duration = std::time::Duration::from_millis(20);

fn remove_all(files: &[PathBuf]) {
    for f in files {
        let _ = std::fs::remove_file(f);
    }
}

/// Records a temporary file that the handler must remove if Ctrl-C comes.
pub fn register_temp(path: &Path) {
    if let Ok(mut v) = IN_FLIGHT.lock() {
        v.push(path.to_path_buf());
    }
}

/// Forgets a temporary file (renamed into place or removed).
pub fn unregister_temp(path: &Path) {
    if let Ok(mut v) = IN_FLIGHT.lock() {
        v.retain(|p| p != path);
    }
}
