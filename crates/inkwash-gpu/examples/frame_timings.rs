//! Renders the teapot N times and prints the `--timings` JSON (a quick look at per-pass
//! cost before the criterion benches exist).
//!
//! `cargo run --release -p inkwash-gpu --example frame_timings -- [WIDTH HEIGHT FRAMES VARIANT FORMAT STYLE KERNEL]`
//! (KERNEL: the fused kernel, `split` (default), `compute` or `fragment`)
//! e.g. `-- 1280 720 30 multipass rgba16float watercolour`. Writes the last frame to
//! `/tmp/inkwash-frame-timings.png`.

use inkwash_gpu::{FusedKernel, GpuContext, GpuRenderer, IntermediateFormat, RenderOptions, Variant};
use inkwash_math::raster::RasterParams;
use inkwash_math::{Params, Style};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |i: usize, d: &str| args.get(i).cloned().unwrap_or_else(|| d.to_string());
    let (w, h): (u32, u32) = (arg(0, "1280").parse()?, arg(1, "720").parse()?);
    let frames: u32 = arg(2, "30").parse()?;
    let variant: Variant = arg(3, "multipass").parse()?;
    let format: IntermediateFormat = arg(4, "rgba16float").parse()?;
    let style = Style::parse(&arg(5, "watercolour")).ok_or("style: watercolour or ink")?;
    let fused_kernel: FusedKernel = arg(6, "split").parse()?;
    let ctx = GpuContext::new()?;
    eprintln!("adapter: {}", ctx.adapter_report());
    let mesh = inkwash_scene::teapot(inkwash_scene::DEFAULT_TEAPOT_SUBDIVISIONS);
    let aspect = w as f32 / h as f32;
    let cam = inkwash_scene::framed_camera(&mesh, aspect);
    let raster = RasterParams {
        view: cam.view().as_dmat4(),
        proj: cam.proj(aspect).as_dmat4(),
        width: w,
        height: h,
        cull_back_faces: true,
    };
    let params = Params::for_style(style);
    let opts = RenderOptions {
        variant,
        intermediate_format: format,
        measure_copy_floor: true,
        fused_kernel,
        ..Default::default()
    };
    let mut r = GpuRenderer::new(&ctx, opts)?;
    let textures = inkwash_math::texture::ProceduralTextures::tile(params.seed);
    let tris = mesh.triangles();
    // Two warm-up frames (lavapipe compiles shader variants on first use).
    for _ in 0..2 {
        r.render(tris, &raster, &params, &textures)?;
    }
    r.reset_timings();
    let start = std::time::Instant::now();
    let mut last = None;
    for _ in 0..frames {
        last = Some(r.render(tris, &raster, &params, &textures)?);
    }
    let wall = start.elapsed().as_secs_f64() * 1e3 / f64::from(frames);
    println!("{}", r.timings().to_json());
    eprintln!(
        "wall clock per frame (incl. readback): {wall:.2} ms; {} triangles",
        mesh.indices.len() / 3
    );
    if let Some(f) = last {
        f.output.save("/tmp/inkwash-frame-timings.png")?;
    }
    Ok(())
}
