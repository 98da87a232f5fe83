//! `--pigment-space object`: the object-space pigment pass (`fs_object` of `pigment.wgsl`)
//! against its CPU mirror on identical inputs, whole frames against the CPU reference, the
//! object-position buffer against the rasteriser's, and the fused variants' fallback to the
//! multipass chain.

mod common;

use common::{compare, pass_tolerance, rgb_of};
use inkwash_gpu::{IntermediateFormat, RenderOptions, Variant};
use inkwash_math::image::Image;
use inkwash_math::pigment::{pigment_object, ObjectFrame, ObjectInputs, PigmentSpace};
use inkwash_math::post::PostParams;
use inkwash_math::{Params, Style};

fn object_params(style: Style) -> Params {
    Params {
        pigment_space: PigmentSpace::Object,
        ..Params::for_style(style)
    }
}

/// The pass alone on fixed inputs (random object positions, some uncovered pixels, pure
/// white and black colours): GPU against `pigment_object` in f32, within the per-format pass
/// tolerance (`common::pass_tolerance`: the noise is integer hashing plus the same f32
/// operations in the same order; the GPU may contract a·b + c into an FMA).
#[test]
fn object_pigment_pass_matches_mirror() {
    let Some(ctx) = inkwash_gpu::test_context("object_pigment_pass_matches_mirror") else {
        return;
    };
    let (w, h) = (73, 41);
    let [input, wobbled] = [5, 6].map(|seed| common::test_image(w, h, seed));
    let mut rng = common::Rng::new(17);
    let object: Image<[f32; 4]> = Image::from_fn(w, h, |x, y| {
        let cov = if (x * 7 + y) % 13 == 0 { 0.0 } else { 1.0 };
        [rng.f32() * 4.0 - 2.0, rng.f32() * 3.0 - 1.0, rng.f32() * 2.0 - 1.5, cov]
    });
    let position = object.map(|o| [o[0], o[1], o[2]]);
    let covered = object.map(|o| o[3] != 0.0);
    for format in IntermediateFormat::ALL {
        if !ctx.supports_format(format) {
            continue;
        }
        for (seed, scale) in [(1u64, 1.0f32), (99, 2.5)] {
            let params = Params {
                texture_scale: scale,
                seed,
                ..object_params(Style::Ink)
            };
            let post = PostParams::<f32>::new(&params);
            let frame = ObjectFrame::<f32>::new([-2.0, -1.0, -1.5], [2.0, 2.0, 0.5], 200, post.texture_scale, seed);
            let cpu = pigment_object(
                &input,
                &wobbled,
                &ObjectInputs {
                    position: &position,
                    covered: &covered,
                    frame,
                },
                &post,
            );
            let textures = inkwash_math::texture::ProceduralTextures::generate(w, h, seed);
            let mut r = common::format_renderer(&ctx, format);
            let gpu = r
                .run_pigment_object(&input, Some(&wobbled), &object, &frame, &params, &textures)
                .unwrap()
                .rgb();
            let d = compare(&gpu, &cpu, pass_tolerance(format), |_, _| false);
            eprintln!(
                "pigment object {} seed {seed}: max {:.2e}, {} over",
                format.name(),
                d.max,
                d.over
            );
            assert_eq!(d.over, 0, "{} {d:?}", format.name());
        }
    }
}

/// Whole teapot frames in object space: the GPU's object-position buffer against the CPU
/// rasteriser's (covered pixels both agree on; the pixels where coverage differs are the
/// silhouette's, see `frame.rs`), and the output against the CPU reference with the
/// tolerance of `frame.rs` (at most 1% of values > 2/255, mean below 0.35/255 on
/// rgba16float; lavapipe).
#[test]
fn object_space_frame_matches_cpu_reference() {
    let Some(ctx) = inkwash_gpu::test_context("object_space_frame_matches_cpu_reference") else {
        return;
    };
    let mesh = common::teapot_mesh();
    let (w, h) = (200, 140);
    let raster = common::camera(&mesh, w, h, true);
    for (style, params, textures) in common::styles(w, h, object_params) {
        let cpu = common::cpu_render::<f32>(&mesh, &raster, &params, &textures);
        let opts = RenderOptions {
            collect_passes: true,
            ..Default::default()
        };
        let mut r = common::renderer(&ctx, opts);
        let frame = common::render(&mut r, &mesh, &raster, &params, &textures);
        let obj = frame.pass("geometry.object").expect("object positions collected");
        let (mut both, mut max) = (0usize, 0f32);
        for y in 0..h {
            for x in 0..w {
                let g = obj.get(x, y);
                if g[3] != 0.0 && cpu.gbuffer.covered.get(x, y) {
                    both += 1;
                    let c = cpu.gbuffer.object_position.get(x, y);
                    for k in 0..3 {
                        max = max.max((g[k] - c[k]).abs());
                    }
                }
            }
        }
        eprintln!(
            "{}: object positions on {both} pixels, max diff {max:.2e}",
            style.name()
        );
        assert!(both > (w * h / 8) as usize, "{both}");
        assert!(max < 1e-4, "object positions differ by {max}");
        let g = rgb_of(&frame.output);
        let d = compare(&g, cpu.output(), 2.0 / 255.0 + 1e-6, |_, _| false);
        let over = d.over as f64 / (3 * cpu.output().data.len()) as f64;
        eprintln!(
            "{}: object frame vs CPU mean {:.3} LSB, {:.3}% > 2 LSB",
            style.name(),
            d.mean * 255.0,
            100.0 * over
        );
        assert!(over < 0.01 && d.mean * 255.0 < 0.35, "{d:?}");
        // Object space really differs from screen space.
        let screen = common::render(&mut r, &mesh, &raster, &Params::for_style(style), &textures);
        assert_ne!(screen.output, frame.output);
    }
}

/// With `pigment_space = object` the fused variants (every kernel) fall back to the
/// multipass chain: the output is byte-identical to the multipass renderer's.
#[test]
fn fused_falls_back_to_multipass_in_object_space() {
    let Some(ctx) = inkwash_gpu::test_context("fused_falls_back_to_multipass_in_object_space") else {
        return;
    };
    let mesh = common::teapot_mesh();
    let (w, h) = (160, 110);
    let raster = common::camera(&mesh, w, h, true);
    let params = object_params(Style::Watercolour);
    let textures = inkwash_math::texture::ProceduralTextures::generate(w, h, params.seed);
    for format in [IntermediateFormat::Rgba16Float, IntermediateFormat::Rgba32Float] {
        if !ctx.supports_format(format) {
            continue;
        }
        let mut m = common::format_renderer(&ctx, format);
        let multipass = common::render(&mut m, &mesh, &raster, &params, &textures);
        for kernel in inkwash_gpu::FusedKernel::ALL {
            let opts = RenderOptions {
                variant: Variant::Fused,
                fused_kernel: kernel,
                intermediate_format: format,
                ..Default::default()
            };
            let mut r = common::renderer(&ctx, opts);
            let f = common::render(&mut r, &mesh, &raster, &params, &textures);
            assert!(f.report.ran.contains(&"pigment"), "{:?}", f.report.ran);
            assert!(!f.report.ran.contains(&"fused"), "{:?}", f.report.ran);
            assert_eq!(f.output, multipass.output, "{kernel:?} {}", format.name());
        }
    }
}
