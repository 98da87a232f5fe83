//! The geometry pass: the CPU re-shades the GPU's own normal and position buffers (exact per
//! pixel, independent of rasterisation), coverage is compared with the CPU rasteriser, and
//! orientation (row 0 at the top, y up, CCW front faces) is pinned down with one triangle.

mod common;

use common::{compare, pass_tolerance};
use inkwash_gpu::{GpuFrame, GpuRenderer, IntermediateFormat, PassBuffer, RenderOptions};
use inkwash_math::geometry::{shade, ShadeParams};
use inkwash_math::image::Image;
use inkwash_math::raster::{rasterize, GBuffer, RasterParams, Triangles};
use inkwash_math::texture::ProceduralTextures;
use inkwash_math::{Params, Style};
use inkwash_scene::Mesh;

/// The test context, if it can write the G-buffer (two `Rgba32Float` targets); a loud skip
/// otherwise. Vulkan (CI's lavapipe) must have it.
fn gbuffer_context(test: &str) -> Option<inkwash_gpu::GpuContext> {
    let ctx = inkwash_gpu::test_context(test)?;
    let ok = ctx.supports_format(IntermediateFormat::Rgba32Float)
        && GpuRenderer::new(
            &ctx,
            RenderOptions {
                collect_passes: true,
                ..Default::default()
            },
        )
        .unwrap()
        .has_gbuffer();
    if ctx.adapter_report().backend == "vulkan" {
        assert!(ok, "a Vulkan adapter must support the rgba32float G-buffer");
    }
    if !ok {
        eprintln!(
            "SKIPPED (adapter cannot render the rgba32float G-buffer): {test} on {}",
            ctx.adapter_report()
        );
        return None;
    }
    Some(ctx)
}

fn render_collect(
    ctx: &inkwash_gpu::GpuContext,
    format: IntermediateFormat,
    tris: Triangles<'_>,
    raster: &RasterParams,
    params: &Params,
) -> GpuFrame {
    let mut r = GpuRenderer::new(
        ctx,
        RenderOptions {
            intermediate_format: format,
            collect_passes: true,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(r.has_gbuffer());
    let tex = ProceduralTextures::generate(16, 16, 1);
    r.render(tris, raster, params, &tex).unwrap()
}

/// `mesh` framed at `w × h` (back faces culled): the GPU frame with its rgba32float G-buffer
/// collected, and the CPU rasteriser's buffers.
fn gpu_and_cpu_gbuffers(
    ctx: &inkwash_gpu::GpuContext,
    mesh: &Mesh,
    w: u32,
    h: u32,
    params: &Params,
) -> (GpuFrame, GBuffer<f32>) {
    let raster = common::camera(mesh, w, h, true);
    let frame = render_collect(
        ctx,
        IntermediateFormat::Rgba32Float,
        common::triangles(mesh),
        &raster,
        params,
    );
    (frame, rasterize::<f32>(common::triangles(mesh), &raster))
}

/// Tolerance of the re-shade check: the pass tolerance of the colour target plus 1e-5 for
/// the shading arithmetic. The GPU's `sqrt` and division are not correctly rounded (Vulkan
/// allows 2.5 ULP for division) and it may contract into FMAs; the ink tone amplifies an
/// error of N·V by up to 1.5 / silhouette_width (≈ 4.3 at the default width), so a few
/// 1e-7 in N·V become ~3e-6 in the colour (2.6e-6 observed on lavapipe).
fn reshade_tolerance(format: IntermediateFormat) -> f32 {
    pass_tolerance(format) + 1e-5
}

fn v3(t: [f32; 4]) -> [f32; 3] {
    [t[0], t[1], t[2]]
}

/// Re-shades every covered pixel of the GPU's G-buffer with `geometry::shade` and compares
/// it with the GPU's colour. Returns (max error, texels compared, texels excluded at a cel
/// band threshold).
fn reshade_check(frame: &GpuFrame, params: &Params, vertex_color: [f32; 4], tol: f32) -> (f32, usize, usize) {
    let normal = frame.pass("geometry.normal").expect("normal buffer");
    let position = frame.pass("geometry.position").expect("position buffer");
    let color = frame.pass("geometry").expect("colour").rgb();
    let sp = ShadeParams::<f32>::new(params);
    let (mut max, mut n, mut excluded) = (0f32, 0usize, 0usize);
    for y in 0..normal.height {
        for x in 0..normal.width {
            let nb = normal.get(x, y);
            let g = color.get(x, y);
            if nb[3] == 0.0 {
                assert_eq!(g, [1.0; 3], "uncovered pixel ({x}, {y}) is not blank paper");
                continue;
            }
            assert_eq!(nb[3], 1.0);
            let cpu = shade(v3(nb), v3(position.get(x, y)), vertex_color, &sp);
            // A cel band decision within 1e-5 of a threshold may go either way (the GPU's
            // sqrt/division are within 1-2.5 ULP, not correctly rounded).
            let nn = inkwash_math::common::normalize_or(v3(nb), [0.0, 0.0, 1.0]);
            let ndl = inkwash_math::common::dot3(sp.light, nn);
            if sp.style == Style::Watercolour && sp.cel_thresholds.iter().any(|t| (ndl - t).abs() < 1e-5) {
                excluded += 1;
                continue;
            }
            for k in 0..3 {
                let e = (g[k] - cpu[k]).abs();
                assert!(
                    e <= tol,
                    "({x}, {y}) channel {k}: gpu {g:?} cpu {cpu:?} (error {e} > {tol})"
                );
                max = max.max(e);
            }
            n += 1;
        }
    }
    (max, n, excluded)
}

/// Coverage of the GPU (normal.w) vs the CPU rasteriser: returns (differing pixels, CPU
/// covered pixels), and asserts every differing pixel lies on the CPU's coverage boundary
/// (within 1 pixel of a pixel whose coverage differs from its neighbour's).
fn coverage_check(gpu_normal: &PassBuffer, cpu_covered: &Image<bool>) -> (usize, usize) {
    let (w, h) = (cpu_covered.width, cpu_covered.height);
    let boundary = |x: u32, y: u32| {
        let c = cpu_covered.get(x, y);
        (-2i32..=2).any(|dy| (-2i32..=2).any(|dx| cpu_covered.load_clamped(x as i32 + dx, y as i32 + dy) != c))
    };
    let (mut diff, mut covered) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let g = gpu_normal.get(x, y)[3] == 1.0;
            let c = cpu_covered.get(x, y);
            covered += usize::from(c);
            if g != c {
                diff += 1;
                assert!(
                    boundary(x, y),
                    "coverage differs at interior pixel ({x}, {y}): gpu {g}, cpu {c}"
                );
            }
        }
    }
    (diff, covered)
}

#[test]
fn geometry_reshade_and_coverage_match_cpu() {
    let Some(ctx) = gbuffer_context("geometry_reshade_and_coverage_match_cpu") else {
        return;
    };
    let sphere = common::sphere_mesh();
    let teapot = common::teapot_mesh();
    // A sphere with its own vertex colour (alpha 1), to exercise the colour attribute.
    let mut painted = common::sphere_mesh();
    let own = [0.9f32, 0.35, 0.1, 1.0];
    painted.colors.iter_mut().for_each(|c| *c = own);
    let meshes = [
        ("sphere", &sphere, [0.0f32; 4]),
        ("teapot", &teapot, [0.0; 4]),
        ("painted sphere", &painted, own),
    ];
    let (w, h) = (160, 112);
    for format in [
        IntermediateFormat::Rgba32Float,
        IntermediateFormat::Rgba16Float,
        IntermediateFormat::Rgba8Unorm,
    ] {
        if !ctx.supports_format(format) {
            continue;
        }
        for (name, mesh, vc) in meshes {
            assert!(
                mesh.colors.iter().all(|c| *c == vc),
                "the check assumes a uniform vertex colour"
            );
            for style in [Style::Watercolour, Style::Ink] {
                for cull in [true, false] {
                    let params = Params {
                        light: [-0.5, 0.7, 0.5],
                        ..Params::for_style(style)
                    };
                    let raster = common::camera(mesh, w, h, cull);
                    let frame = render_collect(&ctx, format, common::triangles(mesh), &raster, &params);
                    let (max, n, excl) = reshade_check(&frame, &params, vc, reshade_tolerance(format));
                    let g = rasterize::<f32>(common::triangles(mesh), &raster);
                    let (diff, covered) = coverage_check(frame.pass("geometry.normal").unwrap(), &g.covered);
                    eprintln!(
                        "{:<12} {name:<14} {:<11} cull {cull:<5}: re-shade max {max:.2e} over {n} px ({excl} at a band edge); coverage differs at {diff} of {covered} px",
                        format.name(),
                        style.name(),
                    );
                    assert!(n > 1000, "{name}: only {n} covered pixels");
                    assert!(
                        (diff as f64) < 0.02 * covered as f64,
                        "{name}: {diff} of {covered} pixels differ in coverage"
                    );
                }
            }
        }
    }
}

/// On pixels both rasterisers cover away from silhouettes, the GPU's interpolated normal,
/// position and depth agree with the CPU rasteriser's (different fixed-point vs float edge
/// arithmetic, so not exactly).
#[test]
fn geometry_buffers_agree_with_cpu_rasteriser() {
    let Some(ctx) = gbuffer_context("geometry_buffers_agree_with_cpu_rasteriser") else {
        return;
    };
    let (w, h) = (128, 96);
    let (frame, g) = gpu_and_cpu_gbuffers(&ctx, &common::sphere_mesh(), w, h, &Params::default());
    let (normal, position) = (
        frame.pass("geometry.normal").unwrap(),
        frame.pass("geometry.position").unwrap(),
    );
    let depth = frame.pass("geometry.depth").unwrap();
    let (mut dn, mut dp, mut dd) = (0f32, 0f32, 0f32);
    let mut n = 0;
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let interior = (-1i32..=1).all(|j| {
                (-1i32..=1).all(|i| {
                    let (xx, yy) = ((x as i32 + i) as u32, (y as i32 + j) as u32);
                    g.covered.get(xx, yy) && normal.get(xx, yy)[3] == 1.0
                })
            });
            if !interior {
                continue;
            }
            n += 1;
            let (gn, cn) = (normal.get(x, y), g.normal.get(x, y));
            let (gp, cp) = (position.get(x, y), g.position.get(x, y));
            for k in 0..3 {
                dn = dn.max((gn[k] - cn[k]).abs());
                dp = dp.max((gp[k] - cp[k]).abs());
            }
            dd = dd.max((gp[3] - g.depth.get(x, y)).abs());
            // The depth buffer and the depth written into position.w agree exactly.
            assert_eq!(depth.get(x, y)[0], gp[3], "({x}, {y})");
        }
    }
    eprintln!("interior pixels {n}: normal max diff {dn:.2e}, position {dp:.2e}, depth {dd:.2e}");
    assert!(n > 1000, "{n}");
    // Observed on lavapipe: ~1e-6 (the snapped fixed-point edge functions give slightly
    // different barycentrics).
    assert!(
        dn < 1e-4 && dp < 1e-4 && dd < 1e-5,
        "normal {dn}, position {dp}, depth {dd}"
    );
}

/// One triangle, identity view and projection (clip = position): in NDC it covers the
/// top-left quarter's upper-left half, so the image must show it in the top-left (row 0 at
/// the top); it is counter-clockwise in NDC, so it survives back-face culling, and its
/// reversed twin does not.
#[test]
fn orientation_row_zero_is_top_and_ccw_is_front() {
    let Some(ctx) = gbuffer_context("orientation_row_zero_is_top_and_ccw_is_front") else {
        return;
    };
    let positions = [[-1.0f32, 1.0, 0.5], [-1.0, 0.0, 0.5], [0.0, 1.0, 0.5]];
    let normals = [[0.0f32, 0.0, 1.0]; 3];
    let colors = [[0.0f32; 4]; 3];
    let (w, h) = (40, 30);
    let raster = RasterParams {
        view: glam::DMat4::IDENTITY,
        proj: glam::DMat4::IDENTITY,
        width: w,
        height: h,
        cull_back_faces: true,
    };
    let params = Params {
        light: [0.0, 0.0, 1.0],
        ..Params::default()
    }
    .with_identity_post();
    let ccw = [0u32, 1, 2];
    let cw = [0u32, 2, 1];
    for (indices, expect_drawn) in [(&ccw, true), (&cw, false)] {
        let tris = Triangles {
            positions: &positions,
            normals: &normals,
            colors: &colors,
            indices,
            ..Triangles::default()
        };
        let frame = render_collect(&ctx, IntermediateFormat::Rgba32Float, tris, &raster, &params);
        let cov = frame.pass("geometry.normal").unwrap();
        let count = |x0: u32, x1: u32, y0: u32, y1: u32| {
            (y0..y1)
                .flat_map(|y| (x0..x1).map(move |x| (x, y)))
                .filter(|&(x, y)| cov.get(x, y)[3] == 1.0)
                .count()
        };
        let total = count(0, w, 0, h);
        if expect_drawn {
            assert_eq!(
                total,
                count(0, w / 2, 0, h / 2),
                "everything drawn lies in the top-left quarter"
            );
            assert!(total > 100, "{total}");
            // The upper-left half of the quarter: pixel (1, 1) covered, (w/2 - 2, h/2 - 2) not.
            assert_eq!(cov.get(1, 1)[3], 1.0);
            assert_eq!(cov.get(w / 2 - 2, h / 2 - 2)[3], 0.0);
            // Lit head-on: the cel top band, the paint colour itself.
            let c = frame.pass("geometry").unwrap().get(1, 1);
            assert_eq!(v3(c), Params::default().color);
            // The output image agrees (row 0 at the top).
            assert_ne!(frame.output.get_pixel(1, 1).0, [255, 255, 255, 255]);
            assert_eq!(frame.output.get_pixel(1, h - 2).0, [255, 255, 255, 255]);
        } else {
            assert_eq!(total, 0, "a clockwise triangle is a back face and is culled");
        }
        let cpu = rasterize::<f32>(tris, &raster);
        let (diff, _) = coverage_check(cov, &cpu.covered);
        assert!(diff <= 2, "{diff}");
    }
}

#[test]
fn geometry_colour_compares_with_cpu_shading_of_cpu_rasteriser() {
    // The whole geometry pass (raster + shade) vs the CPU on a teapot: identical except at
    // coverage-boundary pixels.
    let Some(ctx) = gbuffer_context("geometry_colour_compares_with_cpu_shading_of_cpu_rasteriser") else {
        return;
    };
    let (w, h) = (200, 140);
    let params = Params::for_style(Style::Ink);
    let (frame, g) = gpu_and_cpu_gbuffers(&ctx, &common::teapot_mesh(), w, h, &params);
    let cpu = inkwash_math::geometry::shade_gbuffer(&g, &ShadeParams::new(&params));
    let gpu = frame.pass("geometry").unwrap().rgb();
    let d = compare(&gpu, &cpu, 1e-3, |_, _| false);
    eprintln!(
        "teapot ink geometry colour: {} channel values over 1e-3 of {}; mean {:.2e}",
        d.over,
        3 * w * h,
        d.mean
    );
    assert!((d.over as f64) < 0.01 * f64::from(3 * w * h), "{d:?}");
}
