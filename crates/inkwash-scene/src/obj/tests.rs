use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use glam::Vec3;

use super::*;
use crate::mesh::test_util::*;

const MODELS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/models/");

/// A fresh, unique scratch directory under the system temp dir.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Self {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let dir = std::env::temp_dir().join(format!(
            "inkwash-scene-{name}-{}-{}",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }

    fn write(&self, name: &str, contents: impl AsRef<[u8]>) -> PathBuf {
        let p = self.0.join(name);
        fs::write(&p, contents).unwrap();
        p
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

fn load_text(name: &str, text: &str) -> Result<Mesh, SceneError> {
    let dir = Scratch::new(name);
    let path = dir.write(name, text);
    load_obj(&path)
}

fn err_text(name: &str, text: &str) -> (String, String) {
    let dir = Scratch::new(name);
    let path = dir.write(name, text);
    let e = load_obj(&path).unwrap_err().to_string();
    (e, path.display().to_string())
}

fn face_normals(m: &Mesh) -> Vec<Vec3> {
    m.indices
        .chunks_exact(3)
        .map(|t| {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| Vec3::from_array(m.positions[i as usize]));
            (b - a).cross(c - a).normalize()
        })
        .collect()
}

// ---------------------------------------------------------------- real models

fn check_model(file: &str, expected_triangles: usize) -> Mesh {
    let path = PathBuf::from(MODELS).join(file);
    let start = std::time::Instant::now();
    let m = load_obj(&path).unwrap_or_else(|e| panic!("{e}"));
    let took = start.elapsed();
    m.validate().unwrap();
    assert_unit_normals(&m);
    assert_eq!(m.triangle_count(), expected_triangles, "{file}");
    assert!(m.colors.iter().all(|c| *c == [0.0; 4]), "{file} has no MTL");
    let b = m.bounds();
    assert!(b.radius() > 0.0 && b.radius().is_finite(), "{file}: {b:?}");
    // Computed normals follow the winding.
    let agree = normal_agreement(&m);
    assert!(
        agree > 0.99,
        "{file}: only {agree} of the normals agree with the winding"
    );
    eprintln!(
        "{file}: {} vertices, {} triangles, loaded in {took:?}, signed volume {:.4}, bounds {b:?}",
        m.positions.len(),
        m.triangle_count(),
        signed_volume(&m)
    );
    m
}

#[test]
fn model_spot() {
    check_model("spot.obj", 5_856);
}

#[test]
fn model_stanford_bunny() {
    check_model("stanford-bunny.obj", 69_451);
}

#[test]
fn model_ogre() {
    check_model("ogre.obj", 124_008);
}

#[test]
fn model_fandisk() {
    check_model("fandisk.obj", 12_946);
}

#[test]
fn model_beast_quads_are_triangulated() {
    // 124 triangles + 32,228 quads + 10 pentagons + 2 hexagons = 32,364 faces.
    let m = check_model("beast.obj", 124 + 2 * 32_228 + 3 * 10 + 4 * 2);
    assert!(m.triangle_count() > 32_364);
}

// ---------------------------------------------------------------- OBJ features

#[test]
fn quads_and_ngons_are_triangulated_keeping_the_winding() {
    let m = load_text(
        "ngons.obj",
        "# a quad, a pentagon, a hexagon, all CCW seen from +z\n\
         v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\
         f 1 2 3 4\n\
         v 2 0 0\nv 3 0 0\nv 3.5 0.5 0\nv 3 1 0\nv 2 1 0\n\
         f 5 6 7 8 9\n\
         v 4 0 0\nv 5 0 0\nv 5.5 0.5 0\nv 5 1 0\nv 4 1 0\nv 3.5 0.5 0\n\
         f 10 11 12 13 14 15\n",
    )
    .unwrap();
    m.validate().unwrap();
    assert_eq!(m.triangle_count(), 2 + 3 + 4);
    for n in face_normals(&m) {
        assert!((n - Vec3::Z).length() < 1e-6, "{n}");
    }
    for n in &m.normals {
        assert_eq!(*n, [0.0, 0.0, 1.0]);
    }
}

#[test]
fn vt_vn_mixes() {
    let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\
                vt 0 0\nvt 1 0\nvt 1 1\nvt 0\n\
                vn 1 0 1\nvn 0 0 0\nvn 0 0 5\n";
    // All corners with normals: the file's normals, renormalised; a zero one is recomputed.
    let m = load_text("vn.obj", &format!("{text}f 1/1/1 2/2/2 3/3/3\nf 1//1 3//3 4//3\n")).unwrap();
    m.validate().unwrap();
    assert_eq!(m.triangle_count(), 2);
    let s = std::f32::consts::FRAC_1_SQRT_2;
    let normal_at = |m: &Mesh, p: [f32; 3]| -> Vec<[f32; 3]> {
        m.positions
            .iter()
            .zip(&m.normals)
            .filter(|(q, _)| **q == p)
            .map(|(_, n)| *n)
            .collect()
    };
    for n in normal_at(&m, [0.0, 0.0, 0.0]) {
        assert!((Vec3::from_array(n) - Vec3::new(s, 0.0, s)).length() < 1e-6);
    }
    assert_eq!(normal_at(&m, [1.0, 0.0, 0.0]), vec![[0.0, 0.0, 1.0]]); // zero vn: computed
    assert_eq!(normal_at(&m, [0.0, 1.0, 0.0]), vec![[0.0, 0.0, 1.0]]);

    // v/vt only, v only, and a corner mix within one face: computed normals.
    let m = load_text("vt.obj", &format!("{text}f 1/1 2/2 3/3\nf 1 3 4\nf 1/1/1 3//3 4/4\n")).unwrap();
    m.validate().unwrap();
    assert_eq!(m.triangle_count(), 3);
    assert_unit_normals(&m);
    assert_eq!(normal_agreement(&m), 1.0);
}

#[test]
fn relative_indices_match_absolute_ones() {
    let verts = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n";
    let abs = load_text("abs.obj", &format!("{verts}f 1/1 2/2 3/3 4/4\n")).unwrap();
    let rel = load_text("rel.obj", &format!("{verts}f -4/-4 -3/-3 -2/-2 -1/-1\n")).unwrap();
    assert_eq!(abs, rel);
    assert_eq!(rel.triangle_count(), 2);
    // Relative to the vertices defined so far, not the file's total.
    let m = load_text(
        "rel2.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 0 0 1\nf -4 -2 -1\n",
    )
    .unwrap();
    assert_eq!(m.triangle_count(), 2);
    let expected = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let tri = |t: usize| -> Vec<[f32; 3]> {
        m.indices[3 * t..3 * t + 3]
            .iter()
            .map(|&i| m.positions[i as usize])
            .collect()
    };
    assert_eq!(tri(0), expected);
    assert_eq!(tri(1), vec![[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
}

#[test]
fn missing_mtl_is_not_fatal() {
    let m = load_text(
        "nomtl.obj",
        "mtllib not-here.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    assert_eq!(m.colors, vec![[0.0; 4]; 3]);
}

#[test]
fn mtl_kd_becomes_vertex_colour() {
    let dir = Scratch::new("mtl");
    dir.write(
        "paints.mtl",
        "# malformed lines must not matter\nNs abc\nKd\n\
         newmtl red\nKa 0 0 0\nKd 1 0 0\nillum 2\n\
         newmtl grey\nKd 0.5\n\
         newmtl loud\nKd 2 -1 0.25\n\
         newmtl spectral\nKd spectral foo.rfl\n",
    );
    let path = dir.write(
        "coloured.obj",
        "mtllib paints.mtl\n\
         v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nv 3 0 0\nv 2 1 0\n\
         v 4 0 0\nv 5 0 0\nv 4 1 0\nv 6 0 0\nv 7 0 0\nv 6 1 0\n\
         o plain\nf 1 2 3\n\
         o red\nusemtl\tred\nf 4 5 6\n\
         o grey\nusemtl grey\nf 7 8 9\n\
         o loud\nusemtl loud\nf 10 11 12\n\
         o spectral\nusemtl spectral\nv 8 0 0\nv 9 0 0\nv 8 1 0\nf -3 -2 -1\n\
         o unknown\nusemtl nosuch\nf 1 3 2\n",
    );
    let m = load_obj(&path).unwrap();
    m.validate().unwrap();
    assert_eq!(m.triangle_count(), 6);
    let colour_of = |x: f32| -> Vec<[f32; 4]> {
        let mut v: Vec<[f32; 4]> = m
            .positions
            .iter()
            .zip(&m.colors)
            .filter(|(p, _)| p[0] == x && p[1] == 0.0)
            .map(|(_, c)| *c)
            .collect();
        v.dedup();
        v
    };
    assert_eq!(colour_of(0.0), vec![[0.0; 4]]); // plain and unknown
    assert_eq!(colour_of(2.0), vec![[1.0, 0.0, 0.0, 1.0]]);
    assert_eq!(colour_of(4.0), vec![[0.5, 0.5, 0.5, 1.0]]);
    assert_eq!(colour_of(6.0), vec![[1.0, 0.0, 0.25, 1.0]]); // clamped
    assert_eq!(colour_of(8.0), vec![[0.0; 4]]); // `Kd spectral` is not a colour
                                                // Colours are per object: the same position can carry different colours.
    assert!(m.colors.iter().any(|c| c[3] == 1.0) && m.colors.iter().any(|c| c[3] == 0.0));
    // The material names the faces use, in the order of first use (a `Kd spectral`
    // material is still a material; `nosuch` is not in the library, so no material).
    assert_eq!(m.materials, ["red", "grey", "loud", "spectral"]);
    let material_of = |x: f32| -> Vec<u32> {
        let mut v: Vec<u32> = (m.positions.iter().zip(&m.material))
            .filter(|(p, _)| p[0] == x && p[1] == 0.0)
            .map(|(_, k)| *k)
            .collect();
        v.dedup();
        v
    };
    assert_eq!(material_of(0.0), vec![crate::NO_MATERIAL]);
    assert_eq!(material_of(2.0), vec![0]);
    assert_eq!(material_of(8.0), vec![3]);
}

#[test]
fn mtllib_with_several_files() {
    let dir = Scratch::new("mtl2");
    dir.write("a.mtl", "newmtl a\nKd 0 1 0\n");
    dir.write("b.mtl", "newmtl b\nKd 0 0 1\n");
    let path = dir.write(
        "two.obj",
        "mtllib a.mtl b.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl b\nf 1 2 3\n",
    );
    let m = load_obj(&path).unwrap();
    assert_eq!(m.colors, vec![[0.0, 0.0, 1.0, 1.0]; 3]);
}

#[test]
fn lenient_with_legal_oddities() {
    // A UTF-8 byte order mark, trailing comments, CRLF, w coordinates, vertex colours, 1D texture
    // coordinates, points and polylines (ignored: tobj would triangulate `l 1 2 3`), short faces,
    // comments without a space, non-UTF-8 bytes.
    let mut bytes =
        b"\xef\xbb\xbfv 0 0 0 2 # weight\r\n#comment\r\nv 0 0 0 2\r\nv 1 0 0 1 0 0\r\nv 0 1 0\r\nv 0 0 1\r\nvt 0.5\r\n"
            .to_vec();
    bytes.extend_from_slice(b"# caf\xe9\r\np 1\r\nl 1 2 3\r\nf 1 2\r\nf -4/1 3/1 4/1 # inline\r\ns off\r\ng\r\n");
    let dir = Scratch::new("odd");
    let path = dir.write("odd.obj", bytes);
    let m = load_obj(&path).unwrap();
    m.validate().unwrap();
    assert_eq!(m.triangle_count(), 1);
    // w is not a divisor for polygons.
    assert_eq!(m.positions, vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
}

#[test]
fn mtllib_paths_never_leave_the_directory() {
    for (name, expected) in [
        ("paints.mtl", Some("paints.mtl")),
        ("sub/paints.mtl", Some("sub/paints.mtl")),
        ("./sub/../paints.mtl", Some("paints.mtl")),
        ("sub\\paints.mtl", Some("sub/paints.mtl")),
        ("../../etc/passwd", Some("passwd")),
        ("sub/../../x.mtl", Some("x.mtl")),
        ("/etc/passwd", Some("passwd")),
        ("C:\\Users\\bob\\model.mtl", Some("model.mtl")),
        ("C:model.mtl", Some("model.mtl")),
        ("..", None),
        ("/", None),
        (".", None),
    ] {
        assert_eq!(mtl_relative_path(name), expected.map(PathBuf::from), "{name}");
    }

    // A library outside the directory is not read, even when it exists and parses; the same
    // file name next to the OBJ is used instead.
    let dir = Scratch::new("escape");
    fs::create_dir_all(dir.0.join("model")).unwrap();
    dir.write("secret.mtl", "newmtl m\nKd 1 0 0\n");
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n";
    let outside = dir.0.join("secret.mtl").display().to_string();
    for lib in ["../secret.mtl", outside.as_str(), "..\\secret.mtl"] {
        let path = dir.write("model/m.obj", format!("mtllib {lib}\n{obj}"));
        let m = load_obj(&path).unwrap();
        assert_eq!(m.colors, vec![[0.0; 4]; 3], "{lib} was read");
    }
    dir.write("model/secret.mtl", "newmtl m\nKd 0 1 0\n");
    for lib in ["../secret.mtl", outside.as_str(), "..\\secret.mtl", "secret.mtl"] {
        let path = dir.write("model/m.obj", format!("mtllib {lib}\n{obj}"));
        let m = load_obj(&path).unwrap();
        assert_eq!(m.colors, vec![[0.0, 1.0, 0.0, 1.0]; 3], "{lib}");
    }
}

#[test]
fn devices_are_refused_and_mtl_devices_are_missing() {
    let e = load_obj(Path::new("/dev/zero")).unwrap_err().to_string();
    assert_eq!(e, "/dev/zero: cannot read: not a regular file");
    // `mtllib /dev/zero` becomes `zero` next to the OBJ; a FIFO or device there is skipped.
    let m = load_text("devzero.obj", "mtllib /dev/zero\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    assert_eq!(m.colors, vec![[0.0; 4]; 3]);
    assert!(read_small_file(Path::new("/dev/zero")).is_none());
}

#[test]
fn repeated_mtllib_is_read_once() {
    use std::cell::Cell;
    let reads = Cell::new(0);
    let mut text = String::new();
    for _ in 0..10_000 {
        text.push_str("mtllib big.mtl\nmtllib ./big.mtl\n");
    }
    text.push_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n");
    let big = format!("newmtl m\nKd 0 0 1\n{}", "# padding\n".repeat(100_000));
    let m = load_obj_from_bytes(Path::new("rep.obj"), text.as_bytes(), &|_| {
        reads.set(reads.get() + 1);
        Some(big.clone().into_bytes())
    })
    .unwrap();
    assert_eq!(reads.get(), 1);
    assert_eq!(m.colors[0], [0.0, 0.0, 1.0, 1.0]);
    // Distinct libraries stop being read once 16 MiB have been.
    let mut text = String::new();
    for i in 0..100 {
        let _ = writeln!(text, "mtllib lib{i}.mtl");
    }
    text.push_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    let reads = Cell::new(0);
    let chunk = vec![b'#'; 4 << 20];
    load_obj_from_bytes(Path::new("many.obj"), text.as_bytes(), &|_| {
        reads.set(reads.get() + 1);
        Some(chunk.clone())
    })
    .unwrap();
    assert_eq!(reads.get(), 5);
}

#[test]
fn lone_cr_line_ends_and_huge_literals() {
    let m = load_text("cr.obj", "v 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 3\r").unwrap();
    assert_eq!(m.triangle_count(), 1);
    let (e, _) = err_text("e39.obj", "v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n");
    assert!(
        e.ends_with("vertex 2 (line 2) has a coordinate beyond ±1e18 (1e39, 0, 0): too large to frame and render"),
        "{e}"
    );
}

#[test]
fn from_bytes_matches_the_file_loader() {
    let dir = Scratch::new("bytes");
    dir.write("p.mtl", "newmtl red\nKd 1 0 0\n");
    let text = "\u{feff}mtllib p.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n";
    let path = dir.write("b.obj", text);
    let from_file = load_obj(&path).unwrap();
    let from_bytes = load_obj_from_bytes(Path::new("b.obj"), text.as_bytes(), &|name| {
        assert_eq!(name, Path::new("p.mtl"));
        Some(b"newmtl red\nKd 1 0 0\n".to_vec())
    })
    .unwrap();
    assert_eq!(from_file, from_bytes);
    assert_eq!(from_bytes.colors[0], [1.0, 0.0, 0.0, 1.0]);
    let e = load_obj_from_bytes(Path::new("mem.obj"), b"", &|_| None).unwrap_err();
    assert_eq!(e.to_string(), "mem.obj: file is empty");
}

// ---------------------------------------------------------------- errors

#[test]
fn out_of_range_index_names_face_line_and_counts() {
    let (e, p) = err_text("oor.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n");
    assert_eq!(
        e,
        format!("{p}: face 2 (line 5) references vertex 9 but the file has 3 vertices")
    );
    let (e, p) = err_text("oor-rel.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0\n");
    assert_eq!(
        e,
        format!("{p}: face 1 (line 3) references vertex -3 (relative) but only 2 vertices precede it")
    );
    let (e, _) = err_text("oor-vn.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//2\n");
    assert!(
        e.ends_with("face 1 (line 5) references normal 2 but the file has 1 normal"),
        "{e}"
    );
    let (e, _) = err_text("oor-vt.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/-2 3/1\n");
    assert!(e.contains("references texture coordinate -2 (relative)"), "{e}");
    // Huge indices must not overflow anything.
    let (e, _) = err_text(
        "huge.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/-9223372036854775808 2/1 3/1\n",
    );
    assert!(e.contains("texture coordinate -9223372036854775808"), "{e}");
    let (e, _) = err_text("huge2.obj", "v 0 0 0\nf 1 1 99999999999999999999999\n");
    assert!(
        e.contains("line 2: a face index is not an integer: `f 1 1 99999999999999999999999`"),
        "{e}"
    );
    let (e, _) = err_text("zero.obj", "v 0 0 0\nf 1 1 0\n");
    assert!(e.contains("line 2: face index 0"), "{e}");
}

#[test]
fn empty_and_faceless_files() {
    let (e, p) = err_text("empty.obj", "");
    assert_eq!(e, format!("{p}: file is empty"));
    let (e, p) = err_text("blank.obj", " \n\n\t\n");
    assert_eq!(e, format!("{p}: file is empty"));
    let (e, p) = err_text("comments.obj", "# nothing here\nv 0 0 0\nv 1 1 1\n");
    assert_eq!(e, format!("{p}: no faces"));
    let (e, p) = err_text("lines.obj", "v 0 0 0\nv 1 1 1\nl 1 2\nf 1 2\n");
    assert_eq!(e, format!("{p}: no faces"));
}

#[test]
fn non_finite_coordinates_are_errors() {
    let (e, p) = err_text("nan.obj", "v 0 0 0\nv NaN 0 0\nv 0 1 0\nf 1 2 3\n");
    assert_eq!(
        e,
        format!("{p}: vertex 2 (line 2) has a non-finite coordinate (NaN, 0, 0)")
    );
    let (e, _) = err_text("inf.obj", "v 0 0 0\nv 1 0 0\n\nv 0 1e39 -inf\nf 1 2 3\n");
    assert!(
        e.ends_with("vertex 3 (line 4) has a non-finite coordinate (0, inf, -inf)"),
        "{e}"
    );
}

#[test]
fn coordinates_beyond_the_limit_are_errors() {
    let (e, p) = err_text("big.obj", "v 0 0 0\nv 1e38 0 0\nv 0 1 0\nf 1 2 3\n");
    assert_eq!(
        e,
        format!(
            "{p}: vertex 2 (line 2) has a coordinate beyond ±1e18 (1e38, 0, 0): too large to \
             frame and render"
        )
    );
    let (e, _) = err_text("big2.obj", "v 0 0 -1.5e18\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    assert!(e.contains("vertex 1 (line 1) has a coordinate beyond ±1e18"), "{e}");
    // At the limit: loads, and frames to finite matrices.
    let m = load_text(
        "limit.obj",
        "v -1e18 -1e18 -1e18\nv 1e18 -1e18 -1e18\nv 0 1e18 1e18\nf 1 2 3\n",
    )
    .unwrap();
    m.validate().unwrap();
    let cam = crate::framed_camera(&m, 4.0 / 3.0);
    assert!(cam.view_proj(4.0 / 3.0).is_finite(), "{cam:?}");
}

#[test]
fn all_zero_area_triangles_are_an_error_some_are_fine() {
    let (e, p) = err_text("same.obj", "v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\n");
    assert_eq!(
        e,
        format!("{p}: the only triangle has zero area (all vertices coincide or are collinear): nothing to draw")
    );
    let (e, _) = err_text("line.obj", "v 0 0 0\nv 1 1 1\nv 2 2 2\nf 1 2 3 3\nf 3 2 1\n");
    assert!(e.contains(": all 3 triangles have zero area"), "{e}");
    // One real triangle among degenerate ones: loads, with finite unit normals everywhere.
    let m = load_text(
        "mixed.obj",
        "v 0 0 0\nv 1 1 1\nv 2 2 2\nv 0 1 0\nf 1 2 3\nf 1 1 1\nf 1 2 4\n",
    )
    .unwrap();
    m.validate().unwrap();
    assert_eq!(m.triangle_count(), 3);
    // Tiny but nonzero (the area underflows f32, not f64): loads.
    load_text("tiny.obj", "v 0 0 0\nv 1e-30 0 0\nv 0 1e-30 0\nf 1 2 3\n").unwrap();
}

#[test]
fn syntax_errors_name_the_line() {
    let (e, p) = err_text("short.obj", "v 0 0 0\nv 1 0\nf 1 2 3\n");
    assert_eq!(
        e,
        format!("{p}: line 2: a vertex needs three numeric coordinates: `v 1 0`")
    );
    let (e, _) = err_text("vn.obj", "v 0 0 0\nvn 0 x 1\nf 1 1 1\n");
    assert!(e.contains("line 2: a normal needs three numeric components"), "{e}");
    let (e, _) = err_text("slash.obj", "v 0 0 0\nf 1/1/1/1 1 1\n");
    assert!(e.contains("line 2: a face corner has more than three indices"), "{e}");
    let (e, _) = err_text("novert.obj", "v 0 0 0\nf /1 1 1\n");
    assert!(e.contains("line 2: a face corner lacks its vertex index"), "{e}");
}

#[test]
fn unreadable_files() {
    let dir = Scratch::new("unreadable");
    let missing = dir.0.join("missing.obj");
    let e = load_obj(&missing).unwrap_err().to_string();
    assert_eq!(
        e,
        format!("{}: cannot read: No such file or directory", missing.display())
    );
    let e = load_obj(&dir.0).unwrap_err().to_string();
    assert!(e.starts_with(&format!("{}: cannot read: ", dir.0.display())), "{e}");
}

#[test]
fn io_reason_strips_os_error_code() {
    let e = std::io::Error::from_raw_os_error(2);
    assert_eq!(io_reason(&e), "No such file or directory");
    let e = std::io::Error::other("custom");
    assert_eq!(io_reason(&e), "custom");
}

// ---------------------------------------------------------------- never panics

mod fuzz {
    use super::*;
    use proptest::prelude::*;

    fn line() -> impl Strategy<Value = String> {
        let num = prop_oneof![
            Just("0".to_string()),
            Just("1".to_string()),
            Just("-1".to_string()),
            Just("nan".to_string()),
            Just("1e40".to_string()),
            Just("x".to_string()),
            (-5i64..6).prop_map(|i| i.to_string()),
            any::<i64>().prop_map(|i| i.to_string()),
            (-2.0f32..2.0).prop_map(|f| f.to_string()),
        ];
        let corner = prop_oneof![
            num.clone(),
            (num.clone(), num.clone()).prop_map(|(a, b)| format!("{a}/{b}")),
            (num.clone(), num.clone()).prop_map(|(a, b)| format!("{a}//{b}")),
            (num.clone(), num.clone(), num.clone()).prop_map(|(a, b, c)| format!("{a}/{b}/{c}")),
            Just("/".to_string()),
            Just("1/2/3/4".to_string()),
        ];
        let kw = prop_oneof![
            Just("v"),
            Just("v"),
            Just("vt"),
            Just("vn"),
            Just("f"),
            Just("f"),
            Just("f"),
            Just("l"),
            Just("p"),
            Just("o"),
            Just("g"),
            Just("usemtl"),
            Just("mtllib"),
            Just("s"),
            Just("#"),
            Just(""),
        ];
        (kw, prop::collection::vec(corner, 0..7), any::<bool>()).prop_map(|(k, words, tab)| {
            let sep = if tab { "\t" } else { " " };
            format!("{k}{sep}{}", words.join(sep))
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

        #[test]
        fn parse_obj_never_panics_and_results_are_valid(
            lines in prop::collection::vec(line(), 0..24),
            mtl in prop::collection::vec("[A-Za-z ]{0,8}|Kd( -?[0-9.]{1,4}){0,4}|newmtl [a-z ]{0,4}", 0..6),
        ) {
            let text = lines.join("\n");
            let mtl_text = mtl.join("\n");
            let loader = |_: &Path| Some(mtl_text.clone());
            let no_image = |_: &Path| Err::<Vec<u8>, String>("none".into());
            if let Ok(m) = parse_obj(Path::new("fuzz.obj"), &text, &loader, &no_image) {
                prop_assert!(m.validate().is_ok(), "{:?}", m.validate());
                prop_assert!(m.triangle_count() > 0);
            }
        }
    }
}

/// A 2×1 PNG: texel 0 red, texel 1 green.
fn two_texel_png() -> Vec<u8> {
    let img = image::RgbaImage::from_fn(2, 1, |x, _| {
        image::Rgba(if x == 0 { [255, 0, 0, 255] } else { [0, 255, 0, 255] })
    });
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    png
}

const TEXTURED_QUAD: &str = "mtllib m.mtl\nusemtl wood\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\
vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n";

/// An MTL `map_Kd` is the paint texture of its material's faces, sampled at their `vt` (v
/// flipped: OBJ's v runs up the image), repeat and bilinear; `Kd` multiplies it (1 when the
/// material has none). An image that cannot be read or decoded, or faces without `vt`, leave
/// the texture out with a note, and the `Kd` paints.
#[test]
fn map_kd_is_the_paint_texture() {
    let png = two_texel_png();
    let files = |mtl: &'static str| {
        let png = png.clone();
        move |name: &Path| match name.to_str() {
            Some("m.mtl") => Some(mtl.as_bytes().to_vec()),
            Some("grain.png") => Some(png.clone()),
            _ => None,
        }
    };
    let m = load_obj_from_bytes(
        Path::new("t.obj"),
        TEXTURED_QUAD.as_bytes(),
        &files("newmtl wood\nKd 0.5 0.5 0.5\nmap_Kd grain.png\n"),
    )
    .unwrap();
    m.validate().unwrap();
    assert!(m.notes.is_empty(), "{:?}", m.notes);
    assert_eq!(m.textures.len(), 1);
    assert_eq!((m.textures[0].width, m.textures[0].height), (2, 1));
    assert_eq!(m.textures[0].texels[1], [0, 255, 0, 255]);
    assert_eq!(
        (m.textures[0].wrap, m.textures[0].filter),
        ([Wrap::Repeat; 2], Filter::Linear)
    );
    assert_eq!(m.texture, vec![0; m.positions.len()]);
    let at = |p: [f32; 3]| m.positions.iter().position(|q| *q == p).unwrap();
    assert_eq!(m.uvs[at([1.0, 1.0, 0.0])], [1.0, 0.0], "v flipped");
    assert_eq!(m.uvs[at([0.0, 0.0, 0.0])], [0.0, 1.0]);
    assert_eq!(m.colors[0], [0.5, 0.5, 0.5, 1.0], "Kd multiplies the texture");
    // No Kd: the texture's own colours.
    let m = load_obj_from_bytes(
        Path::new("t.obj"),
        TEXTURED_QUAD.as_bytes(),
        &files("newmtl wood\nmap_Kd grain.png\n"),
    )
    .unwrap();
    assert_eq!(m.colors[0], [1.0; 4]);
    // A missing image: a note, the Kd paints.
    let m = load_obj_from_bytes(
        Path::new("t.obj"),
        TEXTURED_QUAD.as_bytes(),
        &files("newmtl wood\nKd 0.5 0.5 0.5\nmap_Kd gone.png\n"),
    )
    .unwrap();
    assert!(m.textures.is_empty() && m.uvs.is_empty() && m.texture.is_empty());
    assert_eq!(
        m.notes,
        [r#"material "wood": its map_Kd "gone.png" cannot be read: cannot be read (its Kd paints)"#]
    );
    // Faces without vt.
    let bare = TEXTURED_QUAD
        .replace("/1", "")
        .replace("/2", "")
        .replace("/3", "")
        .replace("/4", "");
    let m = load_obj_from_bytes(
        Path::new("t.obj"),
        bare.as_bytes(),
        &files("newmtl wood\nKd 0.5 0.5 0.5\nmap_Kd grain.png\n"),
    )
    .unwrap();
    assert!(m.texture.is_empty(), "{:?}", m.texture);
    assert!(
        m.notes[0].contains("its map_Kd needs texture coordinates (vt)"),
        "{:?}",
        m.notes
    );
}
