//! `cargo xtask bench`: run time against error for every pipeline variant, the performance
//! targets, scaling with resolution and triangle count, regression tracking against a saved
//! baseline, and the peers (OpenCV's `cv2.stylization`, Blender's EEVEE toon) measured side by side.
//!
//! Writes `target/bench/`:
//! - `report.md`, `report.json`: the adapter, the time-vs-error table (Pareto front marked),
//!   the effects, each switched on alone over the thesis chain (its cost and error), the targets with
//!   their measured figures, the scaling tables, the peer ratio;
//! - `time_vs_error.png`: ratio to the copy floor against max error, one point per variant;
//! - `scaling.png`: frame time against resolution, and against triangle count;
//! - `baselines/NAME.json` with `--save-baseline NAME`.
//!
//! **Timing rules.** The machines are shared and noisy, so every time is reported as a ratio
//! to the copy floor (`copy_floor_median_ms`: a full-screen `textureLoad` copy `Rgba8Unorm` →
//! `Rgba8Unorm` at the same size, one denominator for every format) measured in the same run
//! right after each frame, and the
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
//!
//! | module | what |
//! |---|---|
//! | [`config`] | the options and the configuration matrix (every pipeline variant of the table) |
//! | [`measure`] | timing: the scene, frames round-robin, the scaling series |
//! | [`effects`] | the effects, each switched on alone over the thesis chain: its pass's cost and the error |
//! | [`error`] | error against the f64 reference, threshold-ambiguous texels, the synthetic images |
//! | [`targets`] | the performance targets as a table ([`TARGETS`]), evaluated from the run's [`Figures`] |
//! | [`peers`] | the peers: OpenCV's `cv2.stylization`, Blender's EEVEE toon |
//! | [`viewer`] | target T6: the viewer's painter path, headless |
//! | [`report`] | the rows, the Pareto front, regressions, `report.md` and `report.json` |
//! | [`plots`] | `time_vs_error.png` and `scaling.png` |

pub mod config;
pub mod effects;
pub mod error;
pub mod measure;
pub mod peers;
pub mod plots;
pub mod report;
pub mod targets;
pub mod viewer;

#[cfg(test)]
mod tests;

use anyhow::{Context, Result};
use inkwash_gpu::{FusedKernel, GpuContext, GpuRenderer, Variant};
use inkwash_math::{Params, Style};

pub use config::{configs, Config, Options};
pub use error::{photo_image, prop_image, ErrorRow, THRESHOLD_BAND};
pub use measure::{measure_interleaved, ScalePoint, Scene, TimingRow};
pub use peers::Peer;
pub use report::{mark_pareto, regressions, write_report, Report, Row, REGRESSION};
pub use targets::{Figures, Target, TargetSpec, TARGETS};

use error::{error_of, references};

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

    // The table (timing at 1920×1080, round-robin; error against f64), then the runs the
    // targets need, then every target of the table of targets.
    let teapot = Scene::teapot(inkwash_scene::DEFAULT_TEAPOT_SUBDIVISIONS);
    let wc = Params::for_style(Style::Watercolour);
    let (ordered, rows, inputs) = table(&ctx, &configs, &teapot, &wc, frames, opts.quick)?;
    let mut figures = Figures::measure(&ctx, rows, &ordered, inputs, &teapot, &wc, frames)?;
    let effects = effects::effects(&ctx, &figures.default_cfg, &teapot, &wc, frames, opts.quick)?;

    // Scaling.
    eprintln!("bench: scaling");
    let resolution = measure::resolution_scaling(&ctx, &teapot, &wc, figures.default_cfg, opts.quick, frames)?;
    let triangles = measure::triangle_scaling(&ctx, &wc, figures.default_cfg, opts.quick, frames)?;

    let (peer, peer_skipped) = if opts.peer {
        eprintln!("bench: peer (cv2.stylization)");
        match peers::peer(&ctx, &opts.out) {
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
    let blender = if opts.peer {
        eprintln!("bench: peer (Blender EEVEE toon)");
        peers::blender(&opts.out).map_err(|e| {
            let why = format!("{e:#}");
            eprintln!("bench: Blender peer skipped: {why}");
            why
        })
    } else {
        Err("--no-peer".to_string())
    };
    eprintln!("bench: the viewer's painter path");
    figures.viewer = viewer::viewer(&ctx, &wc, frames).map_err(|e| format!("{e:#}"));
    figures.peer = peer.clone().ok_or_else(|| peer_skipped.clone().unwrap_or_default());
    figures.blender = blender.clone();
    let targets: Vec<Target> = TARGETS.iter().map(|t| t.evaluate(&figures)).collect();

    let mut report = Report {
        adapter,
        quick: opts.quick,
        frames,
        rows: figures.rows,
        effects,
        targets,
        resolution,
        triangles,
        peer,
        peer_skipped,
        viewer: figures.viewer.clone().ok(),
        blender: blender.as_ref().ok().cloned(),
        blender_skipped: blender.err(),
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

/// The time-vs-error table: timing at 1920×1080 (round-robin), error against f64. Returns
/// the configurations in row order, the rows (Pareto front marked) and the error inputs' names.
fn table(
    ctx: &GpuContext,
    configs: &[Config],
    teapot: &Scene,
    wc: &Params,
    frames: u32,
    quick: bool,
) -> Result<(Vec<Config>, Vec<Row>, Vec<String>)> {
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
        .map(|c| GpuRenderer::new(ctx, c.options()))
        .collect::<Result<_, _>>()?;
    let mut timings = measure_interleaved(&mut renderers, teapot, &raster, wc, frames)?;
    drop(renderers);
    // The fragment fused kernel is an order of magnitude slower: fewer frames, alone.
    for c in configs
        .iter()
        .filter(|c| c.variant == Variant::Fused && c.kernel == FusedKernel::Fragment)
    {
        let mut r = [GpuRenderer::new(ctx, c.options())?];
        timings.push(measure_interleaved(&mut r, teapot, &raster, wc, frames.min(3))?.remove(0));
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
    let refs = references(quick, |_| {});
    let mut rows = Vec::new();
    for (cfg, timing) in ordered.iter().zip(timings) {
        let error = error_of(ctx, cfg, &refs)?;
        rows.push(Row {
            key: cfg.key(),
            default: cfg.is_default(),
            timing,
            error,
            pareto: false,
        });
    }
    mark_pareto(&mut rows);
    let inputs = refs.iter().map(|r| r.name.clone()).collect();
    Ok((ordered, rows, inputs))
}
