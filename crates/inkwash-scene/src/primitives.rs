//! Analytic primitives: UV sphere and torus, and the two-material still life made of them.

use std::f32::consts::{PI, TAU};

use glam::Vec3;

use crate::Mesh;

/// Pushes the two triangles of the grid quad `(s0,t0) (s1,t0) (s1,t1) (s0,t1)`, given as vertex
/// indices, for a parametrisation whose `dP/ds x dP/dt` points outward (so they are
/// counter-clockwise from outside). Triangles with a repeated index (poles) are skipped.
fn push_quad(indices: &mut Vec<u32>, a: u32, b: u32, c: u32, d: u32) {
    for [x, y, z] in [[a, b, c], [a, c, d]] {
        if x != y && y != z && x != z {
            indices.extend_from_slice(&[x, y, z]);
        }
    }
}

/// A unit sphere centred at the origin, as a closed UV sphere.
///
/// `rings` latitude bands (clamped to `2..=4096`) and `segments` longitude slices (clamped to
/// `3..=4096`); one vertex at each pole, no duplicated seam, `2 * segments * (rings - 1)`
/// triangles. Normals equal the positions; winding is counter-clockwise from outside; colours
/// have alpha 0.
pub fn sphere(rings: u32, segments: u32) -> Mesh {
    let rings = rings.clamp(2, 4096);
    let segments = segments.clamp(3, 4096);
    let mut positions = vec![[0.0, 1.0, 0.0]];
    for i in 1..rings {
        let theta = PI * i as f32 / rings as f32;
        let (st, ct) = theta.sin_cos();
        for j in 0..segments {
            let phi = TAU * j as f32 / segments as f32;
            let (sp, cp) = phi.sin_cos();
            let p = Vec3::new(st * sp, ct, st * cp).normalize();
            positions.push(p.to_array());
        }
    }
    positions.push([0.0, -1.0, 0.0]);
    let bottom = positions.len() as u32 - 1;
    // Vertex of latitude row i (0 = north pole, rings = south pole), column j (wrapping).
    let vid = |i: u32, j: u32| -> u32 {
        if i == 0 {
            0
        } else if i == rings {
            bottom
        } else {
            1 + (i - 1) * segments + j % segments
        }
    };
    let mut indices = Vec::with_capacity(6 * (segments * (rings - 1)) as usize);
    // s = theta (southward), t = phi (eastward): dP/ds x dP/dt is outward.
    for i in 0..rings {
        for j in 0..segments {
            push_quad(&mut indices, vid(i, j), vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1));
        }
    }
    let n = positions.len();
    Mesh {
        normals: positions.clone(),
        positions,
        colors: vec![[0.0; 4]; n],
        indices,
        ..Mesh::default()
    }
}

/// A torus around the y axis, centred at the origin, lying in the xz plane.
///
/// `major_segments` steps around the y axis and `minor_segments` around the tube (each clamped to
/// `3..=4096`); `major_radius` is the distance from the centre to the tube's centre line and
/// `minor_radius` the tube's radius. Radii are used by magnitude; a non-finite radius falls back
/// to 1.0 (major) / 0.25 (minor). Expect `major_radius > minor_radius` for a torus that does not
/// intersect itself. No duplicated seams; `2 * major_segments * minor_segments` triangles;
/// analytic outward normals; counter-clockwise from outside; colours have alpha 0.
pub fn torus(major_segments: u32, minor_segments: u32, major_radius: f32, minor_radius: f32) -> Mesh {
    let big_m = major_segments.clamp(3, 4096);
    let small_m = minor_segments.clamp(3, 4096);
    let fix = |r: f32, default: f32| if r.is_finite() { r.abs() } else { default };
    let big_r = fix(major_radius, 1.0);
    let small_r = fix(minor_radius, 0.25);
    let count = (big_m * small_m) as usize;
    let mut positions = Vec::with_capacity(count);
    let mut normals = Vec::with_capacity(count);
    for i in 0..big_m {
        let phi = TAU * i as f32 / big_m as f32;
        let (sp, cp) = phi.sin_cos();
        let radial = Vec3::new(sp, 0.0, cp);
        for j in 0..small_m {
            let theta = TAU * j as f32 / small_m as f32;
            let (st, ct) = theta.sin_cos();
            let n = (radial * ct + Vec3::Y * st).normalize();
            positions.push((radial * big_r + n * small_r).to_array());
            normals.push(n.to_array());
        }
    }
    let vid = |i: u32, j: u32| (i % big_m) * small_m + j % small_m;
    let mut indices = Vec::with_capacity(6 * count);
    // s = phi (around y), t = theta (around the tube): dP/ds x dP/dt is outward.
    for i in 0..big_m {
        for j in 0..small_m {
            push_quad(&mut indices, vid(i, j), vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1));
        }
    }
    Mesh {
        positions,
        normals,
        colors: vec![[0.0; 4]; count],
        indices,
        ..Mesh::default()
    }
}

/// The material names of [`still_life`]: the sphere's and the torus's.
pub const STILL_LIFE_MATERIALS: [&str; 2] = ["apple", "ring"];

/// A small scene of two objects with two materials, for art direction per material: a red
/// sphere (material `apple`, radius 0.8) resting in front of a blue torus (material `ring`,
/// tilted 60° towards the viewer), overlapping on the screen so that the two materials meet
/// along a boundary. Each object keeps its own colour (alpha 1, as an MTL `Kd`).
pub fn still_life() -> Mesh {
    let apple = sphere(32, 64);
    let ring = torus(96, 32, 1.0, 0.3);
    let tilt = glam::Mat3::from_rotation_x(60f32.to_radians());
    let mut mesh = Mesh {
        materials: STILL_LIFE_MATERIALS.map(String::from).to_vec(),
        ..Mesh::default()
    };
    let parts = [
        (
            apple,
            glam::Mat3::from_diagonal(Vec3::splat(0.8)),
            Vec3::new(-0.55, -0.25, 0.45),
            [0.80, 0.30, 0.22],
        ),
        (ring, tilt, Vec3::new(0.45, 0.2, -0.3), [0.26, 0.42, 0.76]),
    ];
    for (material, (part, m, at, kd)) in parts.into_iter().enumerate() {
        let base = mesh.positions.len() as u32;
        // A rotation and a uniform scale: the normal matrix is the rotation itself.
        let rotation = glam::Mat3::from_cols(m.x_axis.normalize(), m.y_axis.normalize(), m.z_axis.normalize());
        for (p, n) in part.positions.iter().zip(&part.normals) {
            mesh.positions.push((m * Vec3::from_array(*p) + at).to_array());
            mesh.normals
                .push((rotation * Vec3::from_array(*n)).normalize().to_array());
            mesh.colors.push([kd[0], kd[1], kd[2], 1.0]);
            mesh.material.push(material as u32);
        }
        mesh.indices.extend(part.indices.iter().map(|i| i + base));
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_util::*;

    #[test]
    fn still_life_has_two_materials() {
        let m = still_life();
        m.validate().unwrap();
        assert_unit_normals(&m);
        assert_eq!(normal_agreement(&m), 1.0);
        assert_eq!(m.materials, ["apple", "ring"]);
        assert_eq!(m.material.len(), m.positions.len());
        for t in m.indices.chunks_exact(3) {
            let k = m.material[t[0] as usize];
            assert!(t.iter().all(|&i| m.material[i as usize] == k));
        }
        assert!(m.material.contains(&0) && m.material.contains(&1));
    }

    #[test]
    fn sphere_is_closed_outward_unit() {
        for (r, s) in [(48, 96), (2, 3), (0, 0), (7, 5)] {
            let m = sphere(r, s);
            m.validate().unwrap();
            assert_unit_normals(&m);
            let (r, s) = (r.max(2) as usize, s.max(3) as usize);
            assert_eq!(m.triangle_count(), 2 * s * (r - 1));
            assert_eq!(normal_agreement(&m), 1.0);
            assert!(signed_volume(&m) > 0.0);
            for (p, n) in m.positions.iter().zip(&m.normals) {
                assert!((Vec3::from_array(*p).length() - 1.0).abs() < 1e-5);
                assert_eq!(p, n);
            }
        }
        let m = sphere(48, 96);
        let vol = signed_volume(&m);
        let exact = 4.0 / 3.0 * std::f64::consts::PI;
        assert!((vol - exact).abs() / exact < 0.01, "{vol}");
        let b = m.bounds();
        assert!((b.max.y - 1.0).abs() < 1e-6 && (b.min.y + 1.0).abs() < 1e-6);
    }

    #[test]
    fn torus_is_closed_outward_unit() {
        for (a, b) in [(96, 48), (3, 3), (1, 1)] {
            let m = torus(a, b, 1.0, 0.35);
            m.validate().unwrap();
            assert_unit_normals(&m);
            assert_eq!(m.triangle_count(), 2 * a.max(3) as usize * b.max(3) as usize);
            assert_eq!(normal_agreement(&m), 1.0);
            assert!(signed_volume(&m) > 0.0);
        }
        let m = torus(96, 48, 1.0, 0.35);
        let vol = signed_volume(&m);
        let exact = 2.0 * std::f64::consts::PI.powi(2) * 1.0 * 0.35f64.powi(2);
        assert!((vol - exact).abs() / exact < 0.01, "{vol} vs {exact}");
        let b = m.bounds();
        assert!((b.max.y - 0.35).abs() < 1e-5 && (b.max.x - 1.35).abs() < 1e-5, "{b:?}");
        // Negative and non-finite radii still give a valid outward mesh.
        let m = torus(8, 8, -2.0, f32::NAN);
        m.validate().unwrap();
        assert!(signed_volume(&m) > 0.0);
    }
}
