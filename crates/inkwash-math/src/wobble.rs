//! Paper wobble: the colour image is resampled at `uv + paper(uv)·D`.
//!
//! Mirror of `shaders/wobble.wgsl`.

use crate::common::{bilinear_clamp, bilinear_repeat, clamp01, clamp_param, pixel_centre, texture_position};
use crate::float::Float;
use crate::image::Image;
use crate::post::PostParams;
use crate::registry::StepArgs;

/// The wobble displacement in uv units: `paper·D`, or `(paper − 0.5)·D` when `centred`.
///
/// `paper` is clamped to \[0,1\] (NaN → 0) and `d` to `±PARAM_LIMIT` (NaN → 0), so the
/// result is finite. WGSL twin: `wobble_offset`.
#[inline]
pub fn wobble_offset<F: Float>(paper: F, d: F, centred: bool) -> F {
    let g = clamp01(paper);
    let g = if centred { g - F::HALF } else { g };
    g * clamp_param(d, F::ZERO)
}

/// The wobbled texture coordinate `wobbleUV = uv + paper·D` (the thesis's paper wobble), or
/// `uv + (paper − 0.5)·D` when `centred`. `D = 0` is the identity. The same scalar offset is
/// added to both components.
///
/// WGSL twin: none of its own: `wobble_pixel` in `shaders/common.wgsl` computes the same
/// point in texel space, `q + wobble_offset·size` (see [`wobble_pixel`]).
#[inline]
pub fn wobble_uv<F: Float>(uv: [F; 2], paper: F, d: F, centred: bool) -> [F; 2] {
    let o = wobble_offset(paper, d, centred);
    [uv[0] + o, uv[1] + o]
}

/// The wobble offset at pixel `(x, y)`, the pass's static factor: the paper grain
/// `bilinear_repeat(paper_tex, q / texture_scale)` at the pixel centre `q`, through
/// [`wobble_offset`]. It depends on the texture and the parameters only, so the fused
/// kernel reads it precomputed ([`crate::factors`]).
///
/// WGSL twin: `wobble_factor` in `shaders/wobble.lib.wgsl`.
#[inline]
pub fn wobble_factor<F: Float>(paper: &Image<F>, x: u32, y: u32, p: &PostParams<F>) -> F {
    let q = pixel_centre::<F>(x, y);
    let g = bilinear_repeat(paper, texture_position(q, p.texture_scale));
    wobble_offset(g, p.wobble, p.wobble_centred)
}

/// The wobbled colour at pixel `(x, y)` for the offset `o` ([`wobble_factor`]): `input`
/// sampled with clamp-to-edge at `wobble_uv(uv)·size`, computed as `q + o·size` (the same
/// point, without the round trip through uv).
///
/// WGSL twin: `wobble_by` in `shaders/wobble.lib.wgsl`.
#[inline]
pub fn wobble_by<F: Float>(input: &Image<[F; 3]>, o: F, x: u32, y: u32) -> [F; 3] {
    let q = pixel_centre::<F>(x, y);
    let size = [F::from_f64(input.width as f64), F::from_f64(input.height as f64)];
    bilinear_clamp(input, [q[0] + o * size[0], q[1] + o * size[1]])
}

/// One output pixel of the wobble pass: [`wobble_by`] at the [`wobble_factor`].
///
/// WGSL twin: `wobble_pixel` in `shaders/wobble.lib.wgsl` (entry `fs_main` in
/// `shaders/wobble.wgsl`).
#[inline]
pub fn wobble_pixel<F: Float>(input: &Image<[F; 3]>, paper: &Image<F>, x: u32, y: u32, p: &PostParams<F>) -> [F; 3] {
    wobble_by(input, wobble_factor(paper, x, y, p), x, y)
}

/// The wobble pass over a whole image. See [`wobble_pixel`].
pub fn wobble<F: Float>(input: &Image<[F; 3]>, paper: &Image<F>, p: &PostParams<F>) -> Image<[F; 3]> {
    Image::par_from_fn(input.width, input.height, |x, y| wobble_pixel(input, paper, x, y, p))
}

/// The wobble pass as a step of the reference chain ([`crate::registry::Pass::cpu`]):
/// [`wobble`] of the first input with the paper grain.
pub fn step<F: Float>(a: &StepArgs<'_, F>) -> Image<[F; 3]> {
    wobble(a.inputs[0], &a.tex.paper, a.post)
}
