//! The geometry pass's shading: cel bands (watercolour) and ink tones, per fragment.
//!
//! Mirror of the fragment stage of `shaders/geometry.wgsl`. Rasterisation itself is in
//! [`crate::raster`]; [`shade_gbuffer`] applies [`shade`] to every covered pixel, so the
//! GPU's own normals buffer can be re-shaded on the CPU to check shading in isolation.

use crate::common::{clamp01, clamp01_3, dot3, lerp, lerp3, normalize_or};
use crate::float::Float;
use crate::image::Image;
use crate::params::{Params, Style};
use crate::raster::GBuffer;

pub use crate::common::DEFAULT_DIRECTION;

/// Cel shading (the geometry pass of the thesis): four bands of `n_dot_l = dot(normalize(L), normalize(N))`.
///
/// `scale = scales[0]` if `n_dot_l > thresholds[0]`, else `scales[1]` if `> thresholds[1]`,
/// else `scales[2]` if `> thresholds[2]`, else `scales[3]`; the result is
/// `clamp(base · scale, 0, 1)` per channel. Bands use strict `>` and are tested in order,
/// so out-of-order thresholds are still defined. NaN `n_dot_l` fails every comparison and
/// gets the last band; NaN channels become 0.
///
/// Defaults: thresholds `[0.95, 0.5, 0.25]`, scales `[1.0, 0.6, 0.4, 0.2]`.
/// WGSL twin: `cel` in `shaders/geometry.wgsl`.
#[inline]
pub fn cel<F: Float>(n_dot_l: F, base: [F; 3], thresholds: [F; 3], scales: [F; 4]) -> [F; 3] {
    let scale = if n_dot_l > thresholds[0] {
        scales[0]
    } else if n_dot_l > thresholds[1] {
        scales[1]
    } else if n_dot_l > thresholds[2] {
        scales[2]
    } else {
        scales[3]
    };
    clamp01_3([base[0] * scale, base[1] * scale, base[2] * scale])
}

/// Ink shading: the silhouette darkest, the interior from dark grey to white with light.
///
/// ```text
/// interior = lerp(1 − ink_darkness, 1, clamp(n_dot_l, 0, 1))      // dark grey … white
/// t        = clamp(|n_dot_v| / silhouette_width, 0, 1)
/// rim      = t · t · (3 − 2t)                                       // smoothstep: 0 at the silhouette
/// tone     = interior · rim
/// colour   = lerp(ink, (1, 1, 1), tone)                             // ink where tone = 0
/// ```
///
/// `n_dot_v` is `dot(normalize(N), normalize(V))` with V towards the eye, so it is 0 at the
/// silhouette. `silhouette_width` is clamped below at 1e-6 (NaN → 1e-6); `ink_darkness` and
/// the inputs are clamped to \[0,1\] (NaN → 0). Never NaN out.
///
/// WGSL twin: `ink` in `shaders/geometry.wgsl`.
#[inline]
pub fn ink<F: Float>(n_dot_l: F, n_dot_v: F, ink_color: [F; 3], silhouette_width: F, ink_darkness: F) -> [F; 3] {
    let darkness = clamp01(ink_darkness);
    let interior = lerp(F::ONE - darkness, F::ONE, clamp01(n_dot_l));
    let eps = F::from_f64(1e-6);
    let width = if silhouette_width > eps { silhouette_width } else { eps };
    let t = clamp01(n_dot_v.abs() / width);
    let rim = t * t * (F::from_f64(3.0) - F::from_f64(2.0) * t);
    let tone = interior * rim;
    clamp01_3(lerp3(clamp01_3(ink_color), [F::ONE; 3], tone))
}

/// Shading parameters converted to the float type of the computation.
#[derive(Clone, Copy, Debug)]
pub struct ShadeParams<F> {
    /// Style: cel or ink.
    pub style: Style,
    /// Paint / ink colour for vertices without their own colour.
    pub color: [F; 3],
    /// Normalised light direction (view space).
    pub light: [F; 3],
    /// Cel thresholds.
    pub cel_thresholds: [F; 3],
    /// Cel scales.
    pub cel_scales: [F; 4],
    /// Ink silhouette width.
    pub silhouette_width: F,
    /// Ink darkness.
    pub ink_darkness: F,
}

impl<F: Float> ShadeParams<F> {
    /// Converts and sanitises (the light is normalised here, with the (0, 0, 1) fallback).
    pub fn new(p: &Params) -> Self {
        let c3 = |v: [f32; 3]| v.map(F::from_f32);
        ShadeParams {
            style: p.style,
            color: c3(p.color),
            light: normalize_or(c3(p.light), DEFAULT_DIRECTION.map(F::from_f64)),
            cel_thresholds: c3(p.cel_thresholds),
            cel_scales: p.cel_scales.map(F::from_f32),
            silhouette_width: F::from_f32(p.silhouette_width),
            ink_darkness: F::from_f32(p.ink_darkness),
        }
    }
}

/// Shades one fragment from its interpolated view-space normal and position and its vertex
/// colour (alpha 1: own colour, alpha 0: the paint colour; `base = lerp(paint, rgb, a)`).
///
/// `N = normalize_or(normal, (0,0,1))`, `n_dot_l = N·L`; for ink `V = normalize_or(−position,
/// (0,0,1))` and `n_dot_v = N·V`. Precondition: `p.light` is normalised ([`ShadeParams::new`]).
///
/// WGSL twin: `fs_main` in `shaders/geometry.wgsl`.
#[inline]
pub fn shade<F: Float>(normal: [F; 3], position: [F; 3], vertex_color: [F; 4], p: &ShadeParams<F>) -> [F; 3] {
    let fallback = DEFAULT_DIRECTION.map(F::from_f64);
    let n = normalize_or(normal, fallback);
    let n_dot_l = dot3(p.light, n);
    let base = lerp3(
        p.color,
        [vertex_color[0], vertex_color[1], vertex_color[2]],
        clamp01(vertex_color[3]),
    );
    match p.style {
        Style::Watercolour => cel(n_dot_l, base, p.cel_thresholds, p.cel_scales),
        Style::Ink => {
            let v = normalize_or([-position[0], -position[1], -position[2]], fallback);
            ink(n_dot_l, dot3(n, v), base, p.silhouette_width, p.ink_darkness)
        }
    }
}

/// The geometry pass's colour image: [`shade`] at every covered pixel, blank paper (pure
/// white) elsewhere.
pub fn shade_gbuffer<F: Float>(g: &GBuffer<F>, p: &ShadeParams<F>) -> Image<[F; 3]> {
    let (w, h) = (g.depth.width, g.depth.height);
    Image::par_from_fn(w, h, |x, y| {
        if g.covered.get(x, y) {
            shade(g.normal.get(x, y), g.position.get(x, y), g.color.get(x, y), p)
        } else {
            [F::ONE; 3]
        }
    })
}
