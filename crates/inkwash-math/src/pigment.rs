//! Pigment: turbulence flow, then pigment dispersion, each darkening with eq. 3.1 at the
//! density of eq. 3.2 from a grey texture.
//!
//! Mirror of `shaders/pigment.wgsl`.

use crate::common::{bilinear_repeat, darken3, density, is_white, pixel_centre, texture_position, turbulence_position};
use crate::float::Float;
use crate::image::Image;
use crate::post::PostParams;
use crate::registry::StepArgs;

/// The pigment pass's static factors at pixel `(x, y)`: the densities of eq. 3.2 from the
/// turbulence at `u = q / (2·texture_scale)` ([`turbulence_position`]) and the paper grain
/// at `t = q / texture_scale`,
///
/// ```text
/// [density(turbulence(u), β_turbulence), density(paper(t), β_dispersion)]
/// ```
///
/// They depend on the textures and the parameters only, so the fused kernel reads them
/// precomputed ([`crate::factors`]). WGSL twin: `pigment_factors` in
/// `shaders/pigment.lib.wgsl`.
#[inline]
pub fn pigment_factors<F: Float>(turbulence: &Image<F>, paper: &Image<F>, x: u32, y: u32, p: &PostParams<F>) -> [F; 2] {
    let q = pixel_centre::<F>(x, y);
    let u = turbulence_position(q, p.texture_scale);
    let t = texture_position(q, p.texture_scale);
    [
        density(bilinear_repeat(turbulence, u), p.turbulence_beta),
        density(bilinear_repeat(paper, t), p.dispersion_beta),
    ]
}

/// The pigment rule at the densities `d` ([`pigment_factors`]): `c` is the edge-darkened
/// colour, `wobbled` the wobble pass's colour at the same pixel. Where `wobbled` is pure
/// white (paper) the pixel is left alone; otherwise
///
/// ```text
/// c = darken(c, d[0])   // turbulence flow
/// c = darken(c, d[1])   // pigment dispersion
/// ```
///
/// WGSL twin: `pigment_by` in `shaders/pigment.lib.wgsl`.
#[inline]
pub fn pigment_by<F: Float>(c: [F; 3], wobbled: [F; 3], d: [F; 2]) -> [F; 3] {
    if is_white(wobbled) {
        return c;
    }
    darken3(darken3(c, d[0]), d[1])
}

/// One output pixel of the pigment pass: [`pigment_by`] at the [`pigment_factors`], which
/// are not sampled where `wobbled` is blank paper (the rule leaves it alone).
///
/// WGSL twin: `pigment_pixel` in `shaders/pigment.lib.wgsl` (entry `fs_main` in
/// `shaders/pigment.wgsl`).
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
    pigment_by(c, wobbled, pigment_factors(turbulence, paper, x, y, p))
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

// ---------------------------------------------------------------------------------------
// Object-space pigment (`--pigment-space object`): the turbulence and dispersion noise is a
// solid 3D value noise evaluated at the surface point's object-space position, so it moves
// with the object instead of staying on the screen (the "shower door" effect).
// ---------------------------------------------------------------------------------------

pub use crate::params::PigmentSpace;

/// Octaves of the object-space turbulence noise: `(1 / cell, weight)` with the lattice cell
/// in texels (powers of two, so `t · (1 / cell)` is exact). Broad flow, like the screen
/// turbulence texture's coarse octaves. WGSL twin: `TURBULENCE_OCTAVES` in `pigment.wgsl`.
pub const TURBULENCE_OCTAVES: [[f64; 2]; 3] = [[1.0 / 32.0, 0.5], [1.0 / 16.0, 0.3], [1.0 / 8.0, 0.2]];

/// Octaves of the object-space dispersion noise (the pigment grain), as
/// [`TURBULENCE_OCTAVES`]: features of a few pixels, like the paper grain's tooth.
/// WGSL twin: `DISPERSION_OCTAVES`.
pub const DISPERSION_OCTAVES: [[f64; 2]; 2] = [[1.0 / 8.0, 0.6], [1.0 / 4.0, 0.4]];

/// Contrast gain of the summed octaves around 0.5, so the solid noise spreads about as
/// widely as the screen textures do (a sum of value noises is flatter than one).
/// WGSL twin: `NOISE_GAIN`.
pub const NOISE_GAIN: f64 = 2.0;

/// The object-space frame of the solid noise: texel position `t = (p − origin) · scale`.
///
/// Built once per mesh and image by [`ObjectFrame::new`]; the GPU uniform block
/// (`ObjectUniforms` in `pigment.wgsl`) carries exactly these values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectFrame<F> {
    /// The centre of the mesh's bounding box.
    pub origin: [F; 3],
    /// Texels per object unit.
    pub scale: F,
    /// Hash seed of the turbulence noise.
    pub turbulence_seed: u32,
    /// Hash seed of the dispersion noise.
    pub dispersion_seed: u32,
}

impl<F: Float> ObjectFrame<F> {
    /// The frame of a mesh with bounding box `[lo, hi]` (see [`crate::raster::mesh_bounds`])
    /// drawn `height` pixels high with the sanitised texture scale `texture_scale`:
    /// `origin = (lo + hi) / 2`, `scale = height / (|hi − lo| · texture_scale)` texels per unit.
    ///
    /// At the default framing the bounding sphere (diameter `|hi − lo|`) spans about the
    /// image height, so one noise texel is about one pixel, as with the screen textures.
    /// Degenerate or non-finite boxes give scale 1 (a finite, defined frame). The seeds are
    /// derived from `seed` by a splitmix64 step.
    pub fn new(lo: [f32; 3], hi: [f32; 3], height: u32, texture_scale: F, seed: u64) -> Self {
        let (l, h) = (lo.map(f64::from), hi.map(f64::from));
        let d = [h[0] - l[0], h[1] - l[1], h[2] - l[2]];
        let diameter = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let s = f64::from(height) / (diameter * texture_scale.to_f64());
        let scale = if s.is_finite() && s > 0.0 && s < 1e6 { s } else { 1.0 };
        let origin = [0, 1, 2].map(|k| {
            let o = 0.5 * (l[k] + h[k]);
            if o.is_finite() {
                F::from_f64(o)
            } else {
                F::ZERO
            }
        });
        let mix = |z: u64| {
            let mut z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        };
        let k = mix(seed);
        ObjectFrame {
            origin,
            scale: F::from_f64(scale),
            turbulence_seed: k as u32,
            dispersion_seed: (k >> 32) as u32,
        }
    }
}

/// A 32-bit integer hash of lattice point `i` under `seed` (wrapping multiplies and
/// xor-shifts, exactly as in WGSL). WGSL twin: `hash3`.
#[inline]
pub fn hash3(i: [i32; 3], seed: u32) -> u32 {
    let mut h = (i[0] as u32).wrapping_mul(0x8da6_b343)
        ^ (i[1] as u32).wrapping_mul(0xd816_3841)
        ^ (i[2] as u32).wrapping_mul(0xcb1a_b31f)
        ^ seed;
    h = (h ^ (h >> 16)).wrapping_mul(0x7feb_352d);
    h = (h ^ (h >> 15)).wrapping_mul(0x846c_a68b);
    h ^ (h >> 16)
}

/// The value at lattice point `i`: the top 24 bits of [`hash3`] times `2^-24`, in [0, 1)
/// (exact in f32). WGSL twin: `lattice_value`.
#[inline]
pub fn lattice_value<F: Float>(i: [i32; 3], seed: u32) -> F {
    F::from_i32((hash3(i, seed) >> 8) as i32) * F::from_f64(1.0 / 16_777_216.0)
}

/// The smoothstep fade `t·t·(3 − 2t)`. WGSL twin: `fade`.
#[inline]
pub fn fade<F: Float>(t: F) -> F {
    let two = F::from_f64(2.0);
    let three = F::from_f64(3.0);
    t * t * (three - two * t)
}

/// Value noise at `p` (lattice units): the 8 lattice values around `floor(p)` blended
/// trilinearly with [`fade`]d weights, in [0, 1). Each coordinate is clamped to
/// `±COORD_LIMIT` first (NaN → 0). WGSL twin: `value_noise3`.
#[inline]
pub fn value_noise3<F: Float>(p: [F; 3], seed: u32) -> F {
    let lim = F::from_f64(crate::common::COORD_LIMIT);
    let mut i = [0i32; 3];
    let mut f = [F::ZERO; 3];
    for k in 0..3 {
        let q = if p[k].is_nan() {
            F::ZERO
        } else {
            p[k].max_(-lim).min_(lim)
        };
        let fl = q.floor();
        i[k] = fl.to_i32();
        f[k] = fade(q - fl);
    }
    let v = |dx: i32, dy: i32, dz: i32| lattice_value::<F>([i[0] + dx, i[1] + dy, i[2] + dz], seed);
    let x00 = crate::common::lerp(v(0, 0, 0), v(1, 0, 0), f[0]);
    let x10 = crate::common::lerp(v(0, 1, 0), v(1, 1, 0), f[0]);
    let x01 = crate::common::lerp(v(0, 0, 1), v(1, 0, 1), f[0]);
    let x11 = crate::common::lerp(v(0, 1, 1), v(1, 1, 1), f[0]);
    let y0 = crate::common::lerp(x00, x10, f[1]);
    let y1 = crate::common::lerp(x01, x11, f[1]);
    crate::common::lerp(y0, y1, f[2])
}

/// A fractal sum of [`value_noise3`] at texel position `t` over `octaves` (`(1/cell,
/// weight)`; octave `k` uses seed `seed + k`), centred and scaled by [`NOISE_GAIN`]:
/// `0.5 + gain · Σ w_k (noise_k − 0.5)`, clamped to [0, 1]. WGSL twin: `object_noise`
/// (spelled once per octave table, `turbulence_noise` / `dispersion_noise`).
#[inline]
pub fn object_noise<F: Float, const N: usize>(t: [F; 3], seed: u32, octaves: &[[f64; 2]; N]) -> F {
    let mut sum = F::ZERO;
    for (k, o) in octaves.iter().enumerate() {
        let s = F::from_f64(o[0]);
        let n = value_noise3([t[0] * s, t[1] * s, t[2] * s], seed.wrapping_add(k as u32));
        sum = sum + F::from_f64(o[1]) * (n - F::HALF);
    }
    crate::common::clamp01(F::HALF + F::from_f64(NOISE_GAIN) * sum)
}

/// The turbulence layer's grey at texel position `t`. WGSL twin: `turbulence_noise`.
#[inline]
pub fn turbulence_noise<F: Float>(t: [F; 3], seed: u32) -> F {
    object_noise(t, seed, &TURBULENCE_OCTAVES)
}

/// The dispersion layer's grey at texel position `t`. WGSL twin: `dispersion_noise`.
#[inline]
pub fn dispersion_noise<F: Float>(t: [F; 3], seed: u32) -> F {
    object_noise(t, seed, &DISPERSION_OCTAVES)
}

/// The noise texel position of object-space point `p`: `(p − origin) · scale`.
/// WGSL twin: `object_texel_position`.
#[inline]
pub fn object_texel_position<F: Float>(p: [F; 3], o: &ObjectFrame<F>) -> [F; 3] {
    [
        (p[0] - o.origin[0]) * o.scale,
        (p[1] - o.origin[1]) * o.scale,
        (p[2] - o.origin[2]) * o.scale,
    ]
}

/// One output pixel of the pigment pass in object space.
///
/// As [`pigment_pixel`], but the two greys come from the solid noise at the pixel's
/// object-space position `object` (the geometry pass's `object_position`):
///
/// ```text
/// t = (object − origin) · scale
/// c = darken(c, density(turbulence_noise(t), β_turbulence))
/// c = darken(c, density(dispersion_noise(t), β_dispersion))
/// ```
///
/// Where the geometry did not cover the pixel (`covered` false: the wobble moved paint
/// over the background) both greys are 0.5, density 1: no pigment darkening. Pure-white
/// `wobbled` pixels are left alone.
///
/// WGSL twin: `fs_object` in `shaders/pigment.wgsl` (`pigment_object_pixel`).
#[inline]
pub fn pigment_object_pixel<F: Float>(
    c: [F; 3],
    wobbled: [F; 3],
    object: [F; 3],
    covered: bool,
    p: &PostParams<F>,
    o: &ObjectFrame<F>,
) -> [F; 3] {
    if is_white(wobbled) {
        return c;
    }
    let mut turb = F::HALF;
    let mut grain = F::HALF;
    if covered {
        let t = object_texel_position(object, o);
        turb = turbulence_noise(t, o.turbulence_seed);
        grain = dispersion_noise(t, o.dispersion_seed);
    }
    let c = darken3(c, density(turb, p.turbulence_beta));
    darken3(c, density(grain, p.dispersion_beta))
}

/// The object-space inputs of the pigment pass: the geometry pass's object position and
/// coverage, and the noise frame.
#[derive(Clone, Copy, Debug)]
pub struct ObjectInputs<'a, F> {
    /// Object-space position per pixel (zero where not covered).
    pub position: &'a Image<[F; 3]>,
    /// Coverage per pixel.
    pub covered: &'a Image<bool>,
    /// The noise frame.
    pub frame: ObjectFrame<F>,
}

/// The object-space pigment pass over a whole image. See [`pigment_object_pixel`].
/// Precondition: every image has the same size.
pub fn pigment_object<F: Float>(
    input: &Image<[F; 3]>,
    wobbled: &Image<[F; 3]>,
    object: &ObjectInputs<'_, F>,
    p: &PostParams<F>,
) -> Image<[F; 3]> {
    Image::par_from_fn(input.width, input.height, |x, y| {
        pigment_object_pixel(
            input.get(x, y),
            wobbled.get(x, y),
            object.position.get(x, y),
            object.covered.get(x, y),
            p,
            &object.frame,
        )
    })
}

/// The pigment pass as a step of the reference chain ([`crate::registry::Pass::cpu`]): on
/// the edge output with the wobbled image for the white test, [`pigment_object`] in object
/// space, else [`pigment`] with the turbulence and paper textures.
pub fn step<F: Float>(a: &StepArgs<'_, F>) -> Image<[F; 3]> {
    match a.object {
        Some(o) => pigment_object(a.inputs[0], a.inputs[1], o, a.post),
        None => pigment(a.inputs[0], a.inputs[1], &a.tex.turbulence, &a.tex.paper, a.post),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solid_noise_is_total_in_range_and_continuous() {
        let seed = 7;
        let mut lo: f64 = 1.0;
        let mut hi: f64 = 0.0;
        for i in 0..2000 {
            let t = [i as f64 * 0.37 - 300.0, i as f64 * 0.11, -(i as f64) * 0.23];
            for n in [turbulence_noise(t, seed), dispersion_noise(t, seed)] {
                assert!((0.0..=1.0).contains(&n), "{n}");
                lo = lo.min(n);
                hi = hi.max(n);
            }
            // f32 tracks f64 (same operations; only rounding differs).
            let t32 = t.map(|v| v as f32);
            let d = f64::from(turbulence_noise(t32, seed)) - turbulence_noise(t32.map(f64::from), seed);
            assert!(d.abs() < 1e-4, "{d}");
            // Continuous: a tenth of a texel moves the value a little.
            let u = [t[0] + 0.1, t[1], t[2]];
            assert!((dispersion_noise(u, seed) - dispersion_noise(t, seed)).abs() < 0.2);
        }
        assert!(lo < 0.2 && hi > 0.8, "spread {lo}..{hi}");
        for bad in [f32::NAN, f32::INFINITY, -f32::INFINITY, 1e30] {
            let n = turbulence_noise([bad, 0.0, bad], seed);
            assert!((0.0..=1.0).contains(&n));
        }
        // Lattice values are exact multiples of 2^-24 in [0, 1).
        let v: f32 = lattice_value([1, -2, 3], 9);
        assert!((0.0..1.0).contains(&v) && (v * 16_777_216.0).fract() == 0.0);
    }

    #[test]
    fn uncovered_and_white_pixels_are_not_darkened() {
        let p = PostParams::<f32>::new(&crate::params::Params::for_style(crate::params::Style::Ink));
        let f = ObjectFrame::<f32>::new([-1.0; 3], [1.0; 3], 100, 1.0, 1);
        let c = [0.4, 0.5, 0.6];
        assert_eq!(pigment_object_pixel(c, c, [0.3, 0.2, 0.1], false, &p, &f), c);
        assert_eq!(pigment_object_pixel(c, [1.0; 3], [0.3, 0.2, 0.1], true, &p, &f), c);
        assert_ne!(pigment_object_pixel(c, c, [0.3, 0.2, 0.1], true, &p, &f), c);
        // The frame: centre origin, height / (diagonal · scale) texels per unit.
        assert_eq!(f.origin, [0.0; 3]);
        assert!((f.scale - 100.0 / 12f32.sqrt()).abs() < 1e-4);
        let degenerate = ObjectFrame::<f32>::new([f32::NAN; 3], [1.0; 3], 100, 1.0, 1);
        assert_eq!((degenerate.scale, degenerate.origin), (1.0, [0.0; 3]));
    }
}
