//! Helpers shared by every pass: sanitising, eq. 3.1 (`darken`), eq. 3.2 (`density`),
//! `intensity`, texel addressing and manual bilinear filtering.
//!
//! Mirror of `shaders/common.wgsl`: every function here has a WGSL twin of the same name,
//! written with the same operation order, so the GPU and this crate agree to float precision.
//!
//! # Conventions (exact; the GPU is tested against them)
//!
//! - Colours are RGB in \[0,1\]: stored 8-bit values divided by 255. No sRGB decode anywhere.
//! - Pixel `(x, y)` of a `W×H` image, row 0 at the top, has its centre at texel-space
//!   position `q = (x + 0.5, y + 0.5)` and `uv = q / (W, H)`.
//! - Bilinear sampling at texel-space position `q` (equivalently at `uv = q / size`):
//!   `p = q − 0.5` (i.e. `p = uv·size − 0.5`), then the 4 texels around `floor(p)`,
//!   weighted by `fract(p)`, combined as `lerp(lerp(t00, t10, fx), lerp(t01, t11, fx), fy)`
//!   with `lerp(a, b, t) = a + (b − a)·t` (so equal texels give exactly that texel).
//! - Addressing: clamp-to-edge for the colour image ([`clamp_texel`]); repeat for the paper,
//!   turbulence and normal textures ([`repeat_texel`]).
//! - Textures are tiled at one texel per output pixel times `texture_scale`
//!   ([`texture_position`]).
//! - NaN never propagates: every formula sanitises what it reads (see [`clamp01`] and
//!   [`clamp_param`]) and documents what a NaN input becomes.

use crate::float::Float;
use crate::image::Image;

/// Fallback for a zero or NaN light direction or normal: (0, 0, 1), towards the viewer.
pub const DEFAULT_DIRECTION: [f64; 3] = [0.0, 0.0, 1.0];

/// Magnitude bound applied to free parameters (`d`, `β`, `D`, `s`) before use: `1e30`.
///
/// Keeps every intermediate finite in f32 (`(1 − c)·(d − 1) ≤ 1e30`), so results are
/// defined for `±Inf` inputs as the limit of huge ones. WGSL twin: `PARAM_LIMIT`.
pub const PARAM_LIMIT: f64 = 1e30;

/// Largest |texel-space coordinate| kept before converting to an integer: 2^23, so the
/// conversion to `i32` is exact and in range. WGSL twin: `COORD_LIMIT`.
pub const COORD_LIMIT: f64 = 8_388_608.0;

/// True for NaN. WGSL twin: `is_nan` (implemented on the bit pattern, so GPU compilers
/// cannot fold it away).
#[inline]
pub fn is_nan<F: Float>(x: F) -> bool {
    x.is_nan()
}

/// The smallest normal f32, under which [`flush_denormal`] reads a value as 0. WGSL twin:
/// `F32_MIN_NORMAL`.
pub const F32_MIN_NORMAL: f32 = f32::MIN_POSITIVE;

/// `x` with a denormal read as 0 (NaN and the rest as they are): a pass that flushes its
/// operands first leaves no operation a denormal that Vulkan may flush in any one of them.
/// WGSL twin: `flush_denormal`.
#[inline]
pub fn flush_denormal<F: Float>(x: F) -> F {
    if x.abs() < F::from_f32(F32_MIN_NORMAL) {
        F::ZERO
    } else {
        x
    }
}

/// Clamps to \[0,1\]; NaN becomes 0. `+Inf` → 1, `−Inf` → 0.
///
/// WGSL twin: `clamp01`.
#[inline]
pub fn clamp01<F: Float>(x: F) -> F {
    if is_nan(x) {
        F::ZERO
    } else {
        x.max_(F::ZERO).min_(F::ONE)
    }
}

/// [`clamp01`] per channel. WGSL twin: `clamp01_3`.
#[inline]
pub fn clamp01_3<F: Float>(c: [F; 3]) -> [F; 3] {
    [clamp01(c[0]), clamp01(c[1]), clamp01(c[2])]
}

/// [`clamp01`] then [`flush_denormal`]: clamped to \[0,1\], NaN and denormals read as 0, so
/// no later operation has an operand a GPU may flush or order differently. How the
/// abstraction reads its channels and the colour bleeding its channels, controls and depths.
/// WGSL twin: `clamp01_flushed`.
#[inline]
pub fn clamp01_flushed<F: Float>(x: F) -> F {
    flush_denormal(clamp01(x))
}

/// Clamps a free parameter to `[−PARAM_LIMIT, PARAM_LIMIT]`; NaN becomes `nan_value`.
///
/// WGSL twin: `clamp_param`.
#[inline]
pub fn clamp_param<F: Float>(x: F, nan_value: F) -> F {
    let lim = F::from_f64(PARAM_LIMIT);
    if is_nan(x) {
        nan_value
    } else {
        x.max_(-lim).min_(lim)
    }
}

/// Linear interpolation `a + (b − a)·t`. Exact when `a == b`.
///
/// WGSL twin: `lerp` (not the builtin `mix`, whose form is `a·(1 − t) + b·t`).
#[inline]
pub fn lerp<F: Float>(a: F, b: F, t: F) -> F {
    a + (b - a) * t
}

/// [`lerp`] per channel. WGSL twin: `lerp3`.
#[inline]
pub fn lerp3<F: Float>(a: [F; 3], b: [F; 3], t: F) -> [F; 3] {
    [lerp(a[0], b[0], t), lerp(a[1], b[1], t), lerp(a[2], b[2], t)]
}

/// Dot product of two 3-vectors, `a.x·b.x + a.y·b.y + a.z·b.z`, summed left to right.
#[inline]
pub fn dot3<F: Float>(a: [F; 3], b: [F; 3]) -> F {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `v / |v|`, or `fallback` when `|v|²` is zero, NaN, or at least `PARAM_LIMIT` (which
/// includes infinite components).
///
/// Used for the light directions and normals, so a zero or NaN light or normal gives a
/// defined result. WGSL twin: `normalize_or`.
#[inline]
pub fn normalize_or<F: Float>(v: [F; 3], fallback: [F; 3]) -> [F; 3] {
    let len2 = dot3(v, v);
    // `len2 > 0` is false for NaN; the upper bound rejects Inf.
    if len2 > F::ZERO && len2 < F::from_f64(PARAM_LIMIT) {
        let len = len2.sqrt();
        [v[0] / len, v[1] / len, v[2] / len]
    } else {
        fallback
    }
}

/// Pixel intensity `I = (r + g + b) / 3` (the edge measure's intensity), of the colour clamped to \[0,1\]
/// (NaN channels count as 0).
///
/// WGSL twin: `intensity`.
#[inline]
pub fn intensity<F: Float>(c: [F; 3]) -> F {
    let c = clamp01_3(c);
    (c[0] + c[1] + c[2]) / F::from_f64(3.0)
}

/// Eq. 3.1, pigment-density darkening of one channel:
/// `C' = clamp(C · (1 − (1 − C) · (d − 1)), 0, 1)`.
///
/// - `d = 1` is the identity; `d > 1` darkens; `d < 1` lightens.
/// - `c = 0` and `c = 1` are fixed points for every `d`.
/// - Decreasing in `d` for `c` in (0,1).
/// - Defined for any input: `c` is first clamped to \[0,1\] (NaN → 0, so NaN colour gives 0);
///   `d` is clamped to `±PARAM_LIMIT` (NaN → 1, so NaN density is the identity). The output
///   is never NaN or Inf.
///
/// WGSL twin: `darken` in `shaders/common.wgsl`.
#[inline]
pub fn darken<F: Float>(c: F, d: F) -> F {
    let c = clamp01(c);
    let d = clamp_param(d, F::ONE);
    clamp01(c * (F::ONE - (F::ONE - c) * (d - F::ONE)))
}

/// [`darken`] per channel at one density. WGSL twin: `darken3`.
#[inline]
pub fn darken3<F: Float>(c: [F; 3], d: F) -> [F; 3] {
    [darken(c[0], d), darken(c[1], d), darken(c[2], d)]
}

/// Eq. 3.2, pigment density from a grey texture value: `d = 1 + β · (I − 0.5)`.
///
/// `β = 0` gives `d = 1` (so [`darken`] is the identity). `i` is clamped to \[0,1\] (NaN → 0.5,
/// the neutral value); `β` is clamped to `±PARAM_LIMIT` (NaN → 0). Never NaN or Inf.
///
/// WGSL twin: `density`.
#[inline]
pub fn density<F: Float>(i: F, beta: F) -> F {
    let i = if is_nan(i) { F::HALF } else { clamp01(i) };
    let beta = clamp_param(beta, F::ZERO);
    F::ONE + beta * (i - F::HALF)
}

/// The centre of pixel `(x, y)` in texel space: `q = (x + 0.5, y + 0.5)`.
///
/// WGSL twin: the fragment `@builtin(position).xy`, which is exactly this.
#[inline]
pub fn pixel_centre<F: Float>(x: u32, y: u32) -> [F; 2] {
    [F::from_f64(x as f64 + 0.5), F::from_f64(y as f64 + 0.5)]
}

/// Sanitised `texture_scale`: NaN or non-positive → 1, then clamped to [1/1024, 1024].
///
/// WGSL twin: none; the scale is sanitised on the host before upload.
#[inline]
pub fn sanitize_texture_scale<F: Float>(scale: F) -> F {
    // Written negated on purpose: NaN fails `scale > 0`, so NaN takes this branch too.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(scale > F::ZERO) {
        F::ONE
    } else {
        scale.max_(F::from_f64(1.0 / 1024.0)).min_(F::from_f64(1024.0))
    }
}

/// Sanitised colour (the paper colour): each channel clamped to \[0,1\], NaN → 1, so that a
/// NaN channel is the identity (white paper) rather than black.
///
/// WGSL twin: none; the colour is sanitised on the host before upload.
#[inline]
pub fn sanitize_colour<F: Float>(c: [F; 3]) -> [F; 3] {
    c.map(|x| if is_nan(x) { F::ONE } else { clamp01(x) })
}

/// Texel-space position in a repeating texture for the output pixel centre `q`:
/// `q / texture_scale`. At the default scale 1.0 one texture texel maps to one output pixel,
/// and pixel centres land on texel centres, so bilinear sampling returns texels exactly.
///
/// Precondition: `scale` was sanitised by [`sanitize_texture_scale`].
/// WGSL twin: `texture_position`.
#[inline]
pub fn texture_position<F: Float>(q: [F; 2], scale: F) -> [F; 2] {
    [q[0] / scale, q[1] / scale]
}

/// How many output pixels one turbulence texel covers along each axis at texture scale 1:
/// the turbulence is smooth (its finest octave's cell is 6.4 texels), so it is generated at
/// half the paper's resolution and read magnified, which gives the 1024-texel tile
/// ([`crate::texture::TILE`]) a period of 2048 pixels for a quarter of the texels. WGSL
/// twin: `TURBULENCE_MAGNIFICATION`.
pub const TURBULENCE_MAGNIFICATION: f64 = 2.0;

/// Texel-space position in the repeating turbulence texture for the output pixel centre
/// `q`: [`texture_position`] at the scale `scale · TURBULENCE_MAGNIFICATION`, that is
/// `q / (2·texture_scale)`. The product is exact (a power of two), so every side computes
/// the same position. Pixel centres fall between texels (weights ¼ and ¾ at scale 1), so
/// the turbulence is always read with all four bilinear taps.
///
/// Precondition: `scale` was sanitised by [`sanitize_texture_scale`].
/// WGSL twin: `turbulence_position`.
#[inline]
pub fn turbulence_position<F: Float>(q: [F; 2], scale: F) -> [F; 2] {
    texture_position(q, scale * F::from_f64(TURBULENCE_MAGNIFICATION))
}

/// Clamp-to-edge addressing: texel index `i` clamped to `[0, n − 1]`.
/// Precondition: `n ≥ 1`. WGSL twin: `clamp_texel`.
#[inline]
pub fn clamp_texel(i: i32, n: u32) -> u32 {
    i.clamp(0, n as i32 - 1) as u32
}

/// Repeat addressing: `i mod n` in `[0, n − 1]` (Euclidean, so `−1 → n − 1`).
/// Precondition: `n ≥ 1`. WGSL twin: `repeat_texel`.
#[inline]
pub fn repeat_texel(i: i32, n: u32) -> u32 {
    i.rem_euclid(n as i32) as u32
}

/// A texel value that can be linearly interpolated: a grey `F` or a colour `[F; 3]`.
pub trait Texel<F: Float>: Copy {
    /// `a + (b − a)·t`, per channel.
    fn lerp(a: Self, b: Self, t: F) -> Self;
}
impl<F: Float> Texel<F> for F {
    #[inline]
    fn lerp(a: F, b: F, t: F) -> F {
        lerp(a, b, t)
    }
}
impl<F: Float> Texel<F> for [F; 3] {
    #[inline]
    fn lerp(a: Self, b: Self, t: F) -> Self {
        lerp3(a, b, t)
    }
}

/// The integer texel `floor(p)` and weights `fract(p)` for bilinear sampling at texel-space
/// position `q` (`p = q − 0.5`), with `p` first clamped to `[lo, hi]` per axis (which keeps
/// the integer conversion exact). `NaN` maps to `lo`.
///
/// WGSL twin: `bilinear_setup` (checked bit for bit by `cargo xtask prop --pass helpers`).
#[inline]
pub fn bilinear_setup<F: Float>(q: [F; 2], lo: [F; 2], hi: [F; 2]) -> ([i32; 2], [F; 2]) {
    let mut i = [0i32; 2];
    let mut f = [F::ZERO; 2];
    for k in 0..2 {
        // NaN compares false everywhere, so it is mapped to `lo` explicitly.
        let p = q[k] - F::HALF;
        let p = if is_nan(p) { lo[k] } else { p.max_(lo[k]).min_(hi[k]) };
        let fl = p.floor();
        i[k] = fl.to_i32();
        f[k] = p - fl;
    }
    (i, f)
}

/// Manual bilinear sampling with clamp-to-edge addressing at texel-space position `q`
/// (see the module docs for the exact rule).
///
/// `p` is clamped to `[−1, size]` per axis first: beyond that every tap clamps to the same
/// edge texel, so the clamp changes nothing but keeps huge or infinite `q` exact and finite.
/// NaN `q` samples the top-left texel. Precondition: the image is not empty.
///
/// WGSL twin: `bilinear_clamp` (there over a `texture_2d<f32>` read with `textureLoad`).
pub fn bilinear_clamp<F: Float, T: Texel<F>>(img: &Image<T>, q: [F; 2]) -> T {
    let lo = [-F::ONE, -F::ONE];
    let hi = [F::from_f64(img.width as f64), F::from_f64(img.height as f64)];
    let (i, f) = bilinear_setup(q, lo, hi);
    let t00 = img.load_clamped(i[0], i[1]);
    let t10 = img.load_clamped(i[0] + 1, i[1]);
    let t01 = img.load_clamped(i[0], i[1] + 1);
    let t11 = img.load_clamped(i[0] + 1, i[1] + 1);
    T::lerp(T::lerp(t00, t10, f[0]), T::lerp(t01, t11, f[0]), f[1])
}

/// Manual bilinear sampling with repeat addressing at texel-space position `q`.
///
/// `p` is clamped to `±COORD_LIMIT` first so the integer conversion is exact; NaN `q`
/// samples texel (0, 0)'s neighbourhood at `p = −COORD_LIMIT`. Precondition: the image is
/// not empty.
///
/// WGSL twin: `bilinear_repeat`.
pub fn bilinear_repeat<F: Float, T: Texel<F>>(img: &Image<T>, q: [F; 2]) -> T {
    let lim = F::from_f64(COORD_LIMIT);
    let (i, f) = bilinear_setup(q, [-lim, -lim], [lim, lim]);
    let t00 = img.load_repeat(i[0], i[1]);
    let t10 = img.load_repeat(i[0] + 1, i[1]);
    let t01 = img.load_repeat(i[0], i[1] + 1);
    let t11 = img.load_repeat(i[0] + 1, i[1] + 1);
    T::lerp(T::lerp(t00, t10, f[0]), T::lerp(t01, t11, f[0]), f[1])
}

/// True when all three channels are exactly 1.0: blank paper. WGSL twin: `is_white`.
#[inline]
pub fn is_white<F: Float>(c: [F; 3]) -> bool {
    c[0] == F::ONE && c[1] == F::ONE && c[2] == F::ONE
}
