//! Device faults (issue 7): a lost device is an error from the renderer, never a hang or a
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
    assert!(err.contains("GPU device error"), "{err}");
    assert!(!err.contains('\n'), "one line: {err}");
}
