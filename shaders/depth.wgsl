// depth.wgsl: the geometry pass's depth buffer copied into an r32float image, the `depth_tex`
// that the post passes binding `depth` read (the colour bleeding). A depth texture can be
// neither uploaded nor read with the passes' unfilterable-float binding, so the frame graph
// makes this copy once per geometry (and prop uploads the r32float image directly). Readers
// take the depth as r + g, which is r here (an r32float image reads g as 0). Devices that
// cannot render to r32float (GL) skip this copy: the geometry pass's `fs_depth_split` draw
// writes the depth split over an rgba16float image instead.
// Rust side: `inkwash_gpu::passes::copy` (`DEPTH_LAYOUT`, `encode_depth`).

//#include common.wgsl

@group(0) @binding(0) var depth: texture_depth_2d;

@fragment
fn fs_depth(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    return vec4<f32>(textureLoad(depth, fragment_pixel(position), 0), 0.0, 0.0, 1.0);
}
