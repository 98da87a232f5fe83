// abstraction.wgsl: the morphological smoothing of the geometry colour, an opening then a
// closing with the disk of radius r = ⌊min(max(K, 0), 8)⌋, per channel:
// C' = erode(dilate(dilate(erode(C)))), erode the disk's minimum and dilate its maximum. The
// pass is four draws (the registry's `steps`): fs_erode, fs_dilate, fs_dilate, fs_erode, each
// over the previous draw's output.
// Mirror of `inkwash_math::abstraction` (the definitions and why: see there).
// Outside the fused kernel: bindings by the convention of `inkwash_gpu::passes::post`.

//#include common.wgsl

@group(0) @binding(0) var<uniform> params: PostUniforms;
// The previous draw's output (the first draw: the geometry colour, or the stylize input).
@group(0) @binding(1) var input: texture_2d<f32>;

// The largest radius the pass reads, in px (a 17 × 17 loop at most).
const ABSTRACTION_MAX_RADIUS: f32 = 8.0;

// The radius of the disk, ⌊min(max(K, 0), 8)⌋ px.
fn abstraction_radius(k: f32) -> i32 {
    return i32(floor(min_(max_(0.0, k), ABSTRACTION_MAX_RADIUS)));
}

// A colour as the steps read it, each channel clamped to [0,1], NaN and denormals read as 0
// (no minimum or maximum then has an operand a GPU may flush).
fn abstraction_of(c: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(clamp01_flushed(c.x), clamp01_flushed(c.y), clamp01_flushed(c.z));
}

// One output pixel of one step: per channel the maximum (`dilate`) or the minimum of the
// disk of radius `r` around `pix`, clamp-to-edge reads, the pixel itself first.
fn disk_pixel(input: texture_2d<f32>, pix: vec2<u32>, r: i32, dilate: bool) -> vec3<f32> {
    let size = textureDimensions(input);
    var m = abstraction_of(textureLoad(input, pix, 0).rgb);
    for (var dy = -r; dy <= r; dy++) {
        for (var dx = -r; dx <= r; dx++) {
            if dx * dx + dy * dy > r * r {
                continue;
            }
            let c = abstraction_of(load_clamped(input, size, i32(pix.x) + dx, i32(pix.y) + dy).rgb);
            if dilate {
                m = vec3<f32>(max_(m.x, c.x), max_(m.y, c.y), max_(m.z, c.z));
            } else {
                m = vec3<f32>(min_(m.x, c.x), min_(m.y, c.y), min_(m.z, c.z));
            }
        }
    }
    return m;
}

@fragment
fn fs_erode(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let pix = fragment_pixel(position);
    return vec4<f32>(disk_pixel(input, pix, abstraction_radius(params.abstraction), false), 1.0);
}

@fragment
fn fs_dilate(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let pix = fragment_pixel(position);
    return vec4<f32>(disk_pixel(input, pix, abstraction_radius(params.abstraction), true), 1.0);
}
