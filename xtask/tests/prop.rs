//! `cargo xtask prop` under `cargo test`: every pass at `prop::CI_CASES` (256) cases with
//! the source tree's seed (`prop::tree_seed`, so each change draws new cases), the oracle
//! self-test, the whole-frame comparison, and the tool's own contract: a semantically broken shader fails
//! with a shrunk case and a replay command that reproduces exactly that case.
//!
//! GPU work follows the "GPU required means required" rule: without an adapter each test
//! skips loudly, and with `INKWASH_REQUIRE_GPU=1` that is a failure.

use xtask::prop::{self, Config, Status};

/// The seed of this tree ([`prop::tree_seed`]), printed once per test.
fn seed() -> u64 {
    let seed = prop::tree_seed();
    eprintln!("prop: seed {seed} (the source tree's hash; rerun with --seed {seed})");
    seed
}

fn run_pass(pass: &str) {
    let cfg = Config {
        passes: vec![pass.to_string()],
        seed: seed(),
        verbose: true,
        ..Config::default()
    };
    let summary = prop::run(&cfg).expect("prop suite runs");
    for r in &summary.results {
        eprintln!("{}", r.line());
        match &r.status {
            Status::Pass | Status::Skipped(_) => {}
            Status::Fail(report) => panic!("{report}"),
            Status::Error(e) => panic!("prop {pass}: {e}"),
        }
    }
    if summary.skipped() == 0 {
        assert_counts(pass, &summary.results[0]);
    }
}

/// The counts a passing run reports are the ones that ran: `CI_CASES` cases (the frame
/// check: every scene × style × variant × format), split over every supported intermediate
/// format (and for the fused pass every kernel × format), each kind run at least once, the
/// kinds adding up to the total, and texels compared.
fn assert_counts(pass: &str, r: &prop::PassResult) {
    use inkwash_gpu::{FusedKernel, IntermediateFormat};
    if pass == "helpers" {
        // One case per table row, every table run: the counts the tables hold.
        let want = prop::helpers::table_sizes(seed());
        assert_eq!(r.by_kind, want, "helpers: the tables that ran");
        assert_eq!(r.cases, want.iter().map(|(_, n)| n).sum::<u32>(), "helpers");
        assert_eq!(r.texels, u64::from(r.cases), "helpers: one output row per case");
        return;
    }
    let ctx = inkwash_gpu::GpuContext::new().expect("an adapter (prop ran on one)");
    let formats: Vec<&str> = IntermediateFormat::ALL
        .into_iter()
        .filter(|f| ctx.supports_format(*f))
        .map(IntermediateFormat::name)
        .collect();
    let mut expected: Vec<String> = if pass == "fused" {
        FusedKernel::ALL
            .into_iter()
            .flat_map(|k| formats.iter().map(move |f| format!("{}/{f}", k.name())))
            .collect()
    } else {
        formats.iter().map(|f| f.to_string()).collect()
    };
    expected.sort();
    let kinds: Vec<String> = r.by_kind.iter().map(|(k, _)| k.clone()).collect();
    assert_eq!(kinds, expected, "{pass}: the kinds of case that ran");
    assert!(r.by_kind.iter().all(|(_, n)| *n > 0), "{pass}: {:?}", r.by_kind);
    assert_eq!(
        r.by_kind.iter().map(|(_, n)| n).sum::<u32>(),
        r.cases,
        "{pass}: {:?}",
        r.by_kind
    );
    assert!(r.texels > 0, "{pass}: no texels compared");
    if pass == "frame" {
        let scenes = prop::frame::scenes(true).expect("the shared models").len() as u32;
        for (format, n) in &r.by_kind {
            assert_eq!(*n, scenes * 2 * 2, "frame {format}: scenes × styles × variants");
        }
    } else {
        assert_eq!(r.cases, prop::CI_CASES, "{pass}");
    }
}

#[test]
fn prop_geometry() {
    run_pass("geometry");
}

#[test]
fn prop_wobble() {
    run_pass("wobble");
}

#[test]
fn prop_edge() {
    run_pass("edge");
}

#[test]
fn prop_pigment() {
    run_pass("pigment");
}

#[test]
fn prop_pigment_object() {
    run_pass("pigment-object");
}

#[test]
fn prop_paper() {
    run_pass("paper");
}

#[test]
fn prop_fused() {
    run_pass("fused");
}

#[test]
fn prop_helpers() {
    run_pass("helpers");
}

#[test]
fn prop_frame() {
    run_pass("frame");
}

/// The properties with a test of their own above.
const OWN_TESTS: &[&str] = &[
    "helpers",
    "geometry",
    "wobble",
    "edge",
    "pigment",
    "pigment-object",
    "paper",
    "fused",
    "frame",
];

/// Every other property of the registry's passes (a pass added since: `granulation`, …).
#[test]
fn prop_every_other_registered_pass() {
    for pass in prop::PASSES.iter().filter(|p| !OWN_TESTS.contains(p)) {
        run_pass(pass);
    }
}

// CI's depth, checked when this file compiles.
const _: () = assert!(prop::CI_CASES >= 256);

#[test]
fn the_default_config_runs_ci_depth() {
    assert_eq!(Config::default().cases, prop::CI_CASES);
}

/// A sign flipped in `darken` (eq. 3.1) in a scratch copy of shaders/: the edge property
/// fails, the case is shrunk to a handful of texels, the report has the table and the
/// commands, and `--replay` of its token fails the same way; the unbroken shaders pass the
/// same replayed case.
#[test]
fn a_broken_darken_fails_with_a_shrunk_case_that_replays() {
    let Some(ctx) = prop::context(xtask::gpu::required()).expect("context") else {
        return;
    };
    drop(ctx);
    let root = xtask::paths::root();
    let tmp = tempfile::tempdir().unwrap();
    for f in xtask::validate::wgsl_files(&root.join("shaders")) {
        let mut text = std::fs::read_to_string(root.join("shaders").join(&f)).unwrap();
        if f == "common.wgsl" {
            // The first `-` of darken's body flipped to `+`: C·(1 + (1 − C)(d − 1)).
            let m = xtask::mutate::mutants_of(&f, &text)
                .into_iter()
                .find(|m| m.function == "darken" && m.original == "-" && m.op == xtask::mutate::Operator::Arith)
                .expect("darken has a subtraction");
            eprintln!("mutant: {}", m.describe());
            text = m.apply(&text);
        }
        std::fs::write(tmp.path().join(&f), text).unwrap();
    }
    let cfg = Config {
        passes: vec!["edge".to_string()],
        cases: 64,
        shader_dir: Some(tmp.path().to_path_buf()),
        formats: Some(vec![inkwash_gpu::IntermediateFormat::Rgba32Float]),
        ..Config::default()
    };
    let summary = prop::run(&cfg).unwrap();
    let r = &summary.results[0];
    let Status::Fail(report) = &r.status else {
        panic!("the broken darken was not caught: {}", r.line());
    };
    eprintln!("{report}");
    assert!(report.contains("minimal failing case (shrunk)"), "{report}");
    assert!(report.contains("texels outside the acceptance"), "{report}");
    assert!(
        report.contains("expected (f32 mirror)") && report.contains("actual (GPU)"),
        "{report}"
    );
    assert!(report.contains("rerun exactly this case: cargo xtask prop"), "{report}");
    assert!(report.contains(&format!("--seed {}", cfg.seed)), "{report}");
    let token = r.token.clone().expect("a replay token");
    // Shrunk: the image is small.
    let (_, mut dec) = prop::codec::Dec::parse(&token).unwrap();
    let case =
        prop::post::PostCase::decode(inkwash_gpu::PostPass::Step(&inkwash_math::registry::EDGE), &mut dec).unwrap();
    assert!(case.input.data.len() <= 16, "not shrunk: {case:?}");
    // The token replays exactly that failure, and the real shaders pass it.
    let again = prop::replay(&token, Some(tmp.path().to_path_buf()), false).unwrap();
    assert!(matches!(again.status, Status::Fail(_)), "replay did not fail");
    let good = prop::replay(&token, None, false).unwrap();
    assert!(
        matches!(good.status, Status::Pass),
        "the real shaders fail the replayed case"
    );
}

#[test]
fn replay_tokens_round_trip() {
    use proptest::strategy::{Strategy, ValueTree};
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    for pass in inkwash_gpu::PostPass::all() {
        let s = prop::post::strategy(pass, inkwash_gpu::IntermediateFormat::ALL.to_vec());
        for _ in 0..8 {
            let case = s.new_tree(&mut runner).unwrap().current();
            let token = case.encode();
            let (name, mut dec) = prop::codec::Dec::parse(&token).unwrap();
            assert_eq!(name, pass.name());
            let back = prop::post::PostCase::decode(pass, &mut dec).unwrap();
            assert_eq!(back.encode(), token);
        }
    }
    let s = prop::geometry::strategy(inkwash_gpu::IntermediateFormat::ALL.to_vec());
    for _ in 0..8 {
        let case = s.new_tree(&mut runner).unwrap().current();
        let token = case.encode();
        let (_, mut dec) = prop::codec::Dec::parse(&token).unwrap();
        assert_eq!(prop::geometry::GeoCase::decode(&mut dec).unwrap().encode(), token);
    }
}

/// Former failures are data: each `tests/regressions/*.token` is a case that deeper runs
/// than CI's found the oracle wrong on (with correct shaders), replayed here and required to
/// pass now that the oracle is fixed, so the fix cannot quietly come undone.
///
/// - `wobble-oracle-rejected-mirror`: the oracle's set excluded the f32 mirror itself (GPU
///   equal to the mirror); texture_scale 0.0195, D −1.46, a 1×2 paper.
/// - `wobble-nan-tap-cell-boundary`: a sample position spanning a cell boundary whose upper
///   cell has a NaN tap; the oracle evaluated the boundary only in the upper cell and lost
///   the lower cell's limit (`axis_points` now takes both).
/// - `wobble-centred-grain-ulp`: the centred wobble's `g − ½` cancels the ±1 ULP of
///   lavapipe's unorm8 conversion of the grain, 12 ULP at the output (`UNORM8_TAP`).
/// - `geometry-denormal-normal`: a normal (0, 5.8e-21, 0) whose |n|² is an f32 denormal,
///   rounded on the absolute denormal grid, so the f32 mirror's normalised normal is 1e-5
///   off (the geometry oracle's `normalize` now widens by it).
/// - `fused-split-242-ulp`: the GPU was 242 ULP (1.4e-8 absolute) below the oracle's lower
///   bound for the paper-lit red channel at paper strength −1.48 (the normal map's `2n − 1`
///   cancels the same conversion ULP).
/// - `fused-identity-chain-passthrough`: every pass of the fused chain at its identity
///   (edge density exactly 1, the rest 0), so the kernel is skipped and its output is the
///   Rgba32Float input itself, with a channel at 1.19; the check held it to the rgba8unorm
///   target's clamp and grid (it now accepts a skipped chain's output as stored).
#[test]
fn former_failures_pass() {
    let dir = xtask::paths::root().join("xtask/tests/regressions");
    let mut tokens: Vec<_> = std::fs::read_dir(&dir)
        .expect("xtask/tests/regressions")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "token"))
        .collect();
    tokens.sort();
    assert_eq!(
        tokens.len(),
        6,
        "the tokens listed in this test's doc, in {}",
        dir.display()
    );
    for path in tokens {
        let arg = format!("@{}", path.display());
        let r = match prop::replay(&arg, None, xtask::gpu::required()) {
            Ok(r) => r,
            Err(e) if !xtask::gpu::required() && e.to_string().contains("no GPU adapter") => {
                eprintln!("SKIPPED (no GPU adapter): {}", path.display());
                continue;
            }
            Err(e) => panic!("{}: {e:#}", path.display()),
        };
        match &r.status {
            Status::Pass => {}
            Status::Skipped(why) if !xtask::gpu::required() => eprintln!("SKIPPED: {}: {why}", path.display()),
            other => panic!("{} fails again: {other:?}", path.display()),
        }
    }
}

/// Oracle self-tests known to fail, as data: `(pass, a line its report must contain)`.
/// Each is run at the default seed and must still fail exactly so, never by rejecting the
/// f32 mirror; when one passes, its entry goes.
///
/// None now. The last, `pigment-object` (the hull was the f32 mirror with each noise grey
/// moved by 1e-5, and the f64 mirror's greys differ by up to about 2e-3 at large object
/// frames), went when `object::noise_slack` bounded the grey by the noise's Lipschitz
/// constant times the position's rounding.
const KNOWN_ORACLE_FAILURES: &[(&str, &str)] = &[];

/// The oracle self-test (`cargo xtask prop --oracle-only`), on the CPU alone: the oracle of
/// every post pass, of the fused chain and of the object-space pigment pass admits both the
/// f32 and the f64 mirror at every texel of 20,000 cases drawn by prop's own generators (the
/// GPU run's seeds), so a false failure of the oracle shows here and not first in a deep GPU
/// run. The passes run one per core. The known failures ([`KNOWN_ORACLE_FAILURES`]) must
/// fail as recorded.
#[test]
fn oracle_admits_both_mirrors() {
    const CASES: u32 = 20_000;
    let mut failures = Vec::new();
    for (pass, signature) in KNOWN_ORACLE_FAILURES {
        let cfg = Config {
            cases: CASES,
            passes: vec![pass.to_string()],
            verbose: false,
            oracle_only: true,
            ..Config::default()
        };
        let summary = prop::run_oracle(&cfg);
        match &summary.results[0].status {
            Status::Fail(report) if report.contains(signature) && !report.contains("rejects the f32 CPU mirror") => {}
            other => failures.push(format!(
                "{pass}: a known oracle failure no longer fails as recorded ({signature:?}): {other:?}"
            )),
        }
    }
    let passes: Vec<String> = prop::oracle_passes()
        .into_iter()
        .filter(|p| !KNOWN_ORACLE_FAILURES.iter().any(|(k, _)| k == p))
        .collect();
    assert_eq!(
        passes.len() + KNOWN_ORACLE_FAILURES.len(),
        inkwash_gpu::PostPass::all().len() + 1,
        "every post pass, fused and pigment-object: {passes:?}"
    );
    let cfg = Config {
        cases: CASES,
        seed: seed(),
        passes: passes.clone(),
        verbose: false,
        oracle_only: true,
        ..Config::default()
    };
    let summary = prop::run_oracle(&cfg);
    assert_eq!(
        summary.results.iter().map(|r| r.pass.clone()).collect::<Vec<_>>(),
        passes,
        "one result per pass, in order"
    );
    for r in &summary.results {
        eprintln!("{}", r.line());
        let pass = &r.pass;
        failures.extend(match &r.status {
            Status::Pass if r.cases != CASES => Some(format!("{pass}: {} cases ran, not {CASES}", r.cases)),
            Status::Pass if r.by_kind.iter().map(|(_, n)| n).sum::<u32>() != CASES => Some(format!(
                "{pass}: the per-kind counts {:?} do not add up to {CASES}",
                r.by_kind
            )),
            Status::Pass => None,
            Status::Fail(report) => Some(report.clone()),
            Status::Error(e) | Status::Skipped(e) => Some(format!("{pass}: {e}")),
        });
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
