//! Numerical stress over the whole pipeline, CPU and GPU, at extreme parameters: densities
//! from −1e6 to 1e6, β up to 1e6, wobble up to 10, cel thresholds out of order, equal or
//! outside [0,1], zero or NaN light directions, cameras inside the mesh or looking along an
//! axis. Every intermediate and the output stay finite and in [0,1], and the GPU agrees
//! with the CPU reference to the stated tolerance even here.
//!
//! Defined behaviour this relies on (see `inkwash_math::common`): free parameters are
//! clamped to ±1e30 with NaN mapped to the identity; a zero or NaN light direction falls back
//! to (0, 0, 1), towards the viewer.

use std::sync::{Mutex, OnceLock};

use inkwash::cli::Backend;
use inkwash::output::Buffer;
use inkwash::pipeline::{Engine, EngineOptions, Scene};
use inkwash_gpu::IntermediateFormat;
use inkwash_math::texture::ProceduralTextures;
use inkwash_math::{Params, Style};
use proptest::prelude::*;

const W: u32 = 40;
const H: u32 = 30;

fn extreme() -> impl Strategy<Value = f32> {
    prop_oneof![
        -1e6f32..1e6,
        -10.0f32..10.0,
        Just(0.0f32),
        Just(1.0f32),
        Just(1e6f32),
        Just(-1e6f32),
        Just(f32::NAN),
        Just(f32::INFINITY),
        Just(f32::NEG_INFINITY),
    ]
}

fn direction() -> impl Strategy<Value = [f32; 3]> {
    prop_oneof![
        prop::array::uniform3(-1.0f32..1.0),
        Just([0.0f32; 3]),
        Just([f32::NAN, 0.0, 1.0]),
        Just([0.0, 0.0, -1.0]),
    ]
}

fn params() -> impl Strategy<Value = Params> {
    (
        (
            any::<bool>(),
            direction(),
            prop::array::uniform3(-2.0f32..2.0),
            prop::array::uniform4(-2.0f32..3.0),
        ),
        (extreme(), extreme(), -10.0f32..10.0, any::<bool>()),
        (prop_oneof![0.0f32..1.0, Just(0.0f32), Just(1.0f32)], extreme()),
        (extreme(), extreme(), extreme(), direction()),
        (prop_oneof![Just(1.0f32), 0.01f32..8.0], 0u64..4),
    )
        .prop_map(
            |(
                (ink, light, thresholds, scales),
                (sw, darkness, wobble, centred),
                (et, ed),
                (tb, db, ps, pl),
                (ts, seed),
            )| {
                Params {
                    style: if ink { Style::Ink } else { Style::Watercolour },
                    light,
                    cel_thresholds: thresholds,
                    cel_scales: scales,
                    silhouette_width: sw,
                    ink_darkness: darkness,
                    wobble,
                    wobble_centred: centred,
                    edge_threshold: et,
                    edge_density: ed,
                    turbulence_beta: tb,
                    dispersion_beta: db,
                    paper_strength: ps,
                    paper_light: pl,
                    texture_scale: ts,
                    seed,
                    ..Params::default()
                }
            },
        )
}

/// Camera placements: framed, inside the mesh, and along the axes.
fn camera() -> impl Strategy<Value = (f32, f32, f32)> {
    // (yaw, pitch, distance as a fraction of the framed distance)
    prop_oneof![
        Just((0.5f32, 0.35f32, 1.0f32)),
        Just((0.0, 0.0, 1.0)),
        Just((0.0, 89f32.to_radians(), 1.0)),
        Just((std::f32::consts::FRAC_PI_2, -89f32.to_radians(), 1.0)),
        Just((0.3, 0.2, 0.05)), // inside the torus tube's hole region / inside the sphere
        (-3.0f32..3.0, -1.5f32..1.5, 0.01f32..2.0),
    ]
}

fn scene(mesh: &str, (yaw, pitch, dist): (f32, f32, f32)) -> Scene {
    let mesh = inkwash_scene::load_scene(mesh).unwrap();
    let aspect = W as f32 / H as f32;
    let mut cam = inkwash_scene::framed_camera(&mesh, aspect);
    cam.yaw = yaw;
    cam.pitch = pitch;
    cam.distance *= dist;
    cam.near = cam.distance * 1e-3;
    cam.far = cam.distance + 2.0 * mesh.bounds().radius();
    Scene::with_camera(mesh, cam, W, H)
}

fn all_finite_unit(buffers: &[(&'static str, Buffer)]) -> Result<(), String> {
    for (name, b) in buffers {
        let bad = match b {
            Buffer::Rgb(i) => i
                .data
                .iter()
                .flatten()
                .find(|v| !(v.is_finite() && (0.0..=1.0).contains(*v)))
                .copied(),
            Buffer::Grey(i) => i
                .data
                .iter()
                .find(|v| !(v.is_finite() && (0.0..=1.0).contains(*v)))
                .copied(),
        };
        if let Some(v) = bad {
            return Err(format!("{name} holds {v}"));
        }
    }
    Ok(())
}

fn gpu() -> Option<&'static Mutex<Engine>> {
    static GPU: OnceLock<Option<Mutex<Engine>>> = OnceLock::new();
    GPU.get_or_init(|| {
        inkwash_gpu::test_context("stress: full pipeline at extreme parameters")?;
        Some(Mutex::new(
            Engine::new(EngineOptions {
                backend: Backend::Gpu,
                intermediate_format: Some(IntermediateFormat::Rgba32Float),
                collect_buffers: true,
                ..EngineOptions::default()
            })
            .expect("GPU engine"),
        ))
    })
    .as_ref()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn extreme_parameters_stay_finite_and_agree(p in params(), cam in camera(), torus in any::<bool>()) {
        let scene = scene(if torus { "torus" } else { "sphere" }, cam);
        let textures = ProceduralTextures::generate(W, H, p.seed);
        let mut cpu = Engine::new(EngineOptions { backend: Backend::Cpu, collect_buffers: true, ..EngineOptions::default() }).unwrap();
        let c = cpu.render(&scene, &scene.raster, &p, &textures).unwrap();
        prop_assert!(all_finite_unit(&c.buffers).is_ok(), "CPU: {:?}", all_finite_unit(&c.buffers));
        if let Some(gpu) = gpu() {
            let g = gpu.lock().unwrap().render(&scene, &scene.raster, &p, &textures).unwrap();
            // G-buffer channels (normals encoded, depth) and every pass output: finite, in [0,1].
            prop_assert!(all_finite_unit(&g.buffers).is_ok(), "GPU: {:?}", all_finite_unit(&g.buffers));
            // Mesa lavapipe 22.3.6 (llvmpipe, Vulkan), rgba32float intermediates: no pixel more
            // than 2/255 apart, measured over 1,000 cases (PROPTEST_CASES=1000). A coverage or
            // edge-threshold flip would turn a pixel fully dark or light and the wobble (D up to
            // 10) or a 1e6 density spread it, so the bound is on the pixels more than 2/255
            // apart: 1% (12 of the 1,200), room for one such flip and its spread.
            let differing = c.output.pixels().zip(g.output.pixels())
                .filter(|(a, b)| (0..3).any(|k| a[k].abs_diff(b[k]) > 2)).count();
            prop_assert!(differing * 100 <= (W * H) as usize, "{differing} of {} pixels differ", W * H);
        }
    }
}

#[test]
fn zero_and_nan_light_fall_back_to_the_viewer_direction() {
    let scene = scene("sphere", (0.5, 0.35, 1.0));
    let textures = ProceduralTextures::generate(W, H, 1);
    let mut cpu = Engine::new(EngineOptions {
        backend: Backend::Cpu,
        ..EngineOptions::default()
    })
    .unwrap();
    let towards_viewer = cpu
        .render(
            &scene,
            &scene.raster,
            &Params {
                light: [0.0, 0.0, 1.0],
                ..Params::default()
            },
            &textures,
        )
        .unwrap();
    for light in [[0.0f32; 3], [f32::NAN, 1.0, 0.0], [f32::INFINITY, 0.0, 0.0]] {
        let r = cpu
            .render(
                &scene,
                &scene.raster,
                &Params {
                    light,
                    ..Params::default()
                },
                &textures,
            )
            .unwrap();
        assert_eq!(r.output, towards_viewer.output, "light {light:?}");
    }
}
