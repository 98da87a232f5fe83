// pigment.lib.wgsl: the screen-space pigment functions (eq. 3.2 + 3.1).
// The twin of `inkwash_math::pigment`: the same names, operation order and constants.
// Included by `pigment.wgsl` and by the fused kernels (`fused.lib.wgsl`).

//#include common.wgsl

// ---------------------------------------------------------------------------------------
// Pigment: turbulence flow and dispersion (inkwash_math::pigment). Entry: pigment.wgsl.
// ---------------------------------------------------------------------------------------

// The pigment pass's static factors at `pix`: the densities of eq. 3.2 from the turbulence
// at q / (2·texture_scale) and the paper grain at q / texture_scale (precomputed for the
// fused kernel: `static_factors`).
fn pigment_factors(turbulence: texture_2d<f32>, paper: texture_2d<f32>, pix: vec2<u32>, p: PostUniforms) -> vec2<f32> {
    let q = pixel_centre(pix);
    let u = turbulence_position(q, p.texture_scale);
    let t = texture_position(q, p.texture_scale);
    return vec2<f32>(
        density(bilinear_repeat_taps(turbulence, u), p.turbulence_beta),
        density(bilinear_repeat(paper, t), p.dispersion_beta),
    );
}

// The pigment rule at the densities `d`: `c` is the edge-darkened colour, `wobbled` the wobble
// pass's colour at the same pixel; where it is pure white the pixel is left alone.
fn pigment_by(c: vec3<f32>, wobbled: vec3<f32>, d: vec2<f32>) -> vec3<f32> {
    if is_white(wobbled) {
        return c;
    }
    return darken3(darken3(c, d.x), d.y);
}

// One output pixel of the pigment pass: pigment_by at the pigment_factors, which are not
// sampled where `wobbled` is blank paper (the rule leaves it alone).
fn pigment_pixel(
    c: vec3<f32>,
    wobbled: vec3<f32>,
    turbulence: texture_2d<f32>,
    paper: texture_2d<f32>,
    pix: vec2<u32>,
    p: PostUniforms,
) -> vec3<f32> {
    if is_white(wobbled) {
        return c;
    }
    return pigment_by(c, wobbled, pigment_factors(turbulence, paper, pix, p));
}
