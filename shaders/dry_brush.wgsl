// dry_brush.wgsl: a dry brush skips the paper's valleys, so the paper shows through where
// the grain h is low: k = saturate((B − h)·15), C' = C·(1 − k) + k, on the colour before the
// wobble (after the granulation).
// Mirror of `inkwash_math::dry_brush` (why C·(1 − k) + k: see there).
// Outside the fused kernel: bindings by the convention of `inkwash_gpu::passes::post`.

//#include common.wgsl

@group(0) @binding(0) var<uniform> params: PostUniforms;
// The granulation pass's output (the geometry colour, or the stylize input, when skipped).
@group(0) @binding(1) var input: texture_2d<f32>;
// The grey paper grain (Rgba8Unorm, the grey in every colour channel), repeat addressing.
@group(0) @binding(2) var paper_tex: texture_2d<f32>;

// How sharply the paper shows through past the threshold (MNPR's constant).
const DRY_BRUSH_SHARPNESS: f32 = 15.0;

// The share of paper showing where the grain is `h` and the dry-brush amount `b`.
fn dry_brush_share(h: f32, b: f32) -> f32 {
    return clamp01((b - h) * DRY_BRUSH_SHARPNESS);
}

// One output pixel: `c` towards paper white by the share of paper showing.
fn dry_brush_pixel(c: vec3<f32>, paper: texture_2d<f32>, pix: vec2<u32>, p: PostUniforms) -> vec3<f32> {
    let t = texture_position(pixel_centre(pix), p.texture_scale);
    let h = bilinear_repeat(paper, t);
    let k = dry_brush_share(h, p.dry_brush);
    let keep = 1.0 - k;
    return vec3<f32>(c.x * keep + k, c.y * keep + k, c.z * keep + k);
}

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let pix = fragment_pixel(position);
    return vec4<f32>(dry_brush_pixel(textureLoad(input, pix, 0).rgb, paper_tex, pix, params), 1.0);
}
