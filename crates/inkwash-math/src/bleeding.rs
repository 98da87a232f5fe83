//! Colour bleeding: wet paint running into its neighbour where two washes touch, and onto
//! the paper around the object, as a depth-aware separable blur (after MNPR's
//! `colorBleeding`, Montesdeoca et al. 2017), on the geometry colour after the abstraction.
//!
//! Each pixel `s` has a bleed control `k` in \[0, 1\] and a depth `z` (NDC, 1 for the
//! paper). Two draws, horizontal then vertical, each blur along one axis over the taps
//! `a = −R … R`, `q = s + a·e`:
//!
//! ```text
//! R     = ⌊min(max(R, 0), 24)⌋                        the radius in px
//! w(a)  = ((R + 1)² − a²)²,  W = Σ_{a=−R..R} w(a)     integer weights, a smooth bell
//! tap q bleeds into s  iff  max(k_s, k_q)·R ≥ |a|     (the control's reach)
//!                      and  s behind q ? k_q > 0       (the nearer paint runs onto what is behind it)
//!                           : q behind s ? never       (what is behind never bleeds onto a nearer surface)
//!                           : k_s > 0                  (on one surface: where s is wet)
//! behind(u, v) = z_u − 0.0002 > z_v
//! X'_s = X_s + Σ_{q bleeds} w(a)·(X_q − X_s) / W       for the colour and for k alike
//! ```
//!
//! The horizontal draw takes `k` from the depth, 1 where the geometry covers the pixel
//! (`z < 1`) and 0 on the paper; the vertical draw takes the horizontal's blurred `k`
//! (its alpha, as MNPR does), so a pixel that the horizontal reached only faintly bleeds
//! vertically only as far. The vertical draw then blends: with `B` its blurred colour and
//! `α` its blurred control, `C' = lerp(C, B, saturate(5·α))` (MNPR's blend).
//!
//! Why these forms, not MNPR's literally:
//! - MNPR's Gaussian weights need `exp`, which Vulkan lets a GPU compute within
//!   `3 + 2·|x|` ULP; the biweight `((R + 1)² − a²)²` has a Gaussian's shape (σ ≈ R/2.6)
//!   in integers: every weight and their sum are exact in f32 up to the 24 px cap
//!   (`W < 2²⁴`, a test), so the only roundings are the products, the sums and one
//!   division, which the oracle bounds.
//! - The increments `w·(X_q − X_s)` are exactly 0 where the tap has the pixel's colour, so a
//!   pixel farther than `R` from every colour boundary is exactly unchanged (`Σ w·X / W`
//!   would round).
//! - MNPR lets a wet pixel take the colour of anything it is not behind, the paper behind
//!   it included, so the paper would bleed onto the object; here depth decides the
//!   direction both ways, and the paper-white background is tinted only within `R` px
//!   (and `R` px diagonally: the two draws reach a square) of paint.
//! - `max(k_s, k_q)·R ≥ |a|` is MNPR's `max ≥ |a|/R` without the division, so the
//!   decision is exact (a product and a comparison, both correctly rounded in Vulkan).
//!
//! Reads clamp each channel and the control to \[0, 1\] with NaN and denormals read as 0
//! ([`bleeding_of`]), and the depth likewise ([`clamp01_flushed`]), so no decision has an
//! operand a GPU may flush. (The shader's `depth_at` reads the depth as `r + g`, the two
//! parts of GL's split depth copy; from the `r32float` copy every other device makes, and
//! prop uploads, `g` is 0 and the sum is `r` after the clamp, the one depth read here.) The depth decisions are taken in f32, the depth buffer's
//! precision, in both float types ([`bleeding_behind`]). `R = 0` is the identity (the pass is skipped). With no geometry
//! (`stylize`) the depth is 0 everywhere: every pixel is wet and on one surface, and the
//! pass is a plain blur of the colours' boundaries. The painted region grows by `R`
//! ([`bleeding_radius`], [`crate::registry::spread_px`]).
//!
//! Mirror of `shaders/bleeding.wgsl`.

use crate::common::{clamp01, clamp01_flushed};
use crate::float::Float;
use crate::image::Image;
use crate::post::PostParams;
use crate::registry::StepArgs;

/// The largest radius the pass reads, in px: every weight and their sum stay exact integers
/// in f32 up to it. (No WGSL twin: the host clamps the radius, [`bleeding_radius`].)
pub const BLEEDING_MAX_RADIUS: f32 = 24.0;

/// How much nearer (in NDC depth) a pixel must be than another to count as in front of it:
/// MNPR's bleeding threshold. WGSL twin: `BLEEDING_DEPTH_THRESHOLD`.
pub const BLEEDING_DEPTH_THRESHOLD: f32 = 0.0002;

/// The blend's gain: the bled colour replaces the colour with weight `saturate(5·α)`
/// (MNPR's). WGSL twin: `BLEEDING_BLEND`.
pub const BLEEDING_BLEND: f32 = 5.0;

/// The radius, `⌊min(max(R, 0), 24)⌋` px (NaN, which the parameter's sanitising already made
/// 0, → 0): also how far the painted region grows. The GPU computes it here too, on the
/// host: it is the `BLEEDING_R` pipeline constant of `shaders/bleeding.wgsl`.
#[inline]
pub fn bleeding_radius<F: Float>(r: F) -> i32 {
    F::ZERO.max_(r).min_(F::from_f32(BLEEDING_MAX_RADIUS)).floor().to_i32()
}

/// The weight of the tap at offset `a` for radius `r`, `((r + 1)² − a²)²`, an exact
/// integer. WGSL twin: `bleeding_weight`.
#[inline]
pub fn bleeding_weight(a: i32, r: i32) -> i32 {
    let s = (r + 1) * (r + 1) - a * a;
    s * s
}

/// The weights' sum over `a = −r … r`, exact. WGSL twin: `bleeding_weight_sum`.
#[inline]
pub fn bleeding_weight_sum(r: i32) -> i32 {
    let mut total = 0;
    for a in -r..=r {
        total += bleeding_weight(a, r);
    }
    total
}

/// A colour and its control as the draws read them, [`clamp01_flushed`] each (clamped to
/// \[0,1\], NaN and denormals read as 0). WGSL twin: `bleeding_of`.
#[inline]
pub fn bleeding_of<F: Float>(c: [F; 4]) -> [F; 4] {
    c.map(clamp01_flushed)
}

/// The control the horizontal draw gives a pixel at depth `z`: 1 where the geometry covers
/// it (`z < 1`), 0 on the paper. Decided on `z` in f32, the depth buffer's precision, in both
/// float types (see [`bleeding_behind`]). WGSL twin: `bleeding_control`.
#[inline]
pub fn bleeding_control<F: Float>(z: F) -> F {
    if z.to_f32() < 1.0 {
        F::ONE
    } else {
        F::ZERO
    }
}

/// True when the pixel at depth `zu` is behind the one at `zv`: `zu − 0.0002 > zv`, in f32
/// in both float types. The depths are the depth buffer's f32 values and the threshold an
/// f32 constant, so the f32 subtraction and comparison are the decision's definition (the
/// GPU takes exactly this one: a correctly rounded subtraction of a normal constant); the
/// f64 reference takes it too, rather than the exact difference's, which at a tie (`zu − θ`
/// rounding to `zv`) would decide otherwise. WGSL twin: `bleeding_behind`.
#[inline]
pub fn bleeding_behind<F: Float>(zu: F, zv: F) -> bool {
    zu.to_f32() - BLEEDING_DEPTH_THRESHOLD > zv.to_f32()
}

/// True when the tap at offset `a` (control `kq`, depth `zq`) bleeds into the pixel (`ks`,
/// `zs`) under radius `r` (see the module docs). WGSL twin: `bleeding_bleeds`.
#[inline]
pub fn bleeding_bleeds<F: Float>(a: i32, r: i32, ks: F, zs: F, kq: F, zq: F) -> bool {
    if ks.max_(kq) * F::from_i32(r) < F::from_i32(a.abs()) {
        return false;
    }
    if bleeding_behind(zs, zq) {
        return kq > F::ZERO;
    }
    if bleeding_behind(zq, zs) {
        return false;
    }
    ks > F::ZERO
}

/// The texel `(x, y)` of one draw's input as the draw reads it: the colour, and in the
/// horizontal draw the control of its depth, in the vertical draw the horizontal's blurred
/// control (the input's alpha), each through [`bleeding_of`]. WGSL twin: `bleeding_texel`.
#[inline]
pub fn bleeding_texel<F: Float>(input: &Image<[F; 4]>, depth: &Image<F>, x: i32, y: i32, horizontal: bool) -> [F; 4] {
    let c = input.load_clamped(x, y);
    let k = if horizontal {
        bleeding_control(clamp01_flushed(depth.load_clamped(x, y)))
    } else {
        c[3]
    };
    bleeding_of([c[0], c[1], c[2], k])
}

/// One output texel of one draw at `(x, y)`: the colour and control blurred along `(dx, dy)`
/// (`(1, 0)` horizontal, `(0, 1)` vertical) over the taps that bleed into it. WGSL twin:
/// `bleeding_pixel` in `shaders/bleeding.wgsl`.
pub fn bleeding_pixel<F: Float>(
    input: &Image<[F; 4]>,
    depth: &Image<F>,
    x: u32,
    y: u32,
    r: i32,
    horizontal: bool,
) -> [F; 4] {
    let (dx, dy) = if horizontal { (1, 0) } else { (0, 1) };
    let (x, y) = (x as i32, y as i32);
    let s = bleeding_texel(input, depth, x, y, horizontal);
    let zs = clamp01_flushed(depth.load_clamped(x, y));
    let mut sum = [F::ZERO; 4];
    for a in -r..=r {
        if a == 0 {
            continue;
        }
        let (qx, qy) = (x + a * dx, y + a * dy);
        let q = bleeding_texel(input, depth, qx, qy, horizontal);
        let zq = clamp01_flushed(depth.load_clamped(qx, qy));
        if !bleeding_bleeds(a, r, s[3], zs, q[3], zq) {
            continue;
        }
        let w = F::from_i32(bleeding_weight(a, r));
        sum = [
            sum[0] + w * (q[0] - s[0]),
            sum[1] + w * (q[1] - s[1]),
            sum[2] + w * (q[2] - s[2]),
            sum[3] + w * (q[3] - s[3]),
        ];
    }
    let total = F::from_i32(bleeding_weight_sum(r));
    [
        s[0] + sum[0] / total,
        s[1] + sum[1] / total,
        s[2] + sum[2] / total,
        s[3] + sum[3] / total,
    ]
}

/// The vertical draw's blend of the pass's input colour `c` with its blurred colour and
/// control `b`: `lerp(c, b.rgb, saturate(5·b.a))`, `c` read through [`clamp01_flushed`].
/// WGSL twin: `bleeding_blend`.
#[inline]
pub fn bleeding_blend<F: Float>(c: [F; 3], b: [F; 4]) -> [F; 3] {
    let m = clamp01(F::from_f32(BLEEDING_BLEND) * b[3]);
    let c = c.map(clamp01_flushed);
    [
        c[0] + (b[0] - c[0]) * m,
        c[1] + (b[1] - c[1]) * m,
        c[2] + (b[2] - c[2]) * m,
    ]
}

/// The horizontal draw over a whole image (alpha: the blurred control). WGSL twin:
/// `fs_horizontal`.
pub fn bleeding_horizontal<F: Float>(input: &Image<[F; 3]>, depth: &Image<F>, r: i32) -> Image<[F; 4]> {
    let rgba = input.map(|c| [c[0], c[1], c[2], F::ONE]);
    Image::par_from_fn(input.width, input.height, |x, y| {
        bleeding_pixel(&rgba, depth, x, y, r, true)
    })
}

/// The vertical draw over a whole image: [`bleeding_pixel`] over the horizontal's output,
/// blended into the pass's input `c` ([`bleeding_blend`]). WGSL twin: `fs_vertical`.
pub fn bleeding_vertical<F: Float>(
    horizontal: &Image<[F; 4]>,
    c: &Image<[F; 3]>,
    depth: &Image<F>,
    r: i32,
) -> Image<[F; 3]> {
    Image::par_from_fn(c.width, c.height, |x, y| {
        bleeding_blend(c.get(x, y), bleeding_pixel(horizontal, depth, x, y, r, false))
    })
}

/// The colour bleeding of `input` at the depth `depth` (the geometry's NDC depth, or one
/// texel of 0 with no geometry; read with clamp-to-edge): the horizontal draw, then the
/// vertical one with the blend (see the module docs).
pub fn bleeding<F: Float>(input: &Image<[F; 3]>, depth: &Image<F>, p: &PostParams<F>) -> Image<[F; 3]> {
    let r = bleeding_radius(p.bleeding);
    let h = bleeding_horizontal(input, depth, r);
    bleeding_vertical(&h, input, depth, r)
}

/// Colour bleeding as a step of the reference chain ([`crate::registry::Pass::cpu`]):
/// [`bleeding`] of the first input at the geometry's depth (none, in `stylize`: depth 0).
pub fn step<F: Float>(a: &StepArgs<'_, F>) -> Image<[F; 3]> {
    match a.geometry {
        Some(g) => bleeding(a.inputs[0], g.depth, a.post),
        None => bleeding(a.inputs[0], &Image::filled(1, 1, F::ZERO), a.post),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;

    fn params(r: f32) -> PostParams<f64> {
        PostParams::new(&Params {
            bleeding: r,
            ..Params::default()
        })
    }

    const WHITE: [f64; 3] = [1.0; 3];
    const LIGHT: [f64; 3] = [0.8, 0.7, 0.5];
    const DARK: [f64; 3] = [0.2, 0.3, 0.5];

    /// A 30 × 30 object (depth 0.5) on paper (depth 1), its left half light and its right
    /// half dark; a nearer 6 × 6 square (depth 0.3, dark) overlaps its top-left corner.
    fn scene() -> (Image<[f64; 3]>, Image<f64>) {
        let near = |x: u32, y: u32| (14..20).contains(&x) && (14..20).contains(&y);
        let object = |x: u32, y: u32| (16..46).contains(&x) && (16..46).contains(&y);
        let colour = Image::from_fn(64, 64, |x, y| {
            if near(x, y) {
                DARK
            } else if object(x, y) {
                if x < 31 {
                    LIGHT
                } else {
                    DARK
                }
            } else {
                WHITE
            }
        });
        let depth = Image::from_fn(64, 64, |x, y| {
            if near(x, y) {
                0.3
            } else if object(x, y) {
                0.5
            } else {
                1.0
            }
        });
        (colour, depth)
    }

    /// Chebyshev distance from `(x, y)` to the nearest pixel where `differs` holds.
    fn distance_to(img: &Image<[f64; 3]>, x: u32, y: u32, differs: impl Fn(u32, u32) -> bool) -> u32 {
        let mut best = u32::MAX;
        for qy in 0..img.height {
            for qx in 0..img.width {
                if differs(qx, qy) {
                    best = best.min(qx.abs_diff(x).max(qy.abs_diff(y)));
                }
            }
        }
        best
    }

    #[test]
    fn weights_are_exact_in_f32_up_to_the_cap() {
        let cap = bleeding_radius(f32::INFINITY);
        assert_eq!(cap, 24);
        for r in 0..=cap {
            let total = bleeding_weight_sum(r);
            assert!(total < 1 << 24, "R = {r}: W = {total}");
            assert_eq!(f64::from(total as f32), f64::from(total));
            // A bell: largest at the centre, falling to the ends, never 0 inside.
            for a in 1..=r {
                assert!(bleeding_weight(a, r) < bleeding_weight(a - 1, r) && bleeding_weight(a, r) > 0);
            }
        }
    }

    #[test]
    fn the_radius_is_clamped() {
        assert_eq!(bleeding_radius(-3.0f32), 0);
        assert_eq!(bleeding_radius(2.9f32), 2);
        assert_eq!(bleeding_radius(1e9f32), 24);
    }

    /// The issue's property: a pixel farther than R from every colour boundary is unchanged.
    #[test]
    fn pixels_farther_than_r_from_every_boundary_are_unchanged() {
        let (img, depth) = scene();
        for r in [1.0, 3.0, 6.0] {
            let out = bleeding(&img, &depth, &params(r));
            let ri = r as u32;
            let mut changed = 0;
            for y in 0..64 {
                for x in 0..64 {
                    let d = distance_to(&img, x, y, |qx, qy| img.get(qx, qy) != img.get(x, y));
                    if d > ri {
                        assert_eq!(out.get(x, y), img.get(x, y), "R = {r} ({x}, {y})");
                    } else if out.get(x, y) != img.get(x, y) {
                        changed += 1;
                    }
                }
            }
            assert!(changed > 0, "R = {r}: nothing bled");
        }
    }

    /// The issue's property: the paper around the object is tinted at most R px from it
    /// (Chebyshev), and it is tinted there.
    #[test]
    fn the_paper_is_tinted_only_within_the_reach() {
        let (img, depth) = scene();
        for r in [2.0, 5.0] {
            let out = bleeding(&img, &depth, &params(r));
            let ri = r as u32;
            let mut tinted = 0;
            for y in 0..64 {
                for x in 0..64 {
                    if img.get(x, y) != WHITE {
                        continue;
                    }
                    let d = distance_to(&img, x, y, |qx, qy| img.get(qx, qy) != WHITE);
                    if out.get(x, y) != WHITE {
                        tinted += 1;
                        assert!(d <= ri, "R = {r} ({x}, {y}): tinted {d} px from paint");
                        // A tint towards the paint, never darker than the darkest paint.
                        assert!(out.get(x, y).iter().all(|v| (0.2..=1.0).contains(v)));
                    }
                }
            }
            assert!(tinted > 0, "R = {r}: the paper was never tinted");
        }
    }

    /// Depth decides the direction: the paper never bleeds onto the object (its silhouette
    /// keeps its colour where it meets the paper), and the farther object never bleeds onto
    /// the nearer square, while the square bleeds onto it.
    #[test]
    fn what_is_behind_never_bleeds_onto_a_nearer_surface() {
        let (img, depth) = scene();
        let out = bleeding(&img, &depth, &params(4.0));
        // The object's bottom-right corner touches only paper and its own dark half.
        for (x, y) in [(45, 45), (45, 30), (40, 45)] {
            assert_eq!(out.get(x, y), DARK, "({x}, {y})");
        }
        // The near square's pixels stay dark: nothing behind them bleeds in.
        for y in 14..20 {
            for x in 14..20 {
                assert_eq!(out.get(x, y), DARK, "({x}, {y})");
            }
        }
        // Just outside the square, on the light half of the object, the square's dark
        // paint has run in.
        let c = out.get(20, 17);
        assert!(c[0] < LIGHT[0] && c[1] < LIGHT[1], "{c:?}");
    }

    /// On one surface both washes run into each other across their seam.
    #[test]
    fn two_washes_on_one_surface_bleed_both_ways() {
        let (img, depth) = scene();
        let out = bleeding(&img, &depth, &params(4.0));
        let (l, d) = (out.get(30, 30), out.get(31, 30));
        assert!(l[0] < LIGHT[0] && d[0] > DARK[0], "{l:?} {d:?}");
        // The blend keeps the colours between the two washes.
        assert!((DARK[0]..=LIGHT[0]).contains(&l[0]) && (DARK[0]..=LIGHT[0]).contains(&d[0]));
    }

    #[test]
    fn zero_radius_is_the_identity_and_nan_never_spreads() {
        let (img, depth) = scene();
        assert_eq!(bleeding(&img, &depth, &params(0.0)), img);
        let mut img = Image::filled(9, 9, [0.4f64, 0.6, 0.8]);
        img.data[40] = [f64::NAN, 1e-40, 2.0];
        let out = bleeding(&img, &Image::filled(1, 1, 0.0), &params(2.0));
        assert!(out
            .data
            .iter()
            .flatten()
            .all(|v| v.is_finite() && (0.0..=1.0).contains(v)));
    }

    /// Without geometry (stylize: depth 0 everywhere) the pass is a plain blur of the
    /// boundaries, symmetric on both sides.
    #[test]
    fn without_depth_both_sides_of_a_boundary_bleed() {
        let img = Image::from_fn(16, 4, |x, _| if x < 8 { [0.0; 3] } else { [1.0; 3] });
        let out = bleeding(&img, &Image::filled(1, 1, 0.0), &params(3.0));
        let (a, b) = (out.get(7, 1)[0], out.get(8, 1)[0]);
        assert!(a > 0.0 && b < 1.0 && (a + b - 1.0).abs() < 1e-12, "{a} {b}");
        assert_eq!(out.get(3, 1), [0.0; 3]);
        assert_eq!(out.get(12, 1), [1.0; 3]);
    }
}
