// geometry.wgsl: the geometry pass. The vertex stage transforms the mesh exactly as the CPU
// rasteriser's vertex stage (`inkwash_math::raster`); the fragment stage shades each
// fragment with cel bands (watercolour) or ink tones, exactly as
// `inkwash_math::geometry::shade`, and (entry `fs_main`) also writes the view-space normal
// and position and the depth, so the CPU can re-shade the GPU's own buffers. When a
// material is directed (`inkwash_math::material`), `fs_control` draws the mesh again over the
// depth buffer (depth test `Equal`) and writes each pixel's material control slot. A
// triangle with a paint texture multiplies it into its paint colour (`paint_color`), read
// with loads from the `paint` buffer and filtered by hand, as `inkwash_math::geometry::
// sample_paint`; `fs_uv` writes the interpolated uv, for the CPU to re-sample the GPU's own.
// Rust side: `inkwash_gpu::passes::geometry`.

//#include common.wgsl

const STYLE_WATERCOLOUR: u32 = 0u;
const STYLE_INK: u32 = 1u;

// Camera and shading parameters: `RasterParams` (matrices converted from f64 to f32 on the
// host, as `raster::rasterize` converts them) and `geometry::ShadeParams::<f32>::new`.
// Rust side: `inkwash_gpu::passes::GeometryUniforms` (240 bytes).
struct GeometryUniforms {
    // proj · view, multiplied in f64 on the host.
    view_proj: mat4x4<f32>,
    // World → view.
    view: mat4x4<f32>,
    // `raster::normal_matrix(view)`: transpose(inverse(mat3(view))).
    normal_matrix: mat3x3<f32>,
    color: vec3<f32>,
    // STYLE_WATERCOLOUR or STYLE_INK.
    style: u32,
    // Normalised on the host (`ShadeParams::new`).
    light: vec3<f32>,
    silhouette_width: f32,
    cel_thresholds: vec3<f32>,
    ink_darkness: f32,
    cel_scales: vec4<f32>,
}

@group(0) @binding(0) var<uniform> geo: GeometryUniforms;

// The paint textures: per texture a header of 8 words (texel offset, width, height, wrap
// along u, wrap along v, filter, 0, 0), then the texels, one rgba8 word each (r in the low
// byte), row-major. The host writes only valid textures (1 ≤ side ≤ 16384) and maps a
// vertex's other indices to NO_TEXTURE. Rust: `passes::geometry::paint_words`.
@group(0) @binding(1) var<storage, read> paint: array<u32>;

const NO_TEXTURE: u32 = 0xffffffffu;
// Rust: `Wrap` (Repeat, Mirror, Clamp) and `Filter` (Nearest, Linear).
const WRAP_REPEAT: u32 = 0u;
const WRAP_MIRROR: u32 = 1u;
const WRAP_CLAMP: u32 = 2u;
const FILTER_NEAREST: u32 = 0u;
// Rust: `INV_255` (the f32 nearest 1/255).
const INV_255: f32 = 1.0 / 255.0;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    // rgba; alpha 1 = own paint colour, alpha 0 = the user's paint colour.
    @location(2) color: vec4<f32>,
    // The material control slot (0 = the frame's parameters). Rust: `Triangles::control`.
    @location(3) control: u32,
    // Texture coordinates and the paint texture (NO_TEXTURE: none). Rust: `Triangles::uvs`,
    // `Triangles::texture`.
    @location(4) uv: vec2<f32>,
    @location(5) texture: u32,
}

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    // View-space position and normal, interpolated perspective-correctly (not renormalised).
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
    // Object-space position (the mesh's own coordinates), perspective-correct: the
    // `object_position` buffer of `--pigment-space object`. Rust: `GBuffer::object_position`.
    @location(3) object: vec3<f32>,
    // The triangle's control slot, from its provoking (first) vertex, as the CPU rasteriser.
    @location(4) @interpolate(flat) control: u32,
    @location(5) uv: vec2<f32>,
    // From the provoking vertex, like the control slot.
    @location(6) @interpolate(flat) texture: u32,
}

// m · (p, 1) as the CPU's `mul_point`: M₀·x + M₁·y + M₂·z + M₃, column by column.
fn mul_point(m: mat4x4<f32>, p: vec3<f32>) -> vec4<f32> {
    return m[0] * p.x + m[1] * p.y + m[2] * p.z + m[3];
}

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = mul_point(geo.view_proj, v.position);
    out.position = mul_point(geo.view, v.position).xyz;
    let m = geo.normal_matrix;
    out.normal = m[0] * v.normal.x + m[1] * v.normal.y + m[2] * v.normal.z;
    out.color = v.color;
    out.object = v.position;
    out.control = v.control;
    out.uv = v.uv;
    out.texture = v.texture;
    return out;
}

// Mirrored-repeat addressing: r = i mod 2n, then r or 2n − 1 − r. Rust: `mirror_texel`.
fn mirror_texel(i: i32, n: u32) -> u32 {
    let r = repeat_texel(i, 2u * n);
    return select(r, 2u * n - 1u - r, r >= n);
}

// Texel index i along an axis of n texels under `wrap` (the host writes only the three
// modes; WRAP_CLAMP is the last). Rust: `wrap_texel`.
fn wrap_texel(i: i32, n: u32, wrap: u32) -> u32 {
    if wrap == WRAP_REPEAT {
        return repeat_texel(i, n);
    }
    if wrap == WRAP_MIRROR {
        return mirror_texel(i, n);
    }
    return clamp_texel(i, n);
}

// A paint texture's header.
struct PaintInfo {
    offset: u32,
    width: u32,
    height: u32,
    wrap_u: u32,
    wrap_v: u32,
    filtering: u32,
}

fn paint_info(texture: u32) -> PaintInfo {
    let b = 8u * texture;
    return PaintInfo(paint[b], paint[b + 1u], paint[b + 2u], paint[b + 3u], paint[b + 4u], paint[b + 5u]);
}

// The rgb of texel (x, y), each channel byte · INV_255. Rust: `paint_texel`.
fn paint_texel(t: PaintInfo, x: u32, y: u32) -> vec3<f32> {
    let w = paint[t.offset + y * t.width + x];
    return vec3<f32>(f32(w & 0xffu) * INV_255, f32((w >> 8u) & 0xffu) * INV_255, f32((w >> 16u) & 0xffu) * INV_255);
}

// The texture's rgb at uv: q = uv · size; nearest: floor(q) (q clamped to ±COORD_LIMIT, NaN
// → −COORD_LIMIT); linear: bilinear_setup's four texels, each index wrapped. Rust:
// `sample_paint`.
fn sample_paint(t: PaintInfo, uv: vec2<f32>) -> vec3<f32> {
    let q = vec2<f32>(uv.x * f32(t.width), uv.y * f32(t.height));
    if t.filtering == FILTER_NEAREST {
        var i: vec2<i32>;
        for (var k = 0; k < 2; k++) {
            let p = select(min_(max_(q[k], -COORD_LIMIT), COORD_LIMIT), -COORD_LIMIT, is_nan(q[k]));
            i[k] = i32(floor(p));
        }
        return paint_texel(t, wrap_texel(i.x, t.width, t.wrap_u), wrap_texel(i.y, t.height, t.wrap_v));
    }
    let b = bilinear_setup(q, vec2<f32>(-COORD_LIMIT, -COORD_LIMIT), vec2<f32>(COORD_LIMIT, COORD_LIMIT));
    let x0 = wrap_texel(b.i.x, t.width, t.wrap_u);
    let x1 = wrap_texel(b.i.x + 1, t.width, t.wrap_u);
    let y0 = wrap_texel(b.i.y, t.height, t.wrap_v);
    let y1 = wrap_texel(b.i.y + 1, t.height, t.wrap_v);
    let t00 = paint_texel(t, x0, y0);
    let t10 = paint_texel(t, x1, y0);
    let t01 = paint_texel(t, x0, y1);
    let t11 = paint_texel(t, x1, y1);
    return lerp3(lerp3(t00, t10, b.f.x), lerp3(t01, t11, b.f.x), b.f.y);
}

// A fragment's paint colour: the vertex colour, its rgb times the paint texture at uv when
// the triangle has one. Rust: `paint_color`.
fn paint_color(c: vec4<f32>, uv: vec2<f32>, texture: u32) -> vec4<f32> {
    if texture == NO_TEXTURE {
        return c;
    }
    let s = sample_paint(paint_info(texture), uv);
    return vec4<f32>(c.x * s.x, c.y * s.y, c.z * s.z, c.w);
}

// Cel shading: four bands of n_dot_l (strict `>`, tested in order; NaN gets the last band).
// Rust: `geometry::cel`.
fn cel(n_dot_l: f32, base: vec3<f32>, thresholds: vec3<f32>, scales: vec4<f32>) -> vec3<f32> {
    var scale = scales[3];
    if !is_nan(n_dot_l) && n_dot_l > thresholds[0] {
        scale = scales[0];
    } else if !is_nan(n_dot_l) && n_dot_l > thresholds[1] {
        scale = scales[1];
    } else if !is_nan(n_dot_l) && n_dot_l > thresholds[2] {
        scale = scales[2];
    }
    return clamp01_3(vec3<f32>(base.x * scale, base.y * scale, base.z * scale));
}

// Ink shading: the silhouette (n_dot_v near 0) darkest, the interior from dark grey to white
// with the light. Rust: `geometry::ink`.
fn ink(n_dot_l: f32, n_dot_v: f32, ink_color: vec3<f32>, silhouette_width: f32, ink_darkness: f32) -> vec3<f32> {
    let darkness = clamp01(ink_darkness);
    let interior = lerp(1.0 - darkness, 1.0, clamp01(n_dot_l));
    let eps = 1e-6;
    let width = select(eps, silhouette_width, !is_nan(silhouette_width) && silhouette_width > eps);
    let t = clamp01(abs(n_dot_v) / width);
    let rim = t * t * (3.0 - 2.0 * t);
    let tone = interior * rim;
    return clamp01_3(lerp3(clamp01_3(ink_color), vec3<f32>(1.0, 1.0, 1.0), tone));
}

// One fragment: N = normalize_or(normal, (0,0,1)), n_dot_l = L·N; base = lerp(paint,
// vertex rgb, vertex alpha); ink also uses V = normalize_or(−position, (0,0,1)).
// Rust: `geometry::shade`.
fn shade(normal: vec3<f32>, position: vec3<f32>, vertex_color: vec4<f32>) -> vec3<f32> {
    let fallback = vec3<f32>(0.0, 0.0, 1.0);
    let n = normalize_or(normal, fallback);
    let n_dot_l = dot3(geo.light, n);
    let base = lerp3(geo.color, vertex_color.rgb, clamp01(vertex_color.a));
    if geo.style == STYLE_INK {
        let v = normalize_or(vec3<f32>(-position.x, -position.y, -position.z), fallback);
        return ink(n_dot_l, dot3(n, v), base, geo.silhouette_width, geo.ink_darkness);
    }
    return cel(n_dot_l, base, geo.cel_thresholds, geo.cel_scales);
}

struct GBufferOut {
    // Shaded colour (target: the intermediate format).
    @location(0) color: vec4<f32>,
    // xyz: the interpolated view-space normal; w: 1 (coverage). Rgba32Float.
    @location(1) normal: vec4<f32>,
    // xyz: the interpolated view-space position; w: the fragment depth. Rgba32Float.
    @location(2) position: vec4<f32>,
}

// The full geometry pass: colour plus the buffers the CPU re-shades.
@fragment
fn fs_main(in: VertexOut) -> GBufferOut {
    var out: GBufferOut;
    out.color = vec4<f32>(shade(in.normal, in.position, paint_color(in.color, in.uv, in.texture)), 1.0);
    out.normal = vec4<f32>(in.normal, 1.0);
    out.position = vec4<f32>(in.position, in.clip.z);
    return out;
}

// The geometry pass when only the colour is needed (the default; cheaper).
@fragment
fn fs_color(in: VertexOut) -> @location(0) vec4<f32> {
    return vec4<f32>(shade(in.normal, in.position, paint_color(in.color, in.uv, in.texture)), 1.0);
}

struct ObjectOut {
    // Shaded colour (target: the intermediate format).
    @location(0) color: vec4<f32>,
    // xyz: the interpolated object-space position; w: 1 (coverage). Rgba32Float.
    @location(1) object: vec4<f32>,
}

// The geometry pass for `--pigment-space object`: colour plus the object-space position.
@fragment
fn fs_object(in: VertexOut) -> ObjectOut {
    var out: ObjectOut;
    out.color = vec4<f32>(shade(in.normal, in.position, paint_color(in.color, in.uv, in.texture)), 1.0);
    out.object = vec4<f32>(in.object, 1.0);
    return out;
}

struct GBufferObjectOut {
    @location(0) color: vec4<f32>,
    @location(1) normal: vec4<f32>,
    @location(2) position: vec4<f32>,
    // xyz: the interpolated object-space position; w: 1 (coverage). Rgba32Float.
    @location(3) object: vec4<f32>,
}

// The full G-buffer (as `fs_main`) plus the object-space position.
@fragment
fn fs_main_object(in: VertexOut) -> GBufferObjectOut {
    var out: GBufferObjectOut;
    out.color = vec4<f32>(shade(in.normal, in.position, paint_color(in.color, in.uv, in.texture)), 1.0);
    out.normal = vec4<f32>(in.normal, 1.0);
    out.position = vec4<f32>(in.position, in.clip.z);
    out.object = vec4<f32>(in.object, 1.0);
    return out;
}

// The control draw, after the colour draw, over its depth buffer (test `Equal`, no write):
// the control slot of the fragment that won each pixel. Target: r8uint, cleared to 0.
@fragment
fn fs_control(in: VertexOut) -> @location(0) u32 {
    return in.control;
}

// The depth draw, on devices that cannot render to r32float (GL), like the control draw:
// the depth of the fragment that won each pixel split over an rgba16float image, which the
// passes binding `depth` read as r + g (bleeding.wgsl's `depth_at`) where other devices copy
// the depth buffer (depth.wgsl). r = the depth cut to a half float's 11 significant bits (its
// low 13 mantissa bits cleared; exact in a half float from 2^-14 up), g = the rest (below
// 2^-11 of the depth), which the target rounds to a half float: r + g is within 2^-22 of the
// depth. Cleared to (1, 0, 0, 1), the depth buffer's clear.
@fragment
fn fs_depth_split(in: VertexOut) -> @location(0) vec4<f32> {
    let z = in.clip.z;
    let hi = bitcast<f32>(bitcast<u32>(z) & 0xffffe000u);
    return vec4<f32>(hi, z - hi, 0.0, 1.0);
}

// The uv draw, when the G-buffer is written for a textured mesh, like the control draw: the
// interpolated uv of the fragment that won each pixel, z its texture (−1: none), w = 1
// (coverage). Rgba32Float, cleared to 0.
@fragment
fn fs_uv(in: VertexOut) -> @location(0) vec4<f32> {
    return vec4<f32>(in.uv, select(f32(in.texture), -1.0, in.texture == NO_TEXTURE), 1.0);
}
