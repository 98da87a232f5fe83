//! Edge functions, the top-left coverage rule and screen-space barycentrics (stage 4 of
//! [`super`]).

use super::finite;
use crate::float::Float;

/// One edge function, in canonical form (see [`rasterize`](super::rasterize)).
#[derive(Clone, Copy, Debug)]
pub(super) struct Edge<F> {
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
    pub(super) fn new(u: [F; 2], v: [F; 2], orient: F) -> Self {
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
    pub(super) fn eval(&self, px: F, py: F) -> F {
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
pub(super) struct TriEdges<F> {
    e: [Edge<F>; 3],
    area: F,
}

/// Edges of the screen triangle `xy`; `None` when degenerate (or culled when `cull`).
#[inline]
pub(super) fn tri_edges<F: Float>(xy: &[[F; 2]; 3], cull: bool) -> Option<TriEdges<F>> {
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
    pub(super) fn bary(&self, px: F, py: F) -> Option<[F; 3]> {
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
pub(super) fn pixel_centre<F: Float>(x: u32, y: u32) -> (F, F) {
    (F::from_f64(f64::from(x) + 0.5), F::from_f64(f64::from(y) + 0.5))
}
