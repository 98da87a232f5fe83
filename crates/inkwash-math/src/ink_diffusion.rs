//! Ink diffusion: ink spreads from the strokes into absorbent xuan paper, a soft, irregular
//! border that reaches at most `R` px.
//!
//! Chu and Tai (MoXi, 2005) simulate the water and pigment flowing through the paper's
//! fibres with a lattice-Boltzmann solver: minutes per frame, and a result that depends on
//! the order of floating-point sums over many steps. This pass is a one-step, per-pixel
//! approximation of what that flow leaves behind, chosen so that it is a fixed formula the
//! GPU and this mirror evaluate the same way. The ink's density `1 − C` diffuses: each pixel
//! `p` takes the darker of its own colour and the average ink density of the disk around it,
//! weighted by a soft kernel whose reach follows the paper's absorbency at `p`:
//!
//! ```text
//! R_c = min(max(R, 0), 8)                       the amount, clamped (loop radius ⌊R_c⌋)
//! a_p = (R_c + 1) · (0.25 + 0.75 · t_p · h_p)   the reach at p: t the turbulence (how wet
//!                                               the paper is there), h the paper grain
//!                                               (its fibres); + 1 so that the last pixel
//!                                               of the disk, d = ⌊R_c⌋, can take ink
//! w_q = saturate(1 − d² / a_p²)                 d² = dx² + dy², over the disk
//!                                               d² ≤ ⌊R_c⌋², p itself included (w = 1)
//! spread = 1 − Σ w_q·(1 − ink(C_q)) / Σ w_q     the diffused colour, per channel
//! C'_p = min(C_p, spread)                       per channel
//! ```
//!
//! An average, not a dilation: a thin stroke spreads as a faint fringe that fades with the
//! share of the disk it covers, never as a blot of its own darkness, and a wide wash bleeds
//! at about half its density at its border.
//!
//! `ink(C)` is the colour clamped to \[0,1\], with a NaN channel read as 1 (no ink), so a
//! neighbour's bad value never spreads. The properties hold by construction: the output is
//! never lighter than the input in any channel, so the ink density `1 − C` never decreases;
//! only ink in the disk, `d ≤ ⌊R_c⌋`, reaches `p`, so ink spreads at most `R` px (and at
//! most 8); and the reach varies with the textures at the receiving pixel, so the border is
//! irregular, not a constant-width offset. The kernel is soft: its weight falls to nothing at
//! the reach. `R = 0` is the identity (and `R < 1`, a disk of the pixel alone, returns it as
//! it is). In a flat region the average is the colour itself up to the rounding of the sums
//! (a few ULP, which the minimum may take). `Σ w ≥ 1` (the centre's
//! own weight is exactly 1), so the division is always defined.
//!
//! The pass is meant for `--style ink` (ink on absorbent paper) but works on any colour: a
//! watercolour wash spreads as a soft halo. It runs on the geometry colour after gaps and
//! overlaps, before the granulation, outside the fused kernel. Ink spreads onto blank paper,
//! so the painted region grows by `⌊R_c⌋` px ([`ink_diffusion_radius`]).
//!
//! Mirror of `shaders/ink_diffusion.wgsl`.

use crate::common::{bilinear_repeat, clamp01, is_nan, pixel_centre, texture_position, turbulence_position};
use crate::float::Float;
use crate::image::Image;
use crate::post::PostParams;
use crate::registry::StepArgs;

/// The largest amount the pass reads, in px: `R` is clamped to it, so the loop stays
/// bounded (17 × 17 texels) for any parameter. WGSL twin: `INK_DIFFUSION_MAX_RADIUS`.
pub const INK_DIFFUSION_MAX_RADIUS: f32 = 8.0;

/// The share of the reach that the least absorbent paper keeps. WGSL twin:
/// `INK_ABSORBENCY_MIN`.
pub const INK_ABSORBENCY_MIN: f32 = 0.25;

/// The amount `R` clamped to \[0, 8\] px (NaN, which the parameter's sanitising already made
/// 0, → 0). WGSL twin: `ink_diffusion_amount`.
#[inline]
pub fn ink_diffusion_amount<F: Float>(r: F) -> F {
    F::ZERO.max_(r).min_(F::from_f32(INK_DIFFUSION_MAX_RADIUS))
}

/// The radius of the disk the pass reads, `⌊min(max(R, 0), 8)⌋` px: also how far the
/// painted region must grow. WGSL twin: `ink_diffusion_radius`.
#[inline]
pub fn ink_diffusion_radius<F: Float>(r: F) -> i32 {
    ink_diffusion_amount(r).floor().to_i32()
}

/// The reach at a pixel whose turbulence is `t` and paper grain `h`:
/// `(R_c + 1) · (0.25 + 0.75 · t · h)`. WGSL twin: `ink_reach`.
#[inline]
pub fn ink_reach<F: Float>(amount: F, t: F, h: F) -> F {
    let m = F::from_f32(INK_ABSORBENCY_MIN);
    (amount + F::ONE) * (m + (F::ONE - m) * t * h)
}

/// One channel of a neighbour's ink: clamped to \[0,1\], NaN read as 1 (no ink). WGSL twin:
/// `ink_channel`.
#[inline]
pub fn ink_channel<F: Float>(x: F) -> F {
    if is_nan(x) {
        F::ONE
    } else {
        clamp01(x)
    }
}

/// A neighbour's ink, [`ink_channel`] per channel. WGSL twin: `ink_of`.
#[inline]
pub fn ink_of<F: Float>(c: [F; 3]) -> [F; 3] {
    c.map(ink_channel)
}

/// The kernel's weight at `d2` px² under the reach `a`: `saturate(1 − d2/a²)`. WGSL twin:
/// `ink_weight`.
#[inline]
pub fn ink_weight<F: Float>(d2: F, a: F) -> F {
    clamp01(F::ONE - d2 / (a * a))
}

/// One output pixel of ink diffusion at `(x, y)`: the darker, per channel, of its own colour
/// and the weighted average ink of the disk of radius [`ink_diffusion_radius`] around it,
/// read with clamp-to-edge (see the module docs). WGSL twin: `ink_diffusion_pixel` in
/// `shaders/ink_diffusion.wgsl`.
#[inline]
pub fn ink_diffusion_pixel<F: Float>(
    input: &Image<[F; 3]>,
    paper: &Image<F>,
    turbulence: &Image<F>,
    x: u32,
    y: u32,
    p: &PostParams<F>,
) -> [F; 3] {
    let c = input.get(x, y);
    let amount = ink_diffusion_amount(p.ink_diffusion);
    let r = ink_diffusion_radius(p.ink_diffusion);
    if r == 0 {
        return c;
    }
    let q = pixel_centre::<F>(x, y);
    let u = turbulence_position(q, p.texture_scale);
    let t = texture_position(q, p.texture_scale);
    let a = ink_reach(amount, bilinear_repeat(turbulence, u), bilinear_repeat(paper, t));
    let mut density = [F::ZERO; 3];
    let mut weight = F::ZERO;
    for dy in -r..=r {
        for dx in -r..=r {
            let d2 = dx * dx + dy * dy;
            if d2 > r * r {
                continue;
            }
            let w = ink_weight(F::from_i32(d2), a);
            let ink = ink_of(input.load_clamped(x as i32 + dx, y as i32 + dy));
            density = [
                density[0] + w * (F::ONE - ink[0]),
                density[1] + w * (F::ONE - ink[1]),
                density[2] + w * (F::ONE - ink[2]),
            ];
            weight = weight + w;
        }
    }
    let spread = density.map(|d| F::ONE - d / weight);
    [c[0].min_(spread[0]), c[1].min_(spread[1]), c[2].min_(spread[2])]
}

/// Ink diffusion over a whole image. See [`ink_diffusion_pixel`].
pub fn ink_diffusion<F: Float>(
    input: &Image<[F; 3]>,
    paper: &Image<F>,
    turbulence: &Image<F>,
    p: &PostParams<F>,
) -> Image<[F; 3]> {
    Image::par_from_fn(input.width, input.height, |x, y| {
        ink_diffusion_pixel(input, paper, turbulence, x, y, p)
    })
}

/// Ink diffusion as a step of the reference chain ([`crate::registry::Pass::cpu`]):
/// [`ink_diffusion`] of the first input with the paper grain and the turbulence.
pub fn step<F: Float>(a: &StepArgs<'_, F>) -> Image<[F; 3]> {
    ink_diffusion(a.inputs[0], &a.tex.paper, &a.tex.turbulence, a.post)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;
    use crate::reference::Textures;
    use crate::texture::ProceduralTextures;

    /// A straight vertical ink stroke (x in 20..26) and a dot on blank paper.
    fn scene() -> Image<[f64; 3]> {
        Image::from_fn(64, 48, |x, y| {
            let (fx, fy) = (f64::from(x), f64::from(y));
            if (20..26).contains(&x) {
                [0.06, 0.06, 0.08]
            } else if (fx - 48.0).powi(2) + (fy - 24.0).powi(2) < 4.0 {
                [0.3, 0.3, 0.32]
            } else {
                [1.0; 3]
            }
        })
    }

    fn run(r: f32) -> (Image<[f64; 3]>, Image<[f64; 3]>) {
        let img = scene();
        let tex = Textures::<f64>::from_procedural(&ProceduralTextures::generate(64, 48, 7));
        let p = PostParams::new(&Params {
            ink_diffusion: r,
            ..Params::default()
        });
        let out = ink_diffusion(&img, &tex.paper, &tex.turbulence, &p);
        (img, out)
    }

    /// The distance from `(x, y)` to the nearest inked (not pure white) pixel of `img`.
    fn ink_distance(img: &Image<[f64; 3]>, x: u32, y: u32) -> f64 {
        let mut best = f64::INFINITY;
        for qy in 0..img.height {
            for qx in 0..img.width {
                if img.get(qx, qy) != [1.0; 3] {
                    best = best.min((f64::from(qx) - f64::from(x)).hypot(f64::from(qy) - f64::from(y)));
                }
            }
        }
        best
    }

    #[test]
    fn zero_and_sub_pixel_amounts_are_the_identity() {
        for r in [0.0, 0.5, 0.99, -3.0] {
            let (img, out) = run(r);
            assert_eq!(out, img, "R = {r}");
        }
    }

    /// Issue properties: ink density never decreases (no channel gets lighter), and ink
    /// spreads at most R px (and at most 8 px for any R).
    #[test]
    fn density_never_decreases_and_spreads_at_most_r() {
        for r in [1.0f32, 2.5, 4.0, 8.0, 1e6] {
            let (img, out) = run(r);
            let reach = f64::from(r.min(INK_DIFFUSION_MAX_RADIUS));
            let mut spread = 0;
            for y in 0..img.height {
                for x in 0..img.width {
                    let (a, b) = (img.get(x, y), out.get(x, y));
                    assert!((0..3).all(|k| b[k] <= a[k]), "R = {r}: ({x}, {y}) got lighter");
                    if a != b {
                        spread += 1;
                        let d = ink_distance(&img, x, y);
                        assert!(d <= reach, "R = {r}: ({x}, {y}) changed {d} px from the ink");
                    }
                }
            }
            assert!(spread > 16, "R = {r}: only {spread} pixels took ink");
        }
    }

    /// Issue property: the border is irregular, not a constant-width offset: right of the
    /// straight stroke, how far the ink reaches differs from row to row.
    #[test]
    fn the_border_is_irregular() {
        let (img, out) = run(6.0);
        let widths: Vec<u32> = (0..img.height)
            .map(|y| (26..40).take_while(|&x| out.get(x, y) != [1.0; 3]).count() as u32)
            .collect();
        let (lo, hi) = (widths.iter().min().unwrap(), widths.iter().max().unwrap());
        let mut distinct = widths.clone();
        distinct.sort_unstable();
        distinct.dedup();
        assert!(hi - lo >= 2 && distinct.len() >= 3, "widths {widths:?}");
        assert!(*hi <= 6, "widths {widths:?}");
    }

    /// A NaN neighbour is no ink: it never spreads; a NaN centre stays NaN (the pass makes
    /// no new NaN), as every pass leaves it to the final clamp.
    #[test]
    fn nan_never_spreads() {
        let mut img = Image::from_fn(9, 9, |_, _| [1.0f32; 3]);
        img.data[40] = [f32::NAN, 0.2, f32::NAN];
        let tex = Textures::<f32>::from_procedural(&ProceduralTextures::generate(9, 9, 7));
        let p = PostParams::new(&Params {
            ink_diffusion: 3.0,
            ..Params::default()
        });
        let out = ink_diffusion(&img, &tex.paper, &tex.turbulence, &p);
        for (i, c) in out.data.iter().enumerate() {
            if i != 40 {
                assert_eq!(c[0], 1.0, "{i}");
                assert_eq!(c[2], 1.0, "{i}");
                assert!(c[1] <= 1.0 && !c[1].is_nan(), "{i}");
            }
        }
        assert!(out.data[40][0].is_nan());
    }
}
