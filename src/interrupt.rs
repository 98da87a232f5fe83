//! Ctrl-C: the handler removes every temporary file in flight and exits at once with code
//! 130, so an interrupted render stops promptly, leaves no partial output and clobbers
//! nothing (outputs only ever replace their targets by rename).

use std::path::{Path, PathBuf};
use std::sync::Mutex;

static IN_FLIGHT: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Installs the handler.
///
/// A temporary file is registered just before it is created, so one registered an instant
/// before Ctrl-C may not exist yet when the handler first looks: the handler removes what is
/// registered, waits [`SETTLE`] for such a creation to happen, then removes again while
/// holding the registry (so nothing new can be registered) and exits.
pub fn install() {
    let _ = ctrlc::set_handler(|| {
        remove_all(&IN_FLIGHT.lock().map(|v| v.clone()).unwrap_or_default());
        std::thread::sleep(SETTLE);
        let held = IN_FLIGHT.lock();
        if let Ok(files) = &held {
            remove_all(files);
        }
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
