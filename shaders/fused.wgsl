// fused.wgsl: wobble → edge → pigment → paper in one pass, for comparison with the
// multipass graph. Correct by construction: it calls the same common.wgsl functions as the
// separate passes, and makes the same identity skips (the `enabled` bits).
//
// Edge darkening reads the 3×3 neighbourhood OF THE WOBBLED IMAGE, so the wobble is
// recomputed here for each of the 9 (clamp-addressed) neighbours, exactly what the edge
// pass would have read from the wobble pass's output.
// Rust side: `inkwash_gpu::passes::fused`.

//#include common.wgsl

@group(0) @binding(0) var<uniform> params: PostUniforms;
// The geometry pass's colour image (or the stylize input).
@group(0) @binding(1) var input: texture_2d<f32>;
// Grey paper grain (R8Unorm).
@group(0) @binding(2) var paper_tex: texture_2d<f32>;
// Grey Perlin turbulence (R8Unorm).
@group(0) @binding(3) var turbulence_tex: texture_2d<f32>;
// Paper normal map (Rgba8Unorm).
@group(0) @binding(4) var normals_tex: texture_2d<f32>;

// The wobble pass's output at `pix` (its input when the wobble is the identity).
fn wobbled_at(pix: vec2<u32>) -> vec3<f32> {
    if (params.enabled & ENABLE_WOBBLE) != 0u {
        return wobble_pixel(input, paper_tex, pix, params);
    }
    return textureLoad(input, pix, 0).rgb;
}

// The whole post chain at one pixel, as `inkwash_math::reference::post_process` (before
// its final clamp, which the output conversion applies).
fn fused_pixel(pix: vec2<u32>) -> vec3<f32> {
    let w = wobbled_at(pix);
    var c = w;
    if (params.enabled & ENABLE_EDGE) != 0u {
        let size = textureDimensions(input);
        var n: array<array<f32, 3>, 3>;
        for (var dy = -1; dy <= 1; dy++) {
            for (var dx = -1; dx <= 1; dx++) {
                let x = clamp_texel(i32(pix.x) + dx, size.x);
                let y = clamp_texel(i32(pix.y) + dy, size.y);
                n[dy + 1][dx + 1] = intensity(wobbled_at(vec2<u32>(x, y)));
            }
        }
        c = edge_darken(w, n, params);
    }
    if (params.enabled & ENABLE_PIGMENT) != 0u {
        c = pigment_pixel(c, w, turbulence_tex, paper_tex, pix, params);
    }
    if (params.enabled & ENABLE_PAPER) != 0u {
        c = paper_pixel(c, normals_tex, pix, params);
    }
    return c;
}

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    return vec4<f32>(fused_pixel(fragment_pixel(position)), 1.0);
}
