//! End-to-end tests of the `inkwash` binary: the main job, every shared model, `stylize`,
//! presets, pass dumps, and bad input (each checked for its exit code and message).

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::{argv, assert_ok, pass_names, passes, read_json, stderr, tempdir, write_test_photo};
use inkwash_math::reference::{post_process, to_unorm8, Textures};
use inkwash_math::texture::ProceduralTextures;
use inkwash_math::{Image, Params};

fn inkwash(args: &[&str], cwd: &Path) -> Output {
    common::command(args, cwd).output().expect("the binary runs")
}

fn models_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/models")
}

/// Runs the command line `line` (see [`argv`]) in `cwd` and asserts that it succeeds.
fn run_ok(cwd: &Path, line: &str) {
    assert_ok(&inkwash(&argv(line), cwd));
}

/// Asserts a failure with `code` and a single `error: …` line containing every `needle`.
fn assert_error(o: &Output, code: i32, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(code), "stderr: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.starts_with("notice:")).collect();
    assert_eq!(lines.len(), 1, "expected one error line, got: {err}");
    assert!(lines[0].starts_with("error: "), "{err}");
    for n in needles {
        assert!(lines[0].contains(n), "{:?} not in {:?}", n, lines[0]);
    }
    assert!(!err.contains("panicked") && !err.contains("RUST_BACKTRACE"), "{err}");
}

/// [`assert_error`] with `code` for each command line (see [`argv`]) and its needles, run in `cwd`.
fn assert_errors(cwd: &Path, code: i32, cases: &[(&str, &[&str])]) {
    for (line, needles) in cases {
        assert_error(&inkwash(&argv(line), cwd), code, needles);
    }
}

fn read_rgb(path: &Path) -> image::RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8()
}

/// [`read_rgb`] of the file `name` in `dir`.
fn read_rgb_in(dir: &Path, name: &str) -> image::RgbImage {
    read_rgb(&dir.join(name))
}

/// The painted look: paper present (light pixels, white or the defaults' cream and aged
/// sheets, 247, 240, 222 and 245, 237, 219 unlit), painted pixels present, not one flat colour.
fn assert_painted(img: &image::RgbImage) {
    let n = img.pixels().count();
    let white = img
        .pixels()
        .filter(|p| p.0.iter().all(|&c| c >= 200) && p.0.iter().map(|&c| c as u32).sum::<u32>() >= 650)
        .count();
    let dark = img
        .pixels()
        .filter(|p| p.0.iter().map(|&c| c as u32).sum::<u32>() < 600)
        .count();
    assert!(
        white > n / 10,
        "expected paper around the object: {white}/{n} light pixels"
    );
    assert!(dark > n / 50, "expected a painted object: {dark}/{n} painted pixels");
    let distinct: std::collections::HashSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    assert!(distinct.len() > 50, "only {} distinct colours", distinct.len());
}

/// The parameters that make every post pass an identity ([`Params::with_identity_post`]):
/// each that differs from the defaults, as its name and value(s).
fn identity_changes() -> Vec<(&'static str, Vec<f32>)> {
    let (d, id) = (Params::default(), Params::default().with_identity_post());
    inkwash_math::params::ParamKey::ALL
        .iter()
        .filter(|k| k.differs(&d, &id))
        .map(|k| (k.name(), k.floats(&id).to_vec()))
        .collect()
}

/// [`identity_changes`] as command-line flags (`--paper-color 1,1,1`).
fn identity_flags() -> String {
    let flag = |(name, v): (&str, Vec<f32>)| {
        let v: Vec<String> = v.iter().map(f32::to_string).collect();
        format!("--{} {}", name.replace('_', "-"), v.join(","))
    };
    identity_changes().into_iter().map(flag).collect::<Vec<_>>().join(" ")
}

/// [`identity_changes`] as a preset file (`paper_color = [1.0, 1.0, 1.0]`).
fn identity_preset() -> String {
    let line = |(name, v): (&str, Vec<f32>)| match v[..] {
        [x] => format!("{name} = {x:?}\n"),
        _ => format!("{name} = {v:?}\n"),
    };
    identity_changes().into_iter().map(line).collect()
}

#[test]
fn render_with_no_arguments_writes_the_watercolour_teapot() {
    let dir = tempdir();
    let o = inkwash(&["render", "--backend", "cpu"], dir.path());
    assert_ok(&o);
    let img = read_rgb_in(dir.path(), "inkwash.png");
    assert_eq!(img.dimensions(), (1280, 720));
    assert_painted(&img);
    // No temporary files are left behind.
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(leftovers.len(), 1, "{leftovers:?}");
}

#[test]
fn render_every_shared_model_in_both_styles() {
    let dir = tempdir();
    for model in ["spot.obj", "stanford-bunny.obj", "ogre.obj", "fandisk.obj", "beast.obj"] {
        for style in ["watercolour", "ink"] {
            let path = models_dir().join(model);
            let out = dir.path().join(format!("{model}-{style}.png"));
            let flags = format!("--style {style} --width 320 --height 240 --backend cpu -o");
            let args = [
                &["render", path.to_str().unwrap()][..],
                &argv(&flags),
                &[out.to_str().unwrap()],
            ]
            .concat();
            assert_ok(&inkwash(&args, dir.path()));
            let img = read_rgb(&out);
            assert_eq!(img.dimensions(), (320, 240), "{model} {style}");
            assert_painted(&img);
        }
    }
}

#[test]
fn builtin_primitives_render_and_watercolor_spelling_is_accepted() {
    let dir = tempdir();
    for scene in ["sphere", "torus", "teapot"] {
        let line = format!("render {scene} --style watercolor --width 96 --height 64 --backend cpu -o x.png");
        run_ok(dir.path(), &line);
        assert_painted(&read_rgb_in(dir.path(), "x.png"));
    }
}

#[test]
fn dump_passes_writes_every_buffer() {
    let dir = tempdir();
    run_ok(
        dir.path(),
        "render --width 64 --height 48 --backend cpu --dump-passes passes",
    );
    for name in [
        "geometry_color",
        "normals",
        "depth",
        "wobble",
        "edge",
        "pigment",
        "paper",
    ] {
        let img = read_rgb_in(dir.path(), &format!("passes/{name}.png"));
        assert_eq!(img.dimensions(), (64, 48), "{name}");
    }
    // The last pass is the output.
    assert_eq!(
        read_rgb_in(dir.path(), "passes/paper.png"),
        read_rgb_in(dir.path(), "inkwash.png")
    );
}

#[test]
fn stylize_applies_each_effect_exactly_as_the_mirror_does() {
    let dir = tempdir();
    let input = write_test_photo(&dir.path().join("in.png"), 57, 41);
    type Case<'a> = (&'a str, fn(&mut Params));
    let cases: &[Case] = &[
        ("", |_| {}),
        ("--wobble 0.01 --wobble-centred", |p| {
            p.wobble = 0.01;
            p.wobble_centred = true
        }),
        ("--edge-threshold 0.05 --edge-density 3", |p| {
            p.edge_threshold = 0.05;
            p.edge_density = 3.0
        }),
        ("--turbulence-beta 2.5 --dispersion-beta 0 --seed 42", |p| {
            p.turbulence_beta = 2.5;
            p.dispersion_beta = 0.0;
            p.seed = 42
        }),
        ("--paper-strength 1 --paper-light 0.3,0.2,1 --texture-scale 2", |p| {
            p.paper_strength = 1.0;
            p.paper_light = [0.3, 0.2, 1.0];
            p.texture_scale = 2.0
        }),
        ("--style ink", |p| *p = Params::for_style(inkwash_math::Style::Ink)),
    ];
    for (i, (flags, edit)) in cases.iter().enumerate() {
        let out = format!("out{i}.png");
        let mut args = vec!["stylize", "in.png", "-o", &out, "--backend", "cpu"];
        args.extend(argv(flags));
        let o = inkwash(&args, dir.path());
        assert_ok(&o);
        let got = read_rgb_in(dir.path(), &out);
        let mut params = Params::default();
        edit(&mut params);
        let img = Image {
            width: input.width(),
            height: input.height(),
            data: input.pixels().map(|p| p.0.map(|b| b as f32 / 255.0)).collect(),
        };
        let tex = Textures::<f32>::from_procedural(&ProceduralTextures::tile(params.seed));
        let expected = post_process(&img, &tex, &params).output;
        let expected: Vec<u8> = expected.data.iter().flat_map(|c| c.map(to_unorm8)).collect();
        assert_eq!(got.as_raw(), &expected, "case {i} ({flags:?})");
        if i > 0 {
            assert_ne!(got.as_raw(), input.as_raw(), "case {i} must change the image");
        }
    }
}

#[test]
fn stylize_with_identity_effects_returns_the_input() {
    let dir = tempdir();
    let input = write_test_photo(&dir.path().join("in.png"), 33, 20);
    let line = format!("stylize in.png -o out.png --backend cpu {}", identity_flags());
    run_ok(dir.path(), &line);
    assert_eq!(read_rgb_in(dir.path(), "out.png"), input);
}

#[test]
fn preset_sets_parameters_and_flags_override_it() {
    let dir = tempdir();
    write_test_photo(&dir.path().join("in.png"), 30, 30);
    std::fs::write(dir.path().join("p.toml"), identity_preset()).unwrap();
    run_ok(dir.path(), "stylize in.png -o a.png --backend cpu --preset p.toml");
    assert_eq!(read_rgb_in(dir.path(), "a.png"), read_rgb_in(dir.path(), "in.png"));
    run_ok(
        dir.path(),
        "stylize in.png -o b.png --backend cpu --preset p.toml --paper-strength 1",
    );
    assert_ne!(read_rgb_in(dir.path(), "b.png"), read_rgb_in(dir.path(), "in.png"));
}

#[test]
fn bad_input_gives_one_clear_error_line() {
    let dir = tempdir();
    for (name, contents) in [
        ("bad.obj", "v 0 0 0\nv 1 0 0\nf 1 2 9\n"),
        ("empty.obj", ""),
        ("notpng.png", "this is not a png"),
        ("typo.toml", "wobbel = 0.1\n"),
        ("wrongtype.toml", "seed = \"abc\"\n"),
    ] {
        std::fs::write(dir.path().join(name), contents).unwrap();
    }
    write_test_photo(&dir.path().join("in.png"), 8, 8);

    // Input errors: exit 1, the file named.
    assert_errors(
        dir.path(),
        1,
        &[
            ("render missing.obj --backend cpu", &["missing.obj"]),
            ("render bad.obj --backend cpu", &["bad.obj"]),
            ("render empty.obj --backend cpu", &["empty.obj"]),
            ("stylize nope.png -o o.png --backend cpu", &["nope.png"]),
            ("stylize notpng.png -o o.png --backend cpu", &["notpng.png"]),
            (
                "stylize in.png -o o.png --backend cpu --paper-texture notpng.png",
                &["notpng.png"],
            ),
            (
                "stylize in.png -o o.png --backend cpu --preset typo.toml",
                &["typo.toml", "line 1", "wobbel", "did you mean `wobble`"],
            ),
            (
                "stylize in.png -o o.png --backend cpu --preset wrongtype.toml",
                &["wrongtype.toml", "line 1"],
            ),
            (
                "render sphere --width 8 --height 8 --backend cpu -o no/such/dir/o.png",
                &["no/such/dir/o.png"],
            ),
        ],
    );
    // Nothing was written by any failing command.
    assert!(!dir.path().join("o.png").exists());

    // Usage errors: exit 2.
    assert_errors(
        dir.path(),
        2,
        &[
            ("render --width abc", &["--width"]),
            ("render --width 0", &["--width"]),
            ("render --width 100000", &["--width", "16384"]),
            ("render --style oil", &["oil"]),
            ("render --color 1,2", &["--color"]),
            ("render --edge-density NaN", &["NaN"]),
            ("render --texture-scale -1", &["--texture-scale"]),
            ("render --no-such-flag", &["--no-such-flag"]),
        ],
    );
}

#[test]
fn failed_write_keeps_the_earlier_file() {
    let dir = tempdir();
    run_ok(
        dir.path(),
        "render sphere --width 16 --height 16 --backend cpu -o keep.png",
    );
    let before = std::fs::read(dir.path().join("keep.png")).unwrap();
    // A failing render (bad scene) must not touch the existing output.
    let o = inkwash(&argv("render missing.obj --backend cpu -o keep.png"), dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(std::fs::read(dir.path().join("keep.png")).unwrap(), before);
}

#[test]
fn help_is_available_everywhere() {
    let dir = tempdir();
    for args in [&["--help"][..], &["render", "--help"], &["stylize", "--help"]] {
        let o = inkwash(args, dir.path());
        assert_ok(&o);
        assert!(String::from_utf8_lossy(&o.stdout).contains("Usage"));
    }
}

/// The GPU backend through the CLI: same image as the CPU backend except along
/// rasterisation edges, `--timings` in its documented schema, `--repeat`, both variants.
/// A headless GPU render prints nothing on success, even without `XDG_RUNTIME_DIR` (Mesa's
/// device-select layer would make libwayland complain about it; see `main.rs`).
#[test]
fn headless_gpu_render_prints_nothing_without_a_runtime_dir() {
    let Some(_ctx) = inkwash_gpu::test_context("cli: headless_gpu_render_prints_nothing_without_a_runtime_dir") else {
        return;
    };
    let dir = tempdir();
    let o = Command::new(common::EXE)
        .args(argv("render --backend gpu --width 64 --height 48 -o q.png"))
        .current_dir(dir.path())
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("NODEVICE_SELECT")
        .output()
        .expect("the binary runs");
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stderr(&o), "", "a successful headless render prints nothing");
    assert!(o.stdout.is_empty());
    assert!(dir.path().join("q.png").is_file());
}

/// The pixels of `a` and `b` (the same size) with a channel more than 2/255 apart.
fn pixels_beyond_2(a: &image::RgbImage, b: &image::RgbImage) -> usize {
    a.pixels()
        .zip(b.pixels())
        .filter(|(p, q)| (0..3).any(|k| p[k].abs_diff(q[k]) > 2))
        .count()
}

/// `WGPU_BACKEND=gl inkwash render` renders: with no `--intermediate-format` the default is
/// the most precise format the adapter renders to (llvmpipe's GL renders to no
/// `rgba32float` target, so rgba16float), `--verbose` and `--timings` state it and its
/// accuracy, and the image is Vulkan's in that format but for a few edge decisions. Needs
/// Mesa's GL (EGL, llvmpipe): without it the test skips loudly, or fails with
/// `INKWASH_REQUIRE_GPU=1` (CI installs it).
#[test]
fn gl_backend_renders_in_a_format_it_supports() {
    let Some(_ctx) = inkwash_gpu::test_context("cli: gl_backend_renders_in_a_format_it_supports") else {
        return;
    };
    let dir = tempdir();
    let size = "--width 160 --height 120";
    let o = common::command(
        &argv(&format!(
            "render --backend gpu {size} -o gl.png --verbose --timings gl.json"
        )),
        dir.path(),
    )
    .env("WGPU_BACKEND", "gl")
    .output()
    .expect("the binary runs");
    if !o.status.success() && stderr(&o).contains("no GPU adapter") {
        assert!(
            std::env::var(inkwash_gpu::context::REQUIRE_GPU_ENV).as_deref() != Ok("1"),
            "{}=1 but no GL adapter: {}",
            inkwash_gpu::context::REQUIRE_GPU_ENV,
            stderr(&o)
        );
        eprintln!(
            "SKIPPED gl_backend_renders_in_a_format_it_supports: no GL adapter ({})",
            stderr(&o).trim()
        );
        return;
    }
    assert_ok(&o);
    let t = read_json(&dir.path().join("gl.json"));
    assert_eq!(t["adapter"]["backend"], "gl");
    let format = t["intermediate_format"].as_str().unwrap().to_string();
    let accuracy = t["accuracy"].as_str().unwrap().to_string();
    let chosen: inkwash_gpu::IntermediateFormat = format.parse().unwrap();
    assert_eq!(accuracy, chosen.accuracy());
    // The note says which format and how accurate, exactly when it is not the default.
    let note = stderr(&o);
    if chosen == inkwash_gpu::IntermediateFormat::default() {
        assert_eq!(note, "");
    } else {
        assert_eq!(note.lines().count(), 1, "{note}");
        assert!(
            note.starts_with("note: ") && note.contains(&format) && note.contains(&accuracy),
            "{note}"
        );
    }
    run_ok(
        dir.path(),
        &format!("render --backend gpu {size} -o vk.png --intermediate-format {format}"),
    );
    let (gl, vk) = (read_rgb_in(dir.path(), "gl.png"), read_rgb_in(dir.path(), "vk.png"));
    let differing = pixels_beyond_2(&gl, &vk);
    // Mesa 22.3.6, GL (llvmpipe) against Vulkan (lavapipe), both rgba16float: 2 of 921,600
    // pixels differ by more than 2/255 at 1280×720 (edge decisions); 1% bounds that here.
    assert!(
        differing * 100 <= (gl.width() * gl.height()) as usize,
        "{differing} pixels differ by > 2/255"
    );
}

#[test]
fn gpu_backend_matches_cpu_and_writes_timings() {
    let Some(_ctx) = inkwash_gpu::test_context("cli: gpu_backend_matches_cpu_and_writes_timings") else {
        return;
    };
    let dir = tempdir();
    let size = "--width 160 --height 120";
    for (variant, style) in [("multipass", "watercolour"), ("fused", "ink")] {
        let gpu = format!(
            "render --style {style} --backend gpu -o gpu.png --variant {variant} {size} --repeat 3 --timings t.json"
        );
        run_ok(dir.path(), &gpu);
        let cpu = format!("render --style {style} --backend cpu -o cpu.png {size}");
        run_ok(dir.path(), &cpu);
        let (a, b) = (read_rgb_in(dir.path(), "gpu.png"), read_rgb_in(dir.path(), "cpu.png"));
        let differing = pixels_beyond_2(&a, &b);
        // Mesa lavapipe (llvmpipe 15, Vulkan): only pixels on triangle edges differ (fixed-point
        // vs f32 edge functions), and the edge/wobble passes spread each by a few pixels: < 2%.
        assert!(
            differing * 50 < (a.width() * a.height()) as usize,
            "{variant}: {differing} pixels differ by > 2/255"
        );
        let t = read_json(&dir.path().join("t.json"));
        assert_eq!(t["frames"], 3);
        assert_eq!(t["variant"], variant);
        assert_eq!(t["width"], 160);
        assert!(t["adapter"]["name"].as_str().is_some_and(|n| !n.is_empty()));
        assert!(t["copy_floor_median_ms"].as_f64().unwrap() > 0.0);
        assert!(t["copy_floor_format_median_ms"].as_f64().unwrap() > 0.0);
        assert!(t["frame_median_ms"].as_f64().unwrap() > 0.0);
        assert!(t["post_median_ms"].as_f64().unwrap() > 0.0);
        assert!(passes(&t).iter().any(|p| p["name"] == "geometry" && p["runs"] == 3));
        assert_phases(&t);
    }
    // Identity parameters: multipass lists every post pass as skipped; the default (fused)
    // every pass outside its kernel, and runs no kernel; both write the same image.
    for variant in ["multipass", "default"] {
        let flag = if variant == "default" {
            ""
        } else {
            "--variant multipass"
        };
        let identity = format!(
            "render --backend gpu -o id-{variant}.png --timings id.json {flag} {} {size}",
            identity_flags()
        );
        run_ok(dir.path(), &identity);
        let t = read_json(&dir.path().join("id.json"));
        assert_eq!(t["variant"], if variant == "default" { "fused" } else { variant });
        let kernel: Vec<&str> = inkwash_math::registry::fused_passes().map(|p| p.name).collect();
        for pass in inkwash_math::registry::post_passes().map(|p| p.name) {
            let listed = passes(&t).iter().find(|p| p["name"] == pass);
            if variant == "default" && kernel.contains(&pass) {
                assert!(listed.is_none(), "{variant}: {pass} is listed outside the kernel");
            } else {
                assert_eq!(listed.expect(pass)["skipped"], true, "{variant}: {pass}");
            }
        }
        if variant == "default" {
            assert!(
                passes(&t).iter().all(|p| p["name"] != "fused" || p["skipped"] == true),
                "the kernel ran at identity: {:?}",
                passes(&t)
            );
        }
    }
    let (m, f) = (
        read_rgb_in(dir.path(), "id-multipass.png"),
        read_rgb_in(dir.path(), "id-default.png"),
    );
    assert!(m == f, "identity: the default and multipass images differ");
}

/// `--timings`' `phases` (README, "--timings"): every documented phase, in ms, none
/// negative; on a single frame, with no writer thread, the named phases and `other_ms` sum
/// to `total_ms` (up to the JSON's rounding), and the frames took some of it.
fn assert_phases(t: &serde_json::Value) {
    const PHASES: [&str; 10] = [
        "adapter_device_ms",
        "pipelines_ms",
        "textures_ms",
        "decode_ms",
        "upload_ms",
        "frames_ms",
        "readback_ms",
        "copy_floor_ms",
        "encode_ms",
        "other_ms",
    ];
    let p = t["phases"].as_object().expect("phases is an object");
    let mut keys: Vec<&str> = p.keys().map(String::as_str).collect();
    keys.sort_unstable();
    let mut want: Vec<&str> = PHASES.iter().copied().chain(["total_ms"]).collect();
    want.sort_unstable();
    assert_eq!(keys, want, "the phases' keys");
    let ms = |k: &str| p[k].as_f64().unwrap_or_else(|| panic!("{k} is a number"));
    for k in PHASES {
        assert!(ms(k) >= 0.0, "{k} = {}", ms(k));
    }
    let sum: f64 = PHASES.iter().map(|k| ms(k)).sum();
    assert!(
        (sum - ms("total_ms")).abs() <= 1e-6 * ms("total_ms"),
        "the phases sum to {sum}, total_ms is {}",
        ms("total_ms")
    );
    for k in ["adapter_device_ms", "pipelines_ms", "frames_ms", "encode_ms"] {
        assert!(ms(k) > 0.0, "{k} took no time");
    }
}

#[test]
fn turntable_writes_frames_and_animations() {
    let dir = tempdir();
    run_ok(
        dir.path(),
        "render sphere --turntable 4 --width 40 --height 30 --backend cpu \
         -o frames/%03d.png --apng t.png --gif t.gif",
    );
    for i in 0..4 {
        assert_eq!(
            read_rgb_in(dir.path(), &format!("frames/{i:03}.png")).dimensions(),
            (40, 30)
        );
    }
    // The APNG has 4 frames; the GIF decodes.
    let decoder = image::codecs::png::PngDecoder::new(std::io::BufReader::new(
        std::fs::File::open(dir.path().join("t.png")).unwrap(),
    ))
    .unwrap();
    use image::AnimationDecoder;
    let frames = decoder.apng().unwrap().into_frames().collect_frames().unwrap();
    assert_eq!(frames.len(), 4);
    let gif = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(
        std::fs::File::open(dir.path().join("t.gif")).unwrap(),
    ))
    .unwrap();
    assert_eq!(gif.into_frames().collect_frames().unwrap().len(), 4);
    // Without a pattern or an animation it is an error.
    assert_errors(
        dir.path(),
        1,
        &[("render --turntable 3 --backend cpu", &["--turntable"])],
    );
}

#[test]
fn batch_renders_every_job() {
    let dir = tempdir();
    write_test_photo(&dir.path().join("in.png"), 20, 16);
    std::fs::write(
        dir.path().join("jobs.toml"),
        r#"
[[job]]
scene = "torus"
out = "a.png"
width = 48
height = 32
style = "ink"

[[job]]
input = "in.png"
out = "b.png"
[job.params]
"#
        .to_string()
            + &identity_preset(),
    )
    .unwrap();
    run_ok(dir.path(), "render --batch jobs.toml --backend cpu");
    assert_eq!(read_rgb_in(dir.path(), "a.png").dimensions(), (48, 32));
    assert_eq!(read_rgb_in(dir.path(), "b.png"), read_rgb_in(dir.path(), "in.png"));
    std::fs::write(dir.path().join("bad.toml"), "[[job]]\nout = \"x.png\"\n").unwrap();
    assert_errors(
        dir.path(),
        1,
        &[("render --batch bad.toml --backend cpu", &["bad.toml", "job 1"])],
    );
}

#[test]
fn dump_formats_round_trip() {
    let dir = tempdir();
    for (format, ext) in [("png16", "png"), ("exr", "exr")] {
        let out = format!("d-{format}");
        let line = format!("render --width 24 --height 16 --backend cpu --dump-passes {out} --format {format}");
        run_ok(dir.path(), &line);
        let listing = read_json(&dir.path().join(&out).join("passes.json"));
        // The geometry's buffers, then every post pass under its dump name.
        let post = inkwash_math::registry::post_passes().map(|p| p.outputs[0].1);
        let want: Vec<&str> = ["geometry_color", "normals", "depth"].into_iter().chain(post).collect();
        assert_eq!(pass_names(&listing), want);
        let img = image::open(dir.path().join(&out).join(format!("paper.{ext}"))).unwrap();
        assert_eq!((img.width(), img.height()), (24, 16));
        // The float dump decodes to the same picture as the 8-bit output, within rounding.
        let a = img.to_rgb32f();
        let b = read_rgb_in(dir.path(), "inkwash.png");
        let worst = a
            .pixels()
            .zip(b.pixels())
            .flat_map(|(p, q)| (0..3).map(move |k| (p[k] - q[k] as f32 / 255.0).abs()))
            .fold(0.0f32, f32::max);
        assert!(worst <= 0.5 / 255.0 + 1e-6, "{format}: {worst}");
    }
}

/// `--png-compression` changes the file, never the pixels: every level decodes to the same
/// image, and `best` is no larger than `fast` (the default, which it also equals).
#[test]
fn png_compression_levels_keep_the_pixels() {
    let dir = tempdir();
    let size = |name: &str| std::fs::metadata(dir.path().join(name)).unwrap().len();
    run_ok(dir.path(), "render --width 160 --height 96 --backend cpu -o plain.png");
    for level in ["fast", "default", "best"] {
        let line = format!("render --width 160 --height 96 --backend cpu --png-compression {level} -o {level}.png");
        run_ok(dir.path(), &line);
        assert_eq!(
            read_rgb_in(dir.path(), &format!("{level}.png")),
            read_rgb_in(dir.path(), "plain.png"),
            "{level}"
        );
    }
    assert!(
        size("best.png") <= size("fast.png"),
        "best {} > fast {}",
        size("best.png"),
        size("fast.png")
    );
    assert_eq!(
        std::fs::read(dir.path().join("fast.png")).unwrap(),
        std::fs::read(dir.path().join("plain.png")).unwrap()
    );
}

#[test]
fn material_tables_direct_render_turntable_and_batch() {
    let dir = tempdir();
    let d = dir.path();
    std::fs::write(
        d.join("apple.toml"),
        "bleeding = 0.0\n\n[material.\"apple\"]\nbleeding = 5.0\ngranulation = 3.0\n",
    )
    .unwrap();
    // The frame without bleeding (the defaults bleed everywhere), as the directed one's.
    std::fs::write(d.join("plain.toml"), "bleeding = 0.0\n").unwrap();
    let size = "--width 64 --height 48 --backend cpu";
    run_ok(
        d,
        &format!("render still-life {size} --preset plain.toml -o plain.png --dump-passes plain"),
    );
    run_ok(
        d,
        &format!("render still-life {size} --preset apple.toml -o directed.png --dump-passes directed"),
    );
    assert_ne!(read_rgb_in(d, "plain.png"), read_rgb_in(d, "directed.png"));
    // The bleeding pass changed only the apple's pixels (slot 1 of the control buffer).
    let control = image::open(d.join("directed/control.png")).unwrap().to_luma8();
    let (plain, directed) = (
        read_rgb_in(d, "plain/bleeding.png"),
        read_rgb_in(d, "directed/bleeding.png"),
    );
    let mut on_apple = 0;
    for (x, y, c) in control.enumerate_pixels() {
        assert!(c[0] <= 1, "slot {} at ({x}, {y})", c[0]);
        if c[0] == 0 {
            assert_eq!(
                plain.get_pixel(x, y),
                directed.get_pixel(x, y),
                "({x}, {y}) is not the apple"
            );
        } else {
            on_apple += usize::from(plain.get_pixel(x, y) != directed.get_pixel(x, y));
        }
    }
    assert!(on_apple > 0, "the bleeding changed nothing on the apple");
    // Turntables direct every frame.
    run_ok(
        d,
        &format!("render still-life {size} --turntable 2 --preset plain.toml -o plain-%d.png"),
    );
    run_ok(
        d,
        &format!("render still-life {size} --turntable 2 --preset apple.toml -o directed-%d.png"),
    );
    assert_ne!(read_rgb_in(d, "plain-1.png"), read_rgb_in(d, "directed-1.png"));
    // A batch job's own table, the same as the preset's, gives the same picture.
    std::fs::write(
        d.join("jobs.toml"),
        "[[job]]\nscene = \"still-life\"\nout = \"job.png\"\nwidth = 64\nheight = 48\n\
         [job.params]\nbleeding = 0.0\n[job.params.material.\"apple\"]\nbleeding = 5.0\ngranulation = 3.0\n",
    )
    .unwrap();
    run_ok(d, "render --batch jobs.toml --backend cpu");
    assert_eq!(read_rgb_in(d, "job.png"), read_rgb_in(d, "directed.png"));
    // Bad tables: one error line each, naming the file and the problem.
    std::fs::write(d.join("typo.toml"), "[material.\"aple\"]\nbleeding = 5.0\n").unwrap();
    std::fs::write(d.join("seed.toml"), "wobble = 0.01\n[material.\"apple\"]\nseed = 3\n").unwrap();
    std::fs::write(
        d.join("nested.toml"),
        "[material.\"apple\".material.\"ring\"]\nbleeding = 1.0\n",
    )
    .unwrap();
    std::fs::write(
        d.join("badjob.toml"),
        "[[job]]\nscene = \"still-life\"\nout = \"j.png\"\n[job.params.material.\"apple\"]\nstyle = \"ink\"\n",
    )
    .unwrap();
    assert_errors(
        d,
        1,
        &[
            (
                "render still-life --backend cpu --preset typo.toml",
                &["typo.toml", "no material \"aple\"", "did you mean \"apple\"?"],
            ),
            (
                "render teapot --backend cpu --preset apple.toml",
                &["apple.toml", "has no materials"],
            ),
            (
                "render still-life --backend cpu --preset seed.toml",
                &["seed.toml", "line 2", "`seed` cannot differ per material"],
            ),
            (
                "render still-life --backend cpu --preset nested.toml",
                &["nested.toml", "cannot hold material tables"],
            ),
            (
                "render --batch badjob.toml --backend cpu",
                &["badjob.toml", "job 1", "`style` cannot differ per material"],
            ),
        ],
    );
}
