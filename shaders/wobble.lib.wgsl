// wobble.lib.wgsl: the wobble functions (uv + paper·D).
// The twin of `inkwash_math::wobble`: the same names, operation order and constants.
// Included by `wobble.wgsl` and by the fused kernels (`fused.lib.wgsl`).

//#include common.wgsl

// ---------------------------------------------------------------------------------------
// Wobble (inkwash_math::wobble). Entry point: wobble.wgsl.
// ---------------------------------------------------------------------------------------

// The wobble displacement in uv units: paper·D, or (paper − 0.5)·D when centred.
fn wobble_offset(paper: f32, d: f32, centred: bool) -> f32 {
    let g0 = clamp01(paper);
    let g = select(g0, g0 - 0.5, centred);
    return g * clamp_param(d, 0.0);
}

// The wobble offset at `pix`, the pass's static factor: the paper grain at q / texture_scale
// through wobble_offset (precomputed for the fused kernel: `static_factors`).
fn wobble_factor(paper: texture_2d<f32>, pix: vec2<u32>, p: PostUniforms) -> f32 {
    let q = pixel_centre(pix);
    let g = bilinear_repeat(paper, texture_position(q, p.texture_scale));
    return wobble_offset(g, p.wobble, p.wobble_centred != 0u);
}

// The wobbled colour at `pix` for the offset `o`: sampled with clamp-to-edge at q + o·size.
fn wobble_by(input: texture_2d<f32>, o: f32, pix: vec2<u32>) -> vec3<f32> {
    let q = pixel_centre(pix);
    let dims = textureDimensions(input);
    let size = vec2<f32>(f32(dims.x), f32(dims.y));
    return bilinear_clamp(input, vec2<f32>(q.x + o * size.x, q.y + o * size.y));
}

// One output pixel of the wobble pass: wobble_by at the wobble_factor.
fn wobble_pixel(input: texture_2d<f32>, paper: texture_2d<f32>, pix: vec2<u32>, p: PostUniforms) -> vec3<f32> {
    return wobble_by(input, wobble_factor(paper, pix, p), pix);
}

// The first pass of the split fused kernel writes the wobbled colour (into an rgba32float
// image, exact f32) and its intensity, carried exactly in an Rgba8Unorm target
// (`encode_f32_unorm8`), so the second pass loads each neighbour's intensity cheaply
// instead of loading its colour and recomputing it.
struct WobbleWithIntensity {
    @location(0) color: vec4<f32>,
    @location(1) intensity: vec4<f32>,
}

// The split kernel's first-pass outputs for the wobbled colour `w`.
fn with_intensity(w: vec3<f32>) -> WobbleWithIntensity {
    var out: WobbleWithIntensity;
    out.color = vec4<f32>(w, 1.0);
    out.intensity = encode_f32_unorm8(intensity(w));
    return out;
}
