// paper.lib.wgsl: the paper normal-map lighting functions.
// The twin of `inkwash_math::paper`: the same names, operation order and constants.
// Included by `paper.wgsl` and by the fused kernels (`fused.lib.wgsl`).

//#include common.wgsl

// ---------------------------------------------------------------------------------------
// Paper normal-map lighting (inkwash_math::paper). Entry point: paper.wgsl.
// ---------------------------------------------------------------------------------------

// The paper-lighting factor of one normal-map texel: 1 − s + s·max(dot(l_paper,
// normalize(2·n_rgb − 1)), 0). Precondition: `l_paper` is normalised (on the host).
fn paper_light_factor(n_rgb: vec3<f32>, l_paper: vec3<f32>, s: f32) -> f32 {
    let two = 2.0;
    let n0 = vec3<f32>(two * n_rgb.x - 1.0, two * n_rgb.y - 1.0, two * n_rgb.z - 1.0);
    let n = normalize_or(n0, vec3<f32>(0.0, 0.0, 1.0));
    let diffuse = max_(dot3(l_paper, n), 0.0);
    let ss = clamp_param(s, 0.0);
    return 1.0 - ss + ss * diffuse;
}

// One colour lit by the factor `k`: c·k, clamped to [0,1].
fn paper_lit(c: vec3<f32>, k: f32) -> vec3<f32> {
    return clamp01_3(vec3<f32>(c.x * k, c.y * k, c.z * k));
}

// c · (1 − s + s·max(dot(l_paper, normalize(2·n_rgb − 1)), 0)), clamped to [0,1]:
// paper_lit by the paper_light_factor.
fn paper_light(c: vec3<f32>, n_rgb: vec3<f32>, l_paper: vec3<f32>, s: f32) -> vec3<f32> {
    return paper_lit(c, paper_light_factor(n_rgb, l_paper, s));
}

// The paper colour's tint, c · paper per channel. Precondition: `paper` in [0,1] (sanitised
// on the host) and c in [0,1], so the product needs no clamp; white paper is the identity.
fn paper_tint(c: vec3<f32>, paper: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(c.x * paper.x, c.y * paper.y, c.z * paper.z);
}

// The paper pass's static factor at `pix`: the paper_light_factor of the normal map sampled
// with repeat addressing at q / texture_scale (precomputed for the fused kernel:
// `static_factors`).
fn paper_factor(normals: texture_2d<f32>, pix: vec2<u32>, p: PostUniforms) -> f32 {
    let t = texture_position(pixel_centre(pix), p.texture_scale);
    return paper_light_factor(bilinear_repeat3(normals, t), p.paper_light, p.paper_strength);
}

// The paper pass at the factor `k`: paper_lit, then paper_tint by the paper colour.
fn paper_by(c: vec3<f32>, k: f32, p: PostUniforms) -> vec3<f32> {
    return paper_tint(paper_lit(c, k), p.paper_color);
}

// One output pixel of the paper pass: paper_by at the paper_factor.
fn paper_pixel(c: vec3<f32>, normals: texture_2d<f32>, pix: vec2<u32>, p: PostUniforms) -> vec3<f32> {
    return paper_by(c, paper_factor(normals, pix, p), p);
}
