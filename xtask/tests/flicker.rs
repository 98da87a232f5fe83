//! `cargo xtask flicker` under `cargo test`: on a short teapot turntable, object-space
//! pigment flickers at least 5× less than screen-space pigment (the bar; the README's
//! figure is the 36-frame, 256×256 run of `cargo xtask flicker`).

#[test]
fn object_pigment_space_flickers_at_least_5x_less() {
    let opts = xtask::flicker::Options {
        frames: 12,
        width: 128,
        height: 128,
        ..Default::default()
    };
    let [screen, object] = xtask::flicker::run(&opts).expect("flicker runs");
    eprintln!(
        "flicker screen {:.5}, object {:.5}, over {:.0} pixels",
        screen.mean, object.mean, screen.pixels
    );
    assert!(
        screen.pixels > 1000.0 && object.pixels > 1000.0,
        "{screen:?} {object:?}"
    );
    assert!(screen.mean > 5.0 * object.mean, "screen {screen:?} object {object:?}");
}
