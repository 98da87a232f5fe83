// common.wgsl: what every pass shares (constants, the uniform block, scalar helpers,
// texel addressing, manual bilinear filtering, the full-screen triangle), composed into each
// pass by an `//#include common.wgsl` line (see inkwash_gpu::shader). Each pass's own
// functions live in `<pass>.lib.wgsl`, named like their `inkwash_math` module, so the fused
// kernels can include them without the pass's bindings.
//
// THE CONTRACT: each function here mirrors the Rust function of the same name in
// `inkwash_math::common` (or `float`, `image`), with the same operation order, constants and
// loop shapes, so the GPU and the CPU mirror agree to float precision. Conventions (texel centres, addressing, manual bilinear, NaN handling) are
// documented in `inkwash_math::common`.
//
// Textures are read with `textureLoad` only; there are no samplers anywhere.

// ---------------------------------------------------------------------------------------
// Constants (inkwash_math::common)
// ---------------------------------------------------------------------------------------

// Magnitude bound of free parameters (d, β, D, s). Rust: `PARAM_LIMIT`.
const PARAM_LIMIT: f32 = 1e30;
// Largest |texel-space coordinate| kept before the integer conversion: 2^23.
// Rust: `COORD_LIMIT`.
const COORD_LIMIT: f32 = 8388608.0;

// The `ENABLE_*` bits of `PostUniforms.enabled` and `struct PostUniforms` itself, generated
// from the pass registry and the parameter table (inkwash_gpu::passes::post_uniforms_wgsl).
//#include post_uniforms.wgsl

// Pipeline-overridable: true only in pipelines created for a sanitised texture scale of
// exactly 1.0 (the host decides; `inkwash_gpu::passes::TEXTURE_SCALE_ONE`). Then every repeat-
// addressed texture position is a texel centre, `bilinear_setup` gives weights of exactly 0,
// and the bilinear result IS the texel t00 (lerp(a, b, 0) = a + (b − a)·0 = a for finite
// texels), so the other three loads are skipped: the same value, bit for bit, with a quarter
// of the loads. With the default (false) every sample takes the general path.
override TEXTURE_SCALE_ONE: bool = false;

// Pipeline-overridable: the 4-neighbour edge measure (`EdgeNeighbours::Four`, an
// approximation offered for the time-vs-error table; the CPU reference is the 8-neighbour
// measure): the mean of |I_n − I_centre| over the 4 edge-adjacent neighbours. The corner
// loads are then dead code and are not made.
override EDGE_FOUR: bool = false;

// Pipeline-overridable, for the fused split kernel writing the final Rgba8Unorm output
// directly (`finish_output`): the pass applies the output conversion's clamp itself.
override DIRECT_OUTPUT: bool = false;

// Pipeline-overridable: the fused kernel reads the precomputed static factors (fused.wgsl `factors_at`). Set by
// `inkwash_gpu::passes::Overrides::factors`.
override FACTORS: bool = false;

// Pipeline-overridable: the colour bleeding's radius, ⌊min(max(R, 0), 24)⌋ of the run's
// parameters, computed on the host (`inkwash_gpu::passes::post::StepBindings::
// bleeding_radius`), so the bleeding's tap loops have constant bounds. Only bleeding.wgsl
// reads it.
override BLEEDING_R: i32 = 0;

// ---------------------------------------------------------------------------------------
// Scalar helpers (inkwash_math::common, inkwash_math::float)
// ---------------------------------------------------------------------------------------

// True for NaN, on the bit pattern so that no compiler can fold it away.
fn is_nan(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7fffffffu) > 0x7f800000u;
}

// `Float::min_`: b if b < a, else a (NaN b gives a).
fn min_(a: f32, b: f32) -> f32 {
    return select(a, b, b < a);
}

// `Float::max_`: b if b > a, else a (NaN b gives a).
fn max_(a: f32, b: f32) -> f32 {
    return select(a, b, b > a);
}

// The smallest normal f32, under which flush_denormal reads a value as 0.
const F32_MIN_NORMAL: f32 = 1.17549435e-38;

// `x` with a denormal read as 0 (NaN and the rest as they are): Vulkan may flush a denormal
// operand in any one operation; flushed first, no later operation has one.
fn flush_denormal(x: f32) -> f32 {
    if abs(x) < F32_MIN_NORMAL {
        return 0.0;
    }
    return x;
}

// Clamps to [0,1]; NaN becomes 0.
fn clamp01(x: f32) -> f32 {
    if is_nan(x) {
        return 0.0;
    }
    return min_(max_(x, 0.0), 1.0);
}

// clamp01 per channel.
fn clamp01_3(c: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(clamp01(c.x), clamp01(c.y), clamp01(c.z));
}

// clamp01 then flush_denormal: clamped to [0,1], NaN and denormals read as 0. Rust:
// `common::clamp01_flushed`.
fn clamp01_flushed(x: f32) -> f32 {
    return flush_denormal(clamp01(x));
}

// Clamps a free parameter to [-PARAM_LIMIT, PARAM_LIMIT]; NaN becomes `nan_value`.
fn clamp_param(x: f32, nan_value: f32) -> f32 {
    if is_nan(x) {
        return nan_value;
    }
    return min_(max_(x, -PARAM_LIMIT), PARAM_LIMIT);
}

// a + (b - a)·t (not the builtin `mix`, whose form differs).
fn lerp(a: f32, b: f32, t: f32) -> f32 {
    return a + (b - a) * t;
}

// lerp per channel.
fn lerp3(a: vec3<f32>, b: vec3<f32>, t: f32) -> vec3<f32> {
    return vec3<f32>(lerp(a.x, b.x, t), lerp(a.y, b.y, t), lerp(a.z, b.z, t));
}

// a.x·b.x + a.y·b.y + a.z·b.z, summed left to right (not the builtin `dot`).
fn dot3(a: vec3<f32>, b: vec3<f32>) -> f32 {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

// v / |v|, or `fallback` when |v|² is zero, not finite, or NaN. The explicit NaN test is
// what the Rust `len2 > 0` does implicitly; it is spelled out so no compiler can turn the
// comparison into one that is true for NaN.
fn normalize_or(v: vec3<f32>, fallback: vec3<f32>) -> vec3<f32> {
    let len2 = dot3(v, v);
    if !is_nan(len2) && len2 > 0.0 && len2 < PARAM_LIMIT {
        let len = sqrt(len2);
        return vec3<f32>(v.x / len, v.y / len, v.z / len);
    }
    return fallback;
}

// Pixel intensity (r + g + b) / 3 of the colour clamped to [0,1].
fn intensity(c: vec3<f32>) -> f32 {
    let k = clamp01_3(c);
    return (k.x + k.y + k.z) / 3.0;
}

// Eq. 3.1, one channel: clamp(C · (1 − (1 − C)·(d − 1)), 0, 1), C clamped first
// (NaN → 0), d clamped to ±PARAM_LIMIT (NaN → 1).
fn darken(c: f32, d: f32) -> f32 {
    let cc = clamp01(c);
    let dd = clamp_param(d, 1.0);
    return clamp01(cc * (1.0 - (1.0 - cc) * (dd - 1.0)));
}

// darken per channel at one density.
fn darken3(c: vec3<f32>, d: f32) -> vec3<f32> {
    return vec3<f32>(darken(c.x, d), darken(c.y, d), darken(c.z, d));
}

// Eq. 3.2: d = 1 + β·(I − 0.5); I clamped to [0,1] (NaN → 0.5), β to ±PARAM_LIMIT (NaN → 0).
fn density(i: f32, beta: f32) -> f32 {
    let ii = select(clamp01(i), 0.5, is_nan(i));
    let b = clamp_param(beta, 0.0);
    return 1.0 + b * (ii - 0.5);
}

// ---------------------------------------------------------------------------------------
// Texel addressing and manual bilinear filtering (inkwash_math::common)
// ---------------------------------------------------------------------------------------

// The centre of pixel (x, y) in texel space: (x + 0.5, y + 0.5). In a fragment shader
// this equals `@builtin(position).xy`.
fn pixel_centre(pix: vec2<u32>) -> vec2<f32> {
    return vec2<f32>(f32(pix.x) + 0.5, f32(pix.y) + 0.5);
}

// Texel-space position in a repeating texture for the output pixel centre q: q / scale.
// Precondition: `scale` was sanitised on the host.
fn texture_position(q: vec2<f32>, scale: f32) -> vec2<f32> {
    return vec2<f32>(q.x / scale, q.y / scale);
}

// Output pixels per turbulence texel at texture scale 1: the smooth turbulence is generated
// at half the paper's resolution and read magnified. Rust: `TURBULENCE_MAGNIFICATION`.
const TURBULENCE_MAGNIFICATION: f32 = 2.0;

// Texel-space position in the turbulence for the output pixel centre q: texture_position at
// scale · TURBULENCE_MAGNIFICATION (an exact product). Never a texel centre, so it is read
// with bilinear_repeat_taps. Precondition: `scale` was sanitised on the host.
fn turbulence_position(q: vec2<f32>, scale: f32) -> vec2<f32> {
    return texture_position(q, scale * TURBULENCE_MAGNIFICATION);
}

// Clamp-to-edge addressing: i clamped to [0, n − 1]. Precondition: n ≥ 1.
fn clamp_texel(i: i32, n: u32) -> u32 {
    return u32(clamp(i, 0, i32(n) - 1));
}

// Repeat addressing: i mod n in [0, n − 1] (Euclidean, `i32::rem_euclid`), exactly.
// Preconditions: 1 ≤ n ≤ 65536, |i| ≤ 2^23 + 2 (bilinear_setup keeps |p| ≤ COORD_LIMIT).
//
// Computed without integer division, which CPU rasterisers such as lavapipe cannot
// vectorise, and without `%` of negative operands (undefined in GLSL, which the GL backend
// translates to). Two reductions by a float quotient (Vulkan allows 2.5 ULP for division):
// the first leaves |r0| < 5n, the second a remainder off by at most one period, which the
// final selects fix. Replayed with perturbed quotients in the unit test
// `repeat_texel_without_division_is_exact`.
fn repeat_texel(i: i32, n: u32) -> u32 {
    let m = i32(n);
    let r0 = i - i32(floor(f32(i) / f32(m))) * m;
    let r1 = r0 - i32(floor(f32(r0) / f32(m))) * m;
    let r2 = select(r1, r1 + m, r1 < 0);
    return u32(select(r2, r2 - m, r2 >= m));
}

// Texel `(x, y)` of `t` (of size `size` = `textureDimensions(t)`, queried once by the
// caller) with clamp-to-edge addressing (`Image::load_clamped`).
fn load_clamped(t: texture_2d<f32>, size: vec2<u32>, x: i32, y: i32) -> vec4<f32> {
    return textureLoad(t, vec2<u32>(clamp_texel(x, size.x), clamp_texel(y, size.y)), 0);
}

// Texel `(x, y)` of `t` (of size `size`) with repeat addressing (`Image::load_repeat`).
fn load_repeat(t: texture_2d<f32>, size: vec2<u32>, x: i32, y: i32) -> vec4<f32> {
    return textureLoad(t, vec2<u32>(repeat_texel(x, size.x), repeat_texel(y, size.y)), 0);
}

// The integer texel floor(p) and the weights fract(p) of a bilinear sample.
struct Bilinear {
    i: vec2<i32>,
    f: vec2<f32>,
}

// `bilinear_setup`: p = q − 0.5 clamped to [lo, hi] per axis (NaN → lo), then floor and
// fraction.
fn bilinear_setup(q: vec2<f32>, lo: vec2<f32>, hi: vec2<f32>) -> Bilinear {
    var r: Bilinear;
    for (var k = 0; k < 2; k++) {
        let p0 = q[k] - 0.5;
        let p = select(min_(max_(p0, lo[k]), hi[k]), lo[k], is_nan(p0));
        let fl = floor(p);
        r.i[k] = i32(fl);
        r.f[k] = p - fl;
    }
    return r;
}

// Manual bilinear sampling of an RGB image with clamp-to-edge addressing at texel-space
// position q; p is clamped to [−1, size] first. Rust: `bilinear_clamp` over `[F; 3]`.
fn bilinear_clamp(t: texture_2d<f32>, q: vec2<f32>) -> vec3<f32> {
    let size = textureDimensions(t);
    let b = bilinear_setup(q, vec2<f32>(-1.0, -1.0), vec2<f32>(f32(size.x), f32(size.y)));
    let t00 = load_clamped(t, size, b.i.x, b.i.y).rgb;
    let t10 = load_clamped(t, size, b.i.x + 1, b.i.y).rgb;
    let t01 = load_clamped(t, size, b.i.x, b.i.y + 1).rgb;
    let t11 = load_clamped(t, size, b.i.x + 1, b.i.y + 1).rgb;
    return lerp3(lerp3(t00, t10, b.f.x), lerp3(t01, t11, b.f.x), b.f.y);
}

// Manual bilinear sampling of a grey texture (the `.r` channel) with repeat addressing at
// texel-space position q; p is clamped to ±COORD_LIMIT first. Rust: `bilinear_repeat`
// over `F`.
fn bilinear_repeat(t: texture_2d<f32>, q: vec2<f32>) -> f32 {
    if TEXTURE_SCALE_ONE {
        let size = textureDimensions(t);
        let b = bilinear_setup(q, vec2<f32>(-COORD_LIMIT, -COORD_LIMIT), vec2<f32>(COORD_LIMIT, COORD_LIMIT));
        return load_repeat(t, size, b.i.x, b.i.y).r;
    }
    return bilinear_repeat_taps(t, q);
}

// bilinear_repeat's four taps, at any position: also where TEXTURE_SCALE_ONE holds but the
// position is not a texel centre (the dry brush's flying white reads the grain rotated).
fn bilinear_repeat_taps(t: texture_2d<f32>, q: vec2<f32>) -> f32 {
    let size = textureDimensions(t);
    let b = bilinear_setup(q, vec2<f32>(-COORD_LIMIT, -COORD_LIMIT), vec2<f32>(COORD_LIMIT, COORD_LIMIT));
    let t00 = load_repeat(t, size, b.i.x, b.i.y).r;
    let t10 = load_repeat(t, size, b.i.x + 1, b.i.y).r;
    let t01 = load_repeat(t, size, b.i.x, b.i.y + 1).r;
    let t11 = load_repeat(t, size, b.i.x + 1, b.i.y + 1).r;
    return lerp(lerp(t00, t10, b.f.x), lerp(t01, t11, b.f.x), b.f.y);
}

// bilinear_repeat of an RGB texture (the normal map). Rust: `bilinear_repeat` over `[F; 3]`.
fn bilinear_repeat3(t: texture_2d<f32>, q: vec2<f32>) -> vec3<f32> {
    let size = textureDimensions(t);
    let b = bilinear_setup(q, vec2<f32>(-COORD_LIMIT, -COORD_LIMIT), vec2<f32>(COORD_LIMIT, COORD_LIMIT));
    if TEXTURE_SCALE_ONE {
        return load_repeat(t, size, b.i.x, b.i.y).rgb;
    }
    let t00 = load_repeat(t, size, b.i.x, b.i.y).rgb;
    let t10 = load_repeat(t, size, b.i.x + 1, b.i.y).rgb;
    let t01 = load_repeat(t, size, b.i.x, b.i.y + 1).rgb;
    let t11 = load_repeat(t, size, b.i.x + 1, b.i.y + 1).rgb;
    return lerp3(lerp3(t00, t10, b.f.x), lerp3(t01, t11, b.f.x), b.f.y);
}

// True when all three channels are exactly 1.0: blank paper.
fn is_white(c: vec3<f32>) -> bool {
    return c.x == 1.0 && c.y == 1.0 && c.z == 1.0;
}

// ---------------------------------------------------------------------------------------
// The f32 carrier of the split fused kernel's intensities (wobble.wgsl writes them,
// fused.wgsl reads them)
// ---------------------------------------------------------------------------------------

// An f32 carried exactly by an Rgba8Unorm texel: its four bytes, little-endian, each
// written as (byte + 0.25) / 255 so that a float→unorm conversion rounding to nearest or
// toward zero stores the byte itself. CPU rasterisers load Rgba8Unorm far faster than any
// float format, so the split fused kernel keeps the wobbled intensities this way.
fn encode_f32_unorm8(x: f32) -> vec4<f32> {
    let u = bitcast<u32>(x);
    let b = vec4<u32>(u & 255u, (u >> 8u) & 255u, (u >> 16u) & 255u, u >> 24u);
    return (vec4<f32>(b) + 0.25) / 255.0;
}

// The f32 of `encode_f32_unorm8`, from the loaded texel (byte / 255 per channel).
fn decode_f32_unorm8(t: vec4<f32>) -> f32 {
    let b = vec4<u32>(round(t * 255.0));
    return bitcast<f32>(b.x | (b.y << 8u) | (b.z << 16u) | (b.w << 24u));
}

// ---------------------------------------------------------------------------------------
// The full-screen triangle every post pass draws (clipped to the painted region by the
// scissor rect).
// ---------------------------------------------------------------------------------------

@vertex
fn vs_fullscreen(@builtin(vertex_index) vertex: u32) -> @builtin(position) vec4<f32> {
    // (-1,-1), (3,-1), (-1,3): one triangle covering the whole viewport.
    let x = f32(i32(vertex & 1u) * 4 - 1);
    let y = f32(i32(vertex >> 1u) * 4 - 1);
    return vec4<f32>(x, y, 0.0, 1.0);
}

// The pixel a fragment shades: floor of `@builtin(position).xy` (whose value is exactly
// the pixel centre).
fn fragment_pixel(position: vec4<f32>) -> vec2<u32> {
    return vec2<u32>(u32(position.x), u32(position.y));
}
