// paper.wgsl: paper normal-map lighting, the colour multiplied by
// 1 − s + s·max(dot(L, N), 0) with N from the paper normal map, then by the paper colour.
// Mirror of `inkwash_math::paper::paper_pixel` (math in paper.lib.wgsl).
// Rust side: `inkwash_gpu::passes::paper`.

//#include paper.lib.wgsl

@group(0) @binding(0) var<uniform> params: PostUniforms;
// The pigment pass's output.
@group(0) @binding(1) var input: texture_2d<f32>;
// The paper normal map (Rgba8Unorm, rgb in [0,1]), repeat addressing.
@group(0) @binding(2) var normals_tex: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let pix = fragment_pixel(position);
    let c = textureLoad(input, pix, 0).rgb;
    return vec4<f32>(paper_pixel(c, normals_tex, pix, params), 1.0);
}
