//! Paper normal-map lighting: the colour is multiplied by the diffuse term of the paper's
//! normal map.
//!
//! Mirror of `shaders/paper.wgsl`.

use crate::common::DEFAULT_DIRECTION;
use crate::common::{bilinear_repeat, clamp01_3, clamp_param, dot3, normalize_or, pixel_centre, texture_position};
use crate::float::Float;
use crate::image::Image;
use crate::post::PostParams;
use crate::registry::StepArgs;

/// Paper lighting of one colour:
/// `c · (1 − s + s · max(dot(normalize(l_paper), normalize(2·n_rgb − 1)), 0))`, clamped to
/// \[0,1\].
///
/// `n_rgb` is the normal map texel in \[0,1\]³; `l_paper` must already be normalised
/// ([`PostParams::new`]). A zero or NaN decoded normal becomes (0,0,1), so flat paper gives
/// diffuse 1 under the default light and white stays white. `s = 0` is the identity, `s = 1`
/// the seed's form; `s` is clamped to `±PARAM_LIMIT` (NaN → 0). NaN colour channels
/// become 0. WGSL twin: `paper_light`.
#[inline]
pub fn paper_light<F: Float>(c: [F; 3], n_rgb: [F; 3], l_paper: [F; 3], s: F) -> [F; 3] {
    let two = F::from_f64(2.0);
    let n = [
        two * n_rgb[0] - F::ONE,
        two * n_rgb[1] - F::ONE,
        two * n_rgb[2] - F::ONE,
    ];
    let n = normalize_or(n, DEFAULT_DIRECTION.map(F::from_f64));
    let diffuse = dot3(l_paper, n).max_(F::ZERO);
    let s = clamp_param(s, F::ZERO);
    let k = F::ONE - s + s * diffuse;
    clamp01_3([c[0] * k, c[1] * k, c[2] * k])
}

/// One output pixel of the paper pass: the normal map sampled with repeat addressing at
/// `q / texture_scale`, then [`paper_light`]. WGSL twin: `fs_main` in `shaders/paper.wgsl`.
#[inline]
pub fn paper_pixel<F: Float>(c: [F; 3], normals: &Image<[F; 3]>, x: u32, y: u32, p: &PostParams<F>) -> [F; 3] {
    let t = texture_position(pixel_centre::<F>(x, y), p.texture_scale);
    paper_light(c, bilinear_repeat(normals, t), p.paper_light, p.paper_strength)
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
