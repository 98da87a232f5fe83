// pigment.wgsl: turbulence flow then pigment dispersion, each eq. 3.1 at the density of
// eq. 3.2 from a grey texture; pixels whose WOBBLED colour is pure white are left alone.
// Mirror of `inkwash_math::pigment::pigment_pixel` (math in common.wgsl).
// Rust side: `inkwash_gpu::passes::pigment`.

//#include common.wgsl

@group(0) @binding(0) var<uniform> params: PostUniforms;
// The edge pass's output.
@group(0) @binding(1) var input: texture_2d<f32>;
// The wobble pass's output (for the pure-white test).
@group(0) @binding(2) var wobbled: texture_2d<f32>;
// Grey Perlin turbulence (Rgba8Unorm, the grey in every colour channel), repeat addressing.
@group(0) @binding(3) var turbulence_tex: texture_2d<f32>;
// Grey paper grain (Rgba8Unorm, the grey in every colour channel), repeat addressing.
@group(0) @binding(4) var paper_tex: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let pix = fragment_pixel(position);
    let c = textureLoad(input, pix, 0).rgb;
    let w = textureLoad(wobbled, pix, 0).rgb;
    return vec4<f32>(pigment_pixel(c, w, turbulence_tex, paper_tex, pix, params), 1.0);
}
