//! The geometry pass, shading isolated from rasterisation: the GPU renders a mesh with the
//! G-buffer on, and every covered pixel's colour is checked against
//! `inkwash_math::geometry::shade` re-run on the GPU's OWN interpolated normal and position
//! (`geometry.normal`, `geometry.position`, both `rgba32float`). Coverage differences
//! between rasterisers therefore cannot matter; uncovered pixels must be blank paper.
//!
//! A case may carry one or two paint textures (random texels, wrap modes and filter; uvs an
//! affine function of the positions, sometimes far outside [0, 1]; with two, the vertices
//! take texture 0, 1 or none in turn): the GPU's own uv and texture (`geometry.uv`) are then
//! re-sampled too (`geometry::paint_color`).
//!
//! The same case is then drawn by the geometry pass's other fragment entries, the ones the
//! frames use without the G-buffer (`fs_color`, the default; `fs_object`) and with it and
//! the object position (`fs_main_object`, where the device fits its targets): each must
//! shade every covered pixel within `fs_main`'s acceptance, with alpha 1 and the same
//! coverage. And once with the depth split over two half floats (`fs_depth_split`, GL's
//! depth copy, on any device): texel for texel what `DepthCopy::SplitF16` makes of the depth.
//!
//! The oracle, `shade` in interval arithmetic, is [`super::shade`]; the texture sample's is
//! [`super::shade::paint_candidates`].

use std::fmt;

use anyhow::{bail, Result};
use glam::DMat4;
use inkwash_gpu::{FusedKernel, IntermediateFormat};
use inkwash_math::geometry::{paint_color, shade, Filter, PaintTexture, ShadeParams, Wrap, NO_TEXTURE};
use inkwash_math::raster::{RasterParams, Triangles};
use inkwash_math::{Params, Style};
use proptest::prelude::*;
use proptest::sample::select;

use super::codec::{Dec, Enc};
use super::value::V;
use super::{Gpu, Mismatch, Texel};

pub use super::shade::{shade_candidates, INTERP_REL};

/// One geometry case.
#[derive(Clone)]
pub struct GeoCase {
    /// The colour target's format.
    pub format: IntermediateFormat,
    /// Target size.
    pub width: u32,
    /// Target size.
    pub height: u32,
    /// Vertex positions.
    pub positions: Vec<[f32; 3]>,
    /// Vertex normals (any length, zero included).
    pub normals: Vec<[f32; 3]>,
    /// The one vertex colour of every vertex (alpha 0: the paint colour; 1: its own; between:
    /// a blend; outside [0, 1]: clamped).
    pub vertex_color: [f32; 4],
    /// Triangle list.
    pub indices: Vec<u32>,
    /// World → view.
    pub view: DMat4,
    /// View → clip.
    pub proj: DMat4,
    /// Back-face culling.
    pub cull: bool,
    /// Shading parameters (post parameters are the identity: not part of this check).
    pub params: Params,
    /// Paint textures, and each vertex's uv.
    pub paint: Option<Paint>,
}

/// The paint textures of a [`GeoCase`].
#[derive(Clone, Debug)]
pub struct Paint {
    /// One or two textures.
    pub textures: Vec<PaintTexture>,
    /// Each vertex's uv.
    pub uvs: Vec<[f32; 2]>,
}

impl Paint {
    /// Vertex `i`'s texture: 0 with one texture; 0, 1 or none in turn with two.
    pub fn texture_of(&self, i: usize) -> u32 {
        if self.textures.len() < 2 {
            0
        } else {
            [0, 1, NO_TEXTURE][i % 3]
        }
    }
}

const WRAPS: [Wrap; 3] = [Wrap::Repeat, Wrap::Mirror, Wrap::Clamp];

impl fmt::Debug for GeoCase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = &self.params;
        writeln!(
            f,
            "geometry pass, {} colour target, {}×{}, {} triangle(s), cull {}",
            self.format.name(),
            self.width,
            self.height,
            self.indices.len() / 3,
            self.cull
        )?;
        writeln!(
            f,
            "  params: style {}, color {:?}, light {:?}, cel_thresholds {:?}, cel_scales {:?}, silhouette_width {:?}, ink_darkness {:?}",
            p.style.name(),
            p.color,
            p.light,
            p.cel_thresholds,
            p.cel_scales,
            p.silhouette_width,
            p.ink_darkness
        )?;
        writeln!(f, "  vertex colour {:?}", self.vertex_color)?;
        if let Some(paint) = &self.paint {
            for (i, t) in paint.textures.iter().enumerate() {
                writeln!(
                    f,
                    "  paint texture {i}: {}×{}, wrap {:?}, {:?}, texels {:?}",
                    t.width, t.height, t.wrap, t.filter, t.texels
                )?;
            }
            if paint.uvs.len() <= 24 {
                let tex: Vec<u32> = (0..paint.uvs.len()).map(|i| paint.texture_of(i)).collect();
                writeln!(f, "  uvs {:?}, textures {tex:?}", paint.uvs)?;
            }
        }
        if self.positions.len() <= 24 {
            for (i, (p, n)) in self.positions.iter().zip(&self.normals).enumerate() {
                writeln!(f, "  v{i}: position {p:?} normal {n:?}")?;
            }
            writeln!(f, "  indices {:?}", self.indices)?;
        }
        writeln!(
            f,
            "  view {:?}\n  proj {:?}",
            self.view.to_cols_array(),
            self.proj.to_cols_array()
        )
    }
}

impl GeoCase {
    /// The replay token.
    pub fn encode(&self) -> String {
        let mut e = Enc::default();
        e.u8(IntermediateFormat::ALL
            .iter()
            .position(|f| *f == self.format)
            .unwrap_or(0) as u8);
        e.u32(self.width);
        e.u32(self.height);
        e.u32(self.positions.len() as u32);
        for (p, n) in self.positions.iter().zip(&self.normals) {
            for v in p.iter().chain(n) {
                e.f32(*v);
            }
        }
        for v in self.vertex_color {
            e.f32(v);
        }
        e.u32(self.indices.len() as u32);
        for i in &self.indices {
            e.u32(*i);
        }
        for v in self.view.to_cols_array().iter().chain(&self.proj.to_cols_array()) {
            e.f64(*v);
        }
        e.u8(u8::from(self.cull));
        let p = &self.params;
        e.u8(u8::from(p.style == Style::Ink));
        for v in p
            .color
            .iter()
            .chain(&p.light)
            .chain(&p.cel_thresholds)
            .chain(&p.cel_scales)
            .chain([&p.silhouette_width, &p.ink_darkness])
        {
            e.f32(*v);
        }
        e.u8(self.paint.as_ref().map_or(0, |p| p.textures.len() as u8));
        if let Some(paint) = &self.paint {
            for t in &paint.textures {
                e.u32(t.width);
                e.u32(t.height);
                for c in t.texels.iter().flatten() {
                    e.u8(*c);
                }
                for w in t.wrap {
                    e.u8(WRAPS.iter().position(|x| *x == w).unwrap_or(0) as u8);
                }
                e.u8(u8::from(t.filter == Filter::Linear));
            }
            for v in paint.uvs.iter().flatten() {
                e.f32(*v);
            }
        }
        e.token("geometry")
    }

    /// Smaller variants for the final greedy reduction: one triangle fewer, a smaller target.
    pub fn reductions(&self) -> Vec<GeoCase> {
        let mut v = Vec::new();
        let tris = self.indices.len() / 3;
        if tris > 1 && tris <= 64 {
            for t in 0..tris {
                let mut c = self.clone();
                c.indices.drain(3 * t..3 * t + 3);
                v.push(c);
            }
        }
        for (w, h) in [
            (self.width.div_ceil(2), self.height),
            (self.width, self.height.div_ceil(2)),
        ] {
            if (w, h) != (self.width, self.height) {
                v.push(GeoCase {
                    width: w,
                    height: h,
                    ..self.clone()
                });
            }
        }
        v
    }

    /// Reads a token written by [`GeoCase::encode`].
    pub fn decode(d: &mut Dec) -> Result<GeoCase> {
        let format = *IntermediateFormat::ALL
            .get(d.u8()? as usize)
            .ok_or_else(|| anyhow::anyhow!("replay token: bad format"))?;
        let (width, height) = (d.u32()?, d.u32()?);
        if width == 0 || height == 0 || width > 4096 || height > 4096 {
            bail!("replay token: bad size");
        }
        let nv = d.u32()? as usize;
        if nv > 1 << 20 {
            bail!("replay token: too many vertices");
        }
        let (mut positions, mut normals) = (Vec::new(), Vec::new());
        for _ in 0..nv {
            positions.push([d.f32()?, d.f32()?, d.f32()?]);
            normals.push([d.f32()?, d.f32()?, d.f32()?]);
        }
        let vertex_color = [d.f32()?, d.f32()?, d.f32()?, d.f32()?];
        let ni = d.u32()? as usize;
        if ni > 1 << 22 {
            bail!("replay token: too many indices");
        }
        let mut indices = Vec::new();
        for _ in 0..ni {
            indices.push(d.u32()?);
        }
        let mut m = [0f64; 32];
        for v in &mut m {
            *v = d.f64()?;
        }
        let cull = d.u8()? == 1;
        let ink = d.u8()? == 1;
        let mut f = [0f32; 15];
        for v in &mut f {
            *v = d.f32()?;
        }
        // Tokens from before paint textures end here.
        let ntex = if d.at_end() { 0 } else { d.u8()? };
        let paint = if ntex > 0 {
            if ntex > 2 {
                bail!("replay token: {ntex} textures");
            }
            let mut textures = Vec::new();
            for _ in 0..ntex {
                let (w, h) = (d.u32()?, d.u32()?);
                if w == 0 || h == 0 || w > 64 || h > 64 {
                    bail!("replay token: bad texture size");
                }
                let mut texels = Vec::new();
                for _ in 0..w * h {
                    texels.push([d.u8()?, d.u8()?, d.u8()?, d.u8()?]);
                }
                let wrap = [d.u8()?, d.u8()?].map(|i| WRAPS[usize::from(i) % 3]);
                let filter = if d.u8()? == 1 { Filter::Linear } else { Filter::Nearest };
                textures.push(PaintTexture {
                    width: w,
                    height: h,
                    texels,
                    wrap,
                    filter,
                });
            }
            let mut uvs = Vec::new();
            for _ in 0..nv {
                uvs.push([d.f32()?, d.f32()?]);
            }
            Some(Paint { textures, uvs })
        } else {
            None
        };
        d.finish()?;
        let mut view = [0f64; 16];
        view.copy_from_slice(&m[..16]);
        let mut proj = [0f64; 16];
        proj.copy_from_slice(&m[16..]);
        Ok(GeoCase {
            format,
            width,
            height,
            positions,
            normals,
            vertex_color,
            indices,
            view: DMat4::from_cols_array(&view),
            proj: DMat4::from_cols_array(&proj),
            cull,
            params: Params {
                style: if ink { Style::Ink } else { Style::Watercolour },
                color: [f[0], f[1], f[2]],
                light: [f[3], f[4], f[5]],
                cel_thresholds: [f[6], f[7], f[8]],
                cel_scales: [f[9], f[10], f[11], f[12]],
                silhouette_width: f[13],
                ink_darkness: f[14],
                ..Params::default()
            }
            .with_identity_post(),
            paint,
        })
    }
}

/// What [`paint`] draws: the textures, the uv's affine coefficients, the colour-owning flag.
type PaintDraw = (Vec<PaintTexture>, [[f32; 4]; 2], bool);

/// One or two paint textures of 1–5 × 1–5 random texels, with random wraps and filter, and
/// the coefficients of the uv's affine map from the position: `u = a·x + b·y + c·z + d` (then
/// v); and whether the vertex colour is made the vertices' own (alpha 1) so that the texture
/// shows (3 in 4: with alpha 0 it is multiplied into a colour the shading does not use).
fn paint() -> BoxedStrategy<Option<PaintDraw>> {
    let coefficient = prop_oneof![4 => -3.0f32..3.0, 1 => Just(0.0f32)];
    let offset = prop_oneof![
        3 => -2.0f32..2.0,
        1 => select(vec![0.0f32, 0.5, -1.0, 1e4, -3e5]),
        // Beyond ±COORD_LIMIT / size: the clamp of q, both ends.
        1 => select(vec![1e7f32, 1e9, -2e7, -1e9]),
    ];
    let affine = (coefficient.clone(), coefficient.clone(), coefficient, offset).prop_map(|(a, b, c, d)| [a, b, c, d]);
    let texture = (1u32..=5, 1u32..=5).prop_flat_map(|(w, h)| {
        (
            Just((w, h)),
            proptest::collection::vec(any::<[u8; 4]>(), (w * h) as usize),
            (0usize..3, 0usize..3),
            any::<bool>(),
        )
    });
    let shows = || prop_oneof![3 => Just(true), 1 => Just(false)];
    let texture = texture.prop_map(|((w, h), texels, (ws, wt), linear)| PaintTexture {
        width: w,
        height: h,
        texels,
        wrap: [WRAPS[ws], WRAPS[wt]],
        filter: if linear { Filter::Linear } else { Filter::Nearest },
    });
    prop_oneof![
        2 => Just(None),
        1 => (proptest::collection::vec(texture.clone(), 1), [affine.clone(), affine.clone()], shows())
            .prop_map(Some),
        1 => (proptest::collection::vec(texture, 2), [affine.clone(), affine], shows()).prop_map(Some),
    ]
    .boxed()
}

#[derive(Clone, Debug)]
struct Mesh {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    indices: Vec<u32>,
    view: DMat4,
    proj: DMat4,
    /// The first triangle's normal when it is flat (its N·L is a threshold candidate).
    flat_normal: Option<[f32; 3]>,
    /// An axis-aligned quad ([`axis`]) and its normal: the light and thresholds are then
    /// chosen so that N·L is exactly a threshold.
    axis: Option<[f32; 3]>,
}

impl Mesh {
    /// An empty mesh in NDC (identity view and projection), with `axis` as [`Mesh::axis`].
    fn ndc(axis: Option<[f32; 3]>) -> Mesh {
        Mesh {
            positions: Vec::new(),
            normals: Vec::new(),
            indices: Vec::new(),
            view: DMat4::IDENTITY,
            proj: DMat4::IDENTITY,
            flat_normal: None,
            axis,
        }
    }
}

fn normal() -> BoxedStrategy<[f32; 3]> {
    let dir = (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0);
    prop_oneof![
        6 => dir.clone().prop_map(|(x, y, z)| [x, y, z]),
        1 => (dir, select(vec![1e-3f32, 1e3, 1e-20, 1e20])).prop_map(|((x, y, z), s)| [x * s, y * s, z * s]),
        2 => Just([0.0f32; 3]),
        1 => select(vec![[0.0f32, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]),
        // |n|² = 1.0005·10³⁰, just above PARAM_LIMIT: normalize_or must fall back.
        1 => Just([1.00025e15f32, 0.0, 0.0]),
    ]
    .boxed()
}

/// A soup of 1–6 triangles in NDC (identity view and projection, no perspective), flat or
/// smooth normals.
fn soup() -> BoxedStrategy<Mesh> {
    let vertex = (-1.3f32..1.3, -1.3f32..1.3, 0.02f32..0.98).prop_map(|(x, y, z)| [x, y, z]);
    let tri = (
        [vertex.clone(), vertex.clone(), vertex],
        any::<bool>(),
        [normal(), normal(), normal()],
    );
    proptest::collection::vec(tri, 1..=6)
        .prop_map(|tris| {
            let mut m = Mesh::ndc(None);
            for (k, (ps, flat, ns)) in tris.into_iter().enumerate() {
                for j in 0..3 {
                    m.indices.push(m.positions.len() as u32);
                    m.positions.push(ps[j]);
                    m.normals.push(if flat { ns[0] } else { ns[j] });
                }
                if k == 0 && flat {
                    m.flat_normal = Some(ns[0]);
                }
            }
            m
        })
        .boxed()
}

/// A sphere or torus seen by a framed, orbited perspective camera.
fn primitive(aspect: f32) -> BoxedStrategy<Mesh> {
    (any::<bool>(), 3u32..10, 3u32..14, -3.2f32..3.2, -1.4f32..1.4)
        .prop_map(move |(torus, a, b, yaw, pitch)| {
            let mesh = if torus {
                inkwash_scene::torus(a + 3, b, 1.0, 0.35)
            } else {
                inkwash_scene::sphere(a, b)
            };
            let mut cam = inkwash_scene::framed_camera(&mesh, aspect);
            cam.orbit(yaw, pitch);
            Mesh {
                positions: mesh.positions.clone(),
                normals: mesh.normals.clone(),
                indices: mesh.indices.clone(),
                view: cam.view().as_dmat4(),
                proj: cam.proj(aspect).as_dmat4(),
                flat_normal: None,
                axis: None,
            }
        })
        .boxed()
}

/// A quad filling the viewport (both windings, so culling leaves one) with one axis-aligned
/// or zero normal. With an axis-aligned light, N·L (or, for the zero normal, L·fallback) is
/// then exactly 0 or 1 on any conforming device where it is a sum of exact products.
fn axis() -> BoxedStrategy<Mesh> {
    // The zero normal and one whose |n|² = 1.0005·10³⁰ just exceeds PARAM_LIMIT take the
    // fallback (0, 0, 1).
    select(vec![
        [1.0f32, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [-1.0, 0.0, 0.0],
        [0.0; 3],
        [0.0; 3],
        [1.00025e15, 0.0, 0.0],
        // |n|² is exactly f32(PARAM_LIMIT) (3637² + 64² + 55² = 13234890, times 2⁷⁶, every
        // square and partial sum an f32): `len² < PARAM_LIMIT` is false, so the fallback.
        [999730947555328.0, 17592186044416.0, 15118284881920.0],
    ])
    .prop_map(|n| {
        let q = [
            [-1.0f32, -1.0, 0.5],
            [1.0, -1.0, 0.5],
            [1.0, 1.0, 0.5],
            [-1.0, 1.0, 0.5],
        ];
        let tris: [[usize; 3]; 4] = [[0, 1, 2], [0, 2, 3], [0, 2, 1], [0, 3, 2]];
        let mut m = Mesh::ndc(Some(n));
        for t in tris {
            for j in t {
                m.indices.push(m.positions.len() as u32);
                m.positions.push(q[j]);
                m.normals.push(n);
            }
        }
        m
    })
    .boxed()
}

fn unit() -> BoxedStrategy<f32> {
    prop_oneof![
        2 => Just(0.0f32),
        2 => Just(1.0f32),
        6 => 0.0f32..=1.0,
        1 => -0.5f32..1.5,
    ]
    .boxed()
}

/// The cases, on the given formats.
pub fn strategy(formats: Vec<IntermediateFormat>) -> BoxedStrategy<GeoCase> {
    (select(formats), super::gen::size())
        .prop_flat_map(|(format, (w, h))| {
            let aspect = w as f32 / h as f32;
            let mesh = prop_oneof![2 => soup(), 2 => primitive(aspect), 3 => axis()];
            let params = (
                any::<bool>(),
                (unit(), unit(), unit()),
                super::gen::direction(),
                ((-1.2f32..1.2), (-1.2f32..1.2), (-1.2f32..1.2)),
                (0.0f32..1.5, 0.0f32..1.5, 0.0f32..1.5, 0.0f32..1.5),
                prop_oneof![
                    4 => 0.05f32..1.0,
                    1 => select(vec![0.0f32, 1e-6, 2e-6, 1e-3, 10.0, f32::NAN, -1.0])
                ],
                prop_oneof![4 => 0.0f32..=1.0, 1 => select(vec![0.0f32, 1.0, -1.0, 2.0, f32::NAN])],
            );
            (
                Just(format),
                Just((w, h)),
                mesh,
                params,
                (
                    any::<bool>(),
                    prop_oneof![2 => Just(false), 1 => Just(true)],
                    (unit(), unit(), unit()),
                    // A vertex alpha other than 0 and 1 (1 in 5): a blend of the paint and
                    // the vertex colour, or one outside [0, 1] that `shade` clamps (the API
                    // takes any f32; the loaders write 0 or 1).
                    prop_oneof![4 => Just(None), 1 => select(vec![0.25f32, 0.5, -1.0, 2.0, 1e3]).prop_map(Some)],
                ),
                (0u8..6, 0usize..3, -2i32..=2),
                paint(),
            )
        })
        .prop_map(
            |(
                format,
                (w, h),
                mesh,
                (ink, color, mut light, t, s, width, dark),
                (cull, own, vc, alpha),
                (tpick, tk, ulps),
                paint,
            )| {
                let mut thresholds = [t.0, t.1, t.2];
                let mut ink = ink;
                if let Some(n) = mesh.axis {
                    // An axis light across the normal (N·L = 0 exactly: a sum of exact zero
                    // products; for the zero normal, across the fallback (0, 0, 1)), or along
                    // it (N·L = 1, exact for the fallback). Then all three thresholds at exactly
                    // that value (`>` keeps the last band, `>=` at any threshold leaves it), or
                    // threshold `tpick % 3` at it and the earlier ones above it.
                    let nn = inkwash_math::common::normalize_or(n, [0.0, 0.0, 1.0]).map(f32::abs);
                    let axes = [[1.0f32, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
                    let across: Vec<[f32; 3]> = axes
                        .into_iter()
                        .filter(|a| inkwash_math::common::dot3(*a, nn) == 0.0)
                        .collect();
                    let along = ulps == 2;
                    light = if along {
                        nn
                    } else if n[0] > 1e14 {
                        // Across the fallback, along the normal that normalize_or must refuse.
                        [1.0, 0.0, 0.0]
                    } else {
                        across[tk % across.len()]
                    };
                    let v = if along { 1.0 } else { 0.0 };
                    ink = ink && ulps == -2;
                    let at = if tpick < 4 { 0 } else { usize::from(tpick % 3) };
                    for (j, th) in thresholds.iter_mut().enumerate() {
                        if j < at {
                            *th = v + th.abs();
                        } else if j == at || tpick < 4 {
                            *th = v;
                        }
                    }
                }
                // Put one threshold at (or a few ULP from) the flat triangle's actual N·L,
                // or at 0 / 1.
                if let Some(n) = mesh.flat_normal {
                    let sp = ShadeParams::<f32>::new(&Params {
                        light,
                        ..Params::default()
                    });
                    let nn = inkwash_math::common::normalize_or(n, [0.0, 0.0, 1.0]);
                    let mut ndl = inkwash_math::common::dot3(sp.light, nn);
                    for _ in 0..ulps.unsigned_abs() {
                        ndl = if ulps > 0 {
                            super::value::next_up32(ndl)
                        } else {
                            super::value::next_down32(ndl)
                        };
                    }
                    match tpick {
                        0 | 1 => thresholds[tk] = ndl,
                        2 => thresholds[tk] = 0.0,
                        3 => thresholds[tk] = 1.0,
                        _ => {}
                    }
                }
                let params = Params {
                    style: if ink { Style::Ink } else { Style::Watercolour },
                    color: [color.0, color.1, color.2],
                    light,
                    cel_thresholds: thresholds,
                    cel_scales: [s.0, s.1, s.2, s.3],
                    silhouette_width: width,
                    ink_darkness: dark,
                    ..Params::default()
                }
                .with_identity_post();
                let own = own || paint.as_ref().is_some_and(|p| p.2);
                let paint = paint.map(|(textures, uv, _)| {
                    let uvs = mesh
                        .positions
                        .iter()
                        .map(|p| uv.map(|c| c[0] * p[0] + c[1] * p[1] + c[2] * p[2] + c[3]))
                        .collect();
                    Paint { textures, uvs }
                });
                GeoCase {
                    paint,
                    format,
                    width: w,
                    height: h,
                    positions: mesh.positions,
                    normals: mesh.normals,
                    vertex_color: [vc.0, vc.1, vc.2, alpha.unwrap_or(if own { 1.0 } else { 0.0 })],
                    indices: mesh.indices,
                    view: mesh.view,
                    proj: mesh.proj,
                    cull,
                    params,
                }
            },
        )
        .boxed()
}

/// Renders the case on the GPU and checks every pixel.
pub fn check(gpu: &mut Gpu, case: &GeoCase) -> Result<usize, Mismatch> {
    let r = gpu
        .renderer(case.format, FusedKernel::default())
        .map_err(|e| Mismatch::error(format!("renderer: {e:#}")))?;
    if !r.has_gbuffer() {
        return Err(Mismatch::error(format!(
            "the renderer cannot write the G-buffer on {}",
            r.context().adapter_report()
        )));
    }
    let colors = vec![case.vertex_color; case.positions.len()];
    let texture: Vec<u32> = match &case.paint {
        Some(p) => (0..case.positions.len()).map(|i| p.texture_of(i)).collect(),
        None => Vec::new(),
    };
    let tris = match &case.paint {
        None => Triangles {
            positions: &case.positions,
            normals: &case.normals,
            colors: &colors,
            indices: &case.indices,
            ..Triangles::default()
        },
        Some(p) => Triangles {
            positions: &case.positions,
            normals: &case.normals,
            colors: &colors,
            indices: &case.indices,
            uvs: &p.uvs,
            texture: &texture,
            textures: &p.textures,
            ..Triangles::default()
        },
    };
    let raster = RasterParams {
        view: case.view,
        proj: case.proj,
        width: case.width,
        height: case.height,
        cull_back_faces: case.cull,
    };
    let tex = inkwash_math::texture::ProceduralTextures::generate(4, 4, 1);
    let frame = r
        .render(tris, &raster, &case.params, &tex)
        .map_err(|e| Mismatch::error(format!("render: {e}")))?;
    let (Some(color), Some(normal), Some(position)) = (
        frame.pass("geometry"),
        frame.pass("geometry.normal"),
        frame.pass("geometry.position"),
    ) else {
        return Err(Mismatch::error("render did not return the geometry buffers".into()));
    };
    let uv = match (&case.paint, frame.pass("geometry.uv")) {
        (None, _) => None,
        (Some(p), Some(uv)) => Some((p, uv)),
        (Some(_), None) => {
            return Err(Mismatch::error(
                "render did not return the uv of a textured mesh".into(),
            ))
        }
    };
    let sp = ShadeParams::<f32>::new(&case.params);
    let sp64 = ShadeParams::<f64>::new(&case.params);
    let mut mm = Mismatch::default();
    let mut covered = 0;
    // Per pixel, what the other fragment entries must give there: `None` for blank paper,
    // else the accepted colours and the mirror's, for `other_entries`.
    let mut expect: Vec<Option<Expected>> = Vec::with_capacity((case.width * case.height) as usize);
    for y in 0..case.height {
        for x in 0..case.width {
            expect.push(None);
            let g = color.get(x, y);
            let gpu3 = [g[0], g[1], g[2]];
            let nb = normal.get(x, y);
            let pb = position.get(x, y);
            let (n3, p3) = ([nb[0], nb[1], nb[2]], [pb[0], pb[1], pb[2]]);
            if nb[3] == 0.0 {
                if gpu3 != [1.0; 3] {
                    mm.texels.push(Texel::new(
                        x,
                        y,
                        n3,
                        [1.0; 3],
                        [1.0; 3],
                        &[[V::exact(1.0); 3]],
                        gpu3,
                        case.format,
                    ));
                }
                continue;
            }
            if nb[3] != 1.0 {
                mm.extra
                    .push(format!("({x}, {y}): normal.w = {} (coverage must be 0 or 1)", nb[3]));
                continue;
            }
            covered += 1;
            mm.require_opaque(x, y, &"fs_main colour", g[3]);
            let (vc32, vc64, samples) = match uv {
                None => (case.vertex_color, case.vertex_color.map(f64::from), Vec::new()),
                Some((p, uv)) => {
                    let ub = uv.get(x, y);
                    if ub[3] != 1.0 && mm.extra.len() < 8 {
                        mm.extra
                            .push(format!("({x}, {y}): uv.w = {} (a covered pixel has 1)", ub[3]));
                    }
                    // uv.z: the fragment's texture, −1 for none.
                    let t = match ub[2] {
                        -1.0 => None,
                        i if i >= 0.0 && (i as usize) < p.textures.len() && i.fract() == 0.0 => {
                            Some(&p.textures[i as usize])
                        }
                        z => {
                            if mm.extra.len() < 8 {
                                mm.extra
                                    .push(format!("({x}, {y}): uv.z = {z}, not a texture of the case or −1"));
                            }
                            None
                        }
                    };
                    let uv32 = [ub[0], ub[1]];
                    (
                        paint_color(case.vertex_color, uv32, t),
                        paint_color(case.vertex_color.map(f64::from), uv32.map(f64::from), t),
                        t.map_or_else(Vec::new, |t| super::shade::paint_candidates(t, uv32)),
                    )
                }
            };
            let e32 = shade(n3, p3, vc32, &sp);
            let e64 = shade(n3.map(f64::from), p3.map(f64::from), vc64, &sp64);
            let mut all = shade_candidates(n3, p3, case.vertex_color, &samples, &sp);
            if !all
                .iter()
                .any(|c| (0..3).all(|k| super::value::accepts(&c[k], IntermediateFormat::Rgba32Float, e32[k])))
            {
                mm.oracle.push(Texel::new(x, y, n3, e32, e64, &all, gpu3, case.format));
            }
            let n = all.len();
            all.push(e32.map(|v| V::exact(f64::from(v))));
            all.push(e64.map(V::exact));
            let ok = all
                .iter()
                .any(|c| (0..3).all(|k| super::value::accepts(&c[k], case.format, gpu3[k])));
            if !ok {
                mm.texels
                    .push(Texel::new(x, y, n3, e32, e64, &all[..n], gpu3, case.format));
            }
            *expect.last_mut().expect("pushed above") = Some(Expected {
                input: n3,
                e32,
                e64,
                accepted: all,
                oracle: n,
            });
        }
    }
    mm.total = (case.width * case.height) as usize;
    if mm.is_empty() {
        covered += other_entries(gpu, case, tris, &raster, &tex, &expect, &mut mm)?;
    }
    if mm.is_empty() {
        split_depth(gpu, case, tris, &raster, &tex, &mut mm)?;
    }
    if mm.is_empty() {
        Ok(covered)
    } else {
        Err(mm)
    }
}

/// What a covered pixel must hold in every fragment entry's colour: one of `accepted`
/// (the oracle's candidates, then the f32 and f64 mirrors), computed from `fs_main`'s own
/// normal and position at `input`.
struct Expected {
    input: [f32; 3],
    e32: [f32; 3],
    e64: [f64; 3],
    accepted: Vec<[V; 3]>,
    /// How many of `accepted` are the oracle's (the rest are the two mirrors).
    oracle: usize,
}

/// The geometry pass's other colour entries on the same case, checked against what
/// `fs_main` was (`expect`): `fs_color` (the default frame's: no G-buffer), `fs_object`
/// (object-space pigment without it) and `fs_main_object` (with it, where the device fits
/// its four targets). Each must shade every covered pixel as the mirror does, write alpha 1
/// there and leave blank paper elsewhere, and its coverage targets (the object position's
/// w, the normal's w) must be exactly 1 where `fs_main` covered and 0 elsewhere. Returns the
/// covered texels compared.
fn other_entries(
    gpu: &mut Gpu,
    case: &GeoCase,
    tris: Triangles<'_>,
    raster: &RasterParams,
    tex: &inkwash_math::texture::ProceduralTextures,
    expect: &[Option<Expected>],
    mm: &mut Mismatch,
) -> Result<usize, Mismatch> {
    let object = Params {
        pigment_space: inkwash_math::params::PigmentSpace::Object,
        ..case.params
    };
    let mut compared = 0;
    for (entry, gbuffer, params) in [
        ("fs_color", false, &case.params),
        ("fs_object", false, &object),
        ("fs_main_object", true, &object),
    ] {
        let r = if gbuffer {
            gpu.renderer(case.format, FusedKernel::default())
        } else {
            gpu.renderer_colour_only(case.format)
        }
        .map_err(|e| Mismatch::error(format!("{entry} renderer: {e:#}")))?;
        if gbuffer && !r.has_gbuffer_with_object() {
            // The device cannot fit the G-buffer beside the object target: its object-space
            // frames draw fs_object, checked above.
            continue;
        }
        let frame = r
            .render(tris, raster, params, tex)
            .map_err(|e| Mismatch::error(format!("{entry} render: {e}")))?;
        let Some(color) = frame.pass("geometry") else {
            return Err(Mismatch::error(format!("{entry}: render did not return the colour")));
        };
        let normal = frame.pass("geometry.normal");
        if gbuffer && normal.is_none() {
            return Err(Mismatch::error(format!("{entry}: render did not return the G-buffer")));
        }
        let coverage: Vec<(&str, &inkwash_gpu::PassBuffer)> = frame
            .pass("geometry.object")
            .map(|o| ("object.w", o))
            .into_iter()
            .chain(normal.map(|n| ("normal.w", n)))
            .collect();
        if params.pigment_space == inkwash_math::params::PigmentSpace::Object
            && coverage.first().map(|c| c.0) != Some("object.w")
        {
            return Err(Mismatch::error(format!(
                "{entry}: render did not return the object position"
            )));
        }
        for y in 0..case.height {
            for x in 0..case.width {
                let e = &expect[(y * case.width + x) as usize];
                let want_w = if e.is_some() { 1.0f32 } else { 0.0 };
                for (name, img) in &coverage {
                    let w = img.get(x, y)[3];
                    if w.to_bits() != want_w.to_bits() && mm.extra.len() < 8 {
                        mm.extra.push(format!(
                            "({x}, {y}): {entry} {name} = {w:?}, where fs_main's coverage is {want_w}"
                        ));
                    }
                }
                let g = color.get(x, y);
                let gpu3 = [g[0], g[1], g[2]];
                let Some(e) = e else {
                    if gpu3 != [1.0; 3] {
                        mm.extra.push(format!(
                            "({x}, {y}): {entry} colour = {gpu3:?} on blank paper (must be white)"
                        ));
                    }
                    continue;
                };
                compared += 1;
                mm.require_opaque(x, y, &format_args!("{entry} colour"), g[3]);
                let ok = e
                    .accepted
                    .iter()
                    .any(|c| (0..3).all(|k| super::value::accepts(&c[k], case.format, gpu3[k])));
                if !ok {
                    mm.extra
                        .push(format!("({x}, {y}): {entry} shades the pixel outside the acceptance"));
                    mm.texels.push(Texel::new(
                        x,
                        y,
                        e.input,
                        e.e32,
                        e.e64,
                        &e.accepted[..e.oracle],
                        gpu3,
                        case.format,
                    ));
                }
            }
        }
        mm.total += (case.width * case.height) as usize;
    }
    Ok(compared)
}

/// The depth split over two half floats (`fs_depth_split`, the depth copy of devices that
/// cannot render r32float), drawn on this device too ([`Gpu::renderer_split_depth`]): every
/// texel must be what `DepthCopy::SplitF16` makes of the depth buffer's depth z at that
/// pixel (the upload of a given depth makes the same): r = z with its low 13 mantissa bits
/// cleared, g = z − r, each converted to a half float, b = 0, a = 1. A conversion may round
/// to nearest or toward zero (and flush a half-float denormal), so each of r and g may be
/// either; z − r itself is exact.
fn split_depth(
    gpu: &mut Gpu,
    case: &GeoCase,
    tris: Triangles<'_>,
    raster: &RasterParams,
    tex: &inkwash_math::texture::ProceduralTextures,
    mm: &mut Mismatch,
) -> Result<(), Mismatch> {
    let r = gpu
        .renderer_split_depth(case.format)
        .map_err(|e| Mismatch::error(format!("split-depth renderer: {e:#}")))?;
    let frame = r
        .render(tris, raster, &case.params, tex)
        .map_err(|e| Mismatch::error(format!("split-depth render: {e}")))?;
    let (Some(depth), Some(split)) = (frame.pass("geometry.depth"), frame.pass("geometry.depth_split")) else {
        return Err(Mismatch::error(
            "the split-depth render did not return the depth and its split".into(),
        ));
    };
    for y in 0..case.height {
        for x in 0..case.width {
            let z = depth.get(x, y)[0];
            let s = split.get(x, y);
            let cut = f32::from_bits(z.to_bits() & 0xffff_e000);
            let want = [cut, z - cut, 0.0, 1.0];
            let ok = (0..4).all(|k| half_conversions(want[k]).contains(&s[k].to_bits()));
            if !ok && mm.extra.len() < 8 {
                mm.extra.push(format!(
                    "({x}, {y}): split depth {s:?} for depth {z:?}: want ({cut:?}, {:?}, 0, 1) as half floats",
                    z - cut
                ));
            }
        }
    }
    mm.total += (case.width * case.height) as usize;
    Ok(())
}

/// The f32 bits of what a conversion of `v` (≥ 0) to a half float may give: rounded to
/// nearest even, toward zero, or 0 for a half-float denormal that is flushed.
fn half_conversions(v: f32) -> Vec<u32> {
    let near = half::f16::from_f32(v);
    let mut out = vec![near.to_f32().to_bits()];
    if near.to_f32() > v {
        out.push(half::f16::from_bits(near.to_bits() - 1).to_f32().to_bits());
    }
    if v < half::f16::MIN_POSITIVE.to_f32() {
        out.push(0f32.to_bits());
    }
    out
}
