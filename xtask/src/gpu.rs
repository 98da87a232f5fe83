//! "GPU required means required": how xtask treats a GPU backend that is not there.
//!
//! With no adapter (or a build whose GPU backend is not available), GPU work is skipped
//! with a loud notice. With `INKWASH_REQUIRE_GPU=1` (set by `.ci/run`) it is a failure, so CI
//! can never pass silently on a machine without lavapipe.

/// The environment variable that turns a missing GPU into a failure (the same one the
/// `inkwash-gpu` tests read).
pub const REQUIRE_GPU_ENV: &str = inkwash_gpu::context::REQUIRE_GPU_ENV;

/// True when `INKWASH_REQUIRE_GPU=1`.
pub fn required() -> bool {
    std::env::var(REQUIRE_GPU_ENV).is_ok_and(|v| v.trim() == "1")
}

/// True when `err` says the GPU cannot run here at all — an
/// [`inkwash_gpu::GpuError::NoAdapter`] anywhere in its chain — as opposed to a GPU that
/// exists and failed (that is always a failure, never a skip).
pub fn is_unavailable(err: &anyhow::Error) -> bool {
    err.chain().any(|e| {
        matches!(
            e.downcast_ref::<inkwash_gpu::GpuError>(),
            Some(inkwash_gpu::GpuError::NoAdapter { .. })
        )
    })
}

/// Prints the loud skip notice for `what` (e.g. `golden case teapot-ink`).
pub fn skip_notice(what: &str, reason: &str) {
    eprintln!(
        "\n************************************************************\n\
         SKIPPED (no GPU adapter): {what}\n  {reason}\n  \
         (set {REQUIRE_GPU_ENV}=1 to make this a failure)\n\
         ************************************************************\n"
    );
}
