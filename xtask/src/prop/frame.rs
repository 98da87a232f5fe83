//! The whole frame, CPU reference (`inkwash_math::reference::render`, f32) against the GPU
//! (`GpuRenderer::render`, in every intermediate format, the default path's first,
//! multipass and fused), on
//! the teapot and every shared model (`../shared/models/*.obj`), both styles, default
//! parameters. Compared with FLIP (nv-flip, through [`crate::golden::compare`]) plus a
//! per-channel absolute-error histogram.
//!
//! Pass by pass the GPU matches the mirror (the other properties); what is left here is
//! rasterisation: the GPU's fixed-point rasteriser and the CPU's f32 edge functions may
//! disagree about coverage of a silhouette pixel, and the wobble and edge detector spread
//! such a pixel over a few neighbours. Hence a perceptual bound plus a histogram bound, not
//! a per-texel one. The thresholds ([`F32_BOUNDS`], [`F16_BOUNDS`], and [`UNORM8_BOUNDS`] for 8-bit
//! intermediates) are stated for Mesa lavapipe 22.3.6 (llvmpipe,
//! Vulkan) with the measured values next to them.

use std::path::PathBuf;

use inkwash_engine::pipeline::Scene;
use inkwash_gpu::{FusedKernel, IntermediateFormat, Variant};
use inkwash_math::reference::{render, to_unorm8, Textures};
use inkwash_math::texture::ProceduralTextures;
use inkwash_math::{Params, Style};

use super::Gpu;
use crate::golden::compare::{self, bucket_label, Metrics, HISTOGRAM_BUCKETS};

/// The bounds a frame is held to, per intermediate format ([`bounds`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Largest FLIP mean.
    pub flip_mean: f64,
    /// Largest FLIP 99th percentile.
    pub flip_p99: f64,
    /// Largest fraction of channel values more than 2/255 off.
    pub over_2: f64,
    /// Largest fraction of channel values more than 31/255 off (a whole coverage flip on a
    /// high-contrast silhouette).
    pub over_32: f64,
}

/// The rgba32float bounds (the default format). Mesa lavapipe 22.3.6 (llvmpipe, Vulkan),
/// 192×144, over the teapot and the shared models in both styles and both variants, with the
/// default textures at their fixed 1024 tile and the turbulence read magnified (22 Dec
/// 2026): FLIP mean ≤ 0.00060 measured, p99 ≤ 0.0075, over 2 LSB ≤ 0.077%, over 31 LSB
/// ≤ 0.022% (all the ogre in ink, multipass: silhouette pixels the two rasterisers cover
/// differently, which the defaults' bleeding and ink diffusion then spread over their
/// reach), each bound the measured figure rounded up at its printed place.
pub const F32_BOUNDS: Bounds = Bounds {
    flip_mean: 0.00061,
    flip_p99: 0.0076,
    over_2: 0.00078,
    over_32: 0.00023,
};

/// The rgba16float bounds: as rgba32float, with every intermediate rounded to half floats,
/// whose step near the paper's 0.87 to 0.97 is 1/8 LSB, so one pixel in ten of the tinted
/// sheet rounds to the other 8-bit value. The same scenes: FLIP mean ≤ 0.01089 measured,
/// p99 ≤ 0.0278, over 2 LSB ≤ 0.089%, over 31 LSB ≤ 0.033% (all the ogre in ink,
/// multipass), each rounded up at its printed place.
pub const F16_BOUNDS: Bounds = Bounds {
    flip_mean: 0.0109,
    flip_p99: 0.0279,
    over_2: 0.0009,
    over_32: 0.00034,
};

/// The rgba8unorm bounds: every intermediate rounded to 8 bits, against the f32 reference,
/// so the error adds up pass by pass and a rounded edge measure or blank-paper test can flip
/// a decision. The same scenes: FLIP mean ≤ 0.00508 measured (fandisk in watercolour,
/// multipass), p99 ≤ 0.0508, over 31 LSB ≤ 0.083% (the bunny in ink, multipass), over 2 LSB
/// ≤ 0.140% (the ogre in ink, multipass: edge decisions flipped by the rounding along the
/// silhouette band), each rounded up at its printed place.
pub const UNORM8_BOUNDS: Bounds = Bounds {
    flip_mean: 0.00509,
    flip_p99: 0.0509,
    over_2: 0.00141,
    over_32: 0.00084,
};

/// The bounds of a frame rendered with `format` intermediates.
pub fn bounds(format: IntermediateFormat) -> Bounds {
    match format {
        IntermediateFormat::Rgba8Unorm => UNORM8_BOUNDS,
        IntermediateFormat::Rgba16Float => F16_BOUNDS,
        IntermediateFormat::Rgba32Float => F32_BOUNDS,
    }
}

/// The scenes: the teapot, and with `models` every `.obj` in the shared models directory.
///
/// # Errors
/// With `models`, a directory that cannot be read or holds no `.obj` (the check would
/// otherwise shrink to the teapot without a word; `--no-models` asks for that).
pub fn scenes(models: bool) -> Result<Vec<(String, String)>, String> {
    let mut v = vec![("teapot".to_string(), "teapot".to_string())];
    if models {
        let dir = crate::paths::shared_models();
        let mut objs: Vec<PathBuf> = std::fs::read_dir(&dir)
            .map_err(|e| {
                format!(
                    "{}: {e} (the shared models; --no-models checks the teapot only)",
                    dir.display()
                )
            })?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "obj"))
            .collect();
        if objs.is_empty() {
            return Err(format!(
                "{}: no .obj files (the shared models; --no-models checks the teapot only)",
                dir.display()
            ));
        }
        objs.sort();
        for p in objs {
            let name = p
                .file_stem()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_default();
            v.push((name, p.display().to_string()));
        }
    }
    Ok(v)
}

/// The intermediate formats the frames are rendered in: every one, the default path's
/// first (a failure there is the one users would see).
pub fn formats() -> Vec<IntermediateFormat> {
    let default = inkwash_gpu::RenderOptions::default().intermediate_format;
    let mut v = vec![default];
    v.extend(IntermediateFormat::ALL.into_iter().filter(|&f| f != default));
    v
}

/// One scene × style × variant's result.
pub struct FrameResult {
    /// `teapot watercolour multipass rgba32float`.
    pub name: String,
    /// The intermediate format it was rendered in (the per-format counts).
    pub format: IntermediateFormat,
    /// The metrics (CPU as the expected image).
    pub metrics: Metrics,
    /// Fraction of channel values > 2 LSB off.
    pub over_2: f64,
    /// Fraction of channel values > 31 LSB off.
    pub over_32: f64,
    /// The bounds violated (empty: pass).
    pub violations: Vec<String>,
}

impl FrameResult {
    /// One summary line.
    pub fn line(&self) -> String {
        format!(
            "{:<34} flip mean {:.5} p99 {:.4}  >2 LSB {:.3}%  >31 LSB {:.3}%  max {:.0}",
            self.name,
            self.metrics.flip_mean,
            self.metrics.flip_p99,
            100.0 * self.over_2,
            100.0 * self.over_32,
            self.metrics.max_abs
        )
    }

    /// The histogram, one row per channel.
    pub fn histogram(&self) -> String {
        let mut s = format!("    {:<4}", "");
        for i in 0..HISTOGRAM_BUCKETS.len() {
            s += &format!(" {:>8}", bucket_label(i));
        }
        for (c, row) in ["R", "G", "B"].iter().zip(&self.metrics.histogram) {
            s += &format!("\n    {c:<4}");
            for n in row {
                s += &format!(" {n:>8}");
            }
        }
        s
    }
}

fn over(m: &Metrics, min_err: u8) -> f64 {
    let mut n = 0u64;
    let mut total = 0u64;
    for row in &m.histogram {
        for (i, &count) in row.iter().enumerate() {
            total += count;
            // Bucket i holds errors (HISTOGRAM_BUCKETS[i-1], HISTOGRAM_BUCKETS[i]].
            let lo = if i == 0 { 0 } else { HISTOGRAM_BUCKETS[i - 1] + 1 };
            if lo > min_err {
                n += count;
            }
        }
    }
    if total == 0 {
        0.0
    } else {
        n as f64 / total as f64
    }
}

/// Renders one scene on both sides and compares.
pub fn check_scene(gpu: &mut Gpu, name: &str, spec: &str, size: (u32, u32)) -> Result<Vec<FrameResult>, String> {
    let (w, h) = size;
    let scene = Scene::load(spec, w, h).map_err(|e| format!("{name}: {e:#}"))?;
    let mut out = Vec::new();
    for style in [Style::Watercolour, Style::Ink] {
        let params = Params::for_style(style);
        let textures = ProceduralTextures::tile(params.seed);
        let cpu = render::<f32>(
            scene.triangles(),
            &scene.raster,
            &params,
            &Textures::from_procedural(&textures),
        );
        let cpu8 = image::RgbImage::from_fn(w, h, |x, y| image::Rgb(cpu.output().get(x, y).map(to_unorm8)));
        for (format, variant) in formats()
            .into_iter()
            .flat_map(|f| [Variant::Multipass, Variant::Fused].map(move |v| (f, v)))
        {
            let r = gpu
                .renderer_with(format, variant, FusedKernel::default())
                .map_err(|e| format!("renderer: {e:#}"))?;
            let frame = r
                .render(scene.triangles(), &scene.raster, &params, &textures)
                .map_err(|e| format!("{name}: GPU render: {e}"))?;
            let gpu8 = image::DynamicImage::ImageRgba8(frame.output).into_rgb8();
            let (metrics, _) = compare::compare(&cpu8, &gpu8);
            let (over_2, over_32) = (over(&metrics, 2), over(&metrics, 31));
            let b = bounds(format);
            let mut violations = Vec::new();
            if metrics.flip_mean > b.flip_mean {
                violations.push(format!("flip mean {:.5} > {}", metrics.flip_mean, b.flip_mean));
            }
            if metrics.flip_p99 > b.flip_p99 {
                violations.push(format!("flip p99 {:.4} > {}", metrics.flip_p99, b.flip_p99));
            }
            if over_2 > b.over_2 {
                violations.push(format!(
                    "{:.3}% of channel values > 2 LSB off (max {:.2}%)",
                    100.0 * over_2,
                    100.0 * b.over_2
                ));
            }
            if over_32 > b.over_32 {
                violations.push(format!(
                    "{:.3}% of channel values > 31 LSB off (max {:.2}%)",
                    100.0 * over_32,
                    100.0 * b.over_32
                ));
            }
            out.push(FrameResult {
                name: format!("{name} {} {} {}", style.name(), variant.name(), format.name()),
                format,
                metrics,
                over_2,
                over_32,
                violations,
            });
        }
    }
    Ok(out)
}
