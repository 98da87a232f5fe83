//! GPU vs CPU, pass by pass: each post pass runs on the GPU and through its f32 CPU mirror on
//! identical inputs (the CPU pass's input uploaded bit-exactly), and the outputs are
//! compared texel by texel within the tolerance of the intermediate format
//! (`common::pass_tolerance`).

mod common;

use common::{compare, format_renderer, pass_tolerance, resample_allowance, PostInputs};
use inkwash_gpu::{IntermediateFormat, PostPass};
use inkwash_math::image::Image;
use inkwash_math::post::PostParams;
use inkwash_math::reference::{post_chain, Textures};
use inkwash_math::{Params, Style};

/// The parameter sets every pass is checked with: both styles' defaults and extremes.
fn param_sets() -> Vec<(&'static str, Params)> {
    let wc = Params::for_style(Style::Watercolour);
    vec![
        ("watercolour", wc),
        ("ink", Params::for_style(Style::Ink)),
        (
            "extreme",
            Params {
                wobble: 0.37,
                wobble_centred: true,
                edge_threshold: 0.0,
                edge_density: 7.5,
                turbulence_beta: -12.0,
                dispersion_beta: 30.0,
                paper_strength: 2.5,
                paper_light: [0.3, -0.8, 0.2],
                texture_scale: 0.37,
                ..wc
            },
        ),
        (
            "huge",
            Params {
                wobble: -1e30,
                edge_threshold: -1.0,
                edge_density: f32::INFINITY,
                turbulence_beta: f32::NEG_INFINITY,
                dispersion_beta: 1e30,
                paper_strength: -3.0,
                paper_light: [0.0, 0.0, 0.0],
                texture_scale: 3.3,
                ..wc
            },
        ),
        (
            "nan",
            Params {
                wobble: f32::NAN,
                edge_threshold: f32::NAN,
                edge_density: f32::NAN,
                turbulence_beta: f32::NAN,
                dispersion_beta: 0.4,
                paper_strength: f32::NAN,
                paper_light: [f32::NAN, 1.0, 0.0],
                texture_scale: f32::NAN,
                ..wc
            },
        ),
    ]
}

/// Texels where the CPU's edge measure is within `eps` of the threshold: a decision the GPU
/// may legitimately take the other way (FMA contraction, division within 2.5 ULP). Excluded
/// from the edge comparisons, and counted.
fn near_edge_threshold(input: &Image<[f32; 3]>, p: &PostParams<f32>, eps: f32) -> Image<bool> {
    Image::from_fn(input.width, input.height, |x, y| {
        let mut n = [[0f32; 3]; 3];
        for dy in -1i32..=1 {
            for dx in -1i32..=1 {
                n[(dy + 1) as usize][(dx + 1) as usize] =
                    inkwash_math::intensity(input.load_clamped(x as i32 + dx, y as i32 + dy));
            }
        }
        (inkwash_math::edge_measure(n) - p.edge_threshold).abs() < eps
    })
}

/// Texels where a pigment layer's sampled grey value is within `eps` of 0.5: with a huge β
/// the sign of `I − 0.5` decides between "darken to 0" and "lighten to 1", and a 1-ULP
/// difference in the GPU's bilinear weights (FMA contraction) can flip it. Excluded from the
/// pigment comparisons.
fn near_neutral_density(w: u32, h: u32, tex: &Textures<f32>, p: &PostParams<f32>, eps: f32) -> Image<bool> {
    use inkwash_math::common::{bilinear_repeat, pixel_centre, texture_position, turbulence_position};
    Image::from_fn(w, h, |x, y| {
        let q = pixel_centre::<f32>(x, y);
        let near = |img: &Image<f32>, t| (bilinear_repeat(img, t) - 0.5).abs() < eps;
        near(&tex.turbulence, turbulence_position(q, p.texture_scale))
            || near(&tex.paper, texture_position(q, p.texture_scale))
    })
}

fn formats(ctx: &inkwash_gpu::GpuContext) -> Vec<IntermediateFormat> {
    IntermediateFormat::ALL
        .into_iter()
        .filter(|f| ctx.supports_format(*f))
        .collect()
}

#[test]
fn every_post_pass_matches_its_cpu_mirror() {
    let Some(ctx) = inkwash_gpu::test_context("every_post_pass_matches_its_cpu_mirror") else {
        return;
    };
    let mut report = Vec::new();
    let (w, h) = (37, 23);
    // Textures of another, odd size, so repeat addressing and tiling are exercised.
    let PostInputs { input, textures, tex } = PostInputs::new(w, h, 7, (29, 17), 11);
    for format in formats(&ctx) {
        let mut r = format_renderer(&ctx, format);
        for (set, params) in param_sets() {
            let p = PostParams::<f32>::new(&params);
            let wobbled_cpu = inkwash_math::wobble::wobble(&input, &tex.paper, &p);
            // The pigment pass's "wobbled" input: the wobble of the input, with some white.
            let expected: Vec<(PostPass, Image<[f32; 3]>)> = vec![
                (PostPass::Step(&inkwash_math::registry::WOBBLE), wobbled_cpu.clone()),
                (
                    PostPass::Step(&inkwash_math::registry::EDGE),
                    inkwash_math::edge::edge(&input, &p),
                ),
                (
                    PostPass::Step(&inkwash_math::registry::PIGMENT),
                    inkwash_math::pigment::pigment(&input, &wobbled_cpu, &tex.turbulence, &tex.paper, &p),
                ),
                (
                    PostPass::Step(&inkwash_math::registry::PAPER),
                    inkwash_math::paper::paper(&input, &tex.normals, &p),
                ),
            ];
            let near = near_edge_threshold(&input, &p, 1e-5);
            let neutral = near_neutral_density(w, h, &tex, &p, 1e-6);
            for (pass, cpu) in expected {
                let wob = (pass == PostPass::Step(&inkwash_math::registry::PIGMENT)).then_some(&wobbled_cpu);
                let tol = pass_tolerance(format)
                    + if pass == PostPass::Step(&inkwash_math::registry::WOBBLE) {
                        resample_allowance(w, h)
                    } else {
                        0.0
                    };
                let gpu = r.run_pass(pass, &input, wob, &params, &textures).unwrap().rgb();
                let excl = |x, y| {
                    (pass == PostPass::Step(&inkwash_math::registry::EDGE) && near.get(x, y))
                        || (pass == PostPass::Step(&inkwash_math::registry::PIGMENT) && neutral.get(x, y))
                };
                let d = compare(&gpu, &cpu, tol, excl);
                report.push(format!(
                    "{:<12} {:<8} {:<12} max {:.3e} mean {:.3e}",
                    format.name(),
                    pass.name(),
                    set,
                    d.max,
                    d.mean
                ));
                assert!(
                    d.over == 0,
                    "{} {} {set}: max error {} at {:?} (gpu {:?}, cpu {:?}) > {tol}; {} texels over",
                    format.name(),
                    pass.name(),
                    d.max,
                    d.worst,
                    gpu.get(d.worst.0, d.worst.1),
                    cpu.get(d.worst.0, d.worst.1),
                    d.over
                );
            }
        }
    }
    eprintln!("{}", report.join("\n"));
}

/// The fused pass against the whole CPU post chain: exact in rgba32float (same functions,
/// same skips); one rounding of the result in the other formats.
#[test]
fn fused_pass_matches_cpu_post_process() {
    let Some(ctx) = inkwash_gpu::test_context("fused_pass_matches_cpu_post_process") else {
        return;
    };
    let (w, h) = (41, 19);
    let PostInputs { input, textures, tex } = PostInputs::new(w, h, 3, (23, 31), 5);
    for format in formats(&ctx) {
        let tol = pass_tolerance(format) + resample_allowance(w, h);
        let mut r = format_renderer(&ctx, format);
        let mut sets = param_sets();
        sets.push(("identity", Params::default().with_identity_post()));
        sets.push((
            "wobble-only",
            Params {
                edge_density: 1.0,
                turbulence_beta: 0.0,
                dispersion_beta: 0.0,
                paper_strength: 0.0,
                wobble: 0.05,
                ..Params::default()
            },
        ));
        for (set, params) in sets {
            // The fused kernel alone: the chain of its passes.
            let cpu = post_chain(&input, None, None, None, &tex, &params, |p| p.fused);
            let gpu = r
                .run_pass(PostPass::Fused, &input, None, &params, &textures)
                .unwrap()
                .rgb();
            let p = PostParams::<f32>::new(&params);
            // Edge decisions near the threshold are taken on the wobbled image.
            let near = near_edge_threshold(cpu.get("wobble"), &p, 1e-5);
            let edge_on = !inkwash_math::registry::EDGE.is_identity(&p);
            let d = compare(&gpu, &cpu.output, tol, |x, y| edge_on && near.get(x, y));
            eprintln!(
                "{:<12} fused    {:<12} max {:.3e} mean {:.3e}",
                format.name(),
                set,
                d.max,
                d.mean
            );
            assert!(
                d.over == 0,
                "{} {set}: fused max error {} at {:?} > {tol}",
                format.name(),
                d.max,
                d.worst
            );
        }
    }
}

/// The static factors that the split fused kernel precomputes (`fs_factors`) against their
/// CPU mirror, `inkwash_math::factors::static_factors_image`, texel by texel, for every
/// parameter set (texture scales 1, 0.37, 3.3 and NaN among them) on textures of another,
/// odd size. Each factor is within `FACTOR_TOLERANCE` of the mirror, relative to the size of
/// the parameter that scales it (a texture value's rounding, times D, β or s), or 1.
#[test]
fn static_factors_match_their_cpu_mirror() {
    let Some(ctx) = inkwash_gpu::test_context("static_factors_match_their_cpu_mirror") else {
        return;
    };
    let (w, h) = (37, 23);
    let PostInputs { textures, tex, .. } = PostInputs::new(w, h, 7, (29, 17), 11);
    let mut r = format_renderer(&ctx, IntermediateFormat::Rgba32Float);
    let mut report = Vec::new();
    for (set, params) in param_sets() {
        let p = PostParams::<f32>::new(&params);
        let cpu = inkwash_math::factors::static_factors_image(&tex, w, h, &p);
        let scale = [p.wobble, p.turbulence_beta, p.dispersion_beta, p.paper_strength].map(|v| v.abs().max(1.0));
        let gpu = r.run_static_factors(w, h, &params, &textures).unwrap();
        let mut worst = (0f32, 0u32, 0u32, 0usize);
        for y in 0..h {
            for x in 0..w {
                let (g, c) = (gpu.get(x, y), cpu.get(x, y));
                for i in 0..4 {
                    assert!(g[i].is_finite(), "{set}: factor {i} at ({x}, {y}) is {}", g[i]);
                    let err = (g[i] - c[i]).abs() / scale[i];
                    if err > worst.0 {
                        worst = (err, x, y, i);
                    }
                }
            }
        }
        report.push(format!("factors {set:<12} max relative error {:.3e}", worst.0));
        let (err, x, y, i) = worst;
        assert!(
            err <= FACTOR_TOLERANCE,
            "{set}: factor {i} at ({x}, {y}): gpu {:?}, cpu {:?}, relative error {err:e}",
            gpu.get(x, y),
            cpu.get(x, y)
        );
    }
    eprintln!("{}", report.join("\n"));
}

/// The factors' bound, relative to max(1, |D|, |β| or |s|): 2 ULP of 1. Lavapipe (Mesa
/// 22.3.6) measured 1.59e-7 (the "huge" set at texture scale 3.3) and 1.19e-7, one ULP, at
/// scale 1 (the paper factor's normalisation).
const FACTOR_TOLERANCE: f32 = 2.4e-7;
