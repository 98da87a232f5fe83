// fused.wgsl: wobble → edge → pigment → paper in one pass, for comparison with the
// multipass graph. Correct by construction: it calls the same pass functions (the *.lib.wgsl files) as the
// separate passes, and makes the same identity skips (the `enabled` bits).
//
// Edge darkening reads the 3×3 neighbourhood OF THE WOBBLED IMAGE, so the wobble is
// recomputed here for each of the 9 (clamp-addressed) neighbours, exactly what the edge
// pass would have read from the wobble pass's output.
// Rust side: `inkwash_gpu::passes::fused`.

//#include fused.lib.wgsl

@group(0) @binding(0) var<uniform> params: PostUniforms;
// The geometry pass's colour image (or the stylize input).
@group(0) @binding(1) var input: texture_2d<f32>;
// Grey paper grain (Rgba8Unorm, the grey in every colour channel).
@group(0) @binding(2) var paper_tex: texture_2d<f32>;
// Grey Perlin turbulence (Rgba8Unorm, the grey in every colour channel).
@group(0) @binding(3) var turbulence_tex: texture_2d<f32>;
// Paper normal map (Rgba8Unorm).
@group(0) @binding(4) var normals_tex: texture_2d<f32>;
// fs_after_wobble only: the wobbled intensities, each f32 carried by an Rgba8Unorm texel
// (`encode_f32_unorm8`). The other entries get any texture here and do not read it.
@group(0) @binding(5) var intensity_tex: texture_2d<f32>;
// The static factors (rgba32float, exact f32: `static_factors`, written by fs_factors), read
// by fs_wobble_by_factors and, with FACTORS, by fs_after_wobble and fs_after_input. The
// other entries get any texture here and do not read it.
@group(0) @binding(6) var factors_tex: texture_2d<f32>;

// The static factors at `pix` that post_after_wobble_by reads: precomputed (FACTORS), or
// computed here.
fn factors_at(pix: vec2<u32>) -> vec4<f32> {
    if FACTORS {
        return textureLoad(factors_tex, pix, 0);
    }
    return chain_factors(turbulence_tex, paper_tex, normals_tex, pix, params);
}

// The whole post chain at one pixel, as `inkwash_math::reference::post_process` (before
// its final clamp, which the output conversion applies).
fn fused_pixel(pix: vec2<u32>) -> vec3<f32> {
    let w = wobbled_or_input(input, paper_tex, pix, params);
    var n: array<array<f32, 3>, 3>;
    if (params.enabled & ENABLE_EDGE) != 0u {
        let size = textureDimensions(input);
        for (var dy = -1; dy <= 1; dy++) {
            for (var dx = -1; dx <= 1; dx++) {
                let x = clamp_texel(i32(pix.x) + dx, size.x);
                let y = clamp_texel(i32(pix.y) + dy, size.y);
                n[dy + 1][dx + 1] = intensity(wobbled_or_input(input, paper_tex, vec2<u32>(x, y), params));
            }
        }
    }
    return post_after_wobble(w, n, turbulence_tex, paper_tex, normals_tex, pix, params);
}

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    return vec4<f32>(fused_pixel(fragment_pixel(position)), 1.0);
}

// The second pass of the split kernel (`FusedKernel::Split`) when the wobble ran: `input`
// and `intensity_tex` are the wobble pass's `fs_with_intensity` outputs (the wobbled colour
// in rgba32float, exact f32, and its intensity, exact), so this is fused_pixel with the
// wobbled values read instead of recomputed — the same functions on the same values.
// Separate entry points rather than a uniform test: CPU rasterisers run both sides of a
// branch.
@fragment
fn fs_after_wobble(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let pix = fragment_pixel(position);
    let w = textureLoad(input, pix, 0).rgb;
    var n: array<array<f32, 3>, 3>;
    if (params.enabled & ENABLE_EDGE) != 0u {
        let size = textureDimensions(input);
        for (var dy = -1; dy <= 1; dy++) {
            for (var dx = -1; dx <= 1; dx++) {
                if dx != 0 || dy != 0 {
                    n[dy + 1][dx + 1] = decode_f32_unorm8(load_clamped(intensity_tex, size, i32(pix.x) + dx, i32(pix.y) + dy));
                }
            }
        }
        // The centre's intensity from its colour, already loaded: the value the wobble pass
        // encoded (intensity of the same f32 colour), one texture load fewer.
        n[1][1] = intensity(w);
    }
    return finish_output(post_after_wobble_by(w, n, factors_at(pix), params));
}

// The split kernel when the wobble is the identity: fused_pixel with the wobble bit off.
@fragment
fn fs_after_input(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let pix = fragment_pixel(position);
    let w = textureLoad(input, pix, 0).rgb;
    var n: array<array<f32, 3>, 3>;
    if (params.enabled & ENABLE_EDGE) != 0u {
        let size = textureDimensions(input);
        for (var dy = -1; dy <= 1; dy++) {
            for (var dx = -1; dx <= 1; dx++) {
                if dx != 0 || dy != 0 {
                    n[dy + 1][dx + 1] = intensity(load_clamped(input, size, i32(pix.x) + dx, i32(pix.y) + dy).rgb);
                }
            }
        }
        // The centre texel is `w` itself (clamp_texel of an in-image pixel is the pixel).
        n[1][1] = intensity(w);
    }
    return finish_output(post_after_wobble_by(w, n, factors_at(pix), params));
}

// The static factors of every pixel drawn, once per frame size, textures and parameters
// (`inkwash_gpu::graph`'s factors image): one texel that the split kernel reads where the
// wobble, pigment and paper sample three textures.
@fragment
fn fs_factors(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    return static_factors(paper_tex, turbulence_tex, normals_tex, fragment_pixel(position), params);
}

// The split kernel's first pass on the precomputed factors: wobble.wgsl's fs_with_intensity
// with the wobble offset read (factors_tex.x) instead of computed from the paper grain.
@fragment
fn fs_wobble_by_factors(@builtin(position) position: vec4<f32>) -> WobbleWithIntensity {
    let pix = fragment_pixel(position);
    return with_intensity(wobble_by(input, textureLoad(factors_tex, pix, 0).x, pix));
}
