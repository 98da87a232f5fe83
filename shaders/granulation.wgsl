// granulation.wgsl: pigment settling in the paper's valleys, eq. 3.1 at the granulation
// density d = 1 + G·(1 − h)·I (h the paper grain, I the colour's intensity), on painted
// (not pure-white) pixels of the geometry colour, before the wobble.
// Mirror of `inkwash_math::granulation` (why eq. 3.1 and not MNPR's power: see there).
// Outside the fused kernel: bindings by the convention of `inkwash_gpu::passes::post`.

//#include common.wgsl

@group(0) @binding(0) var<uniform> params: PostUniforms;
// The geometry pass's colour image (or the stylize input).
@group(0) @binding(1) var input: texture_2d<f32>;
// The grey paper grain (Rgba8Unorm, the grey in every colour channel), repeat addressing.
@group(0) @binding(2) var paper_tex: texture_2d<f32>;

// The granulation density of a pixel whose paper grain is `h` and intensity `i`.
fn granulation_density(h: f32, i: f32, g: f32) -> f32 {
    return 1.0 + g * (1.0 - h) * i;
}

// One output pixel: `c` darkened at the granulation density; pure white left alone.
fn granulation_pixel(c: vec3<f32>, paper: texture_2d<f32>, pix: vec2<u32>, p: PostUniforms) -> vec3<f32> {
    if is_white(c) {
        return c;
    }
    let t = texture_position(pixel_centre(pix), p.texture_scale);
    let h = bilinear_repeat(paper, t);
    return darken3(c, granulation_density(h, intensity(c), p.granulation));
}

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let pix = fragment_pixel(position);
    return vec4<f32>(granulation_pixel(textureLoad(input, pix, 0).rgb, paper_tex, pix, params), 1.0);
}
