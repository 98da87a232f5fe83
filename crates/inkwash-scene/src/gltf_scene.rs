//! glTF 2.0 scenes (`.gltf` with its buffers, and `.glb`) into one [`Mesh`], with the `gltf`
//! crate for the document and our own, sandboxed buffer loading.
//!
//! What is read:
//! * Every mesh primitive of the chosen scene (the default scene, else the first, or
//!   [`GltfOptions::scene`]), placed by its node's world transform: the product of the parent
//!   chain, with normals through the inverse transpose and the winding flipped under a
//!   mirroring transform (negative determinant), so front faces stay counter-clockwise.
//! * Triangles, triangle strips and fans, indexed or not; points and lines are skipped.
//!   Missing normals are computed as for OBJ (smooth, area-weighted).
//! * Sparse accessors (through the crate's reader), and buffers embedded in a `.glb`, in a
//!   `data:` URI (base64), or in a file beside the document.
//! * Materials as paint: a material's base colour factor is the paint colour of its
//!   primitives (alpha 1, as an MTL `Kd`), times `COLOR_0` where present; a primitive without
//!   a material uses the user's paint colour (alpha 0) unless it has vertex colours. Material
//!   names go to [`Mesh::materials`] (unnamed: `material N`), and a material's
//!   `extras.inkwash` object to [`Mesh::material_presets`] (the engine reads it as a preset).
//! * A base colour texture, with its `TEXCOORD_n` set and its sampler (wrap modes, the
//!   magnification filter), as a [`crate::PaintTexture`] of [`Mesh::textures`]: the geometry
//!   pass multiplies it into the paint colour. PNG and JPEG images, in a buffer view, a
//!   `data:` URI or a file beside the document, at most 16384 texels a side. The texture
//!   transform extension is not read, nor mipmaps (the base level is sampled).
//! * Cameras: each camera node of the scene, as a [`crate::FileCamera`] in [`Mesh::cameras`].
//! * Animations are ignored (the rest pose), as is a base colour texture of a primitive
//!   without its texture coordinates: both are said in [`Mesh::notes`], which
//!   `render --verbose` prints.
//!
//! Hostile input: every accessor a primitive reads is checked against its buffer view and
//! buffer before anything is read, so a declared count larger than the data is an error
//! before any allocation; buffer URIs that leave the document's directory (absolute, `..`,
//! a scheme) are errors; the document and each buffer are read with a size limit.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use base64::Engine as _;
use glam::{DMat3, DMat4, DVec3};

use crate::mesh::{normalized, smooth_normals, Filter, PaintTexture, Wrap, NO_MATERIAL, NO_TEXTURE};
use crate::obj::io_reason;
use crate::{Mesh, SceneError};
use inkwash_math::geometry::MAX_PAINT_TEXTURE_SIZE;

/// Largest glTF document or buffer file read: 1 GiB.
pub const MAX_GLTF_BYTES: u64 = 1 << 30;

/// Most vertices one scene may expand to, after instancing by nodes: 2^25 (about 1.9 GiB of
/// vertex data at 56 bytes a vertex), so a file that instances one mesh a million times is
/// refused before it fills memory.
pub const MAX_GLTF_VERTICES: usize = 1 << 25;

/// Which scene of a file to load.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum SceneChoice {
    /// The file's default scene, else its first.
    #[default]
    Default,
    /// The scene of this index.
    Index(usize),
    /// The scene of this name.
    Name(String),
}

/// How to load a glTF file.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct GltfOptions {
    /// The scene (`--gltf-scene N|NAME`).
    pub scene: SceneChoice,
}

/// Loads a `.gltf` or `.glb` file into one [`Mesh`] (see the module doc).
///
/// # Errors
/// [`SceneError::Read`] when the file cannot be read, [`SceneError::Malformed`] naming the
/// file and the problem for anything the file gets wrong, [`SceneError::NoFaces`] when the
/// scene draws no triangle.
pub fn load_gltf(path: &Path, options: &GltfOptions) -> Result<Mesh, SceneError> {
    let bytes = read_limited(path).map_err(|reason| SceneError::Read {
        file: path.to_path_buf(),
        reason,
    })?;
    let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let files = |uri: &Path| read_limited(&dir.join(uri));
    load_gltf_from_bytes(path, &bytes, &files, options)
}

/// [`load_gltf`] on the file's bytes, with `files` reading a buffer file by its path
/// relative to the document's directory (already checked to stay inside it). `name` is used
/// in messages only. Never panics, whatever the bytes are (the fuzzing entry point).
///
/// # Errors
/// As [`load_gltf`].
pub fn load_gltf_from_bytes(
    name: &Path,
    bytes: &[u8],
    files: &dyn Fn(&Path) -> Result<Vec<u8>, String>,
    options: &GltfOptions,
) -> Result<Mesh, SceneError> {
    // The reader of the `gltf` crate indexes slices it was handed; every range is checked
    // first (`check_accessor`), and a panic that still escaped would be a bug of ours made an
    // error rather than a crash.
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| load(name, bytes, files, options))).unwrap_or_else(|_| {
        Err(malformed(
            name,
            "internal error while reading the file (a bug: please report it)".into(),
        ))
    })
}

/// [`SceneError::Malformed`] for the file `name`.
fn malformed(name: &Path, problem: String) -> SceneError {
    SceneError::Malformed {
        file: name.to_path_buf(),
        problem,
    }
}

fn load(
    name: &Path,
    bytes: &[u8],
    files: &dyn Fn(&Path) -> Result<Vec<u8>, String>,
    options: &GltfOptions,
) -> Result<Mesh, SceneError> {
    let bad = |problem: String| malformed(name, problem);
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(SceneError::Empty {
            file: name.to_path_buf(),
        });
    }
    let not_gltf = |e: gltf::Error| bad(format!("not a valid glTF 2.0 file: {e}"));
    // A GLB's declared length less than its 12-byte header overflows the crate's subtraction
    // (found by fuzzing).
    if let Some(header) = bytes.strip_prefix(b"glTF") {
        let declared = header.get(4..8).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
        match declared {
            Some(n) if n >= 12 => {}
            Some(n) => {
                return Err(bad(format!(
                    "the GLB header declares {n} bytes, less than the header's 12"
                )))
            }
            None => return Err(bad("a GLB header needs 12 bytes".into())),
        }
    }
    // Parsed, then checked where the crate's own validation would index out of range (it
    // reads each POSITION accessor unchecked), then validated.
    let raw = gltf::Gltf::from_slice_without_validation(bytes).map_err(not_gltf)?;
    attribute_accessors_exist(raw.document.as_json()).map_err(bad)?;
    let gltf = gltf::Gltf {
        document: gltf::Document::from_json(raw.document.into_json()).map_err(not_gltf)?,
        blob: raw.blob,
    };
    let buffers = load_buffers(&gltf, files).map_err(bad)?;
    let scene = choose_scene(&gltf.document, &options.scene).map_err(bad)?;
    let mut mesh = Mesh::default();
    let mut materials: HashMap<Option<usize>, u32> = HashMap::new();
    let mut textures = Textures {
        root: gltf.document.as_json(),
        buffers: &buffers,
        files,
        slots: HashMap::new(),
    };
    let mut needs_normal: Vec<bool> = Vec::new();
    let mut stack: Vec<(gltf::Node<'_>, DMat4, usize)> = scene.nodes().map(|n| (n, DMat4::IDENTITY, 0)).collect();
    while let Some((node, parent, depth)) = stack.pop() {
        if depth > 256 {
            return Err(bad(format!(
                "node {} is nested more than 256 deep (a cycle?)",
                node.index()
            )));
        }
        let local = DMat4::from_cols_array_2d(&node.transform().matrix().map(|c| c.map(f64::from)));
        let world = parent * local;
        if !world.is_finite() {
            return Err(bad(format!("node {} has a non-finite transform", node.index())));
        }
        if let Some(camera) = node.camera() {
            mesh.cameras.push(file_camera(&node, &camera, world).map_err(bad)?);
        }
        if let Some(m) = node.mesh() {
            for primitive in m.primitives() {
                add_primitive(
                    &mut mesh,
                    &mut materials,
                    &mut textures,
                    &mut needs_normal,
                    &primitive,
                    &buffers,
                    world,
                )
                .map_err(|p| bad(format!("mesh {} primitive {}: {p}", m.index(), primitive.index())))?;
            }
        }
        stack.extend(node.children().map(|c| (c, world, depth + 1)));
    }
    if mesh.indices.is_empty() {
        return Err(SceneError::NoFaces {
            file: name.to_path_buf(),
        });
    }
    if mesh.materials.is_empty() {
        mesh.material.clear();
    }
    if mesh.textures.is_empty() {
        mesh.uvs.clear();
        mesh.texture.clear();
    }
    if needs_normal.iter().any(|&b| b) {
        let computed = smooth_normals(&mesh.positions, &mesh.indices);
        for ((n, c), need) in mesh.normals.iter_mut().zip(computed).zip(needs_normal) {
            if need {
                *n = c;
            }
        }
    }
    let animations = gltf.document.animations().len();
    if animations > 0 {
        mesh.notes.push(format!(
            "{animations} animation{} ignored: the rest pose is rendered",
            if animations == 1 { "" } else { "s" }
        ));
    }
    mesh.material_presets = (0..mesh.materials.len()).map(|_| String::new()).collect();
    let mut by_slot: Vec<(Option<usize>, u32)> = materials.into_iter().collect();
    by_slot.sort_by_key(|&(_, slot)| slot);
    for (index, slot) in by_slot {
        if let Some(m) = index.and_then(|i| gltf.document.materials().nth(i)) {
            mesh.material_presets[slot as usize] = inkwash_extras(&m).map_err(bad)?;
        }
    }
    mesh.validate().map_err(|e| bad(e.to_string()))?;
    Ok(mesh)
}

/// Every primitive attribute names an accessor the file has (found by fuzzing: gltf-json
/// 1.4.1's validation indexes the POSITION accessor before checking it exists).
fn attribute_accessors_exist(root: &gltf::json::Root) -> Result<(), String> {
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            for index in primitive.attributes.values() {
                if index.value() >= root.accessors.len() {
                    return Err(format!(
                        "mesh {m} primitive {p}: attribute accessor {} does not exist (the file has {})",
                        index.value(),
                        root.accessors.len()
                    ));
                }
            }
        }
    }
    Ok(())
}

/// A camera node: its world transform without the scale, and its projection, checked.
fn file_camera(node: &gltf::Node<'_>, camera: &gltf::Camera<'_>, world: DMat4) -> Result<crate::FileCamera, String> {
    let name = node
        .name()
        .or(camera.name())
        .map_or_else(|| format!("camera {}", camera.index()), str::to_string);
    let bad = |what: &str| format!("camera {name:?}: {what}");
    let (_, rotation, translation) = world.to_scale_rotation_translation();
    let world = DMat4::from_rotation_translation(rotation.normalize(), translation);
    if !world.is_finite() {
        return Err(bad("its node's transform is not finite"));
    }
    let positive = |v: f32| v.is_finite() && v > 0.0;
    let projection = match camera.projection() {
        gltf::camera::Projection::Perspective(p) => {
            let ok = positive(p.yfov()) && p.yfov() < std::f32::consts::PI && positive(p.znear());
            let zfar = p.zfar();
            if !ok || zfar.is_some_and(|f| !(f.is_finite() && f > p.znear())) {
                return Err(bad("a perspective camera needs 0 < yfov < π and 0 < znear < zfar"));
            }
            crate::Projection::Perspective {
                yfov: f64::from(p.yfov()),
                znear: f64::from(p.znear()),
                zfar: zfar.map(f64::from),
            }
        }
        gltf::camera::Projection::Orthographic(o) => {
            if !(positive(o.ymag()) && o.znear().is_finite() && o.znear() >= 0.0 && o.zfar() > o.znear()) {
                return Err(bad("an orthographic camera needs ymag > 0 and 0 <= znear < zfar"));
            }
            crate::Projection::Orthographic {
                ymag: f64::from(o.ymag()),
                znear: f64::from(o.znear()),
                zfar: f64::from(o.zfar()),
            }
        }
    };
    Ok(crate::FileCamera {
        name,
        world,
        projection,
    })
}

/// The `inkwash` object of a material's `extras`, as JSON text (empty when none).
fn inkwash_extras(m: &gltf::Material<'_>) -> Result<String, String> {
    let Some(raw) = m.extras() else {
        return Ok(String::new());
    };
    let value: serde_json::Value =
        serde_json::from_str(raw.get()).map_err(|e| format!("material {}: extras: {e}", m.index().unwrap_or(0)))?;
    Ok(match value.get("inkwash") {
        Some(v) if v.is_object() => v.to_string(),
        Some(_) => {
            return Err(format!(
                "material {}: extras.inkwash must be an object of preset keys",
                m.index().unwrap_or(0)
            ))
        }
        None => String::new(),
    })
}

/// The scene to load.
fn choose_scene<'a>(doc: &'a gltf::Document, choice: &SceneChoice) -> Result<gltf::Scene<'a>, String> {
    let names = || {
        doc.scenes()
            .map(|s| s.name().map_or_else(|| s.index().to_string(), str::to_string))
            .collect::<Vec<_>>()
            .join(", ")
    };
    match choice {
        SceneChoice::Default => doc
            .default_scene()
            .or_else(|| doc.scenes().next())
            .ok_or_else(|| "the file has no scene".to_string()),
        SceneChoice::Index(i) => doc
            .scenes()
            .nth(*i)
            .ok_or_else(|| format!("no scene {i} (the file has {}: {})", doc.scenes().len(), names())),
        SceneChoice::Name(n) => doc
            .scenes()
            .find(|s| s.name() == Some(n.as_str()))
            .ok_or_else(|| format!("no scene named {n:?} (its scenes: {})", names())),
    }
}

/// Every buffer's bytes: the GLB's binary chunk, a decoded `data:` URI or a file beside the
/// document; each at least its declared `byteLength`.
fn load_buffers(gltf: &gltf::Gltf, files: &dyn Fn(&Path) -> Result<Vec<u8>, String>) -> Result<Vec<Vec<u8>>, String> {
    let mut out = Vec::new();
    for buffer in gltf.document.buffers() {
        let i = buffer.index();
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => gltf
                .blob
                .clone()
                .ok_or_else(|| format!("buffer {i} refers to the GLB binary chunk, which the file lacks"))?,
            gltf::buffer::Source::Uri(uri) => read_uri(uri, files, &format!("buffer {i}"))?,
        };
        if (data.len() as u64) < buffer.length() as u64 {
            return Err(format!(
                "buffer {i} declares {} bytes but holds {}",
                buffer.length(),
                data.len()
            ));
        }
        out.push(data);
    }
    Ok(out)
}

/// The bytes a buffer's or an image's URI holds: a `data:` URI's base64, or the file it names
/// inside the document's directory (through `files`); `what` names the owner in errors.
fn read_uri(uri: &str, files: &dyn Fn(&Path) -> Result<Vec<u8>, String>, what: &str) -> Result<Vec<u8>, String> {
    match uri.strip_prefix("data:") {
        Some(rest) => {
            let (_, payload) = rest
                .split_once(";base64,")
                .ok_or_else(|| format!("{what}: a data URI must be base64 (`data:…;base64,…`)"))?;
            base64::engine::general_purpose::STANDARD
                .decode(payload)
                .map_err(|e| format!("{what}: the data URI does not decode: {e}"))
        }
        None => {
            let rel =
                relative_uri(uri).ok_or_else(|| format!("{what}: the URI {uri:?} leaves the file's directory"))?;
            files(&rel).map_err(|e| format!("{what}: cannot read {}: {e}", rel.display()))
        }
    }
}

/// A buffer URI as a path inside the document's directory: relative, without `..`, a
/// scheme or a drive, percent-escapes of the unreserved characters decoded; `None` when it
/// would leave the directory.
fn relative_uri(uri: &str) -> Option<PathBuf> {
    let decoded = percent_decode(uri)?;
    if decoded.contains("://") || decoded.contains(':') || decoded.contains('\\') || decoded.starts_with('/') {
        return None;
    }
    let path = PathBuf::from(&decoded);
    path.components()
        .all(|c| matches!(c, std::path::Component::Normal(_) | std::path::Component::CurDir))
        .then_some(path)
}

/// `%XX` escapes decoded (UTF-8); `None` for a malformed escape or invalid UTF-8.
fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = s.get(i + 1..i + 3)?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// Reads a whole file of at most [`MAX_GLTF_BYTES`], refusing devices.
pub(crate) fn read_limited(path: &Path) -> Result<Vec<u8>, String> {
    use std::io::Read as _;
    let meta = std::fs::metadata(path).map_err(|e| io_reason(&e))?;
    if !meta.is_file() {
        return Err("not a regular file".into());
    }
    if meta.len() > MAX_GLTF_BYTES {
        return Err(format!("larger than {} MiB", MAX_GLTF_BYTES >> 20));
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_GLTF_BYTES + 1).read_to_end(&mut bytes))
        .map_err(|e| io_reason(&e))?;
    Ok(bytes)
}

/// Checks that `accessor`'s elements (and its sparse indices and values) lie inside their
/// buffer views and buffers, so reading it touches only data that is there.
fn check_accessor(a: &gltf::Accessor<'_>, buffers: &[Vec<u8>], what: &str) -> Result<(), String> {
    let fits = |view: &gltf::buffer::View<'_>, offset: usize, count: usize, elem: usize, stride: usize| {
        let data = buffers.get(view.buffer().index()).map_or(0, Vec::len);
        let view_end = view.offset().checked_add(view.length());
        let need = if count == 0 {
            Some(0)
        } else {
            (count - 1)
                .checked_mul(stride)
                .and_then(|s| s.checked_add(elem))
                .and_then(|s| s.checked_add(offset))
        };
        match (view_end, need) {
            (Some(end), Some(need)) => end <= data && need <= view.length(),
            _ => false,
        }
    };
    let elem = a.size();
    let count = a.count();
    if count > MAX_GLTF_VERTICES {
        return Err(format!("{what}: accessor {} declares {count} elements", a.index()));
    }
    if let Some(view) = a.view() {
        let stride = view.stride().unwrap_or(elem);
        if !fits(&view, a.offset(), count, elem, stride) {
            return Err(format!(
                "{what}: accessor {} ({count} elements) reads past the end of its buffer view {} or buffer",
                a.index(),
                view.index()
            ));
        }
    }
    if let Some(sparse) = a.sparse() {
        let n = sparse.count();
        if n > count {
            return Err(format!(
                "{what}: accessor {} has {n} sparse values for {count} elements",
                a.index()
            ));
        }
        let ix = sparse.indices();
        let isize = match ix.index_type() {
            gltf::accessor::sparse::IndexType::U8 => 1,
            gltf::accessor::sparse::IndexType::U16 => 2,
            gltf::accessor::sparse::IndexType::U32 => 4,
        };
        let vals = sparse.values();
        if !fits(&ix.view(), ix.offset(), n, isize, isize) || !fits(&vals.view(), vals.offset(), n, elem, elem) {
            return Err(format!(
                "{what}: accessor {} has sparse data past its buffer view",
                a.index()
            ));
        }
    }
    // An accessor without a view (and without sparse data) reads as zeros, as the
    // specification says.
    Ok(())
}

/// `a` has one of `dims` and one of `types`.
fn expect_format(
    a: &gltf::Accessor<'_>,
    what: &str,
    dims: &[gltf::accessor::Dimensions],
    types: &[gltf::accessor::DataType],
) -> Result<(), String> {
    if dims.contains(&a.dimensions()) && types.contains(&a.data_type()) {
        Ok(())
    } else {
        Err(format!(
            "{what}: accessor {} is {:?} of {:?}, which {what} cannot be",
            a.index(),
            a.dimensions(),
            a.data_type()
        ))
    }
}

/// The base colour textures decoded so far, by glTF texture index (to its index in
/// [`Mesh::textures`]), and what decoding one needs.
struct Textures<'a> {
    root: &'a gltf::json::Root,
    buffers: &'a [Vec<u8>],
    files: &'a dyn Fn(&Path) -> Result<Vec<u8>, String>,
    slots: HashMap<usize, u32>,
}

impl Textures<'_> {
    /// The [`Mesh::textures`] index of glTF texture `texture`, decoding it on first use.
    fn slot(&mut self, mesh: &mut Mesh, texture: &gltf::Texture<'_>) -> Result<u32, String> {
        if let Some(&slot) = self.slots.get(&texture.index()) {
            return Ok(slot);
        }
        let what = format!("texture {}", texture.index());
        let image = self
            .root
            .textures
            .get(texture.index())
            .and_then(|t| self.root.images.get(t.source.value()))
            .ok_or_else(|| format!("{what}: its image does not exist"))?;
        let bytes = match (&image.buffer_view, &image.uri) {
            (Some(view), _) => {
                let view = self
                    .root
                    .buffer_views
                    .get(view.value())
                    .ok_or_else(|| format!("{what}: its buffer view does not exist"))?;
                let data = self.buffers.get(view.buffer.value()).map_or(&[][..], Vec::as_slice);
                let start = view.byte_offset.map_or(0, |o| o.0 as usize);
                start
                    .checked_add(view.byte_length.0 as usize)
                    .and_then(|end| data.get(start..end))
                    .ok_or_else(|| format!("{what}: its image's buffer view reads past its buffer"))?
                    .to_vec()
            }
            (None, Some(uri)) => read_uri(uri, self.files, &format!("{what}'s image"))?,
            (None, None) => return Err(format!("{what}: its image has neither a buffer view nor a URI")),
        };
        let sampler = texture.sampler();
        let wrap = [sampler.wrap_s(), sampler.wrap_t()].map(|w| match w {
            gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
            gltf::texture::WrappingMode::MirroredRepeat => Wrap::Mirror,
            gltf::texture::WrappingMode::ClampToEdge => Wrap::Clamp,
        });
        let filter = match sampler.mag_filter() {
            Some(gltf::texture::MagFilter::Nearest) => Filter::Nearest,
            _ => Filter::Linear,
        };
        let paint = decode_image(&bytes, wrap, filter).map_err(|e| format!("{what}: {e}"))?;
        mesh.textures.push(paint);
        let slot = mesh.textures.len() as u32 - 1;
        self.slots.insert(texture.index(), slot);
        Ok(slot)
    }
}

/// A PNG or JPEG image as a paint texture, refused before decoding when a side exceeds
/// [`MAX_PAINT_TEXTURE_SIZE`] (also an OBJ's `map_Kd`).
pub(crate) fn decode_image(bytes: &[u8], wrap: [Wrap; 2], filter: Filter) -> Result<PaintTexture, String> {
    let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| format!("its image cannot be read: {e}"))?;
    if !matches!(
        reader.format(),
        Some(image::ImageFormat::Png | image::ImageFormat::Jpeg)
    ) {
        return Err("its image is neither PNG nor JPEG".into());
    }
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_PAINT_TEXTURE_SIZE);
    limits.max_image_height = Some(MAX_PAINT_TEXTURE_SIZE);
    limits.max_alloc = Some(4 * u64::from(MAX_PAINT_TEXTURE_SIZE) * u64::from(MAX_PAINT_TEXTURE_SIZE));
    reader.limits(limits);
    let rgba = reader
        .decode()
        .map_err(|e| format!("its image does not decode: {e}"))?
        .into_rgba8();
    let (width, height) = rgba.dimensions();
    // The decoded bytes become the texels in place (no second copy of up to 1 GiB).
    let texels = bytemuck::allocation::cast_vec::<u8, [u8; 4]>(rgba.into_raw());
    let t = PaintTexture {
        width,
        height,
        texels,
        wrap,
        filter,
    };
    if t.is_valid() {
        Ok(t)
    } else {
        Err(format!(
            "its image is {width}×{height}, empty or larger than {MAX_PAINT_TEXTURE_SIZE} a side"
        ))
    }
}

/// Appends one primitive, transformed by `world`, to `mesh`.
fn add_primitive(
    mesh: &mut Mesh,
    materials: &mut HashMap<Option<usize>, u32>,
    textures: &mut Textures<'_>,
    needs_normal: &mut Vec<bool>,
    primitive: &gltf::Primitive<'_>,
    buffers: &[Vec<u8>],
    world: DMat4,
) -> Result<(), String> {
    use gltf::mesh::Mode;
    let mode = primitive.mode();
    if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
        return Ok(());
    }
    use gltf::accessor::{DataType as T, Dimensions as D};
    use gltf::Semantic as S;
    for (semantic, a) in primitive.attributes() {
        let what = format!("{semantic:?}");
        // The types the reader is asked for (the specification's; another is an error, not
        // a misread: found by fuzzing, a u16 POSITION tripped the reader's assertion).
        match semantic {
            S::Positions | S::Normals => expect_format(&a, &what, &[D::Vec3], &[T::F32])?,
            S::Colors(0) => expect_format(&a, &what, &[D::Vec3, D::Vec4], &[T::F32, T::U8, T::U16])?,
            S::TexCoords(_) => expect_format(&a, &what, &[D::Vec2], &[T::F32, T::U8, T::U16])?,
            _ => continue,
        }
        check_accessor(&a, buffers, &what)?;
    }
    if let Some(a) = primitive.indices() {
        expect_format(&a, "indices", &[D::Scalar], &[T::U8, T::U16, T::U32])?;
        check_accessor(&a, buffers, "indices")?;
    }
    let reader = primitive.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
    let positions: Vec<[f32; 3]> = reader.read_positions().ok_or("no POSITION attribute")?.collect();
    let n = positions.len();
    if mesh.positions.len() + n > MAX_GLTF_VERTICES {
        return Err(format!("the scene expands to more than {MAX_GLTF_VERTICES} vertices"));
    }
    let normals: Option<Vec<[f32; 3]>> = reader.read_normals().map(Iterator::collect);
    if normals.as_ref().is_some_and(|v| v.len() != n) {
        return Err(format!("NORMAL has a different count from POSITION's {n}"));
    }
    let colours: Option<Vec<[f32; 4]>> = reader.read_colors(0).map(|c| c.into_rgba_f32().collect());
    if colours.as_ref().is_some_and(|v| v.len() != n) {
        return Err(format!("COLOR_0 has a different count from POSITION's {n}"));
    }
    let material = primitive.material();
    let (texture, uvs) = match material.pbr_metallic_roughness().base_color_texture() {
        None => (NO_TEXTURE, None),
        Some(info) => match reader.read_tex_coords(info.tex_coord()) {
            Some(uvs) => {
                let uvs: Vec<[f32; 2]> = uvs.into_f32().collect();
                if uvs.len() != n {
                    return Err(format!(
                        "TEXCOORD_{} has a different count from POSITION's {n}",
                        info.tex_coord()
                    ));
                }
                (textures.slot(mesh, &info.texture())?, Some(uvs))
            }
            None => {
                mesh.notes.push(format!(
                    "material {:?}: its base colour texture needs TEXCOORD_{}, which one of its primitives lacks (its factor paints that one)",
                    material.name().unwrap_or(""),
                    info.tex_coord(),
                ));
                (NO_TEXTURE, None)
            }
        },
    };
    let raw: Vec<u32> = match reader.read_indices() {
        Some(ix) => ix.into_u32().collect(),
        None => (0..n as u32).collect(),
    };
    if let Some(&i) = raw.iter().find(|&&i| i as usize >= n) {
        return Err(format!("index {i} is past the vertex count {n}"));
    }
    let mut tris: Vec<[u32; 3]> = match mode {
        Mode::Triangles => raw.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
        Mode::TriangleStrip => (2..raw.len())
            .map(|i| {
                if i % 2 == 0 {
                    [raw[i - 2], raw[i - 1], raw[i]]
                } else {
                    [raw[i - 1], raw[i - 2], raw[i]]
                }
            })
            .collect(),
        _ => (2..raw.len()).map(|i| [raw[0], raw[i - 1], raw[i]]).collect(),
    };
    // A mirroring transform turns counter-clockwise faces clockwise: flip them back.
    if DMat3::from_mat4(world).determinant() < 0.0 {
        for t in &mut tris {
            t.swap(1, 2);
        }
    }
    let normal_matrix = DMat3::from_mat4(world).inverse().transpose();
    let factor = material
        .index()
        .map(|_| material.pbr_metallic_roughness().base_color_factor());
    let slot = match material.index() {
        None => NO_MATERIAL,
        Some(i) => *materials.entry(Some(i)).or_insert_with(|| {
            let name = material.name().map_or_else(|| format!("material {i}"), str::to_string);
            mesh.materials.push(name);
            mesh.materials.len() as u32 - 1
        }),
    };
    let base = mesh.positions.len() as u32;
    for v in 0..n {
        let p = world.transform_point3(DVec3::from_array(positions[v].map(f64::from)));
        if !p.is_finite() || p.abs().max_element() > crate::MAX_COORDINATE {
            return Err(format!("vertex {v} is at {p:?}, not finite or beyond 1e18"));
        }
        mesh.positions.push(p.as_vec3().to_array());
        let normal = normals
            .as_ref()
            .and_then(|ns| normalized(normal_matrix * DVec3::from_array(ns[v].map(f64::from))));
        needs_normal.push(normal.is_none());
        mesh.normals.push(normal.unwrap_or([0.0, 1.0, 0.0]));
        let colour = match (factor, colours.as_ref().map(|c| c[v])) {
            (Some(f), Some(c)) => Some([f[0] * c[0], f[1] * c[1], f[2] * c[2]]),
            (Some(f), None) => Some([f[0], f[1], f[2]]),
            (None, Some(c)) => Some([c[0], c[1], c[2]]),
            (None, None) => None,
        };
        mesh.colors.push(match colour {
            Some(c) if c.iter().all(|x| x.is_finite()) => {
                let [r, g, b] = c.map(|x| x.clamp(0.0, 1.0));
                [r, g, b, 1.0]
            }
            _ => [0.0; 4],
        });
        mesh.material.push(slot);
        mesh.uvs.push(uvs.as_ref().map_or([0.0; 2], |u| {
            let [a, b] = u[v];
            if a.is_finite() && b.is_finite() {
                [a, b]
            } else {
                [0.0; 2]
            }
        }));
        mesh.texture.push(texture);
    }
    mesh.indices.extend(tris.iter().flatten().map(|&i| i + base));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_util::normal_agreement;

    /// A buffer of little-endian f32 positions then u32 indices, as a data URI, and the
    /// glTF JSON around it: one mesh of one primitive (`mode`), under `nodes` (JSON, the
    /// mesh is 0), with `material` JSON (or none) and `extra` top-level JSON members.
    fn doc(positions: &[[f32; 3]], indices: Option<&[u32]>, mode: u32, nodes: &str, material: Option<&str>) -> String {
        let mut bytes: Vec<u8> = positions.iter().flatten().flat_map(|f| f.to_le_bytes()).collect();
        let pos_len = bytes.len();
        if let Some(ix) = indices {
            bytes.extend(ix.iter().flat_map(|i| i.to_le_bytes()));
        }
        let uri = format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&bytes)
        );
        let (lo, hi) = positions.iter().fold(([f32::MAX; 3], [f32::MIN; 3]), |(lo, hi), p| {
            (
                std::array::from_fn(|k| lo[k].min(p[k])),
                std::array::from_fn(|k| hi[k].max(p[k])),
            )
        });
        let mut views = format!(r#"{{"buffer":0,"byteOffset":0,"byteLength":{pos_len}}}"#);
        let mut accessors = format!(
            r#"{{"bufferView":0,"componentType":5126,"count":{},"type":"VEC3","min":{lo:?},"max":{hi:?}}}"#,
            positions.len()
        );
        let mut prim = format!(r#"{{"attributes":{{"POSITION":0}},"mode":{mode}"#);
        if let Some(ix) = indices {
            views += &format!(
                r#",{{"buffer":0,"byteOffset":{pos_len},"byteLength":{}}}"#,
                ix.len() * 4
            );
            accessors += &format!(
                r#",{{"bufferView":1,"componentType":5125,"count":{},"type":"SCALAR"}}"#,
                ix.len()
            );
            prim += r#","indices":1"#;
        }
        let materials = match material {
            Some(m) => {
                prim += r#","material":0"#;
                format!(r#","materials":[{m}]"#)
            }
            None => String::new(),
        };
        prim += "}";
        format!(
            r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":{nodes},
            "meshes":[{{"primitives":[{prim}]}}],"accessors":[{accessors}],"bufferViews":[{views}],
            "buffers":[{{"byteLength":{},"uri":"{uri}"}}]{materials}}}"#,
            bytes.len()
        )
    }

    fn load_text(text: &str) -> Result<Mesh, SceneError> {
        let none = |_: &Path| Err::<Vec<u8>, String>("no files here".into());
        load_gltf_from_bytes(Path::new("t.gltf"), text.as_bytes(), &none, &GltfOptions::default())
    }

    fn problem(text: &str) -> String {
        match load_text(text) {
            Err(e) => e.to_string(),
            Ok(m) => panic!("loaded {} triangles", m.triangle_count()),
        }
    }

    const QUAD: [[f32; 3]; 4] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]];
    const ROOT: &str = r#"[{"mesh":0}]"#;

    #[test]
    fn lists_strips_and_fans_face_the_viewer() {
        // A list, a strip (the quad) and a fan (a pentagon), each facing +z, CCW.
        let list = load_text(&doc(&QUAD, Some(&[0, 1, 2, 2, 1, 3]), 4, ROOT, None)).unwrap();
        let strip = load_text(&doc(&QUAD, None, 5, ROOT, None)).unwrap();
        let pentagon: Vec<[f32; 3]> = (0..5)
            .map(|i| {
                let a = std::f32::consts::TAU * i as f32 / 5.0;
                [a.cos(), a.sin(), 0.0]
            })
            .collect();
        let fan = load_text(&doc(&pentagon, None, 6, ROOT, None)).unwrap();
        for (m, n) in [(&list, 2), (&strip, 2), (&fan, 3)] {
            m.validate().unwrap();
            assert_eq!(m.triangle_count(), n);
            // Computed normals (none in the file) point to +z, and every face agrees.
            assert!(m.normals.iter().all(|v| v[2] > 0.99), "{:?}", m.normals);
            assert_eq!(normal_agreement(m), 1.0);
            // No material: the user's paint colour.
            assert!(m.colors.iter().all(|c| c[3] == 0.0));
        }
        // Points and lines draw nothing.
        assert!(matches!(
            load_text(&doc(&QUAD, None, 1, ROOT, None)),
            Err(SceneError::NoFaces { .. })
        ));
    }

    #[test]
    fn node_transforms_compose_and_mirroring_keeps_the_front() {
        // The mesh under a child node (scale −2 in x: a mirror) of a translated parent.
        let nodes = r#"[{"children":[1],"translation":[10,0,0]},{"mesh":0,"scale":[-2,1,1]}]"#;
        let m = load_text(&doc(&QUAD, Some(&[0, 1, 2, 2, 1, 3]), 4, nodes, None)).unwrap();
        let xs: Vec<f32> = m.positions.iter().map(|p| p[0]).collect();
        assert_eq!(xs, vec![10.0, 8.0, 10.0, 8.0]);
        assert_eq!(normal_agreement(&m), 1.0, "the mirrored faces were flipped back");
        assert!(m.normals.iter().all(|v| v[2] > 0.99));
    }

    #[test]
    fn materials_give_colour_names_and_presets() {
        let material = r#"{"name":"glaze","pbrMetallicRoughness":{"baseColorFactor":[0.2,0.4,0.8,1]},
            "extras":{"inkwash":{"bleeding":4}}}"#;
        let m = load_text(&doc(&QUAD, None, 5, ROOT, Some(material))).unwrap();
        assert_eq!(m.materials, ["glaze"]);
        assert_eq!(m.material, vec![0; 4]);
        assert_eq!(m.colors[0], [0.2, 0.4, 0.8, 1.0]);
        assert_eq!(m.material_presets, [r#"{"bleeding":4}"#]);
        let bad = r#"{"name":"x","extras":{"inkwash":3}}"#;
        assert!(problem(&doc(&QUAD, None, 5, ROOT, Some(bad))).contains("extras.inkwash must be an object"));
        assert!(m.notes.is_empty(), "{:?}", m.notes);
        let textured = r#"{"name":"wood","pbrMetallicRoughness":{"baseColorTexture":{"index":0}}}"#;
        let text = doc(&QUAD, None, 5, ROOT, Some(textured)).replacen(
            r#""materials":"#,
            r#""textures":[{"source":0}],"images":[{"uri":"w.png"}],"materials":"#,
            1,
        );
        let t = load_text(&text).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            t.notes,
            [
                r#"material "wood": its base colour texture needs TEXCOORD_0, which one of its primitives lacks (its factor paints that one)"#
            ]
        );
        assert!(t.textures.is_empty() && t.texture.is_empty() && t.uvs.is_empty());
        let unnamed = load_text(&doc(&QUAD, None, 5, ROOT, Some("{}"))).unwrap();
        assert_eq!(unnamed.materials, ["material 0"]);
        assert_eq!(
            unnamed.colors[0],
            [1.0, 1.0, 1.0, 1.0],
            "the default base colour factor"
        );
    }

    /// A PNG of `w × h` texels, texel i = (i, 2i, 3i, 255), as a data URI.
    fn png_uri(w: u32, h: u32) -> String {
        let img = image::RgbaImage::from_fn(w, h, |x, y| {
            let i = (y * w + x) as u8;
            image::Rgba([i, i.wrapping_mul(2), i.wrapping_mul(3), 255])
        });
        let mut png = Vec::new();
        img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
            .unwrap();
        format!(
            "data:image/png;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&png)
        )
    }

    /// The quad with TEXCOORD_1 = `uvs`, a material whose base colour texture (set 1) is
    /// `image` (JSON) with `sampler` (JSON).
    fn textured(uvs: &[[f32; 2]; 4], image: &str, sampler: &str) -> String {
        let mut bytes: Vec<u8> = QUAD.iter().flatten().flat_map(|f| f.to_le_bytes()).collect();
        bytes.extend(uvs.iter().flatten().flat_map(|f| f.to_le_bytes()));
        let uri = base64::engine::general_purpose::STANDARD.encode(&bytes);
        format!(
            r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
            "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"TEXCOORD_1":1}},"mode":5,"material":0}}]}}],
            "accessors":[{{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}},
              {{"bufferView":1,"componentType":5126,"count":4,"type":"VEC2"}}],
            "bufferViews":[{{"buffer":0,"byteLength":48}},{{"buffer":0,"byteOffset":48,"byteLength":32}}],
            "buffers":[{{"byteLength":80,"uri":"data:application/octet-stream;base64,{uri}"}}],
            "materials":[{{"name":"wood","pbrMetallicRoughness":{{"baseColorFactor":[0.5,1,1,1],
              "baseColorTexture":{{"index":0,"texCoord":1}}}}}}],
            "textures":[{{"source":0,"sampler":0}}],"samplers":[{sampler}],"images":[{image}]}}"#
        )
    }

    #[test]
    fn base_colour_textures_are_decoded_with_their_sampler_and_uv_set() {
        let uvs = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [2.0, -1.0]];
        let image = format!(r#"{{"uri":"{}"}}"#, png_uri(3, 2));
        let m = load_text(&textured(
            &uvs,
            &image,
            r#"{"magFilter":9728,"wrapS":33648,"wrapT":33071}"#,
        ))
        .unwrap_or_else(|e| panic!("{e}"));
        m.validate().unwrap();
        assert!(m.notes.is_empty(), "{:?}", m.notes);
        assert_eq!(m.uvs, uvs);
        assert_eq!(m.texture, vec![0; 4]);
        let t = &m.textures[0];
        assert_eq!((t.width, t.height), (3, 2));
        assert_eq!(t.texels[4], [4, 8, 12, 255]);
        assert_eq!(t.wrap, [Wrap::Mirror, Wrap::Clamp]);
        assert_eq!(t.filter, Filter::Nearest);
        // The factor stays the vertex colour; the texture multiplies in at shading.
        assert_eq!(m.colors[0], [0.5, 1.0, 1.0, 1.0]);
        // Defaults: repeat, linear.
        let d = load_text(&textured(&uvs, &image, "{}")).unwrap();
        assert_eq!(
            (d.textures[0].wrap, d.textures[0].filter),
            ([Wrap::Repeat; 2], Filter::Linear)
        );
        // Broken images are errors naming the texture.
        for (image, want) in [
            (
                r#"{"uri":"data:image/png;base64,AAAA"}"#.to_string(),
                "texture 0: its image",
            ),
            (
                r#"{"uri":"data:image/png;base64,@@"}"#.to_string(),
                "texture 0's image: the data URI does not decode",
            ),
            (
                r#"{"uri":"../x.png"}"#.to_string(),
                "texture 0's image: the URI \"../x.png\" leaves the file's directory",
            ),
            (
                r#"{"uri":"x.png"}"#.to_string(),
                "texture 0's image: cannot read x.png: no files here",
            ),
        ] {
            let p = problem(&textured(&uvs, &image, "{}"));
            assert!(p.contains(want), "{p}");
        }
    }

    #[test]
    fn hostile_files_are_errors_naming_the_problem() {
        let good = doc(&QUAD, Some(&[0, 1, 2]), 4, ROOT, None);
        let cases: Vec<(String, &str)> = vec![
            ("{".into(), "not a valid glTF 2.0 file"),
            ("glTF\u{2}\0\0\0\u{ff}\0\0\0".into(), "not a valid glTF 2.0 file"),
            (
                good.replace(r#""count":3,"type":"SCALAR""#, r#""count":30,"type":"SCALAR""#),
                "reads past the end",
            ),
            (
                good.replace(r#""count":4,"type":"VEC3""#, r#""count":1000000000,"type":"VEC3""#),
                "declares 1000000000",
            ),
            (
                doc(&QUAD, Some(&[0, 1, 7]), 4, ROOT, None),
                "index 7 is past the vertex count 4",
            ),
            (good.replace("base64,", "base64,@@"), "the data URI does not decode"),
            (
                good.replace(
                    r#""uri":"data:application/octet-stream;base64,"#,
                    r#""uri":"../secret.bin","x":""#,
                ),
                "leaves the file's directory",
            ),
            (
                good.replace(r#""uri":"data:"#, r#""uri":"/etc/passwd","x":""#),
                "leaves the file's directory",
            ),
            (
                good.replace(r#""uri":"data:"#, r#""uri":"https://example.com/a.bin","x":""#),
                "leaves the file's directory",
            ),
            (
                good.replace(r#""scene":0,"#, r#""scene":3,"#),
                "not a valid glTF 2.0 file",
            ),
            // The fuzzer's second: a u16 POSITION, which the reader would misread.
            (
                good.replace(r#""componentType":5126,"count":4"#, r#""componentType":5123,"count":4"#),
                "Positions: accessor 0 is Vec3 of U16, which Positions cannot be",
            ),
            // The fuzzer's first find: gltf-json's validation indexed a missing accessor.
            (
                good.replace(r#""POSITION":0"#, r#""POSITION":5"#),
                "attribute accessor 5 does not exist (the file has 2)",
            ),
            (
                good.replace(r#""byteLength":60,"uri""#, r#""byteLength":6000,"uri""#),
                "declares 6000 bytes but holds 60",
            ),
        ];
        for (text, needle) in cases {
            assert!(load_text(&text).is_err(), "loaded despite {needle:?}: {text}");
            let e = problem(&text);
            assert!(e.starts_with("t.gltf: "), "{e}");
            assert!(e.contains(needle), "{needle:?} not in {e:?}");
        }
        // The fuzzer's third find: a GLB header declaring less than its own 12 bytes.
        let glb = b"glTF\x02\x00\x00\x1e\x00\x00\x00\x00\x00\x00\x004999ntT4";
        let none = |_: &Path| Err::<Vec<u8>, String>("no".into());
        let e = load_gltf_from_bytes(Path::new("t.glb"), glb, &none, &GltfOptions::default()).unwrap_err();
        assert!(
            e.to_string().contains("declares 0 bytes, less than the header's 12"),
            "{e}"
        );
        // A buffer file that is not there is named.
        let external = good.replacen(r#""uri":"data:"#, r#""uri":"beside.bin","x":""#, 1);
        assert!(problem(&external).contains("cannot read beside.bin"));
        assert!(matches!(load_text("  \n"), Err(SceneError::Empty { .. })));
    }

    /// Animations are ignored, and said so in the notes (`--verbose`); the rest pose renders.
    #[test]
    fn animations_leave_the_rest_pose_and_a_note() {
        let text = doc(&QUAD, None, 5, ROOT, None)
            .replacen(
                r#"}],"bufferViews""#,
                r#"},{"bufferView":0,"componentType":5126,"count":4,"type":"SCALAR","min":[0],"max":[1]}],"bufferViews""#,
                1,
            )
            .replacen(
                r#""accessors":"#,
                r#""animations":[{"channels":[{"sampler":0,"target":{"node":0,"path":"translation"}}],
                "samplers":[{"input":1,"output":0}]}],"accessors":"#,
                1,
            );
        let m = load_text(&text).unwrap_or_else(|e| panic!("{e}: {text}"));
        assert_eq!(m.notes, ["1 animation ignored: the rest pose is rendered"]);
        assert_eq!(m.positions[3], [1.0, 1.0, 0.0]);
    }

    #[test]
    fn scenes_are_chosen_by_index_or_name() {
        let text = doc(&QUAD, None, 5, ROOT, None).replace(
            r#""scenes":[{"nodes":[0]}]"#,
            r#""scenes":[{"name":"empty","nodes":[]},{"name":"quad","nodes":[0]}]"#,
        );
        let none = |_: &Path| Err::<Vec<u8>, String>("no".into());
        let load = |scene: SceneChoice| {
            load_gltf_from_bytes(Path::new("t.gltf"), text.as_bytes(), &none, &GltfOptions { scene })
        };
        assert!(matches!(load(SceneChoice::Default), Err(SceneError::NoFaces { .. })));
        assert_eq!(load(SceneChoice::Index(1)).unwrap().triangle_count(), 2);
        assert_eq!(load(SceneChoice::Name("quad".into())).unwrap().triangle_count(), 2);
        let e = load(SceneChoice::Name("other".into())).unwrap_err().to_string();
        assert!(e.contains("no scene named \"other\" (its scenes: empty, quad)"), "{e}");
        assert!(load(SceneChoice::Index(5))
            .unwrap_err()
            .to_string()
            .contains("no scene 5"));
    }

    /// A sparse accessor: the quad's last corner moved by a sparse value, read from a second
    /// data-URI buffer; a sparse index past the data is an error.
    #[test]
    fn sparse_accessors_override_their_elements() {
        let enc = |b: &[u8]| base64::engine::general_purpose::STANDARD.encode(b);
        let sparse: Vec<u8> = 3u32
            .to_le_bytes()
            .into_iter()
            .chain([5.0f32, 6.0, 0.0].iter().flat_map(|f| f.to_le_bytes()))
            .collect();
        let base = doc(&QUAD, None, 5, ROOT, None);
        let text = base
            .replace(
                r#""type":"VEC3","#,
                r#""type":"VEC3","sparse":{"count":1,"indices":{"bufferView":1,"componentType":5125},"values":{"bufferView":2}},"#,
            )
            .replace(
                r#""byteLength":48}]"#,
                r#""byteLength":48},{"buffer":1,"byteOffset":0,"byteLength":4},{"buffer":1,"byteOffset":4,"byteLength":12}]"#,
            )
            .replacen(
                r#""}]"#,
                &format!(r#""}},{{"byteLength":16,"uri":"data:application/octet-stream;base64,{}"}}]"#, enc(&sparse)),
                1,
            );
        let m = load_text(&text).unwrap_or_else(|e| panic!("{e}: {text}"));
        assert_eq!(m.positions[3], [5.0, 6.0, 0.0]);
        assert_eq!(m.positions[2], [0.0, 1.0, 0.0]);
        let short = text.replace(r#""byteOffset":4,"byteLength":12"#, r#""byteOffset":4,"byteLength":8"#);
        assert!(problem(&short).contains("sparse data past its buffer view"));
    }

    #[test]
    fn relative_uris_stay_inside() {
        assert_eq!(relative_uri("a.bin"), Some(PathBuf::from("a.bin")));
        assert_eq!(relative_uri("sub/a%20b.bin"), Some(PathBuf::from("sub/a b.bin")));
        for bad in [
            "../a.bin",
            "sub/../../a",
            "/abs",
            "C:/x",
            "file:///x",
            "a\\b",
            "%2e%2e/a",
            "%zz",
        ] {
            assert_eq!(relative_uri(bad), None, "{bad}");
        }
    }
}
