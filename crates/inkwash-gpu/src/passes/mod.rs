//! The passes: the post passes derived from the pass registry ([`post`]: one layout
//! convention, one encoder), the modules with code of their own (the geometry pass, the
//! object-space pigment binding, the fused kernels, the output copy), the bind group layouts
//! as data ([`PassLayout`]) and the uniform blocks as `#[repr(C)]` structs.
//!
//! | module | shader | CPU mirror |
//! |---|---|---|
//! | [`geometry`] | `shaders/geometry.wgsl` | `inkwash_math::geometry` (+ `raster`) |
//! | [`post`] | `shaders/<pass>.wgsl` of every post pass of `inkwash_math::registry` | `inkwash_math::<pass>` |
//! | [`pigment`] | (the object-space binding of `shaders/pigment.wgsl`) | `inkwash_math::pigment::ObjectFrame` |
//! | [`fused`] | `shaders/fused.wgsl`, `fused_compute.wgsl` (and `wobble.wgsl`'s `fs_with_intensity`) | `inkwash_math::reference::post_process` |
//! | [`copy`] | `shaders/copy.wgsl` | the final clamp of `post_process` / the copy floor |
//! | [`material`] | `shaders/material.wgsl` | `inkwash_math::material::compose` |
//!
//! [`LAYOUTS`] lists every layout, so the verification tooling can check naga's reflection
//! of each module against exactly what [`Pipelines`] creates.
//!
//! Beside the pass modules: `layouts` (the bind group layouts as data), `uniforms` (the
//! uniform blocks and the `ENABLE_*` bits), `pipelines` (the pipeline cache and overrides)
//! and `encoding` (bind groups, recording render and compute passes), all re-exported here.

pub mod copy;
pub mod fused;
pub mod geometry;
pub mod material;
pub mod pigment;
pub mod post;

mod encoding;
mod layouts;
mod pipelines;
mod uniforms;

pub(crate) use encoding::*;
pub use layouts::*;
pub use pipelines::*;
pub use uniforms::*;

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::shader;
use inkwash_math::post::PostParams;
use inkwash_math::registry;
use std::collections::HashMap;

/// A pixel rectangle `[x0, y0, x1, y1]` (`[x0, x1) × [y0, y1)`), as
/// `inkwash_math::raster::projected_bounds` returns.
pub type Rect = [u32; 4];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_sizes_match_wgsl() {
        assert_eq!(std::mem::size_of::<geometry::GeometryUniforms>(), 240);
    }

    /// The post uniform block's Rust layout is naga's layout of the generated WGSL struct:
    /// the same members in the same order at the same offsets, and the same size; and the
    /// bytes written for each member are its value.
    #[test]
    fn post_uniform_layout_is_nagas() {
        let c = shader::compose_builtin("edge.wgsl").unwrap();
        let caps = shader::naga_capabilities(wgpu::Features::empty());
        let (module, _) = shader::validate(&c, caps).unwrap_or_else(|d| panic!("{}", d.rendered));
        let (members, span) = module
            .types
            .iter()
            .find_map(|(_, t)| match (&t.name, &t.inner) {
                (Some(n), naga::TypeInner::Struct { members, span }) if n == "PostUniforms" => {
                    Some((members.clone(), *span))
                }
                _ => None,
            })
            .expect("struct PostUniforms");
        assert_eq!(u64::from(span), POST_UNIFORMS_SIZE);
        let layout = post_uniform_layout();
        assert_eq!(members.len(), layout.len());
        for (m, (i, offset)) in members.iter().zip(layout) {
            let name = inkwash_math::params::POST_UNIFORM_FIELDS
                .get(i)
                .map_or("enabled", |f| f.0);
            assert_eq!((m.name.as_deref(), m.offset), (Some(name), offset));
        }
        let p = PostParams::<f32>::new(&inkwash_math::Params::default());
        let bytes = PostUniforms::new(&p, 0xabcd).bytes().to_vec();
        assert_eq!(bytes.len() as u64, POST_UNIFORMS_SIZE);
        let word = |o: u32| u32::from_le_bytes(bytes[o as usize..o as usize + 4].try_into().unwrap());
        let (_, enabled_at) = *post_uniform_layout().last().unwrap();
        assert_eq!(word(enabled_at), 0xabcd);
        let fields = inkwash_math::params::POST_UNIFORM_FIELDS;
        let (_, at) = post_uniform_layout()
            .into_iter()
            .find(|&(i, _)| fields.get(i).is_some_and(|f| f.0 == "wobble"))
            .expect("the wobble D");
        assert_eq!(f32::from_bits(word(at)), p.wobble);
    }

    /// The reflection check in miniature: every binding the Rust side creates exists in the
    /// module with the same group/binding and name, every global of the module is declared
    /// here, and every entry point named here exists.
    #[test]
    fn layouts_match_naga_reflection() {
        let caps = shader::naga_capabilities(wgpu::Features::TIMESTAMP_QUERY);
        for layout in LAYOUTS.iter() {
            let c = shader::compose_builtin(layout.file).unwrap();
            let (module, _) = shader::validate(&c, caps).unwrap_or_else(|d| panic!("{}", d.rendered));
            let mut globals: Vec<(u32, String, bool)> = module
                .global_variables
                .iter()
                .filter_map(|(_, g)| {
                    let rb = g.binding.as_ref()?;
                    assert_eq!(rb.group, 0, "{}: {:?}", layout.file, g.name);
                    let is_uniform = g.space == naga::AddressSpace::Uniform;
                    Some((rb.binding, g.name.clone().unwrap_or_default(), is_uniform))
                })
                .collect();
            globals.sort();
            let mut ours: Vec<(u32, String, bool)> = layout
                .bindings
                .iter()
                .map(|b| {
                    (
                        b.binding,
                        b.name.to_string(),
                        matches!(b.kind, BindingKind::Uniform { .. }),
                    )
                })
                .collect();
            ours.sort();
            assert_eq!(globals, ours, "{}: naga (left) vs Rust layout (right)", layout.file);
            let entries: Vec<&str> = module.entry_points.iter().map(|e| e.name.as_str()).collect();
            assert!(entries.contains(&layout.vertex_entry), "{}: {entries:?}", layout.file);
            for f in layout.fragment_entries {
                assert!(entries.contains(f), "{}: {f} not in {entries:?}", layout.file);
            }
        }
    }

    /// The same reflection check for the compute modules: sampled bindings, the region
    /// uniform and the storage textures, and the entry point.
    #[test]
    fn compute_layouts_match_naga_reflection() {
        let caps = shader::naga_capabilities(wgpu::Features::TIMESTAMP_QUERY);
        for layout in COMPUTE_LAYOUTS {
            let c = shader::compose_builtin(layout.file).unwrap();
            assert!(c.source.contains(DECLARED_STORAGE_FORMAT), "{}", layout.file);
            let (module, _) = shader::validate(&c, caps).unwrap_or_else(|d| panic!("{}", d.rendered));
            let mut globals: Vec<(u32, String)> = module
                .global_variables
                .iter()
                .filter_map(|(_, g)| Some((g.binding.as_ref()?.binding, g.name.clone().unwrap_or_default())))
                .collect();
            globals.sort();
            let mut ours: Vec<(u32, String)> = layout
                .bindings
                .iter()
                .map(|b| (b.binding, b.name.to_string()))
                .chain(layout.storage_textures.iter().map(|&(b, n)| (b, n.to_string())))
                .collect();
            ours.sort();
            assert_eq!(globals, ours, "{}", layout.file);
            let ep = module
                .entry_points
                .iter()
                .find(|e| e.name == layout.entry)
                .unwrap_or_else(|| panic!("{}: no {}", layout.file, layout.entry));
            assert_eq!(
                (ep.workgroup_size[0], ep.workgroup_size[1]),
                layout.workgroup_size,
                "{}",
                layout.file
            );
            for f in [wgpu::TextureFormat::Rgba8Unorm, wgpu::TextureFormat::Rgba32Float] {
                let mut v = c.clone();
                v.source = storage_format_source(&c.source, f);
                shader::validate(&v, caps).unwrap_or_else(|d| panic!("{f:?}: {}", d.rendered));
            }
        }
    }

    /// `repeat_texel` in common.wgsl avoids integer division: two reductions by a float
    /// quotient, then one fix-up each way. Replayed here in f32 with every quotient perturbed
    /// by up to ±3 ULP (Vulkan allows 2.5 ULP for division), it equals `rem_euclid` for
    /// |i| ≤ 2^23 + 2 and every texture size tried up to 65536.
    #[test]
    fn repeat_texel_without_division_is_exact() {
        fn div(a: i32, m: i32, ulps: i32) -> i32 {
            let q = a as f32 / m as f32;
            let q = if q == 0.0 {
                q
            } else {
                f32::from_bits((q.to_bits() as i32 + ulps) as u32)
            };
            q.floor() as i32
        }
        fn wgsl_repeat(i: i32, n: u32, (u0, u1): (i32, i32)) -> u32 {
            let m = n as i32;
            let r0 = i - div(i, m, u0) * m;
            let r1 = r0 - div(r0, m, u1) * m;
            let r2 = if r1 < 0 { r1 + m } else { r1 };
            (if r2 >= m { r2 - m } else { r2 }) as u32
        }
        let lim = (1 << 23) + 2;
        let mut is: Vec<i32> = (-600..600).collect();
        for k in 0..2000 {
            let v = (k * 4201) % lim;
            is.extend([v, -v, lim - k, -(lim - k)]);
        }
        for n in (1..=70).chain([127, 255, 256, 1000, 1023, 1920, 4096, 8191, 8192, 16384, 65535, 65536]) {
            for &i in &is {
                for ulps in [(-3, -3), (-3, 3), (0, 0), (3, -3), (3, 3), (-1, 1)] {
                    assert_eq!(
                        wgsl_repeat(i, n, ulps),
                        i.rem_euclid(n as i32) as u32,
                        "i {i} n {n} ulps {ulps:?}"
                    );
                }
            }
        }
    }
}
