//! One property under proptest ([`run_prop`]: seeded per pass, shrunk, with a replay
//! command for the minimal case) and the whole-frame check ([`run_frame`]).

use std::cell::{Cell, RefCell};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use proptest::strategy::BoxedStrategy;
use proptest::test_runner::{Config as PtConfig, RngAlgorithm, TestCaseError, TestError, TestRng, TestRunner};

use super::{frame, Config, Gpu, Mismatch, PassResult, Status, FRAME_SIZE};

fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

fn rng_for(seed: u64, pass: &str) -> TestRng {
    let mut s = seed;
    for b in pass.bytes() {
        s = mix(s ^ u64::from(b));
    }
    let mut bytes = [0u8; 32];
    for (i, chunk) in bytes.chunks_mut(8).enumerate() {
        chunk.copy_from_slice(&mix(s.wrapping_add(i as u64)).to_le_bytes());
    }
    TestRng::from_seed(RngAlgorithm::ChaCha, &bytes)
}

fn pt_config(cases: u32, shrink: bool) -> PtConfig {
    PtConfig {
        cases,
        failure_persistence: None,
        max_shrink_iters: if shrink { 1024 } else { 0 },
        max_shrink_time: if shrink { 90_000 } else { 0 },
        max_local_rejects: 65536,
        max_global_rejects: 1024,
        max_flat_map_regens: 1_000_000,
        fork: false,
        timeout: 0,
        verbose: 0,
        source_file: None,
        test_name: None,
        rng_algorithm: RngAlgorithm::ChaCha,
        ..PtConfig::default()
    }
}

/// A short token goes on the command line; a long one into `target/prop/<pass>-<seed>.token`
/// (the command then reads it with `@FILE`).
fn replay_command(pass: &str, seed: u64, token: &str, shader_dir: &Option<PathBuf>) -> String {
    let dir = shader_dir
        .as_ref()
        .map(|d| format!(" --shader-dir {}", d.display()))
        .unwrap_or_default();
    if token.len() <= 3000 {
        return format!("cargo xtask prop{dir} --replay {token}");
    }
    let path = crate::paths::target_dir()
        .join("prop")
        .join(format!("{pass}-{seed}.token"));
    let _ = std::fs::create_dir_all(path.parent().unwrap_or(&path));
    let _ = std::fs::write(&path, token);
    format!("cargo xtask prop{dir} --replay @{}", path.display())
}

/// Runs the property of one pass with `cases` cases; `gpu` is what `check` runs on (the
/// device, or `()` for the oracle self-test on the CPU).
#[allow(clippy::too_many_arguments)]
pub(super) fn run_prop<T: std::fmt::Debug + Clone, C>(
    name: &str,
    cfg: &Config,
    gpu: &RefCell<C>,
    strategy: BoxedStrategy<T>,
    check: fn(&mut C, &T) -> Result<usize, Mismatch>,
    encode: fn(&T) -> String,
    reduce: fn(&T) -> Vec<T>,
    kind: fn(&T) -> String,
) -> PassResult {
    let start = Instant::now();
    let mut runner = TestRunner::new_with_rng(pt_config(cfg.cases, cfg.shrink), rng_for(cfg.seed, name));
    let passed = Cell::new(0u32);
    let texels = Cell::new(0u64);
    let by_kind = std::cell::RefCell::new(std::collections::BTreeMap::<String, u32>::new());
    let result = runner.run(&strategy, |case| {
        let r = check(&mut gpu.borrow_mut(), &case);
        match r {
            Ok(n) => {
                passed.set(passed.get() + 1);
                *by_kind.borrow_mut().entry(kind(&case)).or_default() += 1;
                texels.set(texels.get() + n as u64);
                Ok(())
            }
            Err(mm) => Err(TestCaseError::fail(mm.render())),
        }
    });
    let elapsed = start.elapsed();
    // Counted once per case that ran and passed (re-runs during shrinking included, but a
    // run that passes does not shrink): on success, the cases that really ran.
    let cases = passed.get();
    let by_kind: Vec<(String, u32)> = by_kind.into_inner().into_iter().collect();
    match result {
        Ok(()) => PassResult {
            pass: name.to_string(),
            cases,
            by_kind: by_kind.clone(),
            texels: texels.get(),
            status: Status::Pass,
            elapsed,
            token: None,
        },
        Err(TestError::Fail(reason, minimal)) => {
            // proptest's shrinking of a flat-mapped image keeps its size unless a fresh
            // smaller image happens to fail too; finish with a greedy crop that keeps every
            // texel's coordinates (so texture positions are unchanged).
            let (minimal, reason) = if cfg.shrink {
                let mut best = minimal;
                let mut message = reason.message().to_string();
                'outer: loop {
                    for cand in reduce(&best) {
                        if let Err(mm) = check(&mut gpu.borrow_mut(), &cand) {
                            message = mm.render();
                            best = cand;
                            continue 'outer;
                        }
                    }
                    break;
                }
                (best, message)
            } else {
                (minimal, reason.message().to_string())
            };
            let token = encode(&minimal);
            let mut s = String::new();
            let _ = writeln!(s, "prop {name}: FAILED (seed {})", cfg.seed);
            let _ = writeln!(
                s,
                "minimal failing case{}:",
                if cfg.shrink { " (shrunk)" } else { " (not shrunk)" }
            );
            for line in format!("{minimal:?}").lines() {
                let _ = writeln!(s, "  {line}");
            }
            s += &reason;
            if !s.ends_with('\n') {
                s.push('\n');
            }
            let _ = writeln!(
                s,
                "rerun exactly this case: {}",
                replay_command(name, cfg.seed, &token, &cfg.shader_dir)
            );
            let dir = cfg
                .shader_dir
                .as_ref()
                .map(|d| format!(" --shader-dir {}", d.display()))
                .unwrap_or_default();
            let _ = writeln!(
                s,
                "rerun the search:        cargo xtask prop{dir} --pass {name} --seed {} --cases {}",
                cfg.seed, cfg.cases
            );
            PassResult {
                pass: name.to_string(),
                cases: passed.get(),
                by_kind: by_kind.clone(),
                texels: texels.get(),
                status: Status::Fail(s),
                elapsed,
                token: Some(token),
            }
        }
        Err(TestError::Abort(r)) => PassResult {
            pass: name.to_string(),
            cases,
            by_kind: by_kind.clone(),
            texels: texels.get(),
            status: Status::Error(format!("proptest aborted: {r}")),
            elapsed,
            token: None,
        },
    }
}

/// The whole-frame check: every scene of [`frame::scenes`] by FLIP and an error histogram.
pub(super) fn run_frame(cfg: &Config, gpu: &RefCell<Gpu>) -> PassResult {
    let start = Instant::now();
    let mut lines = String::new();
    let mut failures = String::new();
    let mut n = 0;
    let mut by_kind = std::collections::BTreeMap::<String, u32>::new();
    let scenes = frame::scenes(cfg.models).unwrap_or_else(|e| {
        let _ = writeln!(failures, "  {e}");
        Vec::new()
    });
    for (name, spec) in scenes {
        match frame::check_scene(&mut gpu.borrow_mut(), &name, &spec, FRAME_SIZE) {
            Ok(results) => {
                for r in results {
                    n += 1;
                    *by_kind.entry(r.format.name().to_string()).or_default() += 1;
                    let _ = writeln!(lines, "  {}", r.line());
                    if !r.violations.is_empty() {
                        let _ = writeln!(failures, "  {}: {}", r.name, r.violations.join("; "));
                        let _ = writeln!(failures, "{}", r.histogram());
                    }
                }
            }
            Err(e) => {
                let _ = writeln!(failures, "  {name}: {e}");
            }
        }
    }
    if cfg.verbose {
        eprint!(
            "prop frame (CPU reference vs GPU, {}×{}):\n{lines}",
            FRAME_SIZE.0, FRAME_SIZE.1
        );
    }
    let status = if failures.is_empty() {
        Status::Pass
    } else {
        let b = [frame::F32_BOUNDS, frame::F16_BOUNDS, frame::UNORM8_BOUNDS];
        let each = |f: fn(&frame::Bounds) -> f64| b.iter().map(|x| format!("{}", f(x))).collect::<Vec<_>>().join(" / ");
        Status::Fail(format!(
            "prop frame: FAILED (bounds, rgba32float / rgba16float / rgba8unorm: flip mean ≤ {}, p99 ≤ {}, > 2 LSB ≤ {} (fraction), > 31 LSB ≤ {})\n{lines}{failures}",
            each(|x| x.flip_mean),
            each(|x| x.flip_p99),
            each(|x| x.over_2),
            each(|x| x.over_32),
        ))
    };
    PassResult {
        pass: "frame".to_string(),
        cases: n,
        by_kind: by_kind.into_iter().collect(),
        texels: u64::from(n) * u64::from(FRAME_SIZE.0 * FRAME_SIZE.1),
        status,
        elapsed: start.elapsed(),
        token: None,
    }
}
