// copy.wgsl: plain full-screen textureLoad copies.
//
// - `fs_copy`: the texel unchanged. Run at the frame's size and intermediate format, it is
//   the copy floor that the performance work is judged against (`copy_floor_median_ms`).
// - `fs_output`: the final conversion of the last pass's float image to the Rgba8Unorm
//   output, clamped to [0,1] per channel as `inkwash_math::reference::post_process` does
//   (the unorm conversion then rounds to nearest, as `reference::to_unorm8`).
// Rust side: `inkwash_gpu::passes::copy`.

//#include common.wgsl

@group(0) @binding(0) var input: texture_2d<f32>;

@fragment
fn fs_copy(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    return textureLoad(input, fragment_pixel(position), 0);
}

@fragment
fn fs_output(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let c = textureLoad(input, fragment_pixel(position), 0).rgb;
    return vec4<f32>(clamp01_3(c), 1.0);
}
