// gaps_overlaps.wgsl: where two washes meet, leave a line of paper between them (K < 0:
// the darker wash stops short of a lighter one) or glaze the darker over the lighter
// (K > 0: C · min of the darker neighbours), within the disk of radius ⌊min(|K|, 8)⌋ px, on
// the geometry colour after the abstraction. Every decision is exact in f32.
// Mirror of `inkwash_math::gaps_overlaps` (the definitions and why: see there).
// Outside the fused kernel: bindings by the convention of `inkwash_gpu::passes::post`.

//#include common.wgsl

@group(0) @binding(0) var<uniform> params: PostUniforms;
// The abstraction's output (the geometry colour, or the stylize input, when skipped).
@group(0) @binding(1) var input: texture_2d<f32>;

// The largest radius the pass reads, in px (a 17 × 17 loop at most).
const GAPS_OVERLAPS_MAX_RADIUS: f32 = 8.0;
// How far apart two colours must be, in their largest channel difference, to be two washes.
const GAPS_OVERLAPS_THRESHOLD: f32 = 0.1;

// A colour with its denormal channels read as 0 (Vulkan may flush a denormal operand in any
// one operation; flushed first, no comparison or product has one).
fn flush_wash(c: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(flush_denormal(c.x), flush_denormal(c.y), flush_denormal(c.z));
}

// The radius of the disk the pass reads, ⌊min(|K|, 8)⌋ px.
fn gaps_overlaps_radius(k: f32) -> i32 {
    return i32(floor(min_(max_(0.0, abs(k)), GAPS_OVERLAPS_MAX_RADIUS)));
}

// The value of a colour, max(r, g, b) (NaN channels skipped as `max_` skips them).
fn wash_value(c: vec3<f32>) -> f32 {
    return max_(max_(c.x, c.y), c.z);
}

// True when `a` and `b` are two washes: their largest channel difference exceeds the threshold.
fn is_seam(a: vec3<f32>, b: vec3<f32>) -> bool {
    let d = max_(max_(abs(a.x - b.x), abs(a.y - b.y)), abs(a.z - b.z));
    return d > GAPS_OVERLAPS_THRESHOLD;
}

// One output pixel at `pix`, reading the disk around it with clamp-to-edge.
fn gaps_overlaps_pixel(input: texture_2d<f32>, pix: vec2<u32>, p: PostUniforms) -> vec3<f32> {
    let original = textureLoad(input, pix, 0).rgb;
    if is_white(original) {
        return original;
    }
    let c = flush_wash(original);
    let size = textureDimensions(input);
    let k = p.gaps_overlaps;
    let r = gaps_overlaps_radius(k);
    let v = wash_value(c);
    let gaps = k < 0.0;
    var found = false;
    var darkest = vec3<f32>(1.0);
    for (var dy = -r; dy <= r; dy++) {
        for (var dx = -r; dx <= r; dx++) {
            if dx * dx + dy * dy > r * r {
                continue;
            }
            let q = flush_wash(load_clamped(input, size, i32(pix.x) + dx, i32(pix.y) + dy).rgb);
            if is_white(q) || !is_seam(c, q) {
                continue;
            }
            let vq = wash_value(q);
            if gaps {
                if vq > v {
                    found = true;
                }
            } else if vq < v {
                found = true;
                darkest = vec3<f32>(min_(darkest.x, q.x), min_(darkest.y, q.y), min_(darkest.z, q.z));
            }
        }
    }
    if !found {
        return original;
    }
    if gaps {
        return vec3<f32>(1.0);
    }
    return vec3<f32>(c.x * darkest.x, c.y * darkest.y, c.z * darkest.z);
}

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let pix = fragment_pixel(position);
    return vec4<f32>(gaps_overlaps_pixel(input, pix, params), 1.0);
}
