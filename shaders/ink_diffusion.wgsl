// ink_diffusion.wgsl: ink spreading from the strokes into the paper. Each pixel takes the
// darker, per channel, of its colour and the average ink of the disk of radius ⌊R_c⌋ around
// it, weighted by saturate(1 − d²/a²), where the reach a = (R_c + 1)·(0.25 + 0.75·t·h)
// follows the turbulence t and the paper grain h at the pixel, R_c = min(max(R, 0), 8).
// Mirror of `inkwash_math::ink_diffusion` (the definitions and why: see there).
// Outside the fused kernel: bindings by the convention of `inkwash_gpu::passes::post`.

//#include common.wgsl

@group(0) @binding(0) var<uniform> params: PostUniforms;
// The gaps and overlaps pass's output (the geometry colour, or the stylize input).
@group(0) @binding(1) var input: texture_2d<f32>;
// The grey paper grain (Rgba8Unorm, the grey in every colour channel), repeat addressing.
@group(0) @binding(2) var paper_tex: texture_2d<f32>;
// The grey turbulence (Rgba8Unorm), repeat addressing.
@group(0) @binding(3) var turbulence_tex: texture_2d<f32>;

// The largest amount the pass reads, in px (a 17 × 17 loop at most).
const INK_DIFFUSION_MAX_RADIUS: f32 = 8.0;
// The share of the reach that the least absorbent paper keeps.
const INK_ABSORBENCY_MIN: f32 = 0.25;

// The amount R clamped to [0, 8] px.
fn ink_diffusion_amount(r: f32) -> f32 {
    return min_(max_(0.0, r), INK_DIFFUSION_MAX_RADIUS);
}

// The radius of the disk the pass reads, ⌊min(max(R, 0), 8)⌋ px.
fn ink_diffusion_radius(r: f32) -> i32 {
    return i32(floor(ink_diffusion_amount(r)));
}

// The reach at a pixel whose turbulence is `t` and paper grain `h`.
fn ink_reach(amount: f32, t: f32, h: f32) -> f32 {
    let m = INK_ABSORBENCY_MIN;
    return (amount + 1.0) * (m + (1.0 - m) * t * h);
}

// A neighbour's ink: each channel clamped to [0,1], NaN read as 1 (no ink).
fn ink_channel(x: f32) -> f32 {
    if is_nan(x) {
        return 1.0;
    }
    return clamp01(x);
}

fn ink_of(c: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(ink_channel(c.x), ink_channel(c.y), ink_channel(c.z));
}

// The kernel's weight at `d2` px² under the reach `a`.
fn ink_weight(d2: f32, a: f32) -> f32 {
    return clamp01(1.0 - d2 / (a * a));
}

// One output pixel at `pix`: the darker of its colour and the weighted average ink of the disk.
fn ink_diffusion_pixel(input: texture_2d<f32>, paper: texture_2d<f32>, turbulence: texture_2d<f32>, pix: vec2<u32>, p: PostUniforms) -> vec3<f32> {
    let c = textureLoad(input, pix, 0).rgb;
    let size = textureDimensions(input);
    let amount = ink_diffusion_amount(p.ink_diffusion);
    let r = ink_diffusion_radius(p.ink_diffusion);
    if r == 0 {
        return c;
    }
    let q = pixel_centre(pix);
    let u = turbulence_position(q, p.texture_scale);
    let t = texture_position(q, p.texture_scale);
    let a = ink_reach(amount, bilinear_repeat_taps(turbulence, u), bilinear_repeat(paper, t));
    var density = vec3<f32>(0.0);
    var weight = 0.0;
    for (var dy = -r; dy <= r; dy++) {
        for (var dx = -r; dx <= r; dx++) {
            let d2 = dx * dx + dy * dy;
            if d2 > r * r {
                continue;
            }
            let w = ink_weight(f32(d2), a);
            let ink = ink_of(load_clamped(input, size, i32(pix.x) + dx, i32(pix.y) + dy).rgb);
            density = vec3<f32>(
                density.x + w * (1.0 - ink.x),
                density.y + w * (1.0 - ink.y),
                density.z + w * (1.0 - ink.z),
            );
            weight = weight + w;
        }
    }
    let spread = vec3<f32>(1.0 - density.x / weight, 1.0 - density.y / weight, 1.0 - density.z / weight);
    return vec3<f32>(min_(c.x, spread.x), min_(c.y, spread.y), min_(c.z, spread.z));
}

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let pix = fragment_pixel(position);
    return vec4<f32>(ink_diffusion_pixel(input, paper_tex, turbulence_tex, pix, params), 1.0);
}
