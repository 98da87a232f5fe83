//! Dry brush: a brush low on water skims the paper's peaks and skips its valleys, so the
//! paper shows through the wash where the grain is low.
//!
//! MNPR (Montesdeoca et al.) lerps the colour to the paper where the paper height plus the
//! dry-brush amount falls below zero, `lerp(C, paper, saturate(|h + a|·15))`. Here the paper
//! grain `h` is in \[0, 1\] (1 a peak) and the amount `B` in \[0, 1\] (0 a wet brush, 1 bone
//! dry) is the height under which the brush skips:
//!
//! ```text
//! k  = saturate((B − h) · 15)       the share of paper showing (15: MNPR's sharpness)
//! C' = C · (1 − k) + k              the colour towards paper white
//! ```
//!
//! written as `C·(1 − k) + k` rather than `C + (1 − C)·k` so that both ends are exact:
//! `k = 0` gives `C` and `k = 1` gives exactly 1, blank paper, for every finite `C` (a
//! contracted `fma(C, 1 − k, k)` too). `B = 0` is the identity (`k = 0` for every `h ≥ 0`,
//! and the pass is skipped); the share of painted pixels that show paper grows with `B`,
//! and they are where `h` is lowest (`k` falls as `h` rises). White is a fixed point. The
//! pass runs on the colour before the wobble (after the granulation), outside the fused
//! kernel, so the paper lighting later shades the paper it uncovers like any other.
//!
//! Mirror of `shaders/dry_brush.wgsl`.

use crate::common::{bilinear_repeat, clamp01, pixel_centre, texture_position};
use crate::float::Float;
use crate::image::Image;
use crate::post::PostParams;
use crate::registry::StepArgs;

/// How sharply the paper shows through past the threshold: `k` goes from 0 to 1 over
/// `1/15` of the grain's range (MNPR's constant). WGSL twin: `DRY_BRUSH_SHARPNESS`.
pub const DRY_BRUSH_SHARPNESS: f32 = 15.0;

/// The share of paper showing, `k = saturate((B − h) · 15)`, where the paper grain is `h`
/// and the dry-brush amount `b`. WGSL twin: `dry_brush_share`.
#[inline]
pub fn dry_brush_share<F: Float>(h: F, b: F) -> F {
    clamp01((b - h) * F::from_f32(DRY_BRUSH_SHARPNESS))
}

/// One output pixel of the dry-brush pass: `c · (1 − k) + k` with `k` the
/// [`dry_brush_share`] of the paper grain sampled with repeat addressing at
/// `q / texture_scale`. WGSL twin: `dry_brush_pixel` in `shaders/dry_brush.wgsl`.
#[inline]
pub fn dry_brush_pixel<F: Float>(c: [F; 3], paper: &Image<F>, x: u32, y: u32, p: &PostParams<F>) -> [F; 3] {
    let t = texture_position(pixel_centre::<F>(x, y), p.texture_scale);
    let h = bilinear_repeat(paper, t);
    let k = dry_brush_share(h, p.dry_brush);
    let keep = F::ONE - k;
    [c[0] * keep + k, c[1] * keep + k, c[2] * keep + k]
}

/// The dry-brush pass over a whole image. See [`dry_brush_pixel`].
pub fn dry_brush<F: Float>(input: &Image<[F; 3]>, paper: &Image<F>, p: &PostParams<F>) -> Image<[F; 3]> {
    Image::par_from_fn(input.width, input.height, |x, y| {
        dry_brush_pixel(input.get(x, y), paper, x, y, p)
    })
}

/// The dry brush as a step of the reference chain ([`crate::registry::Pass::cpu`]):
/// [`dry_brush`] of the first input with the paper grain.
pub fn step<F: Float>(a: &StepArgs<'_, F>) -> Image<[F; 3]> {
    dry_brush(a.inputs[0], &a.tex.paper, a.post)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::common::is_white;
    use crate::params::Params;
    use crate::texture::ProceduralTextures;

    fn setup(b: f32) -> (Image<[f64; 3]>, crate::reference::Textures<f64>, PostParams<f64>) {
        let img = Image::from_fn(64, 48, |x, y| {
            if x < 8 {
                [1.0; 3]
            } else {
                [0.2 + 0.005 * f64::from(x), 0.4, 0.3 + 0.01 * f64::from(y)]
            }
        });
        let tex = crate::reference::Textures::from_procedural(&ProceduralTextures::generate(64, 48, 5));
        let p = PostParams::new(&Params {
            dry_brush: b,
            ..Params::default()
        });
        (img, tex, p)
    }

    fn grain(tex: &crate::reference::Textures<f64>, p: &PostParams<f64>, x: u32, y: u32) -> f64 {
        bilinear_repeat(&tex.paper, texture_position(pixel_centre::<f64>(x, y), p.texture_scale))
    }

    #[test]
    fn zero_is_the_identity_one_is_bare_paper_and_white_stays_white() {
        let (img, tex, p) = setup(0.0);
        assert_eq!(dry_brush(&img, &tex.paper, &p), img);
        let (img, tex, p) = setup(1.0);
        let out = dry_brush(&img, &tex.paper, &p);
        for y in 0..img.height {
            for x in 0..img.width {
                let c = out.get(x, y);
                if x < 8 {
                    assert_eq!(c, [1.0; 3], "white at ({x}, {y})");
                }
                // Fully shown paper is exactly blank paper (the later passes' white test).
                if dry_brush_share(grain(&tex, &p, x, y), p.dry_brush) == 1.0 {
                    assert!(is_white(c), "({x}, {y}): {c:?}");
                }
                assert!(c.iter().all(|v| (0.0..=1.0).contains(v)));
            }
        }
    }

    /// The properties of the issue: the share of painted pixels that show paper grows with
    /// B, and those pixels are where the grain is lowest.
    #[test]
    fn paper_shows_where_the_grain_is_lowest_and_more_as_it_dries() {
        let mut last = 0usize;
        for b in [0.2, 0.4, 0.6, 0.8] {
            let (img, tex, p) = setup(b);
            let out = dry_brush(&img, &tex.paper, &p);
            let (mut shown, mut kept) = (Vec::new(), Vec::new());
            for y in 0..img.height {
                for x in 8..img.width {
                    let h = grain(&tex, &p, x, y);
                    if out.get(x, y) != img.get(x, y) {
                        shown.push(h);
                    } else {
                        kept.push(h);
                    }
                }
            }
            assert!(
                shown.len() > last,
                "B = {b}: {} pixels show paper, {last} at the drier B before",
                shown.len()
            );
            last = shown.len();
            let highest_shown = shown.iter().copied().fold(f64::MIN, f64::max);
            let lowest_kept = kept.iter().copied().fold(f64::MAX, f64::min);
            assert!(
                highest_shown < lowest_kept + 1e-12 && highest_shown < f64::from(b),
                "B = {b}: paper shows up to grain {highest_shown}, paint stays from {lowest_kept}"
            );
        }
        assert!(last < 64 * 48, "B = 0.8 still leaves paint");
    }
}
