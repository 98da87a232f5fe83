//! Whole frames: GPU against the CPU reference renderer on the teapot (both styles), the
//! fused variant against the multipass graph, and `stylize` against `post_process`.

mod common;

use common::{compare, rgb_of};
use inkwash_gpu::{IntermediateFormat, RenderOptions, Variant};
use inkwash_math::image::Image;
use inkwash_math::reference::{post_process, Textures};
use inkwash_math::{Params, Style};

/// Error statistics of an 8-bit output against a float reference, in LSBs (1/255).
struct Stats {
    max: f32,
    mean: f64,
    /// Fraction of channel values more than 2 LSB off.
    over_2lsb: f64,
}

/// The options of `variant` with `intermediate_format`, collecting the intermediates or not.
fn opts(variant: Variant, intermediate_format: IntermediateFormat, collect_passes: bool) -> RenderOptions {
    RenderOptions {
        variant,
        intermediate_format,
        collect_passes,
        ..Default::default()
    }
}

fn stats(gpu: &image::RgbaImage, cpu: &Image<[f32; 3]>) -> Stats {
    let g = rgb_of(gpu);
    let d = compare(&g, cpu, 2.0 / 255.0 + 1e-6, |_, _| false);
    Stats {
        max: d.max * 255.0,
        mean: d.mean * 255.0,
        over_2lsb: d.over as f64 / (3 * cpu.data.len()) as f64,
    }
}

/// Teapot, both styles, every variant and format: the GPU frame against the f32 and f64 CPU
/// reference frames. Interior pixels agree to the rounding of the output (and of the
/// intermediates); the pixels that differ more are where the GPU's rasteriser covers a
/// silhouette pixel differently (sub-pixel snapping), which the wobble and the edge detector
/// then spread over a few neighbours.
///
/// Stated tolerance: at most 1% of channel values more than 2/255 off, mean error below
/// 0.35/255 (rgba32float, rgba16float; the 8-bit rounding of the output alone is 0.25/255 on
/// average) or 0.6/255 (rgba8unorm).
#[test]
fn teapot_frame_matches_cpu_reference() {
    let Some(ctx) = inkwash_gpu::test_context("teapot_frame_matches_cpu_reference") else {
        return;
    };
    let mesh = common::teapot_mesh();
    let (w, h) = (240, 160);
    let raster = common::camera(&mesh, w, h, true);
    for (style, params, textures) in common::styles(w, h, Params::for_style) {
        let cpu32 = common::cpu_render::<f32>(&mesh, &raster, &params, &textures);
        let cpu64 = common::cpu_render::<f64>(&mesh, &raster, &params, &textures);
        let cpu64_as32 = cpu64.output().map(|c| c.map(|v| v as f32));
        for variant in Variant::ALL {
            for format in IntermediateFormat::ALL {
                if !ctx.supports_format(format) {
                    continue;
                }
                let mut r = common::renderer(&ctx, opts(variant, format, false));
                let frame = common::render(&mut r, &mesh, &raster, &params, &textures);
                if style == Style::Watercolour
                    && variant == Variant::Multipass
                    && format == IntermediateFormat::Rgba16Float
                {
                    let _ = frame
                        .output
                        .save(std::env::temp_dir().join("inkwash-gpu-teapot-watercolour.png"));
                }
                let s32 = stats(&frame.output, cpu32.output());
                let s64 = stats(&frame.output, &cpu64_as32);
                eprintln!(
                    "teapot {:<11} {:<9} {:<11}: vs f32 CPU max {:.1} LSB mean {:.3} LSB, {:.3}% > 2 LSB; vs f64 max {:.1} mean {:.3}",
                    style.name(),
                    variant.name(),
                    format.name(),
                    s32.max,
                    s32.mean,
                    100.0 * s32.over_2lsb,
                    s64.max,
                    s64.mean
                );
                let mean_bound = if format == IntermediateFormat::Rgba8Unorm {
                    0.6
                } else {
                    0.35
                };
                assert!(s32.over_2lsb < 0.01, "{:.3}% of values > 2 LSB", 100.0 * s32.over_2lsb);
                assert!(s32.mean < mean_bound, "mean {} LSB", s32.mean);
            }
        }
    }
}

/// With rgba32float intermediates the fused pass computes exactly what the multipass graph
/// computes (same functions; the wobble recomputed per neighbour is the same arithmetic).
#[test]
fn fused_equals_multipass() {
    let Some(ctx) = inkwash_gpu::test_context("fused_equals_multipass") else {
        return;
    };
    let format = IntermediateFormat::Rgba32Float;
    if !ctx.supports_format(format) {
        return;
    }
    let mesh = common::teapot_mesh();
    let (w, h) = (180, 120);
    let raster = common::camera(&mesh, w, h, true);
    for style in [Style::Watercolour, Style::Ink] {
        let params = Params::for_style(style);
        let textures = inkwash_math::texture::ProceduralTextures::generate(w, h, 3);
        let run = |variant| {
            let mut r = common::renderer(&ctx, opts(variant, format, true));
            common::render(&mut r, &mesh, &raster, &params, &textures)
        };
        let (m, f) = (run(Variant::Multipass), run(Variant::Fused));
        let d = compare(
            &f.pass("fused").unwrap().rgb(),
            &m.pass("paper").unwrap().rgb(),
            2e-6,
            |_, _| false,
        );
        eprintln!(
            "{}: fused vs multipass max {:.2e}, {} values over 2e-6",
            style.name(),
            d.max,
            d.over
        );
        assert_eq!(d.over, 0, "{d:?}");
        let out = compare(&rgb_of(&f.output), &rgb_of(&m.output), 1.0 / 255.0 + 1e-6, |_, _| false);
        assert_eq!(out.over, 0, "{out:?}");
    }
}

/// `stylize`: the input uploaded bit-exactly, the chain against `post_process` on the CPU.
#[test]
fn stylize_matches_cpu_post_process() {
    let Some(ctx) = inkwash_gpu::test_context("stylize_matches_cpu_post_process") else {
        return;
    };
    let (w, h) = (97, 61);
    let input = common::test_image(w, h, 21);
    for variant in Variant::ALL {
        for format in IntermediateFormat::ALL {
            if !ctx.supports_format(format) {
                continue;
            }
            for style in [Style::Watercolour, Style::Ink] {
                let params = Params::for_style(style);
                let textures = inkwash_math::texture::ProceduralTextures::generate(w, h, 9);
                let cpu = post_process(&input, &Textures::<f32>::from_procedural(&textures), &params);
                let mut r = common::renderer(&ctx, opts(variant, format, true));
                let frame = r.stylize(&input, &params, &textures).unwrap();
                assert_eq!(frame.passes[0].0, "input");
                assert_eq!(frame.passes[0].1.rgb(), input, "the input is uploaded bit-exactly");
                let s = stats(&frame.output, &cpu.output);
                eprintln!(
                    "stylize {:<11} {:<9} {:<11}: max {:.2} LSB mean {:.3} LSB, {:.3}% > 2 LSB",
                    style.name(),
                    variant.name(),
                    format.name(),
                    s.max,
                    s.mean,
                    100.0 * s.over_2lsb
                );
                // Without rasterisation differences the only error is rounding, except where
                // an intermediate's rounding flips an edge decision (rgba8/16 only).
                if format == IntermediateFormat::Rgba32Float {
                    assert!(s.max <= 0.5 + 1e-3, "max {} LSB", s.max);
                } else {
                    assert!(
                        s.over_2lsb < 0.01 && s.mean < 0.6,
                        "{:.3}% > 2 LSB, mean {}",
                        100.0 * s.over_2lsb,
                        s.mean
                    );
                }
            }
        }
    }
}
