// edge.lib.wgsl: the edge-darkening functions (eq. 3.1 on edges).
// The twin of `inkwash_math::edge`: the same names, operation order and constants.
// Included by `edge.wgsl` and by the fused kernels (`fused.lib.wgsl`).

//#include common.wgsl

// ---------------------------------------------------------------------------------------
// Edge darkening (inkwash_math::edge). Entry point: edge.wgsl.
// ---------------------------------------------------------------------------------------

// The mean of |I_n − I_centre| over the 8 neighbours of a 3×3 neighbourhood (row-major,
// centre at [1][1]): the sum over all 9 (the centre adds exactly 0) divided by 8.
fn edge_measure(i: array<array<f32, 3>, 3>) -> f32 {
    var n = i;
    let centre = clamp01(n[1][1]);
    if EDGE_FOUR {
        let up = abs(clamp01(n[0][1]) - centre);
        let left = abs(clamp01(n[1][0]) - centre);
        let right = abs(clamp01(n[1][2]) - centre);
        let down = abs(clamp01(n[2][1]) - centre);
        return (up + left + right + down) / 4.0;
    }
    var sum = 0.0;
    for (var row = 0; row < 3; row++) {
        for (var col = 0; col < 3; col++) {
            sum = sum + abs(clamp01(n[row][col]) - centre);
        }
    }
    return sum / 8.0;
}

// The edge rule of `edge_pixel`: `c` darkened at the edge density when the measure of its
// neighbourhood of intensities exceeds the threshold (strict `>`; a NaN measure or
// threshold is no edge), else `c` unchanged.
fn edge_darken(c: vec3<f32>, i: array<array<f32, 3>, 3>, p: PostUniforms) -> vec3<f32> {
    let m = edge_measure(i);
    if !is_nan(m) && !is_nan(p.edge_threshold) && m > p.edge_threshold {
        return darken3(c, p.edge_density);
    }
    return c;
}

// One output pixel of edge darkening: the 3×3 intensities around `pix`, read with
// clamp-to-edge, then edge_darken.
fn edge_pixel(input: texture_2d<f32>, pix: vec2<u32>, p: PostUniforms) -> vec3<f32> {
    let size = textureDimensions(input);
    var n: array<array<f32, 3>, 3>;
    var centre: vec3<f32>;
    for (var dy = -1; dy <= 1; dy++) {
        for (var dx = -1; dx <= 1; dx++) {
            let c = load_clamped(input, size, i32(pix.x) + dx, i32(pix.y) + dy).rgb;
            n[dy + 1][dx + 1] = intensity(c);
            if dx == 0 && dy == 0 {
                // The centre texel itself (clamp_texel of an in-image pixel is the pixel):
                // loaded once, not twice.
                centre = c;
            }
        }
    }
    return edge_darken(centre, n, p);
}
