//! Every `shaders/*.wgsl`, composed from the files ON DISK, parses and validates with naga
//! under the Capabilities of the features the pipeline requests, both the strictest
//! (no adapter needed) and those of the real device.

use inkwash_gpu::shader::{compose_from_dir, naga_capabilities, validate, MODULE_FILES};
use std::path::Path;

fn shader_dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shaders")
}

#[test]
fn every_shader_on_disk_validates_with_requested_capabilities() {
    let dir = shader_dir();
    let files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".wgsl") && n != "common.wgsl")
        .collect();
    // The included-only files validate on their own too (each includes what it uses).
    let (libs, mut modules): (Vec<String>, Vec<String>) = files.into_iter().partition(|n| n.ends_with(".lib.wgsl"));
    modules.sort();
    let mut expected: Vec<String> = MODULE_FILES.iter().map(|s| s.to_string()).collect();
    expected.sort();
    assert_eq!(
        modules, expected,
        "every shader file is a known module (or common.wgsl, or an included *.lib.wgsl)"
    );
    let mut caps = vec![(
        "requested (no adapter)",
        naga_capabilities(inkwash_gpu::context::requested_features(wgpu::Features::all())),
    )];
    if let Ok(ctx) = inkwash_gpu::GpuContext::new() {
        caps.push(("device", naga_capabilities(ctx.device.features())));
    }
    assert!(!libs.is_empty(), "shaders/*.lib.wgsl");
    for (what, caps) in caps {
        for m in modules.iter().chain(&libs) {
            let c = compose_from_dir(&dir, m).unwrap();
            if let Err(d) = validate(&c, caps) {
                panic!("{m} ({what} capabilities):\n{}", d.rendered);
            }
        }
    }
}

/// Every pass of the pipeline has its WGSL file and its CPU mirror module, named alike.
#[test]
fn every_pass_has_a_shader_and_a_layout() {
    for pass in inkwash_math::PASSES {
        let file = format!("{pass}.wgsl");
        assert!(shader_dir().join(&file).exists(), "shaders/{file} missing");
        assert!(
            inkwash_gpu::passes::LAYOUTS
                .iter()
                .any(|l| l.name == *pass && l.file == file),
            "no layout for {pass}"
        );
    }
}
