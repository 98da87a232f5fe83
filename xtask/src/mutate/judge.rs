//! Judging and the run loop: each mutant written into a temporary copy of the shaders and
//! judged by validate, the prop suite and the GPU goldens, in that order.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};

use super::equivalents::{known_survivor, Kind};
use super::generate::mutants;
use super::report::{Judged, Report, Verdict};
use super::{Mutant, Operator};

/// What to run.
#[derive(Clone, Debug)]
pub struct Options {
    /// The shaders to mutate (`<root>/shaders`); copied, never written.
    pub shaders: PathBuf,
    /// At most this many mutants (spread evenly over all of them); `None`: all.
    pub budget: Option<usize>,
    /// Only mutants whose description contains this.
    pub filter: Option<String>,
    /// Prop cases per pass per mutant.
    pub cases: u32,
    /// Seed of the prop suite.
    pub seed: u64,
    /// Also run the GPU golden cases on every mutant that compiles: they kill the survivors
    /// of the prop suite, and their kills alone are counted
    /// ([`super::report::Judged::golden`]).
    pub goldens: bool,
    /// Print one line per mutant.
    pub verbose: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            shaders: crate::paths::root().join("shaders"),
            budget: None,
            filter: None,
            cases: 64,
            seed: crate::prop::DEFAULT_SEED,
            goldens: true,
            verbose: true,
        }
    }
}

/// The prop passes that can see a mutation of `file`: those whose shader modules include it.
fn passes_for(file: &str) -> Vec<String> {
    let v: &[&str] = match file {
        "geometry.wgsl" => &["geometry", "frame"],
        "wobble.wgsl" => &["wobble", "fused", "frame"],
        "edge.wgsl" => &["edge", "frame"],
        "pigment.wgsl" => &["pigment", "pigment-object", "frame"],
        "paper.wgsl" => &["paper", "fused", "frame"],
        "fused.wgsl" | "fused_compute.wgsl" => &["fused", "frame"],
        "copy.wgsl" => &["frame"],
        // Only the colour bleeding reads depth.wgsl's copy, and only in a rendered frame:
        // the goldens with bleeding judge it.
        "bleeding.wgsl" => &["bleeding"],
        "dry_brush.wgsl" => &["dry_brush"],
        "depth.wgsl" => &["frame"],
        _ => &crate::prop::PASSES,
    };
    v.iter().map(|s| s.to_string()).collect()
}

fn select_budget(all: Vec<Mutant>, budget: Option<usize>) -> Vec<Mutant> {
    match budget {
        Some(b) if b < all.len() => {
            // Evenly spread, deterministic.
            let n = all.len();
            (0..b).map(|i| all[i * n / b].clone()).collect()
        }
        _ => all,
    }
}

/// Copies the `.wgsl` files of `from` into `to`.
fn copy_shaders(from: &Path, to: &Path) -> Result<()> {
    for f in crate::validate::wgsl_files(from) {
        std::fs::copy(from.join(&f), to.join(&f)).with_context(|| format!("copying {f}"))?;
    }
    Ok(())
}

/// Judges one mutant, already written into `dir`.
/// The first GPU golden case that fails on the shaders in `dir`, `None` when every one passes.
fn golden_kill(dir: &Path) -> std::result::Result<Option<String>, String> {
    let gopts = crate::golden::Options {
        out: std::env::temp_dir().join(format!("inkwash-mutate-golden-{}", std::process::id())),
        bless: false,
        filter: None,
        require_gpu: true,
        verbose: false,
        ..crate::golden::Options::default()
    };
    let engines = crate::golden::Engines::with_shader_dir(dir);
    let summary = crate::golden::run_with(&gopts, engines, &|c| c.backend == crate::golden::case::CaseBackend::Gpu)
        .map_err(|e| format!("golden: {e:#}"))?;
    let _ = std::fs::remove_dir_all(&gopts.out);
    Ok(summary
        .results
        .iter()
        .find(|r| r.status.is_failure())
        .map(|r| format!("golden {}", r.case.name)))
}

/// The verdict on the mutant `m` (written into `dir`), and which golden case kills it alone
/// (whatever prop said; `None` when the goldens pass, are off, or it does not compile).
fn judge(m: &Mutant, dir: &Path, ctx: &inkwash_gpu::GpuContext, opts: &Options) -> (Verdict, Option<String>) {
    let prop = judge_prop(m, dir, ctx, opts);
    if let Some(v @ Verdict::KilledByValidate(_)) = prop {
        return (v, None);
    }
    let golden = if opts.goldens { golden_kill(dir) } else { Ok(None) };
    match (prop, golden) {
        (_, Err(e)) => (Verdict::Error(e), None),
        (Some(v), Ok(g)) => (v, g),
        (None, Ok(Some(case))) => (Verdict::KilledByGolden(case.clone()), Some(case)),
        (None, Ok(None)) => match known_survivor(m) {
            Some(e) if e.kind == Kind::Equivalent => (Verdict::Survived(Some(e.why)), None),
            Some(e) => (Verdict::SurvivedKnown(e.why), None),
            None => (Verdict::Survived(None), None),
        },
    }
}

/// Validate and the prop suite on the mutant: their verdict, `None` when both pass it.
fn judge_prop(m: &Mutant, dir: &Path, ctx: &inkwash_gpu::GpuContext, opts: &Options) -> Option<Verdict> {
    let invalid: Vec<(String, Vec<String>)> = crate::validate::naga_problems(dir)
        .into_iter()
        .filter(|(_, p)| !p.is_empty())
        .collect();
    if let Some((f, p)) = invalid.first() {
        let first = p
            .first()
            .and_then(|d| d.lines().find(|l| l.starts_with("error")))
            .unwrap_or("does not validate");
        return Some(Verdict::KilledByValidate(format!("{f}: {first}")));
    }
    let cfg = crate::prop::Config {
        cases: opts.cases,
        seed: opts.seed,
        passes: passes_for(&m.file),
        shader_dir: Some(dir.to_path_buf()),
        formats: Some(vec![inkwash_gpu::IntermediateFormat::Rgba32Float]),
        shrink: false,
        models: false,
        verbose: false,
        require_gpu: true,
        oracle_only: false,
        deep: false,
        kernels: None,
    };
    let results = crate::prop::run_on(&cfg, crate::prop::Gpu::new(ctx.clone(), Some(dir.to_path_buf())));
    for r in &results {
        match &r.status {
            crate::prop::Status::Fail(report) => {
                if report.contains("error: renderer:") {
                    let line = report
                        .lines()
                        .find(|l| l.contains("error: renderer:"))
                        .unwrap_or("renderer creation failed")
                        .trim()
                        .to_string();
                    return Some(Verdict::KilledByValidate(format!("wgpu: {line}")));
                }
                let what = report
                    .lines()
                    .find(|l| l.contains("texels outside") || l.starts_with("error") || l.contains("FAILED ("))
                    .unwrap_or("")
                    .trim()
                    .to_string();
                return Some(Verdict::KilledByProp(format!("prop {}: {what}", r.pass)));
            }
            crate::prop::Status::Error(e) => return Some(Verdict::KilledByProp(format!("prop {}: {e}", r.pass))),
            _ => {}
        }
    }
    None
}

/// Runs the mutants of `opts.shaders` selected by the filter and the budget.
pub fn run(opts: &Options) -> Result<Report> {
    let all = mutants(&opts.shaders)?;
    let generated = all.len();
    let all: Vec<Mutant> = match &opts.filter {
        Some(f) => all.into_iter().filter(|m| m.describe().contains(f.as_str())).collect(),
        None => all,
    };
    let mut r = run_mutants(opts, select_budget(all, opts.budget))?;
    r.generated = generated;
    Ok(r)
}

/// Runs the given mutants (of files in `opts.shaders`).
pub fn run_mutants(opts: &Options, selected: Vec<Mutant>) -> Result<Report> {
    let start = Instant::now();
    let generated = selected.len();
    let ctx = crate::prop::context(true)?.context("mutation testing needs a GPU adapter")?;
    // The copy: a fresh temporary directory, removed when `tmp` drops (also on panic). The
    // tree's shaders/ is only ever read.
    let tmp = tempfile::Builder::new()
        .prefix("inkwash-mutate-")
        .tempdir()
        .context("creating a temporary directory")?;
    let dir = tmp.path().to_path_buf();
    copy_shaders(&opts.shaders, &dir)?;
    let originals: Vec<(String, String)> = crate::validate::wgsl_files(&dir)
        .into_iter()
        .map(|f| {
            let s = std::fs::read_to_string(dir.join(&f)).unwrap_or_default();
            (f, s)
        })
        .collect();
    // The baseline: the unmutated copy must pass everything a mutant is judged by, or every
    // mutant would count as killed.
    if !selected.is_empty() {
        let baseline = Mutant {
            file: "common.wgsl".into(),
            start: 0,
            end: 0,
            original: String::new(),
            replacement: String::new(),
            op: Operator::Literal,
            line: 1,
            column: 1,
            function: "<baseline>".into(),
            source_line: String::new(),
            line_offset: 0,
        };
        match judge(&baseline, &dir, &ctx, opts).0 {
            Verdict::Survived(_) => {}
            v => anyhow::bail!(
                "the unmutated shaders fail the suite a mutant is judged by ({v:?}); with --cases {} every \
                 mutant would count as killed: fix that first, or run fewer cases",
                opts.cases
            ),
        }
    }
    let mut results = Vec::new();
    let total = selected.len();
    for (i, m) in selected.into_iter().enumerate() {
        let t = Instant::now();
        let src = originals
            .iter()
            .find(|(f, _)| *f == m.file)
            .map(|(_, s)| s.clone())
            .unwrap_or_default();
        std::fs::write(dir.join(&m.file), m.apply(&src))
            .with_context(|| format!("writing the mutant of {}", m.file))?;
        let (verdict, golden) = judge(&m, &dir, &ctx, opts);
        std::fs::write(dir.join(&m.file), &src).with_context(|| format!("restoring {}", m.file))?;
        let dt = t.elapsed();
        if opts.verbose {
            let v = match &verdict {
                Verdict::KilledByValidate(w) => format!("killed by validate ({w})"),
                Verdict::KilledByProp(w) => format!("killed ({w})"),
                Verdict::KilledByGolden(w) => format!("killed ({w})"),
                Verdict::Survived(Some(_)) => "SURVIVED (known equivalent)".to_string(),
                Verdict::Survived(None) => "SURVIVED".to_string(),
                Verdict::SurvivedKnown(_) => "SURVIVED (known, not equivalent)".to_string(),
                Verdict::Error(e) => format!("ERROR {e}"),
            };
            let alone = match (&verdict, &golden) {
                (Verdict::KilledByProp(_), Some(g)) => format!("; also {g}"),
                (Verdict::KilledByProp(_), None) if opts.goldens => "; not by the goldens".to_string(),
                _ => String::new(),
            };
            eprintln!(
                "mutant {}/{total} {}: {v}{alone} [{:.1} s]",
                i + 1,
                m.describe(),
                dt.as_secs_f64()
            );
        }
        results.push(Judged {
            mutant: m,
            verdict,
            golden,
            time: dt,
        });
    }
    drop(tmp);
    Ok(Report {
        results,
        generated,
        elapsed: start.elapsed(),
    })
}
