//! The golden suite (`cargo xtask golden` in check mode) as a test, plus tests of the tool's
//! own contract — bless rewrites only what is named or failing; failures write `-actual`
//! and `-diff` PNGs and the report — on a scratch copy of one case.

use std::path::{Path, PathBuf};

use xtask::golden::{self, Options, Status};

/// Every case in goldens/ within its tolerance (GPU cases skip loudly without an adapter,
/// and fail with INKWASH_REQUIRE_GPU=1). The report is target/golden/report.html.
#[test]
fn goldens_match() {
    let opts = Options {
        verbose: true,
        ..Options::default()
    };
    let summary = golden::run(&opts).expect("golden suite runs");
    eprintln!("golden: {}\nreport: {}", summary.line(), summary.report.display());
    let failures: Vec<String> = summary
        .results
        .iter()
        .filter(|r| r.status.is_failure())
        .map(golden::result_line)
        .collect();
    assert!(
        failures.is_empty(),
        "{} golden case(s) failed (report: {}):\n{}\nIf the change is intended, look at the report, then `cargo xtask golden --bless`.",
        failures.len(),
        summary.report.display(),
        failures.join("\n")
    );
    // CI's adapter is a measured device, so its GPU goldens compare exactly: a lavapipe that
    // matches no file in goldens/devices/ (another Mesa) would quietly get the loose bounds
    // of an unknown device. Measure it and add its file instead.
    if opts.require_gpu {
        let adapter = summary.adapter.clone().unwrap_or_default();
        if adapter.contains("llvmpipe") {
            assert_eq!(
                summary.device.as_deref(),
                Some("lavapipe"),
                "the adapter {adapter} matches no goldens/devices/*.toml"
            );
        }
    }
    assert!(
        summary.results.len() >= 14,
        "the suite has {} cases",
        summary.results.len()
    );
}

fn scratch(name: &str) -> PathBuf {
    let dir = xtask::paths::target_dir().join("golden-selftest").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("goldens")).unwrap();
    dir
}

const CASE: &str = r#"description = "self-test: a small CPU sphere"
command = "render"
scene = "sphere"
style = "watercolour"
width = 48
height = 36
backend = "cpu"
passes = ["geometry", "wobble", "edge", "pigment", "paper"]

[params]

[tolerance]
flip_mean = 0.0   # CPU reference: exact
flip_p99 = 0.0    # CPU reference: exact
max_abs = 0       # CPU reference: exact
mean_abs = 0.0    # CPU reference: exact
"#;

fn opts(dir: &Path, bless: bool, filter: Option<&str>) -> Options {
    Options {
        goldens: dir.join("goldens"),
        out: dir.join("out"),
        bless,
        filter: filter.map(String::from),
        require_gpu: false,
        verbose: false,
    }
}

#[test]
fn bless_writes_missing_then_check_passes_then_failure_is_reported() {
    let dir = scratch("cycle");
    std::fs::write(dir.join("goldens/a.toml"), CASE).unwrap();
    std::fs::write(dir.join("goldens/b.toml"), CASE).unwrap();

    // Missing goldens fail in check mode and say how to create them.
    let s = golden::run(&opts(&dir, false, None)).unwrap();
    assert_eq!((s.passed(), s.failed()), (0, 2));
    let Status::Fail(reasons) = &s.results[0].status else {
        panic!("{:?}", s.results[0].status)
    };
    assert!(reasons[0].contains("--bless"), "{reasons:?}");

    // --bless creates both.
    let s = golden::run(&opts(&dir, true, None)).unwrap();
    assert_eq!(s.blessed(), 2);
    assert!(dir.join("goldens/a.png").is_file() && dir.join("goldens/b.png").is_file());

    // Now they pass, and the report exists.
    let s = golden::run(&opts(&dir, false, None)).unwrap();
    assert_eq!((s.passed(), s.failed()), (2, 0), "{}", s.line());
    let report = std::fs::read_to_string(dir.join("out/report.html")).unwrap();
    assert!(report.contains("<!DOCTYPE html>") && report.contains("data:image/png;base64,"));
    assert!(!dir.join("out/a-actual.png").exists());

    // Corrupt golden a: it fails, with -actual and -diff written and the metric named.
    let mut img = image::open(dir.join("goldens/a.png")).unwrap().into_rgb8();
    for p in img.pixels_mut().take(40) {
        p.0 = [255 - p.0[0], p.0[1], p.0[2]];
    }
    img.save(dir.join("goldens/a.png")).unwrap();
    let b_before = std::fs::read(dir.join("goldens/b.png")).unwrap();
    let s = golden::run(&opts(&dir, false, None)).unwrap();
    assert_eq!((s.passed(), s.failed()), (1, 1));
    let Status::Fail(reasons) = &s.results[0].status else {
        panic!()
    };
    assert!(reasons.iter().any(|r| r.starts_with("max_abs = ")), "{reasons:?}");
    assert!(dir.join("out/a-actual.png").is_file() && dir.join("out/a-diff.png").is_file());
    assert!(!dir.join("out/b-actual.png").exists());
    let report = std::fs::read_to_string(dir.join("out/report.html")).unwrap();
    assert!(report.contains("FAIL"));

    // --bless with no filter rewrites only the failing one; b is untouched.
    let s = golden::run(&opts(&dir, true, None)).unwrap();
    assert!(matches!(s.results[0].status, Status::Blessed(_)));
    assert_eq!(s.results[1].status, Status::Pass);
    assert_eq!(std::fs::read(dir.join("goldens/b.png")).unwrap(), b_before);
    // The stale -actual/-diff of a now-passing case are gone after a check run.
    let s = golden::run(&opts(&dir, false, None)).unwrap();
    assert_eq!((s.passed(), s.failed()), (2, 0));
    assert!(!dir.join("out/a-actual.png").exists());
}

#[test]
fn bless_with_filter_rewrites_only_the_named() {
    let dir = scratch("filter");
    std::fs::write(dir.join("goldens/one.toml"), CASE).unwrap();
    std::fs::write(dir.join("goldens/two.toml"), CASE.replace("sphere", "torus")).unwrap();
    golden::run(&opts(&dir, true, None)).unwrap();
    // Swap the goldens so both fail, then bless only "one".
    let (p1, p2) = (dir.join("goldens/one.png"), dir.join("goldens/two.png"));
    let (b1, b2) = (std::fs::read(&p1).unwrap(), std::fs::read(&p2).unwrap());
    std::fs::write(&p1, &b2).unwrap();
    std::fs::write(&p2, &b1).unwrap();
    let s = golden::run(&opts(&dir, true, Some("one"))).unwrap();
    assert_eq!(s.results.len(), 1);
    assert!(matches!(s.results[0].status, Status::Blessed(_)));
    assert_eq!(std::fs::read(&p1).unwrap(), b1, "one re-blessed");
    assert_eq!(std::fs::read(&p2).unwrap(), b1, "two untouched (still swapped)");
    assert!(
        golden::run(&opts(&dir, false, Some("nomatch"))).is_err(),
        "a filter matching nothing is an error"
    );
}

#[test]
fn broken_case_files_are_errors_naming_the_file() {
    let dir = scratch("broken");
    std::fs::write(
        dir.join("goldens/bad.toml"),
        CASE.replace("[params]", "[params]\nedge_densty = 2.0"),
    )
    .unwrap();
    let err = golden::run(&opts(&dir, false, None))
        .err()
        .expect("unknown key is an error");
    let msg = format!("{err:#}");
    assert!(msg.contains("bad.toml") && msg.contains("edge_densty"), "{msg}");

    std::fs::write(dir.join("goldens/bad.toml"), CASE.replace("width = 48", "width = 4096")).unwrap();
    let msg = format!("{:#}", golden::run(&opts(&dir, false, None)).err().unwrap());
    assert!(msg.contains("256"), "{msg}");
}

#[test]
fn missing_gpu_skips_loudly_or_fails_when_required() {
    // A GPU case that cannot run: skipped without INKWASH_REQUIRE_GPU, an error with it.
    // (Only meaningful where the GPU backend is unavailable; elsewhere the case renders.)
    let dir = scratch("gpu-rule");
    std::fs::write(
        dir.join("goldens/g.toml"),
        CASE.replace("backend = \"cpu\"", "backend = \"gpu\""),
    )
    .unwrap();
    let s = golden::run(&opts(&dir, false, None)).unwrap();
    match &s.results[0].status {
        Status::Skipped(_) => {
            let required = Options {
                require_gpu: true,
                ..opts(&dir, false, None)
            };
            let s = golden::run(&required).unwrap();
            assert!(
                matches!(s.results[0].status, Status::Error(_)),
                "{:?}",
                s.results[0].status
            );
            assert_eq!(s.failed(), 1);
        }
        // With a GPU: the golden is missing, so it fails on that, not on the backend.
        Status::Fail(r) => assert!(r.iter().any(|r| r.contains("--bless")), "{r:?}"),
        other => panic!("unexpected {other:?}"),
    }
}
