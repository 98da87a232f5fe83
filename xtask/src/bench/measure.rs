//! Timing: the scene ([`Scene`]), frames rendered round-robin ([`measure_interleaved`]),
//! one configuration's [`TimingRow`], and the scaling series ([`ScalePoint`]).

use std::time::Instant;

use anyhow::Result;
use inkwash_gpu::{EdgeNeighbours, FusedKernel, GpuContext, GpuRenderer, IntermediateFormat, Timings, Variant};
use inkwash_math::raster::{RasterParams, Triangles};
use inkwash_math::Params;
use serde::{Deserialize, Serialize};

use super::config::Config;

/// Timing of one configuration on one scene, from its own renderer's `--timings`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TimingRow {
    /// Per pass: (name, median ms).
    pub passes: Vec<(String, f64)>,
    /// Every step after the geometry, up to and including the write of the 8-bit output
    /// (`--timings`' `post_median_ms`).
    pub post_ms: f64,
    /// Of which the output conversion (float → rgba8), where it runs as a step of its own.
    pub output_ms: f64,
    /// The geometry pass.
    pub geometry_ms: f64,
    /// GPU frame time (first pass start to last pass end).
    pub frame_ms: f64,
    /// Wall clock per `render` call (submit, wait, readback).
    pub wall_ms: f64,
    /// The copy floor of the same run (`copy_floor_median_ms`: `Rgba8Unorm` → `Rgba8Unorm`).
    pub floor_ms: f64,
}

impl TimingRow {
    fn from_timings(t: &Timings, wall_ms: f64) -> TimingRow {
        let get = |n: &str| t.pass(n).map_or(0.0, |p| p.median_ms);
        let passes: Vec<(String, f64)> = t
            .passes
            .iter()
            .filter(|p| p.runs > 0)
            .map(|p| (p.name.clone(), p.median_ms))
            .collect();
        TimingRow {
            passes,
            post_ms: t.post_median_ms,
            output_ms: get("output"),
            geometry_ms: get("geometry"),
            frame_ms: t.frame_median_ms,
            wall_ms,
            floor_ms: t.copy_floor_median_ms.unwrap_or(f64::NAN),
        }
    }

    /// Post passes as a ratio to the copy floor.
    pub fn post_ratio(&self) -> f64 {
        self.post_ms / self.floor_ms
    }
}

/// A scaling measurement.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ScalePoint {
    /// `multipass` / `fused-split`.
    pub series: String,
    /// Width × height or triangles.
    pub x: f64,
    /// Label of x.
    pub label: String,
    /// Frame (GPU) ms.
    pub frame_ms: f64,
    /// Geometry ms.
    pub geometry_ms: f64,
    /// Copy floor ms.
    pub floor_ms: f64,
}

/// A mesh with its camera at a size.
pub struct Scene {
    mesh: inkwash_scene::Mesh,
}

impl Scene {
    /// The Newell teapot at `subdivisions`.
    pub fn teapot(subdivisions: u32) -> Scene {
        Scene {
            mesh: inkwash_scene::teapot(subdivisions),
        }
    }

    /// Its triangles.
    pub fn triangles(&self) -> Triangles<'_> {
        self.mesh.triangles()
    }

    /// Triangle count.
    pub fn triangle_count(&self) -> usize {
        self.mesh.indices.len() / 3
    }

    /// The framed camera, with the distance multiplied by `distance` (1 = framed).
    pub fn camera(&self, w: u32, h: u32, distance: f32) -> RasterParams {
        let aspect = w as f32 / h as f32;
        let mut cam = inkwash_scene::framed_camera(&self.mesh, aspect);
        cam.distance *= distance;
        cam.far *= distance;
        RasterParams {
            view: cam.view().as_dmat4(),
            proj: cam.proj(aspect).as_dmat4(),
            width: w,
            height: h,
            cull_back_faces: true,
        }
    }
}

/// Renders `frames` frames with every renderer in turn (after 2 warm-up frames each) and
/// returns each one's timings and its wall clock per frame.
pub fn measure_interleaved(
    renderers: &mut [GpuRenderer],
    scene: &Scene,
    raster: &RasterParams,
    params: &Params,
    frames: u32,
) -> Result<Vec<TimingRow>> {
    let textures = inkwash_math::texture::ProceduralTextures::tile(params.seed);
    for r in renderers.iter_mut() {
        for _ in 0..2 {
            r.render(scene.triangles(), raster, params, &textures)?;
        }
        r.reset_timings();
    }
    let mut wall = vec![Vec::new(); renderers.len()];
    for _ in 0..frames {
        for (i, r) in renderers.iter_mut().enumerate() {
            let start = Instant::now();
            r.render(scene.triangles(), raster, params, &textures)?;
            wall[i].push(start.elapsed().as_secs_f64() * 1e3);
        }
    }
    Ok(renderers
        .iter()
        .zip(&wall)
        .map(|(r, wv)| TimingRow::from_timings(&r.timings(), median(wv)))
        .collect())
}

/// The median (NaN for none); see [`inkwash_gpu::timing::median`].
pub(super) fn median(v: &[f64]) -> f64 {
    inkwash_gpu::timing::median(v).unwrap_or(f64::NAN)
}

/// Frame time against resolution: the default configuration `default_cfg` and the fused
/// split kernel (rgba16float), round-robin, at each size.
///
/// # Errors
/// A render failure.
pub fn resolution_scaling(
    ctx: &GpuContext,
    teapot: &Scene,
    wc: &Params,
    default_cfg: Config,
    quick: bool,
    frames: u32,
) -> Result<Vec<ScalePoint>> {
    let mut resolution = Vec::new();
    let sizes: &[(u32, u32)] = if quick {
        &[(512, 512), (1280, 720), (1920, 1080)]
    } else {
        &[(512, 512), (1280, 720), (1920, 1080), (3840, 2160)]
    };
    for &(w, h) in sizes {
        let cams = teapot.camera(w, h, 1.0);
        let series = [
            default_cfg,
            Config {
                variant: Variant::Fused,
                kernel: FusedKernel::Split,
                format: IntermediateFormat::Rgba16Float,
                edge: EdgeNeighbours::Eight,
            },
        ];
        let mut rs: Vec<GpuRenderer> = series
            .iter()
            .map(|c| GpuRenderer::new(ctx, c.options()))
            .collect::<Result<_, _>>()?;
        let t = measure_interleaved(&mut rs, teapot, &cams, wc, frames.min(8))?;
        for (c, tr) in series.iter().zip(t) {
            resolution.push(ScalePoint {
                series: c.key(),
                x: f64::from(w * h),
                label: format!("{w}×{h}"),
                frame_ms: tr.frame_ms,
                geometry_ms: tr.geometry_ms,
                floor_ms: tr.floor_ms,
            });
        }
    }
    Ok(resolution)
}

/// Frame time against triangle count: the default configuration `default_cfg` at 1280×720,
/// the teapot at each subdivision.
///
/// # Errors
/// A render failure.
pub fn triangle_scaling(
    ctx: &GpuContext,
    wc: &Params,
    default_cfg: Config,
    quick: bool,
    frames: u32,
) -> Result<Vec<ScalePoint>> {
    let mut triangles = Vec::new();
    let subdivisions: &[u32] = if quick { &[12, 40] } else { &[12, 40, 125] };
    for &n in subdivisions {
        let scene = Scene::teapot(n);
        let cams = scene.camera(1280, 720, 1.0);
        let mut rs = [GpuRenderer::new(ctx, default_cfg.options())?];
        let t = measure_interleaved(&mut rs, &scene, &cams, wc, frames.min(6))?.remove(0);
        triangles.push(ScalePoint {
            series: default_cfg.key(),
            x: scene.triangle_count() as f64,
            label: format!("{} triangles", scene.triangle_count()),
            frame_ms: t.frame_ms,
            geometry_ms: t.geometry_ms,
            floor_ms: t.floor_ms,
        });
    }
    Ok(triangles)
}
