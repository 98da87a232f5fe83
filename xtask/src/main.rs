//! `cargo xtask`: inkwash's developer tasks. A thin clap front end; the work is in the
//! `xtask` library (one module per command), which `xtask/tests/` also runs.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// inkwash developer tasks (run as `cargo xtask <command>`).
#[derive(Parser, Debug)]
#[command(name = "cargo xtask", bin_name = "cargo xtask")]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand, Debug)]
enum Cmd {
    /// Render every case in goldens/ and compare it with its golden PNG (FLIP + abs error);
    /// writes target/golden/report.html.
    Golden {
        /// Rewrite the goldens that fail or are missing (with --filter: every one selected).
        #[arg(long)]
        bless: bool,
        /// Only the cases whose name contains NAME.
        #[arg(long, value_name = "NAME")]
        filter: Option<String>,
        /// Regenerate goldens/inputs/*.png from their generator, then stop.
        #[arg(long, conflicts_with_all = ["bless", "filter"])]
        regen_inputs: bool,
    },
    /// Parity checks: passes ↔ shaders ↔ CPU mirrors ↔ goldens, duplicated WGSL functions,
    /// tolerance comments, README test command ↔ .ci/run.
    Tidy,
    /// naga validation of every shaders/*.wgsl (composed, with the requested features'
    /// capabilities), reflection vs the Rust bind group layouts, and the parity checks.
    Validate {
        /// Validate the WGSL in DIR instead of shaders/.
        #[arg(long, value_name = "DIR")]
        shader_dir: Option<std::path::PathBuf>,
    },
    /// Differential property tests, GPU vs the CPU mirror, pass by pass (+ the whole frame).
    Prop {
        /// Cases per pass (over all formats; --deep runs 10000 per format).
        #[arg(long, default_value_t = xtask::prop::CI_CASES)]
        cases: u32,
        /// Seed (each pass derives its own from it).
        #[arg(long, default_value_t = xtask::prop::DEFAULT_SEED)]
        seed: u64,
        /// Only this pass (repeatable): geometry, any post pass of the registry (wobble, edge, …), pigment-object, fused, frame.
        #[arg(long = "pass", value_name = "NAME")]
        passes: Vec<String>,
        /// Only this intermediate format (repeatable): rgba8unorm, rgba16float, rgba32float.
        #[arg(long = "format", value_name = "F")]
        formats: Vec<inkwash_gpu::IntermediateFormat>,
        /// Read the WGSL from DIR at run time instead of the embedded shaders.
        #[arg(long, value_name = "DIR")]
        shader_dir: Option<std::path::PathBuf>,
        /// Rerun exactly one case, from the token a failure printed (or @FILE).
        #[arg(long, value_name = "TOKEN", conflicts_with_all = ["cases", "seed", "passes", "formats"])]
        replay: Option<String>,
        /// The whole-frame check renders the teapot only, not ../shared/models.
        #[arg(long)]
        no_models: bool,
        /// The deep run: 10000 cases per pass per intermediate format (per kernel and format for fused), each kind its own run.
        #[arg(long, conflicts_with_all = ["cases", "replay"])]
        deep: bool,
        /// The oracle self-test on the CPU alone: the oracle must admit the f32 and f64 mirrors on every case (post passes and fused; no GPU).
        #[arg(long, conflicts_with_all = ["replay", "shader_dir", "formats"])]
        oracle_only: bool,
    },
    /// Mutation testing of the WGSL (in a temporary copy): how many mutants the tests kill.
    Mutate {
        /// Run at most N mutants, spread evenly over all of them.
        #[arg(long, value_name = "N")]
        budget: Option<usize>,
        /// Only mutants whose description (file:line:col (fn) op `a` → `b`) contains TEXT.
        #[arg(long, value_name = "TEXT")]
        filter: Option<String>,
        /// Prop cases per pass per mutant.
        #[arg(long, default_value_t = 64)]
        cases: u32,
        /// Skip the golden cases (prop only).
        #[arg(long)]
        no_goldens: bool,
        /// List the mutants and stop.
        #[arg(long)]
        list: bool,
        /// Worker threads, each judging one mutant at a time (default: the cores).
        #[arg(long, value_name = "N")]
        jobs: Option<usize>,
        /// Append each verdict to FILE as it comes; verdicts already there for the same
        /// shaders, cases, seed and goldens are reused (resume an interrupted run).
        #[arg(long, value_name = "FILE")]
        journal: Option<std::path::PathBuf>,
        /// With --journal: judge its survivors again, reuse only its kills.
        #[arg(long, requires = "journal")]
        rejudge_survivors: bool,
    },
    /// Every CI step in order (validate, tidy, prop, golden), one summary line each.
    Ci,
    /// The pigment layer's flicker over a turntable (mean per-pixel change of its darkening
    /// factor between consecutive frames, motion-compensated), screen vs object space.
    Flicker {
        /// Scene: teapot (default), sphere, torus or an OBJ path.
        #[arg(long, default_value = "teapot")]
        scene: String,
        /// Frames in one orbit.
        #[arg(long, default_value_t = 36)]
        frames: u32,
        /// Image width and height.
        #[arg(long, default_value_t = 256)]
        size: u32,
        /// Style: watercolour or ink.
        #[arg(long, default_value = "watercolour")]
        style: String,
    },
    /// Run time against error for every variant, the performance targets, scaling, a peer;
    /// writes target/bench/report.md (+ .json, time_vs_error.png, scaling.png).
    Bench {
        /// Fewer frames, no 4K / 1M-triangle cases.
        #[arg(long)]
        quick: bool,
        /// Frames timed per configuration.
        #[arg(long, default_value_t = 12)]
        frames: u32,
        /// Save this run as target/bench/baselines/NAME.json.
        #[arg(long, value_name = "NAME")]
        save_baseline: Option<String>,
        /// Flag passes > 10% slower (as ratios to the copy floor) than baseline NAME.
        #[arg(long, value_name = "NAME")]
        baseline: Option<String>,
        /// Skip the OpenCV comparison.
        #[arg(long)]
        no_peer: bool,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let ok = match cli.command {
        Cmd::Golden {
            bless,
            filter,
            regen_inputs,
        } => golden(bless, filter, regen_inputs),
        Cmd::Tidy => tidy(),
        Cmd::Validate { shader_dir } => validate(shader_dir),
        Cmd::Prop {
            cases,
            seed,
            passes,
            formats,
            shader_dir,
            replay,
            no_models,
            deep,
            oracle_only,
        } => prop(
            cases,
            seed,
            passes,
            formats,
            shader_dir,
            replay,
            no_models,
            deep,
            oracle_only,
        ),
        Cmd::Mutate {
            budget,
            filter,
            cases,
            no_goldens,
            list,
            jobs,
            journal,
            rejudge_survivors,
        } => mutate(
            xtask::mutate::Options {
                budget,
                filter,
                cases,
                goldens: !no_goldens,
                jobs: jobs.unwrap_or(xtask::mutate::Options::default().jobs),
                journal,
                rejudge_survivors,
                ..Default::default()
            },
            list,
        ),
        Cmd::Ci => Ok(xtask::ci::run()),
        Cmd::Flicker {
            scene,
            frames,
            size,
            style,
        } => flicker(scene, frames, size, &style),
        Cmd::Bench {
            quick,
            frames,
            save_baseline,
            baseline,
            no_peer,
        } => bench(xtask::bench::Options {
            quick,
            frames,
            save_baseline,
            baseline,
            peer: !no_peer,
            ..Default::default()
        }),
    };
    match ok {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn golden(bless: bool, filter: Option<String>, regen_inputs: bool) -> anyhow::Result<bool> {
    let opts = xtask::golden::Options {
        bless,
        filter,
        ..Default::default()
    };
    if regen_inputs {
        for path in xtask::golden::write_inputs(&opts.goldens, true)? {
            eprintln!("wrote {}", xtask::paths::display(&path));
        }
        return Ok(true);
    }
    let summary = xtask::golden::run(&opts)?;
    println!("golden: {}", summary.line());
    println!("report: {}", summary.report.display());
    if !bless && summary.blessable() {
        println!("to accept the new images (after looking at them in the report): cargo xtask golden --bless");
    }
    Ok(summary.ok())
}

fn flicker(scene: String, frames: u32, size: u32, style: &str) -> anyhow::Result<bool> {
    let style = inkwash_math::Style::parse(style).ok_or_else(|| anyhow::anyhow!("unknown style '{style}'"))?;
    let opts = xtask::flicker::Options {
        scene,
        style,
        frames,
        width: size,
        height: size,
    };
    let [screen, object] = xtask::flicker::run(&opts)?;
    for s in [screen, object] {
        println!(
            "flicker {:<6}: {:.5} (mean |Δk| per pixel, {:.0} pixels per frame pair)",
            s.space.name(),
            s.mean,
            s.pixels
        );
    }
    println!("ratio screen / object: {:.1}×", screen.mean / object.mean);
    Ok(true)
}

fn bench(opts: xtask::bench::Options) -> anyhow::Result<bool> {
    let r = xtask::bench::run(&opts)?;
    for t in &r.targets {
        println!(
            "target {}: {} — {}",
            t.id,
            if t.met { "met" } else { "NOT met" },
            t.measured
        );
    }
    for x in &r.regressions {
        println!("regression: {x}");
    }
    println!("report: {}", xtask::paths::display(&opts.out.join("report.md")));
    Ok(r.regressions.is_empty())
}

fn validate(shader_dir: Option<std::path::PathBuf>) -> anyhow::Result<bool> {
    let root = xtask::paths::root();
    let dir = shader_dir.unwrap_or_else(|| xtask::validate::default_shader_dir(&root));
    let report = xtask::validate::run(&root, &dir);
    xtask::validate::print(&report);
    Ok(report.failed() == 0)
}

#[allow(clippy::too_many_arguments)]
fn prop(
    cases: u32,
    seed: u64,
    passes: Vec<String>,
    formats: Vec<inkwash_gpu::IntermediateFormat>,
    shader_dir: Option<std::path::PathBuf>,
    replay: Option<String>,
    no_models: bool,
    deep: bool,
    oracle_only: bool,
) -> anyhow::Result<bool> {
    use xtask::prop;
    if let Some(token) = replay {
        let r = prop::replay(&token, shader_dir, xtask::gpu::required())?;
        if let prop::Status::Fail(report) = &r.status {
            println!("{report}");
        }
        println!("{}", r.line());
        return Ok(matches!(r.status, prop::Status::Pass));
    }
    let cfg = prop::Config {
        cases,
        seed,
        passes: match (passes.is_empty(), oracle_only) {
            (false, _) => passes,
            (true, false) => prop::PASSES.iter().map(|s| s.to_string()).collect(),
            (true, true) => prop::oracle_passes(),
        },
        oracle_only,
        deep,
        shader_dir,
        formats: (!formats.is_empty()).then_some(formats),
        models: !no_models,
        ..prop::Config::default()
    };
    let summary = prop::run(&cfg)?;
    println!();
    for r in &summary.results {
        println!("{}", r.line());
    }
    println!(
        "prop: {} passed, {} failed, {} skipped ({:.1} s, {})",
        summary.passed(),
        summary.failed(),
        summary.skipped(),
        summary.elapsed.as_secs_f64(),
        summary.adapter
    );
    Ok(summary.failed() == 0)
}

fn mutate(opts: xtask::mutate::Options, list: bool) -> anyhow::Result<bool> {
    if list {
        let all = xtask::mutate::mutants(&opts.shaders)?;
        for m in &all {
            if opts.filter.as_ref().is_none_or(|f| m.describe().contains(f.as_str())) {
                println!("{}", m.describe());
            }
        }
        println!("{} mutants", all.len());
        return Ok(true);
    }
    let report = xtask::mutate::run(&opts)?;
    print!("{}", report.summary());
    Ok(report.missing() == 0 && report.errors() == 0)
}

fn tidy() -> anyhow::Result<bool> {
    let mut failed = 0;
    for (name, problems) in xtask::tidy::run_all(&xtask::paths::root()) {
        if problems.is_empty() {
            println!("tidy {name}: ok");
        } else {
            failed += 1;
            for p in &problems {
                println!("tidy {name}: {p}");
            }
        }
    }
    let total = xtask::tidy::CHECKS.len();
    println!("tidy: {} passed, {failed} failed", total - failed);
    Ok(failed == 0)
}
