//! Tests of the viewer's file handling.

use std::path::Path;

use super::*;

#[test]
fn dropped_files_are_classified() {
    assert_eq!(drop_action(Path::new("a/b/ogre.OBJ")), DropAction::Mesh);
    assert_eq!(drop_action(Path::new("scene.gltf")), DropAction::Mesh);
    assert_eq!(drop_action(Path::new("a/model.GLB")), DropAction::Mesh);
    assert_eq!(drop_action(Path::new("wet.toml")), DropAction::Preset);
    match drop_action(Path::new("photo.png")) {
        DropAction::Refuse(m) => assert!(m.starts_with("photo.png: not an .obj"), "{m}"),
        other => panic!("{other:?}"),
    }
    assert!(matches!(drop_action(Path::new("noext")), DropAction::Refuse(_)));
}

#[test]
fn a_broken_obj_is_an_error_message_not_a_crash() {
    let dir = std::env::temp_dir().join(format!("inkwash-viewer-drop-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.obj");
    std::fs::write(&bad, "v 0 0 0\nv 1 0 0\nf 1 2 9\n").unwrap();
    let r = load_in_background(bad.display().to_string()).recv().unwrap();
    let e = r.unwrap_err();
    assert!(e.contains("bad.obj") && e.contains("line 3"), "{e}");
    let missing = load_in_background(dir.join("none.obj").display().to_string())
        .recv()
        .unwrap();
    assert!(missing.unwrap_err().contains("cannot read"));
    let good = dir.join("tri.obj");
    std::fs::write(&good, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let mesh = load_in_background(good.display().to_string()).recv().unwrap().unwrap();
    assert_eq!(mesh.triangle_count(), 1);
    std::fs::remove_dir_all(&dir).ok();
}
