//! Shaders read from a directory at run time (`GpuRenderer::with_shader_dir`): an intact
//! copy renders exactly like the embedded shaders; a broken file is reported with naga's
//! rendered diagnostic naming the file and line, so the viewer can keep its last good
//! pipeline and `cargo xtask mutate` can run mutants without touching the tree.

mod common;

use inkwash_gpu::{GpuError, GpuRenderer, RenderOptions};
use inkwash_math::Params;

fn copy_shaders(to: &std::path::Path) {
    let from = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shaders");
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
}

#[test]
fn shader_dir_copy_matches_embedded_and_errors_are_diagnosed() {
    let Some(ctx) = inkwash_gpu::test_context("shader_dir_copy_matches_embedded_and_errors_are_diagnosed") else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("inkwash-shader-dir-{}", std::process::id()));
    copy_shaders(&dir);
    let img = common::test_image(29, 17, 3);
    let params = Params::default();
    let mut embedded = GpuRenderer::new(&ctx, RenderOptions::default()).unwrap();
    let textures = inkwash_math::texture::ProceduralTextures::tile(params.seed);
    let a = embedded.stylize(&img, &params, &textures).unwrap();
    let mut from_dir = GpuRenderer::with_shader_dir(&ctx, RenderOptions::default(), &dir).unwrap();
    let b = from_dir.stylize(&img, &params, &textures).unwrap();
    assert_eq!(a.output, b.output);

    // Break a helper in common.wgsl: the diagnostic points into common.wgsl, with a caret.
    let common_path = dir.join("common.wgsl");
    let text = std::fs::read_to_string(&common_path).unwrap();
    let broken = text.replacen("fn darken(", "fn darken(oops ", 1);
    assert_ne!(broken, text, "common.wgsl defines darken");
    std::fs::write(&common_path, broken).unwrap();
    match GpuRenderer::with_shader_dir(&ctx, RenderOptions::default(), &dir) {
        Err(GpuError::Shader { file, message }) => {
            assert_eq!(file, "shaders/common.wgsl", "{message}");
            assert!(message.contains("common.wgsl:"), "{message}");
            assert!(message.contains('^'), "no caret in: {message}");
        }
        Err(e) => panic!("expected a shader error, got {e}"),
        Ok(_) => panic!("a broken shader must not build"),
    }
    // The renderer built before keeps working.
    assert_eq!(from_dir.stylize(&img, &params, &textures).unwrap().output, a.output);
    let _ = std::fs::remove_dir_all(&dir);
}
