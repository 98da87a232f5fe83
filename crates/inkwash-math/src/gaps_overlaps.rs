//! Gaps and overlaps: where two washes meet, a hand either leaves a thin line of bare paper
//! between them (gaps) or lays the later wash over the edge of the earlier one, which darkens
//! the seam (overlaps).
//!
//! MNPR (Montesdeoca et al.) finds the seams from its edge buffer and pushes or pulls the
//! colour along them. Here the seams are found from the colours themselves, so that every
//! decision is exact in f32 (the GPU and this mirror agree bit for bit) and the two
//! properties hold by construction. With `K` the amount in px (`K < 0` gaps, `K > 0`
//! overlaps) and `r = ⌊min(|K|, 8)⌋` the radius of the disk `dx² + dy² ≤ r²`:
//!
//! ```text
//! a colour boundary:  q and p are both painted (not pure white) and differ,
//!                     max_k |C_p,k − C_q,k| > 0.1
//! its value:          v(C) = max(C.r, C.g, C.b)
//! gaps    (K < 0):    p becomes paper white (exactly 1) when a boundary neighbour q in the
//!                     disk is lighter, v(q) > v(p): the darker wash stops short of the
//!                     lighter one and a line of paper |K| px wide shows between them
//! overlaps (K > 0):   p becomes C_p · min_q C_q (per channel, over the boundary neighbours
//!                     in the disk that are darker, v(q) < v(p)): the darker, later wash
//!                     glazes over the lighter one for K px
//! ```
//!
//! Both use only subtractions, absolute values, comparisons, minima and (for overlaps) one
//! product per channel, on colours whose denormal channels are read as 0 ([`flush_wash`]):
//! Vulkan lets a GPU flush a denormal operand in any one operation, which would make a value
//! comparison device-dependent; flushed first, no comparison or product has one. The properties: paper appears only within `|K|` px of a colour
//! boundary (gaps); nothing changes more than `K` px from one, and what changes darkens
//! (overlaps, for colours in \[0, 1\]). Blank paper is a fixed point and never counts as a
//! wash (a silhouette against the paper has no seam), so the painted region does not grow.
//! `K = 0` is the identity (and `|K| < 1` changes nothing). The pass runs on the
//! geometry colour (after the abstraction), before the granulation, so that the seams are those of the clean cel
//! bands; it is outside the fused kernel.
//!
//! Mirror of `shaders/gaps_overlaps.wgsl`.

use crate::common::{flush_denormal, is_white};
use crate::float::Float;
use crate::image::Image;
use crate::post::PostParams;
use crate::registry::StepArgs;

/// The largest radius the pass reads, in px: `|K|` is clamped to it, so the loop stays
/// bounded (17 × 17 texels) for any parameter. WGSL twin: `GAPS_OVERLAPS_MAX_RADIUS`.
pub const GAPS_OVERLAPS_MAX_RADIUS: f32 = 8.0;

/// How far apart two colours must be, in their largest channel difference, to be two
/// washes rather than one (about 25/255). WGSL twin: `GAPS_OVERLAPS_THRESHOLD`.
pub const GAPS_OVERLAPS_THRESHOLD: f32 = 0.1;

/// A colour with its denormal channels read as 0 (NaN and the rest as they are). WGSL twin:
/// `flush_wash`.
#[inline]
pub fn flush_wash<F: Float>(c: [F; 3]) -> [F; 3] {
    c.map(flush_denormal)
}

/// The radius of the disk the pass reads, `⌊min(|K|, 8)⌋` px (0 for NaN, which the
/// parameter's sanitising already made 0). WGSL twin: `gaps_overlaps_radius`.
#[inline]
pub fn gaps_overlaps_radius<F: Float>(k: F) -> i32 {
    F::ZERO
        .max_(k.abs())
        .min_(F::from_f32(GAPS_OVERLAPS_MAX_RADIUS))
        .floor()
        .to_i32()
}

/// The value of a colour, `max(r, g, b)` (NaN channels skipped as `max_` skips them). WGSL
/// twin: `wash_value`.
#[inline]
pub fn wash_value<F: Float>(c: [F; 3]) -> F {
    c[0].max_(c[1]).max_(c[2])
}

/// True when `a` and `b` are two washes: their largest channel difference exceeds
/// [`GAPS_OVERLAPS_THRESHOLD`] (a NaN difference does not count). WGSL twin: `is_seam`.
#[inline]
pub fn is_seam<F: Float>(a: [F; 3], b: [F; 3]) -> bool {
    let d = (a[0] - b[0]).abs().max_((a[1] - b[1]).abs()).max_((a[2] - b[2]).abs());
    d > F::from_f32(GAPS_OVERLAPS_THRESHOLD)
}

/// One output pixel of gaps and overlaps at `(x, y)`, reading the disk of radius
/// [`gaps_overlaps_radius`] around it with clamp-to-edge (see the module docs). WGSL twin:
/// `gaps_overlaps_pixel` in `shaders/gaps_overlaps.wgsl`.
#[inline]
pub fn gaps_overlaps_pixel<F: Float>(input: &Image<[F; 3]>, x: u32, y: u32, p: &PostParams<F>) -> [F; 3] {
    let original = input.get(x, y);
    if is_white(original) {
        return original;
    }
    let c = flush_wash(original);
    let k = p.gaps_overlaps;
    let r = gaps_overlaps_radius(k);
    let v = wash_value(c);
    let gaps = k < F::ZERO;
    let mut found = false;
    let mut darkest = [F::ONE; 3];
    for dy in -r..=r {
        for dx in -r..=r {
            if dx * dx + dy * dy > r * r {
                continue;
            }
            let q = flush_wash(input.load_clamped(x as i32 + dx, y as i32 + dy));
            if is_white(q) || !is_seam(c, q) {
                continue;
            }
            let vq = wash_value(q);
            if gaps {
                if vq > v {
                    found = true;
                }
            } else if vq < v {
                found = true;
                darkest = [darkest[0].min_(q[0]), darkest[1].min_(q[1]), darkest[2].min_(q[2])];
            }
        }
    }
    if !found {
        return original;
    }
    if gaps {
        [F::ONE; 3]
    } else {
        [c[0] * darkest[0], c[1] * darkest[1], c[2] * darkest[2]]
    }
}

/// Gaps and overlaps over a whole image. See [`gaps_overlaps_pixel`].
pub fn gaps_overlaps<F: Float>(input: &Image<[F; 3]>, p: &PostParams<F>) -> Image<[F; 3]> {
    Image::par_from_fn(input.width, input.height, |x, y| gaps_overlaps_pixel(input, x, y, p))
}

/// Gaps and overlaps as a step of the reference chain ([`crate::registry::Pass::cpu`]):
/// [`gaps_overlaps`] of the first input.
pub fn step<F: Float>(a: &StepArgs<'_, F>) -> Image<[F; 3]> {
    gaps_overlaps(a.inputs[0], a.post)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;

    /// Three vertical washes on paper: white for x < 6, a light wash, a darker one, and a
    /// small dark disc inside the light wash.
    fn scene() -> Image<[f64; 3]> {
        Image::from_fn(60, 40, |x, y| {
            let (fx, fy) = (f64::from(x), f64::from(y));
            if x < 6 {
                [1.0; 3]
            } else if (fx - 18.0).powi(2) + (fy - 20.0).powi(2) < 16.0 {
                [0.1, 0.2, 0.5]
            } else if x < 32 {
                // A gentle gradient inside one wash: no seam.
                [0.8 - 0.002 * fx, 0.7, 0.4 + 0.001 * fy]
            } else {
                [0.3, 0.35, 0.6]
            }
        })
    }

    fn params(k: f64) -> PostParams<f64> {
        PostParams::new(&Params {
            gaps_overlaps: k as f32,
            ..Params::default()
        })
    }

    /// The distance in px from `(x, y)` to the nearest pixel across a seam (both painted).
    fn seam_distance(img: &Image<[f64; 3]>, x: u32, y: u32) -> f64 {
        let c = img.get(x, y);
        let mut best = f64::INFINITY;
        for qy in 0..img.height {
            for qx in 0..img.width {
                let q = img.get(qx, qy);
                if !is_white(c) && !is_white(q) && is_seam(c, q) {
                    let d = (f64::from(qx) - f64::from(x)).hypot(f64::from(qy) - f64::from(y));
                    best = best.min(d);
                }
            }
        }
        best
    }

    #[test]
    fn zero_and_sub_pixel_amounts_are_the_identity_and_paper_stays_paper() {
        let img = scene();
        for k in [0.0, 0.5, -0.9] {
            assert_eq!(gaps_overlaps(&img, &params(k)), img, "K = {k}");
        }
        for k in [-3.0, 3.0, 1e6, -1e6] {
            let out = gaps_overlaps(&img, &params(k));
            for y in 0..img.height {
                for x in 0..6 {
                    assert_eq!(out.get(x, y), [1.0; 3], "K = {k}, ({x}, {y})");
                }
            }
        }
    }

    /// Issue property: with K < 0, paper-coloured pixels appear only within |K| px of a
    /// colour boundary; and a seam does get its line of paper.
    #[test]
    fn gaps_leave_paper_only_near_seams() {
        let img = scene();
        for k in [-1.0, -2.0, -3.5] {
            let out = gaps_overlaps(&img, &params(k));
            let mut opened = 0;
            for y in 0..img.height {
                for x in 6..img.width {
                    if is_white(out.get(x, y)) {
                        opened += 1;
                        let d = seam_distance(&img, x, y);
                        assert!(d <= -k, "K = {k}: paper at ({x}, {y}), {d} px from a seam");
                    } else {
                        assert_eq!(out.get(x, y), img.get(x, y), "K = {k}: a gap only opens paper");
                    }
                }
            }
            // The seam between the washes at x = 32 (40 rows) and around the disc.
            assert!(opened >= 40 * (-k as usize), "K = {k}: only {opened} pixels opened");
        }
    }

    /// Issue property: with K > 0, seams darken, and nothing changes more than K px from a
    /// boundary.
    #[test]
    fn overlaps_darken_seams_and_nothing_farther() {
        let img = scene();
        for k in [1.0, 2.0, 4.0] {
            let out = gaps_overlaps(&img, &params(k));
            let mut darkened = 0;
            for y in 0..img.height {
                for x in 0..img.width {
                    let (a, b) = (img.get(x, y), out.get(x, y));
                    if a != b {
                        darkened += 1;
                        assert!(seam_distance(&img, x, y) <= k, "K = {k}: ({x}, {y}) changed");
                        assert!((0..3).all(|i| b[i] <= a[i]), "K = {k}: ({x}, {y}) lightened");
                        assert!(wash_value(b) < wash_value(a), "K = {k}: ({x}, {y}) not darker");
                    }
                }
            }
            assert!(
                darkened >= 40 * (k as usize),
                "K = {k}: only {darkened} pixels darkened"
            );
        }
    }

    #[test]
    fn radius_is_clamped_and_whole() {
        assert_eq!(gaps_overlaps_radius(0.0f32), 0);
        assert_eq!(gaps_overlaps_radius(-2.7f32), 2);
        assert_eq!(gaps_overlaps_radius(1e30f32), 8);
        assert_eq!(gaps_overlaps_radius(f32::NAN), 0);
    }
}
