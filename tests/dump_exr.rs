//! EXR pass dumps round-trip through the image crate bit for bit: `--dump-passes --format
//! exr` of a CPU render holds exactly the f32 values of the CPU reference renderer, including
//! the `object_position` buffer of `--pigment-space object`.

use inkwash::pipeline::Scene;
use inkwash_math::params::{Params, PigmentSpace, Style};
use inkwash_math::reference::{render, Textures};
use inkwash_math::texture::ProceduralTextures;

#[test]
fn exr_dumps_round_trip_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (40u32, 30u32);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_inkwash"))
        .args([
            "render",
            "teapot",
            "--style",
            "ink",
            "--backend",
            "cpu",
            "--pigment-space",
            "object",
        ])
        .args(["--width", &w.to_string(), "--height", &h.to_string()])
        .args(["--dump-passes", "d", "--format", "exr"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let listing: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("d/passes.json")).unwrap()).unwrap();
    let names: Vec<&str> = listing["passes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    // The geometry's buffers (with the object positions in object space), then every post
    // pass under its dump name.
    let post = inkwash_math::registry::post_passes().map(|p| p.outputs[0].1);
    let want: Vec<&str> = ["geometry_color", "normals", "depth", "object_position"]
        .into_iter()
        .chain(post)
        .collect();
    assert_eq!(names, want);
    assert!(listing["passes"]
        .as_array()
        .unwrap()
        .iter()
        .all(|p| p["format"] == "exr rgb32f"));

    let scene = Scene::load("teapot", w, h).unwrap();
    let params = Params {
        pigment_space: PigmentSpace::Object,
        ..Params::for_style(Style::Ink)
    };
    let tex = Textures::<f32>::from_procedural(&ProceduralTextures::generate(w, h, params.seed));
    let frame = render::<f32>(scene.triangles(), &scene.raster, &params, &tex);
    for (name, want) in [
        ("object_position", &frame.gbuffer.object_position),
        ("pigment", frame.post.get("pigment")),
        ("geometry_color", &frame.geometry),
    ] {
        let img = image::open(dir.path().join(format!("d/{name}.exr")))
            .unwrap()
            .to_rgb32f();
        assert_eq!((img.width(), img.height()), (w, h), "{name}");
        for (p, q) in img.pixels().zip(&want.data) {
            assert_eq!(p.0.map(f32::to_bits), q.map(f32::to_bits), "{name}");
        }
    }
    // The object positions are real: nonzero where the teapot is.
    let covered = frame.gbuffer.covered.data.iter().filter(|c| **c).count();
    assert!(covered > 100);
}
