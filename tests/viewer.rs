//! `inkwash view` in a real window, under Xvfb.
//!
//! Each test starts its own Xvfb (on a free display it picks with `-displayfd`, killed when
//! the test ends), runs the binary with `--exit-after-frames N --screenshot PATH`, and checks
//! the screenshot of the 3D view against the headless `inkwash render --backend gpu` of the
//! same parameters at the viewport size the viewer reports. Without Xvfb or a GPU adapter
//! the tests skip with a loud notice; with `INKWASH_REQUIRE_GPU=1` (CI) that is a failure.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_inkwash");

fn required() -> bool {
    std::env::var("INKWASH_REQUIRE_GPU").is_ok_and(|v| v.trim() == "1")
}

/// Skips loudly, or fails under `INKWASH_REQUIRE_GPU=1`.
fn skip(test: &str, why: &str) {
    if required() {
        panic!("INKWASH_REQUIRE_GPU=1 but {test} cannot run: {why}");
    }
    eprintln!(
        "\n************************************************************\n\
         SKIPPED: {test}\n  {why}\n  (set INKWASH_REQUIRE_GPU=1 to make this a failure)\n\
         ************************************************************\n"
    );
}

/// An Xvfb server on a display of its own choosing; killed on drop.
struct Xvfb {
    child: Child,
    display: String,
}

impl Xvfb {
    fn start() -> Result<Xvfb, String> {
        let mut child = Command::new("Xvfb")
            .args(["-displayfd", "1", "-screen", "0", "1600x1000x24", "-nolisten", "tcp"])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| format!("cannot start Xvfb ({e}); install the Debian package `xvfb`"))?;
        // Xvfb writes the display number it chose once it accepts connections.
        let stdout = child.stdout.take().expect("piped");
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let mut line = String::new();
            let _ = BufReader::new(stdout).read_line(&mut line);
            let _ = tx.send(line);
        });
        let line = rx.recv_timeout(Duration::from_secs(20)).unwrap_or_default();
        let n = line.trim();
        if n.is_empty() || n.parse::<u32>().is_err() {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("Xvfb did not report a display ({line:?})"));
        }
        Ok(Xvfb {
            display: format!(":{n}"),
            child,
        })
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn out_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("viewer").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs a command with a deadline, killing it when it overruns.
fn run(mut cmd: Command, limit: Duration) -> Output {
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run inkwash");
    let start = Instant::now();
    loop {
        if child.try_wait().expect("wait").is_some() {
            return child.wait_with_output().expect("output");
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let out = child.wait_with_output().expect("output");
            panic!(
                "{cmd:?} ran longer than {limit:?}\nstdout: {}\nstderr: {}",
                String::from_utf8_lossy(&out.stdout),
                String::from_utf8_lossy(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// What the viewer reported.
struct Viewed {
    /// The 3D view: x, y, width, height in the window.
    viewport: (u32, u32, u32, u32),
    window: (u32, u32),
    stderr: String,
}

/// Runs `inkwash view ARGS --exit-after-frames 5` on the display; `None` (after a loud
/// skip) when there is no Xvfb or no adapter.
fn view(test: &str, dir: &Path, cwd: Option<&Path>, args: &[&str]) -> Option<(Viewed, Xvfb)> {
    view_in(test, dir, cwd, args, &[])
}

/// [`view`] with the environment variables `envs` set for the viewer.
fn view_in(test: &str, dir: &Path, cwd: Option<&Path>, args: &[&str], envs: &[(&str, &str)]) -> Option<(Viewed, Xvfb)> {
    let x = match Xvfb::start() {
        Ok(x) => x,
        Err(e) => {
            skip(test, &e);
            return None;
        }
    };
    let mut cmd = Command::new(BIN);
    cmd.arg("view")
        .args(["--exit-after-frames", "5"])
        .arg("--screenshot")
        .arg(dir.join("view.png"))
        .arg("--screenshot-window")
        .arg(dir.join("window.png"))
        .args(args)
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .envs(envs.iter().copied());
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        cmd.env("XDG_RUNTIME_DIR", std::env::temp_dir());
    }
    if let Some(c) = cwd {
        cmd.current_dir(c);
    }
    let start = Instant::now();
    let out = run(cmd, Duration::from_secs(240));
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    if !out.status.success() {
        if stderr.contains("no GPU adapter") {
            skip(test, stderr.trim());
            return None;
        }
        panic!(
            "inkwash view failed ({})\nstdout: {stdout}\nstderr: {stderr}",
            out.status
        );
    }
    eprintln!(
        "{test}: inkwash view ran in {:.1} s\n{stdout}{stderr}",
        start.elapsed().as_secs_f64()
    );
    // "inkwash view: viewport 460x500 at 340,0 in a 800x500 window, 5 frames"
    let line = stdout
        .lines()
        .find_map(|l| l.strip_prefix("inkwash view: viewport "))
        .unwrap_or_else(|| panic!("no viewport line in {stdout:?}"));
    let nums: Vec<u32> = line
        .split(|c: char| !c.is_ascii_digit())
        .filter(|s| !s.is_empty())
        .filter_map(|s| s.parse().ok())
        .collect();
    assert!(nums.len() >= 6, "{line}");
    Some((
        Viewed {
            viewport: (nums[2], nums[3], nums[0], nums[1]),
            window: (nums[4], nums[5]),
            stderr,
        },
        x,
    ))
}

fn rgb(path: &Path) -> image::RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .into_rgb8()
}

/// The headless render of the same parameters at `w × h`.
fn headless(dir: &Path, w: u32, h: u32, args: &[&str]) -> image::RgbImage {
    let out = dir.join("headless.png");
    let mut cmd = Command::new(BIN);
    cmd.args([
        "render",
        "--backend",
        "gpu",
        "--width",
        &w.to_string(),
        "--height",
        &h.to_string(),
    ])
    .arg("-o")
    .arg(&out)
    .args(args);
    let o = run(cmd, Duration::from_secs(240));
    assert!(
        o.status.success(),
        "render failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    rgb(&out)
}

/// (fraction of pixels whose largest channel difference exceeds `above`, mean absolute
/// difference in 8-bit units) over rows `rows` of two images of one size.
fn diff(a: &image::RgbImage, b: &image::RgbImage, rows: std::ops::Range<u32>, above: u8) -> (f64, f64) {
    assert_eq!(a.dimensions(), b.dimensions());
    let (mut over, mut sum, mut n) = (0usize, 0u64, 0usize);
    for y in rows {
        for x in 0..a.width() {
            let (p, q) = (a.get_pixel(x, y).0, b.get_pixel(x, y).0);
            let d: Vec<u8> = (0..3).map(|i| p[i].abs_diff(q[i])).collect();
            if d.iter().any(|&v| v > above) {
                over += 1;
            }
            sum += d.iter().map(|&v| u64::from(v)).sum::<u64>();
            n += 1;
        }
    }
    (over as f64 / n as f64, sum as f64 / (3 * n) as f64)
}

/// Not blank: enough non-paper pixels and enough distinct colours.
fn assert_painted(img: &image::RgbImage, what: &str) {
    let n = (img.width() * img.height()) as f64;
    let inked = img.pixels().filter(|p| p.0.iter().any(|&c| c < 200)).count() as f64;
    let mut colours: Vec<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(
        inked / n > 0.05,
        "{what}: only {:.2}% of pixels are painted",
        100.0 * inked / n
    );
    assert!(colours.len() > 200, "{what}: only {} colours", colours.len());
}

/// The viewer's screenshot of the 3D view is the headless render of the same parameters
/// (the same GPU pipeline, camera and textures: they agree exactly on lavapipe; the
/// tolerance leaves room for the viewer's cached-pass path on other devices), and the
/// whole-window capture shows the panel and the same painting below the HUD.
#[test]
fn viewer_screenshot_matches_the_headless_render() {
    let test = "viewer_screenshot_matches_the_headless_render";
    let dir = out_dir("smoke");
    let Some((v, _x)) = view(test, &dir, None, &["--width", "800", "--height", "500"]) else {
        return;
    };
    let (vx, vy, vw, vh) = v.viewport;
    assert_eq!(v.window, (800, 500));
    assert!(vw >= 300 && vh == 500, "viewport {vw}×{vh}");
    let shot = rgb(&dir.join("view.png"));
    assert_eq!(
        shot.dimensions(),
        (vw, vh),
        "the screenshot is the 3D view at window resolution"
    );
    assert_painted(&shot, "view.png");
    let reference = headless(&dir, vw, vh, &[]);
    let (over, mean) = diff(&shot, &reference, 0..vh, 2);
    eprintln!(
        "view.png vs headless: {:.4}% of pixels differ by > 2/255, mean {mean:.4}/255",
        over * 100.0
    );
    assert!(over <= 0.001 && mean <= 0.1, "{over} {mean}");

    // The window: the panel (text and buttons) and the painting, drawn 1:1.
    let window = rgb(&dir.join("window.png"));
    assert_eq!(window.dimensions(), v.window);
    let panel = image::imageops::crop_imm(&window, 0, 0, vx, vh).to_image();
    let panel_ink = panel.pixels().filter(|p| p.0.iter().any(|&c| c < 128)).count();
    assert!(panel_ink > 2000, "the panel has text ({panel_ink} dark pixels)");
    let shown = image::imageops::crop_imm(&window, vx, vy, vw, vh).to_image();
    let rows = vh / 2..vh; // below the HUD in the top-left corner
    let (over, mean) = diff(&shown, &reference, rows, 2);
    eprintln!(
        "window viewport vs headless (lower half): {:.4}% > 2/255, mean {mean:.4}/255",
        over * 100.0
    );
    assert!(over <= 0.002 && mean <= 0.2, "{over} {mean}");
}

/// The viewer on Mesa's GL (llvmpipe through EGL), which renders to no `rgba32float` target:
/// with no `--intermediate-format` it starts in the most precise format GL renders to, as
/// the CLI does, and paints (before, it stopped with "does not support rgba32float render
/// targets").
#[test]
fn viewer_paints_on_gl() {
    let test = "viewer_paints_on_gl";
    let dir = out_dir("gl");
    let Some((v, _x)) = view_in(
        test,
        &dir,
        None,
        &["--width", "480", "--height", "320"],
        &[("WGPU_BACKEND", "gl")],
    ) else {
        return;
    };
    assert!(v.stderr.contains("(gl, "), "not on GL: {}", v.stderr);
    assert_painted(&rgb(&dir.join("view.png")), "view.png on GL");
}

/// `inkwash view scene.gltf --camera view`: the Blender-exported scene, its texture sampled,
/// seen through its own camera as an orbit camera (the camera is not rolled, so the view is
/// the same up to f32 rounding of the orbit parameters): the screenshot is the headless
/// `render --camera view` on lavapipe but for that rounding. Measured: no pixel differs by
/// more than 2/255, and in the 470×500 viewport one channel of one pixel differs by 1 (mean
/// 1.4e-6). The bound: none by more than 2/255, mean ≤ 1e-5 (seven such channels).
#[test]
fn viewer_shows_a_gltf_scene_through_its_camera() {
    let test = "viewer_shows_a_gltf_scene_through_its_camera";
    let dir = out_dir("gltf");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/gltf/scene.gltf");
    let scene = scene.to_str().unwrap();
    let Some((v, _x)) = view(
        test,
        &dir,
        None,
        &[scene, "--camera", "view", "--width", "800", "--height", "500"],
    ) else {
        return;
    };
    let (_, _, vw, vh) = v.viewport;
    let shot = rgb(&dir.join("view.png"));
    assert_painted(&shot, "view.png");
    let reference = headless(&dir, vw, vh, &[scene, "--camera", "view"]);
    let (over, mean) = diff(&shot, &reference, 0..vh, 2);
    eprintln!(
        "gltf view.png vs headless --camera: {:.4}% of pixels differ by > 2/255, mean {mean:e}/255",
        over * 100.0
    );
    assert!(over == 0.0 && mean <= 1e-5, "{over} {mean}");
    // An orthographic or missing camera is refused before a window opens.
    let o = run(
        {
            let mut c = Command::new(BIN);
            c.args(["view", scene, "--camera", "nope"]);
            c
        },
        Duration::from_secs(60),
    );
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("no such camera (its cameras: 0: view)"), "{e}");
}

/// `--watch-shaders` with a broken `shaders/edge.wgsl` in the working directory: the viewer
/// still paints (the last good pipeline: the built-in shaders), and reports naga's
/// diagnostic with the file, line and caret (also shown in the window's overlay).
#[test]
fn viewer_keeps_painting_with_a_broken_shader() {
    let test = "viewer_keeps_painting_with_a_broken_shader";
    let dir = out_dir("broken-shader");
    let shaders = dir.join("shaders");
    std::fs::create_dir_all(&shaders).unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    for e in std::fs::read_dir(&src).unwrap().flatten() {
        std::fs::copy(e.path(), shaders.join(e.file_name())).unwrap();
    }
    let edge = shaders.join("edge.wgsl");
    let text = std::fs::read_to_string(&edge).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    lines.insert(2, "fn broken( -> f32 { return 1.0; }");
    std::fs::write(&edge, lines.join("\n")).unwrap();
    let args = ["--watch-shaders", "--width", "640", "--height", "400"];
    let Some((v, _x)) = view(test, &dir, Some(&dir), &args) else {
        return;
    };
    assert!(
        v.stderr.contains("edge.wgsl:3:"),
        "diagnostic names the line: {}",
        v.stderr
    );
    assert!(v.stderr.contains('^'), "diagnostic has a caret: {}", v.stderr);
    let (_, _, vw, vh) = v.viewport;
    let shot = rgb(&dir.join("view.png"));
    assert_painted(&shot, "view.png with a broken shader");
    let reference = headless(&dir, vw, vh, &[]);
    let (over, _) = diff(&shot, &reference, 0..vh, 2);
    assert!(over <= 0.001, "{over}");
}

/// Regenerates the README's picture of the viewer (`assets/readme/viewer.png`) through the
/// same path as the smoke test: `cargo test --test viewer -- --ignored readme_screenshot`.
#[test]
#[ignore = "writes assets/readme/viewer.png; run by hand"]
fn readme_screenshot() {
    let dir = out_dir("readme");
    let Some((_v, _x)) = view("readme_screenshot", &dir, None, &["--width", "1200", "--height", "720"]) else {
        return;
    };
    let dest = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/readme/viewer.png");
    std::fs::copy(dir.join("window.png"), &dest).unwrap();
    eprintln!("wrote {}", dest.display());
}
