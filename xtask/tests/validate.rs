//! `cargo xtask validate` as plain tests: every shader validates with naga and matches the
//! Rust layouts (and the parity checks hold); and the tool's own contract on scratch copies
//! of `shaders/`: a broken shader gives naga's rendered diagnostic with file, line, column
//! and a caret; a binding moved on one side only prints both sides.

use std::path::{Path, PathBuf};

use xtask::validate;

fn root() -> PathBuf {
    xtask::paths::root()
}

/// A scratch copy of shaders/ with `edit(file, text) -> text` applied to `file`.
fn copy_with(file: &str, edit: impl Fn(&str) -> String) -> tempfile::TempDir {
    let tmp = tempfile::tempdir().unwrap();
    let src = root().join("shaders");
    for f in validate::wgsl_files(&src) {
        let text = std::fs::read_to_string(src.join(&f)).unwrap();
        let text = if f == file { edit(&text) } else { text };
        std::fs::write(tmp.path().join(&f), text).unwrap();
    }
    tmp
}

fn problems(dir: &Path) -> Vec<String> {
    validate::run(&root(), dir).problems()
}

#[test]
fn shaders_validate_and_match_the_rust_layouts() {
    let report = validate::run(&root(), &root().join("shaders"));
    let problems = report.problems();
    assert!(
        problems.is_empty(),
        "cargo xtask validate: {} problem(s):\n{}",
        problems.len(),
        problems.join("\n")
    );
    // Every module validated, every Rust layout was checked, and the parity checks ran.
    let names: Vec<&str> = report.checks.iter().map(|c| c.name.as_str()).collect();
    for m in inkwash_gpu::shader::MODULE_FILES {
        assert!(
            names.contains(&format!("naga shaders/{m}").as_str()),
            "{m} not validated: {names:?}"
        );
    }
    for l in inkwash_gpu::passes::LAYOUTS.iter() {
        assert!(
            names
                .iter()
                .any(|n| n.starts_with(&format!("layout {} ({})", l.name, l.file))),
            "layout {} not checked",
            l.name
        );
    }
    assert!(names.contains(&"tidy pass-parity") && names.contains(&"tidy wgsl-duplicate-fn"));
}

#[test]
fn capabilities_are_those_of_the_requested_features() {
    let sets = validate::capability_sets();
    assert!(!sets.is_empty());
    for (_, caps) in sets {
        assert_eq!(
            caps,
            inkwash_gpu::shader::naga_capabilities(inkwash_gpu::context::requested_features(wgpu::Features::all()))
        );
    }
}

#[test]
fn a_type_error_in_common_is_a_rendered_diagnostic_in_common() {
    // Appended at the end of common.wgsl, so its line is known.
    let dir = copy_with("common.wgsl", |t| {
        format!("{t}\nfn broken_helper() -> f32 {{\n    return 1u;\n}}\n")
    });
    let text = std::fs::read_to_string(dir.path().join("common.wgsl")).unwrap();
    let line = text.lines().count() - 1; // the `return 1u;` line
    let p = problems(dir.path());
    let d = p
        .iter()
        .find(|p| p.contains("naga shaders/edge.wgsl"))
        .unwrap_or_else(|| panic!("edge.wgsl (which includes common.wgsl) should fail: {p:#?}"));
    assert!(d.contains("error"), "{d}");
    // naga puts the primary label on the invalid function (its `fn` line) and a secondary
    // label on the `return`; either way the location is in common.wgsl, in the new function.
    assert!(
        d.contains(&format!("shaders/common.wgsl:{line}:"))
            || d.contains(&format!("shaders/common.wgsl:{}:", line - 1)),
        "no file:line:col of the error:\n{d}"
    );
    assert!(d.contains("return 1u;"), "no source line:\n{d}");
    assert!(d.contains('^'), "no caret:\n{d}");
}

#[test]
fn a_syntax_error_in_a_pass_names_that_file() {
    let dir = copy_with("paper.wgsl", |t| {
        t.replacen("let pix = fragment_pixel(position);", "let pix = ;", 1)
    });
    let p = problems(dir.path());
    let d = p
        .iter()
        .find(|p| p.contains("naga shaders/paper.wgsl"))
        .unwrap_or_else(|| panic!("paper.wgsl should fail: {p:#?}"));
    assert!(d.contains("shaders/paper.wgsl:"), "{d}");
    assert!(d.contains("let pix = ;"), "{d}");
    assert!(d.contains('^'), "{d}");
}

#[test]
fn a_binding_moved_in_the_wgsl_only_prints_both_sides() {
    let dir = copy_with("edge.wgsl", |t| {
        t.replacen("@group(0) @binding(1) var input", "@group(0) @binding(3) var input", 1)
    });
    let p = problems(dir.path());
    let d = p
        .iter()
        .find(|p| p.contains("layout edge"))
        .unwrap_or_else(|| panic!("the edge layout should mismatch: {p:#?}"));
    assert!(
        d.contains("naga reflection of the WGSL") && d.contains("Rust layout"),
        "{d}"
    );
    assert!(
        d.contains("0/3") && d.contains("0/1") && d.contains('≠'),
        "both bindings, marked:\n{d}"
    );
}

#[test]
fn a_uniform_block_retyped_in_the_wgsl_only_prints_both_sides() {
    // One more field in PostUniforms: 16 bytes more in WGSL than the Rust block.
    // The block is generated: put the generated text in its place, with the extra field.
    let generated = inkwash_gpu::passes::post_uniforms_wgsl().replacen(
        "struct PostUniforms {",
        "struct PostUniforms {\n    extra_field: vec4<f32>,",
        1,
    );
    let dir = copy_with("common.wgsl", |t| {
        t.replacen("//#include post_uniforms.wgsl", &generated, 1)
    });
    let p = problems(dir.path());
    let d = p
        .iter()
        .find(|p| p.contains("layout edge"))
        .unwrap_or_else(|| panic!("the edge layout should mismatch: {p:#?}"));
    let rust = inkwash_gpu::passes::POST_UNIFORMS_SIZE;
    assert!(d.contains(&format!("uniform, {rust} bytes")), "{d}");
    assert!(d.contains(&format!("uniform, {} bytes", rust + 16)), "{d}");
}
