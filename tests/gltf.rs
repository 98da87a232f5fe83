//! glTF scenes end to end: the Blender-exported fixtures of `tests/gltf/` (from
//! `scripts/export-gltf.py`) are the files their hashes pin, each shared model's export
//! renders as its OBJ does on both backends, and the multi-object scene renders on both with
//! its materials and the inkwash parameters of its extras.

mod common;

use std::path::{Path, PathBuf};

use inkwash::cli::Backend;
use inkwash::pipeline::{Engine, EngineOptions, Scene};
use inkwash_math::texture::ProceduralTextures;
use inkwash_math::Params;

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/gltf")
}

fn models() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/models")
}

/// The engine of `backend`; `None` (after a loud notice) for the GPU without an adapter, a
/// failure under `INKWASH_REQUIRE_GPU=1`.
fn engine(backend: Backend, test: &str) -> Option<Engine> {
    if backend == Backend::Gpu {
        inkwash_gpu::test_context(test)?;
    }
    Some(
        Engine::new(EngineOptions {
            backend,
            collect_buffers: true,
            ..EngineOptions::default()
        })
        .unwrap(),
    )
}

/// A render at the watercolour defaults without their bleeding: these tests count the pixels
/// where two meshes (or two rasterisers) differ, and the bleeding's blur would spread each
/// silhouette pixel covered differently over its reach.
fn render(engine: &mut Engine, scene: &Scene) -> inkwash::pipeline::Rendered {
    let (w, h) = (scene.raster.width, scene.raster.height);
    let params = Params {
        bleeding: 0.0,
        ..Params::default()
    };
    let textures = ProceduralTextures::generate(w, h, params.seed);
    engine.render(scene, &scene.raster, &params, &textures).unwrap()
}

/// The committed fixtures are exactly what `tests/gltf/SHA256SUMS` pins (regenerate both with
/// the script; a file edited by hand, or a re-export by another Blender, fails here).
#[test]
fn fixtures_match_their_hashes() {
    let out = std::process::Command::new("sha256sum")
        .args(["--check", "--strict", "SHA256SUMS"])
        .current_dir(fixtures())
        .output()
        .expect("sha256sum (coreutils) runs");
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let listed = std::fs::read_to_string(fixtures().join("SHA256SUMS")).unwrap();
    assert_eq!(
        listed.lines().count(),
        8,
        "five models, the scene, its buffer and its texture"
    );
}

/// Each shared model's glTF export (normals left to inkwash, as for the OBJ) renders as its
/// OBJ, framed by its own bounds, on both backends: at 256×192 at most 7 pixels differ
/// (measured at the defaults without their bleeding: 0 for spot, the bunny and fandisk on
/// both; the ogre 4 on the CPU and 0 on lavapipe, the beast 7 on both: their exports carry
/// Blender's axis change as a 90° quaternion, not exact in f32, so a few vertices move by an
/// ulp and silhouette pixels flip, which the wobble then reads from their neighbours).
#[test]
fn exported_models_render_as_their_obj() {
    for backend in [Backend::Cpu, Backend::Gpu] {
        let Some(mut e) = engine(backend, "exported_models_render_as_their_obj") else {
            continue;
        };
        for name in ["spot", "stanford-bunny", "ogre", "fandisk", "beast"] {
            let glb = Scene::load(&fixtures().join(format!("{name}.glb")).display().to_string(), 256, 192).unwrap();
            let obj = Scene::load(&models().join(format!("{name}.obj")).display().to_string(), 256, 192).unwrap();
            assert_eq!(glb.mesh.triangle_count(), obj.mesh.triangle_count(), "{name}");
            let (a, b) = (render(&mut e, &glb).output, render(&mut e, &obj).output);
            let differ = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
            assert!(differ <= 7, "{backend:?} {name}: {differ} pixels differ");
        }
    }
}

/// The scene: two materials by name, the ball directed by its material's extras (the control
/// dump holds the ball's slot), the same picture on both backends but for the rasterisers'
/// edge coverage: 11 pixels of 160×120 differ between the CPU reference and lavapipe, the
/// bound.
#[test]
fn the_exported_scene_renders_with_its_materials() {
    let path = fixtures().join("scene.gltf").display().to_string();
    let scene = Scene::load(&path, 160, 120).unwrap();
    assert_eq!(scene.mesh.materials, ["wood", "glaze"], "in the order of first use");
    assert_eq!(scene.directions.len(), 1);
    assert_eq!(scene.directions[0].0, "glaze");
    assert_eq!(scene.directions[0].1.bleeding, Some(4.0));
    let mut outputs = Vec::new();
    for backend in [Backend::Cpu, Backend::Gpu] {
        let Some(mut e) = engine(backend, "the_exported_scene_renders_with_its_materials") else {
            continue;
        };
        let r = render(&mut e, &scene);
        let control = r.buffers.iter().find(|(n, _)| *n == "control").expect("a control dump");
        let inkwash::output::Buffer::Grey(c) = &control.1 else {
            panic!("the control buffer is grey")
        };
        let directed = c.data.iter().filter(|&&s| s > 0.0).count();
        assert!(directed > 200, "{backend:?}: {directed} directed pixels");
        outputs.push(r.output);
    }
    if outputs.len() == 2 {
        let differ = outputs[0]
            .pixels()
            .zip(outputs[1].pixels())
            .filter(|(p, q)| p != q)
            .count();
        assert!(differ <= 11, "the backends differ at {differ} pixels");
    }
}

/// `--verbose` says what the file holds that is not rendered (a texture on a primitive
/// without its texture coordinates); without it a render prints nothing, and the exported
/// scene, whose texture is sampled, has nothing to say.
#[test]
fn verbose_names_what_is_not_rendered() {
    let dir = common::tempdir();
    let scene = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/corpus/gltf/texture-without-uv.gltf")
        .display()
        .to_string();
    let run = |scene: &str, extra: &[&str]| {
        let mut args = vec!["render", scene, "--backend", "cpu", "--width", "64", "--height", "48"];
        args.extend_from_slice(extra);
        let o = common::command(&args, dir.path()).output().unwrap();
        common::assert_ok(&o);
        common::stderr(&o)
    };
    assert_eq!(run(&scene, &[]), "");
    let said = run(&scene, &["--verbose"]);
    assert_eq!(
        said.trim(),
        format!("note: {scene}: material \"leaf\": its base colour texture needs TEXCOORD_0, which one of its primitives lacks (its factor paints that one)")
    );
    let exported = fixtures().join("scene.gltf").display().to_string();
    assert_eq!(run(&exported, &["--verbose"]), "");
}

/// A batch job's `gltf_scene` and `camera` keys render as `--gltf-scene` and `--camera` do,
/// and the command's flags are the jobs' defaults.
#[test]
fn batch_jobs_take_the_gltf_scene_and_camera() {
    let dir = common::tempdir();
    let d = dir.path();
    let scene = fixtures().join("scene.gltf").display().to_string();
    let size = ["--backend", "cpu", "--width", "64", "--height", "48"];
    let render = |extra: &[&str], out: &str| {
        let mut args = vec!["render", scene.as_str(), "-o", out];
        args.extend_from_slice(&size);
        args.extend_from_slice(extra);
        let o = common::command(&args, d).output().unwrap();
        common::assert_ok(&o);
    };
    render(&["--camera", "view", "--gltf-scene", "0"], "camera.png");
    render(&[], "framed.png");
    let jobs = format!(
        "[[job]]\nscene = {scene:?}\nout = \"job-camera.png\"\ncamera = \"view\"\ngltf_scene = \"0\"\n\
         [[job]]\nscene = {scene:?}\nout = \"job-framed.png\"\n"
    );
    std::fs::write(d.join("jobs.toml"), jobs).unwrap();
    let mut args = vec!["render", "--batch", "jobs.toml"];
    args.extend_from_slice(&size);
    let o = common::command(&args, d).output().unwrap();
    common::assert_ok(&o);
    let read = |f: &str| image::open(d.join(f)).unwrap().to_rgb8();
    assert_eq!(read("job-camera.png"), read("camera.png"));
    assert_eq!(read("job-framed.png"), read("framed.png"));
    assert_ne!(read("camera.png"), read("framed.png"));
    // The command's --camera applies to every job that does not name its own.
    std::fs::write(
        d.join("default.toml"),
        format!("[[job]]\nscene = {scene:?}\nout = \"job-default.png\"\n"),
    )
    .unwrap();
    let mut args = vec!["render", "--batch", "default.toml", "--camera", "0"];
    args.extend_from_slice(&size);
    let o = common::command(&args, d).output().unwrap();
    common::assert_ok(&o);
    assert_eq!(read("job-default.png"), read("camera.png"));
    // A camera the file lacks is an error naming the job's file and the cameras it has.
    std::fs::write(
        d.join("bad.toml"),
        format!("[[job]]\nscene = {scene:?}\nout = \"bad.png\"\ncamera = \"nope\"\n"),
    )
    .unwrap();
    let mut args = vec!["render", "--batch", "bad.toml"];
    args.extend_from_slice(&size);
    let o = common::command(&args, d).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    let e = common::stderr(&o);
    assert!(
        e.starts_with("error: ") && e.contains("scene.gltf") && e.contains("no such camera (its cameras: 0: view)"),
        "{e}"
    );
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
}
