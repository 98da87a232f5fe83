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

// One output pixel of the wobble pass: the paper grain at q / texture_scale gives the
// offset, and the colour is sampled with clamp-to-edge at q + offset·size.
fn wobble_pixel(input: texture_2d<f32>, paper: texture_2d<f32>, pix: vec2<u32>, p: PostUniforms) -> vec3<f32> {
    let q = pixel_centre(pix);
    let g = bilinear_repeat(paper, texture_position(q, p.texture_scale));
    let o = wobble_offset(g, p.wobble, p.wobble_centred != 0u);
    let dims = textureDimensions(input);
    let size = vec2<f32>(f32(dims.x), f32(dims.y));
    return bilinear_clamp(input, vec2<f32>(q.x + o * size.x, q.y + o * size.y));
}
