//! Device faults: a lost device is an error from the renderer, never a hang or a
//! panic. The device is lost on purpose with `Device::destroy`, on a context of the test's own
//! (the shared test context stays usable for the other tests).

use std::sync::mpsc;
use std::time::Duration;

use inkwash_gpu::{GpuContext, GpuRenderer, RenderOptions};
use inkwash_math::image::Image;
use inkwash_math::texture::ProceduralTextures;
use inkwash_math::Params;

/// Runs `f` on a thread and waits at most `limit` for it: a hang is a failure.
fn within<T: Send + 'static>(limit: Duration, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(limit)
        .expect("the GPU call hung (or panicked) after the device was lost")
}

#[test]
fn a_lost_device_is_an_error_not_a_hang() {
    // Honours INKWASH_REQUIRE_GPU (a missing adapter fails instead of skipping).
    let Some(_shared) = inkwash_gpu::test_context("a_lost_device_is_an_error_not_a_hang") else {
        return;
    };
    let ctx = GpuContext::new().expect("a second context on the same adapter");
    let mut renderer = GpuRenderer::new(&ctx, RenderOptions::default()).expect("renderer");
    let input = Image {
        width: 24,
        height: 16,
        data: vec![[0.6f32, 0.5, 0.4]; 24 * 16],
    };
    let textures = ProceduralTextures::generate(24, 16, 1);
    let params = Params::default();
    // It works before the loss.
    renderer
        .stylize(&input, &params, &textures)
        .expect("stylize on a live device");

    ctx.device.destroy();
    let err = within(Duration::from_secs(60), move || {
        renderer
            .stylize(&input, &params, &textures)
            .map(|_| ())
            .map_err(|e| e.to_string())
    })
    .expect_err("stylize on a destroyed device must fail");
    eprintln!("after Device::destroy: {err}");
    assert!(err.contains("GPU device error: the GPU device was lost"), "{err}");
    assert!(!err.contains('\n'), "one line: {err}");
}

/// An out-of-memory error from the driver: a child process limits its own address space
/// (`prlimit`, util-linux) to what it has mapped plus a headroom, then stylizes a 4096×4096 image (about 1.5 GiB of
/// `rgba32float` textures). The result is an error naming the out-of-memory condition, not a
/// hang, a panic or a misleading symptom (a failed buffer map). At small headrooms the
/// allocation that fails may be a Rust one (then the process aborts before wgpu is reached),
/// so several headrooms are tried and at least one must reach the driver.
#[test]
fn out_of_memory_is_an_error() {
    let Some(_shared) = inkwash_gpu::test_context("out_of_memory_is_an_error") else {
        return;
    };
    let exe = std::env::current_exe().unwrap();
    let mut outcomes = Vec::new();
    for headroom_mib in [300u64, 400, 500, 600, 700, 800] {
        let out = std::process::Command::new(&exe)
            .args(["--exact", "oom_child", "--nocapture", "--test-threads=1"])
            .env("INKWASH_OOM_CHILD_HEADROOM_MIB", headroom_mib.to_string())
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
        let result = text
            .lines()
            .find_map(|l| l.split_once("OOM-CHILD-RESULT: ").map(|(_, r)| r))
            .map(String::from);
        eprintln!("headroom {headroom_mib} MiB: exit {:?}, {result:?}", out.status.code());
        assert!(
            !text.contains("panicked") || result.is_none(),
            "a panic inside the renderer: {text}"
        );
        outcomes.push(result);
    }
    let reached: Vec<&String> = outcomes.iter().flatten().collect();
    assert!(!reached.is_empty(), "no headroom reached the driver: {outcomes:?}");
    for r in &reached {
        assert!(r.starts_with("Err(") || r == &"Ok", "{r}");
    }
    assert!(
        reached.iter().any(|r| r.to_lowercase().contains("out of memory")),
        "no run reported the out-of-memory error itself: {reached:?}"
    );
}

/// Child half of [`out_of_memory_is_an_error`]: limits its address space, then renders a frame
/// too big for it. Prints the outcome on one line.
#[test]
fn oom_child() {
    let Ok(headroom) = std::env::var("INKWASH_OOM_CHILD_HEADROOM_MIB") else {
        return;
    };
    let headroom: u64 = headroom.parse::<u64>().unwrap() << 20;
    let side = 4096u32;
    let ctx = GpuContext::new().expect("context");
    let mut renderer = GpuRenderer::new(&ctx, RenderOptions::default()).expect("renderer");
    let input = Image {
        width: side,
        height: side,
        data: vec![[0.6f32, 0.5, 0.4]; (side * side) as usize],
    };
    let textures = ProceduralTextures::generate(64, 64, 1);
    let params = Params::default();
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let mapped_kib: u64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmSize:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap();
    let limit = mapped_kib * 1024 + headroom;
    // util-linux's prlimit on this very process (the workspace forbids the `unsafe` of a
    // direct setrlimit): only the soft limit, so nothing needs privileges.
    let set = std::process::Command::new("prlimit")
        .args(["--pid", &std::process::id().to_string(), &format!("--as={limit}:")])
        .status()
        .expect("prlimit (util-linux) runs");
    assert!(set.success());
    let r = renderer.stylize(&input, &params, &textures);
    println!(
        "OOM-CHILD-RESULT: {}",
        match r {
            Ok(_) => "Ok".to_string(),
            Err(e) => format!("Err({e})"),
        }
    );
}
