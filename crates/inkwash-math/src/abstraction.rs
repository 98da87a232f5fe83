//! Abstraction: the morphological smoothing of Bousseau et al. 2006, an opening then a
//! closing with a disk of radius `K`, on the geometry colour before any other post pass. It
//! removes details smaller than the brush: a speck, a thin line or a narrow gap narrower
//! than the disk disappears, and a region wider than it keeps its colour and, up to the
//! disk's rounding of its corners, its shape.
//!
//! ```text
//! K_c = min(max(K, 0), 8)              the radius, clamped (disk radius r = ⌊K_c⌋)
//! D   = { (dx, dy) : dx² + dy² ≤ r² }  the disk, the pixel itself included
//! erode(C)(p)  = min over q ∈ p + D of C(q)     per channel, clamp-to-edge reads
//! dilate(C)(p) = max over q ∈ p + D of C(q)
//! open  = dilate ∘ erode                removes what is lighter than its surroundings
//! close = erode ∘ dilate                removes what is darker than its surroundings
//! C' = close(open(C)) = erode(dilate(dilate(erode(C))))
//! ```
//!
//! The morphology is per channel (the colour-image form of grey-scale morphology): a pixel
//! of one wash between two others takes, channel by channel, the extremes of its disk. The
//! four steps run in that order as the four draws of one pass (`fs_erode`, `fs_dilate`,
//! `fs_dilate`, `fs_erode`; the registry's [`crate::registry::Pass::steps`]). Each reads
//! its input through [`abstraction_of`] ([`clamp01_flushed`] per channel): clamped to \[0,1\] with NaN read as 0 and a
//! denormal read as 0, so that no minimum or maximum has an operand a GPU may flush or
//! order differently. Minima and maxima are exact, so the GPU and this mirror agree bit for
//! bit in every intermediate format (every value a step writes is one its input held).
//!
//! The exact disk, not a separable square: a square of side `2r + 1` would round nothing
//! and square off every curve. `K = 0` is the identity (and `K < 1`, a disk of the pixel
//! alone, returns each pixel clamped; the pass is skipped at the parameter's identity, 0).
//! The properties: an isolated feature that the disk does not fit in disappears (opening
//! removes a light one, closing a dark one), and a region that contains a disk around each
//! of its pixels keeps its colour there. White is a fixed point far from paint; near paint
//! the opening fills a gap of paper narrower than the disk (paper is the lighter feature
//! there, which the opening removes), so paint reaches at most
//! `r` px past the geometry: the painted region grows by `r` ([`abstraction_radius`],
//! [`crate::registry::spread_px`]).
//!
//! Mirror of `shaders/abstraction.wgsl`.

use crate::common::clamp01_flushed;
use crate::float::Float;
use crate::image::Image;
use crate::post::PostParams;
use crate::registry::StepArgs;

/// The largest radius the pass reads, in px: `K` is clamped to it, so each step's loop stays
/// bounded (17 × 17 texels) for any parameter. WGSL twin: `ABSTRACTION_MAX_RADIUS`.
pub const ABSTRACTION_MAX_RADIUS: f32 = 8.0;

/// The radius of the disk, `⌊min(max(K, 0), 8)⌋` px (NaN, which the parameter's sanitising
/// already made 0, → 0): also how far the painted region grows. WGSL twin:
/// `abstraction_radius`.
#[inline]
pub fn abstraction_radius<F: Float>(k: F) -> i32 {
    F::ZERO
        .max_(k)
        .min_(F::from_f32(ABSTRACTION_MAX_RADIUS))
        .floor()
        .to_i32()
}

/// A colour as the steps read it, [`clamp01_flushed`] per channel (clamped to \[0,1\], NaN
/// and denormals read as 0). WGSL twin: `abstraction_of`.
#[inline]
pub fn abstraction_of<F: Float>(c: [F; 3]) -> [F; 3] {
    c.map(clamp01_flushed)
}

/// One output pixel of one step at `(x, y)`: per channel, the maximum (`dilate`) or the
/// minimum (else) of [`abstraction_of`] over the disk of radius `r`, read with
/// clamp-to-edge, the pixel itself first, then row by row. WGSL twin: `disk_pixel` in
/// `shaders/abstraction.wgsl`.
#[inline]
pub fn disk_pixel<F: Float>(input: &Image<[F; 3]>, x: u32, y: u32, r: i32, dilate: bool) -> [F; 3] {
    let mut m = abstraction_of(input.get(x, y));
    for dy in -r..=r {
        for dx in -r..=r {
            if dx * dx + dy * dy > r * r {
                continue;
            }
            let c = abstraction_of(input.load_clamped(x as i32 + dx, y as i32 + dy));
            m = if dilate {
                [m[0].max_(c[0]), m[1].max_(c[1]), m[2].max_(c[2])]
            } else {
                [m[0].min_(c[0]), m[1].min_(c[1]), m[2].min_(c[2])]
            };
        }
    }
    m
}

/// One step over a whole image: [`disk_pixel`] at every pixel. WGSL twins: `fs_erode`
/// (`dilate` false) and `fs_dilate`.
pub fn disk_step<F: Float>(input: &Image<[F; 3]>, r: i32, dilate: bool) -> Image<[F; 3]> {
    Image::par_from_fn(input.width, input.height, |x, y| disk_pixel(input, x, y, r, dilate))
}

/// The four steps in order, erode, dilate, dilate, erode: the pass's
/// [`crate::registry::Pass::steps`] (`true` for `fs_dilate`). WGSL twin: the registry's list.
pub const ABSTRACTION_STEPS: [bool; 4] = [false, true, true, false];

/// The abstraction of `input`: the opening then the closing with the disk of radius
/// [`abstraction_radius`] (see the module docs).
pub fn abstraction<F: Float>(input: &Image<[F; 3]>, p: &PostParams<F>) -> Image<[F; 3]> {
    let r = abstraction_radius(p.abstraction);
    let mut img = input.clone();
    for dilate in ABSTRACTION_STEPS {
        img = disk_step(&img, r, dilate);
    }
    img
}

/// Abstraction as a step of the reference chain ([`crate::registry::Pass::cpu`]):
/// [`abstraction`] of the first input.
pub fn step<F: Float>(a: &StepArgs<'_, F>) -> Image<[F; 3]> {
    abstraction(a.inputs[0], a.post)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;

    fn params(k: f32) -> PostParams<f64> {
        PostParams::new(&Params {
            abstraction: k,
            ..Params::default()
        })
    }

    const WASH: [f64; 3] = [0.3, 0.5, 0.7];
    const WHITE: [f64; 3] = [1.0; 3];

    /// A 40 × 40 wash on white paper with, inside it, a light speck of 3 × 3 and a dark
    /// line 2 px wide, and outside it a dark dot of 2 × 2.
    fn scene() -> Image<[f64; 3]> {
        Image::from_fn(64, 64, |x, y| {
            let inside = (8..48).contains(&x) && (8..48).contains(&y);
            if (20..23).contains(&x) && (20..23).contains(&y) {
                WHITE
            } else if inside && (30..32).contains(&y) && (12..44).contains(&x) {
                [0.1, 0.1, 0.1]
            } else if (56..58).contains(&x) && (56..58).contains(&y) {
                [0.0; 3]
            } else if inside {
                WASH
            } else {
                WHITE
            }
        })
    }

    #[test]
    fn zero_and_subpixel_radii_are_the_identity() {
        let img = scene();
        for k in [0.0, 0.5, 0.99] {
            assert_eq!(abstraction(&img, &params(k)), img, "K = {k}");
        }
    }

    /// The issue's property: an isolated feature smaller than the disk disappears, and
    /// regions larger than it keep their colour.
    #[test]
    fn features_smaller_than_the_disk_disappear_and_larger_regions_keep_their_colour() {
        let img = scene();
        let out = abstraction(&img, &params(3.0));
        // The light speck (3 px) and the dark line (2 px) inside the wash are wash again.
        for (x, y) in [(21, 21), (20, 22), (16, 30), (30, 31)] {
            assert_eq!(out.get(x, y), WASH, "({x}, {y})");
        }
        // Everywhere in the wash at least the radius from its border (the features'
        // places included) the colour is the wash's; everywhere farther than the radius
        // outside it (the dark dot's place included) it is paper.
        let r = 3;
        let outside_by = |a: u32| if a < 8 { 8 - a } else { a.saturating_sub(47) };
        for y in 0..64u32 {
            for x in 0..64u32 {
                if (8 + r..48 - r).contains(&x) && (8 + r..48 - r).contains(&y) {
                    assert_eq!(out.get(x, y), WASH, "({x}, {y})");
                }
                if outside_by(x).max(outside_by(y)) > r {
                    assert_eq!(out.get(x, y), WHITE, "({x}, {y})");
                }
            }
        }
    }

    /// Only values the input held come out (minima and maxima are exact), and paint reaches
    /// at most `r` px past where there was paint.
    #[test]
    fn output_values_are_input_values_and_paint_spreads_at_most_r() {
        let img = Image::from_fn(37, 29, |x, y| {
            let v = ((x * 7 + y * 13) % 11) as f64 / 10.0;
            if (x + 2 * y) % 9 < 4 {
                WHITE
            } else {
                [v, 1.0 - v, 0.5 * v]
            }
        });
        for k in [1.0, 2.5, 4.0] {
            let r = abstraction_radius(k as f64);
            let out = abstraction(&img, &params(k));
            for y in 0..img.height {
                for x in 0..img.width {
                    let c = out.get(x, y);
                    for (ch, v) in c.iter().enumerate() {
                        assert!(img.data.iter().any(|p| p[ch] == *v), "K = {k} ({x}, {y}): {v} is new");
                    }
                    if c != WHITE {
                        let near = (-r..=r)
                            .any(|dy| (-r..=r).any(|dx| img.load_clamped(x as i32 + dx, y as i32 + dy) != WHITE));
                        assert!(near, "K = {k} ({x}, {y}): paint with none within {r} px");
                    }
                }
            }
        }
    }

    #[test]
    fn nan_and_denormals_are_read_as_zero_and_never_spread() {
        let mut img = Image::filled(9, 9, [0.4f64, 0.6, 0.8]);
        img.data[40] = [f64::NAN, 1e-40, 2.0];
        let out = abstraction(&img, &params(1.0));
        assert!(out
            .data
            .iter()
            .flatten()
            .all(|v| v.is_finite() && (0.0..=1.0).contains(v)));
        // A single 0 pixel is a dark speck: the closing removes it; the 2.0 reads as 1, a
        // light speck the opening removes.
        assert_eq!(out.get(4, 4), [0.4, 0.6, 0.8]);
    }

    #[test]
    fn the_radius_is_clamped() {
        assert_eq!(abstraction_radius(-3.0f32), 0);
        assert_eq!(abstraction_radius(2.9f32), 2);
        assert_eq!(abstraction_radius(1e9f32), 8);
        assert_eq!(abstraction_radius(f32::INFINITY), 8);
    }
}
