//! criterion benchmarks of the pipeline: each post pass alone, whole frames in both
//! variants at 512², 1280×720, 1920×1080 and 3840×2160, triangle counts of 10k, 100k and 1M
//! (the teapot subdivided), the CPU reference renderer at 512² and 1280×720, and the math
//! functions.
//!
//! `cargo bench -p inkwash-gpu` measures (wall clock per call, readback included; the
//! per-pass GPU times and the time-vs-error table are `cargo xtask bench`'s). Under
//! `cargo test` every benchmark runs once, in criterion's test mode and at small sizes, as a
//! smoke test: nothing is timed there. Without a GPU adapter the GPU groups are skipped with
//! a notice (a failure with `INKWASH_REQUIRE_GPU=1`).
#![allow(missing_docs)] // criterion_group! generates undocumented functions

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use inkwash_gpu::{FusedKernel, GpuRenderer, IntermediateFormat, PostPass, RenderOptions, Variant};
use inkwash_math::image::Image;
use inkwash_math::raster::{RasterParams, Triangles};
use inkwash_math::reference::{render, Textures};
use inkwash_math::texture::ProceduralTextures;
use inkwash_math::{Params, Style};

/// `cargo bench` passes `--bench`; `cargo test` does not (then: one run each, small sizes).
fn smoke() -> bool {
    !std::env::args().any(|a| a == "--bench")
}

fn tris(m: &inkwash_scene::Mesh) -> Triangles<'_> {
    m.triangles()
}

fn camera(m: &inkwash_scene::Mesh, w: u32, h: u32) -> RasterParams {
    let aspect = w as f32 / h as f32;
    let cam = inkwash_scene::framed_camera(m, aspect);
    RasterParams {
        view: cam.view().as_dmat4(),
        proj: cam.proj(aspect).as_dmat4(),
        width: w,
        height: h,
        cull_back_faces: true,
    }
}

fn test_image(w: u32, h: u32) -> Image<[f32; 3]> {
    Image::from_fn(w, h, |x, y| {
        let u = x as f32 / w as f32;
        let v = y as f32 / h as f32;
        if (x / 37 + y / 23) % 5 == 0 {
            [1.0, 1.0, 1.0]
        } else {
            [u, 0.5 * (u + v), 1.0 - v]
        }
    })
}

fn sizes() -> Vec<(u32, u32)> {
    if smoke() {
        vec![(64, 64), (96, 54)]
    } else {
        vec![(512, 512), (1280, 720), (1920, 1080), (3840, 2160)]
    }
}

fn passes(c: &mut Criterion) {
    let Some(ctx) = inkwash_gpu::test_context("bench passes") else {
        return;
    };
    let (w, h) = if smoke() { (64, 48) } else { (1280, 720) };
    let input = test_image(w, h);
    let params = Params::for_style(Style::Watercolour);
    let textures = ProceduralTextures::generate(w, h, params.seed);
    let mut g = c.benchmark_group(format!("pass {w}x{h}"));
    g.sample_size(10);
    for kernel in [FusedKernel::Split, FusedKernel::Compute] {
        let mut r = GpuRenderer::new(
            &ctx,
            RenderOptions {
                fused_kernel: kernel,
                ..RenderOptions::default()
            },
        )
        .unwrap();
        for pass in PostPass::all() {
            if kernel == FusedKernel::Compute && pass != PostPass::Fused {
                continue;
            }
            let name = if pass == PostPass::Fused {
                format!("fused-{}", kernel.name())
            } else {
                pass.name().to_string()
            };
            g.bench_function(name, |b| {
                b.iter(|| black_box(r.run_pass(pass, &input, Some(&input), &params, &textures).unwrap()))
            });
        }
    }
    g.finish();
}

fn frames(c: &mut Criterion) {
    let Some(ctx) = inkwash_gpu::test_context("bench frames") else {
        return;
    };
    let mesh = inkwash_scene::teapot(if smoke() {
        4
    } else {
        inkwash_scene::DEFAULT_TEAPOT_SUBDIVISIONS
    });
    let params = Params::for_style(Style::Watercolour);
    let mut g = c.benchmark_group("frame teapot watercolour");
    g.sample_size(10);
    for variant in Variant::ALL {
        let mut r = GpuRenderer::new(
            &ctx,
            RenderOptions {
                variant,
                intermediate_format: IntermediateFormat::Rgba16Float,
                ..RenderOptions::default()
            },
        )
        .unwrap();
        for (w, h) in sizes() {
            let raster = camera(&mesh, w, h);
            let textures = ProceduralTextures::tile(params.seed);
            g.bench_with_input(
                BenchmarkId::new(variant.name(), format!("{w}x{h}")),
                &raster,
                |b, raster| b.iter(|| black_box(r.render(tris(&mesh), raster, &params, &textures).unwrap())),
            );
        }
    }
    g.finish();
}

fn triangles(c: &mut Criterion) {
    let Some(ctx) = inkwash_gpu::test_context("bench triangles") else {
        return;
    };
    let (w, h) = if smoke() { (64, 48) } else { (1280, 720) };
    // 32 patches × n² × 2 triangles: 12 → ~10k, 40 → ~100k, 125 → ~1M.
    let subdivisions: &[u32] = if smoke() { &[2, 3] } else { &[12, 40, 125] };
    let params = Params::for_style(Style::Watercolour);
    let mut r = GpuRenderer::new(&ctx, RenderOptions::default()).unwrap();
    let textures = ProceduralTextures::tile(params.seed);
    let mut g = c.benchmark_group(format!("triangles {w}x{h}"));
    g.sample_size(10);
    for &n in subdivisions {
        let mesh = inkwash_scene::teapot(n);
        let raster = camera(&mesh, w, h);
        let count = mesh.indices.len() / 3;
        g.bench_with_input(BenchmarkId::new("multipass", count), &raster, |b, raster| {
            b.iter(|| black_box(r.render(tris(&mesh), raster, &params, &textures).unwrap()))
        });
    }
    g.finish();
}

fn cpu_reference(c: &mut Criterion) {
    let mesh = inkwash_scene::teapot(if smoke() {
        4
    } else {
        inkwash_scene::DEFAULT_TEAPOT_SUBDIVISIONS
    });
    let params = Params::for_style(Style::Watercolour);
    let sizes: &[(u32, u32)] = if smoke() {
        &[(48, 48)]
    } else {
        &[(512, 512), (1280, 720)]
    };
    let mut g = c.benchmark_group("cpu reference");
    g.sample_size(10);
    for &(w, h) in sizes {
        let raster = camera(&mesh, w, h);
        let tex = Textures::<f32>::from_procedural(&ProceduralTextures::generate(w, h, params.seed));
        g.bench_with_input(
            BenchmarkId::new("render f32", format!("{w}x{h}")),
            &raster,
            |b, raster| b.iter(|| black_box(render::<f32>(tris(&mesh), raster, &params, &tex))),
        );
    }
    g.finish();
}

fn math(c: &mut Criterion) {
    use inkwash_math::common::{bilinear_clamp, bilinear_repeat};
    let mut g = c.benchmark_group("math");
    let xs: Vec<f32> = (0..1024).map(|i| i as f32 / 1023.0).collect();
    g.bench_function("darken ×1024", |b| {
        b.iter(|| xs.iter().map(|&x| inkwash_math::darken(black_box(x), 1.5)).sum::<f32>())
    });
    g.bench_function("density ×1024", |b| {
        b.iter(|| {
            xs.iter()
                .map(|&x| inkwash_math::density(black_box(x), 0.6))
                .sum::<f32>()
        })
    });
    g.bench_function("edge_measure ×1024", |b| {
        b.iter(|| {
            xs.iter()
                .map(|&x| inkwash_math::edge_measure(black_box([[x, 0.2, 0.3], [0.4, 0.5, x], [0.7, x, 0.9]])))
                .sum::<f32>()
        })
    });
    g.bench_function("wobble_uv ×1024", |b| {
        b.iter(|| {
            xs.iter()
                .map(|&x| inkwash_math::wobble_uv(black_box([x, 1.0 - x]), x, 0.003, false)[0])
                .sum::<f32>()
        })
    });
    let grey = Image::from_fn(64, 64, |x, y| ((x * 7 + y * 13) % 256) as f32 / 255.0);
    let rgb = Image::from_fn(64, 64, |x, y| [x as f32 / 64.0, y as f32 / 64.0, 0.5]);
    g.bench_function("bilinear_repeat ×1024", |b| {
        b.iter(|| {
            xs.iter()
                .map(|&x| bilinear_repeat(&grey, black_box([x * 200.0 - 50.0, x * 31.0])))
                .sum::<f32>()
        })
    });
    g.bench_function("bilinear_clamp ×1024", |b| {
        b.iter(|| {
            xs.iter()
                .map(|&x| bilinear_clamp(&rgb, black_box([x * 80.0 - 8.0, x * 31.0]))[0])
                .sum::<f32>()
        })
    });
    g.bench_function("cel+ink ×1024", |b| {
        b.iter(|| {
            xs.iter()
                .map(|&x| {
                    inkwash_math::cel(black_box(x), [0.4, 0.6, 0.9], [0.95, 0.5, 0.25], [1.0, 0.6, 0.4, 0.2])[0]
                        + inkwash_math::ink(x, 1.0 - x, [0.1, 0.1, 0.1], 0.35, 0.75)[0]
                })
                .sum::<f32>()
        })
    });
    g.finish();
}

criterion_group!(benches, passes, frames, triangles, cpu_reference, math);
criterion_main!(benches);
