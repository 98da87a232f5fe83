//! EXR pass dumps round-trip through the image crate bit for bit: `--dump-passes --format
//! exr` of a CPU render holds exactly the f32 values of the CPU reference renderer, including
//! the `object_position` buffer of `--pigment-space object`.

mod common;

use common::{argv, assert_ok, pass_names, passes, read_json, tempdir};
use inkwash::pipeline::Scene;
use inkwash_math::params::{Params, PigmentSpace, Style};
use inkwash_math::reference::{render, Textures};
use inkwash_math::texture::ProceduralTextures;

#[test]
fn exr_dumps_round_trip_exactly() {
    let dir = tempdir();
    let (w, h) = (40u32, 30u32);
    let line = format!(
        "render teapot --style ink --backend cpu --pigment-space object \
         --width {w} --height {h} --dump-passes d --format exr"
    );
    let out = std::process::Command::new(common::EXE)
        .args(argv(&line))
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_ok(&out);
    let listing = read_json(&dir.path().join("d/passes.json"));
    // The geometry's buffers (with the object positions in object space), then every post
    // pass under its dump name.
    let post = inkwash_math::registry::post_passes().map(|p| p.outputs[0].1);
    let want: Vec<&str> = ["geometry_color", "normals", "depth", "object_position"]
        .into_iter()
        .chain(post)
        .collect();
    assert_eq!(pass_names(&listing), want);
    assert!(passes(&listing).iter().all(|p| p["format"] == "exr rgb32f"));

    let scene = Scene::load("teapot", w, h).unwrap();
    let params = Params {
        pigment_space: PigmentSpace::Object,
        ..Params::for_style(Style::Ink)
    };
    let tex = Textures::<f32>::from_procedural(&ProceduralTextures::tile(params.seed));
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
