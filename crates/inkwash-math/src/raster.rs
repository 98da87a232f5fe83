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
use crate::geometry::{paint_color, paint_texture};
use crate::image::Image;
use glam::{DMat3, DMat4};
use rayon::prelude::*;

mod bounds;
mod coverage;
mod setup;
mod tiles;

pub use bounds::{mesh_bounds, projected_bounds};
use coverage::{pixel_centre, tri_edges, TriEdges};
use setup::{setup_triangle, Ctx, Setup, ATTRS};
pub use tiles::{area_of, bounds_of, covered_tiles, TileMask, TILE};

/// Borrowed triangle mesh (same layout as `inkwash_scene::Mesh`): one entry per vertex in
/// each of `positions`, `normals` and `colors`, and a triangle list in `indices`; optional
/// per-vertex `control`, `uvs` and `texture` (empty: none).
///
/// Preconditions: none that can make [`rasterize`] fail. A triangle with an index out of
/// range of *any* of the three vertex slices is skipped; trailing indices that do not make
/// a whole triangle (`indices.len() % 3`) are ignored.
#[derive(Clone, Copy, Debug, Default)]
pub struct Triangles<'a> {
    /// Object/world-space vertex positions.
    pub positions: &'a [[f32; 3]],
    /// World-space vertex normals (need not be unit length).
    pub normals: &'a [[f32; 3]],
    /// rgba; alpha 1 = the vertex has its own paint colour, alpha 0 = use the user's paint colour.
    pub colors: &'a [[f32; 4]],
    /// Triangle list: three vertex indices per triangle.
    pub indices: &'a [u32],
    /// The material control slot of each vertex ([`crate::material`]), or empty (every
    /// slot 0). A triangle's slot is its first vertex's (flat, the GPU's provoking vertex).
    pub control: &'a [u8],
    /// Texture coordinates of each vertex, or empty (every uv (0, 0)); interpolated
    /// perspective-correctly like the colour.
    pub uvs: &'a [[f32; 2]],
    /// The paint texture of each vertex, an index into `textures` or
    /// [`crate::geometry::NO_TEXTURE`]; empty: none. A triangle's is its first vertex's (flat,
    /// like `control`); an index out of range or of an invalid texture paints without one.
    pub texture: &'a [u32],
    /// The paint textures ([`crate::geometry::PaintTexture`]) that `texture` indexes.
    pub textures: &'a [crate::geometry::PaintTexture],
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
    /// The paint colour rgba: the interpolated vertex colour (perspective-correct), its rgb
    /// times the triangle's paint texture at `uv` ([`crate::geometry::paint_color`]). Zero
    /// where not covered.
    pub color: Image<[F; 4]>,
    /// Interpolated texture coordinates (perspective-correct). Zero where not covered. GPU
    /// twin: the `uv` output of `fs_uv` in `geometry.wgsl`.
    pub uv: Image<[F; 2]>,
    /// Interpolated OBJECT-space position (the mesh's own coordinates, perspective-correct):
    /// the `object_position` buffer of `--pigment-space object`. Zero where not covered.
    /// GPU twin: the `object` output of `fs_object` / `fs_main_object` in `geometry.wgsl`.
    pub object_position: Image<[F; 3]>,
    /// Depth: NDC z in \[0, 1\] (linear in screen space, as the GPU's depth buffer); 1.0 where not covered.
    pub depth: Image<F>,
    /// true where a fragment was written.
    pub covered: Image<bool>,
    /// The material control slot of the winning fragment's triangle
    /// ([`Triangles::control`]); 0 where not covered. GPU twin: the `control` output of
    /// `geometry.wgsl`, an `r8uint` target.
    pub control: Image<u8>,
}

impl<F: Float> GBuffer<F> {
    /// A cleared `width × height` buffer: nothing covered, depth 1.0, every attribute zero
    /// (what [`rasterize`] returns for an empty mesh).
    pub fn cleared(width: u32, height: u32) -> Self {
        Self {
            normal: Image::filled(width, height, [F::ZERO; 3]),
            position: Image::filled(width, height, [F::ZERO; 3]),
            color: Image::filled(width, height, [F::ZERO; 4]),
            uv: Image::filled(width, height, [F::ZERO; 2]),
            object_position: Image::filled(width, height, [F::ZERO; 3]),
            depth: Image::filled(width, height, F::ONE),
            covered: Image::filled(width, height, false),
            control: Image::filled(width, height, 0),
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
///   (so a constant attribute interpolates exactly); non-finite components become 0. The
///   colour is then painted: times the triangle's texture at the interpolated uv
///   ([`crate::geometry::paint_color`]).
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
        .zip(g.control.data.par_chunks_mut(band_px))
        .zip(g.uv.data.par_chunks_mut(band_px))
        .enumerate()
        .for_each(
            |(band, (((((((depth, covered), normal), position), color), object), control), uv))| {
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
                    uv[o] = [interp(13), interp(14)];
                    let texture = paint_texture(tris.textures, s.flat.texture);
                    color[o] = paint_color([interp(6), interp(7), interp(8), interp(9)], uv[o], texture);
                    object[o] = [interp(10), interp(11), interp(12)];
                    control[o] = s.flat.control;
                    covered[o] = true;
                }
            },
        );
    g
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
