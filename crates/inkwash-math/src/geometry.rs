//! The geometry pass's shading: cel bands (watercolour) and ink tones, per fragment.
//!
//! Mirror of the fragment stage of `shaders/geometry.wgsl`. Rasterisation itself is in
//! [`crate::raster`]; [`shade_gbuffer`] applies [`shade`] to every covered pixel, so the
//! GPU's own normals buffer can be re-shaded on the CPU to check shading in isolation.
//!
//! **Paint textures.** A triangle may carry a base colour texture ([`PaintTexture`], a glTF
//! material's): the fragment's paint colour is then its interpolated vertex colour times the
//! texture's rgb at its interpolated uv ([`paint_color`]), sampled by hand as the shader
//! does: nearest or bilinear, with repeat, mirrored-repeat or clamp-to-edge addressing per
//! axis, from the base level (no mipmaps: a minified texture aliases, the same on both
//! backends). Colours are used as given, texels as their 8-bit values / 255, multiplied
//! into the vertex colour without an sRGB decode, as a base colour factor and an MTL `Kd`
//! are; a texture's alpha is not read (paint is opaque).

use crate::common::{
    bilinear_setup, clamp01, clamp01_3, clamp_texel, dot3, is_nan, lerp, lerp3, normalize_or, repeat_texel, COORD_LIMIT,
};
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
/// Defaults ([`crate::Params::for_style`]): thresholds `[0.95, 0.5, 0.25]`; scales
/// `[1.0, 0.84, 0.68, 0.52]` in watercolour (transparent washes), `[1.0, 0.6, 0.4, 0.2]` in ink.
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

/// A texture's addressing along one axis (glTF sampler `wrapS` / `wrapT`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Wrap {
    /// `REPEAT` (10497), the glTF default: texel `i mod n`.
    #[default]
    Repeat,
    /// `MIRRORED_REPEAT` (33648): every other period reversed.
    Mirror,
    /// `CLAMP_TO_EDGE` (33071).
    Clamp,
}

/// A texture's filter (glTF sampler `magFilter`; minification uses the same, from the base
/// level).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Filter {
    /// `NEAREST` (9728): the texel the sample falls in.
    Nearest,
    /// `LINEAR` (9729), the default: bilinear between the four nearest texel centres.
    #[default]
    Linear,
}

/// Largest side of a paint texture, in texels: mirrored addressing works on a period of
/// 2n, which `repeat_texel` takes up to 65536.
pub const MAX_PAINT_TEXTURE_SIZE: u32 = 16384;

/// No paint texture, in [`crate::raster::Triangles::texture`].
pub const NO_TEXTURE: u32 = u32::MAX;

/// `1/255` as an `f32`: a texel channel is `byte · INV_255` (one correctly rounded
/// multiplication, the same on both backends). WGSL twin: `INV_255` in `geometry.wgsl`.
pub const INV_255: f32 = 1.0 / 255.0;

/// A base colour texture: 8-bit rgba texels, row 0 at the top (uv (0, 0) is its top-left
/// corner, as glTF's), with its sampler.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PaintTexture {
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// `width · height` texels, row-major; alpha is kept but not read.
    pub texels: Vec<[u8; 4]>,
    /// Addressing along u and v.
    pub wrap: [Wrap; 2],
    /// The filter.
    pub filter: Filter,
}

impl PaintTexture {
    /// True when the texture can be sampled: both sides in `1..=MAX_PAINT_TEXTURE_SIZE`
    /// and `width · height` texels. A triangle whose texture is not valid is painted without
    /// one, on both backends.
    pub fn is_valid(&self) -> bool {
        let ok = |n: u32| (1..=MAX_PAINT_TEXTURE_SIZE).contains(&n);
        ok(self.width) && ok(self.height) && self.texels.len() == self.width as usize * self.height as usize
    }
}

/// The texture `index` of `textures` when it is there and valid ([`PaintTexture::is_valid`]).
pub fn paint_texture(textures: &[PaintTexture], index: u32) -> Option<&PaintTexture> {
    textures.get(index as usize).filter(|t| t.is_valid())
}

/// Mirrored-repeat addressing: `r = i mod 2n`, then `r` if `r < n` else `2n − 1 − r`.
/// Preconditions: `1 ≤ n ≤ 32768`, `|i| ≤ 2^23 + 2`. WGSL twin: `mirror_texel`.
#[inline]
pub fn mirror_texel(i: i32, n: u32) -> u32 {
    let r = repeat_texel(i, 2 * n);
    if r >= n {
        2 * n - 1 - r
    } else {
        r
    }
}

/// Texel index `i` along an axis of `n` texels under `wrap`. WGSL twin: `wrap_texel`.
#[inline]
pub fn wrap_texel(i: i32, n: u32, wrap: Wrap) -> u32 {
    match wrap {
        Wrap::Repeat => repeat_texel(i, n),
        Wrap::Mirror => mirror_texel(i, n),
        Wrap::Clamp => clamp_texel(i, n),
    }
}

/// The rgb of texel `(x, y)` (wrapped indices, in range): `byte · INV_255` per channel.
/// WGSL twin: `paint_texel`.
#[inline]
pub fn paint_texel<F: Float>(t: &PaintTexture, x: u32, y: u32) -> [F; 3] {
    let c = t.texels[y as usize * t.width as usize + x as usize];
    [0, 1, 2].map(|k| F::from_f32(f32::from(c[k]) * INV_255))
}

/// Samples `t`'s rgb at texture coordinates `uv` (0–1 over the image).
///
/// `q = uv · (width, height)` is the texel-space position. **Nearest:** the texel
/// `floor(q)`, with `q` first clamped to `±COORD_LIMIT` (NaN → `−COORD_LIMIT`). **Linear:**
/// `bilinear_setup(q, ±COORD_LIMIT)` (`p = q − ½`, clamped; NaN → the low end), the four texels
/// `floor(p) + {0, 1}²`, `lerp(lerp(t00, t10, fx), lerp(t01, t11, fx), fy)`. Every index
/// goes through [`wrap_texel`] with the axis's [`Wrap`], so huge, infinite and NaN `uv` give
/// a defined texel. Precondition: `t.is_valid()`.
///
/// WGSL twin: `sample_paint` in `shaders/geometry.wgsl`.
pub fn sample_paint<F: Float>(t: &PaintTexture, uv: [F; 2]) -> [F; 3] {
    let size = [t.width, t.height];
    let q = [0, 1].map(|k| uv[k] * F::from_i32(size[k] as i32));
    let lim = F::from_f64(COORD_LIMIT);
    match t.filter {
        Filter::Nearest => {
            let i = q.map(|p| {
                let p = if is_nan(p) { -lim } else { p.max_(-lim).min_(lim) };
                p.floor().to_i32()
            });
            paint_texel(
                t,
                wrap_texel(i[0], size[0], t.wrap[0]),
                wrap_texel(i[1], size[1], t.wrap[1]),
            )
        }
        Filter::Linear => {
            let (i, f) = bilinear_setup(q, [-lim, -lim], [lim, lim]);
            let x = [i[0], i[0] + 1].map(|i| wrap_texel(i, size[0], t.wrap[0]));
            let y = [i[1], i[1] + 1].map(|i| wrap_texel(i, size[1], t.wrap[1]));
            let t00 = paint_texel(t, x[0], y[0]);
            let t10 = paint_texel(t, x[1], y[0]);
            let t01 = paint_texel(t, x[0], y[1]);
            let t11 = paint_texel(t, x[1], y[1]);
            lerp3(lerp3(t00, t10, f[0]), lerp3(t01, t11, f[0]), f[1])
        }
    }
}

/// A fragment's paint colour: its interpolated vertex colour `c` with the rgb multiplied by
/// [`sample_paint`] at `uv` when its triangle has a valid texture, else `c`.
///
/// WGSL twin: `paint_color` in `shaders/geometry.wgsl`.
#[inline]
pub fn paint_color<F: Float>(c: [F; 4], uv: [F; 2], texture: Option<&PaintTexture>) -> [F; 4] {
    match texture {
        None => c,
        Some(t) => {
            let s = sample_paint(t, uv);
            [c[0] * s[0], c[1] * s[1], c[2] * s[2], c[3]]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `ink`'s rim t²(3 − 2t) (`t * t * (3 − 2t)`, as geometry.wgsl's `ink`: a product of two
    /// rounded values, nothing a GPU may contract differently, since 2t is exact) stays in
    /// [0, 1] for every f32 t in [0, 1]. With a lerp's range this is why `ink`'s outer
    /// clamp01_3 never changes a value (the mutation report's argument for that mutant).
    #[test]
    fn ink_rim_stays_in_the_unit_interval_for_every_f32() {
        let mut outside = None;
        for bits in 0..=1f32.to_bits() {
            let t = f32::from_bits(bits);
            let rim = t * t * (3.0 - 2.0 * t);
            if !(0.0..=1.0).contains(&rim) {
                outside = Some((t, rim));
                break;
            }
        }
        assert_eq!(outside, None, "(t, rim) outside [0, 1]");
    }

    /// A 4×2 texture, texel (x, y) = (10x + 100y, 0, 0).
    fn tex(wrap: [Wrap; 2], filter: Filter) -> PaintTexture {
        PaintTexture {
            width: 4,
            height: 2,
            texels: (0..8)
                .map(|i| [((i % 4) * 10 + (i / 4) * 100) as u8, 0, 0, 255])
                .collect(),
            wrap,
            filter,
        }
    }

    fn red(t: &PaintTexture, uv: [f64; 2]) -> f64 {
        sample_paint::<f64>(t, uv)[0] * 255.0
    }

    #[test]
    fn nearest_addresses_each_wrap_mode() {
        let close = |a: f64, b: f64| (a - b).abs() < 1e-4;
        let r = tex([Wrap::Repeat; 2], Filter::Nearest);
        assert!(close(red(&r, [0.3, 0.7]), 110.0));
        assert!(close(red(&r, [1.3, 1.7]), 110.0), "repeat");
        assert!(close(red(&r, [-0.1, 0.2]), 30.0), "−1 wraps to the last column");
        let m = tex([Wrap::Mirror; 2], Filter::Nearest);
        assert!(close(red(&m, [1.1, 0.2]), 30.0), "the second period reversed");
        assert!(close(red(&m, [-0.1, 0.2]), 0.0), "−1 mirrors to column 0");
        let c = tex([Wrap::Clamp; 2], Filter::Nearest);
        assert!(close(red(&c, [7.0, -3.0]), 30.0));
        // Non-finite coordinates give a defined texel, never NaN.
        for t in [&r, &m, &c] {
            for uv in [[f64::NAN, 0.5], [f64::INFINITY, f64::NEG_INFINITY], [1e30, -1e30]] {
                let s = sample_paint::<f32>(t, uv.map(|v| v as f32));
                assert!(
                    s.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)),
                    "{uv:?}: {s:?}"
                );
            }
        }
    }

    #[test]
    fn linear_interpolates_between_texel_centres() {
        let close = |a: f64, b: f64| (a - b).abs() < 1e-4;
        let c = tex([Wrap::Clamp; 2], Filter::Linear);
        // Texel centres are exact; halfway between two is their mean.
        assert!(close(red(&c, [0.125, 0.25]), 0.0));
        assert!(close(red(&c, [0.25, 0.25]), 5.0));
        assert!(close(red(&c, [0.125, 0.5]), 50.0));
        let r = tex([Wrap::Repeat; 2], Filter::Linear);
        // At u = 0 the repeat blends the last column into the first.
        assert!(close(red(&r, [0.0, 0.25]), 15.0));
        assert!(close(red(&c, [0.0, 0.25]), 0.0), "clamp does not");
    }

    #[test]
    fn paint_colour_multiplies_the_texture_into_the_vertex_colour() {
        let t = tex([Wrap::Repeat; 2], Filter::Nearest);
        let c = [0.5f64, 0.25, 1.0, 1.0];
        let p = paint_color(c, [0.3, 0.7], Some(&t));
        assert_eq!(p[0], 0.5 * f64::from(110f32 * INV_255));
        assert_eq!([p[1], p[2], p[3]], [0.0, 0.0, 1.0]);
        assert_eq!(paint_color(c, [0.3, 0.7], None), c);
        let mut bad = t.clone();
        bad.texels.pop();
        assert!(!bad.is_valid() && paint_texture(&[bad], 0).is_none());
        assert!(paint_texture(&[t], 1).is_none());
    }
}
