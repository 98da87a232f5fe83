// fused_compute.wgsl: the fused post chain (wobble → edge → pigment → paper) as a compute
// shader, the fast implementation of `Variant::Fused` where the device has compute shaders
// and storage textures. Correct by construction, like fused.wgsl: the same *.lib.wgsl
// functions (`wobbled_or_input`, `intensity`, `post_after_wobble`) on the same values, with
// the same identity skips, so it equals fused.wgsl (and the multipass chain in rgba32float)
// bit for bit.
//
// What makes it fast: the edge detector needs the WOBBLED image's intensity at the 3×3
// neighbours. fused.wgsl recomputes the wobble 9 times per pixel. Here each invocation
// shades a BW×BH block of pixels: it computes the wobble once for each texel of the block
// plus a 1-texel ring ((BW+2)·(BH+2) wobbles for BW·BH pixels: 2.25 per pixel at 4×4), keeps
// them in private arrays (registers: every index is a constant once the loops are
// unrolled), and reads the neighbourhoods from there. Workgroup shared memory would share
// more, but on CPU rasterisers such as lavapipe its per-lane gathers cost far more than the
// texture loads they save.
// Rust side: `inkwash_gpu::passes::fused::COMPUTE_LAYOUT`.

//#include fused.lib.wgsl

// Pixels per invocation: a BW × BH block.
const BW: u32 = 4u;
const BH: u32 = 4u;
// The block plus its 1-texel ring.
const RW: u32 = 6u;
const RH: u32 = 6u;

// The rectangle to shade, `[origin, end)` in pixels (the painted region), written per frame.
struct Region {
    origin: vec2<u32>,
    end: vec2<u32>,
}

@group(0) @binding(0) var<uniform> params: PostUniforms;
// The geometry pass's colour image (or the stylize input).
@group(0) @binding(1) var input: texture_2d<f32>;
// Grey paper grain (Rgba8Unorm, the grey in every colour channel).
@group(0) @binding(2) var paper_tex: texture_2d<f32>;
// Grey Perlin turbulence (Rgba8Unorm, the grey in every colour channel).
@group(0) @binding(3) var turbulence_tex: texture_2d<f32>;
// Paper normal map (Rgba8Unorm).
@group(0) @binding(4) var normals_tex: texture_2d<f32>;
@group(0) @binding(5) var<uniform> region: Region;
// The fused output. The host substitutes the intermediate format's name for `rgba16float`
// (`inkwash_gpu::passes::fused::compute_source`).
@group(0) @binding(6) var output: texture_storage_2d<rgba16float, write>;

@compute @workgroup_size(8, 8)
fn cs_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let origin = vec2<u32>(region.origin.x + gid.x * BW, region.origin.y + gid.y * BH);
    // No early return for invocations outside the region: on CPU rasterisers (lavapipe)
    // divergent control flow makes every later texture load run per lane. Such invocations
    // compute on clamped texels and store nothing.
    let size = textureDimensions(input);
    let edge = (params.enabled & ENABLE_EDGE) != 0u;
    // Intensities of the wobbled block and its ring (clamp-addressed, as edge_pixel reads),
    // and the wobbled colours of the block itself.
    var ring: array<f32, 36>;
    var wobbled: array<vec3<f32>, 16>;
    for (var ry = 0u; ry < RH; ry++) {
        for (var rx = 0u; rx < RW; rx++) {
            let inner = rx >= 1u && rx <= BW && ry >= 1u && ry <= BH;
            if inner || edge {
                let x = clamp_texel(i32(origin.x + rx) - 1, size.x);
                let y = clamp_texel(i32(origin.y + ry) - 1, size.y);
                let w = wobbled_or_input(input, paper_tex, vec2<u32>(x, y), params);
                ring[ry * RW + rx] = intensity(w);
                if inner {
                    wobbled[(ry - 1u) * BW + rx - 1u] = w;
                }
            }
        }
    }
    for (var by = 0u; by < BH; by++) {
        for (var bx = 0u; bx < BW; bx++) {
            let pix = vec2<u32>(origin.x + bx, origin.y + by);
            var n: array<array<f32, 3>, 3>;
            for (var dy = 0u; dy < 3u; dy++) {
                for (var dx = 0u; dx < 3u; dx++) {
                    n[dy][dx] = ring[(by + dy) * RW + bx + dx];
                }
            }
            let w = wobbled[by * BW + bx];
            let c = post_after_wobble(w, n, turbulence_tex, paper_tex, normals_tex, pix, params);
            // Only the store is conditional (see above).
            if pix.x < region.end.x && pix.y < region.end.y {
                textureStore(output, pix, vec4<f32>(c, 1.0));
            }
        }
    }
}
