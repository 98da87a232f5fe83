// dry_brush.wgsl: a dry brush skips the paper's valleys, so the paper shows through where
// the grain h is low: k = saturate((B − h)·15), C' = C·(1 − k) + k, on the colour before the
// wobble (after the granulation). In the ink style, the flying white: where the surface turns
// away, the grain is averaged along the stroke (the tangent the view-space normal gives) over
// 6 px either side, so the paper shows in streaks the way the brush ran.
// Mirror of `inkwash_math::dry_brush` (why C·(1 − k) + k: see there).
// Outside the fused kernel: bindings by the convention of `inkwash_gpu::passes::post`.

//#include common.wgsl

@group(0) @binding(0) var<uniform> params: PostUniforms;
// The granulation pass's output (the geometry colour, or the stylize input, when skipped).
@group(0) @binding(1) var input: texture_2d<f32>;
// The grey paper grain (Rgba8Unorm, the grey in every colour channel), repeat addressing.
@group(0) @binding(2) var paper_tex: texture_2d<f32>;
// The geometry's view-space normals (xyz; its G-buffer target; one texel of 0 without one),
// read with clamp-to-edge.
@group(0) @binding(3) var normal_tex: texture_2d<f32>;

// How far along the stroke, either side, the flying white reads the grain, in px.
const FLYING_WHITE_REACH: i32 = 6;
// Below this |(n.x, n.y)|² the surface faces the viewer: no stroke direction.
const FLYING_WHITE_MIN_TILT: f32 = 1e-6;

// A normal's component as the flying white reads it: clamped to [−1, 1], NaN → 0.
fn flying_white_component(x: f32) -> f32 {
    if is_nan(x) {
        return 0.0;
    }
    return min_(max_(x, -1.0), 1.0);
}

// The unit vector across the stroke on the screen, (n.x, −n.y) normalised; (0, 0) where the
// surface faces the viewer.
fn flying_white_across(n: vec3<f32>) -> vec2<f32> {
    let ax = flying_white_component(n.x);
    let ay = -flying_white_component(n.y);
    let len2 = ax * ax + ay * ay;
    if len2 <= FLYING_WHITE_MIN_TILT {
        return vec2<f32>(0.0, 0.0);
    }
    let len = sqrt(len2);
    return vec2<f32>(ax / len, ay / len);
}

// The grain at pixel `pix`: at q / scale, and in the ink style where the surface turns away,
// its mean along the stroke at q + s·t, s = −6 … 6, those off the centre read with all four
// taps (they are no texel centres, whatever the scale).
fn dry_brush_grain(paper: texture_2d<f32>, pix: vec2<u32>, normal: vec3<f32>, p: PostUniforms) -> f32 {
    let q = pixel_centre(pix);
    var h = bilinear_repeat(paper, texture_position(q, p.texture_scale));
    var a = vec2<f32>(0.0, 0.0);
    if p.style == 1u {
        a = flying_white_across(normal);
    }
    if a.x == 0.0 && a.y == 0.0 {
        return h;
    }
    let t = vec2<f32>(-a.y, a.x);
    for (var s = -FLYING_WHITE_REACH; s <= FLYING_WHITE_REACH; s++) {
        if s == 0 {
            continue;
        }
        let o = f32(s);
        let at = vec2<f32>(q.x + o * t.x, q.y + o * t.y);
        h = h + bilinear_repeat_taps(paper, texture_position(at, p.texture_scale));
    }
    return h / f32(2 * FLYING_WHITE_REACH + 1);
}

// How sharply the paper shows through past the threshold (MNPR's constant).
const DRY_BRUSH_SHARPNESS: f32 = 15.0;

// The share of paper showing where the grain is `h` and the dry-brush amount `b`.
fn dry_brush_share(h: f32, b: f32) -> f32 {
    return clamp01((b - h) * DRY_BRUSH_SHARPNESS);
}

// One output pixel: `c` towards paper white by the share of paper showing.
fn dry_brush_pixel(c: vec3<f32>, paper: texture_2d<f32>, normal: vec3<f32>, pix: vec2<u32>, p: PostUniforms) -> vec3<f32> {
    let h = dry_brush_grain(paper, pix, normal, p);
    let k = dry_brush_share(h, p.dry_brush);
    let keep = 1.0 - k;
    return vec3<f32>(c.x * keep + k, c.y * keep + k, c.z * keep + k);
}

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let pix = fragment_pixel(position);
    let n = load_clamped(normal_tex, textureDimensions(normal_tex), i32(pix.x), i32(pix.y)).xyz;
    return vec4<f32>(dry_brush_pixel(textureLoad(input, pix, 0).rgb, paper_tex, n, pix, params), 1.0);
}
