//! Add a pass of your own to the GPU frame graph: a WGSL fragment shader run after the post
//! chain (here: a sepia tone with a vignette), before the final clamp to 8 bits. See
//! `inkwash_gpu::custom` for the shader's interface.
//!
//! `cargo run --release --example custom_pass [OUT.png]` (needs a GPU adapter; on a machine
//! without one, Mesa's lavapipe: `WGPU_BACKEND=vulkan`).

use inkwash::pipeline::Scene;
use inkwash_gpu::{CustomPass, GpuContext, GpuError, GpuRenderer, RenderOptions};
use inkwash_math::params::Params;
use inkwash_math::texture::ProceduralTextures;

/// The user pass: `common.wgsl` gives `vs_fullscreen`, `fragment_pixel` and the helpers.
pub const SEPIA: &str = r#"
//#include common.wgsl
@group(0) @binding(0) var input: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let pix = fragment_pixel(position);
    let c = clamp01_3(textureLoad(input, pix, 0).rgb);
    let i = intensity(c);
    let size = vec2<f32>(textureDimensions(input));
    let d = distance(position.xy / size, vec2<f32>(0.5, 0.5));
    let v = 1.0 - 0.6 * d * d;
    return vec4<f32>(vec3<f32>(i * 1.07, i * 0.94, i * 0.75) * v, 1.0);
}
"#;

/// Renders the teapot with the sepia pass added, to `out`. `Ok(false)` when there is no GPU
/// adapter (nothing rendered).
pub fn run(out: &std::path::Path, width: u32, height: u32) -> anyhow::Result<bool> {
    let ctx = match GpuContext::new() {
        Ok(ctx) => ctx,
        Err(GpuError::NoAdapter { reason }) => {
            eprintln!("custom_pass: no GPU adapter ({reason}); nothing rendered");
            return Ok(false);
        }
        Err(e) => return Err(e.into()),
    };
    let mut renderer = GpuRenderer::new(&ctx, RenderOptions::default())?;
    let sepia = CustomPass::new(&renderer, "sepia", SEPIA)?;
    renderer.add_pass(sepia)?;
    let scene = Scene::load("teapot", width, height)?;
    let params = Params::default();
    let textures = ProceduralTextures::generate(width, height, params.seed);
    let frame = renderer.render(scene.triangles(), &scene.raster, &params, &textures)?;
    assert!(frame.report.ran.contains(&"custom"));
    frame.output.save(out)?;
    Ok(true)
}

#[allow(dead_code)]
fn main() -> anyhow::Result<()> {
    let out = std::env::args().nth(1).unwrap_or_else(|| "custom_pass.png".into());
    run(out.as_ref(), 640, 480)?;
    Ok(())
}
