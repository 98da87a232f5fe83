//! "GPU required means required": with no adapter, a GPU test prints a loud skip notice and
//! passes; with `INKWASH_REQUIRE_GPU=1` it fails. Checked by re-running this test binary
//! with `WGPU_BACKEND=metal` (no such adapter on Linux/Windows; on macOS the check is
//! skipped).

/// Runs only as the child process: asks for a test context.
#[test]
fn probe_child() {
    if std::env::var_os("INKWASH_PROBE_CHILD").is_none() {
        return;
    }
    let ctx = inkwash_gpu::test_context("probe_child");
    assert!(ctx.is_none(), "the child expects no adapter");
}

fn run_child(require: bool) -> std::process::Output {
    let exe = std::env::current_exe().unwrap();
    let mut cmd = std::process::Command::new(exe);
    cmd.args(["probe_child", "--exact", "--nocapture", "--test-threads", "1"])
        .env("INKWASH_PROBE_CHILD", "1")
        .env("WGPU_BACKEND", "metal")
        .env_remove("WGPU_ADAPTER_NAME");
    if require {
        cmd.env(inkwash_gpu::context::REQUIRE_GPU_ENV, "1");
    } else {
        cmd.env_remove(inkwash_gpu::context::REQUIRE_GPU_ENV);
    }
    cmd.output().unwrap()
}

#[test]
fn missing_adapter_skips_loudly_or_fails_when_required() {
    if std::env::var_os("INKWASH_PROBE_CHILD").is_some() || cfg!(target_os = "macos") {
        return;
    }
    let skipped = run_child(false);
    let err = String::from_utf8_lossy(&skipped.stderr);
    assert!(
        skipped.status.success(),
        "without INKWASH_REQUIRE_GPU the test passes (skips): {err}"
    );
    assert!(
        err.contains("SKIPPED (no GPU adapter): probe_child"),
        "loud skip notice missing: {err}"
    );
    assert!(
        err.contains("mesa-vulkan-drivers"),
        "the notice says how to get an adapter: {err}"
    );

    let required = run_child(true);
    let out = String::from_utf8_lossy(&required.stdout).to_string() + &String::from_utf8_lossy(&required.stderr);
    assert!(
        !required.status.success(),
        "with INKWASH_REQUIRE_GPU=1 a missing adapter fails: {out}"
    );
    assert!(
        out.contains("INKWASH_REQUIRE_GPU=1 but there is no GPU adapter for test probe_child"),
        "{out}"
    );
}
