//! The three skips, each proven: identity passes are not run and the output is identical to
//! running them; post passes restricted to the painted region give exactly the full-screen
//! output; with output reuse, a parameter change reruns only the passes downstream of it.
//! The counters prove what ran.

mod common;

use common::renderer;
use inkwash_gpu::{GpuFrame, GpuRenderer, IntermediateFormat, RenderOptions, Variant};
use inkwash_math::raster::RasterParams;
use inkwash_math::texture::ProceduralTextures;
use inkwash_math::{Params, Style};
use inkwash_scene::Mesh;

/// A renderer that reuses the outputs of passes whose inputs did not change.
fn reusing_renderer(ctx: &inkwash_gpu::GpuContext) -> GpuRenderer {
    renderer(
        ctx,
        RenderOptions {
            reuse_outputs: true,
            ..Default::default()
        },
    )
}

/// The renderers of `base` and of `base` changed by `other`.
fn renderer_pair(
    ctx: &inkwash_gpu::GpuContext,
    base: RenderOptions,
    other: fn(RenderOptions) -> RenderOptions,
) -> [GpuRenderer; 2] {
    [renderer(ctx, base), renderer(ctx, other(base))]
}

/// One frame of the same scene from each renderer.
fn render_each(
    rs: &mut [GpuRenderer; 2],
    mesh: &Mesh,
    raster: &RasterParams,
    params: &Params,
    textures: &ProceduralTextures,
) -> [GpuFrame; 2] {
    rs.each_mut().map(|r| common::render(r, mesh, raster, params, textures))
}

/// The post passes (`inkwash_math::PASSES`) that ran for `frame`, in order.
fn post_passes_ran(frame: &GpuFrame) -> Vec<&'static str> {
    frame
        .report
        .ran
        .iter()
        .copied()
        .filter(|p| inkwash_math::PASSES.contains(p))
        .collect()
}

/// `o` without the painted region (every post pass full-screen).
fn full_screen(o: RenderOptions) -> RenderOptions {
    RenderOptions {
        painted_region: false,
        ..o
    }
}

fn identity_variants() -> Vec<(&'static str, Params)> {
    let p = Params::default();
    vec![
        ("all", p.with_identity_post()),
        ("wobble", Params { wobble: 0.0, ..p }),
        ("edge", Params { edge_density: 1.0, ..p }),
        (
            "pigment",
            Params {
                turbulence_beta: 0.0,
                dispersion_beta: 0.0,
                ..p
            },
        ),
        (
            "paper",
            Params {
                paper_strength: 0.0,
                paper_color: [1.0; 3],
                ..p
            },
        ),
        (
            "wobble+paper",
            Params {
                wobble: 0.0,
                paper_strength: 0.0,
                paper_color: [1.0; 3],
                ..p
            },
        ),
    ]
}

#[test]
fn identity_passes_are_skipped_and_the_output_is_identical() {
    let Some(ctx) = inkwash_gpu::test_context("identity_passes_are_skipped_and_the_output_is_identical") else {
        return;
    };
    let mesh = common::teapot_mesh();
    let (w, h) = (160, 100);
    let raster = common::camera(&mesh, w, h, true);
    let textures = ProceduralTextures::generate(w, h, 1);
    for variant in Variant::ALL {
        for format in [IntermediateFormat::Rgba16Float, IntermediateFormat::Rgba8Unorm] {
            for (name, params) in identity_variants() {
                let base = RenderOptions {
                    variant,
                    intermediate_format: format,
                    collect_passes: true,
                    ..Default::default()
                };
                let mut rs = renderer_pair(&ctx, base, |o| RenderOptions {
                    skip_identity: false,
                    ..o
                });
                let [a, b] = render_each(&mut rs, &mesh, &raster, &params, &textures);
                let [skip, force] = &rs;
                assert!(
                    a.output == b.output,
                    "{variant} {format} {name}: skipped output differs from forced"
                );
                // Every intermediate too (a skipped pass's image is its input's).
                for ((na, pa), (nb, pb)) in a.passes.iter().zip(&b.passes) {
                    assert_eq!(na, nb);
                    assert!(pa == pb, "{variant} {format} {name}: intermediate {na} differs");
                }
                // The counters prove what ran.
                let sc = skip.counters();
                let fc = force.counters();
                match variant {
                    Variant::Multipass => {
                        for pass in ["wobble", "edge", "pigment", "paper"] {
                            let skipped = name == "all" || name.split('+').any(|n| n == pass);
                            assert_eq!(sc.runs(pass), u64::from(!skipped), "{name}: {pass} runs");
                            assert_eq!(sc.skipped(pass), u64::from(skipped), "{name}: {pass} skips");
                            assert_eq!(fc.runs(pass), 1, "forced {pass}");
                            assert!(a.skipped.contains(&pass) == skipped);
                        }
                    }
                    Variant::Fused => {
                        assert_eq!(sc.runs("fused"), u64::from(name != "all"), "{name}");
                        assert_eq!(fc.runs("fused"), 1);
                    }
                }
                assert_eq!(sc.runs("geometry"), 1);
                assert_eq!(sc.runs("output"), 1);
            }
        }
    }
}

/// An object covering a small part of the screen, strong (and centred) wobble, both styles,
/// both variants: the painted-region output is byte-identical to the full-screen one, and so
/// is every intermediate.
#[test]
fn painted_region_output_is_identical_to_full_screen() {
    let Some(ctx) = inkwash_gpu::test_context("painted_region_output_is_identical_to_full_screen") else {
        return;
    };
    let mesh = common::teapot_mesh();
    let (w, h) = (200, 150);
    let textures = ProceduralTextures::generate(w, h, 4);
    let cameras: [(&str, RasterParams); 2] = [
        ("small", common::far_camera(&mesh, w, h, 3.5)),
        ("framed", common::camera(&mesh, w, h, true)),
    ];
    for (cam, raster) in cameras {
        for style in [Style::Watercolour, Style::Ink] {
            for (pname, params) in [
                ("default", Params::for_style(style)),
                (
                    "strong wobble",
                    Params {
                        wobble: 0.03,
                        ..Params::for_style(style)
                    },
                ),
                (
                    "centred wobble",
                    Params {
                        wobble: -0.02,
                        wobble_centred: true,
                        ..Params::for_style(style)
                    },
                ),
                (
                    "negative threshold",
                    Params {
                        edge_threshold: -0.5,
                        ..Params::for_style(style)
                    },
                ),
                (
                    "no paper",
                    Params {
                        paper_strength: 0.0,
                        ..Params::for_style(style)
                    },
                ),
            ] {
                for variant in Variant::ALL {
                    let base = RenderOptions {
                        variant,
                        collect_passes: true,
                        ..Default::default()
                    };
                    let mut rs = renderer_pair(&ctx, base, full_screen);
                    let [a, b] = render_each(&mut rs, &mesh, &raster, &params, &textures);
                    let r = a.report.region.expect("something is painted");
                    let frac = a.report.shaded as f64 / f64::from(w * h);
                    assert!(a.report.shaded <= u64::from((r[2] - r[0]) * (r[3] - r[1])));
                    if cam == "small" {
                        assert!(frac < 0.5, "{cam}: the tiles in {r:?} cover {frac:.2} of the screen");
                    }
                    assert_eq!(b.report.region, Some([0, 0, w, h]));
                    assert_eq!(b.report.shaded, u64::from(w * h));
                    let what = format!("{cam} {} {pname} {variant}", style.name());
                    assert!(
                        a.output == b.output,
                        "{what}: painted-region output differs from full screen"
                    );
                    for ((na, pa), (_, pb)) in a.passes.iter().zip(&b.passes) {
                        assert!(pa == pb, "{what}: intermediate {na} differs");
                    }
                }
            }
        }
    }
}

/// Without collecting the intermediates (the fast path: the paper pass only writes the
/// region and the output takes the blank paper outside), the output is still identical.
#[test]
fn painted_region_fast_path_is_identical() {
    let Some(ctx) = inkwash_gpu::test_context("painted_region_fast_path_is_identical") else {
        return;
    };
    let mesh = common::sphere_mesh();
    let (w, h) = (180, 120);
    let raster = common::far_camera(&mesh, w, h, 3.0);
    let textures = ProceduralTextures::generate(w, h, 8);
    for variant in Variant::ALL {
        let params = Params::default();
        let base = RenderOptions {
            variant,
            ..Default::default()
        };
        let mut rs = renderer_pair(&ctx, base, full_screen);
        for _ in 0..2 {
            let [a, b] = render_each(&mut rs, &mesh, &raster, &params, &textures);
            assert!(a.output == b.output, "{variant}");
        }
        // The blank paper was built once and reused by the second frame.
        assert_eq!(rs[0].counters().runs("blank_paper"), 1);
    }
}

/// One renderer drawing frame after frame while the painted tiles move, grow and come back
/// (the camera, the wobble's reach, the bleeding's and the abstraction's radii; a directed
/// material, every post pass on), and with the intermediates collected or not: each frame is
/// byte for byte a fresh full-screen renderer's. This holds the clears that a target skips
/// when it already holds white outside the same tiles, and the blank paper the output skips
/// copying when it already holds the same one there (`outside_load`, `output_load`: the
/// paper-off frames change the blank paper under the same tiles).
#[test]
fn frames_in_turn_on_one_renderer_equal_fresh_full_screen_ones() {
    let Some(ctx) = inkwash_gpu::test_context("frames_in_turn_on_one_renderer_equal_fresh_full_screen_ones") else {
        return;
    };
    let mesh = common::teapot_mesh();
    let (w, h) = (320, 240);
    let textures = ProceduralTextures::generate(w, h, 5);
    let small = common::far_camera(&mesh, w, h, 3.0);
    let framed = common::camera(&mesh, w, h, true);
    let base = Params::default();
    let every = Params {
        abstraction: 2.0,
        gaps_overlaps: 1.0,
        ink_diffusion: 2.0,
        dry_brush: 0.3,
        ..base
    };
    let frames: Vec<(&str, &RasterParams, Params)> = vec![
        ("small", &small, base),
        ("small again", &small, base),
        ("framed", &framed, base),
        ("small, strong wobble", &small, Params { wobble: 0.04, ..base }),
        ("small, no bleeding", &small, Params { bleeding: 0.0, ..base }),
        ("small, every pass", &small, every),
        ("small, every pass again", &small, every),
        (
            "small, paper off",
            &small,
            Params {
                paper_strength: 0.0,
                ..base
            },
        ),
        ("small", &small, base),
        (
            "small, paper off again",
            &small,
            Params {
                paper_strength: 0.0,
                ..base
            },
        ),
    ];
    for variant in Variant::ALL {
        for collect in [false, true] {
            let opts = RenderOptions {
                variant,
                collect_passes: collect,
                ..Default::default()
            };
            let mut r = renderer(&ctx, opts);
            for (name, raster, params) in &frames {
                let a = common::render(&mut r, &mesh, raster, params, &textures);
                let mut fresh = renderer(&ctx, full_screen(opts));
                let b = common::render(&mut fresh, &mesh, raster, params, &textures);
                let what = format!("{variant} collect={collect} {name}");
                // The small object's tiles leave blank paper around them.
                if name.starts_with("small") {
                    assert!(a.report.shaded < u64::from(w * h) / 2, "{what}: {:?}", a.report);
                }
                assert!(
                    a.output == b.output,
                    "{what}: the output differs from a fresh full-screen frame"
                );
                for ((na, pa), (_, pb)) in a.passes.iter().zip(&b.passes) {
                    assert!(pa == pb, "{what}: intermediate {na} differs");
                }
            }
        }
    }
}

/// Nothing visible (the camera looks away): the frame is blank paper, as on the CPU.
#[test]
fn empty_view_is_blank_paper() {
    let Some(ctx) = inkwash_gpu::test_context("empty_view_is_blank_paper") else {
        return;
    };
    let mesh = common::sphere_mesh();
    let (w, h) = (64, 48);
    let raster = common::camera(&mesh, w, h, true);
    let raster = RasterParams {
        view: glam::DMat4::from_translation(glam::DVec3::new(0.0, 0.0, 50.0)) * raster.view, // behind the eye
        ..raster
    };
    let params = Params::default();
    let textures = ProceduralTextures::generate(w, h, 2);
    let mut r = renderer(&ctx, RenderOptions::default());
    let a = common::render(&mut r, &mesh, &raster, &params, &textures);
    assert_eq!(a.report.region, None);
    let cpu = common::cpu_render::<f32>(&mesh, &raster, &params, &textures);
    // The blank paper passes through the rgba16float intermediate, then rgba8: two roundings.
    let d = common::compare(&common::rgb_of(&a.output), cpu.output(), 1.0 / 255.0 + 1e-6, |_, _| {
        false
    });
    assert_eq!(d.over, 0, "{d:?}");
}

/// The graph's dependency tracking: with `reuse_outputs`, an unchanged frame reruns nothing,
/// changing only the paper strength reruns only the paper pass, changing the edge density
/// reruns edge, pigment and paper, and a camera change reruns everything; every output equals
/// a fresh renderer's.
#[test]
fn changing_one_parameter_reruns_only_downstream_passes() {
    let Some(ctx) = inkwash_gpu::test_context("changing_one_parameter_reruns_only_downstream_passes") else {
        return;
    };
    let mesh = common::teapot_mesh();
    let (w, h) = (160, 100);
    let raster = common::camera(&mesh, w, h, true);
    let p0 = Params::default();
    let textures = ProceduralTextures::generate(w, h, 1);
    let moved = common::far_camera(&mesh, w, h, 1.3);
    type Step = (&'static str, Params, bool, &'static [&'static str]);
    // The geometry and every post pass the defaults run (the bleeding and the granulation,
    // then the thesis's four).
    let post0 = inkwash_math::post::PostParams::<f32>::new(&p0);
    let everything: &'static [&'static str] = Vec::leak(
        std::iter::once("geometry")
            .chain(
                inkwash_math::registry::post_passes()
                    .filter(|q| !q.is_identity(&post0))
                    .map(|q| q.name),
            )
            .collect(),
    );
    assert_eq!(everything.len(), 7, "{everything:?}");
    // A new paint colour, then the same with the camera moved.
    let cel = Params {
        color: [0.8, 0.3, 0.2],
        ..p0
    };
    let steps: Vec<Step> = vec![
        ("first", p0, false, everything),
        ("unchanged", p0, false, &[]),
        (
            "paper_strength",
            Params {
                paper_strength: 0.3,
                ..p0
            },
            false,
            &["paper"],
        ),
        (
            "paper_light",
            Params {
                paper_strength: 0.3,
                paper_light: [0.2, 0.3, 1.0],
                ..p0
            },
            false,
            &["paper"],
        ),
        (
            "edge_density",
            Params {
                edge_density: 1.4,
                ..p0
            },
            false,
            &["edge", "pigment", "paper"],
        ),
        (
            "turbulence",
            Params {
                edge_density: 1.4,
                turbulence_beta: 0.2,
                ..p0
            },
            false,
            &["pigment", "paper"],
        ),
        (
            "wobble",
            Params {
                edge_density: 1.4,
                turbulence_beta: 0.2,
                wobble: 0.004,
                ..p0
            },
            false,
            // 0.003 and 0.004 reach as far at 160×100 (1 px), so the painted region, which
            // every post step reads, stays; the passes before the wobble are reused.
            &["wobble", "edge", "pigment", "paper"],
        ),
        ("cel colour", cel, false, everything),
        ("camera", cel, true, everything),
    ];
    let mut r = reusing_renderer(&ctx);
    for (name, params, move_camera, expect) in steps {
        let cam = if move_camera { &moved } else { &raster };
        r.reset_counters();
        let frame = common::render(&mut r, &mesh, cam, &params, &textures);
        assert_eq!(post_passes_ran(&frame), expect, "{name}: passes rerun");
        for pass in inkwash_math::PASSES {
            if frame.report.skipped.contains(pass) {
                continue; // its identity under these parameters (off by default)
            }
            let rerun = expect.contains(pass);
            assert_eq!(r.counters().runs(pass), u64::from(rerun), "{name}: {pass}");
            assert_eq!(r.counters().reused(pass), u64::from(!rerun), "{name}: {pass} reused");
        }
        let mut fresh = renderer(&ctx, RenderOptions::default());
        let want = common::render(&mut fresh, &mesh, cam, &params, &textures);
        assert!(
            frame.output == want.output,
            "{name}: reused output differs from a fresh render"
        );
    }
    assert_eq!(r.mesh_uploads(), 1, "the mesh is uploaded once");
    assert_eq!(r.texture_uploads(), 3, "each texture is uploaded once");
}

/// `--repeat N`: repeated renders of the same data upload nothing again and run every pass
/// each time (no reuse by default, so each frame is timed in full).
#[test]
fn repeated_frames_upload_once_and_run_in_full() {
    let Some(ctx) = inkwash_gpu::test_context("repeated_frames_upload_once_and_run_in_full") else {
        return;
    };
    let mesh = common::sphere_mesh();
    let (w, h) = (96, 64);
    let raster = common::camera(&mesh, w, h, true);
    let params = common::every_pass_on(Params::default());
    let mut r = renderer(&ctx, RenderOptions::default());
    let textures = ProceduralTextures::tile(params.seed);
    let first = common::render(&mut r, &mesh, &raster, &params, &textures);
    for _ in 0..3 {
        let again = common::render(&mut r, &mesh, &raster, &params, &textures);
        assert!(again.output == first.output);
    }
    assert_eq!(r.mesh_uploads(), 1);
    assert_eq!(r.texture_uploads(), 3);
    for pass in inkwash_math::PASSES {
        assert_eq!(r.counters().runs(pass), 4, "{pass}");
    }
    // New data is noticed.
    let mut moved = mesh.clone();
    moved.positions.iter_mut().for_each(|p| p[0] += 0.25);
    common::render(&mut r, &moved, &raster, &params, &textures);
    assert_eq!(r.mesh_uploads(), 2);
    let other = ProceduralTextures::tile(params.seed + 1);
    common::render(&mut r, &moved, &raster, &params, &other);
    assert_eq!(r.texture_uploads(), 6);
}

#[test]
fn too_large_is_an_error_not_a_crash() {
    let Some(ctx) = inkwash_gpu::test_context("too_large_is_an_error_not_a_crash") else {
        return;
    };
    let max = ctx.max_texture_dimension();
    let mesh = common::sphere_mesh();
    let raster = common::camera(&mesh, max + 1, 4, true);
    let mut r = renderer(&ctx, RenderOptions::default());
    let textures = ProceduralTextures::generate(4, 4, 1);
    let e = r
        .render(common::triangles(&mesh), &raster, &Params::default(), &textures)
        .unwrap_err();
    assert!(
        matches!(e, inkwash_gpu::GpuError::TooLarge { width, max: m, .. } if width == max + 1 && m == max),
        "{e}"
    );
    let e = r.render(
        common::triangles(&mesh),
        &RasterParams { width: 0, ..raster },
        &Params::default(),
        &textures,
    );
    assert!(matches!(e, Err(inkwash_gpu::GpuError::InvalidInput(_))));
}

/// `graph::PASS_DEPENDENCIES` is the contract: perturbing any one parameter reruns exactly
/// the first pass that declares it and everything downstream, and reuses the rest.
#[test]
fn pass_dependencies_are_exact() {
    let Some(ctx) = inkwash_gpu::test_context("pass_dependencies_are_exact") else {
        return;
    };
    let mesh = common::sphere_mesh();
    let (w, h) = (80, 60);
    let raster = common::camera(&mesh, w, h, true);
    type Perturb = fn(&mut Params);
    let fields: Vec<(&str, Perturb)> = vec![
        ("style", |p| p.style = Style::Ink),
        ("color", |p| p.color[1] += 0.1),
        ("light", |p| p.light[0] += 0.1),
        ("cel_thresholds", |p| p.cel_thresholds[1] += 0.05),
        ("cel_scales", |p| p.cel_scales[2] += 0.05),
        ("silhouette_width", |p| p.silhouette_width += 0.1),
        ("ink_darkness", |p| p.ink_darkness -= 0.1),
        ("wobble", |p| p.wobble += 0.001),
        ("wobble_centred", |p| p.wobble_centred = !p.wobble_centred),
        ("texture_scale", |p| p.texture_scale = 2.0),
        ("edge_threshold", |p| p.edge_threshold += 0.01),
        ("edge_density", |p| p.edge_density += 0.1),
        ("turbulence_beta", |p| p.turbulence_beta += 0.1),
        ("dispersion_beta", |p| p.dispersion_beta += 0.1),
        ("pigment_space", |p| {
            p.pigment_space = inkwash_math::params::PigmentSpace::Object
        }),
        ("paper_strength", |p| p.paper_strength += 0.1),
        ("paper_light", |p| p.paper_light[0] += 0.2),
    ];
    let p0 = common::every_pass_on(Params::default());
    let deps = inkwash_gpu::graph::PASS_DEPENDENCIES;
    let mut r = reusing_renderer(&ctx);
    let textures = ProceduralTextures::tile(p0.seed);
    for (field, perturb) in fields {
        let first = deps
            .iter()
            .position(|(_, d)| d.contains(&field))
            .unwrap_or_else(|| panic!("{field} undeclared"));
        let expect: Vec<&str> = deps[first..].iter().map(|(n, _)| *n).collect();
        common::render(&mut r, &mesh, &raster, &p0, &textures);
        let mut p = p0;
        perturb(&mut p);
        let frame = common::render(&mut r, &mesh, &raster, &p, &textures);
        assert_eq!(post_passes_ran(&frame), expect, "changing {field}");
    }
    // The textures (a new seed): every pass that reads them, and downstream.
    common::render(&mut r, &mesh, &raster, &p0, &textures);
    let other = ProceduralTextures::tile(p0.seed + 7);
    let ran = post_passes_ran(&common::render(&mut r, &mesh, &raster, &p0, &other));
    let first = inkwash_math::registry::PASSES
        .iter()
        .position(|p| p.reads.contains(&"textures"))
        .unwrap();
    let downstream: Vec<&str> = inkwash_math::registry::PASSES[first..].iter().map(|p| p.name).collect();
    assert_eq!(ran, downstream);
}
