//! Wavefront OBJ (+ MTL) loading on top of `tobj`.
//!
//! `tobj` does the parsing proper. In front of it sits one validating pass over the text that
//! (a) reports every problem with the file name, line and values (tobj's errors carry neither),
//! (b) guarantees that no input can make tobj panic (it does arithmetic on unchecked face
//! indices, which overflows in debug builds, and unwraps short `Kd` lines in MTL files), and
//! (c) normalises a few legal-but-unsupported constructs (`l`/`p` elements, which tobj would turn
//! into triangles when triangulating; `v x y z w` and `v x y z r g b`; one-component `vt`;
//! tab-separated `usemtl`/`mtllib`).

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use glam::{DVec3, Vec3};

use std::collections::HashMap;

use crate::mesh::{normalized, smooth_normals, Filter, Wrap, NO_TEXTURE};
use crate::{Mesh, SceneError};

/// Largest magnitude a vertex coordinate may have: `1e18`.
///
/// Cameras, matrices and the GPU pipeline work in `f32`; up to this bound every distance and
/// squared distance the framing and rendering compute stays finite with a wide margin (a model
/// `2e18` across is framed from about `1e19` away). Beyond it an OBJ is reported as an error
/// rather than rendered as a blank page. Real models are many orders of magnitude smaller.
pub const MAX_COORDINATE: f64 = 1e18;

/// Largest MTL file read: 16 MiB, and the most read for one OBJ, all libraries together. Larger
/// (or non-regular) files count as missing, and so does every library once the total is
/// reached; a library named twice is read once.
const MAX_MTL_BYTES: u64 = 16 << 20;

/// Loads a Wavefront OBJ file into a single [`Mesh`].
///
/// * Quads and n-gons are triangulated (as fans), all objects/groups are merged, points and
///   polylines (`p`, `l`) are ignored, relative (negative) indices work.
/// * Colours: an object whose `usemtl` material has a `Kd` in a readable `mtllib` gets that
///   colour (clamped to `[0, 1]`, alpha 1) on all its vertices; everything else gets alpha 0
///   ("use the paint colour"). A missing or unreadable MTL file is not an error.
/// * Materials: the names of the MTL materials the objects use ([`Mesh::materials`], in the
///   order of first use) and each vertex's ([`Mesh::material`]), for the per-material art
///   direction of presets.
/// * `mtllib` paths never leave the OBJ's directory: a relative path that stays inside it (or in
///   a subdirectory) is used as written; an absolute path, a Windows path, or one that climbs
///   out with `..` is reduced to its file name and looked for next to the OBJ. Only regular
///   files of at most 16 MiB are read. So `mtllib ../../etc/passwd` looks for `passwd` beside
///   the OBJ, and, not finding it, loads the model uncoloured.
/// * Normals: the file's `vn` where present, finite and nonzero (renormalised); otherwise smooth
///   area-weighted normals computed from the triangles (vertices at identical positions are
///   welded for this, so texture seams do not show).
///
/// Never panics, whatever the file holds.
///
/// # Errors
/// [`SceneError`] naming `path` and the problem: unreadable file (or a device), empty file, no
/// faces, every triangle of zero area, a face index out of range, a non-finite vertex coordinate
/// or one beyond [`MAX_COORDINATE`], or an unparsable line (with its number).
pub fn load_obj(path: &Path) -> Result<Mesh, SceneError> {
    let bytes = read_obj_file(path).map_err(|e| SceneError::Read {
        file: path.to_path_buf(),
        reason: io_reason(&e),
    })?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let text = obj_text(&bytes);
    let mtl_text = |name: &Path| read_mtl(&dir, name).map(|b| String::from_utf8_lossy(&b).into_owned());
    // A `map_Kd` image: beside the OBJ, by the library path policy, at most 1 GiB.
    let image = |name: &Path| {
        let rel = mtl_relative_path(&name.to_string_lossy()).ok_or("is not a usable path")?;
        crate::gltf_scene::read_limited(&dir.join(rel))
    };
    parse_obj(path, &text, &mtl_text, &image)
}

/// Loads OBJ text held in memory, exactly as [`load_obj`] loads a file: `file` is used only in
/// messages, and `mtl` resolves the name written after `mtllib`, and after a library's
/// `map_Kd` (as written, before any path checks), to the file's bytes, `None` when it is
/// unavailable.
///
/// Never panics, whatever the bytes are (this is the fuzzing entry point).
///
/// # Errors
/// As [`load_obj`], except that nothing is read from disk.
pub fn load_obj_from_bytes(
    file: &Path,
    bytes: &[u8],
    mtl: &dyn Fn(&Path) -> Option<Vec<u8>>,
) -> Result<Mesh, SceneError> {
    let text = obj_text(bytes);
    let mtl_text = |name: &Path| mtl(name).map(|b| String::from_utf8_lossy(&b).into_owned());
    let image = |name: &Path| mtl(name).ok_or_else(|| "cannot be read".to_string());
    parse_obj(file, &text, &mtl_text, &image)
}

/// OBJ bytes as text: lossy UTF-8, line ends made LF, a byte-order mark dropped.
fn obj_text(bytes: &[u8]) -> String {
    let text = String::from_utf8_lossy(bytes);
    // Classic Mac OS line ends (a lone CR): `str::lines` only splits at LF.
    let text = if text.contains('\r') {
        std::borrow::Cow::Owned(text.replace("\r\n", "\n").replace('\r', "\n"))
    } else {
        text
    };
    text.strip_prefix('\u{feff}').unwrap_or(&text).to_string()
}

/// Reads the OBJ file, refusing devices (`/dev/zero` would never end). Pipes are read.
fn read_obj_file(path: &Path) -> std::io::Result<Vec<u8>> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if let Ok(meta) = fs::metadata(path) {
            let t = meta.file_type();
            if t.is_char_device() || t.is_block_device() || t.is_socket() {
                return Err(std::io::Error::other("not a regular file"));
            }
        }
    }
    fs::read(path)
}

/// `io::Error`'s message without the " (os error 2)" suffix (for the one-line errors of
/// every scene loader).
pub(crate) fn io_reason(e: &std::io::Error) -> String {
    let s = e.to_string();
    match s.rfind(" (os error ") {
        Some(i) if s.ends_with(')') => s[..i].to_string(),
        _ => s,
    }
}

/// Where `mtllib NAME` is looked for, relative to the OBJ's directory (see [`load_obj`]): `NAME`
/// itself when it is relative and stays inside the directory, else just its file name. `/` and
/// `\` both separate components. `None` when nothing usable is left (`mtllib ..`).
pub(crate) fn mtl_relative_path(name: &str) -> Option<PathBuf> {
    let absolute = name.starts_with(['/', '\\'])
        || name.as_bytes().get(1) == Some(&b':') // `C:\...`
        || Path::new(name).has_root();
    let mut kept: Vec<&str> = Vec::new();
    let mut escapes = absolute;
    for part in name.split(['/', '\\']) {
        match part {
            "" | "." => {}
            ".." => {
                if kept.pop().is_none() {
                    escapes = true;
                }
            }
            p => kept.push(p),
        }
    }
    if escapes {
        let file_name = name.split(['/', '\\']).rev().find(|p| !matches!(*p, "" | "." | ".."))?;
        // A drive-relative `C:name` keeps only `name`.
        let file_name = file_name.rsplit(':').next().unwrap_or(file_name);
        return (!file_name.is_empty()).then(|| PathBuf::from(file_name));
    }
    (!kept.is_empty()).then(|| kept.iter().collect())
}

/// Reads a regular file of at most [`MAX_MTL_BYTES`]; anything else is `None`.
fn read_small_file(path: &Path) -> Option<Vec<u8>> {
    use std::io::Read as _;
    let meta = fs::metadata(path).ok()?;
    if !meta.is_file() || meta.len() > MAX_MTL_BYTES {
        return None;
    }
    let mut bytes = Vec::new();
    fs::File::open(path)
        .ok()?
        .take(MAX_MTL_BYTES + 1)
        .read_to_end(&mut bytes)
        .ok()?;
    (bytes.len() as u64 <= MAX_MTL_BYTES).then_some(bytes)
}

/// Reads the MTL library `name` (as written after `mtllib`) inside `dir`, following the path
/// policy of [`mtl_relative_path`]. If that fails and the name contains spaces, it is taken as a
/// list of libraries (`mtllib a.mtl b.mtl`).
fn read_mtl(dir: &Path, name: &Path) -> Option<Vec<u8>> {
    let read = |p: &str| read_small_file(&dir.join(mtl_relative_path(p)?));
    let name = name.to_string_lossy();
    if let Some(bytes) = read(&name) {
        return Some(bytes);
    }
    let parts: Vec<Vec<u8>> = name.split_whitespace().filter_map(read).collect();
    (!parts.is_empty()).then(|| parts.join(&b'\n'))
}

/// Converts tobj's (private) float type: f32, or f64 if some crate enables its `use_f64` feature.
fn f<T: Into<f64>>(x: T) -> f32 {
    x.into() as f32
}

/// Decodes the `map_Kd` image `map` of the material `name` (read through `image`) into
/// `mesh.textures` (repeat, bilinear): its index there, or `None` with a note on `mesh` when
/// it cannot be read or decoded (the material then paints with its `Kd`).
fn material_texture(
    mesh: &mut Mesh,
    name: &str,
    map: &str,
    image: &dyn Fn(&Path) -> Result<Vec<u8>, String>,
) -> Option<u32> {
    let decoded = image(Path::new(map))
        .map_err(|e| format!("cannot be read: {e}"))
        .and_then(|bytes| crate::gltf_scene::decode_image(&bytes, [Wrap::Repeat; 2], Filter::Linear));
    match decoded {
        Ok(t) => {
            mesh.textures.push(t);
            Some(mesh.textures.len() as u32 - 1)
        }
        Err(e) => {
            mesh.notes
                .push(format!("material {name:?}: its map_Kd {map:?} {e} (its Kd paints)"));
            None
        }
    }
}

/// Parses OBJ text. `file` is only used in messages, `mtl` resolves `mtllib` names to their
/// text (`None`: unavailable) and `image` a material's `map_Kd` to its bytes (an error
/// reason when it cannot: the material then paints with its `Kd`, and a note says so).
pub(crate) fn parse_obj(
    file: &Path,
    text: &str,
    mtl: &dyn Fn(&Path) -> Option<String>,
    image: &dyn Fn(&Path) -> Result<Vec<u8>, String>,
) -> Result<Mesh, SceneError> {
    if text.trim().is_empty() {
        return Err(SceneError::Empty {
            file: file.to_path_buf(),
        });
    }
    let prepared = prepare(file, text)?;
    // `..Default::default()`: tobj's `merging`/`reordering` features add fields.
    #[allow(clippy::needless_update)]
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    // Each library is read once, and all of them together at most MAX_MTL_BYTES: a small OBJ
    // repeating `mtllib big.mtl` must not make us parse gigabytes.
    let libraries = std::cell::RefCell::new((std::collections::HashSet::<PathBuf>::new(), 0usize));
    let load_mtl = |name: &Path| {
        let key = mtl_relative_path(&name.to_string_lossy()).unwrap_or_else(|| name.to_path_buf());
        let mut libs = libraries.borrow_mut();
        if libs.1 > MAX_MTL_BYTES as usize || !libs.0.insert(key) {
            return Err(tobj::LoadError::OpenFileFailed);
        }
        match mtl(name) {
            Some(t) => {
                libs.1 += t.len();
                tobj::load_mtl_buf(&mut sanitize_mtl(&t).as_bytes())
            }
            None => Err(tobj::LoadError::OpenFileFailed),
        }
    };
    let (models, materials) =
        tobj::load_obj_buf(&mut prepared.as_bytes(), &options, load_mtl).map_err(|e| SceneError::Malformed {
            file: file.to_path_buf(),
            problem: match e {
                tobj::LoadError::FaceVertexOutOfBounds
                | tobj::LoadError::FaceTexCoordOutOfBounds
                | tobj::LoadError::FaceNormalOutOfBounds => format!(
                    "{e}: a face refers forward to an element defined after the end of its group \
                     (not supported)"
                ),
                _ => e.to_string(),
            },
        })?;
    let materials = materials.unwrap_or_default();

    let total: usize = models.iter().map(|m| m.mesh.positions.len() / 3).sum();
    if total > u32::MAX as usize {
        return Err(SceneError::Malformed {
            file: file.to_path_buf(),
            problem: format!("{total} vertices do not fit 32-bit indices"),
        });
    }
    let mut mesh = Mesh {
        positions: Vec::with_capacity(total),
        normals: Vec::with_capacity(total),
        colors: Vec::with_capacity(total),
        indices: Vec::new(),
        materials: Vec::new(),
        material: Vec::with_capacity(total),
        ..Mesh::default()
    };
    let mut needs_normal = Vec::with_capacity(total);
    // Each material's `map_Kd`, decoded once: its index in `mesh.textures`, or none.
    let mut textures: HashMap<String, Option<u32>> = HashMap::new();
    for model in &models {
        let m = &model.mesh;
        let n = m.positions.len() / 3;
        let base = mesh.positions.len() as u32;
        let material = m.material_id.and_then(|id| materials.get(id));
        let material_index = material.map_or(crate::mesh::NO_MATERIAL, |mat| {
            match mesh.materials.iter().position(|n| *n == mat.name) {
                Some(i) => i as u32,
                None => {
                    mesh.materials.push(mat.name.clone());
                    mesh.materials.len() as u32 - 1
                }
            }
        });
        let colour = material
            .and_then(|mat| mat.diffuse)
            .map(|kd| kd.map(f))
            .filter(|kd| kd.iter().all(|c| c.is_finite()))
            .map_or([0.0; 4], |[r, g, b]| {
                [r.clamp(0.0, 1.0), g.clamp(0.0, 1.0), b.clamp(0.0, 1.0), 1.0]
            });
        let mut texture = material
            .and_then(|mat| {
                let map = mat.diffuse_texture.as_deref()?.trim();
                (!map.is_empty()).then_some((mat, map))
            })
            .and_then(|(mat, map)| {
                *textures
                    .entry(mat.name.clone())
                    .or_insert_with(|| material_texture(&mut mesh, &mat.name, map, image))
            });
        let has_uvs = m.texcoords.len() / 2 == n;
        if let (Some(_), false, Some(mat)) = (texture, has_uvs, material) {
            mesh.notes.push(format!(
                "material {:?}: its map_Kd needs texture coordinates (vt), which an object using it lacks (its Kd paints that one)",
                mat.name
            ));
            texture = None;
        }
        // A textured material without `Kd` paints the texture's own colours (Kd 1).
        let colour = if texture.is_some() && colour[3] == 0.0 {
            [1.0; 4]
        } else {
            colour
        };
        let has_normals = m.normals.len() == m.positions.len();
        for v in 0..n {
            // OBJ's v runs up the image, a paint texture's rows down.
            mesh.uvs.push(match texture {
                Some(_) => {
                    let (u, w) = (f(m.texcoords[2 * v]), f(m.texcoords[2 * v + 1]));
                    if u.is_finite() && w.is_finite() {
                        [u, 1.0 - w]
                    } else {
                        [0.0; 2]
                    }
                }
                None => [0.0; 2],
            });
            mesh.texture.push(texture.unwrap_or(NO_TEXTURE));
            mesh.positions.push([
                f(m.positions[3 * v]),
                f(m.positions[3 * v + 1]),
                f(m.positions[3 * v + 2]),
            ]);
            let normal = if has_normals {
                normalized(DVec3::new(
                    f(m.normals[3 * v]).into(),
                    f(m.normals[3 * v + 1]).into(),
                    f(m.normals[3 * v + 2]).into(),
                ))
            } else {
                None
            };
            needs_normal.push(normal.is_none());
            mesh.normals.push(normal.unwrap_or([0.0, 1.0, 0.0]));
            mesh.colors.push(colour);
            mesh.material.push(material_index);
        }
        // Drop any incomplete trailing triangle (cannot happen with `triangulate`, but cheap).
        let whole = m.indices.len() / 3 * 3;
        mesh.indices
            .extend(m.indices[..whole].iter().map(|&i| i.saturating_add(base)));
    }
    if mesh.materials.is_empty() {
        mesh.material.clear();
    }
    if mesh.texture.iter().all(|&t| t == NO_TEXTURE) {
        mesh.textures.clear();
        mesh.uvs.clear();
        mesh.texture.clear();
    }
    if mesh.indices.is_empty() {
        return Err(SceneError::NoFaces {
            file: file.to_path_buf(),
        });
    }
    // Indices from tobj are in range by construction; positions were checked in `prepare`.
    // Check anyway rather than hand the renderer something out of range.
    if let Some(&bad) = mesh.indices.iter().find(|&&i| i as usize >= total) {
        return Err(SceneError::Malformed {
            file: file.to_path_buf(),
            problem: format!("internal: index {bad} out of range for {total} vertices"),
        });
    }
    if !mesh.indices.chunks_exact(3).any(|t| {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| Vec3::from_array(mesh.positions[i as usize]).as_dvec3());
        (b - a).cross(c - a) != DVec3::ZERO
    }) {
        return Err(SceneError::AllDegenerate {
            file: file.to_path_buf(),
            triangles: mesh.triangle_count(),
        });
    }
    if needs_normal.iter().any(|&b| b) {
        let computed = smooth_normals(&mesh.positions, &mesh.indices);
        for ((n, c), need) in mesh.normals.iter_mut().zip(computed).zip(needs_normal) {
            if need {
                *n = c;
            }
        }
    }
    Ok(mesh)
}

/// The first whitespace-separated word of a line, and the rest after it (untrimmed).
fn keyword(line: &str) -> (&str, &str) {
    let t = line.trim_start();
    match t.find(char::is_whitespace) {
        Some(i) => (&t[..i], &t[i..]),
        None => (t, ""),
    }
}

/// A line for an error message: trimmed, at most 80 characters.
fn excerpt(line: &str) -> String {
    let t = line.trim();
    match t.char_indices().nth(80) {
        Some((i, _)) => format!("{}...", &t[..i]),
        None => t.to_string(),
    }
}

const KINDS: [&str; 3] = ["vertex", "texture coordinate", "normal"];

/// Validates the whole file and returns the text tobj should parse (same line count).
fn prepare(file: &Path, text: &str) -> Result<String, SceneError> {
    let parse_err = |line: usize, text: &str, problem: &str| SceneError::Parse {
        file: file.to_path_buf(),
        line,
        problem: problem.to_string(),
        text: excerpt(text),
    };

    // Pass 1: how many of each element the file defines (absolute indices may refer forward).
    let mut totals = [0usize; 3];
    for line in text.lines() {
        match keyword(line).0 {
            "v" => totals[0] += 1,
            "vt" => totals[1] += 1,
            "vn" => totals[2] += 1,
            _ => {}
        }
    }

    // Pass 2: validate and normalise.
    let mut out = String::with_capacity(text.len() + 64);
    let mut seen = [0usize; 3];
    let mut faces = 0usize;
    let mut has_face = false;
    for (i, line) in text.lines().enumerate() {
        let ln = i + 1;
        let (kw, rest) = keyword(line);
        // Trailing `# comments` on data lines (some exporters write them; tobj would choke).
        let (line, rest) = match (kw, rest.find('#')) {
            ("v" | "vt" | "vn" | "f", Some(h)) => (&line[..line.len() - rest.len() + h], &rest[..h]),
            _ => (line, rest),
        };
        match kw {
            "v" => {
                seen[0] += 1;
                let mut words = rest.split_whitespace();
                // Parsed in f64 to tell `1e39` (too large) from `inf` (not a number).
                let mut wide = [0f64; 3];
                for x in &mut wide {
                    *x = words
                        .next()
                        .and_then(|w| w.parse().ok())
                        .ok_or_else(|| parse_err(ln, line, "a vertex needs three numeric coordinates"))?;
                }
                let c = wide.map(|x| x as f32);
                if !wide.iter().all(|x| x.is_finite()) {
                    return Err(SceneError::NonFinite {
                        file: file.to_path_buf(),
                        vertex: seen[0],
                        line: ln,
                        position: c,
                    });
                }
                if wide.iter().any(|x| x.abs() > MAX_COORDINATE) {
                    return Err(SceneError::CoordinateTooLarge {
                        file: file.to_path_buf(),
                        vertex: seen[0],
                        line: ln,
                        position: wide,
                        limit: MAX_COORDINATE,
                    });
                }
                if words.next().is_some() {
                    // Drop the weight / vertex colour: tobj would divide by w (a rational-curve
                    // weight, meaningless for polygons) or fail on partial colours.
                    let _ = write!(out, "v {} {} {}", c[0], c[1], c[2]);
                } else {
                    out.push_str(line);
                }
            }
            "vt" => {
                seen[1] += 1;
                let mut uv = [0f32; 2];
                for (w, x) in rest.split_whitespace().take(2).zip(&mut uv) {
                    *x = w
                        .parse()
                        .map_err(|_| parse_err(ln, line, "a texture coordinate must be numeric"))?;
                }
                let _ = write!(out, "vt {} {}", uv[0], uv[1]);
            }
            "vn" => {
                seen[2] += 1;
                let mut words = rest.split_whitespace();
                for _ in 0..3 {
                    words
                        .next()
                        .and_then(|w| w.parse::<f32>().ok())
                        .ok_or_else(|| parse_err(ln, line, "a normal needs three numeric components"))?;
                }
                out.push_str(line);
            }
            "f" => {
                faces += 1;
                let corners = rest.split_whitespace().count();
                if corners >= 3 {
                    for corner in rest.split_whitespace() {
                        check_corner(corner, &seen, &totals).map_err(|p| match p {
                            CornerProblem::Syntax(msg) => parse_err(ln, line, msg),
                            CornerProblem::Absolute { kind, index } => SceneError::IndexOutOfRange {
                                file: file.to_path_buf(),
                                face: faces,
                                line: ln,
                                what: KINDS[kind],
                                index,
                                count: totals[kind],
                            },
                            CornerProblem::Relative { kind, index } => SceneError::RelativeIndexOutOfRange {
                                file: file.to_path_buf(),
                                face: faces,
                                line: ln,
                                what: KINDS[kind],
                                index,
                                count: seen[kind],
                            },
                        })?;
                    }
                    has_face = true;
                    out.push_str(line);
                }
                // Faces with fewer than three corners are dropped (they have no area).
            }
            // Points and polylines are not surfaces; tobj would triangulate `l a b c`.
            "p" | "l" => {}
            "usemtl" | "mtllib" => {
                // tobj splits these at the first *space* only and fails on an empty name.
                let name = rest.trim();
                if !name.is_empty() {
                    out.push_str(kw);
                    out.push(' ');
                    out.push_str(name);
                }
            }
            _ => out.push_str(line),
        }
        out.push('\n');
    }
    if !has_face {
        return Err(SceneError::NoFaces {
            file: file.to_path_buf(),
        });
    }
    Ok(out)
}

enum CornerProblem {
    Syntax(&'static str),
    Absolute { kind: usize, index: i64 },
    Relative { kind: usize, index: i64 },
}

/// Checks one face corner `v`, `v/vt`, `v//vn` or `v/vt/vn` against the element counts:
/// `seen` (defined so far, for relative indices) and `totals` (in the whole file).
fn check_corner(corner: &str, seen: &[usize; 3], totals: &[usize; 3]) -> Result<(), CornerProblem> {
    for (kind, part) in corner.split('/').enumerate() {
        if kind >= 3 {
            return Err(CornerProblem::Syntax(
                "a face corner has more than three indices (v/vt/vn)",
            ));
        }
        if part.is_empty() {
            if kind == 0 {
                return Err(CornerProblem::Syntax("a face corner lacks its vertex index"));
            }
            continue;
        }
        let index: i64 = part
            .parse()
            .map_err(|_| CornerProblem::Syntax("a face index is not an integer"))?;
        // tobj ignores texture/normal indices when the file has none of that element.
        if kind > 0 && totals[kind] == 0 {
            continue;
        }
        if index == 0 {
            return Err(CornerProblem::Syntax("face index 0 (OBJ indices start at 1)"));
        }
        if index > 0 {
            if index.unsigned_abs() > totals[kind] as u64 {
                return Err(CornerProblem::Absolute { kind, index });
            }
        } else if index.unsigned_abs() > seen[kind] as u64 {
            return Err(CornerProblem::Relative { kind, index });
        }
    }
    Ok(())
}

/// Keeps only what we use from an MTL file (material names, `Kd` and `map_Kd`), in a form tobj
/// cannot fail or panic on: `Kd r` means grey `r r r`, unnamed materials get a placeholder name, `Kd spectral`
/// / `Kd xyz` and malformed `Kd` lines are dropped.
fn sanitize_mtl(text: &str) -> String {
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        let (kw, rest) = keyword(line);
        match kw {
            "newmtl" => {
                let name = rest.trim();
                if name.is_empty() {
                    let _ = writeln!(out, "newmtl <unnamed material at line {}>", i + 1);
                } else {
                    let _ = writeln!(out, "newmtl {name}");
                }
            }
            "Kd" => {
                let values: Option<Vec<f32>> = rest.split_whitespace().take(3).map(|w| w.parse().ok()).collect();
                let rgb = match values.as_deref() {
                    Some(&[g]) => [g; 3],
                    Some(&[r, g, b]) => [r, g, b],
                    _ => continue,
                };
                if rgb.iter().all(|c| c.is_finite()) {
                    let _ = writeln!(out, "Kd {} {} {}", rgb[0], rgb[1], rgb[2]);
                }
            }
            // The image file: the whole rest, or its last word after options (`-s 2 2 1
            // wood.png`; the options are not read).
            "map_Kd" => {
                let rest = rest.trim();
                let file = if rest.starts_with('-') {
                    rest.split_whitespace().last().unwrap_or("")
                } else {
                    rest
                };
                if !file.is_empty() {
                    let _ = writeln!(out, "map_Kd {file}");
                }
            }
            _ => {}
        }
    }
    out
}

#[cfg(test)]
mod tests;
