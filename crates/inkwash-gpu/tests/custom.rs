//! User passes (`CustomPass`, `GpuRenderer::add_pass`): an identity pass leaves the frame
//! byte-identical (so running the chain full-screen for it changes nothing), a pass really
//! runs and changes the output, and a broken shader is a `GpuError::Shader`.

mod common;

use inkwash_gpu::{CustomPass, GpuError, IntermediateFormat, RenderOptions};
use inkwash_math::texture::ProceduralTextures;
use inkwash_math::{Params, Style};

const COPY: &str = "//#include common.wgsl
@group(0) @binding(0) var input: texture_2d<f32>;
@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    return vec4<f32>(textureLoad(input, fragment_pixel(position), 0).rgb, 1.0);
}
";

const INVERT: &str = "//#include common.wgsl
@group(0) @binding(0) var input: texture_2d<f32>;
@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let c = clamp01_3(textureLoad(input, fragment_pixel(position), 0).rgb);
    return vec4<f32>(1.0 - c.x, 1.0 - c.y, 1.0 - c.z, 1.0);
}
";

#[test]
fn user_passes_run_in_the_graph() {
    let Some(ctx) = inkwash_gpu::test_context("user_passes_run_in_the_graph") else {
        return;
    };
    let mesh = common::teapot_mesh();
    let (w, h) = (120, 90);
    let raster = common::camera(&mesh, w, h, true);
    for params in [Style::Watercolour, Style::Ink].map(Params::for_style) {
        let textures = ProceduralTextures::generate(w, h, params.seed);
        let mut r = common::renderer(&ctx, RenderOptions::default());
        let plain = common::render(&mut r, &mesh, &raster, &params, &textures);
        r.add_pass(CustomPass::new(&r, "copy", COPY).unwrap()).unwrap();
        let copied = common::render(&mut r, &mesh, &raster, &params, &textures);
        assert_eq!(copied.report.ran.iter().filter(|n| **n == "custom").count(), 1);
        assert_eq!(plain.output, copied.output, "an identity user pass changes nothing");
        r.add_pass(CustomPass::new(&r, "invert", INVERT).unwrap()).unwrap();
        let inverted = common::render(&mut r, &mesh, &raster, &params, &textures);
        for (p, q) in plain.output.pixels().zip(inverted.output.pixels()) {
            for k in 0..3 {
                assert!((i32::from(p[k]) + i32::from(q[k]) - 255).abs() <= 1, "{p:?} {q:?}");
            }
        }
        r.clear_passes();
        let again = common::render(&mut r, &mesh, &raster, &params, &textures);
        assert_eq!(plain.output, again.output);
    }
    let half = RenderOptions {
        intermediate_format: IntermediateFormat::Rgba16Float,
        ..Default::default()
    };
    let r = common::renderer(&ctx, half);
    let broken = CustomPass::new(
        &r,
        "broken",
        "//#include common.wgsl\nfn fs_main() -> f32 { return x; }\n",
    );
    assert!(matches!(broken, Err(GpuError::Shader { .. })), "{broken:?}");
    if ctx.supports_format(IntermediateFormat::Rgba32Float) {
        let mut other = common::format_renderer(&ctx, IntermediateFormat::Rgba32Float);
        let pass = CustomPass::new(&r, "copy", COPY).unwrap();
        assert!(matches!(other.add_pass(pass), Err(GpuError::InvalidInput(_))));
    }
}
