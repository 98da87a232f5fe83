//! Pigment: turbulence flow, then pigment dispersion, each darkening with eq. 3.1 at the
//! density of eq. 3.2 from a grey texture.
//!
//! Mirror of `shaders/pigment.wgsl`.

use crate::common::{bilinear_repeat, darken3, density, is_white, pixel_centre, texture_position};
use crate::float::Float;
use crate::image::Image;
use crate::post::PostParams;

/// One output pixel of the pigment pass.
///
/// `c` is the edge-darkened colour, `wobbled` the wobble pass's colour at the same pixel.
/// Where `wobbled` is pure white (paper) the pixel is left alone. Otherwise, at the texture
/// position `t = q / texture_scale`:
///
/// ```text
/// c = darken(c, density(turbulence(t), β_turbulence))   // turbulence flow
/// c = darken(c, density(paper(t),      β_dispersion))   // pigment dispersion
/// ```
///
/// WGSL twin: `fs_main` in `shaders/pigment.wgsl`.
#[inline]
pub fn pigment_pixel<F: Float>(
    c: [F; 3],
    wobbled: [F; 3],
    turbulence: &Image<F>,
    paper: &Image<F>,
    x: u32,
    y: u32,
    p: &PostParams<F>,
) -> [F; 3] {
    if is_white(wobbled) {
        return c;
    }
    let t = texture_position(pixel_centre::<F>(x, y), p.texture_scale);
    let c = darken3(c, density(bilinear_repeat(turbulence, t), p.turbulence_beta));
    darken3(c, density(bilinear_repeat(paper, t), p.dispersion_beta))
}

/// The pigment pass over a whole image. See [`pigment_pixel`].
/// Precondition: `input` and `wobbled` have the same size.
pub fn pigment<F: Float>(
    input: &Image<[F; 3]>,
    wobbled: &Image<[F; 3]>,
    turbulence: &Image<F>,
    paper: &Image<F>,
    p: &PostParams<F>,
) -> Image<[F; 3]> {
    Image::par_from_fn(input.width, input.height, |x, y| {
        pigment_pixel(input.get(x, y), wobbled.get(x, y), turbulence, paper, x, y, p)
    })
}
