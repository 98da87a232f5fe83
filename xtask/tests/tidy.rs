//! The tidy checks of `cargo xtask tidy`, as plain tests: `cargo test` fails on any of them.

use xtask::tidy;

fn assert_clean(name: &str) {
    let problems = tidy::check(&xtask::paths::root(), name);
    assert!(
        problems.is_empty(),
        "tidy {name}: {} problem(s):\n  {}",
        problems.len(),
        problems.join("\n  ")
    );
}

#[test]
fn pass_parity() {
    assert_clean("pass-parity");
}

#[test]
fn registry_enable_bits() {
    assert_clean("registry-enable-bits");
}

#[test]
fn registry_gpu_lists() {
    assert_clean("registry-gpu-lists");
}

#[test]
fn wgsl_duplicate_fn() {
    assert_clean("wgsl-duplicate-fn");
}

#[test]
fn wgsl_twins() {
    assert_clean("wgsl-twins");
}

#[test]
fn param_flags() {
    assert_clean("param-flags");
}

#[test]
fn golden_pairs() {
    assert_clean("golden-pairs");
}

#[test]
fn golden_passes() {
    assert_clean("golden-passes");
}

#[test]
fn golden_tolerance_comments() {
    assert_clean("golden-tolerance-comments");
}

#[test]
fn golden_inputs() {
    assert_clean("golden-inputs");
}

#[test]
fn readme_ci_command() {
    assert_clean("readme-ci-command");
}

#[test]
fn every_check_has_a_test() {
    let tested = [
        "pass-parity",
        "registry-enable-bits",
        "registry-gpu-lists",
        "wgsl-duplicate-fn",
        "wgsl-twins",
        "param-flags",
        "golden-pairs",
        "golden-passes",
        "golden-tolerance-comments",
        "golden-inputs",
        "readme-ci-command",
    ];
    let all: Vec<&str> = tidy::CHECKS.iter().map(|c| c.name).collect();
    assert_eq!(all, tested, "add a #[test] above for each new tidy check");
}
