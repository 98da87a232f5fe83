//! The static factors: the per-pixel values of the post chain that depend only on the
//! effect textures and the parameters, never on the picture, packed four to a texel.
//!
//! | channel | value | function |
//! |---|---|---|
//! | 0 | the wobble offset `paper·D` | [`crate::wobble::wobble_factor`] |
//! | 1 | the turbulence density `1 + β_t·(T − 0.5)` | [`crate::pigment::pigment_factors`]`[0]` |
//! | 2 | the dispersion density `1 + β_d·(P − 0.5)` | [`crate::pigment::pigment_factors`]`[1]` |
//! | 3 | the paper-lighting factor `1 − s + s·max(l·n, 0)` | [`crate::paper::paper_factor`] |
//!
//! The GPU's fused kernel computes them once per frame size, textures and parameters into an
//! `rgba32float` image, which holds each f32 exactly, and then reads one texel per pixel
//! where the wobble, pigment and paper passes sample three textures; each pass's
//! `*_pixel` is its `*_by` function at its `*_factor`, so the two orders give the same
//! f32 values. They are computed per pixel of the frame (the textures' own size, sampled
//! at `q / texture_scale`), so they are exact at every texture scale.
//!
//! WGSL twin: `static_factors` in `shaders/fused.lib.wgsl` (entry `fs_factors` in
//! `shaders/fused.wgsl`).

use crate::float::Float;
use crate::image::Image;
use crate::paper::paper_factor;
use crate::pigment::pigment_factors;
use crate::post::PostParams;
use crate::reference::Textures;
use crate::wobble::wobble_factor;

/// The four static factors at pixel `(x, y)`: `[wobble offset, turbulence density,
/// dispersion density, paper-lighting factor]` (see the module's table). Total: the factor
/// functions are.
///
/// WGSL twin: `static_factors` in `shaders/fused.lib.wgsl`.
#[inline]
pub fn static_factors<F: Float>(tex: &Textures<F>, x: u32, y: u32, p: &PostParams<F>) -> [F; 4] {
    let d = pigment_factors(&tex.turbulence, &tex.paper, x, y, p);
    [
        wobble_factor(&tex.paper, x, y, p),
        d[0],
        d[1],
        paper_factor(&tex.normals, x, y, p),
    ]
}

/// [`static_factors`] at every pixel of a `width × height` frame. WGSL twin: entry
/// `fs_factors` in `shaders/fused.wgsl`.
pub fn static_factors_image<F: Float>(tex: &Textures<F>, width: u32, height: u32, p: &PostParams<F>) -> Image<[F; 4]> {
    Image::par_from_fn(width, height, |x, y| static_factors(tex, x, y, p))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{Params, Style};
    use crate::reference::Textures;
    use crate::texture::ProceduralTextures;

    /// Each pass's pixel function is its rule at the factor, bit for bit, for the channel
    /// that the fused kernel reads precomputed: so reading the factors changes no value.
    #[test]
    fn each_pass_pixel_is_its_rule_at_the_precomputed_factor() {
        let (w, h) = (37, 23);
        let tex = Textures::<f32>::from_procedural(&ProceduralTextures::generate(w, h, 7));
        let input = Image::from_fn(w, h, |x, y| {
            [x as f32 / w as f32, y as f32 / h as f32, ((x * y) % 5) as f32 / 4.0]
        });
        for (style, scale, centred) in [
            (Style::Watercolour, 1.0, false),
            (Style::Ink, 1.7, true),
            (Style::Watercolour, 0.6, true),
        ] {
            let mut params = Params::for_style(style);
            params.texture_scale = scale;
            params.wobble_centred = centred;
            params.wobble = 0.013;
            params.turbulence_beta = 0.8;
            params.dispersion_beta = -0.6;
            params.paper_strength = 0.7;
            let p = PostParams::<f32>::new(&params);
            let f = static_factors_image(&tex, w, h, &p);
            for y in 0..h {
                for x in 0..w {
                    let k = f.get(x, y);
                    let c = input.get(x, y);
                    let wob = crate::wobble::wobble_pixel(&input, &tex.paper, x, y, &p);
                    assert_eq!(
                        wob.map(f32::to_bits),
                        crate::wobble::wobble_by(&input, k[0], x, y).map(f32::to_bits)
                    );
                    let pig = crate::pigment::pigment_pixel(c, wob, &tex.turbulence, &tex.paper, x, y, &p);
                    let by = crate::pigment::pigment_by(c, wob, [k[1], k[2]]);
                    assert_eq!(pig.map(f32::to_bits), by.map(f32::to_bits), "pigment at ({x}, {y})");
                    let lit = crate::paper::paper_pixel(c, &tex.normals, x, y, &p);
                    let lit_by = crate::paper::paper_by(c, k[3], &p);
                    assert_eq!(lit.map(f32::to_bits), lit_by.map(f32::to_bits), "paper at ({x}, {y})");
                }
            }
        }
    }

    /// The factors are finite, and the identity parameters give the identity factors: no
    /// offset, densities 1, lighting 1.
    #[test]
    fn factors_are_finite_and_the_identity_at_the_identity() {
        let (w, h) = (16, 9);
        let tex = Textures::<f64>::from_procedural(&ProceduralTextures::generate(w, h, 3));
        let p = PostParams::<f64>::new(&Params::for_style(Style::Watercolour).with_identity_post());
        for k in static_factors_image(&tex, w, h, &p).data {
            assert_eq!(k, [0.0, 1.0, 1.0, 1.0]);
        }
        let mut huge = Params::for_style(Style::Ink);
        huge.wobble = f32::MAX;
        huge.turbulence_beta = f32::NAN;
        huge.dispersion_beta = -f32::MAX;
        huge.paper_strength = f32::INFINITY;
        let p = PostParams::<f32>::new(&huge);
        let tex = Textures::<f32>::from_procedural(&ProceduralTextures::generate(w, h, 3));
        for k in static_factors_image(&tex, w, h, &p).data {
            assert!(k.iter().all(|v| v.is_finite()), "{k:?}");
        }
    }
}
