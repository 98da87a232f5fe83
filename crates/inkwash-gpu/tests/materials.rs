//! Art direction per material (`inkwash_math::material`) on the GPU: on the two-material
//! still life, an override of each parameter a material table may set changes the output of
//! the pass reading it only at that material's pixels, and somewhere there; every pass's
//! directed output is the CPU mirror's composition of the GPU's own geometry; the fused
//! variant gives the multipass output when a material overrides a kernel pass.

mod common;

use inkwash_gpu::{GpuFrame, GpuRenderer, RenderOptions, Variant};
use inkwash_math::image::Image;
use inkwash_math::material::Materials;
use inkwash_math::params::{ParamKey, Preset};
use inkwash_math::post::PostParams;
use inkwash_math::raster::{RasterParams, Triangles};
use inkwash_math::reference::{directed_step, Textures};
use inkwash_math::registry::{self, GeometryBuffers, StepArgs};
use inkwash_math::texture::ProceduralTextures;
use inkwash_math::{Params, Style};
use inkwash_scene::Mesh;

const W: u32 = 160;
const H: u32 = 120;

/// The value each key that a material table may set takes on the apple: a value that switches
/// its pass on (or away from the default). Every key of `registry::per_material` must be here.
fn override_text(key: ParamKey) -> &'static str {
    match key {
        ParamKey::Abstraction => "3",
        ParamKey::Bleeding => "5",
        ParamKey::GapsOverlaps => "-2",
        ParamKey::InkDiffusion => "5",
        ParamKey::Granulation => "3",
        ParamKey::DryBrush => "0.6",
        ParamKey::Wobble => "0.02",
        ParamKey::WobbleCentred => "true",
        ParamKey::EdgeThreshold => "0.005",
        ParamKey::EdgeDensity => "3.5",
        ParamKey::TurbulenceBeta => "1.8",
        ParamKey::DispersionBeta => "1.8",
        ParamKey::PaperStrength => "1.4",
        ParamKey::PaperLight => "1,0.2,0.3",
        ParamKey::PaperColor => "0.9,0.75,0.5",
        other => panic!("{other:?} may be set per material: give it an override in this test"),
    }
}

/// The still life, its triangles with the apple (material 0) in slot 1 and the ring unset.
fn scene() -> (Mesh, Vec<u8>) {
    let mesh = inkwash_scene::still_life();
    let control = mesh.material.iter().map(|&m| u8::from(m == 0)).collect();
    (mesh, control)
}

fn triangles<'a>(mesh: &'a Mesh, control: &'a [u8]) -> Triangles<'a> {
    Triangles {
        control,
        ..common::triangles(mesh)
    }
}

fn renderer(ctx: &inkwash_gpu::GpuContext, variant: Variant) -> GpuRenderer {
    common::renderer(
        ctx,
        RenderOptions {
            variant,
            collect_passes: true,
            ..Default::default()
        },
    )
}

fn frame(
    r: &mut GpuRenderer,
    tris: Triangles<'_>,
    raster: &RasterParams,
    params: &Params,
    materials: &[Params],
    tex: &ProceduralTextures,
) -> GpuFrame {
    r.render_with_materials(tris, raster, params, materials, tex).unwrap()
}

fn rgb(f: &GpuFrame, name: &str) -> Image<[f32; 3]> {
    f.pass(name).unwrap_or_else(|| panic!("no {name} in the frame")).rgb()
}

/// For each parameter a material table may set, in both styles: the apple's override
/// changes the output of the first pass reading it only at the apple's pixels (bit for bit
/// elsewhere, same device, same uniforms), and changes it at some apple pixel in at least
/// one style.
#[test]
fn each_override_changes_only_its_material() {
    let Some(ctx) = inkwash_gpu::test_context("each_override_changes_only_its_material") else {
        return;
    };
    let (mesh, control) = scene();
    let raster = common::camera(&mesh, W, H, true);
    let mut r = renderer(&ctx, Variant::Multipass);
    let keys: Vec<ParamKey> = ParamKey::ALL
        .iter()
        .copied()
        .filter(|&k| registry::per_material(k))
        .collect();
    assert!(keys.len() >= 15, "{keys:?}");
    let mut changed = vec![false; keys.len()];
    for style in [Style::Watercolour, Style::Ink] {
        let params = Params::for_style(style);
        let tex = ProceduralTextures::generate(W, H, params.seed);
        let plain = frame(&mut r, triangles(&mesh, &control), &raster, &params, &[params], &tex);
        let slots = rgb(&plain, "geometry.control");
        let apple = |i: usize| slots.data[i][0] == 1.0;
        assert!((0..slots.data.len()).any(apple), "the apple is on the screen");
        for (k, &key) in keys.iter().enumerate() {
            let mut table = Preset::default();
            table.parse_field(key, override_text(key)).unwrap();
            let mut directed_params = params;
            table.apply(&mut directed_params);
            assert!(
                key.differs(&params, &directed_params),
                "{key:?}: the override is the default"
            );
            let directed = frame(
                &mut r,
                triangles(&mesh, &control),
                &raster,
                &params,
                &[directed_params],
                &tex,
            );
            let pass = registry::post_passes()
                .find(|p| p.reads.contains(&key.name()))
                .expect("a post pass reads it");
            let (a, b) = (rgb(&plain, pass.name), rgb(&directed, pass.name));
            for (i, (x, y)) in a.data.iter().zip(&b.data).enumerate() {
                if !apple(i) {
                    assert_eq!(
                        x.map(f32::to_bits),
                        y.map(f32::to_bits),
                        "{style:?} {key:?}: {} changed off the apple at pixel {i}",
                        pass.name
                    );
                }
            }
            changed[k] |= a
                .data
                .iter()
                .zip(&b.data)
                .enumerate()
                .any(|(i, (x, y))| apple(i) && x != y);
        }
    }
    let unchanged: Vec<ParamKey> = keys
        .iter()
        .zip(&changed)
        .filter(|(_, c)| !**c)
        .map(|(k, _)| *k)
        .collect();
    assert!(
        unchanged.is_empty(),
        "overrides that changed nothing on the apple: {unchanged:?}"
    );
}

/// With every pass on and several parameters overridden on the apple and others on the ring
/// (two slots), each directed post pass on the GPU equals its CPU mirror with the same
/// composition (`reference::directed_step` with `Materials`) run on the GPU's own inputs (its
/// geometry colour, depth, normals and control buffer, and the GPU outputs of the pass's
/// inputs), to the intermediate format's pass tolerance (plus the resampling allowance of
/// the wobble, `common::resample_allowance`).
#[test]
fn directed_passes_match_the_cpu_composition() {
    let Some(ctx) = inkwash_gpu::test_context("directed_passes_match_the_cpu_composition") else {
        return;
    };
    let mesh = inkwash_scene::still_life();
    // Slot 1: the apple, slot 2: the ring.
    let control: Vec<u8> = mesh.material.iter().map(|&m| m as u8 + 1).collect();
    let raster = common::camera(&mesh, W, H, true);
    let mut r = renderer(&ctx, Variant::Multipass);
    for style in [Style::Watercolour, Style::Ink] {
        let params = common::every_pass_on(Params::for_style(style));
        let tex = ProceduralTextures::generate(W, H, params.seed);
        let mut apple = params;
        apple.bleeding = 6.0;
        apple.abstraction = 0.0;
        apple.granulation = 3.0;
        apple.edge_density = 3.0;
        let mut ring = params;
        ring.gaps_overlaps = -2.0;
        ring.dry_brush = 0.0;
        ring.wobble = 0.012;
        ring.paper_color = [0.95, 0.85, 0.7];
        let materials = [apple, ring];
        let gpu = frame(&mut r, triangles(&mesh, &control), &raster, &params, &materials, &tex);
        let slots = gpu.pass("geometry.control").unwrap().channel(0).map(|s| s as u8);
        assert!(slots.data.contains(&1) && slots.data.contains(&2));
        let depth = gpu.pass("geometry.depth").unwrap().channel(0);
        let normal = gpu
            .pass("geometry.normal")
            .map_or_else(|| Image::filled(W, H, [0.0; 3]), |n| n.rgb());
        let buffers = GeometryBuffers {
            depth: &depth,
            normal: &normal,
        };
        let directed = Materials {
            control: &slots,
            params: &materials,
        };
        let tx = Textures::from_procedural(&tex);
        let post = PostParams::<f32>::new(&params);
        let format = r.options().intermediate_format;
        for pass in registry::post_passes() {
            let inputs: Vec<Image<[f32; 3]>> = pass.inputs.iter().map(|name| rgb(&gpu, name)).collect();
            let args = StepArgs {
                inputs: inputs.iter().collect(),
                tex: &tx,
                object: None,
                geometry: Some(&buffers),
                post: &post,
            };
            let cpu = directed_step(pass, &args, &params, Some(&directed)).unwrap_or_else(|| inputs[0].clone());
            let resamples = pass.name == registry::WOBBLE.name;
            let tol = common::pass_tolerance(format)
                + if resamples {
                    common::resample_allowance(W, H)
                } else {
                    0.0
                };
            let d = common::compare(&rgb(&gpu, pass.name), &cpu, tol, |_, _| false);
            assert_eq!(
                d.over, 0,
                "{style:?} {}: {} channels beyond {tol} (max {})",
                pass.name, d.over, d.max
            );
        }
    }
}

/// A material overriding a pass of the fused kernel: `--variant fused` renders the
/// multipass chain for the frame, byte for byte.
#[test]
fn fused_variant_falls_back_to_multipass_when_the_kernel_is_directed() {
    let Some(ctx) = inkwash_gpu::test_context("fused_variant_falls_back_to_multipass_when_the_kernel_is_directed")
    else {
        return;
    };
    let (mesh, control) = scene();
    let raster = common::camera(&mesh, W, H, true);
    let params = Params::default();
    let tex = ProceduralTextures::generate(W, H, params.seed);
    let mut apple = params;
    apple.edge_density = 3.5;
    apple.wobble = 0.02;
    let outputs: Vec<image::RgbaImage> = [Variant::Multipass, Variant::Fused]
        .into_iter()
        .map(|v| {
            let mut r = renderer(&ctx, v);
            frame(&mut r, triangles(&mesh, &control), &raster, &params, &[apple], &tex).output
        })
        .collect();
    assert!(
        outputs[0] == outputs[1],
        "the fused variant differs from the multipass chain"
    );
}

/// The GPU's control buffer is the CPU rasteriser's (`GBuffer::control`): they differ only
/// at pixels on a boundary (a silhouette or where the materials meet, which the two
/// rasterisers may cover differently), never inside a material.
#[test]
fn control_buffer_matches_the_cpu_rasteriser() {
    let Some(ctx) = inkwash_gpu::test_context("control_buffer_matches_the_cpu_rasteriser") else {
        return;
    };
    let mesh = inkwash_scene::still_life();
    let control: Vec<u8> = mesh.material.iter().map(|&m| m as u8 + 1).collect();
    let raster = common::camera(&mesh, W, H, true);
    let params = Params::default();
    let tex = ProceduralTextures::generate(W, H, params.seed);
    let mut r = renderer(&ctx, Variant::Multipass);
    let materials = [params, params];
    let gpu = frame(&mut r, triangles(&mesh, &control), &raster, &params, &materials, &tex);
    let gpu = gpu.pass("geometry.control").unwrap().channel(0).map(|s| s as u8);
    let cpu = inkwash_math::raster::rasterize::<f32>(triangles(&mesh, &control), &raster).control;
    let mut differ = 0;
    for y in 0..H {
        for x in 0..W {
            if gpu.get(x, y) != cpu.get(x, y) {
                differ += 1;
                let c = cpu.get(x, y);
                let boundary =
                    (-1..=1).any(|dy| (-1..=1).any(|dx| cpu.load_clamped(x as i32 + dx, y as i32 + dy) != c));
                assert!(boundary, "control differs inside a material at ({x}, {y})");
            }
        }
    }
    let both = |s: u8| cpu.data.iter().filter(|&&c| c == s).count();
    assert!(both(1) > 500 && both(2) > 500, "both materials on the screen");
    assert!(differ * 100 < cpu.data.len(), "{differ} pixels differ");
}
