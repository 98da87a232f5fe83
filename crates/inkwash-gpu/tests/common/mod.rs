//! Shared helpers of the GPU tests: fixed inputs, scenes, and comparison with stated
//! tolerances.
#![allow(dead_code, missing_docs)]

use inkwash_gpu::{GpuContext, GpuFrame, GpuRenderer, IntermediateFormat, RenderOptions};
use inkwash_math::image::Image;
use inkwash_math::raster::{RasterParams, Triangles};
use inkwash_math::reference::{Frame, Textures};
use inkwash_math::registry::CpuFloat;
use inkwash_math::texture::ProceduralTextures;
use inkwash_math::{Params, Style};
use inkwash_scene::{Mesh, OrbitCamera};

/// A deterministic xorshift generator for fixed test inputs.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1)
    }
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        self.0 = x;
        x
    }
    /// Uniform in [0, 1).
    pub fn f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// A random-ish colour image with exact 0s, exact 1s, pure white pixels and smooth areas
/// (so edges are both present and absent): [`inkwash_math::image::test_pattern`].
pub fn test_image(width: u32, height: u32, seed: u64) -> Image<[f32; 3]> {
    inkwash_math::image::test_pattern(width, height, seed)
}

/// The tolerance of one GPU pass's output against the f32 CPU mirror on identical inputs,
/// per intermediate format (absolute, per channel):
///
/// - `rgba32float`: 2.1e-6 (the shaders run the same f32 operations in the same order; what
///   is left is the GPU's freedom to contract a·b + c into an FMA and to use a division
///   within 2.5 ULP). Mesa lavapipe 22.3.6 bounds it: 2.01e-6 measured, the pigment pass of
///   `passes.rs`' "extreme" set, whose β of 30 and −12 amplify one rounding of the magnified
///   turbulence's bilinear weights about 3.4 times through eq. 3.1–3.2.
/// - `rgba16float`: half-float rounding of the result, 2^-11 relative to values ≤ 1
///   (≤ 4.9e-4), plus the f32 allowance.
/// - `rgba8unorm`: the unorm conversion rounds to nearest, ≤ 0.5/255, plus the f32 allowance
///   (the bound stated is 1/255 to allow a conversion that rounds either way at exact ties).
pub fn pass_tolerance(format: IntermediateFormat) -> f32 {
    match format {
        IntermediateFormat::Rgba32Float => 2.1e-6,
        IntermediateFormat::Rgba16Float => 4.9e-4 + 2.1e-6,
        IntermediateFormat::Rgba8Unorm => 1.0 / 255.0 + 2.1e-6,
    }
}

/// The extra allowance of passes that resample the colour image at a computed position
/// (wobble, and fused which contains it): the GPU may contract `q + o·size` into one FMA,
/// moving the sample point by up to 1 ULP of the texel coordinate (< max(W, H) + 1), which
/// moves each of the two bilinear weights by as much: 2 ULP of the coordinate, times a colour
/// difference ≤ 1.
pub fn resample_allowance(width: u32, height: u32) -> f32 {
    let c = (width.max(height) + 1) as f32;
    let ulp = f32::from_bits(c.to_bits() + 1) - c;
    2.0 * ulp
}

/// Statistics of a per-texel comparison.
#[derive(Debug, Default, Clone, Copy)]
pub struct Diff {
    pub max: f32,
    pub mean: f64,
    pub worst: (u32, u32),
    pub over: usize,
}

/// Compares RGB images texel by texel (`exclude(x, y)` texels are not counted).
pub fn compare(gpu: &Image<[f32; 3]>, cpu: &Image<[f32; 3]>, tol: f32, exclude: impl Fn(u32, u32) -> bool) -> Diff {
    assert_eq!((gpu.width, gpu.height), (cpu.width, cpu.height));
    let mut d = Diff::default();
    let mut sum = 0f64;
    let mut n = 0usize;
    for y in 0..gpu.height {
        for x in 0..gpu.width {
            if exclude(x, y) {
                continue;
            }
            let (g, c) = (gpu.get(x, y), cpu.get(x, y));
            for k in 0..3 {
                let e = (g[k] - c[k]).abs();
                let e = if e.is_nan() { f32::INFINITY } else { e };
                sum += f64::from(e);
                n += 1;
                if e > d.max {
                    d.max = e;
                    d.worst = (x, y);
                }
                if e > tol {
                    d.over += 1;
                }
            }
        }
    }
    d.mean = if n > 0 { sum / n as f64 } else { 0.0 };
    d
}

/// A UV sphere of radius 1 at the origin, `rings × segments`, CCW from outside, with unit
/// normals and colour alpha 0 (paint colour).
pub fn sphere_mesh() -> Mesh {
    inkwash_scene::sphere(24, 48)
}

/// The teapot at a modest tessellation.
pub fn teapot_mesh() -> Mesh {
    inkwash_scene::teapot(8)
}

pub fn triangles(m: &Mesh) -> Triangles<'_> {
    m.triangles()
}

/// The raster parameters of `cam` at `width × height`.
fn raster_params(cam: &OrbitCamera, aspect: f32, width: u32, height: u32, cull_back_faces: bool) -> RasterParams {
    RasterParams {
        view: cam.view().as_dmat4(),
        proj: cam.proj(aspect).as_dmat4(),
        width,
        height,
        cull_back_faces,
    }
}

/// A framed camera (3/4 view) for `mesh` at `width × height`.
pub fn camera(mesh: &Mesh, width: u32, height: u32, cull: bool) -> RasterParams {
    let aspect = width as f32 / height as f32;
    raster_params(&inkwash_scene::framed_camera(mesh, aspect), aspect, width, height, cull)
}

/// A camera that shows `mesh` small (about `fraction` of the screen's width).
pub fn far_camera(mesh: &Mesh, width: u32, height: u32, distance_factor: f32) -> RasterParams {
    let aspect = width as f32 / height as f32;
    let mut cam = inkwash_scene::framed_camera(mesh, aspect);
    cam.distance *= distance_factor;
    cam.far *= distance_factor;
    raster_params(&cam, aspect, width, height, true)
}

/// The renderer with `opts` (which must be valid on `ctx`).
pub fn renderer(ctx: &GpuContext, opts: RenderOptions) -> GpuRenderer {
    GpuRenderer::new(ctx, opts).unwrap()
}

/// The default renderer but for its intermediate format.
pub fn format_renderer(ctx: &GpuContext, format: IntermediateFormat) -> GpuRenderer {
    renderer(
        ctx,
        RenderOptions {
            intermediate_format: format,
            ..Default::default()
        },
    )
}

/// One GPU frame of `mesh` (which must render).
pub fn render(
    r: &mut GpuRenderer,
    mesh: &Mesh,
    raster: &RasterParams,
    params: &Params,
    textures: &ProceduralTextures,
) -> GpuFrame {
    r.render(triangles(mesh), raster, params, textures).unwrap()
}

/// The CPU reference frame of `mesh` in `F`, with the same textures as the GPU's.
pub fn cpu_render<F: CpuFloat>(
    mesh: &Mesh,
    raster: &RasterParams,
    params: &Params,
    textures: &ProceduralTextures,
) -> Frame<F> {
    inkwash_math::reference::render::<F>(triangles(mesh), raster, params, &Textures::from_procedural(textures))
}

/// Both styles, each with the parameters `params_of` gives it and `width × height` textures
/// of their seed.
pub fn styles(width: u32, height: u32, params_of: fn(Style) -> Params) -> Vec<(Style, Params, ProceduralTextures)> {
    [Style::Watercolour, Style::Ink]
        .into_iter()
        .map(|style| {
            let params = params_of(style);
            (style, params, ProceduralTextures::generate(width, height, params.seed))
        })
        .collect()
}

/// The fixed inputs of a post pass: a `width × height` test image and procedural textures
/// (as generated and as the CPU mirror reads them).
pub struct PostInputs {
    pub input: Image<[f32; 3]>,
    pub textures: ProceduralTextures,
    pub tex: Textures<f32>,
}

impl PostInputs {
    /// `test_image(width, height, seed)` and textures of `texture_size` from `texture_seed`.
    pub fn new(width: u32, height: u32, seed: u64, texture_size: (u32, u32), texture_seed: u64) -> Self {
        let textures = ProceduralTextures::generate(texture_size.0, texture_size.1, texture_seed);
        PostInputs {
            input: test_image(width, height, seed),
            tex: Textures::from_procedural(&textures),
            textures,
        }
    }
}

/// RGB float image of an 8-bit output.
pub fn rgb_of(img: &image::RgbaImage) -> Image<[f32; 3]> {
    Image::from_fn(img.width(), img.height(), |x, y| {
        let p = img.get_pixel(x, y).0;
        [p[0] as f32 / 255.0, p[1] as f32 / 255.0, p[2] as f32 / 255.0]
    })
}

/// Writes an RGB float image as PNG (for looking at failures).
pub fn save_rgb(img: &Image<[f32; 3]>, path: &str) {
    let out = image::RgbImage::from_fn(img.width, img.height, |x, y| {
        let c = img.get(x, y);
        image::Rgb(c.map(inkwash_math::reference::to_unorm8))
    });
    let _ = out.save(path);
}

/// `p` with every post pass on: each parameter with an identity value that is at it (a
/// pass off by default, such as granulation) moved to the middle of its range.
pub fn every_pass_on(mut p: inkwash_math::Params) -> inkwash_math::Params {
    use inkwash_math::params::{ParamMut, PARAMS};
    for info in PARAMS {
        if let (Some(id), Some(on), ParamMut::F32(v)) = (info.identity, info.switched_on(), info.key.value_mut(&mut p))
        {
            if *v == id {
                *v = on;
            }
        }
    }
    p
}
