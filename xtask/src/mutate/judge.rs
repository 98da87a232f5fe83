//! Judging and the run loop: each mutant written into a temporary copy of the shaders and
//! judged by validate, the prop suite and the GPU goldens, in that order.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{Context, Result};

use super::generate::mutants;
use super::journal::{fingerprint, survivor, Journal};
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
    /// Worker threads, each judging one mutant at a time in its own copy of the shaders (the
    /// prop oracle runs on one core, so two workers keep lavapipe's two busy).
    pub jobs: usize,
    /// Append every verdict to this file as it comes, and reuse the verdicts already in it
    /// for the same shaders, cases, seed and goldens ([`super::journal`]).
    pub journal: Option<PathBuf>,
    /// With a journal: judge again the survivors it holds (after tests were added), reusing
    /// only its kills.
    pub rejudge_survivors: bool,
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
            jobs: std::thread::available_parallelism().map_or(1, |n| n.get()),
            journal: None,
            rejudge_survivors: false,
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
        "fused.wgsl" | "fused_compute.wgsl" | "factors.lib.wgsl" => &["fused", "frame"],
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

/// The first GPU golden case that fails on the shaders in `dir`, `None` when every one passes.
fn golden_kill(dir: &Path) -> std::result::Result<Option<String>, String> {
    let gopts = crate::golden::Options {
        // Beside the shaders, in the worker's own copy (only `.wgsl` files are shaders).
        out: dir.join("golden-out"),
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
        (None, Ok(None)) => (survivor(m), None),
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
                    .trim();
                // A report's own first line may already name its pass.
                let what = what.strip_prefix(&format!("prop {}: ", r.pass)).unwrap_or(what);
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

/// A fresh temporary directory holding a copy of `opts.shaders`, removed when it drops (also on
/// panic). The tree's shaders/ is only ever read.
fn shader_copy(opts: &Options) -> Result<(tempfile::TempDir, Vec<(String, String)>)> {
    let tmp = tempfile::Builder::new()
        .prefix("inkwash-mutate-")
        .tempdir()
        .context("creating a temporary directory")?;
    let dir = tmp.path().to_path_buf();
    copy_shaders(&opts.shaders, &dir)?;
    let originals = crate::validate::wgsl_files(&dir)
        .into_iter()
        .map(|f| {
            let s = std::fs::read_to_string(dir.join(&f)).unwrap_or_default();
            (f, s)
        })
        .collect();
    Ok((tmp, originals))
}

/// Writes `m` into the copy `dir`, judges it and restores the file.
fn judge_in(
    m: Mutant,
    dir: &Path,
    originals: &[(String, String)],
    ctx: &inkwash_gpu::GpuContext,
    opts: &Options,
) -> Result<Judged> {
    let t = Instant::now();
    let src = originals
        .iter()
        .find(|(f, _)| *f == m.file)
        .map(|(_, s)| s.clone())
        .unwrap_or_default();
    std::fs::write(dir.join(&m.file), m.apply(&src)).with_context(|| format!("writing the mutant of {}", m.file))?;
    let (verdict, golden) = judge(&m, dir, ctx, opts);
    std::fs::write(dir.join(&m.file), &src).with_context(|| format!("restoring {}", m.file))?;
    Ok(Judged {
        mutant: m,
        verdict,
        golden,
        time: t.elapsed(),
    })
}

/// The line `--verbose` prints for one judged mutant.
fn progress_line(j: &Judged, i: usize, total: usize, goldens: bool, reused: bool) -> String {
    let v = match &j.verdict {
        Verdict::KilledByValidate(w) => format!("killed by validate ({w})"),
        Verdict::KilledByProp(w) => format!("killed ({w})"),
        Verdict::KilledByGolden(w) => format!("killed ({w})"),
        Verdict::Survived(Some(_)) => "SURVIVED (known equivalent)".to_string(),
        Verdict::Survived(None) => "SURVIVED".to_string(),
        Verdict::SurvivedKnown(_) => "SURVIVED (known, not equivalent)".to_string(),
        Verdict::Error(e) => format!("ERROR {e}"),
    };
    let alone = match (&j.verdict, &j.golden) {
        (Verdict::KilledByProp(_), Some(g)) => format!("; also {g}"),
        (Verdict::KilledByProp(_), None) if goldens => "; not by the goldens".to_string(),
        _ => String::new(),
    };
    format!(
        "mutant {i}/{total} {}: {v}{alone} [{:.1} s{}]",
        j.mutant.describe(),
        j.time.as_secs_f64(),
        if reused { ", from the journal" } else { "" }
    )
}

/// Runs the given mutants (of files in `opts.shaders`), on `opts.jobs` workers, each with its
/// own copy of the shaders; verdicts already in `opts.journal` (same fingerprint) are reused,
/// and every new one is appended to it as soon as it is judged.
pub fn run_mutants(opts: &Options, selected: Vec<Mutant>) -> Result<Report> {
    let start = Instant::now();
    let generated = selected.len();
    let ctx = crate::prop::context(true)?.context("mutation testing needs a GPU adapter")?;
    let mut journal = match &opts.journal {
        Some(p) => Some(Journal::open(
            p,
            fingerprint(&opts.shaders, opts.cases, opts.seed, opts.goldens)?,
        )?),
        None => None,
    };
    let total = selected.len();
    let mut slots: Vec<Option<Judged>> = Vec::with_capacity(total);
    let mut suites: Vec<String> = Vec::new();
    let mut reused = 0;
    let mut todo: Vec<(usize, Mutant)> = Vec::new();
    for (i, m) in selected.into_iter().enumerate() {
        let old = journal.as_ref().and_then(|j| j.get(&m)).filter(|e| {
            !(opts.rejudge_survivors && matches!(e.verdict, Verdict::Survived(None) | Verdict::SurvivedKnown(_)))
        });
        match old {
            Some(e) => {
                let j = Judged {
                    mutant: m,
                    verdict: e.verdict,
                    golden: e.golden,
                    time: e.time,
                };
                if opts.verbose {
                    eprintln!("{}", progress_line(&j, i + 1, total, opts.goldens, true));
                }
                if !suites.contains(&e.suite) {
                    suites.push(e.suite);
                }
                reused += 1;
                slots.push(Some(j));
            }
            None => {
                slots.push(None);
                todo.push((i, m));
            }
        }
    }
    if let Some(j) = &journal {
        if !todo.is_empty() && !suites.iter().any(|s| s == j.this_suite()) {
            suites.push(j.this_suite().to_string());
        }
    }
    // The baseline: the unmutated copy must pass everything a mutant is judged by, or every
    // mutant would count as killed.
    if !todo.is_empty() {
        let (tmp, _) = shader_copy(opts)?;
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
        match judge(&baseline, tmp.path(), &ctx, opts).0 {
            Verdict::Survived(_) => {}
            v => anyhow::bail!(
                "the unmutated shaders fail the suite a mutant is judged by ({v:?}); with --cases {} every \
                 mutant would count as killed: fix that first, or run fewer cases",
                opts.cases
            ),
        }
    }
    let queue = Mutex::new(todo.into_iter());
    let done = Mutex::new((&mut slots, &mut journal, reused));
    let jobs = opts.jobs.max(1);
    std::thread::scope(|s| -> Result<()> {
        let workers: Vec<_> = (0..jobs)
            .map(|_| {
                s.spawn(|| -> Result<()> {
                    let (tmp, originals) = shader_copy(opts)?;
                    loop {
                        let Some((i, m)) = queue.lock().expect("queue").next() else {
                            return Ok(());
                        };
                        let j = judge_in(m, tmp.path(), &originals, &ctx, opts)?;
                        let mut d = done.lock().expect("results");
                        if let Some(journal) = d.1.as_mut() {
                            journal.append(&j)?;
                        }
                        d.2 += 1;
                        if opts.verbose {
                            eprintln!("{}", progress_line(&j, d.2, total, opts.goldens, false));
                        }
                        d.0[i] = Some(j);
                    }
                })
            })
            .collect();
        for w in workers {
            w.join().map_err(|_| anyhow::anyhow!("a mutate worker panicked"))??;
        }
        Ok(())
    })?;
    Ok(Report {
        results: slots.into_iter().flatten().collect(),
        generated,
        elapsed: start.elapsed(),
        reused,
        suites: if journal.is_some() { suites.len() } else { 0 },
    })
}
