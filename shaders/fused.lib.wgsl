// fused.lib.wgsl: the fused chain after the wobble, shared by both fused kernels (fused.wgsl,
// fused_compute.wgsl), so they are one computation. The twin of the chain of
// `inkwash_math::reference::post_process`, made of the passes' own functions.

//#include wobble.lib.wgsl
//#include edge.lib.wgsl
//#include pigment.lib.wgsl
//#include paper.lib.wgsl
//#include factors.lib.wgsl

// ---------------------------------------------------------------------------------------
// The fused chain after the wobble (inkwash_math::reference::post_process). Used by both
// fused implementations (fused.wgsl, fused_compute.wgsl), so they are one computation.
// ---------------------------------------------------------------------------------------

// The static factors that post_after_wobble_by reads (pigment's and paper's), computed here
// for the passes the `enabled` bits run; the others stay 0 and are not read.
fn chain_factors(
    turbulence: texture_2d<f32>,
    paper: texture_2d<f32>,
    normals: texture_2d<f32>,
    pix: vec2<u32>,
    p: PostUniforms,
) -> vec4<f32> {
    var f = vec4<f32>(0.0);
    if (p.enabled & ENABLE_PIGMENT) != 0u {
        let d = pigment_factors(turbulence, paper, pix, p);
        f.y = d.x;
        f.z = d.y;
    }
    if (p.enabled & ENABLE_PAPER) != 0u {
        f.w = paper_factor(normals, pix, p);
    }
    return f;
}

// Edge darkening, pigment and paper lighting of one pixel, given its wobbled colour `w`, the
// intensities `n` of the wobbled 3×3 neighbourhood (clamp-addressed) and its static factors
// `f` (static_factors; pigment reads f.yz, paper f.w), with the skips of the `enabled` bits:
// exactly the multipass chain after the wobble pass.
fn post_after_wobble_by(w: vec3<f32>, n: array<array<f32, 3>, 3>, f: vec4<f32>, p: PostUniforms) -> vec3<f32> {
    var c = w;
    if (p.enabled & ENABLE_EDGE) != 0u {
        c = edge_darken(w, n, p);
    }
    if (p.enabled & ENABLE_PIGMENT) != 0u {
        c = pigment_by(c, w, f.yz);
    }
    if (p.enabled & ENABLE_PAPER) != 0u {
        c = paper_by(c, f.w, p);
    }
    return c;
}

// post_after_wobble_by with the factors computed here (chain_factors).
fn post_after_wobble(
    w: vec3<f32>,
    n: array<array<f32, 3>, 3>,
    turbulence: texture_2d<f32>,
    paper: texture_2d<f32>,
    normals: texture_2d<f32>,
    pix: vec2<u32>,
    p: PostUniforms,
) -> vec3<f32> {
    return post_after_wobble_by(w, n, chain_factors(turbulence, paper, normals, pix, p), p);
}

// What a pass writes for colour `c`: `c` itself, or with DIRECT_OUTPUT what the output
// conversion (copy.wgsl `fs_output`) makes of it: clamp01_3 (the Rgba8Unorm target then
// rounds as the output pass's would). Used only where no rounding of an intermediate lies
// in between: rgba32float holds `c` exactly, and an rgba8unorm intermediate rounds as the
// output does (rounding to 8 bits twice is rounding once).
fn finish_output(c: vec3<f32>) -> vec4<f32> {
    if DIRECT_OUTPUT {
        return vec4<f32>(clamp01_3(c), 1.0);
    }
    return vec4<f32>(c, 1.0);
}

// The wobble pass's output at `pix` (its input when the wobble is disabled).
fn wobbled_or_input(input: texture_2d<f32>, paper: texture_2d<f32>, pix: vec2<u32>, p: PostUniforms) -> vec3<f32> {
    if (p.enabled & ENABLE_WOBBLE) != 0u {
        return wobble_pixel(input, paper, pix, p);
    }
    return textureLoad(input, pix, 0).rgb;
}
