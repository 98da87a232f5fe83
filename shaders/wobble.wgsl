// wobble.wgsl: paper wobble, the colour image resampled at uv + paper(uv)·D.
// Mirror of `inkwash_math::wobble::wobble_pixel`; the math (`wobble_offset`,
// `wobble_pixel`) lives in wobble.lib.wgsl so the fused pass shares it.
// Rust side: `inkwash_gpu::passes::wobble`.

//#include wobble.lib.wgsl

@group(0) @binding(0) var<uniform> params: PostUniforms;
// The geometry pass's colour image (or the stylize input).
@group(0) @binding(1) var input: texture_2d<f32>;
// The grey paper grain (Rgba8Unorm, the grey in every colour channel), repeat addressing.
@group(0) @binding(2) var paper_tex: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let pix = fragment_pixel(position);
    return vec4<f32>(wobble_pixel(input, paper_tex, pix, params), 1.0);
}

// The first pass of the split fused kernel (`with_intensity`), where the static factors are
// not precomputed (fused.wgsl's `fs_wobble_by_factors` reads them).
@fragment
fn fs_with_intensity(@builtin(position) position: vec4<f32>) -> WobbleWithIntensity {
    return with_intensity(wobble_pixel(input, paper_tex, fragment_pixel(position), params));
}
