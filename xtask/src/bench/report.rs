//! The report: the time-vs-error table's rows ([`Row`], [`mark_pareto`]), regressions
//! against a baseline ([`regressions`]), and `report.md` / `report.json` ([`write_report`]).

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Result;
use serde::{Deserialize, Serialize};

use super::error::ErrorRow;
use super::measure::{ScalePoint, TimingRow};
use super::peers::Peer;
use super::targets::Target;

/// A pass whose ratio to the copy floor grew by more than this fraction is a regression.
pub const REGRESSION: f64 = 0.10;

/// One row of the time-vs-error table.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Row {
    /// [`Config::key`](super::Config::key).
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
    /// The effects, each switched on alone over the thesis's chain (none in reports from
    /// before them).
    #[serde(default)]
    pub effects: Vec<super::effects::EffectRow>,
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
    /// The viewer's painter path (target T6), when measured.
    #[serde(default)]
    pub viewer: Option<super::viewer::ViewerRun>,
    /// The Blender peer, when run.
    #[serde(default)]
    pub blender: Option<super::peers::BlenderPeer>,
    /// Why the Blender peer was not run, when it was not.
    #[serde(default)]
    pub blender_skipped: Option<String>,
    /// Regressions against the baseline (empty when none was given).
    pub regressions: Vec<String>,
    /// The baseline compared with.
    pub baseline: Option<String>,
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
        "Adapter: **{}**. {} frames per configuration after 2 warm-up frames, configurations rendered round-robin; every time also as a ratio to the copy floor of the same renderer in the same run (`copy_floor_median_ms`: a full-screen `textureLoad` copy `Rgba8Unorm` → `Rgba8Unorm` at the same size). GPU times from timestamp queries.{}\n\n",
        r.adapter,
        r.frames,
        if r.quick { " **Quick mode.**" } else { "" }
    );
    md += "## Run time against error\n\n";
    md += "Teapot, watercolour, 1920×1080. *post* = `post_median_ms`: every step after the geometry, up to and including the write of the 8-bit output (*output ms* is the conversion's own share where it runs as a step). Error: the 8-bit output of `stylize` against `post_process::<f64>` on the same inputs, in LSB (1/255); *ambiguous* = texels whose f64 edge measure is within 1e-3 of the threshold. ★ = Pareto front of (post ×floor, max error over the unambiguous texels). **bold** = the default path.\n\n";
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
    md += "\n![time vs error](time_vs_error.png)\n\n## Effects, each alone\n\n";
    md += "Each effect alone over the thesis's chain (the watercolour defaults with every effect beyond the thesis off: no bleeding, granulation or paper colour): each parameter of a post pass at its identity there (a pass that is off, or one effect of a pass that is on), switched on at the middle of its range, on the default path: teapot, 1920×1080; error as in the table, on the same inputs with the effect on. Last, the ink style's flying white (the dry brush on the ink teapot, reading the geometry's normals; its error is stylize's, which has none: the plain dry brush's).\n\n";
    md += "| pass | setting | pass ms | pass ×floor | post ×floor | floor ms | max err, unambiguous | mean err |\n|---|---|---:|---:|---:|---:|---:|---:|\n";
    for e in &r.effects {
        md += &format!(
            "| {} | {} | {:.1} | {:.2} | {:.2} | {:.1} | {} | {:.3} |\n",
            e.pass,
            e.setting,
            e.pass_ms,
            e.pass_ratio(),
            e.timing.post_ratio(),
            e.timing.floor_ms,
            fmt_lsb(e.error.max_unambiguous_lsb),
            e.error.mean_lsb
        );
    }
    md += "\n## Targets\n\n| # | target | measured | met |\n|---|---|---|:-:|\n";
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
    md += "\n";
    match &r.blender {
        Some(b) => {
            md += &format!(
                "{} (`crates/inkwash-gpu/benches/blender_peer.py`, EEVEE, 1 sample, Shader to RGB and a constant 4-tone ramp, under `xvfb-run`) against `inkwash render` (watercolour defaults, GPU), {} at {}×{}, whole processes in turn: one frame {:.0} ms against inkwash's {:.0} ms (**{:.2}×**); {} frames {:.0} ms against {:.0} ms, steady state per frame {:.0} ms against {:.0} ms (**{:.2}×**).\n",
                b.version,
                b.mesh,
                b.size.0,
                b.size.1,
                b.blender_one_ms,
                b.inkwash_one_ms,
                b.blender_one_ms / b.inkwash_one_ms,
                b.frames,
                b.blender_turntable_ms,
                b.inkwash_turntable_ms,
                b.blender_per_frame_ms(),
                b.inkwash_per_frame_ms(),
                b.blender_per_frame_ms() / b.inkwash_per_frame_ms()
            );
        }
        None => {
            md += &format!(
                "Blender peer skipped: {}.\n",
                r.blender_skipped.as_deref().unwrap_or("not run")
            )
        }
    }
    if let Some(p) = r.peer.as_ref().and_then(|p| p.opencv_process_ms.map(|cv| (p, cv))) {
        md += &format!(
            "\nWhole processes, read → stylize → write: `python3 peer.py --once` {:.0} ms.\n",
            p.1
        );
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
    super::plots::plots(r, out)?;
    Ok(())
}
