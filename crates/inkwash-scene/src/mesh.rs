//! The mesh type, its bounding box, and smooth-normal computation.

use std::collections::HashMap;

use glam::{DVec3, Vec3};

use crate::SceneError;
pub use inkwash_math::geometry::{Filter, PaintTexture, Wrap, NO_TEXTURE};

/// A triangle mesh ready to render.
///
/// Invariants (checked by [`Mesh::validate`], guaranteed by every constructor in this crate):
/// `positions`, `normals` and `colors` have one entry per vertex; `indices` is a triangle list
/// (length a multiple of 3) whose entries are all `< positions.len()`; positions are finite;
/// normals are finite and unit length. Triangles are counter-clockwise seen from the front, in a
/// right-handed, y-up frame, and normals point to the front.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<[f32; 3]>,
    /// Unit vertex normals, always present (computed when the source has none).
    pub normals: Vec<[f32; 3]>,
    /// Per-vertex paint colour. alpha = 1.0: this vertex has its own colour (from MTL Kd),
    /// rgb in `[0, 1]`. alpha = 0.0: use the user's paint colour (rgb then 0).
    pub colors: Vec<[f32; 4]>,
    /// Triangle list, counter-clockwise front faces (right-handed, y-up).
    pub indices: Vec<u32>,
    /// The names of the materials the mesh's faces use (OBJ `usemtl`), each once, in the
    /// order of first use: what a preset's `[material."NAME"]` tables are matched against.
    pub materials: Vec<String>,
    /// Per-vertex index into `materials`, or [`NO_MATERIAL`]; empty when no face names a
    /// material. The three vertices of a triangle share it (a vertex belongs to one group).
    pub material: Vec<u32>,
    /// Per material (empty, or one per entry of `materials`): the inkwash parameters its file
    /// gives it, as JSON text (a glTF material's `extras.inkwash`; empty for none), which the
    /// engine reads as a preset table below the command's `[material."NAME"]` tables.
    pub material_presets: Vec<String>,
    /// The cameras of the scene file (glTF camera nodes, in the order the scene's nodes are
    /// walked); empty for OBJ and the built-ins.
    pub cameras: Vec<FileCamera>,
    /// What the loader left out of the file, one line each, for `--verbose` (a glTF file's
    /// animations, what of its textures is not read).
    pub notes: Vec<String>,
    /// Per-vertex texture coordinates of the paint textures (glTF `TEXCOORD_n` of a base
    /// colour texture), or empty when no vertex has a texture.
    pub uvs: Vec<[f32; 2]>,
    /// Per-vertex index into `textures`, or [`NO_TEXTURE`]; empty when no vertex has a
    /// texture. The three vertices of a triangle share it.
    pub texture: Vec<u32>,
    /// The paint textures (glTF base colour textures, decoded, with their samplers): the
    /// geometry pass multiplies the one at a fragment's uv into its paint colour.
    pub textures: Vec<PaintTexture>,
}

/// A camera of a scene file.
#[derive(Clone, Debug, PartialEq)]
pub struct FileCamera {
    /// Its node's name (else the camera's, else `camera N`).
    pub name: String,
    /// Camera → world: its node's world transform with the scale removed (the camera looks
    /// down its −z, y up).
    pub world: glam::DMat4,
    /// Its projection.
    pub projection: Projection,
}

/// A file camera's projection (glTF's two kinds).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// `yfov` in radians; `zfar` `None` for an infinite far plane.
    Perspective {
        /// Vertical field of view, radians.
        yfov: f64,
        /// Near plane distance.
        znear: f64,
        /// Far plane distance, if finite.
        zfar: Option<f64>,
    },
    /// Half the view's height `ymag` (glTF's `xmag` is left to the output's aspect).
    Orthographic {
        /// Half height.
        ymag: f64,
        /// Near plane distance.
        znear: f64,
        /// Far plane distance.
        zfar: f64,
    },
}

/// [`Mesh::material`] of a vertex whose faces name no material.
pub const NO_MATERIAL: u32 = u32::MAX;

impl Mesh {
    /// The mesh as the rasterisers take it: its vertex slices, paint textures and no
    /// control slots (a directed scene adds its own).
    pub fn triangles(&self) -> inkwash_math::raster::Triangles<'_> {
        inkwash_math::raster::Triangles {
            positions: &self.positions,
            normals: &self.normals,
            colors: &self.colors,
            indices: &self.indices,
            control: &[],
            uvs: &self.uvs,
            texture: &self.texture,
            textures: &self.textures,
        }
    }

    /// Number of triangles (`indices.len() / 3`).
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Axis-aligned bounds of the finite positions (all of them, for a valid mesh).
    ///
    /// A mesh without any finite position gets the degenerate box at the origin
    /// (`min == max == 0`), so the result is always finite.
    pub fn bounds(&self) -> Aabb {
        let mut min = Vec3::splat(f32::INFINITY);
        let mut max = Vec3::splat(f32::NEG_INFINITY);
        for p in &self.positions {
            let p = Vec3::from_array(*p);
            if p.is_finite() {
                min = min.min(p);
                max = max.max(p);
            }
        }
        if min.x > max.x {
            Aabb {
                min: Vec3::ZERO,
                max: Vec3::ZERO,
            }
        } else {
            Aabb { min, max }
        }
    }

    /// Checks the invariants listed on [`Mesh`]: equal attribute lengths, a whole number of
    /// triangles, indices in range, finite positions and colours, finite unit normals
    /// (to within 1e-3).
    ///
    /// # Errors
    /// [`SceneError::InvalidMesh`] naming the first broken invariant, with the values involved.
    pub fn validate(&self) -> Result<(), SceneError> {
        let n = self.positions.len();
        let bad = |msg: String| Err(SceneError::InvalidMesh(msg));
        if self.normals.len() != n {
            return bad(format!("{} normals for {n} positions", self.normals.len()));
        }
        if self.colors.len() != n {
            return bad(format!("{} colours for {n} positions", self.colors.len()));
        }
        if !self.indices.len().is_multiple_of(3) {
            return bad(format!(
                "{} indices is not a whole number of triangles",
                self.indices.len()
            ));
        }
        if n > u32::MAX as usize {
            return bad(format!("{n} vertices do not fit 32-bit indices"));
        }
        if let Some((i, &v)) = self.indices.iter().enumerate().find(|(_, &v)| v as usize >= n) {
            return bad(format!(
                "triangle {} references vertex {v} but the mesh has {n} vertices",
                i / 3
            ));
        }
        if let Some((i, p)) = self
            .positions
            .iter()
            .enumerate()
            .find(|(_, p)| !p.iter().all(|c| c.is_finite()))
        {
            return bad(format!("vertex {i} has non-finite position {p:?}"));
        }
        if let Some((i, v)) = self.normals.iter().enumerate().find(|(_, v)| {
            let v = Vec3::from_array(**v);
            !v.is_finite() || (v.length() - 1.0).abs() > 1e-3
        }) {
            return bad(format!("vertex {i} has a non-unit normal {v:?}"));
        }
        if !self.material_presets.is_empty() && self.material_presets.len() != self.materials.len() {
            return bad(format!(
                "{} material presets for {} materials",
                self.material_presets.len(),
                self.materials.len()
            ));
        }
        if !self.material.is_empty() && self.material.len() != n {
            return bad(format!("{} material indices for {n} positions", self.material.len()));
        }
        if let Some((i, m)) = out_of_range(&self.material, NO_MATERIAL, self.materials.len()) {
            return bad(format!(
                "vertex {i} has material {m} but the mesh names {} materials",
                self.materials.len()
            ));
        }
        if let Some((i, c)) = self
            .colors
            .iter()
            .enumerate()
            .find(|(_, c)| !c.iter().all(|x| x.is_finite()))
        {
            return bad(format!("vertex {i} has non-finite colour {c:?}"));
        }
        if !self.uvs.is_empty() && self.uvs.len() != n {
            return bad(format!("{} texture coordinates for {n} positions", self.uvs.len()));
        }
        if !self.texture.is_empty() && self.texture.len() != n {
            return bad(format!("{} texture indices for {n} positions", self.texture.len()));
        }
        if let Some((i, t)) = out_of_range(&self.texture, NO_TEXTURE, self.textures.len()) {
            return bad(format!(
                "vertex {i} has texture {t} but the mesh has {} textures",
                self.textures.len()
            ));
        }
        if let Some((i, _)) = self.textures.iter().enumerate().find(|(_, t)| !t.is_valid()) {
            return bad(format!("texture {i} is empty, too large or not width × height texels"));
        }
        Ok(())
    }
}

/// The first per-vertex index (vertex, index) that is neither `none` nor below `count`.
fn out_of_range(indices: &[u32], none: u32, count: usize) -> Option<(usize, u32)> {
    indices
        .iter()
        .copied()
        .enumerate()
        .find(|&(_, k)| k != none && k as usize >= count)
}

/// An axis-aligned bounding box. `min <= max` componentwise for any box this crate returns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// The minimum corner.
    pub min: Vec3,
    /// The maximum corner.
    pub max: Vec3,
}

impl Aabb {
    /// The centre of the box.
    pub fn center(&self) -> Vec3 {
        // Halve first so huge boxes cannot overflow.
        self.min * 0.5 + self.max * 0.5
    }

    /// Half the length of the diagonal: the radius of the smallest sphere about
    /// [`Aabb::center`] that contains the box.
    ///
    /// Computed in `f64`, so boxes up to `f32::MAX` across do not overflow (the result saturates
    /// at `f32::MAX`); always finite for a finite box.
    pub fn radius(&self) -> f32 {
        let r = ((self.max.as_dvec3() - self.min.as_dvec3()) * 0.5).length();
        (r as f32).min(f32::MAX)
    }

    /// The eight corners; bit 0 of the index selects max x, bit 1 max y, bit 2 max z.
    pub fn corners(&self) -> [Vec3; 8] {
        std::array::from_fn(|i| {
            Vec3::new(
                if i & 1 != 0 { self.max.x } else { self.min.x },
                if i & 2 != 0 { self.max.y } else { self.min.y },
                if i & 4 != 0 { self.max.z } else { self.min.z },
            )
        })
    }
}

/// Normalizes `v` in double precision; `None` when it is zero or not finite.
pub(crate) fn normalized(v: DVec3) -> Option<[f32; 3]> {
    let len = v.length();
    if len > 0.0 && len.is_finite() {
        let n = (v / len).as_vec3();
        n.is_finite().then(|| n.to_array())
    } else {
        None
    }
}

/// Smooth, area-weighted vertex normals.
///
/// Vertices at bit-identical positions are welded for the accumulation, so seams that only split
/// texture coordinates (or OBJ groups) do not show as creases. A vertex whose accumulated normal is
/// zero (isolated, or only on degenerate triangles) gets `(0, 1, 0)`. Indices must be in range.
pub(crate) fn smooth_normals(positions: &[[f32; 3]], indices: &[u32]) -> Vec<[f32; 3]> {
    // Weld: group id per vertex.
    let key = |p: &[f32; 3]| p.map(|c| if c == 0.0 { 0u32 } else { c.to_bits() });
    let mut groups: HashMap<[u32; 3], u32> = HashMap::with_capacity(positions.len());
    let group_of: Vec<u32> = positions
        .iter()
        .map(|p| {
            let next = groups.len() as u32;
            *groups.entry(key(p)).or_insert(next)
        })
        .collect();
    let mut acc = vec![DVec3::ZERO; groups.len()];
    for tri in indices.chunks_exact(3) {
        let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| Vec3::from_array(positions[i as usize]).as_dvec3());
        // Twice the area times the unit normal: area weighting for free.
        let n = (b - a).cross(c - a);
        for &i in tri {
            acc[group_of[i as usize] as usize] += n;
        }
    }
    group_of
        .iter()
        .map(|&g| normalized(acc[g as usize]).unwrap_or([0.0, 1.0, 0.0]))
        .collect()
}

#[cfg(test)]
pub(crate) mod test_util {
    use super::*;

    /// The signed volume enclosed (positive for outward-facing CCW winding).
    pub fn signed_volume(mesh: &Mesh) -> f64 {
        mesh.indices
            .chunks_exact(3)
            .map(|t| {
                let [a, b, c] = [t[0], t[1], t[2]].map(|i| Vec3::from_array(mesh.positions[i as usize]).as_dvec3());
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }

    /// Fraction of non-degenerate triangles whose face normal (from the winding) agrees in sign
    /// with the sum of their vertex normals.
    pub fn normal_agreement(mesh: &Mesh) -> f64 {
        let mut agree = 0usize;
        let mut total = 0usize;
        for t in mesh.indices.chunks_exact(3) {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| Vec3::from_array(mesh.positions[i as usize]).as_dvec3());
            let f = (b - a).cross(c - a);
            if f.length_squared() == 0.0 {
                continue;
            }
            let n: DVec3 = t
                .iter()
                .map(|&i| Vec3::from_array(mesh.normals[i as usize]).as_dvec3())
                .sum();
            total += 1;
            if f.dot(n) > 0.0 {
                agree += 1;
            }
        }
        agree as f64 / total.max(1) as f64
    }

    /// Asserts every normal is finite and unit length.
    pub fn assert_unit_normals(mesh: &Mesh) {
        for (i, n) in mesh.normals.iter().enumerate() {
            let v = Vec3::from_array(*n);
            assert!(v.is_finite() && (v.length() - 1.0).abs() < 1e-4, "normal {i} = {n:?}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad_mesh() -> Mesh {
        Mesh {
            positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
            normals: vec![[0.0, 0.0, 1.0]; 4],
            colors: vec![[0.0; 4]; 4],
            indices: vec![0, 1, 2, 0, 2, 3],
            ..Mesh::default()
        }
    }

    #[test]
    fn aabb_basics() {
        let b = Aabb {
            min: Vec3::new(-1.0, 0.0, 2.0),
            max: Vec3::new(1.0, 2.0, 4.0),
        };
        assert_eq!(b.center(), Vec3::new(0.0, 1.0, 3.0));
        assert!((b.radius() - 3f32.sqrt()).abs() < 1e-6);
        let c = b.corners();
        assert_eq!(c[0], b.min);
        assert_eq!(c[7], b.max);
        assert_eq!(c[1], Vec3::new(1.0, 0.0, 2.0));
        let huge = Aabb {
            min: Vec3::splat(-3e38),
            max: Vec3::splat(3e38),
        };
        assert_eq!(huge.center(), Vec3::ZERO);
    }

    #[test]
    fn bounds_ignore_non_finite_and_empty() {
        let mut m = quad_mesh();
        m.positions.push([f32::NAN, 5.0, 5.0]);
        let b = m.bounds();
        assert_eq!(b.min, Vec3::ZERO);
        assert_eq!(b.max, Vec3::new(1.0, 1.0, 0.0));
        let empty = Mesh::default().bounds();
        assert_eq!((empty.min, empty.max), (Vec3::ZERO, Vec3::ZERO));
    }

    #[test]
    fn validate_catches_each_invariant() {
        let good = quad_mesh();
        good.validate().unwrap();
        assert_eq!(good.triangle_count(), 2);

        let mut m = good.clone();
        m.indices[4] = 4;
        let e = m.validate().unwrap_err().to_string();
        assert!(e.contains("references vertex 4 but the mesh has 4 vertices"), "{e}");

        let mut m = good.clone();
        m.normals.pop();
        assert!(m.validate().is_err());
        let mut m = good.clone();
        m.colors.pop();
        assert!(m.validate().is_err());
        let mut m = good.clone();
        m.indices.pop();
        assert!(m.validate().is_err());
        let mut m = good.clone();
        m.positions[1][2] = f32::INFINITY;
        assert!(m.validate().is_err());
        let mut m = good.clone();
        m.normals[1] = [0.0, 0.0, 2.0];
        assert!(m.validate().is_err());
        let mut m = good.clone();
        m.colors[0][0] = f32::NAN;
        assert!(m.validate().is_err());
        // Paint textures: one per-vertex entry each, indices in range, textures valid.
        let mut t = good;
        t.uvs = vec![[0.0; 2]; 4];
        t.texture = vec![0, 0, NO_TEXTURE, 0];
        t.textures = vec![PaintTexture {
            width: 1,
            height: 1,
            texels: vec![[9; 4]],
            wrap: [Wrap::Repeat; 2],
            filter: Filter::Nearest,
        }];
        t.validate().unwrap();
        let mut m = t.clone();
        m.uvs.pop();
        assert!(m
            .validate()
            .unwrap_err()
            .to_string()
            .contains("3 texture coordinates for 4"));
        let mut m = t.clone();
        m.texture[1] = 1;
        assert!(m
            .validate()
            .unwrap_err()
            .to_string()
            .contains("vertex 1 has texture 1 but the mesh has 1"));
        let mut m = t;
        m.textures[0].texels.clear();
        assert!(m.validate().unwrap_err().to_string().contains("texture 0 is empty"));
    }

    #[test]
    fn smooth_normals_weld_and_fallback() {
        // Two triangles of a flat quad, split at the diagonal (duplicated vertices) plus an
        // isolated vertex and a degenerate triangle.
        let positions = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [5.0, 5.0, 5.0],
            [-0.0, 7.0, 0.0],
            [0.0, 7.0, 0.0],
        ];
        let indices = vec![0, 1, 2, 3, 4, 5, 7, 8, 7];
        let n = smooth_normals(&positions, &indices);
        for v in &n[..6] {
            assert_eq!(*v, [0.0, 0.0, 1.0]);
        }
        assert_eq!(n[6], [0.0, 1.0, 0.0]);
        assert_eq!(n[7], [0.0, 1.0, 0.0]);

        // Area weighting: a big and a small face meeting at a vertex.
        let positions = vec![
            [0.0, 0.0, 0.0],
            [10.0, 0.0, 0.0],
            [0.0, 10.0, 0.0], // big face, normal +z
            [0.0, 0.0, 1.0],  // small face in the xz plane, normal +y
        ];
        let indices = vec![0, 1, 2, 0, 3, 1];
        let n = smooth_normals(&positions, &indices);
        // (0, 10, 100) normalized: dominated by the big face.
        assert!(n[0][2] > 0.99 && n[0][1] > 0.09 && n[0][1] < 0.11, "{:?}", n[0]);
    }
}
