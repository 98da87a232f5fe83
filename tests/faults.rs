//! Faults, through the real binary: no GPU adapter, write failures (permission,
//! not a directory, disk full), and Ctrl-C during a long render. Each outcome is exit code 1
//! (130 for Ctrl-C) with one `error:` line, no partial or temporary file left behind, and no
//! earlier file clobbered. (A lost GPU device is tested in `inkwash-gpu/tests/faults.rs`.)

mod common;

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::{argv, assert_ok, command, command_after, stderr, tempdir};

fn inkwash(args: &[&str], cwd: &Path, env: &[(&str, &str)]) -> Output {
    command(args, cwd)
        .env_remove("RUST_BACKTRACE")
        .envs(env.iter().copied())
        .stdin(Stdio::null())
        .output()
        .expect("the binary starts")
}

/// Exit code 1 and exactly one line on stderr, an `error:` containing every needle.
fn assert_one_error(o: &Output, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "one line: {err}");
    assert!(lines[0].starts_with("error: "), "{err}");
    for n in needles {
        assert!(lines[0].contains(n), "`{n}` missing: {err}");
    }
    assert!(!err.contains("panicked") && !err.contains("internal error"), "{err}");
}

/// Names in `dir` that are temporary files (`.NAME.PID.tmp`).
fn temp_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect()
}

/// Environments with no adapter: the Vulkan loader pointed at no driver, and a backend that
/// does not exist on Linux.
const NO_ADAPTER: [&[(&str, &str)]; 2] = [
    &[
        ("WGPU_BACKEND", "vulkan"),
        ("VK_ICD_FILENAMES", "/nonexistent/icd.json"),
        ("VK_DRIVER_FILES", "/nonexistent/icd.json"),
    ],
    &[("WGPU_BACKEND", "metal")],
];

/// The command line of a small render of the sphere on `backend` to `out`.
fn small_sphere(backend: &str, out: &str) -> String {
    format!("render sphere --width 32 --height 24 --backend {backend} -o {out}")
}

#[test]
fn no_adapter_auto_falls_back_to_the_cpu_with_a_notice() {
    for env in NO_ADAPTER {
        let dir = tempdir();
        let o = inkwash(&argv(&small_sphere("auto", "a.png")), dir.path(), env);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(0), "{env:?}: {err}");
        let lines: Vec<&str> = err.lines().collect();
        assert_eq!(lines.len(), 1, "{env:?}: one notice line: {err}");
        assert!(
            lines[0].starts_with("notice: no GPU adapter") && lines[0].contains("using the CPU reference renderer"),
            "{env:?}: {err}"
        );
        // The same image as an explicit CPU render.
        let cpu = inkwash(&argv(&small_sphere("cpu", "c.png")), dir.path(), &[]);
        assert_ok(&cpu);
        assert_eq!(
            std::fs::read(dir.path().join("a.png")).unwrap(),
            std::fs::read(dir.path().join("c.png")).unwrap()
        );
    }
}

#[test]
fn no_adapter_gpu_exits_1_saying_how_to_get_one() {
    for env in NO_ADAPTER {
        let dir = tempdir();
        let o = inkwash(&argv("render sphere --backend gpu -o g.png"), dir.path(), env);
        assert_one_error(&o, &["--backend gpu", "no GPU adapter", "mesa-vulkan-drivers"]);
        let o = inkwash(&argv("stylize in.png --backend gpu -o g.png"), dir.path(), env);
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        assert!(!dir.path().join("g.png").exists());
    }
}

/// `sh -c` running the binary with the file-size limit at `kib` KiB and SIGXFSZ ignored: a
/// write past the limit fails with EFBIG, as a full disk fails with ENOSPC.
fn with_file_size_limit(kib: u64, args: &[&str], cwd: &Path) -> Output {
    // `ulimit -f` counts 512-byte blocks in POSIX sh (dash); bash counts KiB. Either way the
    // limit is far below a 256×256 PNG and far above zero.
    command_after(&format!("trap '' XFSZ; ulimit -f {kib}"), args, cwd)
        .stdin(Stdio::null())
        .output()
        .expect("sh starts")
}

#[test]
fn a_failed_write_leaves_no_partial_file_and_clobbers_nothing() {
    let dir = tempdir();
    let small = argv("render sphere --width 16 --height 16 --backend cpu");
    let keep = |args: &[&str]| assert_ok(&inkwash(&[&small[..], args].concat(), dir.path(), &[]));
    keep(&["-o", "keep.png"]);
    let before = std::fs::read(dir.path().join("keep.png")).unwrap();

    // Disk full (EFBIG under a file-size limit): the earlier file survives, no temp file.
    let big = argv("render sphere --width 256 --height 256 --backend cpu -o keep.png");
    let o = with_file_size_limit(4, &big, dir.path());
    assert_one_error(&o, &["cannot write keep.png"]);
    assert_eq!(std::fs::read(dir.path().join("keep.png")).unwrap(), before);
    assert_eq!(temp_files(dir.path()), Vec::<String>::new());

    // The same for an animation streamed frame by frame (APNG and GIF).
    keep(&["-o", "anim.png"]);
    let anim_before = std::fs::read(dir.path().join("anim.png")).unwrap();
    std::fs::create_dir(dir.path().join("frames")).unwrap();
    for flag in ["--apng", "--gif"] {
        let line = format!(
            "render sphere --turntable 12 --width 96 --height 96 --backend cpu -o frames/%02d.png {flag} anim.png"
        );
        let o = with_file_size_limit(8, &argv(&line), dir.path());
        assert_one_error(&o, &["cannot write"]);
        assert_eq!(
            std::fs::read(dir.path().join("anim.png")).unwrap(),
            anim_before,
            "{flag}"
        );
        assert_eq!(temp_files(dir.path()), Vec::<String>::new(), "{flag}");
        assert_eq!(temp_files(&dir.path().join("frames")), Vec::<String>::new(), "{flag}");
    }

    // Unwritable locations (tests run as root, where a chmod'ed directory is still writable):
    // a parent that is a regular file, a missing directory, procfs, sysfs.
    for (out, needle) in [
        ("keep.png/out.png", "Not a directory"),
        ("no/such/dir/out.png", "No such file or directory"),
        ("/proc/inkwash-out.png", "cannot write /proc/inkwash-out.png"),
        ("/sys/inkwash-out.png", "cannot write /sys/inkwash-out.png"),
    ] {
        let o = inkwash(&[&small[..], &["-o", out]].concat(), dir.path(), &[]);
        assert_one_error(&o, &["cannot write", needle]);
        assert!(!Path::new(out).exists(), "{out}");
    }
    assert_eq!(std::fs::read(dir.path().join("keep.png")).unwrap(), before);
    assert_eq!(temp_files(dir.path()), Vec::<String>::new());
}

#[test]
fn ctrl_c_during_a_long_render_exits_promptly_and_cleans_up() {
    let dir = tempdir();
    std::fs::create_dir(dir.path().join("frames")).unwrap();
    std::fs::write(dir.path().join("anim.png"), b"an earlier file").unwrap();
    // Thousands of frames: minutes of work, interrupted after the first few frames.
    let long = "render sphere --turntable 5000 --width 128 --height 96 --backend cpu \
                -o frames/%04d.png --apng anim.png --gif anim.gif";
    let mut child = command(&argv(long), dir.path())
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let frames = dir.path().join("frames");
    let start = Instant::now();
    while std::fs::read_dir(&frames).unwrap().count() < 3 {
        assert!(start.elapsed() < Duration::from_secs(120), "no frames after 2 minutes");
        assert!(child.try_wait().unwrap().is_none(), "the render ended early");
        std::thread::sleep(Duration::from_millis(20));
    }
    // The animations are being streamed to their temporary files.
    assert!(temp_files(dir.path()).len() >= 2, "{:?}", temp_files(dir.path()));
    let sent = Instant::now();
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(
            sent.elapsed() < Duration::from_secs(5),
            "still running 5 s after Ctrl-C"
        );
        std::thread::sleep(Duration::from_millis(5));
    };
    let took = sent.elapsed();
    let mut err = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
    eprintln!("exited {took:?} after SIGINT");
    assert_eq!(status.code(), Some(130), "{err}");
    assert_eq!(
        err.lines().filter(|l| l.starts_with("error:")).collect::<Vec<_>>(),
        ["error: interrupted"]
    );
    assert_eq!(temp_files(dir.path()), Vec::<String>::new());
    assert_eq!(temp_files(&frames), Vec::<String>::new());
    // Nothing half-written took the place of the earlier file; the GIF never existed.
    assert_eq!(std::fs::read(dir.path().join("anim.png")).unwrap(), b"an earlier file");
    assert!(!dir.path().join("anim.gif").exists());
    // Every frame that was written is a whole PNG.
    for f in std::fs::read_dir(&frames).unwrap() {
        let f = f.unwrap().path();
        image::open(&f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
    }
}

/// A frame too big for the memory there is: one error line before anything big is allocated
/// (not an abort from a failed allocation), on both backends, for render, turntable and batch
/// jobs. Run under `ulimit -v` (2 GiB) so the outcome does not depend on the machine.
#[test]
fn a_frame_too_big_for_memory_is_refused_up_front() {
    let dir = tempdir();
    let limited = |args: &[&str]| {
        command_after("ulimit -v 2097152", args, dir.path())
            .env_remove("RUST_BACKTRACE")
            .stdin(Stdio::null())
            .output()
            .expect("sh starts")
    };
    let huge = argv("render sphere --width 16384 --height 16384");
    for backend in ["cpu", "gpu", "auto"] {
        let o = limited(&[&huge[..], &["--backend", backend, "-o", "huge.png"]].concat());
        assert_one_error(
            &o,
            &["a 16384×16384 frame needs about 32.2 GiB of memory", "is available"],
        );
    }
    let o = limited(&[&huge[..], &["--backend", "cpu", "--turntable", "2", "-o", "t%d.png"]].concat());
    assert_one_error(&o, &["16384×16384 frame needs about"]);
    std::fs::write(
        dir.path().join("jobs.toml"),
        "[[job]]\nscene = \"sphere\"\nout = \"j.png\"\nwidth = 9000\nheight = 9000\n",
    )
    .unwrap();
    let o = limited(&["render", "--batch", "jobs.toml", "--backend", "cpu"]);
    assert_one_error(&o, &["jobs.toml: job 1", "9000×9000 frame needs about"]);
    std::fs::write(
        dir.path().join("jobs.toml"),
        "[[job]]\nscene = \"sphere\"\nout = \"j.png\"\nwidth = 100000\n",
    )
    .unwrap();
    let o = inkwash(&["render", "--batch", "jobs.toml", "--backend", "cpu"], dir.path(), &[]);
    assert_one_error(&o, &["jobs.toml: job 1", "1 to 16384 pixels"]);
    // Small frames still render under the same limit.
    let o = limited(&argv("render sphere --width 256 --height 256 --backend cpu -o ok.png"));
    assert_ok(&o);
    assert_eq!(temp_files(dir.path()), Vec::<String>::new());
    assert!(!dir.path().join("huge.png").exists() && !dir.path().join("j.png").exists());
}
