// factors.lib.wgsl: the static factors, the per-pixel values of the post chain that depend
// only on the effect textures and the parameters, packed four to a texel.
// The twin of `inkwash_math::factors`: the same names, operation order and constants.
// Included by the fused kernels (`fused.lib.wgsl`); fused.wgsl's fs_factors precomputes them.

//#include wobble.lib.wgsl
//#include pigment.lib.wgsl
//#include paper.lib.wgsl

// The four static factors at `pix` (inkwash_math::factors::static_factors): the wobble
// offset, the turbulence and dispersion densities and the paper-lighting factor. They depend
// on the textures and the parameters only, so fused.wgsl's fs_factors precomputes them.
fn static_factors(
    paper: texture_2d<f32>,
    turbulence: texture_2d<f32>,
    normals: texture_2d<f32>,
    pix: vec2<u32>,
    p: PostUniforms,
) -> vec4<f32> {
    let d = pigment_factors(turbulence, paper, pix, p);
    return vec4<f32>(wobble_factor(paper, pix, p), d.x, d.y, paper_factor(normals, pix, p));
}
