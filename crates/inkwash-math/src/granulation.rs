//! Granulation: pigment settling in the valleys of the paper, darkening the wash where the
//! paper is low.
//!
//! MNPR (Montesdeoca et al.) darkens by a power, `C' = C^D`, with `D` growing with the
//! granulation amount, the paper depth `1 − h` and the pigment's lightness. A power is a
//! transcendental: the GPU's `pow` and Rust's `powf` differ by implementation-defined
//! amounts, and the pass would no longer agree with its mirror to float precision. This pass
//! uses the thesis's own pigment-density model instead, eq. 3.1 at a granulation density:
//!
//! ```text
//! d = 1 + G · (1 − h) · I        h: the paper grain at the pixel, I: the colour's intensity
//! C' = C · (1 − (1 − C) · (d − 1))
//! ```
//!
//! which keeps MNPR's properties: `G = 0` is the identity (and the pass is skipped); the
//! darkening grows with `G`, with the depth `1 − h` (so it correlates positively with
//! `1 − h` over the painted pixels) and with the lightness `I`; white and black are fixed
//! points. It is masked to painted pixels: a pure-white pixel (blank paper) is left alone.
//! The pass runs on the geometry colour, before the wobble, outside the fused kernel.
//!
//! Mirror of `shaders/granulation.wgsl`.

use crate::common::{bilinear_repeat, darken3, intensity, is_white, pixel_centre, texture_position};
use crate::float::Float;
use crate::image::Image;
use crate::post::PostParams;
use crate::registry::StepArgs;

/// The granulation density `d = 1 + G · (1 − h) · I` of a pixel whose paper grain is `h` and
/// whose colour's intensity is `i`. WGSL twin: `granulation_density`.
#[inline]
pub fn granulation_density<F: Float>(h: F, i: F, g: F) -> F {
    F::ONE + g * (F::ONE - h) * i
}

/// One output pixel of the granulation pass: `c` darkened with eq. 3.1 at
/// [`granulation_density`] of the paper grain sampled with repeat addressing at
/// `q / texture_scale`; a pure-white `c` is returned as it is. WGSL twin:
/// `granulation_pixel` in `shaders/granulation.wgsl`.
#[inline]
pub fn granulation_pixel<F: Float>(c: [F; 3], paper: &Image<F>, x: u32, y: u32, p: &PostParams<F>) -> [F; 3] {
    if is_white(c) {
        return c;
    }
    let t = texture_position(pixel_centre::<F>(x, y), p.texture_scale);
    let h = bilinear_repeat(paper, t);
    darken3(c, granulation_density(h, intensity(c), p.granulation))
}

/// The granulation pass over a whole image. See [`granulation_pixel`].
pub fn granulation<F: Float>(input: &Image<[F; 3]>, paper: &Image<F>, p: &PostParams<F>) -> Image<[F; 3]> {
    Image::par_from_fn(input.width, input.height, |x, y| {
        granulation_pixel(input.get(x, y), paper, x, y, p)
    })
}

/// Granulation as a step of the reference chain ([`crate::registry::Pass::cpu`]):
/// [`granulation`] of the first input with the paper grain.
pub fn step<F: Float>(a: &StepArgs<'_, F>) -> Image<[F; 3]> {
    granulation(a.inputs[0], &a.tex.paper, a.post)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;
    use crate::texture::ProceduralTextures;

    fn setup(g: f32) -> (Image<[f64; 3]>, crate::reference::Textures<f64>, PostParams<f64>) {
        let img = Image::from_fn(48, 32, |x, y| {
            if x < 8 {
                [1.0; 3]
            } else {
                [0.2 + 0.01 * f64::from(x), 0.5, 0.3 + 0.01 * f64::from(y)]
            }
        });
        let tex = crate::reference::Textures::from_procedural(&ProceduralTextures::generate(48, 32, 3));
        let p = PostParams::new(&Params {
            granulation: g,
            ..Params::default()
        });
        (img, tex, p)
    }

    #[test]
    fn zero_is_the_identity_and_white_is_left_alone() {
        let (img, tex, p) = setup(0.0);
        assert_eq!(granulation(&img, &tex.paper, &p), img);
        let (img, tex, p) = setup(3.0);
        let out = granulation(&img, &tex.paper, &p);
        for y in 0..img.height {
            for x in 0..8 {
                assert_eq!(out.get(x, y), [1.0; 3]);
            }
        }
    }

    /// The property of the issue: over the painted pixels, the darkening correlates
    /// positively with the paper depth 1 − h; and it never lightens.
    #[test]
    fn darkening_correlates_with_paper_depth() {
        let (img, tex, p) = setup(2.0);
        let out = granulation(&img, &tex.paper, &p);
        let (mut depth, mut dark) = (Vec::new(), Vec::new());
        for y in 0..img.height {
            for x in 8..img.width {
                let t = texture_position(pixel_centre::<f64>(x, y), p.texture_scale);
                depth.push(1.0 - bilinear_repeat(&tex.paper, t));
                let (a, b) = (intensity(img.get(x, y)), intensity(out.get(x, y)));
                assert!(b <= a, "({x}, {y}) lightened");
                dark.push(a - b);
            }
        }
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let (md, mk) = (mean(&depth), mean(&dark));
        let cov: f64 = depth.iter().zip(&dark).map(|(d, k)| (d - md) * (k - mk)).sum();
        let var = |v: &[f64], m: f64| v.iter().map(|x| (x - m) * (x - m)).sum::<f64>().sqrt();
        let r = cov / (var(&depth, md) * var(&dark, mk));
        assert!(r > 0.5, "correlation of darkening with 1 − h: {r}");
    }

    #[test]
    fn darkening_grows_with_the_amount() {
        let (img, tex, p1) = setup(1.0);
        let (_, _, p3) = setup(3.0);
        let a = granulation(&img, &tex.paper, &p1);
        let b = granulation(&img, &tex.paper, &p3);
        let sum = |i: &Image<[f64; 3]>| i.data.iter().map(|c| intensity(*c)).sum::<f64>();
        assert!(sum(&b) < sum(&a) && sum(&a) < sum(&img));
    }
}
