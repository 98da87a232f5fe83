//! Paper normal-map lighting: the colour is multiplied by the diffuse term of the paper's
//! normal map, then by the paper colour ([`paper_tint`]).
//!
//! The paper colour is applied here, in the last pass, so that every earlier decision about
//! blank paper (`is_white` in the edge and pigment passes, the painted region) is taken on
//! the untinted picture, and the tint is one multiplication per channel of the final colour:
//! a wash over tinted paper is the wash times the paper's colour, as a transparent glaze over
//! a coloured sheet is.
//!
//! Mirror of `shaders/paper.wgsl`.

use crate::common::DEFAULT_DIRECTION;
use crate::common::{bilinear_repeat, clamp01_3, clamp_param, dot3, normalize_or, pixel_centre, texture_position};
use crate::float::Float;
use crate::image::Image;
use crate::post::PostParams;
use crate::registry::StepArgs;

/// The paper-lighting factor of one normal-map texel:
/// `k = 1 − s + s · max(dot(normalize(l_paper), normalize(2·n_rgb − 1)), 0)`.
///
/// `n_rgb` is the normal map texel in \[0,1\]³; `l_paper` must already be normalised
/// ([`PostParams::new`]). A zero or NaN decoded normal becomes (0,0,1), so flat paper gives
/// diffuse 1 under the default light and white stays white. `s = 0` is the identity, `s = 1`
/// the seed's form; `s` is clamped to `±PARAM_LIMIT` (NaN → 0). WGSL twin:
/// `paper_light_factor`.
#[inline]
pub fn paper_light_factor<F: Float>(n_rgb: [F; 3], l_paper: [F; 3], s: F) -> F {
    let two = F::from_f64(2.0);
    let n = [
        two * n_rgb[0] - F::ONE,
        two * n_rgb[1] - F::ONE,
        two * n_rgb[2] - F::ONE,
    ];
    let n = normalize_or(n, DEFAULT_DIRECTION.map(F::from_f64));
    let diffuse = dot3(l_paper, n).max_(F::ZERO);
    let s = clamp_param(s, F::ZERO);
    F::ONE - s + s * diffuse
}

/// One colour lit by the factor `k` ([`paper_light_factor`]): `c · k`, clamped to \[0,1\]
/// (NaN channels become 0). WGSL twin: `paper_lit`.
#[inline]
pub fn paper_lit<F: Float>(c: [F; 3], k: F) -> [F; 3] {
    clamp01_3([c[0] * k, c[1] * k, c[2] * k])
}

/// Paper lighting of one colour: [`paper_lit`] by the [`paper_light_factor`] of `n_rgb`,
/// `c · (1 − s + s · max(dot(normalize(l_paper), normalize(2·n_rgb − 1)), 0))` clamped to
/// \[0,1\]. WGSL twin: `paper_light`.
#[inline]
pub fn paper_light<F: Float>(c: [F; 3], n_rgb: [F; 3], l_paper: [F; 3], s: F) -> [F; 3] {
    paper_lit(c, paper_light_factor(n_rgb, l_paper, s))
}

/// The paper colour's tint: `c · paper`, per channel.
///
/// `paper` must be sanitised (each channel in \[0,1\], [`crate::common::sanitize_colour`]),
/// and `c` is in \[0,1\] ([`paper_light`]'s output), so the product is in \[0,1\] and needs
/// no clamp. White paper (1, 1, 1) is the identity, exactly. WGSL twin: `paper_tint`.
#[inline]
pub fn paper_tint<F: Float>(c: [F; 3], paper: [F; 3]) -> [F; 3] {
    [c[0] * paper[0], c[1] * paper[1], c[2] * paper[2]]
}

/// The paper pass's static factor at pixel `(x, y)`: the [`paper_light_factor`] of the
/// normal map sampled with repeat addressing at `q / texture_scale`. It depends on the
/// texture and the parameters only, so the fused kernel reads it precomputed
/// ([`crate::factors`]). WGSL twin: `paper_factor` in `shaders/paper.lib.wgsl`.
#[inline]
pub fn paper_factor<F: Float>(normals: &Image<[F; 3]>, x: u32, y: u32, p: &PostParams<F>) -> F {
    let t = texture_position(pixel_centre::<F>(x, y), p.texture_scale);
    paper_light_factor(bilinear_repeat(normals, t), p.paper_light, p.paper_strength)
}

/// The paper pass at the factor `k` ([`paper_factor`]): [`paper_lit`], then [`paper_tint`]
/// by the paper colour. WGSL twin: `paper_by` in `shaders/paper.lib.wgsl`.
#[inline]
pub fn paper_by<F: Float>(c: [F; 3], k: F, p: &PostParams<F>) -> [F; 3] {
    paper_tint(paper_lit(c, k), p.paper_color)
}

/// One output pixel of the paper pass: [`paper_by`] at the [`paper_factor`]. WGSL twin:
/// `paper_pixel` in `shaders/paper.lib.wgsl` (entry `fs_main` in `shaders/paper.wgsl`).
#[inline]
pub fn paper_pixel<F: Float>(c: [F; 3], normals: &Image<[F; 3]>, x: u32, y: u32, p: &PostParams<F>) -> [F; 3] {
    paper_by(c, paper_factor(normals, x, y, p), p)
}

/// The paper pass over a whole image. See [`paper_pixel`].
pub fn paper<F: Float>(input: &Image<[F; 3]>, normals: &Image<[F; 3]>, p: &PostParams<F>) -> Image<[F; 3]> {
    Image::par_from_fn(input.width, input.height, |x, y| {
        paper_pixel(input.get(x, y), normals, x, y, p)
    })
}

/// Paper lighting as a step of the reference chain ([`crate::registry::Pass::cpu`]):
/// [`paper`] of the first input with the paper normal map.
pub fn step<F: Float>(a: &StepArgs<'_, F>) -> Image<[F; 3]> {
    paper(a.inputs[0], &a.tex.normals, a.post)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;
    use crate::reference::{post_process, Textures};
    use crate::texture::ProceduralTextures;

    /// A wash on a sheet: paper white on the left, three cel-like bands, and a hard edge, so
    /// that the edge and pigment passes take their blank-paper decisions.
    fn scene() -> Image<[f32; 3]> {
        Image::from_fn(40, 24, |x, y| match x {
            0..=9 => [1.0; 3],
            10..=19 => [0.42, 0.62, 0.95],
            20..=29 => [0.25, 0.37, 0.57],
            _ => [0.1 + 0.01 * y as f32, 0.15, 0.38],
        })
    }

    const WARM: [f32; 3] = [0.96, 0.91, 0.8];

    /// Issue property: the final image is the picture on white paper multiplied by the paper
    /// colour, texel by texel and exactly (one product per channel); so which pixels are
    /// blank paper was decided before the colour, and blank paper becomes the paper colour
    /// (times its lighting).
    #[test]
    fn paper_colour_multiplies_the_picture_on_white_paper() {
        let img = scene();
        let tex = Textures::from_procedural(&ProceduralTextures::generate(40, 24, 5));
        let white = Params {
            paper_color: [1.0; 3],
            ..Params::default()
        };
        let warm = Params {
            paper_color: WARM,
            ..white
        };
        let a = post_process(&img, &tex, &white);
        let b = post_process(&img, &tex, &warm);
        assert_eq!(a.skipped, b.skipped, "the paper colour switches no other pass");
        for (name, image) in &a.images {
            if *name != "paper" {
                assert_eq!(image, b.get(name), "{name} does not read the paper colour");
            }
        }
        for (c, t) in a.output.data.iter().zip(&b.output.data) {
            assert_eq!(*t, paper_tint(*c, WARM));
        }
        // Blank paper, unlit: exactly the paper colour.
        let unlit = Params {
            paper_strength: 0.0,
            ..warm
        };
        assert_eq!(post_process(&img, &tex, &unlit).output.get(2, 3), WARM);
    }

    /// White paper is the identity: the pass is skipped when it is also unlit, and the tint
    /// returns its input bit for bit; a NaN or out-of-range channel is sanitised (NaN → 1).
    #[test]
    fn white_paper_is_the_identity_and_channels_are_sanitised() {
        let p = PostParams::<f32>::new(&Params {
            paper_strength: 0.0,
            paper_color: [1.0; 3],
            ..Params::default()
        });
        assert!(crate::registry::PAPER.is_identity(&p));
        let tinted = PostParams::<f32>::new(&Params {
            paper_strength: 0.0,
            paper_color: [1.0, 1.0, 0.999],
            ..Params::default()
        });
        assert!(!crate::registry::PAPER.is_identity(&tinted));
        let c = [0.3f32, 1e-30, 1.0];
        assert_eq!(paper_tint(c, [1.0; 3]), c);
        let s = PostParams::<f32>::new(&Params {
            paper_color: [f32::NAN, -2.0, 7.0],
            ..Params::default()
        });
        assert_eq!(s.paper_color, [1.0, 0.0, 1.0]);
    }
}
