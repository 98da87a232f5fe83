//! glTF bytes → a mesh or an error, never a panic, and a mesh that keeps every invariant.
//!
//! Input: the document (`.gltf` JSON or `.glb`), then optionally a NUL byte and the bytes every
//! external buffer or image URI resolves to (URIs that leave the directory never get that far).
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // A GLB holds NULs of its own: split only JSON documents.
    let (doc, files) = match data.iter().position(|&b| b == 0) {
        Some(i) if data.first() == Some(&b'{') => (&data[..i], Some(&data[i + 1..])),
        _ => (data, None),
    };
    let resolve = |_: &Path| files.map(<[u8]>::to_vec).ok_or_else(|| "no such file".to_string());
    let options = inkwash_scene::GltfOptions::default();
    let Ok(mesh) = inkwash_scene::load_gltf_from_bytes(Path::new("fuzz.gltf"), doc, &resolve, &options) else {
        return;
    };
    if let Err(e) = mesh.validate() {
        panic!("loaded an invalid mesh: {e}");
    }
    assert!(mesh.triangle_count() > 0);
    for p in &mesh.positions {
        assert!(p.iter().all(|c| c.abs() as f64 <= inkwash_scene::MAX_COORDINATE), "{p:?}");
    }
    for c in &mesh.colors {
        assert!(c.iter().all(|x| (0.0..=1.0).contains(x)), "colour {c:?}");
    }
    // Every textured vertex samples its texture to a colour in [0, 1] (`validate` checked
    // the textures themselves).
    for (&t, &uv) in mesh.texture.iter().zip(&mesh.uvs) {
        assert!(uv.iter().all(|v| v.is_finite()), "uv {uv:?}");
        if let Some(tex) = inkwash_math::geometry::paint_texture(&mesh.textures, t) {
            let s = inkwash_math::geometry::sample_paint::<f32>(tex, uv);
            assert!(s.iter().all(|x| (0.0..=1.0).contains(x)), "sample {s:?} at {uv:?}");
        }
    }
    let aspect = 4.0 / 3.0;
    let camera = inkwash_scene::framed_camera(&mesh, aspect);
    assert!(camera.view_proj(aspect).is_finite(), "{camera:?}");
});
