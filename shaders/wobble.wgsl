// wobble.wgsl: paper wobble, the colour image resampled at uv + paper(uv)·D.
// Mirror of `inkwash_math::wobble::wobble_pixel`; the math (`wobble_offset`, `wobble_uv`,
// `wobble_pixel`) lives in common.wgsl so the fused pass shares it.
// Rust side: `inkwash_gpu::passes::wobble`.

//#include common.wgsl

@group(0) @binding(0) var<uniform> params: PostUniforms;
// The geometry pass's colour image (or the stylize input).
@group(0) @binding(1) var input: texture_2d<f32>;
// The grey paper grain (R8Unorm), repeat addressing.
@group(0) @binding(2) var paper_tex: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let pix = fragment_pixel(position);
    return vec4<f32>(wobble_pixel(input, paper_tex, pix, params), 1.0);
}
