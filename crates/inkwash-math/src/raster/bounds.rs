//! Screen and object-space bounds of a mesh: [`mesh_bounds`] and [`projected_bounds`].

use super::Triangles;
use glam::{DMat4, DVec3, DVec4};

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
/// See also: `shaders/geometry.wgsl`, [`rasterize`](super::rasterize) (same viewport transform).
pub fn projected_bounds(points: &[DVec3], view_proj: DMat4, width: u32, height: u32) -> Option<[u32; 4]> {
    if width == 0 || height == 0 {
        return None;
    }
    let (wf, hf) = (f64::from(width), f64::from(height));
    let (mut any_front, mut any_behind) = (false, false);
    let mut hull = ScreenHull::EMPTY;
    for p in points {
        match screen_point(view_proj * p.extend(1.0), wf, hf) {
            Some(s) => {
                any_front = true;
                hull.add(s);
            }
            None => any_behind = true,
        }
    }
    if !any_front {
        return None;
    }
    if any_behind {
        return Some([0, 0, width, height]);
    }
    hull.pixel_rect(wf, hf)
}

/// The screen position `(x_s, y_s)` of the clip-space point `c`, or `None` when it is
/// behind ([`projected_bounds`]'s rule: not finite, `c.z < 0` or `c.w ≤ 0`).
pub(super) fn screen_point(c: DVec4, wf: f64, hf: f64) -> Option<(f64, f64)> {
    if !c.is_finite() || c.z < 0.0 || c.w <= 0.0 {
        return None;
    }
    Some(((c.x / c.w * 0.5 + 0.5) * wf, (0.5 - c.y / c.w * 0.5) * hf))
}

/// The screen-space extent of some points ([`screen_point`]s).
#[derive(Clone, Copy, Debug)]
pub(super) struct ScreenHull {
    min: (f64, f64),
    max: (f64, f64),
}

impl ScreenHull {
    pub(super) const EMPTY: ScreenHull = ScreenHull {
        min: (f64::INFINITY, f64::INFINITY),
        max: (f64::NEG_INFINITY, f64::NEG_INFINITY),
    };

    pub(super) fn add(&mut self, (x, y): (f64, f64)) {
        self.min = (self.min.0.min(x), self.min.1.min(y));
        self.max = (self.max.0.max(x), self.max.1.max(y));
    }

    /// `[floor(min x), floor(min y), ceil(max x), ceil(max y)]` clamped to `[0, W] × [0, H]`
    /// ([`projected_bounds`]); `None` when that is empty.
    pub(super) fn pixel_rect(&self, wf: f64, hf: f64) -> Option<[u32; 4]> {
        let clamp = |v: f64, hi: f64| if v.is_nan() { 0.0 } else { v.clamp(0.0, hi) };
        let x0 = clamp(self.min.0.floor(), wf) as u32;
        let x1 = clamp(self.max.0.ceil(), wf) as u32;
        let y0 = clamp(self.min.1.floor(), hf) as u32;
        let y1 = clamp(self.max.1.ceil(), hf) as u32;
        (x0 < x1 && y0 < y1).then_some([x0, y0, x1, y1])
    }
}
