// edge.wgsl: edge darkening of the wobbled image, eq. 3.1 at the edge density where the
// mean absolute intensity difference to the 8 neighbours exceeds the threshold.
// Mirror of `inkwash_math::edge::edge_pixel`; the math (`edge_measure`, `edge_darken`,
// `edge_pixel`) lives in edge.lib.wgsl so the fused pass shares it.
// Rust side: `inkwash_gpu::passes::edge`.

//#include edge.lib.wgsl

@group(0) @binding(0) var<uniform> params: PostUniforms;
// The wobble pass's output.
@group(0) @binding(1) var input: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let pix = fragment_pixel(position);
    return vec4<f32>(edge_pixel(input, pix, params), 1.0);
}
