//! inkwash scenes: what gets painted, and from where.
//!
//! * [`Mesh`]: an indexed triangle mesh with unit normals and optional per-vertex paint colours,
//!   the one geometry type the renderers consume.
//! * [`load_obj`]: Wavefront OBJ (+ MTL diffuse colours) via `tobj`, with every problem reported
//!   as a [`SceneError`] that names the file, the line and the values involved.
//! * Built-in scenes: the Newell [`teapot`] tessellated from its Bezier patches, a UV [`sphere`]
//!   and a [`torus`]; [`load_scene`] picks one by name or loads a file.
//! * [`OrbitCamera`]: a right-handed, y-up orbit camera with auto-framing ([`OrbitCamera::frame`],
//!   [`framed_camera`]) that produces wgpu-style (`[0, 1]` depth) projection matrices.
//!
//! Conventions everywhere: right-handed coordinates, y up, triangles counter-clockwise when seen
//! from the front (outside), normals pointing outward.

mod camera;
mod error;
mod gltf_scene;
mod mesh;
mod obj;
mod primitives;
mod teapot;

pub use camera::{framed_camera, looking_through, OrbitCamera};
pub use error::SceneError;
pub use gltf_scene::{load_gltf, load_gltf_from_bytes, GltfOptions, SceneChoice};
pub use mesh::{Aabb, FileCamera, Filter, Mesh, PaintTexture, Projection, Wrap, NO_MATERIAL, NO_TEXTURE};
pub use obj::{load_obj, load_obj_from_bytes, MAX_COORDINATE};
pub use primitives::{sphere, still_life, torus, STILL_LIFE_MATERIALS};
pub use teapot::{teapot, DEFAULT_TEAPOT_SUBDIVISIONS};

use std::path::Path;

/// Names accepted by [`load_scene`] for the built-in meshes, in a stable order (suitable for help
/// texts and CLI value lists).
pub const BUILTIN_SCENES: &[&str] = &["teapot", "sphere", "torus", "still-life"];

/// Default `(rings, segments)` of the built-in `"sphere"` scene.
pub const DEFAULT_SPHERE_TESSELLATION: (u32, u32) = (48, 96);

/// Default `(major_segments, minor_segments, major_radius, minor_radius)` of the built-in
/// `"torus"` scene.
pub const DEFAULT_TORUS: (u32, u32, f32, f32) = (96, 48, 1.0, 0.35);

/// Loads a scene by specification.
///
/// `spec` is either one of [`BUILTIN_SCENES`] (`"teapot"`, `"sphere"`, `"torus"`, `"still-life"`, the
/// two-material [`still_life`]; matched
/// case-insensitively after trimming whitespace, at their default tessellation: the teapot at
/// [`DEFAULT_TEAPOT_SUBDIVISIONS`], about 16k triangles) or a path to a Wavefront `.obj` file,
/// loaded with [`load_obj`], or to a glTF 2.0 `.gltf` / `.glb` file, loaded with [`load_gltf`]. A built-in name wins over a file of the same name in the current
/// directory; write `./teapot` to load such a file.
///
/// # Errors
/// Whatever [`load_obj`] reports. When the file does not exist, the message also lists the
/// built-in names, since a misspelt built-in is the likely cause.
pub fn load_scene(spec: &str) -> Result<Mesh, SceneError> {
    load_scene_with(spec, &GltfOptions::default())
}

/// [`load_scene`] with the options of a glTF file (`.gltf`, `.glb`: [`load_gltf`]; any other
/// file is read as OBJ).
///
/// # Errors
/// As [`load_scene`], and whatever [`load_gltf`] reports.
pub fn load_scene_with(spec: &str, gltf: &GltfOptions) -> Result<Mesh, SceneError> {
    let name = spec.trim();
    match name.to_ascii_lowercase().as_str() {
        "teapot" => return Ok(teapot(DEFAULT_TEAPOT_SUBDIVISIONS)),
        "sphere" => {
            let (rings, segments) = DEFAULT_SPHERE_TESSELLATION;
            return Ok(sphere(rings, segments));
        }
        "torus" => {
            let (major, minor, big_r, small_r) = DEFAULT_TORUS;
            return Ok(torus(major, minor, big_r, small_r));
        }
        "still-life" => return Ok(still_life()),
        _ => {}
    }
    // Use the spec untrimmed if that names a file (paths may legitimately contain spaces).
    let path = if Path::new(spec).exists() {
        Path::new(spec)
    } else {
        Path::new(name)
    };
    let is_gltf = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"));
    let loaded = if is_gltf { load_gltf(path, gltf) } else { load_obj(path) };
    match loaded {
        Err(SceneError::Read { file, reason }) if !path.exists() => Err(SceneError::Read {
            file,
            reason: format!(
                "{reason} (and it is not a built-in scene: {})",
                BUILTIN_SCENES.join(", ")
            ),
        }),
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn load_scene_builtins() {
        for name in BUILTIN_SCENES {
            let mesh = load_scene(name).unwrap();
            mesh.validate().unwrap();
            assert!(mesh.triangle_count() > 1000, "{name}");
        }
        let teapot = load_scene(" Teapot ").unwrap();
        let n = teapot.triangle_count();
        assert!((10_000..=20_000).contains(&n), "default teapot has {n} triangles");
    }

    #[test]
    fn load_scene_missing_file_names_file_and_builtins() {
        let err = load_scene("no/such/teapott.obj").unwrap_err().to_string();
        assert!(err.starts_with("no/such/teapott.obj: cannot read: "), "{err}");
        assert!(err.contains("No such file or directory"), "{err}");
        assert!(err.contains("teapot, sphere, torus"), "{err}");
    }
}
