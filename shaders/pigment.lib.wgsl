// pigment.lib.wgsl: the screen-space pigment functions (eq. 3.2 + 3.1).
// The twin of `inkwash_math::pigment`: the same names, operation order and constants.
// Included by `pigment.wgsl` and by the fused kernels (`fused.lib.wgsl`).

//#include common.wgsl

// ---------------------------------------------------------------------------------------
// Pigment: turbulence flow and dispersion (inkwash_math::pigment). Entry: pigment.wgsl.
// ---------------------------------------------------------------------------------------

// One output pixel of the pigment pass. `c` is the edge-darkened colour, `wobbled` the
// wobble pass's colour at the same pixel: where it is pure white the pixel is left alone.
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
    let t = texture_position(pixel_centre(pix), p.texture_scale);
    let c1 = darken3(c, density(bilinear_repeat(turbulence, t), p.turbulence_beta));
    return darken3(c1, density(bilinear_repeat(paper, t), p.dispersion_beta));
}
