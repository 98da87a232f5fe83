//! Vertex stage, primitive assembly, near clipping and per-triangle setup of the
//! rasteriser (stages 1–3 and 5 of [`super`]).

use super::coverage::Edge;
use super::{finite, normal_matrix, RasterParams, Triangles};
use crate::float::Float;
use glam::DMat4;

/// Column-major 4×4 matrix in `F`: `m[column][row]`.
type M4<F> = [[F; 4]; 4];

/// Where a post-clip vertex comes from: `attr = attr[a] + t·(attr[b] − attr[a])`, or just
/// `attr[a]` when `a == b` (an original vertex).
#[derive(Clone, Copy, Debug)]
pub(super) struct VSrc<F> {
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
pub(super) struct Setup<F> {
    /// Screen-space vertex positions.
    pub(super) xy: [[F; 2]; 3],
    /// NDC depth per vertex.
    pub(super) z: [F; 3],
    /// 1/w per vertex.
    pub(super) inv_w: [F; 3],
    /// Attribute sources.
    pub(super) src: [VSrc<F>; 3],
    /// Pixel bounds `[x0, y0, x1, y1)`, clamped to the screen, non-empty.
    pub(super) bbox: [u32; 4],
    /// The source triangle's flat attributes.
    pub(super) flat: Flat,
}

/// The attributes a triangle takes from its first vertex (flat, as the GPU's provoking
/// vertex).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Flat {
    /// The control slot: what the fragment writes into [`super::GBuffer::control`].
    pub(super) control: u8,
    /// The paint texture ([`Triangles::texture`]), or `NO_TEXTURE`.
    pub(super) texture: u32,
}

/// Interpolated attributes per vertex: view position, view normal, colour, object position,
/// texture coordinates.
pub(super) const ATTRS: usize = 15;

/// Per-call constants in `F`.
pub(super) struct Ctx<F> {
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
    pub(super) fn new(p: &RasterParams) -> Self {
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

    /// View position (3), view normal (3), colour (4), object position (3), uv (2; 0 when
    /// `Triangles::uvs` has none) of vertex `k` (in range).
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
        let uv = tris.uvs.get(k).copied().unwrap_or([0.0; 2]);
        out[13..15].copy_from_slice(&uv.map(F::from_f32));
        out
    }

    /// Attributes of a post-clip vertex.
    #[inline]
    pub(super) fn source_attrs(&self, tris: &Triangles<'_>, s: VSrc<F>) -> [F; ATTRS] {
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
pub(super) fn setup_triangle<F: Float>(tris: &Triangles<'_>, i: usize, ctx: &Ctx<F>) -> [Option<Setup<F>>; 2] {
    let mut out = [None, None];
    let nv = tris.positions.len().min(tris.normals.len()).min(tris.colors.len());
    let idx = [tris.indices[3 * i], tris.indices[3 * i + 1], tris.indices[3 * i + 2]];
    if idx.iter().any(|&k| k as usize >= nv) {
        return out;
    }
    let first = idx[0] as usize;
    let flat = Flat {
        control: tris.control.get(first).copied().unwrap_or(0),
        texture: tris.texture.get(first).copied().unwrap_or(crate::geometry::NO_TEXTURE),
    };
    let v = idx.map(|k| ClipVert {
        c: mul_point(&ctx.mvp, tris.positions[k as usize].map(F::from_f32)),
        src: VSrc { a: k, b: k, t: F::ZERO },
    });
    if !v.iter().all(|cv| cv.c.iter().all(|&x| finite(x))) {
        return out;
    }
    let inside = v.map(|cv| cv.c[2] >= F::ZERO);
    if inside.iter().all(|&b| b) {
        out[0] = setup_clipped(&[v[0], v[1], v[2]], ctx, flat);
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
        out[j - 1] = setup_clipped(&[poly[0], poly[j], poly[j + 1]], ctx, flat);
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
fn setup_clipped<F: Float>(v: &[ClipVert<F>; 3], ctx: &Ctx<F>, flat: Flat) -> Option<Setup<F>> {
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
        flat,
    })
}
