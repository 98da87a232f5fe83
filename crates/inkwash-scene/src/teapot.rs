//! The Newell teapot, tessellated from its 32 bicubic Bezier patches.

use glam::Vec3;

use crate::Mesh;

/// The patch data (z up, as published), embedded at build time.
const TEAPOT_DATA: &str = include_str!("../../../assets/newell_teapot.txt");

/// Subdivisions used by [`crate::load_scene`]`("teapot")`: 16 x 16 quads per patch, 16,256
/// triangles, a smooth silhouette at 1280x720.
pub const DEFAULT_TEAPOT_SUBDIVISIONS: u32 = 16;

/// One bicubic patch: 16 control points, row-major (`row * 4 + column`), already y-up.
type Patch = [Vec3; 16];

/// Parses the patch file format (see the header of `assets/newell_teapot.txt`): `#` comments,
/// the patch count, one line of 16 zero-based control-point indices per patch, the vertex count,
/// one `x y z` line per vertex. Returns the patches converted to y-up: `(x, y, z) -> (x, z, -y)`,
/// a proper rotation, so orientation is preserved.
fn parse_patches(text: &str) -> Result<Vec<Patch>, String> {
    let mut tokens = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.starts_with('#'))
        .flat_map(str::split_whitespace);
    let mut next = |what: &str| tokens.next().ok_or_else(|| format!("missing {what}"));
    let patch_count: usize = next("patch count")?.parse().map_err(|e| format!("patch count: {e}"))?;
    let mut indices = Vec::with_capacity(patch_count);
    for p in 0..patch_count {
        let mut idx = [0usize; 16];
        for i in &mut idx {
            *i = next("patch index")?.parse().map_err(|e| format!("patch {p}: {e}"))?;
        }
        indices.push(idx);
    }
    let vertex_count: usize = next("vertex count")?
        .parse()
        .map_err(|e| format!("vertex count: {e}"))?;
    let mut vertices = Vec::with_capacity(vertex_count);
    for v in 0..vertex_count {
        let mut c = [0f32; 3];
        for x in &mut c {
            *x = next("coordinate")?.parse().map_err(|e| format!("vertex {v}: {e}"))?;
        }
        vertices.push(Vec3::new(c[0], c[2], -c[1]));
    }
    indices
        .iter()
        .enumerate()
        .map(|(p, idx)| {
            let mut patch = [Vec3::ZERO; 16];
            for (dst, &i) in patch.iter_mut().zip(idx) {
                *dst = *vertices
                    .get(i)
                    .ok_or_else(|| format!("patch {p} references vertex {i} of {vertex_count}"))?;
            }
            Ok(patch)
        })
        .collect()
}

fn patches() -> Vec<Patch> {
    // The data is compiled in and covered by tests; failure here is a build defect.
    parse_patches(TEAPOT_DATA).expect("assets/newell_teapot.txt is malformed")
}

/// Cubic Bernstein basis at `t`.
fn bernstein(t: f32) -> [f32; 4] {
    let s = 1.0 - t;
    [s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t]
}

/// Derivative of the cubic Bernstein basis at `t`.
fn bernstein_d(t: f32) -> [f32; 4] {
    let s = 1.0 - t;
    [
        -3.0 * s * s,
        3.0 * s * s - 6.0 * t * s,
        6.0 * t * s - 3.0 * t * t,
        3.0 * t * t,
    ]
}

/// Position and partial derivatives at `(u, v)`; `u` runs along the rows (first index) and `v`
/// along the columns.
fn eval(patch: &Patch, u: f32, v: f32) -> (Vec3, Vec3, Vec3) {
    let (bu, du) = (bernstein(u), bernstein_d(u));
    let (bv, dv) = (bernstein(v), bernstein_d(v));
    let mut p = Vec3::ZERO;
    let mut pu = Vec3::ZERO;
    let mut pv = Vec3::ZERO;
    for i in 0..4 {
        for j in 0..4 {
            let c = patch[i * 4 + j];
            p += c * (bu[i] * bv[j]);
            pu += c * (du[i] * bv[j]);
            pv += c * (bu[i] * dv[j]);
        }
    }
    (p, pu, pv)
}

/// Largest distance of a control point from the first one: the patch's length scale.
fn extent(patch: &Patch) -> f32 {
    patch.iter().map(|p| p.distance(patch[0])).fold(0.0, f32::max)
}

/// The outward surface normal at `(u, v)`, if the derivatives there span a plane.
/// In the published data `dP/dv x dP/du` points out of the teapot.
///
/// A derivative counts as vanished below `1e-5 * extent`: on a collapsed row it is zero in exact
/// arithmetic but rounding noise in floating point, and its cross product would be noise too.
fn raw_normal(patch: &Patch, extent: f32, u: f32, v: f32) -> Option<Vec3> {
    let (_, pu, pv) = eval(patch, u, v);
    let eps = 1e-5 * extent;
    let n = pv.cross(pu);
    (pu.length() > eps && pv.length() > eps && n.length() > 1e-4 * pu.length() * pv.length())
        .then(|| n.normalize_or_zero())
        .filter(|n| *n != Vec3::ZERO && n.is_finite())
}

/// The normal at `(u, v)`, falling back, where a derivative vanishes (the collapsed rows at the
/// lid's top and the bottom's centre), to the limit normal approached from inside the patch.
fn normal(patch: &Patch, extent: f32, u: f32, v: f32) -> Vec3 {
    if let Some(n) = raw_normal(patch, extent, u, v) {
        return n;
    }
    let inward = |t: f32, d: f32| if t < 0.5 { t + d } else { t - d };
    for d in [1e-3, 1e-2, 5e-2] {
        for (uu, vv) in [(inward(u, d), v), (u, inward(v, d)), (inward(u, d), inward(v, d))] {
            if let Some(n) = raw_normal(patch, extent, uu, vv) {
                return n;
            }
        }
    }
    Vec3::Y
}

/// For a sample `(i, j)` of an `n x n` grid on a patch edge whose four control points coincide
/// (the lid's top, the bottom's centre), that exact point. Evaluating the basis there would
/// scatter the samples by rounding (3.15 vs 3.1500002) and leave sliver triangles of random
/// orientation instead of exactly degenerate ones, which are dropped.
fn collapsed_edge_point(patch: &Patch, i: usize, j: usize, n: usize) -> Option<Vec3> {
    let edges: [(bool, [usize; 4]); 4] = [
        (i == 0, [0, 1, 2, 3]),
        (i == n, [12, 13, 14, 15]),
        (j == 0, [0, 4, 8, 12]),
        (j == n, [3, 7, 11, 15]),
    ];
    edges
        .iter()
        .filter(|(on, _)| *on)
        .map(|(_, e)| e.map(|k| patch[k]))
        .find(|e| e.iter().all(|p| *p == e[0]))
        .map(|e| e[0])
}

/// The Newell teapot: 32 bicubic Bezier patches, each tessellated into
/// `subdivisions x subdivisions` quads (two triangles each; triangles that collapse at the lid's
/// top and the bottom's centre are dropped).
///
/// `subdivisions` is clamped to `1..=256`. The result is y-up, about 6.4 wide (spout to handle,
/// along x), 3.15 tall (y from 0 to 3.15) and 4 deep, standing on y = 0. Normals are analytic
/// (from the patch derivatives) and point outward; winding is counter-clockwise seen from
/// outside. All colours have alpha 0 (paint colour). Patch edges are not welded: each patch has
/// its own vertices, so creases between patches (lid/body, bottom/body) stay sharp.
pub fn teapot(subdivisions: u32) -> Mesh {
    let n = subdivisions.clamp(1, 256) as usize;
    let patches = patches();
    let per_patch = (n + 1) * (n + 1);
    let mut mesh = Mesh {
        positions: Vec::with_capacity(patches.len() * per_patch),
        normals: Vec::with_capacity(patches.len() * per_patch),
        colors: vec![[0.0; 4]; patches.len() * per_patch],
        indices: Vec::with_capacity(patches.len() * n * n * 6),
        ..Mesh::default()
    };
    for patch in &patches {
        let base = mesh.positions.len() as u32;
        let size = extent(patch);
        for i in 0..=n {
            let u = i as f32 / n as f32;
            for j in 0..=n {
                let v = j as f32 / n as f32;
                let p = collapsed_edge_point(patch, i, j, n).unwrap_or_else(|| eval(patch, u, v).0);
                mesh.positions.push(p.to_array());
                mesh.normals.push(normal(patch, size, u, v).to_array());
            }
        }
        let idx = |i: usize, j: usize| base + (i * (n + 1) + j) as u32;
        for i in 0..n {
            for j in 0..n {
                // Outward is dv x du, so (v, u) is the counter-clockwise parameter order.
                let a = idx(i, j);
                let b = idx(i, j + 1);
                let c = idx(i + 1, j + 1);
                let d = idx(i + 1, j);
                for tri in [[a, b, c], [a, c, d]] {
                    let [pa, pb, pc] = tri.map(|k| Vec3::from_array(mesh.positions[k as usize]));
                    if (pb - pa).cross(pc - pa) != Vec3::ZERO {
                        mesh.indices.extend_from_slice(&tri);
                    }
                }
            }
        }
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_util::*;

    #[test]
    fn data_has_32_patches_of_290_vertices() {
        let p = patches();
        assert_eq!(p.len(), 32);
        assert_eq!(
            TEAPOT_DATA.lines().filter(|l| !l.starts_with('#')).count(),
            1 + 32 + 1 + 290
        );
        assert!(parse_patches("2\n0 1").is_err());
        assert!(parse_patches("1\n0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 9\n1\n0 0 0").is_err());
    }

    #[test]
    fn teapot_shape_and_orientation() {
        let m = teapot(DEFAULT_TEAPOT_SUBDIVISIONS);
        m.validate().unwrap();
        assert_unit_normals(&m);
        let n = m.triangle_count();
        assert!((10_000..=20_000).contains(&n), "{n} triangles");
        let b = m.bounds();
        assert!(b.min.y.abs() < 1e-4, "{b:?}");
        assert!((b.max.y - 3.15).abs() < 1e-3, "{b:?}");
        assert!(b.min.x < -2.9 && b.max.x > 3.1, "{b:?}");
        assert!((b.max.z - 2.0).abs() < 0.01 && (b.min.z + 2.0).abs() < 0.01, "{b:?}");
        let vol = signed_volume(&m);
        // The body alone is a solid of revolution of roughly 30 cubic units.
        assert!(vol > 20.0 && vol < 45.0, "volume {vol}");
        let agree = normal_agreement(&m);
        assert_eq!(agree, 1.0, "vertex normals vs winding");
        assert!(m.colors.iter().all(|c| c[3] == 0.0));
    }

    #[test]
    fn teapot_normals_point_outward_at_known_places() {
        let m = teapot(8);
        let find = |pred: &dyn Fn(Vec3) -> bool| {
            m.positions
                .iter()
                .zip(&m.normals)
                .filter(|(p, _)| pred(Vec3::from_array(**p)))
                .map(|(_, n)| Vec3::from_array(*n))
                .collect::<Vec<_>>()
        };
        // Top of the lid knob: straight up.
        let top = find(&|p| (p.y - 3.15).abs() < 1e-4);
        assert!(!top.is_empty());
        for n in top {
            assert!(n.dot(Vec3::Y) > 0.999, "{n}");
        }
        // Centre of the bottom: straight down.
        let bottom = find(&|p| p.y.abs() < 1e-5 && p.x.abs() < 1e-5 && p.z.abs() < 1e-5);
        assert!(!bottom.is_empty());
        for n in bottom {
            assert!(n.dot(-Vec3::Y) > 0.999, "{n}");
        }
        // Around the widest part of the body (radius 2 at y = 0.9), facing +z: outward is +z,
        // tilted up above the equator and down below it.
        let mut side = 0;
        for (p, n) in m.positions.iter().zip(&m.normals) {
            let (p, n) = (Vec3::from_array(*p), Vec3::from_array(*n));
            if p.x.abs() < 1e-4 && p.z > 1.9 {
                side += 1;
                assert!(n.z > 0.85 && n.x.abs() < 1e-4, "{p}: {n}");
                assert!((p.y - 0.9).abs() < 1e-4 || (n.y > 0.0) == (p.y > 0.9), "{p}: {n}");
            }
        }
        assert!(side > 4);
    }

    #[test]
    fn teapot_any_subdivision_is_valid() {
        for s in [0, 1, 2, 3, 5] {
            let m = teapot(s);
            m.validate().unwrap();
            assert!(signed_volume(&m) > 0.0, "subdivisions {s}");
        }
    }
}
