//! The performance targets, as a table ([`TARGETS`]): each target has its id, what it
//! asks, what its figure measures, its bound, and the fn that evaluates it from the run's
//! [`Figures`]. [`Figures::measure`] makes the runs the targets need beyond the
//! time-vs-error table; [`super::run`] then evaluates every entry of the table in turn.

use anyhow::{Context, Result};
use inkwash_gpu::{GpuContext, GpuRenderer, RenderOptions};
use inkwash_math::Params;
use serde::{Deserialize, Serialize};

use super::config::Config;
use super::error::THRESHOLD_BAND;
use super::measure::{measure_interleaved, Scene, TimingRow};
use super::report::Row;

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
    /// A NaN `value` is a figure that was not measured (a peer skipped): not met, by no
    /// figure.
    pub(super) fn bounded(id: &str, goal: &str, measured: String, value: f64, bound: f64) -> Target {
        let met = value <= bound;
        let misses_by = (!met && !value.is_nan()).then(|| value / bound);
        let measured = match misses_by {
            Some(x) => format!("{measured}; **misses by {x:.2}×**"),
            None if value.is_nan() => format!("{measured}; **not measured**"),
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

/// What a target's figure is held against (met when the figure is ≤ the bound).
#[derive(Clone, Copy, Debug)]
pub enum Bound {
    /// A fixed bound, in the figure's unit.
    Fixed(f64),
    /// A bound computed from the same run's figures.
    Measured(fn(&Figures) -> f64),
}

impl Bound {
    /// Its value in the run `f`.
    pub fn of(&self, f: &Figures) -> f64 {
        match *self {
            Bound::Fixed(b) => b,
            Bound::Measured(bound) => bound(f),
        }
    }
}

/// One target evaluated: what was measured, and the figure held against the bound.
#[derive(Clone, Debug)]
pub struct Measured {
    /// The report's *measured* text ("misses by X×" is appended by [`TargetSpec::evaluate`]).
    pub text: String,
    /// The figure.
    pub value: f64,
}

/// A named target of the issue: one entry of [`TARGETS`].
#[derive(Clone, Copy, Debug)]
pub struct TargetSpec {
    /// `1`, `2`, `3a`, …
    pub id: &'static str,
    /// What it asks (the report's *target* text).
    pub goal: &'static str,
    /// What its figure is, in which unit.
    pub measures: &'static str,
    /// The bound the figure must not exceed.
    pub bound: Bound,
    /// Evaluates it from the measured figures.
    pub eval: fn(&Figures) -> Measured,
}

impl TargetSpec {
    /// The target as measured in the run `f`.
    pub fn evaluate(&self, f: &Figures) -> Target {
        let m = (self.eval)(f);
        Target::bounded(self.id, self.goal, m.text, m.value, self.bound.of(f))
    }
}

/// The performance targets, in report order: issue 13's T1–T7, then two checks of the
/// skipping kept from before them (X1, X2).
pub static TARGETS: &[TargetSpec] = &[
    TargetSpec {
        id: "T1",
        goal: "default post passes (`post_median_ms`) at 1920×1080 ≤ 3× copy floor (`copy_floor_median_ms`)",
        measures: "the default path's post passes, the 8-bit output's write included, over the same run's rgba8 copy floor, teapot at 1920×1080",
        bound: Bound::Fixed(3.0),
        eval: post_ratio,
    },
    TargetSpec {
        id: "T2",
        goal: "teapot watercolour 1280×720: GPU frame ≥ 60 fps (`frame_median_ms` ≤ 16.7)",
        measures:
            "the GPU frame ms of the faster of the default and the fastest variant at 1280×720 (60 fps is 16.7 ms)",
        // As frame times: 60 fps is 16.7 ms.
        bound: Bound::Fixed(1000.0 / 60.0),
        eval: frame_rate,
    },
    TargetSpec {
        id: "T3",
        goal: "post cost follows the painted area: an object covering c of the frame costs ≤ c + 10% of the same passes over the whole frame",
        measures: "post passes with the painted region over the same without it, a small teapot at 1280×720; c = the share of pixels its geometry covers",
        bound: Bound::Measured(area_bound),
        eval: small_object,
    },
    TargetSpec {
        id: "T4",
        goal: "`inkwash stylize` at 1080p end to end ≥ 10× faster than the `cv2.stylization` process",
        measures: "the `inkwash stylize` process over the `peer.py --once` process (read, stylize, write), 1920×1080, medians of 3",
        bound: Bound::Fixed(0.1),
        eval: stylize_peer,
    },
    TargetSpec {
        id: "T5a",
        goal: "`inkwash render` of the bunny at 720p, one frame end to end ≥ 20× faster than Blender EEVEE toon",
        measures: "the `inkwash render` process over Blender's (`blender_peer.py` under `xvfb-run`), medians of 3",
        bound: Bound::Fixed(0.05),
        eval: blender_one,
    },
    TargetSpec {
        id: "T5b",
        goal: "turntable, steady state per frame ≥ 10× faster than Blender's animation",
        measures: "(N frames − 1 frame) / (N − 1) of each process, N = 24, inkwash over Blender",
        bound: Bound::Fixed(0.1),
        eval: blender_turntable,
    },
    TargetSpec {
        id: "T6",
        goal: "viewer at 1280×720, one post parameter changing every frame: ≥ 30 fps",
        measures: "`Painter::paint`, headless, the paper strength changing every frame: median wall ms per frame, with no readback: the viewport draws the output texture (30 fps is 33.3 ms)",
        bound: Bound::Fixed(1000.0 / 30.0),
        eval: viewer,
    },
    TargetSpec {
        id: "T7",
        goal: "default max error against the f64 reference ≤ 1/255 (threshold-ambiguous texels excluded)",
        measures: "the default path's max error over the unambiguous texels, in LSB",
        bound: Bound::Fixed(1.0),
        eval: default_error,
    },
    TargetSpec {
        id: "X1",
        goal: "every effect at identity: frame ≤ geometry + 1.2× copy floor",
        measures: "the GPU frame ms at 1280×720 with every effect at identity",
        bound: Bound::Measured(identity_bound),
        eval: identity,
    },
    TargetSpec {
        id: "X2",
        goal: "changing only the paper strength reruns only the paper pass (counted)",
        measures: "the passes rerun over the one allowed (1 when only paper reran, else at least 2)",
        bound: Bound::Fixed(1.0),
        eval: rerun,
    },
];

/// What the targets are evaluated from: the time-vs-error table and the runs
/// [`Figures::measure`] makes for the targets.
#[derive(Clone, Debug)]
pub struct Figures {
    /// The time-vs-error table (Pareto front marked).
    pub rows: Vec<Row>,
    /// The index in `rows` of the fastest row (least post ratio).
    pub fastest: usize,
    /// The index in `rows` of the default path.
    pub default: usize,
    /// The fastest row's configuration.
    pub fastest_cfg: Config,
    /// The default configuration.
    pub default_cfg: Config,
    /// The names of the error inputs.
    pub inputs: Vec<String>,
    /// 1280×720, the default then the fastest configuration, round-robin (target 2).
    pub t720: Vec<TimingRow>,
    /// 1280×720 with every effect at identity, default options (target 3a).
    pub identity: TimingRow,
    /// The share of the screen's pixels the post passes shade for the small object: its
    /// painted tiles (target T3).
    pub cover: f64,
    /// The share of the screen's pixels the small object's geometry covers (target T3's c).
    pub covered: f64,
    /// The small object at 1280×720 with the painted region, then without (target T3).
    pub small: Vec<TimingRow>,
    /// Changing only the paper strength: the post passes rerun (target 3c).
    pub rerun: Vec<&'static str>,
    /// The passes reused then.
    pub reused: Vec<&'static str>,
    /// The counters then: runs of paper, edge and geometry.
    pub runs: [u64; 3],
    /// The OpenCV peer (T4), or why it was skipped.
    pub peer: Result<super::peers::Peer, String>,
    /// The Blender peer (T5a, T5b), or why it was skipped.
    pub blender: Result<super::peers::BlenderPeer, String>,
    /// The viewer's painter path (T6), or why it was not measured.
    pub viewer: Result<super::viewer::ViewerRun, String>,
}

impl Figures {
    /// Makes the runs the targets need beyond the table `rows` (of the configurations
    /// `ordered`, on the error inputs named `inputs`).
    ///
    /// # Errors
    /// No rows, no default row, or a render failure.
    pub fn measure(
        ctx: &GpuContext,
        rows: Vec<Row>,
        ordered: &[Config],
        inputs: Vec<String>,
        teapot: &Scene,
        wc: &Params,
        frames: u32,
    ) -> Result<Figures> {
        let fastest = rows
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.timing.post_ratio().total_cmp(&b.1.timing.post_ratio()))
            .context("no rows")?
            .0;
        let default = rows.iter().position(|r| r.default).context("no default row")?;

        // Target 2: 1280×720 frame rate, default and the fastest configuration.
        eprintln!("bench: 1280×720 frame rate");
        let r720 = teapot.camera(1280, 720, 1.0);
        let fastest_cfg = *ordered
            .iter()
            .find(|c| c.key() == rows[fastest].key)
            .context("fastest config")?;
        let default_cfg = *ordered.iter().find(|c| c.is_default()).context("default config")?;
        let mut pair = [
            GpuRenderer::new(ctx, default_cfg.options())?,
            GpuRenderer::new(ctx, fastest_cfg.options())?,
        ];
        let t720 = measure_interleaved(&mut pair, teapot, &r720, wc, frames)?;
        drop(pair);

        // Target 3a: identity.
        eprintln!("bench: skipping");
        let identity = wc.with_identity_post();
        let mut one = [GpuRenderer::new(
            ctx,
            RenderOptions {
                measure_copy_floor: true,
                ..super::config::default_options()
            },
        )?];
        let ti = measure_interleaved(&mut one, teapot, &r720, &identity, frames)?.remove(0);
        // Target 3b: a small object.
        let small = teapot.camera(1280, 720, 1.5);
        let mut regions = [
            GpuRenderer::new(
                ctx,
                RenderOptions {
                    measure_copy_floor: true,
                    ..super::config::default_options()
                },
            )?,
            GpuRenderer::new(
                ctx,
                RenderOptions {
                    measure_copy_floor: true,
                    painted_region: false,
                    ..super::config::default_options()
                },
            )?,
        ];
        let tex720 = inkwash_math::texture::ProceduralTextures::tile(wc.seed);
        let cover = {
            let f = regions[0].render(teapot.triangles(), &small, wc, &tex720)?;
            f.report.shaded as f64 / f64::from(1280 * 720)
        };
        let covered = {
            let g = inkwash_math::raster::rasterize::<f32>(teapot.triangles(), &small);
            g.covered.data.iter().filter(|&&c| c).count() as f64 / f64::from(1280 * 720)
        };
        let ts = measure_interleaved(&mut regions, teapot, &small, wc, frames)?;
        drop(regions);
        // Target 3c: the graph's dependency tracking, on the viewer's multipass chain.
        let mut reuse = GpuRenderer::new(
            ctx,
            RenderOptions {
                reuse_outputs: true,
                ..RenderOptions::default()
            },
        )?;
        reuse.render(teapot.triangles(), &r720, wc, &tex720)?;
        reuse.reset_counters();
        let changed = Params {
            paper_strength: wc.paper_strength * 0.5 + 0.1,
            ..*wc
        };
        let f = reuse.render(teapot.triangles(), &r720, &changed, &tex720)?;
        let ran: Vec<&'static str> = f
            .report
            .ran
            .iter()
            .copied()
            .filter(|p| inkwash_math::PASSES.contains(p))
            .collect();
        let runs = ["paper", "edge", "geometry"].map(|p| reuse.counters().runs(p));
        Ok(Figures {
            rows,
            fastest,
            default,
            fastest_cfg,
            default_cfg,
            inputs,
            t720,
            identity: ti,
            cover,
            covered,
            small: ts,
            rerun: ran,
            reused: f.report.reused.clone(),
            runs,
            peer: Err("not run yet".into()),
            blender: Err("not run yet".into()),
            viewer: Err("not run yet".into()),
        })
    }
}

/// Target T1: the default path's post passes over the copy floor (the fastest variant's
/// beside it).
fn post_ratio(f: &Figures) -> Measured {
    let (fastest, default) = (&f.rows[f.fastest], &f.rows[f.default]);
    // The fastest row whose error is within target 4's bound (the 4-neighbour edge measure
    // is an approximation far outside it).
    let fastest_exact = f
        .rows
        .iter()
        .filter(|r| r.error.max_unambiguous_lsb <= 1.0)
        .min_by(|a, b| a.timing.post_ratio().total_cmp(&b.timing.post_ratio()));
    Measured {
        text: format!(
            "default {}: {:.2}× ({:.1} ms, floor {:.1} ms); fastest {}: {:.2}× ({:.1} ms, floor {:.1} ms); fastest within 1 LSB {}; the output's write included (of it the conversion {:.2}× / {:.2}×)",
            default.key,
            default.timing.post_ratio(),
            default.timing.post_ms,
            default.timing.floor_ms,
            fastest.key,
            fastest.timing.post_ratio(),
            fastest.timing.post_ms,
            fastest.timing.floor_ms,
            fastest_exact.map_or("none".to_string(), |r| format!("{}: {:.2}×", r.key, r.timing.post_ratio())),
            default.timing.output_ms / default.timing.floor_ms,
            fastest.timing.output_ms / fastest.timing.floor_ms,
        ),
        value: default.timing.post_ratio(),
    }
}

/// Target T2: the frame time of the faster of the default and the fastest variant.
fn frame_rate(f: &Figures) -> Measured {
    let t720 = &f.t720;
    let fps = |t: &TimingRow| 1000.0 / t.frame_ms;
    let best_fps = fps(&t720[0]).max(fps(&t720[1]));
    Measured {
        text: format!(
            "default {}: {:.1} fps (GPU frame {:.1} ms: geometry {:.1}, post {:.1}, output {:.1}; wall {:.1} ms incl. readback); fastest {}: {:.1} fps (GPU frame {:.1} ms, wall {:.1} ms); copy floor {:.1} ms",
            f.default_cfg.key(),
            fps(&t720[0]),
            t720[0].frame_ms,
            t720[0].geometry_ms,
            t720[0].post_ms,
            t720[0].output_ms,
            t720[0].wall_ms,
            f.fastest_cfg.key(),
            fps(&t720[1]),
            t720[1].frame_ms,
            t720[1].wall_ms,
            t720[0].floor_ms,
        ),
        // As frame times: 60 fps is 16.7 ms.
        value: 1000.0 / best_fps,
    }
}

/// Target X1's bound: the geometry pass plus 1.2× the copy floor, of the same run.
fn identity_bound(f: &Figures) -> f64 {
    f.identity.geometry_ms + 1.2 * f.identity.floor_ms
}

/// Target X1: the frame with every effect at identity.
fn identity(f: &Figures) -> Measured {
    let ti = &f.identity;
    let bound = identity_bound(f);
    Measured {
        text: format!(
            "1280×720: frame {:.1} ms vs geometry {:.1} + 1.2 × floor {:.1} = {:.1} ms (post passes run: {:.1} ms; output {:.1} ms)",
            ti.frame_ms, ti.geometry_ms, ti.floor_ms, bound, ti.post_ms, ti.output_ms
        ),
        value: ti.frame_ms,
    }
}

/// Target T3's bound: the share of pixels the small object covers, plus 10%.
fn area_bound(f: &Figures) -> f64 {
    f.covered + 0.10
}

/// Target T3: a small object's post passes over the full-screen ones.
fn small_object(f: &Figures) -> Measured {
    let ts = &f.small;
    let frac = ts[0].post_ms / ts[1].post_ms;
    Measured {
        text: format!(
            "geometry covers c = {:.1}% of 1280×720, the painted tiles ({}×{} px) {:.1}%: post {:.1} ms vs {:.1} ms full-screen = {:.1}% against c + 10% = {:.1}% (output {:.1} vs {:.1} ms)",
            100.0 * f.covered,
            inkwash_math::raster::TILE,
            inkwash_math::raster::TILE,
            100.0 * f.cover,
            ts[0].post_ms,
            ts[1].post_ms,
            100.0 * frac,
            100.0 * area_bound(f),
            ts[0].output_ms,
            ts[1].output_ms
        ),
        value: frac,
    }
}

/// A target whose peer was skipped: not measured, and why.
fn skipped(why: &str) -> Measured {
    Measured {
        text: format!("peer skipped: {why}"),
        value: f64::NAN,
    }
}

/// Target T4: the `inkwash stylize` process over the OpenCV process.
fn stylize_peer(f: &Figures) -> Measured {
    let p = match &f.peer {
        Ok(p) => p,
        Err(why) => return skipped(why),
    };
    match (p.inkwash_cli_ms, p.opencv_process_ms) {
        (Some(ink), Some(cv)) => Measured {
            text: format!(
                "`inkwash stylize` {ink:.0} ms, `peer.py --once` (OpenCV {}) {cv:.0} ms: **{:.2}× faster** (in-process: {:.0} ms against `cv2.stylization` alone {:.0} ms, {:.2}×)",
                p.opencv_version,
                cv / ink,
                p.inkwash_ms,
                p.opencv_ms,
                p.ratio
            ),
            value: ink / cv,
        },
        _ => skipped("the release binary is not built (cargo build --release)"),
    }
}

/// Target T5a: one frame, inkwash's process over Blender's.
fn blender_one(f: &Figures) -> Measured {
    match &f.blender {
        Ok(b) => Measured {
            text: format!(
                "{} at {}×{}: `inkwash render` {:.0} ms, {} {:.0} ms: **{:.2}× faster**",
                b.mesh,
                b.size.0,
                b.size.1,
                b.inkwash_one_ms,
                b.version,
                b.blender_one_ms,
                b.blender_one_ms / b.inkwash_one_ms
            ),
            value: b.inkwash_one_ms / b.blender_one_ms,
        },
        Err(why) => skipped(why),
    }
}

/// Target T5b: a turntable's steady-state frame, inkwash's over Blender's.
fn blender_turntable(f: &Figures) -> Measured {
    match &f.blender {
        Ok(b) => Measured {
            text: format!(
                "{} frames: inkwash {:.0} ms in all, {:.0} ms per frame; Blender {:.0} ms in all, {:.0} ms per frame: **{:.2}× faster**",
                b.frames,
                b.inkwash_turntable_ms,
                b.inkwash_per_frame_ms(),
                b.blender_turntable_ms,
                b.blender_per_frame_ms(),
                b.blender_per_frame_ms() / b.inkwash_per_frame_ms()
            ),
            value: b.inkwash_per_frame_ms() / b.blender_per_frame_ms(),
        },
        Err(why) => skipped(why),
    }
}

/// Target T6: the viewer's painter path, as the viewer runs it (no readback).
fn viewer(f: &Figures) -> Measured {
    match &f.viewer {
        Ok(v) => Measured {
            text: format!(
                "{}×{}, paper strength changing every frame: **{:.1} fps** ({:.1} ms per `paint`, GPU frame {:.1} ms; rerun each frame: {}); no readback: the viewport draws the output texture (a readback would add {:.1} ms)",
                v.size.0,
                v.size.1,
                v.fps(),
                v.paint_ms,
                v.gpu_frame_ms,
                v.reran.join(", "),
                v.readback_ms
            ),
            value: v.paint_ms,
        },
        Err(why) => Measured {
            text: format!("not measured: {why}"),
            value: f64::NAN,
        },
    }
}

/// Target X2: the passes rerun when only the paper strength changes.
fn rerun(f: &Figures) -> Measured {
    let ran = &f.rerun;
    Measured {
        text: format!(
            "passes rerun: {:?}; reused: {:?}; counters: paper runs {}, edge runs {}, geometry runs {}",
            ran, f.reused, f.runs[0], f.runs[1], f.runs[2]
        ),
        // Passes rerun over the one allowed; any pass other than paper is a miss.
        value: if *ran == ["paper"] {
            1.0
        } else {
            ran.len().max(2) as f64
        },
    }
}

/// Target T7: the default path's max error over the unambiguous texels.
fn default_error(f: &Figures) -> Measured {
    let default = &f.rows[f.default];
    Measured {
        text: format!(
            "default {}: max {:.2} LSB over all texels; {:.2} LSB excluding the {:.3}% threshold-ambiguous texels (|edge measure − threshold| ≤ {THRESHOLD_BAND:e} in f64); mean {:.3} LSB. Inputs: {}",
            default.key,
            default.error.max_lsb,
            default.error.max_unambiguous_lsb,
            100.0 * default.error.ambiguous_fraction,
            default.error.mean_lsb,
            f.inputs.join(", ")
        ),
        value: default.error.max_unambiguous_lsb,
    }
}
