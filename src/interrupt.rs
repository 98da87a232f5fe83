//! Ctrl-C: the handler removes every temporary file in flight and exits at once with code
//! 130, so an interrupted render stops promptly, leaves no partial output and clobbers
//! nothing (outputs only ever replace their targets by rename).

use std::path::{Path, PathBuf};
use std::sync::Mutex;

static IN_FLIGHT: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Installs the handler.
pub fn install() {
    let _ = ctrlc::set_handler(|| {
        let files = IN_FLIGHT.lock().map(|v| v.clone()).unwrap_or_default();
        for f in files {
            let _ = std::fs::remove_file(f);
        }
        eprintln!("error: interrupted");
        std::process::exit(130);
    });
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
