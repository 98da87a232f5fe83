//! The inkwash CLI: argument parsing and calls into the crates. Thin by design.
//!
//! Exit codes: 0 success, 1 input or runtime error, 2 usage error. Every error is one line,
//! `error: …`, naming the file and the problem; no panic or backtrace reaches the user.

use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches};
use inkwash::{cli, commands};

fn main() -> ExitCode {
    // `--timings`' `phases.total_ms` counts from here.
    inkwash_engine::commands::process_start();
    quiet_vulkan_device_select();
    // A panic is a bug, but the user still gets one line and exit code 1.
    std::panic::set_hook(Box::new(|info| {
        let msg = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".into());
        let loc = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        eprintln!("error: internal error (please report): {}{loc}", msg.replace('\n', " "));
    }));
    // The argument structs live in the engine crate, where clap's `about` would read the
    // engine's package description; `--help` describes this binary's package, as before.
    let mut command = cli::Cli::command()
        .about(env!("CARGO_PKG_DESCRIPTION"))
        .version(env!("CARGO_PKG_VERSION"));
    let parsed = command
        .try_get_matches_from_mut(std::env::args_os())
        .and_then(|mut m| cli::Cli::from_arg_matches_mut(&mut m).map_err(|e| e.format(&mut command)));
    let cli = match parsed {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                let _ = e.print();
                return ExitCode::from(2);
            }
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("error: invalid usage");
            eprintln!("{first} (see --help)");
            return ExitCode::from(2);
        }
    };
    inkwash::interrupt::install();
    match std::panic::catch_unwind(|| commands::run(cli)) {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(e)) => {
            eprintln!("error: {}", format!("{e:#}").replace('\n', " "));
            ExitCode::from(1)
        }
        Err(_) => ExitCode::from(1),
    }
}

/// Mesa's implicit Vulkan layer `VK_LAYER_MESA_device_select` connects to a Wayland display
/// while the adapters are enumerated, and libwayland prints "error: XDG_RUNTIME_DIR is
/// invalid or not set in the environment." when there is no runtime directory (a headless
/// run, CI, a cron job). The layer only reorders adapters, and inkwash picks its adapter
/// itself (`WGPU_ADAPTER_NAME`), so without a runtime directory the layer is switched off
/// through the switch its manifest declares (`NODEVICE_SELECT=1`) unless the user set it.
/// Called first thing in `main`, before any thread exists.
fn quiet_vulkan_device_select() {
    let runtime_dir = std::env::var_os("XDG_RUNTIME_DIR").filter(|d| std::path::Path::new(d).is_dir());
    if runtime_dir.is_none() && std::env::var_os("NODEVICE_SELECT").is_none() {
        std::env::set_var("NODEVICE_SELECT", "1");
    }
}
