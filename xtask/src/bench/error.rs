//! Error measurement: each variant's 8-bit `stylize` output against the f64 reference
//! (`post_process::<f64>`) on the same inputs, the threshold-ambiguous texels
//! ([`THRESHOLD_BAND`]), and the synthetic input images ([`prop_image`], [`photo_image`]).

use anyhow::Result;
use inkwash_gpu::{GpuContext, GpuRenderer};
use inkwash_math::image::Image;
use inkwash_math::post::PostParams;
use inkwash_math::reference::{post_process, render, Textures};
use inkwash_math::texture::ProceduralTextures;
use inkwash_math::{Params, Style};
use serde::{Deserialize, Serialize};

use super::config::Config;
use super::measure::Scene;

/// Texels whose f64 edge measure is within this of the threshold are threshold-ambiguous.
pub const THRESHOLD_BAND: f64 = 1e-3;

/// Error of one configuration against the f64 reference.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct ErrorRow {
    /// Max abs error per channel over all texels, in LSB (1/255).
    pub max_lsb: f64,
    /// Mean abs error, in LSB.
    pub mean_lsb: f64,
    /// Max abs error over the texels that are not threshold-ambiguous, in LSB.
    pub max_unambiguous_lsb: f64,
    /// Fraction of texels that are threshold-ambiguous.
    pub ambiguous_fraction: f64,
}

/// A prop-style image: exact 0s and 1s, pure white, magenta, gradients and noise
/// ([`inkwash_math::image::test_pattern`]).
pub fn prop_image(width: u32, height: u32, seed: u64) -> Image<[f32; 3]> {
    inkwash_math::image::test_pattern(width, height, seed)
}

/// A photo-like image: a sky gradient, soft hills, a sun, a few shapes with shading, and
/// mild noise (deterministic).
pub fn photo_image(width: u32, height: u32) -> Image<[f32; 3]> {
    let (w, h) = (width as f32, height as f32);
    Image::from_fn(width, height, |x, y| {
        let (u, v) = (x as f32 / w, y as f32 / h);
        let mut c = [0.45 + 0.4 * v, 0.6 + 0.3 * v, 0.95 - 0.1 * v];
        let hill = 0.62 + 0.08 * (u * 9.0).sin() + 0.04 * (u * 23.0 + 1.0).sin();
        if v > hill {
            let t = (v - hill) * 3.0;
            c = [0.2 + 0.2 * t, 0.45 - 0.1 * t, 0.15 + 0.05 * t];
        }
        let (dx, dy) = (u - 0.78, (v - 0.22) * h / w);
        if dx * dx + dy * dy < 0.004 {
            c = [1.0, 0.93, 0.7];
        }
        let (bx, by) = (u - 0.3, (v - 0.58) * h / w);
        let rr = bx * bx + by * by;
        if rr < 0.012 {
            let s = 1.0 - rr / 0.012;
            c = [0.7 * s + 0.1, 0.15 * s + 0.05, 0.1];
        }
        if (0.5..0.62).contains(&u) && (0.45..0.7).contains(&v) {
            let s = 0.5 + 0.5 * ((u - 0.5) / 0.12);
            c = [0.35 * s, 0.3 * s, 0.5 * s + 0.2];
        }
        let n = (((x.wrapping_mul(73_856_093) ^ y.wrapping_mul(19_349_663)) % 1000) as f32 / 1000.0 - 0.5) * 0.03;
        c.map(|k| (k + n).clamp(0.0, 1.0))
    })
}

/// The error inputs: (name, image, params).
fn error_inputs(quick: bool) -> Vec<(String, Image<[f32; 3]>, Params)> {
    let (w, h) = if quick { (240, 160) } else { (480, 320) };
    let mut v = Vec::new();
    let teapot = Scene::teapot(inkwash_scene::DEFAULT_TEAPOT_SUBDIVISIONS);
    for style in [Style::Watercolour, Style::Ink] {
        let params = Params::for_style(style);
        let tex = ProceduralTextures::tile(params.seed);
        let frame = render::<f64>(
            teapot.triangles(),
            &teapot.camera(w, h, 1.0),
            &params,
            &Textures::from_procedural(&tex),
        );
        let geometry = frame.geometry.map(|c| c.map(|k| k as f32));
        v.push((format!("teapot-{}", style.name()), geometry, params));
    }
    for (i, seed) in [7u64, 21].into_iter().enumerate() {
        let style = if i == 0 { Style::Watercolour } else { Style::Ink };
        v.push((
            format!("prop-{seed}"),
            prop_image(97, 61, seed),
            Params::for_style(style),
        ));
    }
    v.push(("photo".into(), photo_image(w, h), Params::for_style(Style::Watercolour)));
    v
}

/// Max/mean error of `gpu` (8-bit) against `cpu` (f64, before quantisation), and the
/// threshold-ambiguous texels of `wobbled64` (the f64 wobbled image) under `p`.
fn compare(
    gpu: &image::RgbaImage,
    cpu: &Image<[f64; 3]>,
    wobbled64: &Image<[f64; 3]>,
    p: &PostParams<f64>,
    acc: &mut ErrAcc,
) {
    for y in 0..cpu.height {
        for x in 0..cpu.width {
            let ambiguous = !inkwash_math::registry::EDGE.is_identity(p) && {
                let mut n = [[0f64; 3]; 3];
                for dy in -1i32..=1 {
                    for dx in -1i32..=1 {
                        n[(dy + 1) as usize][(dx + 1) as usize] =
                            inkwash_math::intensity(wobbled64.load_clamped(x as i32 + dx, y as i32 + dy));
                    }
                }
                (inkwash_math::edge_measure(n) - p.edge_threshold).abs() <= THRESHOLD_BAND
            };
            let g = gpu.get_pixel(x, y).0;
            let c = cpu.get(x, y);
            acc.texels += 1;
            if ambiguous {
                acc.ambiguous += 1;
            }
            for k in 0..3 {
                let e = (f64::from(g[k]) / 255.0 - c[k]).abs() * 255.0;
                acc.sum += e;
                acc.n += 1;
                acc.max = acc.max.max(e);
                if !ambiguous {
                    acc.max_unambiguous = acc.max_unambiguous.max(e);
                }
            }
        }
    }
}

#[derive(Default)]
struct ErrAcc {
    max: f64,
    max_unambiguous: f64,
    sum: f64,
    n: u64,
    texels: u64,
    ambiguous: u64,
}

impl ErrAcc {
    fn row(&self) -> ErrorRow {
        ErrorRow {
            max_lsb: self.max,
            mean_lsb: self.sum / self.n.max(1) as f64,
            max_unambiguous_lsb: self.max_unambiguous,
            ambiguous_fraction: self.ambiguous as f64 / self.texels.max(1) as f64,
        }
    }
}

/// The f64 references of the error inputs.
pub(super) struct Reference {
    /// The input's name.
    pub(super) name: String,
    input: Image<[f32; 3]>,
    params: Params,
    textures: std::sync::Arc<ProceduralTextures>,
    out64: Image<[f64; 3]>,
    wobbled64: Image<[f64; 3]>,
}

/// The f64 references of every error input, its parameters changed by `tweak`.
pub(super) fn references(quick: bool, tweak: impl Fn(&mut Params)) -> Vec<Reference> {
    error_inputs(quick)
        .into_iter()
        .map(|(name, input, mut params)| {
            tweak(&mut params);
            let textures = ProceduralTextures::tile(params.seed);
            let input64 = input.map(|c| c.map(f64::from));
            let post = post_process::<f64>(&input64, &Textures::from_procedural(&textures), &params);
            Reference {
                name,
                input,
                params,
                textures,
                wobbled64: post.get("wobble").clone(),
                out64: post.output,
            }
        })
        .collect()
}

/// The error of `cfg` against the references.
pub(super) fn error_of(ctx: &GpuContext, cfg: &Config, refs: &[Reference]) -> Result<ErrorRow> {
    let mut r = GpuRenderer::new(ctx, cfg.options())?;
    let mut acc = ErrAcc::default();
    for rf in refs {
        let f = r.stylize(&rf.input, &rf.params, &rf.textures)?;
        compare(
            &f.output,
            &rf.out64,
            &rf.wobbled64,
            &PostParams::<f64>::new(&rf.params),
            &mut acc,
        );
    }
    Ok(acc.row())
}
