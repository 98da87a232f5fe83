//! `cargo xtask bench`: run time against error for every pipeline variant, the issue's
//! targets, scaling with resolution and triangle count, regression tracking against a saved
//! baseline, and a peer (OpenCV's `cv2.stylization`) measured side by side.
//!
//! Writes `target/bench/`:
//! - `report.md`, `report.json`: the adapter, the time-vs-error table (Pareto front marked),
//!   the targets with their measured figures, the scaling tables, the peer ratio;
//! - `time_vs_error.png`: ratio to the copy floor against max error, one point per variant;
//! - `scaling.png`: frame time against resolution, and against triangle count;
//! - `baselines/NAME.json` with `--save-baseline NAME`.
//!
//! **Timing rules.** The machines are shared and noisy, so every time is reported as a ratio
//! to the copy floor (`copy_floor_median_ms`: a full-screen `textureLoad` copy at the same size
//! and intermediate format) measured in the same run right after each frame, and the
//! configurations compared with each other render their frames round-robin (one frame each,
//! in turn), so load changes hit them alike. Absolute milliseconds are reported too, but are
//! only indicative.
//!
//! **Error rules.** Each variant's `stylize` output (8-bit) is compared with the f64 CPU
//! reference `inkwash_math::reference::post_process::<f64>` on the same inputs (the f64
//! reference's own geometry images of fixed scenes, prop-style images with exact 0s, 1s and
//! white, and a photo-like image), so rasterisation differences stay out of it. Texels where
//! the f64 edge measure lies within [`THRESHOLD_BAND`] of the edge threshold are
//! *threshold-ambiguous*: an error far below one LSB in the wobbled intensities may take the
//! edge decision the other way there. They are counted, and the max is reported both over
//! all texels and over the rest.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use inkwash_gpu::{
    EdgeNeighbours, FusedKernel, GpuContext, GpuRenderer, IntermediateFormat, RenderOptions, Timings, Variant,
};
use inkwash_math::image::Image;
use inkwash_math::post::PostParams;
use inkwash_math::raster::{RasterParams, Triangles};
use inkwash_math::reference::{post_process, render, Textures};
use inkwash_math::texture::ProceduralTextures;
use inkwash_math::{Params, Style};
use serde::{Deserialize, Serialize};

/// Texels whose f64 edge measure is within this of the threshold are threshold-ambiguous.
pub const THRESHOLD_BAND: f64 = 1e-3;

/// A pass whose ratio to the copy floor grew by more than this fraction is a regression.
pub const REGRESSION: f64 = 0.10;

/// What `cargo xtask bench` does.
#[derive(Clone, Debug)]
pub struct Options {
    /// Output directory (`target/bench`).
    pub out: PathBuf,
    /// Fewer frames and no 4K / 1M-triangle cases (a quick look; still a real measurement).
    pub quick: bool,
    /// Frames timed per configuration (after 2 warm-up frames).
    pub frames: u32,
    /// Save this run as `baselines/NAME.json`.
    pub save_baseline: Option<String>,
    /// Compare with `baselines/NAME.json`.
    pub baseline: Option<String>,
    /// Run the OpenCV peer comparison (needs `python3` with `cv2`).
    pub peer: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            out: crate::paths::target_dir().join("bench"),
            quick: false,
            frames: 12,
            save_baseline: None,
            baseline: None,
            peer: true,
        }
    }
}

/// One pipeline variant of the table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Config {
    /// Multipass or fused.
    pub variant: Variant,
    /// The fused kernel (ignored for multipass).
    pub kernel: FusedKernel,
    /// Intermediate format.
    pub format: IntermediateFormat,
    /// The edge measure.
    pub edge: EdgeNeighbours,
}

impl Config {
    /// `multipass/rgba16float`, `fused-split/rgba32float`, `…/4-edge`.
    pub fn key(&self) -> String {
        let base = match self.variant {
            Variant::Multipass => format!("multipass/{}", self.format.name()),
            Variant::Fused => format!("fused-{}/{}", self.kernel.name(), self.format.name()),
        };
        match self.edge {
            EdgeNeighbours::Eight => base,
            EdgeNeighbours::Four => base + "/4-edge",
        }
    }

    fn options(&self) -> RenderOptions {
        RenderOptions {
            variant: self.variant,
            fused_kernel: self.kernel,
            intermediate_format: self.format,
            edge_neighbours: self.edge,
            measure_copy_floor: true,
            ..RenderOptions::default()
        }
    }

    /// The default path: `RenderOptions::default()`.
    pub fn is_default(&self) -> bool {
        let d = RenderOptions::default();
        self.variant == d.variant
            && self.format == d.intermediate_format
            && self.edge == d.edge_neighbours
            && (self.variant == Variant::Multipass || self.kernel == d.fused_kernel)
    }
}

/// Every configuration of the table, in order.
pub fn configs() -> Vec<Config> {
    let c = |variant, kernel, format, edge| Config {
        variant,
        kernel,
        format,
        edge,
    };
    let (eight, four) = (EdgeNeighbours::Eight, EdgeNeighbours::Four);
    let mut v = Vec::new();
    for format in IntermediateFormat::ALL {
        v.push(c(Variant::Multipass, FusedKernel::default(), format, eight));
    }
    for kernel in [FusedKernel::Split, FusedKernel::Compute] {
        for format in IntermediateFormat::ALL {
            v.push(c(Variant::Fused, kernel, format, eight));
        }
    }
    for format in [IntermediateFormat::Rgba8Unorm, IntermediateFormat::Rgba16Float] {
        v.push(c(Variant::Multipass, FusedKernel::default(), format, four));
        v.push(c(Variant::Fused, FusedKernel::Split, format, four));
    }
    v.push(c(
        Variant::Fused,
        FusedKernel::Fragment,
        IntermediateFormat::Rgba16Float,
        eight,
    ));
    v
}

/// Timing of one configuration on one scene, from its own renderer's `--timings`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TimingRow {
    /// Per pass: (name, median ms).
    pub passes: Vec<(String, f64)>,
    /// Post passes (everything after the geometry, except the output conversion), summed.
    pub post_ms: f64,
    /// The output conversion (float → rgba8).
    pub output_ms: f64,
    /// The geometry pass.
    pub geometry_ms: f64,
    /// GPU frame time (first pass start to last pass end).
    pub frame_ms: f64,
    /// Wall clock per `render` call (submit, wait, readback).
    pub wall_ms: f64,
    /// The copy floor of the same run.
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
        let post_ms = ["wobble", "edge", "pigment", "paper", "fused.wobble", "fused"]
            .iter()
            .map(|n| get(n))
            .sum();
        TimingRow {
            passes,
            post_ms,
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

/// One row of the time-vs-error table.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Row {
    /// [`Config::key`].
    pub key: String,
    /// The default path.
    pub default: bool,
    /// Timing on the teapot, watercolour, 1920×1080.
    pub timing: TimingRow,
    /// Error against the f64 reference.
    pub error: ErrorRow,
    /// On the Pareto front of (post ratio, max error).
    pub pareto: bool,
}

/// A target of the issue, as measured.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Target {
    /// `1`, `2`, `3a`, …
    pub id: String,
    /// What it asks.
    pub goal: String,
    /// What was measured.
    pub measured: String,
    /// Met?
    pub met: bool,
    /// When not met: the measured figure over the goal's bound (e.g. 1.55 = 1.55× too slow,
    /// or 1.55× the error allowed); for 3c the passes rerun over the one allowed.
    #[serde(default)]
    pub misses_by: Option<f64>,
}

impl Target {
    /// A target whose figure is `value` against the bound `bound` (met when `value ≤ bound`);
    /// `measured` gets "misses by X×" appended when it is not met.
    fn bounded(id: &str, goal: &str, measured: String, value: f64, bound: f64) -> Target {
        let met = value <= bound;
        let misses_by = (!met).then(|| value / bound);
        let measured = match misses_by {
            Some(x) => format!("{measured}; **misses by {x:.2}×**"),
            None => measured,
        };
        Target {
            id: id.into(),
            goal: goal.into(),
            measured,
            met,
            misses_by,
        }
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

/// The peer comparison.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Peer {
    /// `inkwash stylize` in-process (upload, post chain, readback), median wall ms.
    pub inkwash_ms: f64,
    /// The `inkwash stylize` binary end to end (PNG in, PNG out), median wall ms, if run.
    pub inkwash_cli_ms: Option<f64>,
    /// `cv2.stylization`, median wall ms.
    pub opencv_ms: f64,
    /// OpenCV version.
    pub opencv_version: String,
    /// opencv / inkwash (in-process).
    pub ratio: f64,
}

/// Everything `report.json` holds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Report {
    /// The adapter (`--timings` form).
    pub adapter: String,
    /// Quick mode.
    pub quick: bool,
    /// Frames per configuration.
    pub frames: u32,
    /// The table.
    pub rows: Vec<Row>,
    /// The targets.
    pub targets: Vec<Target>,
    /// Scaling with resolution.
    pub resolution: Vec<ScalePoint>,
    /// Scaling with triangle count.
    pub triangles: Vec<ScalePoint>,
    /// Peer, when run.
    pub peer: Option<Peer>,
    /// Why the peer was not run (`--no-peer`, OpenCV missing, …), when it was not.
    #[serde(default)]
    pub peer_skipped: Option<String>,
    /// Regressions against the baseline (empty when none was given).
    pub regressions: Vec<String>,
    /// The baseline compared with.
    pub baseline: Option<String>,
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
        Triangles {
            positions: &self.mesh.positions,
            normals: &self.mesh.normals,
            colors: &self.mesh.colors,
            indices: &self.mesh.indices,
        }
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
    let (w, h) = (raster.width, raster.height);
    let mut textures = Vec::new();
    for r in renderers.iter_mut() {
        let t = r.procedural_textures(w, h, params.seed);
        for _ in 0..2 {
            r.render(scene.triangles(), raster, params, &t)?;
        }
        r.reset_timings();
        textures.push(t);
    }
    let mut wall = vec![Vec::new(); renderers.len()];
    for _ in 0..frames {
        for (i, r) in renderers.iter_mut().enumerate() {
            let start = Instant::now();
            r.render(scene.triangles(), raster, params, &textures[i])?;
            wall[i].push(start.elapsed().as_secs_f64() * 1e3);
        }
    }
    Ok(renderers
        .iter()
        .zip(&wall)
        .map(|(r, wv)| TimingRow::from_timings(&r.timings(), median(wv)))
        .collect())
}

fn median(v: &[f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

/// A prop-style image: exact 0s and 1s, pure white, magenta, gradients and noise.
pub fn prop_image(width: u32, height: u32, seed: u64) -> Image<[f32; 3]> {
    let mut state = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    let mut rnd = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32
    };
    Image::from_fn(width, height, |x, y| {
        let r = rnd();
        match (x + 3 * y) % 11 {
            0 => [0.0, 0.0, 0.0],
            1 => [1.0, 1.0, 1.0],
            2 => [1.0, 0.0, 1.0],
            3 | 4 => {
                let v = (x as f32 / width as f32 + y as f32 / height as f32) * 0.5;
                [v, 0.5 * v, 1.0 - v]
            }
            _ => [r, rnd(), if r > 0.9 { 1.0 } else { rnd() }],
        }
    })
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
        let tex = ProceduralTextures::generate(w, h, params.seed);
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
            let ambiguous = !p.edge_is_identity() && {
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
struct Reference {
    name: String,
    input: Image<[f32; 3]>,
    params: Params,
    textures: ProceduralTextures,
    out64: Image<[f64; 3]>,
    wobbled64: Image<[f64; 3]>,
}

fn references(quick: bool) -> Vec<Reference> {
    error_inputs(quick)
        .into_iter()
        .map(|(name, input, params)| {
            let textures = ProceduralTextures::generate(input.width, input.height, params.seed);
            let input64 = input.map(|c| c.map(f64::from));
            let post = post_process::<f64>(&input64, &Textures::from_procedural(&textures), &params);
            Reference {
                name,
                input,
                params,
                textures,
                out64: post.paper,
                wobbled64: post.wobble,
            }
        })
        .collect()
}

fn error_of(ctx: &GpuContext, cfg: &Config, refs: &[Reference]) -> Result<ErrorRow> {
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

/// Marks the rows on the Pareto front of (post ratio, max error over the unambiguous
/// texels): no other row is at least as good in both and better in one.
pub fn mark_pareto(rows: &mut [Row]) {
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (r.timing.post_ratio(), r.error.max_unambiguous_lsb))
        .collect();
    for (i, row) in rows.iter_mut().enumerate() {
        let (t, e) = pts[i];
        row.pareto = !pts
            .iter()
            .enumerate()
            .any(|(j, &(t2, e2))| j != i && t2 <= t && e2 <= e && (t2 < t || e2 < e));
    }
}

/// Runs the whole benchmark and writes the report.
///
/// # Errors
/// No GPU adapter, a render failure, or an unwritable output directory.
pub fn run(opts: &Options) -> Result<Report> {
    let ctx = GpuContext::new().context("cargo xtask bench needs a GPU adapter (lavapipe: see README)")?;
    let adapter = ctx.adapter_report().to_string();
    eprintln!("bench: adapter {adapter}");
    std::fs::create_dir_all(&opts.out).with_context(|| format!("creating {}", opts.out.display()))?;
    let frames = if opts.quick { opts.frames.min(5) } else { opts.frames };
    let configs: Vec<Config> = configs()
        .into_iter()
        .filter(|c| ctx.supports_format(c.format))
        .collect();

    // The table: timing at 1920×1080 (round-robin), error against f64.
    let teapot = Scene::teapot(inkwash_scene::DEFAULT_TEAPOT_SUBDIVISIONS);
    let wc = Params::for_style(Style::Watercolour);
    let (bw, bh) = (1920, 1080);
    let raster = teapot.camera(bw, bh, 1.0);
    eprintln!(
        "bench: timing {} configurations at {bw}×{bh}, {frames} frames each",
        configs.len()
    );
    let fast: Vec<&Config> = configs
        .iter()
        .filter(|c| c.kernel != FusedKernel::Fragment || c.variant == Variant::Multipass)
        .collect();
    let mut renderers: Vec<GpuRenderer> = fast
        .iter()
        .map(|c| GpuRenderer::new(&ctx, c.options()))
        .collect::<Result<_, _>>()?;
    let mut timings = measure_interleaved(&mut renderers, &teapot, &raster, &wc, frames)?;
    drop(renderers);
    // The fragment fused kernel is an order of magnitude slower: fewer frames, alone.
    for c in configs
        .iter()
        .filter(|c| c.variant == Variant::Fused && c.kernel == FusedKernel::Fragment)
    {
        let mut r = [GpuRenderer::new(&ctx, c.options())?];
        timings.push(measure_interleaved(&mut r, &teapot, &raster, &wc, frames.min(3))?.remove(0));
    }
    let ordered: Vec<Config> = fast
        .iter()
        .map(|c| **c)
        .chain(
            configs
                .iter()
                .copied()
                .filter(|c| c.variant == Variant::Fused && c.kernel == FusedKernel::Fragment),
        )
        .collect();
    eprintln!("bench: errors against the f64 reference");
    let refs = references(opts.quick);
    let mut rows = Vec::new();
    for (cfg, timing) in ordered.iter().zip(timings) {
        let error = error_of(&ctx, cfg, &refs)?;
        rows.push(Row {
            key: cfg.key(),
            default: cfg.is_default(),
            timing,
            error,
            pareto: false,
        });
    }
    mark_pareto(&mut rows);

    let mut targets = Vec::new();
    // Target 1.
    let fastest = rows
        .iter()
        .min_by(|a, b| a.timing.post_ratio().total_cmp(&b.timing.post_ratio()))
        .context("no rows")?;
    let default = rows.iter().find(|r| r.default).context("no default row")?;
    // The fastest row whose error is within target 4's bound (the 4-neighbour edge measure
    // is an approximation far outside it).
    let fastest_exact = rows
        .iter()
        .filter(|r| r.error.max_unambiguous_lsb <= 1.0)
        .min_by(|a, b| a.timing.post_ratio().total_cmp(&b.timing.post_ratio()));
    targets.push(Target::bounded(
        "1",
        "watercolour post passes at 1920×1080 ≤ 3× copy floor (fastest variant)",
        format!(
            "fastest {}: {:.2}× ({:.1} ms, floor {:.1} ms); fastest within 1 LSB {}; default {}: {:.2}× ({:.1} ms, floor {:.1} ms); output conversion excluded ({:.2}× / {:.2}×)",
            fastest.key,
            fastest.timing.post_ratio(),
            fastest.timing.post_ms,
            fastest.timing.floor_ms,
            fastest_exact.map_or("none".to_string(), |r| format!("{}: {:.2}×", r.key, r.timing.post_ratio())),
            default.key,
            default.timing.post_ratio(),
            default.timing.post_ms,
            default.timing.floor_ms,
            fastest.timing.output_ms / fastest.timing.floor_ms,
            default.timing.output_ms / default.timing.floor_ms,
        ),
        fastest.timing.post_ratio(),
        3.0,
    ));

    // Target 2: 1280×720 frame rate, default and the fastest configuration.
    eprintln!("bench: 1280×720 frame rate");
    let r720 = teapot.camera(1280, 720, 1.0);
    let fastest_cfg = *ordered
        .iter()
        .find(|c| c.key() == fastest.key)
        .context("fastest config")?;
    let default_cfg = *ordered.iter().find(|c| c.is_default()).context("default config")?;
    let mut pair = [
        GpuRenderer::new(&ctx, default_cfg.options())?,
        GpuRenderer::new(&ctx, fastest_cfg.options())?,
    ];
    let t720 = measure_interleaved(&mut pair, &teapot, &r720, &wc, frames)?;
    let fps = |t: &TimingRow| 1000.0 / t.frame_ms;
    let best_fps = fps(&t720[0]).max(fps(&t720[1]));
    targets.push(Target::bounded(
        "2",
        "teapot watercolour 1280×720 ≥ 60 fps on lavapipe, geometry included",
        format!(
            "default {}: {:.1} fps (GPU frame {:.1} ms: geometry {:.1}, post {:.1}, output {:.1}; wall {:.1} ms incl. readback); fastest {}: {:.1} fps (GPU frame {:.1} ms, wall {:.1} ms); copy floor {:.1} ms",
            default_cfg.key(),
            fps(&t720[0]),
            t720[0].frame_ms,
            t720[0].geometry_ms,
            t720[0].post_ms,
            t720[0].output_ms,
            t720[0].wall_ms,
            fastest_cfg.key(),
            fps(&t720[1]),
            t720[1].frame_ms,
            t720[1].wall_ms,
            t720[0].floor_ms,
        ),
        // As frame times: 60 fps is 16.7 ms.
        1000.0 / best_fps,
        1000.0 / 60.0,
    ));
    drop(pair);

    // Target 3a: identity.
    eprintln!("bench: skipping");
    let identity = wc.with_identity_post();
    let mut one = [GpuRenderer::new(
        &ctx,
        RenderOptions {
            measure_copy_floor: true,
            ..RenderOptions::default()
        },
    )?];
    let ti = measure_interleaved(&mut one, &teapot, &r720, &identity, frames)?.remove(0);
    let bound = ti.geometry_ms + 1.2 * ti.floor_ms;
    targets.push(Target::bounded(
        "3a",
        "every effect at identity: frame ≤ geometry + 1.2× copy floor",
        format!(
            "1280×720: frame {:.1} ms vs geometry {:.1} + 1.2 × floor {:.1} = {:.1} ms (post passes run: {:.1} ms; output {:.1} ms)",
            ti.frame_ms, ti.geometry_ms, ti.floor_ms, bound, ti.post_ms, ti.output_ms
        ),
        ti.frame_ms,
        bound,
    ));
    // Target 3b: a small object.
    let small = teapot.camera(1280, 720, 1.5);
    let mut regions = [
        GpuRenderer::new(
            &ctx,
            RenderOptions {
                measure_copy_floor: true,
                ..RenderOptions::default()
            },
        )?,
        GpuRenderer::new(
            &ctx,
            RenderOptions {
                measure_copy_floor: true,
                painted_region: false,
                ..RenderOptions::default()
            },
        )?,
    ];
    let tex720 = regions[0].procedural_textures(1280, 720, wc.seed);
    let cover = regions[0]
        .render(teapot.triangles(), &small, &wc, &tex720)?
        .report
        .region
        .map_or(0.0, |r| {
            f64::from((r[2] - r[0]) * (r[3] - r[1])) / f64::from(1280 * 720)
        });
    let ts = measure_interleaved(&mut regions, &teapot, &small, &wc, frames)?;
    let frac = ts[0].post_ms / ts[1].post_ms;
    targets.push(Target::bounded(
        "3b",
        "object covering ~20% of the screen: post passes ≤ 35% of the full-screen passes",
        format!(
            "painted region {:.1}% of 1280×720: post {:.1} ms vs {:.1} ms full-screen = {:.1}% (output {:.1} vs {:.1} ms)",
            100.0 * cover,
            ts[0].post_ms,
            ts[1].post_ms,
            100.0 * frac,
            ts[0].output_ms,
            ts[1].output_ms
        ),
        frac,
        0.35,
    ));
    drop(regions);
    // Target 3c: the graph's dependency tracking.
    let mut reuse = GpuRenderer::new(
        &ctx,
        RenderOptions {
            reuse_outputs: true,
            ..RenderOptions::default()
        },
    )?;
    reuse.render(teapot.triangles(), &r720, &wc, &tex720)?;
    reuse.reset_counters();
    let changed = Params {
        paper_strength: wc.paper_strength * 0.5 + 0.1,
        ..wc
    };
    let f = reuse.render(teapot.triangles(), &r720, &changed, &tex720)?;
    let ran: Vec<&str> = f
        .report
        .ran
        .iter()
        .copied()
        .filter(|p| inkwash_math::PASSES.contains(p))
        .collect();
    targets.push(Target::bounded(
        "3c",
        "changing only the paper strength reruns only the paper pass (counted)",
        format!(
            "passes rerun: {:?}; reused: {:?}; counters: paper runs {}, edge runs {}, geometry runs {}",
            ran,
            f.report.reused,
            reuse.counters().runs("paper"),
            reuse.counters().runs("edge"),
            reuse.counters().runs("geometry")
        ),
        // Passes rerun over the one allowed; any pass other than paper is a miss.
        if ran == ["paper"] { 1.0 } else { ran.len().max(2) as f64 },
        1.0,
    ));
    drop(reuse);

    // Target 4.
    targets.push(Target::bounded(
        "4",
        "default path max error ≤ 1/255 against the f64 reference (threshold-ambiguous texels excluded)",
        format!(
            "default {}: max {:.2} LSB over all texels; {:.2} LSB excluding the {:.3}% threshold-ambiguous texels (|edge measure − threshold| ≤ {THRESHOLD_BAND:e} in f64); mean {:.3} LSB. Inputs: {}",
            default.key,
            default.error.max_lsb,
            default.error.max_unambiguous_lsb,
            100.0 * default.error.ambiguous_fraction,
            default.error.mean_lsb,
            refs.iter().map(|r| r.name.as_str()).collect::<Vec<_>>().join(", ")
        ),
        default.error.max_unambiguous_lsb,
        1.0,
    ));

    // Scaling.
    eprintln!("bench: scaling");
    let mut resolution = Vec::new();
    let sizes: &[(u32, u32)] = if opts.quick {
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
            .map(|c| GpuRenderer::new(&ctx, c.options()))
            .collect::<Result<_, _>>()?;
        let t = measure_interleaved(&mut rs, &teapot, &cams, &wc, frames.min(8))?;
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
    let mut triangles = Vec::new();
    let subdivisions: &[u32] = if opts.quick { &[12, 40] } else { &[12, 40, 125] };
    for &n in subdivisions {
        let scene = Scene::teapot(n);
        let cams = scene.camera(1280, 720, 1.0);
        let mut rs = [GpuRenderer::new(&ctx, default_cfg.options())?];
        let t = measure_interleaved(&mut rs, &scene, &cams, &wc, frames.min(6))?.remove(0);
        triangles.push(ScalePoint {
            series: default_cfg.key(),
            x: scene.triangle_count() as f64,
            label: format!("{} triangles", scene.triangle_count()),
            frame_ms: t.frame_ms,
            geometry_ms: t.geometry_ms,
            floor_ms: t.floor_ms,
        });
    }

    let (peer, peer_skipped) = if opts.peer {
        eprintln!("bench: peer (cv2.stylization)");
        match peer(&ctx, &opts.out) {
            Ok(p) => (Some(p), None),
            Err(e) => {
                let why = format!("{e:#}");
                eprintln!("bench: peer skipped: {why}");
                (None, Some(why))
            }
        }
    } else {
        (None, Some("--no-peer".to_string()))
    };

    let mut report = Report {
        adapter,
        quick: opts.quick,
        frames,
        rows,
        targets,
        resolution,
        triangles,
        peer,
        peer_skipped,
        regressions: Vec::new(),
        baseline: opts.baseline.clone(),
    };
    let baselines = opts.out.join("baselines");
    if let Some(name) = &opts.baseline {
        let path = baselines.join(format!("{name}.json"));
        let old: Report = serde_json::from_str(
            &std::fs::read_to_string(&path).with_context(|| format!("reading baseline {}", path.display()))?,
        )
        .with_context(|| format!("parsing baseline {}", path.display()))?;
        report.regressions = regressions(&old, &report);
    }
    write_report(&report, &opts.out)?;
    if let Some(name) = &opts.save_baseline {
        std::fs::create_dir_all(&baselines)?;
        let path = baselines.join(format!("{name}.json"));
        std::fs::write(&path, serde_json::to_string_pretty(&report)?)?;
        eprintln!("bench: saved baseline {}", path.display());
    }
    Ok(report)
}

/// Passes more than [`REGRESSION`] slower, as ratios to each run's copy floor.
pub fn regressions(old: &Report, new: &Report) -> Vec<String> {
    let mut out = Vec::new();
    for row in &new.rows {
        let Some(o) = old.rows.iter().find(|r| r.key == row.key) else {
            continue;
        };
        let old_passes: BTreeMap<&str, f64> = o.timing.passes.iter().map(|(n, ms)| (n.as_str(), *ms)).collect();
        for (name, ms) in &row.timing.passes {
            let Some(&oms) = old_passes.get(name.as_str()) else {
                continue;
            };
            let (nr, or) = (ms / row.timing.floor_ms, oms / o.timing.floor_ms);
            if nr > or * (1.0 + REGRESSION) {
                out.push(format!(
                    "{} {name}: {nr:.2}× copy floor, was {or:.2}× (+{:.0}%)",
                    row.key,
                    100.0 * (nr / or - 1.0)
                ));
            }
        }
    }
    out
}

/// The peer comparison: `inkwash stylize` (in-process and the release binary, when built)
/// against `cv2.stylization` on the same 1920×1080 photo-like image.
fn peer(ctx: &GpuContext, out: &Path) -> Result<Peer> {
    let dir = out.join("peer");
    std::fs::create_dir_all(&dir)?;
    let img = photo_image(1920, 1080);
    let png = dir.join("photo.png");
    image::RgbImage::from_fn(1920, 1080, |x, y| {
        image::Rgb(img.get(x, y).map(inkwash_math::reference::to_unorm8))
    })
    .save(&png)?;
    // The stylize input is what the PNG decodes to.
    let input = Image::from_fn(1920, 1080, |x, y| {
        img.get(x, y)
            .map(|c| f32::from(inkwash_math::reference::to_unorm8(c)) / 255.0)
    });
    let params = Params::for_style(Style::Watercolour);
    let mut r = GpuRenderer::new(ctx, RenderOptions::default())?;
    let tex = r.procedural_textures(1920, 1080, params.seed);
    r.stylize(&input, &params, &tex)?;
    let mut ms = Vec::new();
    for _ in 0..5 {
        let start = Instant::now();
        r.stylize(&input, &params, &tex)?;
        ms.push(start.elapsed().as_secs_f64() * 1e3);
    }
    let inkwash_ms = median(&ms);
    let cli = crate::paths::target_dir().join("release").join("inkwash");
    let inkwash_cli_ms = if cli.exists() {
        let mut v = Vec::new();
        for _ in 0..3 {
            let start = Instant::now();
            let st = std::process::Command::new(&cli)
                .args(["stylize"])
                .arg(&png)
                .arg("-o")
                .arg(dir.join("inkwash.png"))
                .args(["--backend", "gpu"])
                .status()?;
            if !st.success() {
                bail!("{} stylize failed", cli.display());
            }
            v.push(start.elapsed().as_secs_f64() * 1e3);
        }
        Some(median(&v))
    } else {
        None
    };
    let script = crate::paths::root().join("crates/inkwash-gpu/benches/peer.py");
    let o = match std::process::Command::new("python3")
        .arg(&script)
        .arg(&png)
        .arg(dir.join("opencv.png"))
        .output()
    {
        Ok(o) => o,
        Err(e) => bail!("cannot run python3 ({e}); the peer needs python3 with `pip install opencv-python-headless`"),
    };
    if o.status.code() == Some(peer_py::NO_OPENCV) {
        bail!("OpenCV is missing: python3 cannot import cv2 (`pip install opencv-python-headless`)");
    }
    if !o.status.success() {
        bail!(
            "{} failed: {}",
            script.display(),
            String::from_utf8_lossy(&o.stderr).trim()
        );
    }
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).context("peer.py output")?;
    let opencv_ms = v["median_ms"].as_f64().context("peer.py: median_ms")?;
    Ok(Peer {
        inkwash_ms,
        inkwash_cli_ms,
        opencv_ms,
        opencv_version: v["opencv"].as_str().unwrap_or("?").to_string(),
        ratio: opencv_ms / inkwash_ms,
    })
}

/// What `benches/peer.py` promises.
mod peer_py {
    /// Its exit status when `import cv2` fails.
    pub const NO_OPENCV: i32 = 3;
}

fn fmt_lsb(x: f64) -> String {
    format!("{x:.2}")
}

/// Writes `report.md`, `report.json` and the two plots.
///
/// # Errors
/// Unwritable files.
pub fn write_report(r: &Report, out: &Path) -> Result<()> {
    std::fs::write(out.join("report.json"), serde_json::to_string_pretty(r)?)?;
    let mut md = String::new();
    md += "# inkwash benchmark\n\n";
    md += &format!(
        "Adapter: **{}**. {} frames per configuration after 2 warm-up frames, configurations rendered round-robin; every time also as a ratio to the copy floor of the same renderer in the same run (a full-screen `textureLoad` copy at the same size and intermediate format). GPU times from timestamp queries.{}\n\n",
        r.adapter,
        r.frames,
        if r.quick { " **Quick mode.**" } else { "" }
    );
    md += "## Run time against error\n\n";
    md += "Teapot, watercolour, 1920×1080. *post* = the post passes (wobble, edge, pigment, paper, or fused), without the float→rgba8 output conversion. Error: the 8-bit output of `stylize` against `post_process::<f64>` on the same inputs, in LSB (1/255); *ambiguous* = texels whose f64 edge measure is within 1e-3 of the threshold. ★ = Pareto front of (post ×floor, max error over the unambiguous texels). **bold** = the default path.\n\n";
    md += "| variant | post ms | ×floor | output ms | frame ms | floor ms | max err (LSB) | max err, unambiguous | mean err | ambiguous | Pareto |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|:-:|\n";
    for row in &r.rows {
        let name = if row.default {
            format!("**{}**", row.key)
        } else {
            row.key.clone()
        };
        md += &format!(
            "| {name} | {:.1} | {:.2} | {:.1} | {:.1} | {:.1} | {} | {} | {:.3} | {:.3}% | {} |\n",
            row.timing.post_ms,
            row.timing.post_ratio(),
            row.timing.output_ms,
            row.timing.frame_ms,
            row.timing.floor_ms,
            fmt_lsb(row.error.max_lsb),
            fmt_lsb(row.error.max_unambiguous_lsb),
            row.error.mean_lsb,
            100.0 * row.error.ambiguous_fraction,
            if row.pareto { "★" } else { "" }
        );
    }
    md += "\nPer pass (median ms, ×floor):\n\n";
    for row in &r.rows {
        md += &format!(
            "- {}: {}\n",
            row.key,
            row.timing
                .passes
                .iter()
                .map(|(n, ms)| format!("{n} {ms:.1} ({:.2}×)", ms / row.timing.floor_ms))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    md += "\n![time vs error](time_vs_error.png)\n\n## Targets\n\n| # | target | measured | met |\n|---|---|---|:-:|\n";
    for t in &r.targets {
        md += &format!(
            "| {} | {} | {} | {} |\n",
            t.id,
            t.goal,
            t.measured,
            match (t.met, t.misses_by) {
                (true, _) => "yes".to_string(),
                (false, Some(x)) => format!("**no** ({x:.2}×)"),
                (false, None) => "**no**".to_string(),
            }
        );
    }
    md += "\n## Scaling\n\n| series | size | frame ms | geometry ms | copy floor ms |\n|---|---|---:|---:|---:|\n";
    for p in r.resolution.iter().chain(&r.triangles) {
        md += &format!(
            "| {} | {} | {:.1} | {:.1} | {:.1} |\n",
            p.series, p.label, p.frame_ms, p.geometry_ms, p.floor_ms
        );
    }
    md += "\n![scaling](scaling.png)\n\n## Peer\n\n";
    match &r.peer {
        Some(p) => {
            md += &format!(
                "`inkwash stylize` (watercolour, GPU, in-process: upload, post chain, readback) on a 1920×1080 photo-like image: {:.1} ms{}; OpenCV {} `cv2.stylization` on the same image: {:.1} ms. **Ratio (OpenCV / inkwash): {:.2}×.**\n",
                p.inkwash_ms,
                p.inkwash_cli_ms
                    .map(|c| format!(" (the `inkwash stylize` binary end to end, PNG decode and encode included: {c:.1} ms)"))
                    .unwrap_or_default(),
                p.opencv_version,
                p.opencv_ms,
                p.ratio
            );
        }
        None => {
            md += &format!(
                "peer skipped: {} (the peer is `crates/inkwash-gpu/benches/peer.py`: `python3` with `pip install opencv-python-headless`).\n",
                r.peer_skipped.as_deref().unwrap_or("not run")
            )
        }
    }
    md += "\n## Regressions\n\n";
    match &r.baseline {
        None => md += "No baseline given (`--baseline NAME`).\n",
        Some(b) if r.regressions.is_empty() => {
            md += &format!("Against baseline `{b}`: no pass more than 10% slower (as a ratio to the copy floor).\n")
        }
        Some(b) => {
            md += &format!("Against baseline `{b}`, more than 10% slower as a ratio to the copy floor:\n\n");
            for x in &r.regressions {
                md += &format!("- {x}\n");
            }
        }
    }
    md += "\nReproduce: `cargo xtask bench` (`--quick`, `--save-baseline NAME`, `--baseline NAME`, `--no-peer`); criterion benches: `cargo bench -p inkwash-gpu`.\n";
    std::fs::write(out.join("report.md"), md)?;
    plots(r, out)?;
    Ok(())
}

fn plots(r: &Report, out: &Path) -> Result<()> {
    use plotters::prelude::*;
    static FONT: std::sync::Once = std::sync::Once::new();
    FONT.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, epaint_default_fonts::UBUNTU_LIGHT);
    });
    {
        let path = out.join("time_vs_error.png");
        let root = BitMapBackend::new(&path, (1200, 650)).into_drawing_area();
        root.fill(&WHITE)?;
        let (plot, legend) = root.split_horizontally(820);
        let xmax = r.rows.iter().map(|x| x.timing.post_ratio()).fold(1.0f64, f64::max) * 1.1;
        let err = |x: &Row| x.error.max_unambiguous_lsb.max(0.1);
        let ymax = r.rows.iter().map(err).fold(1.0f64, f64::max) * 2.0;
        let mut chart = ChartBuilder::on(&plot)
            .caption(
                "run time against error (teapot watercolour 1920×1080)",
                ("sans-serif", 22),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..xmax, (0.1..ymax).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("post passes / copy floor (same run)")
            .y_desc("max error vs f64, unambiguous texels (LSB, log)")
            .draw()?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, 1.0), (xmax, 1.0)],
            BLACK.mix(0.4).stroke_width(1),
        )))?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(3.0, 0.1), (3.0, ymax)],
            BLACK.mix(0.4).stroke_width(1),
        )))?;
        for (i, row) in r.rows.iter().enumerate() {
            let p = (row.timing.post_ratio(), err(row));
            let color = if row.pareto { RED } else { BLUE };
            chart.draw_series(std::iter::once(Circle::new(p, 6, color.filled())))?;
            chart.draw_series(std::iter::once(Text::new(
                format!("{}", i + 1),
                (p.0 + xmax * 0.008, p.1 * 1.12),
                ("sans-serif", 14),
            )))?;
        }
        legend.draw(&Text::new(
            "red: Pareto front; lines: 1 LSB, 3× floor".to_string(),
            (5, 20),
            ("sans-serif", 14),
        ))?;
        for (i, row) in r.rows.iter().enumerate() {
            legend.draw(&Text::new(
                format!(
                    "{:>2}. {}{} {:.2}×, {:.2} LSB",
                    i + 1,
                    row.key,
                    if row.default { " (default)" } else { "" },
                    row.timing.post_ratio(),
                    row.error.max_unambiguous_lsb
                ),
                (5, 50 + 22 * i as i32),
                ("sans-serif", 13),
            ))?;
        }
        root.present()?;
    }
    {
        let path = out.join("scaling.png");
        let root = BitMapBackend::new(&path, (1200, 500)).into_drawing_area();
        root.fill(&WHITE)?;
        let (left, right) = root.split_horizontally(600);
        let colors = [RED, BLUE, GREEN];
        let series: Vec<String> = {
            let mut s: Vec<String> = r.resolution.iter().map(|p| p.series.clone()).collect();
            s.dedup();
            s.sort();
            s.dedup();
            s
        };
        let xmax = r.resolution.iter().map(|p| p.x / 1e6).fold(1.0f64, f64::max) * 1.1;
        let ymax = r.resolution.iter().map(|p| p.frame_ms).fold(1.0f64, f64::max) * 1.1;
        let mut chart = ChartBuilder::on(&left)
            .caption("frame time against resolution", ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(0.0..xmax, 0.0..ymax)?;
        chart
            .configure_mesh()
            .x_desc("megapixels")
            .y_desc("GPU frame ms")
            .draw()?;
        for (i, s) in series.iter().enumerate() {
            let pts: Vec<(f64, f64)> = r
                .resolution
                .iter()
                .filter(|p| &p.series == s)
                .map(|p| (p.x / 1e6, p.frame_ms))
                .collect();
            let c = colors[i % colors.len()];
            chart
                .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))?
                .label(s.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
            chart.draw_series(pts.into_iter().map(|p| Circle::new(p, 4, c.filled())))?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE)
            .border_style(BLACK)
            .draw()?;
        let xmax = r.triangles.iter().map(|p| p.x / 1e3).fold(1.0f64, f64::max) * 1.1;
        let ymax = r.triangles.iter().map(|p| p.frame_ms).fold(1.0f64, f64::max) * 1.1;
        let mut chart = ChartBuilder::on(&right)
            .caption("frame time against triangles (1280×720)", ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(0.0..xmax, 0.0..ymax)?;
        chart
            .configure_mesh()
            .x_desc("thousand triangles")
            .y_desc("GPU ms")
            .draw()?;
        let frame: Vec<(f64, f64)> = r.triangles.iter().map(|p| (p.x / 1e3, p.frame_ms)).collect();
        let geo: Vec<(f64, f64)> = r.triangles.iter().map(|p| (p.x / 1e3, p.geometry_ms)).collect();
        chart
            .draw_series(LineSeries::new(frame.clone(), RED.stroke_width(2)))?
            .label("frame")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
        chart.draw_series(frame.into_iter().map(|p| Circle::new(p, 4, RED.filled())))?;
        chart
            .draw_series(LineSeries::new(geo.clone(), BLUE.stroke_width(2)))?
            .label("geometry pass")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
        chart.draw_series(geo.into_iter().map(|p| Circle::new(p, 4, BLUE.filled())))?;
        chart
            .configure_series_labels()
            .background_style(WHITE)
            .border_style(BLACK)
            .draw()?;
        root.present()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(key: &str, t: f64, e: f64) -> Row {
        Row {
            key: key.into(),
            default: false,
            timing: TimingRow {
                passes: vec![("edge".into(), t)],
                post_ms: t,
                output_ms: 0.0,
                geometry_ms: 0.0,
                frame_ms: t,
                wall_ms: t,
                floor_ms: 1.0,
            },
            error: ErrorRow {
                max_lsb: e,
                max_unambiguous_lsb: e,
                ..Default::default()
            },
            pareto: false,
        }
    }

    #[test]
    fn pareto_front_and_regressions() {
        let mut rows = vec![
            row("a", 2.0, 1.0),
            row("b", 3.0, 0.5),
            row("c", 3.0, 1.0),
            row("d", 1.0, 2.0),
        ];
        mark_pareto(&mut rows);
        let front: Vec<&str> = rows.iter().filter(|r| r.pareto).map(|r| r.key.as_str()).collect();
        assert_eq!(front, ["a", "b", "d"]);
        let report = |rows: Vec<Row>| Report {
            adapter: String::new(),
            quick: true,
            frames: 1,
            rows,
            targets: vec![],
            resolution: vec![],
            triangles: vec![],
            peer: None,
            peer_skipped: Some("test".into()),
            regressions: vec![],
            baseline: None,
        };
        let old = report(vec![row("a", 2.0, 1.0)]);
        let new = report(vec![row("a", 2.3, 1.0)]);
        assert_eq!(regressions(&old, &new).len(), 1);
        let same = report(vec![row("a", 2.1, 1.0)]);
        assert!(regressions(&old, &same).is_empty());
    }

    /// The report writer on a made-up run (nothing is timed): a missed target says by how
    /// much, a skipped peer says why, and both plots are written.
    #[test]
    fn report_shows_misses_and_skipped_peer() {
        let mut rows = vec![row("a", 4.5, 0.5), row("b", 6.0, 1.2)];
        rows[1].default = true;
        mark_pareto(&mut rows);
        let point = |x: f64, label: &str| ScalePoint {
            series: "multipass/rgba16float".into(),
            x,
            label: label.into(),
            frame_ms: x / 1e4,
            geometry_ms: x / 1e5,
            floor_ms: x / 2e5,
        };
        let r = Report {
            adapter: "test".into(),
            quick: true,
            frames: 1,
            rows,
            targets: vec![
                Target::bounded("1", "≤ 3× floor", "4.50×".into(), 4.5, 3.0),
                Target::bounded("3b", "≤ 35%", "25%".into(), 0.25, 0.35),
            ],
            resolution: vec![point(512.0 * 512.0, "512×512"), point(1920.0 * 1080.0, "1920×1080")],
            triangles: vec![point(1e4, "10k"), point(1e5, "100k")],
            peer: None,
            peer_skipped: Some("OpenCV is missing".into()),
            regressions: vec![],
            baseline: None,
        };
        assert_eq!(r.targets[0].misses_by, Some(1.5));
        assert!(r.targets[1].met && r.targets[1].misses_by.is_none());
        let dir = tempfile::tempdir().unwrap();
        write_report(&r, dir.path()).unwrap();
        let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
        assert!(md.contains("**misses by 1.50×**"), "{md}");
        assert!(md.contains("| **no** (1.50×) |"), "{md}");
        assert!(md.contains("peer skipped: OpenCV is missing"), "{md}");
        for png in ["time_vs_error.png", "scaling.png"] {
            assert!(std::fs::metadata(dir.path().join(png)).unwrap().len() > 1000, "{png}");
        }
        let back: Report =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join("report.json")).unwrap()).unwrap();
        assert_eq!(back.targets[0].misses_by, Some(1.5));
    }
}
