// bleeding.wgsl: colour bleeding, wet washes running into each other and onto the paper, a
// depth-aware separable blur of radius R = ⌊min(max(R, 0), 24)⌋ with the integer weights
// ((R + 1)² − a²)²: a tap bleeds into a pixel when max(k_s, k_q)·R ≥ |a| and, by depth, the
// nearer paint runs onto what is behind it (never the other way) or, on one surface, the
// pixel is wet (k_s > 0). Two draws (the registry's `steps`): fs_horizontal, with the control
// k taken from the depth (1 where covered), writing the blurred colour and control; then
// fs_vertical, with the horizontal's blurred control, blending the result into the pass's
// input: C' = lerp(C, B, saturate(5·α)). The radius is the pipeline constant BLEEDING_R
// (common.wgsl), computed on the host by the mirror's own `bleeding_radius` (at most 24, so
// the weights and their sum stay exact in f32): the tap loops have constant bounds.
// Mirror of `inkwash_math::bleeding` (the definitions and why: see there).
// Outside the fused kernel: bindings by the convention of `inkwash_gpu::passes::post`.

//#include common.wgsl

@group(0) @binding(0) var<uniform> params: PostUniforms;
// The previous draw's output (the first draw: the abstraction's output, the geometry colour
// or the stylize input).
@group(0) @binding(1) var input: texture_2d<f32>;
// The pass's input itself, which the last draw blends into.
@group(0) @binding(2) var abstraction_out: texture_2d<f32>;
// The geometry's NDC depth in r (r32float; one texel of 0 with no geometry), read with
// clamp-to-edge.
@group(0) @binding(3) var depth_tex: texture_2d<f32>;

// How much nearer, in NDC depth, a pixel must be to count as in front of another.
const BLEEDING_DEPTH_THRESHOLD: f32 = 0.0002;
// The blend's gain: saturate(5·α).
const BLEEDING_BLEND: f32 = 5.0;

// The weight of the tap at offset `a`, ((r + 1)² − a²)², an exact integer.
fn bleeding_weight(a: i32, r: i32) -> i32 {
    let s = (r + 1) * (r + 1) - a * a;
    return s * s;
}

// The weights' sum over a = −r … r.
fn bleeding_weight_sum(r: i32) -> i32 {
    var total = 0;
    for (var a = -r; a <= r; a++) {
        total += bleeding_weight(a, r);
    }
    return total;
}

// A colour and its control as the draws read them, each clamped to [0,1], NaN and denormals
// read as 0.
fn bleeding_of(c: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(clamp01_flushed(c.x), clamp01_flushed(c.y), clamp01_flushed(c.z), clamp01_flushed(c.w));
}

// The horizontal draw's control at depth `z`: 1 where covered (z < 1), 0 on the paper.
fn bleeding_control(z: f32) -> f32 {
    if z < 1.0 {
        return 1.0;
    }
    return 0.0;
}

// True when the pixel at depth `zu` is behind the one at `zv`.
fn bleeding_behind(zu: f32, zv: f32) -> bool {
    return zu - BLEEDING_DEPTH_THRESHOLD > zv;
}

// True when the tap at offset `a` (kq, zq) bleeds into the pixel (ks, zs).
fn bleeding_bleeds(a: i32, r: i32, ks: f32, zs: f32, kq: f32, zq: f32) -> bool {
    if max_(ks, kq) * f32(r) < f32(abs(a)) {
        return false;
    }
    if bleeding_behind(zs, zq) {
        return kq > 0.0;
    }
    if bleeding_behind(zq, zs) {
        return false;
    }
    return ks > 0.0;
}

// The depth at (x, y), clamp-to-edge, clamped to [0,1] with NaN and denormals read as 0. It
// is r + g, the depth copy's two parts (depth.wgsl): g reads 0 from an r32float copy, and
// r + 0 is r after the clamp; only GL's split copy has a g.
fn depth_at(x: i32, y: i32) -> f32 {
    let t = load_clamped(depth_tex, textureDimensions(depth_tex), x, y);
    return clamp01_flushed(t.r + t.g);
}

// The texel (x, y) of a draw's input: the colour, with the control of its depth
// (horizontal) or the horizontal's blurred control, its alpha (vertical).
fn bleeding_texel(input: texture_2d<f32>, x: i32, y: i32, horizontal: bool) -> vec4<f32> {
    let c = load_clamped(input, textureDimensions(input), x, y);
    var k = c.w;
    if horizontal {
        k = bleeding_control(depth_at(x, y));
    }
    return bleeding_of(vec4<f32>(c.rgb, k));
}

// One output texel of one draw: the colour and control blurred along one axis over the taps
// that bleed into it.
fn bleeding_pixel(input: texture_2d<f32>, pix: vec2<u32>, r: i32, horizontal: bool) -> vec4<f32> {
    var d = vec2<i32>(0, 1);
    if horizontal {
        d = vec2<i32>(1, 0);
    }
    let x = i32(pix.x);
    let y = i32(pix.y);
    let s = bleeding_texel(input, x, y, horizontal);
    let zs = depth_at(x, y);
    var sum = vec4<f32>(0.0);
    for (var a = -r; a <= r; a++) {
        if a == 0 {
            continue;
        }
        let qx = x + a * d.x;
        let qy = y + a * d.y;
        let q = bleeding_texel(input, qx, qy, horizontal);
        let zq = depth_at(qx, qy);
        if !bleeding_bleeds(a, r, s.w, zs, q.w, zq) {
            continue;
        }
        let w = f32(bleeding_weight(a, r));
        sum = vec4<f32>(
            sum.x + w * (q.x - s.x),
            sum.y + w * (q.y - s.y),
            sum.z + w * (q.z - s.z),
            sum.w + w * (q.w - s.w),
        );
    }
    let total = f32(bleeding_weight_sum(r));
    return vec4<f32>(s.x + sum.x / total, s.y + sum.y / total, s.z + sum.z / total, s.w + sum.w / total);
}

// The blend of the pass's input colour `c` with the blurred colour and control `b`.
fn bleeding_blend(c: vec3<f32>, b: vec4<f32>) -> vec3<f32> {
    let m = clamp01(BLEEDING_BLEND * b.w);
    let cc = vec3<f32>(clamp01_flushed(c.x), clamp01_flushed(c.y), clamp01_flushed(c.z));
    return vec3<f32>(cc.x + (b.x - cc.x) * m, cc.y + (b.y - cc.y) * m, cc.z + (b.z - cc.z) * m);
}

@fragment
fn fs_horizontal(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let pix = fragment_pixel(position);
    return bleeding_pixel(input, pix, BLEEDING_R, true);
}

@fragment
fn fs_vertical(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let pix = fragment_pixel(position);
    let b = bleeding_pixel(input, pix, BLEEDING_R, false);
    let c = textureLoad(abstraction_out, pix, 0).rgb;
    return vec4<f32>(bleeding_blend(c, b), 1.0);
}
