//! The three implementations of `Variant::Fused` (`FusedKernel::{Split, Compute, Fragment}`)
//! compute the same values: in rgba32float they agree with each other to float precision
//! (same common.wgsl functions on the same f32 values), with the CPU post chain, and on
//! whole frames with the painted region; and the compute kernel's blocks handle sizes that
//! are not multiples of the block and workgroup.

mod common;

use common::{compare, pass_tolerance, renderer, resample_allowance, PostInputs};
use inkwash_gpu::{FusedKernel, IntermediateFormat, PostPass, RenderOptions, Variant};
use inkwash_math::raster::RasterParams;
use inkwash_math::reference::post_chain;
use inkwash_math::texture::ProceduralTextures;
use inkwash_math::{Params, Style};
use inkwash_scene::Mesh;

fn opts(kernel: FusedKernel, format: IntermediateFormat) -> RenderOptions {
    RenderOptions {
        variant: Variant::Fused,
        fused_kernel: kernel,
        intermediate_format: format,
        collect_passes: true,
        ..RenderOptions::default()
    }
}

/// The whole-frame scene: the teapot, `w × h` textures of `seed`, and two views of it,
/// framed and small (far away).
fn teapot_views(w: u32, h: u32, seed: u64) -> (Mesh, ProceduralTextures, [(&'static str, RasterParams); 2]) {
    let mesh = common::teapot_mesh();
    let views = [
        ("framed", common::camera(&mesh, w, h, true)),
        ("small", common::far_camera(&mesh, w, h, 3.0)),
    ];
    (mesh, ProceduralTextures::generate(w, h, seed), views)
}

#[test]
fn fused_kernels_match_the_cpu_and_each_other() {
    let Some(ctx) = inkwash_gpu::test_context("fused_kernels_match_the_cpu_and_each_other") else {
        return;
    };
    // Odd sizes: partial 4×4 blocks and partial 8×8 workgroups.
    for (w, h) in [(41, 19), (70, 33)] {
        let PostInputs { input, textures, tex } = PostInputs::new(w, h, 5, (23, 31), 5);
        for format in IntermediateFormat::ALL {
            if !ctx.supports_format(format) {
                continue;
            }
            let tol = pass_tolerance(format) + resample_allowance(w, h);
            for (set, params) in [
                ("watercolour", Params::for_style(Style::Watercolour)),
                ("ink", Params::for_style(Style::Ink)),
                (
                    "scaled textures",
                    Params {
                        texture_scale: 0.37,
                        wobble: 0.05,
                        ..Params::default()
                    },
                ),
                (
                    "no wobble",
                    Params {
                        wobble: 0.0,
                        ..Params::default()
                    },
                ),
            ] {
                // The fused kernel alone: the chain of its passes.
                let cpu = post_chain(&input, None, None, None, &tex, &params, |p| p.fused);
                let mut outs = Vec::new();
                for kernel in FusedKernel::ALL {
                    let mut r = renderer(&ctx, opts(kernel, format));
                    let gpu = r
                        .run_pass(PostPass::Fused, &input, None, &params, &textures)
                        .unwrap()
                        .rgb();
                    let d = compare(&gpu, &cpu.output, tol, |_, _| false);
                    eprintln!(
                        "{w}x{h} {:<11} {:<8} {set:<15} max {:.2e} ({} over)",
                        format.name(),
                        kernel.name(),
                        d.max,
                        d.over
                    );
                    // Edge decisions within rounding of the threshold may differ from the CPU's;
                    // the kernels must still agree with each other (below).
                    assert!(d.over <= (w * h / 200) as usize, "{kernel} {format} {set}: {d:?}");
                    outs.push((kernel, gpu));
                }
                if format == IntermediateFormat::Rgba32Float {
                    for (k, o) in &outs[1..] {
                        let d = compare(o, &outs[0].1, 2e-6, |_, _| false);
                        assert_eq!(d.over, 0, "{k} vs split, {set}: {d:?}");
                    }
                }
            }
        }
    }
}

#[test]
fn fused_kernels_render_identical_frames() {
    let Some(ctx) = inkwash_gpu::test_context("fused_kernels_render_identical_frames") else {
        return;
    };
    let (mesh, textures, views) = teapot_views(150, 100, 3);
    for (cam, raster) in views {
        for style in [Style::Watercolour, Style::Ink] {
            let params = Params::for_style(style);
            let frames: Vec<_> = FusedKernel::ALL
                .into_iter()
                .map(|k| {
                    let mut r = renderer(&ctx, opts(k, IntermediateFormat::Rgba32Float));
                    (k, common::render(&mut r, &mesh, &raster, &params, &textures))
                })
                .collect();
            let base = frames[0].1.pass("fused").unwrap().rgb();
            for (k, f) in &frames[1..] {
                let d = compare(&f.pass("fused").unwrap().rgb(), &base, 2e-6, |_, _| false);
                assert_eq!(d.over, 0, "{cam} {} {k}: {d:?}", style.name());
                let o = compare(
                    &common::rgb_of(&f.output),
                    &common::rgb_of(&frames[0].1.output),
                    1.0 / 255.0 + 1e-6,
                    |_, _| false,
                );
                assert_eq!(o.over, 0, "{cam} {} {k} output: {o:?}", style.name());
            }
        }
    }
}

/// Without collecting intermediates, the split kernel writes the final output itself
/// (`finish_output`: the output conversion's clamp) with rgba8unorm and rgba32float
/// intermediates. The output is byte-identical to the path that keeps the fused intermediate
/// and runs the output pass, in every format, with and without the painted region, and with
/// passes skipped.
#[test]
fn direct_output_equals_the_output_pass() {
    let Some(ctx) = inkwash_gpu::test_context("direct_output_equals_the_output_pass") else {
        return;
    };
    let (mesh, textures, views) = teapot_views(160, 100, 6);
    let wc = Params::for_style(Style::Watercolour);
    for format in IntermediateFormat::ALL {
        if !ctx.supports_format(format) {
            continue;
        }
        for (cam, raster) in views {
            for (set, params) in [
                ("watercolour", wc),
                ("ink", Params::for_style(Style::Ink)),
                (
                    "no paper",
                    Params {
                        paper_strength: 0.0,
                        ..wc
                    },
                ),
                ("no wobble", Params { wobble: 0.0, ..wc }),
                ("identity", wc.with_identity_post()),
            ] {
                let mut direct = renderer(
                    &ctx,
                    RenderOptions {
                        collect_passes: false,
                        ..opts(FusedKernel::Split, format)
                    },
                );
                let mut kept = renderer(&ctx, opts(FusedKernel::Split, format));
                let a = common::render(&mut direct, &mesh, &raster, &params, &textures);
                let b = common::render(&mut kept, &mesh, &raster, &params, &textures);
                let diffs: Vec<(u32, u32, [u8; 4], [u8; 4])> = a
                    .output
                    .enumerate_pixels()
                    .filter(|(x, y, p)| **p != *b.output.get_pixel(*x, *y))
                    .map(|(x, y, p)| (x, y, p.0, b.output.get_pixel(x, y).0))
                    .take(5)
                    .collect();
                assert!(
                    diffs.is_empty(),
                    "{format} {cam} {set}: direct output differs: {diffs:?}"
                );
                let direct_path = set != "identity" && format != IntermediateFormat::Rgba16Float;
                assert_eq!(
                    direct.counters().runs("output"),
                    u64::from(!direct_path),
                    "{format} {set}"
                );
            }
        }
    }
}
