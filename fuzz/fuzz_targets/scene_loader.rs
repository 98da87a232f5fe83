//! OBJ + MTL bytes → a mesh or an error, never a panic, and a mesh that keeps every invariant.
//!
//! Input: the OBJ bytes, then optionally a NUL byte and the bytes every `mtllib` resolves to.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let (obj, mtl) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], Some(&data[i + 1..])),
        None => (data, None),
    };
    let resolve = |_: &Path| mtl.map(<[u8]>::to_vec);
    let Ok(mesh) = inkwash_scene::load_obj_from_bytes(Path::new("fuzz.obj"), obj, &resolve) else {
        return;
    };
    // What the renderers rely on.
    if let Err(e) = mesh.validate() {
        panic!("loaded an invalid mesh: {e}");
    }
    assert!(mesh.triangle_count() > 0);
    for p in &mesh.positions {
        assert!(
            p.iter().all(|c| c.abs() as f64 <= inkwash_scene::MAX_COORDINATE),
            "{p:?}"
        );
    }
    for c in &mesh.colors {
        assert!(c.iter().all(|x| (0.0..=1.0).contains(x)), "colour {c:?}");
    }
    // Auto-framing gives a usable camera for whatever loaded.
    let aspect = 4.0 / 3.0;
    let camera = inkwash_scene::framed_camera(&mesh, aspect);
    assert!(camera.view_proj(aspect).is_finite(), "{camera:?}");
    assert!(camera.near > 0.0 && camera.near < camera.far, "{camera:?}");
});
