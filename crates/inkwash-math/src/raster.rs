//! The CPU triangle rasteriser: the reference for the GPU's geometry pass.
//!
//! [`rasterize`] turns a borrowed triangle mesh ([`Triangles`]) and a camera
//! ([`RasterParams`]) into per-pixel geometry buffers ([`GBuffer`]): the interpolated
//! view-space normal, view-space position and vertex colour, the depth and the coverage.
//! [`crate::geometry::shade_gbuffer`] shades them.
//!
//! It mirrors what wgpu / Vulkan's fixed-function pipeline does with the vertex stage of
//! `shaders/geometry.wgsl`, stage by stage:
//!
//! 1. **Vertex stage.** `clip = (proj · view) · (p, 1)`, the matrix product taken once in
//!    `f64` and converted to `F`; `position_view = view · (p, 1)`;
//!    `normal_view = normal_matrix(view) · n` (see [`normal_matrix`]).
//! 2. **Near clipping.** Sutherland–Hodgman against `z_clip ≥ 0`, every attribute
//!    interpolated linearly in clip space; the clipped polygon (3 or 4 vertices) is fanned
//!    from its first vertex. No far / x / y clipping: fragments with NDC depth outside
//!    [0, 1] are rejected, bounding boxes are clamped to the screen.
//! 3. **Viewport.** `x_s = (x_ndc·½ + ½)·W`, `y_s = (½ − y_ndc·½)·H` (row 0 at the top);
//!    samples at pixel centres `(x + ½, y + ½)`.
//! 4. **Coverage.** Edge functions with the top-left rule; watertight on shared edges.
//! 5. **Culling.** Front faces are counter-clockwise in NDC (`FrontFace::Ccw`).
//! 6. **Interpolation.** Depth linear in screen space; attributes perspective-correct.
//! 7. **Depth test.** `Less` against a buffer cleared to 1.0; ties keep the earliest
//!    triangle in index order, independent of thread scheduling.
//!
//! **Known, accepted difference from the GPU.** Hardware rasterisers snap vertices to a
//! sub-pixel fixed-point grid (Vulkan requires at least 4 sub-pixel bits, lavapipe uses 8)
//! and evaluate the edge functions exactly in integers. This module evaluates them in `F`
//! (`f32` or `f64`) on unsnapped coordinates, so pixels whose centre lies within a snapping
//! step of an edge may be covered differently. Interior pixels agree; comparisons against
//! the GPU must allow for the edge pixels.
//!
//! See also: `shaders/geometry.wgsl` (the GPU twin of the vertex and fragment stages).

use crate::float::Float;
use crate::image::Image;
use glam::{DMat3, DMat4, DVec3};
use rayon::prelude::*;

/// Borrowed triangle mesh (same layout as `inkwash_scene::Mesh`): one entry per vertex in
/// each of `positions`, `normals` and `colors`, and a triangle list in `indices`.
///
/// Preconditions: none that can make [`rasterize`] fail. A triangle with an index out of
/// range of *any* of the three vertex slices is skipped; trailing indices that do not make
/// a whole triangle (`indices.len() % 3`) are ignored.
#[derive(Clone, Copy, Debug)]
pub struct Triangles<'a> {
    /// Object/world-space vertex positions.
    pub positions: &'a [[f32; 3]],
    /// World-space vertex normals (need not be unit length).
    pub normals: &'a [[f32; 3]],
    /// rgba; alpha 1 = the vertex has its own paint colour, alpha 0 = use the user's paint colour.
    pub colors: &'a [[f32; 4]],
    /// Triangle list: three vertex indices per triangle.
    pub indices: &'a [u32],
}

impl Triangles<'_> {
    /// Number of whole triangles in the index list: `indices.len() / 3`.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}

/// Camera and target of one [`rasterize`] call.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RasterParams {
    /// World → view (right-handed, the camera looks down −z), e.g. `DMat4::look_at_rh`.
    /// Assumed affine (its last row is (0, 0, 0, 1)); only its first three rows are used
    /// for the view-space position.
    pub view: glam::DMat4,
    /// View → clip; wgpu convention: clip z in [0, w] (e.g. `DMat4::perspective_rh`).
    pub proj: glam::DMat4,
    /// Target width in pixels.
    pub width: u32,
    /// Target height in pixels.
    pub height: u32,
    /// Drop back faces. Front faces are counter-clockwise in NDC (wgpu `FrontFace::Ccw`).
    pub cull_back_faces: bool,
}

/// Per-pixel outputs of the geometry rasterisation, row 0 at the top. All five images have
/// the size of the target ([`RasterParams::width`] × [`RasterParams::height`]).
///
/// Invariant: no value is NaN or infinite.
#[derive(Clone, Debug, PartialEq)]
pub struct GBuffer<F> {
    /// Interpolated VIEW-space normal (perspective-correct, NOT renormalised; the shading step normalises). Zero where not covered.
    pub normal: Image<[F; 3]>,
    /// Interpolated view-space position (perspective-correct). Zero where not covered.
    pub position: Image<[F; 3]>,
    /// Interpolated vertex colour rgba (perspective-correct). Zero where not covered.
    pub color: Image<[F; 4]>,
    /// Interpolated OBJECT-space position (the mesh's own coordinates, perspective-correct):
    /// the `object_position` buffer of `--pigment-space object`. Zero where not covered.
    /// GPU twin: the `object` output of `fs_object` / `fs_main_object` in `geometry.wgsl`.
    pub object_position: Image<[F; 3]>,
    /// Depth: NDC z in \[0, 1\] (linear in screen space, as the GPU's depth buffer); 1.0 where not covered.
    pub depth: Image<F>,
    /// true where a fragment was written.
    pub covered: Image<bool>,
}

impl<F: Float> GBuffer<F> {
    /// A cleared `width × height` buffer: nothing covered, depth 1.0, every attribute zero
    /// (what [`rasterize`] returns for an empty mesh).
    pub fn cleared(width: u32, height: u32) -> Self {
        Self {
            normal: Image::filled(width, height, [F::ZERO; 3]),
            position: Image::filled(width, height, [F::ZERO; 3]),
            color: Image::filled(width, height, [F::ZERO; 4]),
            object_position: Image::filled(width, height, [F::ZERO; 3]),
            depth: Image::filled(width, height, F::ONE),
            covered: Image::filled(width, height, false),
        }
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.depth.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.depth.height
    }
}

/// The matrix that takes world-space normals to view space:
/// `transpose(inverse(mat3(view)))`, computed in `f64`.
///
/// For a rigid view (rotation + translation, as `look_at_rh` gives) this equals `mat3(view)`
/// up to `f64` rounding. If `mat3(view)` is singular or not finite, `mat3(view)` itself is
/// returned, so the result is always defined. [`rasterize`] uses exactly this matrix
/// (converted to `F`); the GPU's uniform should be filled from it (converted to `f32`).
///
/// See also: `shaders/geometry.wgsl`.
pub fn normal_matrix(view: DMat4) -> DMat3 {
    let m = DMat3::from_mat4(view);
    let det = m.determinant();
    if det != 0.0 && det.is_finite() {
        let n = m.inverse().transpose();
        if n.is_finite() {
            return n;
        }
    }
    m
}

/// Rasterises `tris` as the GPU's geometry pass does, into a [`GBuffer`] of
/// `params.width × params.height` pixels.
///
/// Semantics, exactly (the GPU is compared with this):
///
/// - **Vertex transform.** `M = proj · view` in `f64`, converted to `F`;
///   `clip = M · (p, 1)` evaluated as `M₀·x + M₁·y + M₂·z + M₃` (columns `Mᵢ`), in `F`.
///   View-space position `view · (p, 1)` (first three rows) and normal
///   [`normal_matrix`]`(view) · n`, both in `F`; colours as given.
/// - **Clipping.** A triangle with a non-finite clip coordinate is dropped. It is clipped
///   against `z_clip ≥ 0` (Sutherland–Hodgman, intersection `v = v_in + t·(v_out − v_in)`,
///   `t = z_in / (z_in − z_out)`, always from the inside vertex, so a shared edge is cut at
///   the same point by both its triangles; the new vertex gets `z_clip = 0` exactly), and
///   the polygon is fanned: `(p₀, pᵢ, pᵢ₊₁)`. A post-clip triangle with a vertex at
///   `w ≤ 0` (impossible for `perspective_rh`, where `w ≥ near` after clipping) or a
///   non-finite screen position is dropped.
/// - **Viewport.** `x_s = (x/w·½ + ½)·W`, `y_s = (½ − y/w·½)·H`, `z_ndc = z/w`.
/// - **Edge functions.** For a directed edge `u → v`, `E(p) = (b−a)ₓ·(p−r)ᵧ − (b−a)ᵧ·(p−r)ₓ`
///   where `(a, b)` is `(u, v)` or `(v, u)`, whichever puts the lexicographically smaller
///   point (x, then y) first, negated when swapped, and the reference point `r` is `a` or
///   `b`, whichever is nearer to `p` along the edge's major axis (ties → the one further
///   along it), which keeps the sign accurate near vertices. `E` depends only on the
///   unordered edge and `p`, so the same edge seen from its two triangles gives exactly
///   opposite values and meshes are watertight. The signed area is
///   `A = E₀₁(v₂)`; `A = 0` (or non-finite) → nothing is drawn. In screen space (y down) a
///   front face (CCW in NDC) has `A < 0`; with `cull_back_faces`, `A > 0` is dropped.
///   Otherwise the edge functions are multiplied by `sign(A)` so the interior is positive.
/// - **Coverage (top-left rule).** The sample `p = (x + ½, y + ½)` is covered when, for each
///   of the three edges, `E > 0`, or `E = 0` and the edge is *top* (horizontal, interior
///   below: direction `(dx > 0, dy = 0)` after orientation) or *left* (interior to its
///   right: `dy < 0`). Two triangles sharing an edge cover each pixel along it exactly once.
///   (Caveat of floating-point edge functions: a sliver whose orientation is within `F`'s
///   rounding of zero may be classified with the wrong sign and then cover a pixel near
///   its vertices twice; hardware's exact fixed-point arithmetic does not have this.)
/// - **Interpolation.** `λ₀ = E₁₂/|A|`, `λ₁ = E₂₀/|A|`, `λ₂ = E₀₁/|A|`.
///   Depth (screen-linear): `z = z₀ + λ₁(z₁ − z₀) + λ₂(z₂ − z₀)`; a fragment with `z`
///   outside [0, 1] (or NaN) is rejected. Attributes (perspective-correct):
///   `qᵢ = λᵢ/wᵢ`, `bᵢ = qᵢ / (q₀ + q₁ + q₂)`, `a = a₀ + b₁(a₁ − a₀) + b₂(a₂ − a₀)`
///   (so a constant attribute interpolates exactly); non-finite components become 0.
/// - **Depth test.** `z < depth` (strict, `Less`), depth cleared to 1.0. Equal depths keep
///   the earliest triangle in index order (and, within a clipped triangle, fan order).
///
/// Never panics and never writes NaN or infinity, for any input: NaN/Inf/huge positions,
/// out-of-range indices, zero-size targets (an empty [`GBuffer`] of that size).
///
/// Parallel (rayon): triangles are set up in parallel, binned into horizontal bands of
/// 16 rows in index order, and the bands are rasterised in parallel; each pixel is owned by
/// one band, which visits its triangles in index order, so the result does not depend on
/// scheduling.
///
/// Edge pixels may differ from the GPU's sub-pixel fixed-point rasteriser (see the module
/// documentation).
///
/// See also: `shaders/geometry.wgsl`.
pub fn rasterize<F: Float>(tris: Triangles<'_>, params: &RasterParams) -> GBuffer<F> {
    let (width, height) = (params.width, params.height);
    let mut g = GBuffer::cleared(width, height);
    if width == 0 || height == 0 {
        return g;
    }
    let ctx = Ctx::<F>::new(params);

    // Primitive setup, in index order.
    let ntri = tris.triangle_count();
    let setups: Vec<Setup<F>> = (0..ntri)
        .into_par_iter()
        .with_min_len(SETUP_CHUNK)
        .flat_map_iter(|i| setup_triangle(&tris, i, &ctx).into_iter().flatten())
        .collect();
    if setups.is_empty() {
        return g;
    }

    // Binning: per chunk of setups, per band, the setup ids in increasing order.
    let nbands = height.div_ceil(BAND_ROWS) as usize;
    let bins: Vec<Vec<Vec<u32>>> = setups
        .par_chunks(BIN_CHUNK)
        .enumerate()
        .map(|(ci, chunk)| {
            let mut b: Vec<Vec<u32>> = vec![Vec::new(); nbands];
            for (j, s) in chunk.iter().enumerate() {
                let id = (ci * BIN_CHUNK + j) as u32;
                for band in s.bbox[1] / BAND_ROWS..=(s.bbox[3] - 1) / BAND_ROWS {
                    b[band as usize].push(id);
                }
            }
            b
        })
        .collect();

    // Raster + resolve, band by band.
    let band_px = BAND_ROWS as usize * width as usize;
    let w = width as usize;
    g.depth
        .data
        .par_chunks_mut(band_px)
        .zip(g.covered.data.par_chunks_mut(band_px))
        .zip(g.normal.data.par_chunks_mut(band_px))
        .zip(g.position.data.par_chunks_mut(band_px))
        .zip(g.color.data.par_chunks_mut(band_px))
        .zip(g.object_position.data.par_chunks_mut(band_px))
        .enumerate()
        .for_each(|(band, (((((depth, covered), normal), position), color), object))| {
            let y0 = band as u32 * BAND_ROWS;
            let rows = (depth.len() / w) as u32;
            let y1 = y0 + rows;
            let mut ids = vec![NONE; depth.len()];
            for chunk_bins in &bins {
                for &id in &chunk_bins[band] {
                    raster_band(&setups[id as usize], id, y0, y1, width, depth, &mut ids);
                }
            }
            // Resolve: attributes of the winning fragment only.
            let mut cache: Option<(u32, TriEdges<F>, [[F; ATTRS]; 3])> = None;
            for (o, &id) in ids.iter().enumerate() {
                if id == NONE {
                    continue;
                }
                let s = &setups[id as usize];
                let (te, attrs) = match &cache {
                    Some((cid, te, attrs)) if *cid == id => (*te, *attrs),
                    _ => {
                        let Some(te) = tri_edges(&s.xy, false) else {
                            continue;
                        };
                        let attrs = s.src.map(|src| ctx.source_attrs(&tris, src));
                        cache = Some((id, te, attrs));
                        (te, attrs)
                    }
                };
                let x = (o % w) as u32;
                let y = y0 + (o / w) as u32;
                let (px, py) = pixel_centre::<F>(x, y);
                let Some(l) = te.bary(px, py) else { continue };
                let q = [l[0] * s.inv_w[0], l[1] * s.inv_w[1], l[2] * s.inv_w[2]];
                let sum = q[0] + q[1] + q[2];
                let (b1, b2) = (q[1] / sum, q[2] / sum);
                let interp = |k: usize| {
                    let a0 = attrs[0][k];
                    let v = a0 + b1 * (attrs[1][k] - a0) + b2 * (attrs[2][k] - a0);
                    if finite(v) {
                        v
                    } else {
                        F::ZERO
                    }
                };
                position[o] = [interp(0), interp(1), interp(2)];
                normal[o] = [interp(3), interp(4), interp(5)];
                color[o] = [interp(6), interp(7), interp(8), interp(9)];
                object[o] = [interp(10), interp(11), interp(12)];
                covered[o] = true;
            }
        });
    g
}

/// The bounding box `(lo, hi)` of every vertex a drawable triangle uses: whole triangles
/// whose three indices are in range of all three vertex slices and whose positions are
/// finite (the triangles the rasteriser and the GPU upload keep). `None` when there is none.
///
/// Used for the object-space noise frame ([`crate::pigment::ObjectFrame::new`]) by both
/// renderers, so they agree on it bit for bit.
pub fn mesh_bounds(tris: &Triangles<'_>) -> Option<([f32; 3], [f32; 3])> {
    let nv = tris.positions.len().min(tris.normals.len()).min(tris.colors.len());
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    let finite = |i: u32| tris.positions[i as usize].iter().all(|c| c.is_finite());
    let mut any = false;
    for t in tris.indices.chunks_exact(3) {
        if t.iter().all(|&i| (i as usize) < nv) && t.iter().all(|&i| finite(i)) {
            any = true;
            for &i in t {
                let p = tris.positions[i as usize];
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
        }
    }
    any.then_some((lo, hi))
}

/// Screen-space pixel bounds `[x0, y0, x1, y1]` (the rectangle `[x0, x1) × [y0, y1)`) of the
/// projected `points` (e.g. a bounding box's 8 corners), clamped to the `width × height`
/// image: a conservative scissor rectangle for everything inside their convex hull.
///
/// Each point is taken to clip space, `c = view_proj · (p, 1)`, in `f64`. A point is *in
/// front* when `c` is finite, `c.z ≥ 0` (the near plane, wgpu depth convention) and
/// `c.w > 0`; any other point counts as *behind*.
///
/// - No point in front (including `points` empty), or a zero-size image → `None`.
/// - Some point behind → the whole screen `[0, 0, width, height]` (conservative: the hull
///   may wrap around the camera).
/// - Otherwise, with `x_s = (x/w·½ + ½)·W`, `y_s = (½ − y/w·½)·H`:
///   `x0 = floor(min x_s)`, `x1 = ceil(max x_s)` (same for y), clamped to `[0, W]` ×
///   `[0, H]`; an empty rectangle (the hull is off-screen) → `None`. Every pixel whose
///   centre a triangle inside the hull can cover is in the rectangle, with at least half a
///   pixel to spare, which also absorbs the GPU's sub-pixel snapping.
///
/// Depth is not bounded: points beyond the far plane still count.
///
/// See also: `shaders/geometry.wgsl`, [`rasterize`] (same viewport transform).
pub fn projected_bounds(points: &[DVec3], view_proj: DMat4, width: u32, height: u32) -> Option<[u32; 4]> {
    if width == 0 || height == 0 {
        return None;
    }
    let (wf, hf) = (f64::from(width), f64::from(height));
    let (mut any_front, mut any_behind) = (false, false);
    let (mut min_x, mut min_y) = (f64::INFINITY, f64::INFINITY);
    let (mut max_x, mut max_y) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for p in points {
        let c = view_proj * p.extend(1.0);
        if !c.is_finite() || c.z < 0.0 || c.w <= 0.0 {
            any_behind = true;
            continue;
        }
        any_front = true;
        let sx = (c.x / c.w * 0.5 + 0.5) * wf;
        let sy = (0.5 - c.y / c.w * 0.5) * hf;
        min_x = min_x.min(sx);
        max_x = max_x.max(sx);
        min_y = min_y.min(sy);
        max_y = max_y.max(sy);
    }
    if !any_front {
        return None;
    }
    if any_behind {
        return Some([0, 0, width, height]);
    }
    let clamp = |v: f64, hi: f64| if v.is_nan() { 0.0 } else { v.clamp(0.0, hi) };
    let x0 = clamp(min_x.floor(), wf) as u32;
    let x1 = clamp(max_x.ceil(), wf) as u32;
    let y0 = clamp(min_y.floor(), hf) as u32;
    let y1 = clamp(max_y.ceil(), hf) as u32;
    if x0 >= x1 || y0 >= y1 {
        return None;
    }
    Some([x0, y0, x1, y1])
}

// ---------------------------------------------------------------------------------------
// Internals.

/// Rows per band of the parallel raster loop.
const BAND_ROWS: u32 = 16;
/// Minimum triangles per rayon task during setup.
const SETUP_CHUNK: usize = 2048;
/// Setups per binning task.
const BIN_CHUNK: usize = 1 << 15;
/// "No fragment" in the per-pixel winner buffer.
const NONE: u32 = u32::MAX;

/// `x` is neither NaN nor ±Inf.
#[inline]
fn finite<F: Float>(x: F) -> bool {
    !(x * F::ZERO).is_nan() // 0·Inf and 0·NaN are NaN
}

/// Column-major 4×4 matrix in `F`: `m[column][row]`.
type M4<F> = [[F; 4]; 4];

/// Where a post-clip vertex comes from: `attr = attr[a] + t·(attr[b] − attr[a])`, or just
/// `attr[a]` when `a == b` (an original vertex).
#[derive(Clone, Copy, Debug)]
struct VSrc<F> {
    a: u32,
    b: u32,
    t: F,
}

/// A clip-space vertex during clipping.
#[derive(Clone, Copy, Debug)]
struct ClipVert<F> {
    c: [F; 4],
    src: VSrc<F>,
}

/// A set-up screen-space triangle, ready to rasterise.
#[derive(Clone, Copy, Debug)]
struct Setup<F> {
    /// Screen-space vertex positions.
    xy: [[F; 2]; 3],
    /// NDC depth per vertex.
    z: [F; 3],
    /// 1/w per vertex.
    inv_w: [F; 3],
    /// Attribute sources.
    src: [VSrc<F>; 3],
    /// Pixel bounds `[x0, y0, x1, y1)`, clamped to the screen, non-empty.
    bbox: [u32; 4],
}

/// Interpolated attributes per vertex: view position, view normal, colour, object position.
const ATTRS: usize = 13;

/// Per-call constants in `F`.
struct Ctx<F> {
    mvp: M4<F>,
    view: M4<F>,
    normal: [[F; 3]; 3],
    w: F,
    h: F,
    width: u32,
    height: u32,
    cull: bool,
}

impl<F: Float> Ctx<F> {
    fn new(p: &RasterParams) -> Self {
        let to_f = |m: DMat4| m.to_cols_array_2d().map(|c| c.map(F::from_f64));
        let n = normal_matrix(p.view).to_cols_array_2d().map(|c| c.map(F::from_f64));
        Self {
            mvp: to_f(p.proj * p.view),
            view: to_f(p.view),
            normal: n,
            w: F::from_f64(f64::from(p.width)),
            h: F::from_f64(f64::from(p.height)),
            width: p.width,
            height: p.height,
            cull: p.cull_back_faces,
        }
    }

    /// View position (3), view normal (3), colour (4), object position (3) of vertex `k`
    /// (in range).
    #[inline]
    fn vertex_attrs(&self, tris: &Triangles<'_>, k: usize) -> [F; ATTRS] {
        let p = tris.positions[k].map(F::from_f32);
        let n = tris.normals[k].map(F::from_f32);
        let c = tris.colors[k].map(F::from_f32);
        let v = &self.view;
        let m = &self.normal;
        let mut out = [F::ZERO; ATTRS];
        for r in 0..3 {
            out[r] = v[0][r] * p[0] + v[1][r] * p[1] + v[2][r] * p[2] + v[3][r];
            out[3 + r] = m[0][r] * n[0] + m[1][r] * n[1] + m[2][r] * n[2];
        }
        out[6..10].copy_from_slice(&c);
        out[10..13].copy_from_slice(&p);
        out
    }

    /// Attributes of a post-clip vertex.
    #[inline]
    fn source_attrs(&self, tris: &Triangles<'_>, s: VSrc<F>) -> [F; ATTRS] {
        let a = self.vertex_attrs(tris, s.a as usize);
        if s.a == s.b {
            return a;
        }
        let b = self.vertex_attrs(tris, s.b as usize);
        let mut out = a;
        for k in 0..ATTRS {
            out[k] = a[k] + s.t * (b[k] - a[k]);
        }
        out
    }
}

#[inline]
fn mul_point<F: Float>(m: &M4<F>, p: [F; 3]) -> [F; 4] {
    let mut out = [F::ZERO; 4];
    for (r, o) in out.iter_mut().enumerate() {
        *o = m[0][r] * p[0] + m[1][r] * p[1] + m[2][r] * p[2] + m[3][r];
    }
    out
}

/// Primitive assembly, clipping and setup of source triangle `i`: up to two triangles.
fn setup_triangle<F: Float>(tris: &Triangles<'_>, i: usize, ctx: &Ctx<F>) -> [Option<Setup<F>>; 2] {
    let mut out = [None, None];
    let nv = tris.positions.len().min(tris.normals.len()).min(tris.colors.len());
    let idx = [tris.indices[3 * i], tris.indices[3 * i + 1], tris.indices[3 * i + 2]];
    if idx.iter().any(|&k| k as usize >= nv) {
        return out;
    }
    let v = idx.map(|k| ClipVert {
        c: mul_point(&ctx.mvp, tris.positions[k as usize].map(F::from_f32)),
        src: VSrc { a: k, b: k, t: F::ZERO },
    });
    if !v.iter().all(|cv| cv.c.iter().all(|&x| finite(x))) {
        return out;
    }
    let inside = v.map(|cv| cv.c[2] >= F::ZERO);
    if inside.iter().all(|&b| b) {
        out[0] = setup_clipped(&[v[0], v[1], v[2]], ctx);
        return out;
    }
    if !inside.iter().any(|&b| b) {
        return out;
    }
    // Sutherland–Hodgman against z >= 0: at most 4 vertices.
    let mut poly = [v[0]; 4];
    let mut n = 0;
    for k in 0..3 {
        let (cur, nxt) = (v[k], v[(k + 1) % 3]);
        let (ci, ni) = (inside[k], inside[(k + 1) % 3]);
        if ci {
            poly[n] = cur;
            n += 1;
        }
        if ci != ni {
            poly[n] = if ci {
                intersect(&cur, &nxt)
            } else {
                intersect(&nxt, &cur)
            };
            n += 1;
        }
    }
    for j in 1..n - 1 {
        out[j - 1] = setup_clipped(&[poly[0], poly[j], poly[j + 1]], ctx);
    }
    out
}

/// The point of segment `vin → vout` on the plane z = 0 (`vin.z ≥ 0 > vout.z`).
#[inline]
fn intersect<F: Float>(vin: &ClipVert<F>, vout: &ClipVert<F>) -> ClipVert<F> {
    let (d_in, d_out) = (vin.c[2], vout.c[2]);
    let t = d_in / (d_in - d_out);
    let mut c = [F::ZERO; 4];
    for (k, ck) in c.iter_mut().enumerate() {
        *ck = vin.c[k] + t * (vout.c[k] - vin.c[k]);
    }
    c[2] = F::ZERO;
    ClipVert {
        c,
        src: VSrc {
            a: vin.src.a,
            b: vout.src.a,
            t,
        },
    }
}

/// Perspective division, viewport, culling and bounds of one post-clip triangle.
fn setup_clipped<F: Float>(v: &[ClipVert<F>; 3], ctx: &Ctx<F>) -> Option<Setup<F>> {
    let mut xy = [[F::ZERO; 2]; 3];
    let mut z = [F::ZERO; 3];
    let mut inv_w = [F::ZERO; 3];
    for k in 0..3 {
        let c = v[k].c;
        let w = c[3];
        if w.is_nan() || w <= F::ZERO {
            return None;
        }
        let (xn, yn, zn) = (c[0] / w, c[1] / w, c[2] / w);
        xy[k] = [(xn * F::HALF + F::HALF) * ctx.w, (F::HALF - yn * F::HALF) * ctx.h];
        z[k] = zn;
        inv_w[k] = F::ONE / w;
        if !(finite(xy[k][0]) && finite(xy[k][1]) && finite(zn) && finite(inv_w[k])) {
            return None;
        }
    }
    let raw = Edge::new(xy[0], xy[1], F::ONE).eval(xy[2][0], xy[2][1]);
    if !finite(raw) || raw == F::ZERO {
        return None;
    }
    if ctx.cull && raw > F::ZERO {
        return None; // clockwise in NDC = back face
    }
    // Pixel x is a candidate when min_x <= x + 0.5 <= max_x.
    let (mut lo_x, mut hi_x, mut lo_y, mut hi_y) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for p in &xy {
        let (x, y) = (p[0].to_f64(), p[1].to_f64());
        lo_x = lo_x.min(x);
        hi_x = hi_x.max(x);
        lo_y = lo_y.min(y);
        hi_y = hi_y.max(y);
    }
    let (wf, hf) = (f64::from(ctx.width), f64::from(ctx.height));
    let x0 = (lo_x - 0.5).ceil().clamp(0.0, wf);
    let x1 = ((hi_x - 0.5).floor() + 1.0).clamp(0.0, wf);
    let y0 = (lo_y - 0.5).ceil().clamp(0.0, hf);
    let y1 = ((hi_y - 0.5).floor() + 1.0).clamp(0.0, hf);
    if !(x0 < x1 && y0 < y1) {
        return None;
    }
    Some(Setup {
        xy,
        z,
        inv_w,
        src: [v[0].src, v[1].src, v[2].src],
        bbox: [x0 as u32, y0 as u32, x1 as u32, y1 as u32],
    })
}

/// One edge function, in canonical form (see [`rasterize`]).
#[derive(Clone, Copy, Debug)]
struct Edge<F> {
    a: [F; 2],
    b: [F; 2],
    dx: F,
    dy: F,
    /// The edge is x-major (`|dx| ≥ |dy|`).
    x_major: bool,
    /// Midpoint of the edge along its major axis.
    mid: F,
    /// `a` is the endpoint below `mid` on the major axis.
    a_low: bool,
    /// ±1: canonical swap × orientation.
    sign: F,
    /// Ties (`E = 0`) are inside.
    top_left: bool,
}

impl<F: Float> Edge<F> {
    /// The directed edge `u → v`, multiplied by `orient` (±1).
    #[inline]
    fn new(u: [F; 2], v: [F; 2], orient: F) -> Self {
        let swap = v[0] < u[0] || (v[0] == u[0] && v[1] < u[1]);
        let (a, b, sign) = if swap { (v, u, -orient) } else { (u, v, orient) };
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        // Direction of the edge as the (oriented) triangle walks it.
        let (tdx, tdy) = (sign * dx, sign * dy);
        let top_left = (tdy == F::ZERO && tdx > F::ZERO) || tdy < F::ZERO;
        let x_major = dx.abs() >= dy.abs();
        let k = if x_major { 0 } else { 1 };
        let mid = (a[k] + b[k]) * F::HALF;
        Self {
            a,
            b,
            dx,
            dy,
            x_major,
            mid,
            a_low: a[k] < b[k],
            sign,
            top_left,
        }
    }

    /// `sign · ((b−a)ₓ(p−r)ᵧ − (b−a)ᵧ(p−r)ₓ)` with `r` the endpoint nearer to `p` along the
    /// major axis: near a vertex `p − r` is small and exact, so the sign is right there
    /// too. The choice depends only on the (unordered) edge and `p`, so the two triangles
    /// of a shared edge still get exactly opposite values.
    #[inline]
    fn eval(&self, px: F, py: F) -> F {
        let t = if self.x_major { px } else { py };
        let r = if (t < self.mid) == self.a_low { self.a } else { self.b };
        self.sign * (self.dx * (py - r[1]) - self.dy * (px - r[0]))
    }

    #[inline]
    fn inside(&self, e: F) -> bool {
        e > F::ZERO || (e == F::ZERO && self.top_left)
    }
}

/// The three oriented edges of a triangle (opposite vertices 0, 1, 2) and `|A|`.
#[derive(Clone, Copy, Debug)]
struct TriEdges<F> {
    e: [Edge<F>; 3],
    area: F,
}

/// Edges of the screen triangle `xy`; `None` when degenerate (or culled when `cull`).
#[inline]
fn tri_edges<F: Float>(xy: &[[F; 2]; 3], cull: bool) -> Option<TriEdges<F>> {
    let raw = Edge::new(xy[0], xy[1], F::ONE).eval(xy[2][0], xy[2][1]);
    if !finite(raw) || raw == F::ZERO || (cull && raw > F::ZERO) {
        return None;
    }
    let orient = if raw > F::ZERO { F::ONE } else { -F::ONE };
    Some(TriEdges {
        e: [
            Edge::new(xy[1], xy[2], orient),
            Edge::new(xy[2], xy[0], orient),
            Edge::new(xy[0], xy[1], orient),
        ],
        area: orient * raw,
    })
}

impl<F: Float> TriEdges<F> {
    /// Screen-space barycentrics `λ` of the sample `(px, py)` if it is covered.
    #[inline]
    fn bary(&self, px: F, py: F) -> Option<[F; 3]> {
        let e0 = self.e[0].eval(px, py);
        if !self.e[0].inside(e0) {
            return None;
        }
        let e1 = self.e[1].eval(px, py);
        if !self.e[1].inside(e1) {
            return None;
        }
        let e2 = self.e[2].eval(px, py);
        if !self.e[2].inside(e2) {
            return None;
        }
        Some([e0 / self.area, e1 / self.area, e2 / self.area])
    }
}

#[inline]
fn pixel_centre<F: Float>(x: u32, y: u32) -> (F, F) {
    (F::from_f64(f64::from(x) + 0.5), F::from_f64(f64::from(y) + 0.5))
}

/// Depth-tests triangle `id` over rows `[y0, y1)` of a band (`depth`, `ids`: the band's
/// pixels, row-major).
fn raster_band<F: Float>(s: &Setup<F>, id: u32, y0: u32, y1: u32, width: u32, depth: &mut [F], ids: &mut [u32]) {
    let Some(te) = tri_edges(&s.xy, false) else {
        return;
    };
    let (ya, yb) = (s.bbox[1].max(y0), s.bbox[3].min(y1));
    let (dz1, dz2) = (s.z[1] - s.z[0], s.z[2] - s.z[0]);
    let w = width as usize;
    for y in ya..yb {
        let row = (y - y0) as usize * w;
        for x in s.bbox[0]..s.bbox[2] {
            let (px, py) = pixel_centre::<F>(x, y);
            let Some(l) = te.bary(px, py) else { continue };
            let z = s.z[0] + l[1] * dz1 + l[2] * dz2;
            if !(z >= F::ZERO && z <= F::ONE) {
                continue;
            }
            let o = row + x as usize;
            if z < depth[o] {
                depth[o] = z;
                ids[o] = id;
            }
        }
    }
}

#[cfg(test)]
mod tests;
