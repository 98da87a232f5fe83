//! The `examples/` run under `cargo test`: each example's body is a `pub fn run`, and this
//! test includes the example's own source file (`#[path]`) and calls it, so what is tested is
//! exactly what `cargo run --example NAME` runs (`cargo build --examples` builds their
//! `main`s).
//!
//! The GPU example follows the "GPU required means required" rule: without an adapter it
//! renders nothing and says so, and with `INKWASH_REQUIRE_GPU=1` that is a failure.

#[path = "../examples/render_teapot.rs"]
mod render_teapot;

#[path = "../examples/stylize_image.rs"]
mod stylize_image;

#[path = "../examples/custom_pass.rs"]
mod custom_pass;

fn decoded(path: &std::path::Path) -> image::RgbImage {
    image::open(path).unwrap().to_rgb8()
}

#[test]
fn render_teapot_example_writes_a_painting() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("teapot.png");
    render_teapot::run(&out, 96, 72).unwrap();
    let img = decoded(&out);
    assert_eq!(img.dimensions(), (96, 72));
    // Ink on paper: some dark pixels, and the paper around them.
    assert!(img.pixels().any(|p| p[0] < 100) && img.pixels().any(|p| p[0] > 200));
}

#[test]
fn stylize_image_example_paints_the_input() {
    let dir = tempfile::tempdir().unwrap();
    let input = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("goldens/inputs/landscape.png");
    let out = dir.path().join("stylized.png");
    stylize_image::run(&input, &out).unwrap();
    let (a, b) = (decoded(&input), decoded(&out));
    assert_eq!(a.dimensions(), b.dimensions());
    assert_ne!(a, b, "the passes changed the picture");
}

#[test]
fn custom_pass_example_adds_a_pass_to_the_graph() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("custom.png");
    let rendered = custom_pass::run(&out, 96, 72).unwrap();
    if !rendered {
        assert!(
            std::env::var_os("INKWASH_REQUIRE_GPU").is_none_or(|v| v != "1"),
            "INKWASH_REQUIRE_GPU=1 but there is no GPU adapter for the custom_pass example"
        );
        return;
    }
    let img = decoded(&out);
    // Sepia: red ≥ green ≥ blue everywhere the pass wrote (every pixel).
    assert!(img.pixels().all(|p| p[0] >= p[1] && p[1] >= p[2]), "not sepia");
    // The vignette darkens the corners below the centre's paper.
    assert!(img.get_pixel(0, 0)[0] < img.get_pixel(48, 2)[0]);
}
