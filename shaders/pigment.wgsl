// pigment.wgsl: turbulence flow then pigment dispersion, each eq. 3.1 at the density of
// eq. 3.2 from a grey texture; pixels whose WOBBLED colour is pure white are left alone.
// Mirror of `inkwash_math::pigment::pigment_pixel` (math in pigment.lib.wgsl); the object-space
// form (`fs_object`, `--pigment-space object`) mirrors `pigment_object_pixel`, with its
// solid noise defined below (used by this pass only; the fused variants fall back to the
// multipass chain in object space).
// Rust side: `inkwash_gpu::passes::pigment`.

//#include pigment.lib.wgsl

@group(0) @binding(0) var<uniform> params: PostUniforms;
// The edge pass's output.
@group(0) @binding(1) var input: texture_2d<f32>;
// The wobble pass's output (for the pure-white test).
@group(0) @binding(2) var wobble_out: texture_2d<f32>;
// Grey Perlin turbulence (Rgba8Unorm, the grey in every colour channel), repeat addressing.
@group(0) @binding(3) var turbulence_tex: texture_2d<f32>;
// Grey paper grain (Rgba8Unorm, the grey in every colour channel), repeat addressing.
@group(0) @binding(4) var paper_tex: texture_2d<f32>;

// The geometry pass's object-space position (xyz; w = coverage), Rgba32Float. Read by
// `fs_object` only (a 1×1 placeholder is bound for `fs_main`).
@group(0) @binding(5) var object_tex: texture_2d<f32>;

// The object-space noise frame: exactly `inkwash_math::pigment::ObjectFrame::<f32>`.
// Rust side: `inkwash_gpu::passes::pigment::ObjectUniforms` (32 bytes).
struct ObjectUniforms {
    origin: vec3<f32>,
    scale: f32,
    turbulence_seed: u32,
    dispersion_seed: u32,
    pad0: u32,
    pad1: u32,
}
@group(0) @binding(6) var<uniform> object_frame: ObjectUniforms;

// Octaves (1 / cell in texels, weight) of the solid noises. Rust: `TURBULENCE_OCTAVES`,
// `DISPERSION_OCTAVES`, `NOISE_GAIN` in `inkwash_math::pigment`.
const TURBULENCE_OCTAVES = array<vec2<f32>, 3>(vec2<f32>(0.03125, 0.5), vec2<f32>(0.0625, 0.3), vec2<f32>(0.125, 0.2));
const DISPERSION_OCTAVES = array<vec2<f32>, 2>(vec2<f32>(0.125, 0.6), vec2<f32>(0.25, 0.4));
const NOISE_GAIN: f32 = 2.0;

// A 32-bit hash of lattice point i under seed (wrapping u32 arithmetic). Rust: `hash3`.
fn hash3(i: vec3<i32>, seed: u32) -> u32 {
    var h = (bitcast<u32>(i.x) * 0x8da6b343u) ^ (bitcast<u32>(i.y) * 0xd8163841u) ^ (bitcast<u32>(i.z) * 0xcb1ab31fu) ^ seed;
    h = (h ^ (h >> 16u)) * 0x7feb352du;
    h = (h ^ (h >> 15u)) * 0x846ca68bu;
    return h ^ (h >> 16u);
}

// The top 24 bits of the hash times 2^-24, in [0, 1). Rust: `lattice_value`.
fn lattice_value(i: vec3<i32>, seed: u32) -> f32 {
    return f32(hash3(i, seed) >> 8u) * (1.0 / 16777216.0);
}

// Smoothstep fade t·t·(3 − 2t). Rust: `fade`.
fn fade(t: f32) -> f32 {
    return t * t * (3.0 - 2.0 * t);
}

// Trilinear value noise with faded weights; each coordinate clamped to ±COORD_LIMIT
// (NaN → 0). Rust: `value_noise3`.
fn value_noise3(p: vec3<f32>, seed: u32) -> f32 {
    var i: vec3<i32>;
    var f: vec3<f32>;
    for (var k = 0; k < 3; k++) {
        let q = select(min_(max_(p[k], -COORD_LIMIT), COORD_LIMIT), 0.0, is_nan(p[k]));
        let fl = floor(q);
        i[k] = i32(fl);
        f[k] = fade(q - fl);
    }
    let x00 = lerp(lattice_value(i + vec3<i32>(0, 0, 0), seed), lattice_value(i + vec3<i32>(1, 0, 0), seed), f.x);
    let x10 = lerp(lattice_value(i + vec3<i32>(0, 1, 0), seed), lattice_value(i + vec3<i32>(1, 1, 0), seed), f.x);
    let x01 = lerp(lattice_value(i + vec3<i32>(0, 0, 1), seed), lattice_value(i + vec3<i32>(1, 0, 1), seed), f.x);
    let x11 = lerp(lattice_value(i + vec3<i32>(0, 1, 1), seed), lattice_value(i + vec3<i32>(1, 1, 1), seed), f.x);
    let y0 = lerp(x00, x10, f.y);
    let y1 = lerp(x01, x11, f.y);
    return lerp(y0, y1, f.z);
}

// Rust: `object_noise` over TURBULENCE_OCTAVES (octave k uses seed + k).
fn turbulence_noise(t: vec3<f32>, seed: u32) -> f32 {
    var sum = 0.0;
    for (var k = 0; k < 3; k++) {
        let o = TURBULENCE_OCTAVES[k];
        let n = value_noise3(vec3<f32>(t.x * o.x, t.y * o.x, t.z * o.x), seed + u32(k));
        sum = sum + o.y * (n - 0.5);
    }
    return clamp01(0.5 + NOISE_GAIN * sum);
}

// Rust: `object_noise` over DISPERSION_OCTAVES (octave k uses seed + k).
fn dispersion_noise(t: vec3<f32>, seed: u32) -> f32 {
    var sum = 0.0;
    for (var k = 0; k < 2; k++) {
        let o = DISPERSION_OCTAVES[k];
        let n = value_noise3(vec3<f32>(t.x * o.x, t.y * o.x, t.z * o.x), seed + u32(k));
        sum = sum + o.y * (n - 0.5);
    }
    return clamp01(0.5 + NOISE_GAIN * sum);
}

// (p − origin) · scale: the noise texel position of an object-space point.
// Rust: `object_texel_position`.
fn object_texel_position(p: vec3<f32>, o: ObjectUniforms) -> vec3<f32> {
    return vec3<f32>((p.x - o.origin.x) * o.scale, (p.y - o.origin.y) * o.scale, (p.z - o.origin.z) * o.scale);
}

// The object-space pigment pixel: the greys from the solid noise at the object position
// (0.5, no darkening, where the geometry did not cover the pixel). Rust:
// `pigment_object_pixel`.
fn pigment_object_pixel(c: vec3<f32>, wobbled: vec3<f32>, object: vec4<f32>, p: PostUniforms, o: ObjectUniforms) -> vec3<f32> {
    if is_white(wobbled) {
        return c;
    }
    var turb = 0.5;
    var grain = 0.5;
    if object.w != 0.0 {
        let t = object_texel_position(object.xyz, o);
        turb = turbulence_noise(t, o.turbulence_seed);
        grain = dispersion_noise(t, o.dispersion_seed);
    }
    let c1 = darken3(c, density(turb, p.turbulence_beta));
    return darken3(c1, density(grain, p.dispersion_beta));
}

// `--pigment-space object`.
@fragment
fn fs_object(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let pix = fragment_pixel(position);
    let c = textureLoad(input, pix, 0).rgb;
    let w = textureLoad(wobble_out, pix, 0).rgb;
    let object = textureLoad(object_tex, pix, 0);
    return vec4<f32>(pigment_object_pixel(c, w, object, params, object_frame), 1.0);
}

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let pix = fragment_pixel(position);
    let c = textureLoad(input, pix, 0).rgb;
    let w = textureLoad(wobble_out, pix, 0).rgb;
    return vec4<f32>(pigment_pixel(c, w, turbulence_tex, paper_tex, pix, params), 1.0);
}
