//! The bad-input corpus: every file in `tests/corpus/` goes through the real binary,
//! and gets the outcome `tests/corpus/expectations.toml` writes down for it.
//!
//! * `expect = "error"`: exit code 1 and exactly one `error: …` line (`notice:` lines aside)
//!   that names the file and contains every `message` substring. No output file is written.
//! * `expect = "ok"`: exit code 0, no error line, and a PNG of the expected size. A scene render
//!   has no pure black pixel (NaN reaches a pixel as 0); `painted` asks for the object to be
//!   visible (auto-framing found it), `hue` for the painted pixels' colour (MTL `Kd` read or
//!   not), `unchanged` for a result identical to the same command without the file.
//!
//! No case may panic or hang: stderr never says "panicked" or "internal error", and each run
//! has a time limit. Files too big to commit (a 1 MB line, two million triangles) are written
//! by [`generate`] into a temporary directory (`file = "gen/NAME"`); the binary files (PNGs,
//! binary garbage) are committed and pinned to their generator, [`binary_corpus`].
//!
//! `[[flag]]` cases are hostile command lines (sizes 0 and 100000, NaN and negative values,
//! unwritable outputs) with their exit codes, checked by [`corpus_flags`].
//!
//! All runs use `--backend cpu`, so the corpus does not depend on a GPU, except the GPU run of
//! the two-million-triangle case (`backend = "gpu"`).

mod common;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::{Read as _, Write as _};
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};

use serde::Deserialize;

const CORPUS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/corpus");
/// Output size of every scene render and of the `stylize` base image.
const W: u32 = 64;
const H: u32 = 48;
/// No single run may take longer (a hang is a failure, not a stuck test).
const TIME_LIMIT: Duration = Duration::from_secs(120);

// ------------------------------------------------------------------------------- the data

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Expectations {
    /// Files that are not cases themselves (MTL libraries the OBJ cases use).
    support: Vec<String>,
    case: Vec<Case>,
    /// Command lines with hostile flags (no input file involved).
    flag: Vec<FlagCase>,
}

/// A command line and its expected outcome. The command is `inkwash render sphere --backend
/// cpu ARGS`, plus `--width 64 --height 48` and `-o OUT` unless ARGS give them; in ARGS, `OUT`
/// is a fresh output path and `FILE` a regular file, both in a temporary directory.
#[derive(Deserialize, Clone, Debug)]
#[serde(deny_unknown_fields)]
struct FlagCase {
    args: Vec<String>,
    /// The exit code: 0 (a PNG is written, and no buffer of the run holds a NaN), 1 (runtime
    /// error) or 2 (usage).
    exit: i32,
    /// Substrings of the one `error:` line (exit 1 or 2).
    #[serde(default)]
    message: Vec<String>,
    /// Why the case exists and why this outcome.
    #[allow(dead_code)]
    note: String,
}

#[derive(Deserialize, Clone, Copy, PartialEq, Eq, Debug)]
#[serde(rename_all = "lowercase")]
enum Role {
    /// `render FILE`
    Scene,
    /// `stylize BASE --paper-texture FILE`
    Paper,
    /// `stylize BASE --turbulence-texture FILE`
    Turbulence,
    /// `stylize BASE --paper-normal FILE`
    Normal,
    /// `stylize FILE`
    Input,
    /// `stylize BASE --preset FILE`
    Preset,
}

#[derive(Deserialize, Clone, Copy, PartialEq, Eq, Debug)]
#[serde(rename_all = "lowercase")]
enum Expect {
    Ok,
    Error,
}

#[derive(Deserialize, Clone, Copy, PartialEq, Eq, Debug)]
#[serde(rename_all = "lowercase")]
enum Hue {
    Red,
    Green,
    Blue,
}

#[derive(Deserialize, Clone, Debug)]
#[serde(deny_unknown_fields)]
struct Case {
    /// Under `tests/corpus/`, `gen/NAME` for a file [`generate`] writes, or an absolute path
    /// to a system file (`/dev/zero`: endless input must not hang or fill memory).
    file: String,
    #[serde(rename = "as")]
    role: Role,
    expect: Expect,
    /// Substrings the error line must contain (besides the file name).
    #[serde(default)]
    message: Vec<String>,
    /// ok: at least 5% of the pixels are painted (not paper-white).
    #[serde(default)]
    painted: bool,
    /// ok: at least 99% of the painted pixels have this hue.
    hue: Option<Hue>,
    /// ok: the output equals that of the same command without the file.
    #[serde(default)]
    unchanged: bool,
    /// ok, `as = "input"`: the output size (the input's).
    size: Option<[u32; 2]>,
    /// Extra flags.
    #[serde(default)]
    args: Vec<String>,
    /// Run under `ulimit -v` of this many MiB: proves a huge declared size is rejected before
    /// it is allocated.
    max_memory_mib: Option<u64>,
    /// Run by its own test (slow or measured), not by the sweep of its kind.
    #[serde(default)]
    heavy: bool,
    /// The `--backend` (default `cpu`). A `gpu` case needs an adapter: it is skipped loudly
    /// without one, and fails without one under `INKWASH_REQUIRE_GPU=1`.
    #[serde(default)]
    backend: Backend,
    /// Why the case exists and why this outcome.
    #[allow(dead_code)]
    note: String,
}

#[derive(Deserialize, Clone, Copy, PartialEq, Eq, Debug, Default)]
#[serde(rename_all = "lowercase")]
enum Backend {
    #[default]
    Cpu,
    Gpu,
}

impl Backend {
    fn flag(self) -> &'static str {
        match self {
            Backend::Cpu => "cpu",
            Backend::Gpu => "gpu",
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
enum Kind {
    Obj,
    Png,
    Preset,
}

impl Case {
    fn kind(&self) -> Kind {
        match self.role {
            Role::Scene => Kind::Obj,
            Role::Preset => Kind::Preset,
            _ => Kind::Png,
        }
    }
}

fn expectations() -> &'static Expectations {
    static E: OnceLock<Expectations> = OnceLock::new();
    E.get_or_init(|| {
        let path = Path::new(CORPUS).join("expectations.toml");
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        toml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    })
}

// ------------------------------------------------------------------------------- running

struct Run {
    code: Option<i32>,
    stderr: String,
    elapsed: Duration,
    /// Peak resident set (VmHWM) of the child, KiB, as last sampled while it ran.
    peak_kib: Option<u64>,
}

/// The first buffer of a `--dump-passes DIR --format exr` dump (in `passes.json`'s order)
/// that holds a NaN, as `Err("a NaN in the … buffer")`, or why the dump cannot be read.
/// (Pure black is no sign of a NaN: eq. 3.1 at β = 1e6 darkens a nearly white pixel to
/// exactly 0.)
fn no_nan_in_dump(dir: &Path) -> Result<(), String> {
    let text = std::fs::read_to_string(dir.join("passes.json")).map_err(|e| format!("no passes.json: {e}"))?;
    let listing: serde_json::Value = serde_json::from_str(&text).map_err(|e| format!("passes.json: {e}"))?;
    let passes = listing["passes"]
        .as_array()
        .filter(|p| !p.is_empty())
        .ok_or("passes.json lists no passes")?;
    for p in passes {
        let (name, file) = (p["name"].as_str().unwrap_or("?"), p["file"].as_str().unwrap_or("?"));
        let img = image::open(dir.join(file))
            .map_err(|e| format!("{file}: {e}"))?
            .to_rgb32f();
        if img.pixels().any(|q| q.0.iter().any(|c| c.is_nan())) {
            return Err(format!("a NaN in the {name} buffer"));
        }
    }
    Ok(())
}

/// Runs the binary with `args` in `cwd`, with a time limit, sampling its peak memory.
fn run(args: &[String], cwd: &Path, max_memory_mib: Option<u64>) -> Run {
    let mut cmd = match max_memory_mib {
        Some(mib) => common::command_after(&format!("ulimit -v {}", mib * 1024), args, cwd),
        None => common::command(args, cwd),
    };
    let start = Instant::now();
    let mut child = cmd
        .env_remove("RUST_BACKTRACE")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let mut pipe = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = pipe.read_to_end(&mut s);
        String::from_utf8_lossy(&s).into_owned()
    });
    let status_file = format!("/proc/{}/status", child.id());
    let mut peak_kib = None;
    let code = loop {
        if let Ok(status) = std::fs::read_to_string(&status_file) {
            if let Some(kib) = status
                .lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
            {
                peak_kib = Some(peak_kib.map_or(kib, |p: u64| p.max(kib)));
            }
        }
        if let Some(status) = child.try_wait().expect("wait") {
            break status.code();
        }
        if start.elapsed() > TIME_LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let elapsed = start.elapsed();
    Run {
        code,
        stderr: reader.join().unwrap(),
        elapsed,
        peak_kib,
    }
}

/// Scratch space shared by the cases of one test binary: the `stylize` base image, generated
/// files, outputs.
struct Ctx {
    dir: tempfile::TempDir,
    generated: Mutex<BTreeMap<String, PathBuf>>,
}

fn ctx() -> &'static Ctx {
    static C: OnceLock<Ctx> = OnceLock::new();
    C.get_or_init(|| {
        let dir = tempfile::tempdir().expect("temp dir");
        // A photo-like base for `stylize`: paper white above, paint below, a gradient.
        common::write_test_photo(&dir.path().join("base.png"), W, H);
        Ctx {
            dir,
            generated: Mutex::new(BTreeMap::new()),
        }
    })
}

impl Ctx {
    fn base(&self) -> String {
        self.dir.path().join("base.png").display().to_string()
    }

    /// The path to pass for `case.file` (relative to [`CORPUS`], the working directory, for
    /// committed files; absolute for generated ones).
    fn input(&self, file: &str) -> String {
        match file.strip_prefix("gen/") {
            Some(name) => {
                let mut map = self.generated.lock().unwrap_or_else(|e| e.into_inner());
                map.entry(name.to_string())
                    .or_insert_with(|| {
                        let path = self.dir.path().join(name);
                        generate(name, &path);
                        path
                    })
                    .display()
                    .to_string()
            }
            None => file.to_string(),
        }
    }

    fn output(&self, tag: &str) -> PathBuf {
        static N: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        self.dir.path().join(format!("out-{n}-{}.png", tag.replace('/', "_")))
    }
}

/// The command line for `role` with `file` (None: the same command without it).
fn command(role: Role, file: Option<&str>, out: &Path, backend: Backend, extra: &[String], ctx: &Ctx) -> Vec<String> {
    let out = out.display().to_string();
    let size =
        |v: &mut Vec<String>| v.extend(["--width", &W.to_string(), "--height", &H.to_string()].map(String::from));
    let mut v: Vec<String> = Vec::new();
    match role {
        Role::Scene => {
            v.extend(["render".into(), file.unwrap_or("sphere").into()]);
            size(&mut v);
            // White paper, so that a pixel lighter than 235 in every channel is bare paper and
            // the `painted` and `hue` checks see only paint (the defaults' cream sheet is
            // neither; the goldens and pins hold it).
            v.extend(["--paper-color", "1,1,1"].map(String::from));
        }
        Role::Input => v.extend(["stylize".into(), file.map_or_else(|| ctx.base(), String::from)]),
        _ => {
            v.extend(["stylize".into(), ctx.base()]);
            let flag = match role {
                Role::Paper => "--paper-texture",
                Role::Turbulence => "--turbulence-texture",
                Role::Normal => "--paper-normal",
                _ => "--preset",
            };
            if let Some(f) = file {
                v.extend([flag.into(), f.into()]);
            }
        }
    }
    v.extend(["--backend".into(), backend.flag().into(), "-o".into(), out]);
    v.extend(extra.iter().cloned());
    v
}

/// Lines of stderr that are not notices.
fn error_lines(stderr: &str) -> Vec<&str> {
    stderr
        .lines()
        .filter(|l| !l.starts_with("notice:") && !l.trim().is_empty())
        .collect()
}

/// Runs one case and checks its outcome; `Err` says what went wrong.
fn check_case(case: &Case) -> Result<Run, String> {
    let ctx = ctx();
    let file = ctx.input(&case.file);
    let out = ctx.output(&case.file);
    let args = command(case.role, Some(&file), &out, case.backend, &case.args, ctx);
    let r = run(&args, Path::new(CORPUS), case.max_memory_mib);
    let ctx_msg = || {
        format!(
            "`inkwash {}` exited {:?}, stderr:\n{}",
            args.join(" "),
            r.code,
            r.stderr
        )
    };
    for bad in ["panicked", "internal error", "RUST_BACKTRACE", "memory allocation"] {
        if r.stderr.contains(bad) {
            return Err(format!("{bad:?} in stderr: {}", ctx_msg()));
        }
    }
    if r.code.is_none() {
        return Err(format!(
            "killed after {:?} (hang, or a signal): {}",
            r.elapsed,
            ctx_msg()
        ));
    }
    let lines = error_lines(&r.stderr);
    match case.expect {
        Expect::Error => {
            if r.code != Some(1) {
                return Err(format!("expected exit code 1: {}", ctx_msg()));
            }
            if lines.len() != 1 || !lines[0].starts_with("error: ") {
                return Err(format!("expected exactly one `error:` line: {}", ctx_msg()));
            }
            for needle in std::iter::once(&file).chain(&case.message) {
                if !lines[0].contains(needle.as_str()) {
                    return Err(format!("{needle:?} not in the error line: {}", ctx_msg()));
                }
            }
            if out.exists() {
                return Err(format!("a failing run wrote {}", out.display()));
            }
        }
        Expect::Ok => {
            if r.code != Some(0) || !lines.is_empty() {
                return Err(format!("expected success: {}", ctx_msg()));
            }
            let img = image::open(&out)
                .map_err(|e| format!("output {}: {e}; {}", out.display(), ctx_msg()))?
                .to_rgb8();
            let want = case.size.unwrap_or([W, H]);
            if img.dimensions() != (want[0], want[1]) {
                return Err(format!("output is {:?}, expected {want:?}", img.dimensions()));
            }
            if case.role == Role::Scene {
                if let Some(p) = img.enumerate_pixels().find(|p| p.2 .0 == [0, 0, 0]) {
                    return Err(format!("pure black pixel at ({}, {}): NaN reached the image", p.0, p.1));
                }
            }
            let painted: Vec<[u8; 3]> = img
                .pixels()
                .map(|p| p.0)
                .filter(|p| p.iter().any(|&c| c < 235))
                .collect();
            let n = img.pixels().len();
            if case.painted && painted.len() * 20 < n {
                return Err(format!(
                    "only {}/{n} painted pixels: the object is not (visibly) framed",
                    painted.len()
                ));
            }
            if let Some(hue) = case.hue {
                let good = painted
                    .iter()
                    .filter(|p| match hue {
                        Hue::Red => p[0] > p[2],
                        Hue::Green => p[1] > p[0] && p[1] > p[2],
                        Hue::Blue => p[2] > p[0],
                    })
                    .count();
                if good * 100 < painted.len() * 99 {
                    return Err(format!("only {good}/{} painted pixels are {hue:?}", painted.len()));
                }
            }
            if case.unchanged {
                let base_out = ctx.output(&format!("{}-baseline", case.file));
                let base_args = command(case.role, None, &base_out, case.backend, &case.args, ctx);
                let b = run(&base_args, Path::new(CORPUS), None);
                if b.code != Some(0) {
                    return Err(format!(
                        "baseline `inkwash {}` failed: {}",
                        base_args.join(" "),
                        b.stderr
                    ));
                }
                let baseline = image::open(&base_out).map_err(|e| e.to_string())?.to_rgb8();
                if baseline != img {
                    return Err("output differs from the same command without the file".into());
                }
            }
        }
    }
    Ok(r)
}

/// Runs every (non-heavy) case of `kind` and reports all failures at once.
fn sweep(kind: Kind) -> usize {
    let cases: Vec<&Case> = expectations()
        .case
        .iter()
        .filter(|c| c.kind() == kind && !c.heavy)
        .collect();
    let mut failures = Vec::new();
    let start = Instant::now();
    for case in &cases {
        match check_case(case) {
            Ok(r) => eprintln!(
                "ok   {:?} {} ({:?}, {:?})",
                case.role, case.file, case.expect, r.elapsed
            ),
            Err(e) => {
                eprintln!("FAIL {:?} {}: {e}", case.role, case.file);
                failures.push(format!("{} as {:?}: {e}", case.file, case.role));
            }
        }
    }
    eprintln!("{kind:?}: {} cases in {:?}", cases.len(), start.elapsed());
    assert!(
        failures.is_empty(),
        "{} of {} {kind:?} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
    cases.len()
}

#[test]
fn corpus_obj() {
    sweep(Kind::Obj);
}

#[test]
fn corpus_png() {
    sweep(Kind::Png);
}

#[test]
fn corpus_preset() {
    sweep(Kind::Preset);
}

/// `preset/every-key.toml` (its case: "unchanged", every key at its watercolour default) sets
/// every key of the parameter table, so a new parameter or a changed default fails here.
#[test]
fn every_key_preset_sets_every_key_to_its_default() {
    let text = std::fs::read_to_string(Path::new(CORPUS).join("preset/every-key.toml")).unwrap();
    let table: toml::Table = text.parse().unwrap();
    let mut keys: Vec<&str> = table.keys().map(String::as_str).collect();
    let mut want: Vec<&str> = inkwash_math::params::PARAMS.iter().map(|p| p.name).collect();
    keys.sort_unstable();
    want.sort_unstable();
    assert_eq!(keys, want);
    let preset: inkwash_math::params::Preset = toml::from_str(&text).unwrap();
    let mut p = inkwash_math::Params::for_style(inkwash_math::Style::Ink);
    preset.apply(&mut p);
    assert_eq!(
        p,
        inkwash_math::Params::default(),
        "every key at its watercolour default"
    );
}

/// Two million tiny triangles render at 64×48 on each backend, within memory. Prints the time
/// and the peak resident set (VmHWM) of the child; fails above 2 GiB or 60 s. Measured on the
/// 2-core CI machine (lavapipe): CPU 4.1 s and 351 MiB; GPU 3.6 s and 387 MiB (at 1280×720:
/// 351 and 458 MiB).
#[test]
fn corpus_two_million_triangles() {
    let heavy: Vec<&Case> = expectations().case.iter().filter(|c| c.heavy).collect();
    assert!(heavy.iter().any(|c| c.backend == Backend::Cpu) && heavy.iter().any(|c| c.backend == Backend::Gpu));
    for case in heavy {
        if case.backend == Backend::Gpu && inkwash_gpu::test_context("corpus_two_million_triangles (gpu)").is_none() {
            continue;
        }
        let r = check_case(case).unwrap_or_else(|e| panic!("{} ({:?}): {e}", case.file, case.backend));
        let peak_mib = r.peak_kib.map(|k| k / 1024);
        eprintln!(
            "{} ({:?}): rendered in {:?}, peak resident {:?} MiB",
            case.file, case.backend, r.elapsed, peak_mib
        );
        assert!(r.elapsed < Duration::from_secs(60), "{}: {:?}", case.file, r.elapsed);
        if let Some(mib) = peak_mib {
            assert!(mib < 2048, "{}: peak {mib} MiB", case.file);
        }
    }
}

/// Every `[[flag]]` case gets its exit code; failures give one `error:` line and write nothing.
#[test]
fn corpus_flags() {
    let mut failures = Vec::new();
    for case in &expectations().flag {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out.png");
        std::fs::write(dir.path().join("file"), b"a regular file").unwrap();
        let subst = |a: &String| {
            a.replace("OUT", &out.display().to_string())
                .replace("FILE", &dir.path().join("file").display().to_string())
        };
        let mut args: Vec<String> = ["render", "sphere", "--backend", "cpu"].map(String::from).to_vec();
        args.extend(case.args.iter().map(subst));
        for (flag, v) in [("--width", W), ("--height", H)] {
            if !case.args.iter().any(|a| a == flag) {
                args.extend([flag.to_string(), v.to_string()]);
            }
        }
        if !case.args.iter().any(|a| a == "-o") {
            args.extend(["-o".to_string(), out.display().to_string()]);
        }
        // A successful run also dumps its buffers as float EXR, where a NaN would show.
        let dump = dir.path().join("dump");
        if case.exit == 0 {
            args.extend(["--dump-passes".to_string(), dump.display().to_string()]);
            args.extend(["--format", "exr"].map(String::from));
        }
        let r = run(&args, dir.path(), None);
        let lines = error_lines(&r.stderr);
        let what = format!("`inkwash {}` exited {:?}: {}", args.join(" "), r.code, r.stderr);
        let problem = if r.code != Some(case.exit) {
            Some(format!("expected exit {}", case.exit))
        } else if r.stderr.contains("panicked") || r.stderr.contains("internal error") {
            Some("a panic".to_string())
        } else if case.exit == 0 {
            match image::open(&out) {
                Ok(_) if !lines.is_empty() => Some("an error line on success".into()),
                Ok(_) => no_nan_in_dump(&dump).err(),
                Err(e) => Some(format!("no readable output: {e}")),
            }
        } else if lines.len() != 1 || !lines[0].starts_with("error: ") {
            Some("expected exactly one `error:` line".into())
        } else if let Some(m) = case.message.iter().find(|m| !lines[0].contains(m.as_str())) {
            Some(format!("{m:?} not in the error line"))
        } else if out.exists() {
            Some("a failing run wrote its output".into())
        } else {
            None
        };
        match problem {
            Some(p) => failures.push(format!("{p}: {what}")),
            None => eprintln!("ok   {:?} (exit {})", case.args, case.exit),
        }
    }
    assert!(
        failures.is_empty(),
        "{} flag case(s) failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// The corpus is all accounted for: every committed file is a case or a support file, every
/// case's file exists, and the minimum counts hold.
#[test]
fn corpus_is_complete() {
    let e = expectations();
    let mut on_disk = Vec::new();
    for sub in ["obj", "png", "preset"] {
        for entry in std::fs::read_dir(Path::new(CORPUS).join(sub)).unwrap() {
            on_disk.push(format!("{sub}/{}", entry.unwrap().file_name().to_string_lossy()));
        }
    }
    for entry in std::fs::read_dir(CORPUS).unwrap() {
        let entry = entry.unwrap();
        if entry.file_type().unwrap().is_file() {
            on_disk.push(entry.file_name().to_string_lossy().into_owned());
        }
    }
    for f in &on_disk {
        let used = f == "expectations.toml" || e.support.contains(f) || e.case.iter().any(|c| &c.file == f);
        assert!(used, "{f} has no expectation (add it to expectations.toml)");
    }
    for c in &e.case {
        if c.file.starts_with('/') {
            assert!(Path::new(&c.file).exists(), "{} does not exist", c.file);
        } else if !c.file.starts_with("gen/") {
            assert!(Path::new(CORPUS).join(&c.file).is_file(), "{} does not exist", c.file);
        } else {
            assert!(GENERATED.contains(&&c.file[4..]), "no generator for {}", c.file);
        }
        assert!(
            c.expect == Expect::Error || c.message.is_empty(),
            "{}: message on an ok case",
            c.file
        );
        assert!(
            c.expect == Expect::Ok || !(c.painted || c.unchanged || c.hue.is_some()),
            "{}: ok-only checks",
            c.file
        );
    }
    let mut counts = BTreeMap::new();
    for c in &e.case {
        *counts.entry(c.kind()).or_insert(0usize) += 1;
    }
    eprintln!(
        "corpus: {counts:?}, {} flag cases ({} cases)",
        e.flag.len(),
        e.case.len() + e.flag.len()
    );
    assert!(e.flag.len() >= 8, "{} flag cases", e.flag.len());
    assert!(counts[&Kind::Obj] >= 25, "{counts:?}");
    assert!(counts[&Kind::Png] >= 7, "{counts:?}");
    assert!(counts[&Kind::Preset] >= 4, "{counts:?}");
}

// ------------------------------------------------------------------------------- generated

/// The names [`generate`] knows.
const GENERATED: &[&str] = &[
    "line-1mb-comment.obj",
    "line-1mb-face.obj",
    "line-1mb-number.obj",
    "two-million-triangles.obj",
];

/// The cube most OBJ cases use (8 vertices, 6 quads).
const CUBE: &str = "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n\
                    f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

const MIB: usize = 1 << 20;

/// Writes the generated file `name` to `path`.
fn generate(name: &str, path: &Path) {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    match name {
        // A comment line of 1 MiB between the vertices and the faces.
        "line-1mb-comment.obj" => {
            let (v, f) = CUBE.split_at(CUBE.find("f ").unwrap());
            write!(w, "{v}#{}\n{f}", "x".repeat(MIB)).unwrap();
        }
        // One face of 1 MiB: a 16-gon's corners, cycled ~120,000 times (a fan of that many
        // triangles, most of them overlapping).
        "line-1mb-face.obj" => {
            for i in 0..16 {
                let a = i as f64 / 16.0 * std::f64::consts::TAU;
                writeln!(w, "v {:.6} {:.6} {:.6}", a.cos(), a.sin(), 0.3 * (3.0 * a).sin()).unwrap();
            }
            let mut line = String::from("f");
            let mut i = 0;
            while line.len() < MIB {
                let _ = write!(line, " {}", i % 16 + 1);
                i += 1;
            }
            writeln!(w, "{line}").unwrap();
        }
        // A coordinate written with 1 MiB of digits (0.000…0001: parses, as 0).
        "line-1mb-number.obj" => {
            write!(
                w,
                "v 0.{}1 -1 -1\n{}",
                "0".repeat(MIB),
                &CUBE[CUBE.find('\n').unwrap() + 1..]
            )
            .unwrap();
        }
        // A 1000 × 1000 grid of quads over the unit square (2,000,000 triangles, 1,002,001
        // vertices), gently curved so the shading varies.
        "two-million-triangles.obj" => {
            let n = 1000u32;
            for j in 0..=n {
                for i in 0..=n {
                    let (x, y) = (i as f64 / n as f64, j as f64 / n as f64);
                    let z = 0.05 * (6.0 * x).sin() * (6.0 * y).cos();
                    writeln!(w, "v {x:.4} {y:.4} {z:.5}").unwrap();
                }
            }
            for j in 0..n {
                for i in 0..n {
                    let a = j * (n + 1) + i + 1;
                    writeln!(w, "f {} {} {} {}", a, a + 1, a + n + 2, a + n + 1).unwrap();
                }
            }
        }
        _ => panic!("no generator for gen/{name}"),
    }
    w.flush().unwrap();
}

// ------------------------------------------------------------------------------- binary files

/// The committed binary files of the corpus and the bytes they must hold. PNGs are built by
/// hand (chunks, CRCs and stored-deflate zlib streams written here), so each oddity is exact.
fn binary_corpus() -> Vec<(&'static str, Vec<u8>)> {
    let grey = |w: u32, h: u32| -> Vec<u8> { (0..w * h).map(|i| (i * 37 % 251) as u8).collect() };
    let rgb = |w: u32, h: u32| -> Vec<u8> {
        (0..w * h)
            .flat_map(|i| [(i * 40 % 256) as u8, (i * 90 % 256) as u8, (255 - i * 13 % 256) as u8])
            .collect()
    };
    let mut v: Vec<(&'static str, Vec<u8>)> = vec![
        ("png/rgb8.png", png(8, 6, 8, RGB, &[], &rows(8, 6, 3, &rgb(8, 6)))),
        (
            "png/rgba8.png",
            png(
                5,
                4,
                8,
                RGBA,
                &[],
                &rows(5, 4, 4, &(0..80).map(|i| (i * 53 % 256) as u8).collect::<Vec<_>>()),
            ),
        ),
        ("png/one-by-one.png", png(1, 1, 8, GREY, &[], &[0, 200])),
        ("png/zero-by-zero.png", png(0, 0, 8, GREY, &[], &[])),
        ("png/zero-width.png", png(0, 4, 8, GREY, &[], &[0, 0, 0, 0])),
        (
            "png/sixteen-bit-rgb.png",
            png(
                5,
                4,
                16,
                RGB,
                &[],
                &rows(5, 4, 6, &(0..120).map(|i| (i * 71 % 256) as u8).collect::<Vec<_>>()),
            ),
        ),
        (
            "png/sixteen-bit-grey.png",
            png(
                6,
                3,
                16,
                GREY,
                &[],
                &rows(6, 3, 2, &(0..36).map(|i| (i * 29 % 256) as u8).collect::<Vec<_>>()),
            ),
        ),
        (
            "png/grey-alpha.png",
            png(
                4,
                4,
                8,
                GREY_ALPHA,
                &[],
                &rows(4, 4, 2, &(0..32).map(|i| (i * 17 % 256) as u8).collect::<Vec<_>>()),
            ),
        ),
        (
            "png/grey-alpha-16.png",
            png(
                3,
                3,
                16,
                GREY_ALPHA,
                &[],
                &rows(3, 3, 4, &(0..36).map(|i| (i * 67 % 256) as u8).collect::<Vec<_>>()),
            ),
        ),
        (
            "png/grey-2bit.png",
            png(7, 2, 2, GREY, &[], &rows_packed(7, 2, 2, |x, y| (x + y) as u8 % 4)),
        ),
        (
            "png/palette.png",
            png(
                6,
                5,
                8,
                PALETTE,
                &[
                    (*b"PLTE", vec![255, 255, 255, 20, 40, 200, 200, 30, 30, 128, 128, 128]),
                    (*b"tRNS", vec![255, 128, 0]),
                ],
                &rows(6, 5, 1, &(0..30).map(|i| (i % 4) as u8).collect::<Vec<_>>()),
            ),
        ),
        (
            "png/palette-1bit.png",
            png(
                9,
                3,
                1,
                PALETTE,
                &[(*b"PLTE", vec![0, 0, 0, 250, 250, 240])],
                &rows_packed(9, 3, 1, |x, y| ((x ^ y) & 1) as u8),
            ),
        ),
        ("png/interlaced.png", png_interlaced_rgb(7, 5)),
        (
            "png/huge-declared.png",
            png(100_000, 100_000, 8, GREY, &[], &[0, 1, 2, 3]),
        ),
        (
            "png/huge-declared-within-side.png",
            png(16_384, 16_384, 16, RGBA, &[], &[0; 64]),
        ),
        ("png/wide-declared.png", png(16_385, 1, 8, GREY, &[], &[0; 8])),
        // The fuzzer's first find (texture target): the size estimate for the message overflowed.
        (
            "png/ihdr-max-dimensions.png",
            b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR\xff\xff\xff\xff\xff\xff\xff\xff\x08\x03\0\0\0\x51\x86\x6c\xdb\x3d\0\xa8\x0cPLTiE\xff\xff\xff\0\r\x01"
                .to_vec(),
        ),
        // The fuzzer's second find (texture target), CRCs fixed: a 13-byte PLTE made the png
        // crate's palette expansion panic.
        (
            "png/plte-13-bytes.png",
            b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\0\x05\0\0\0@\x01\x03\0\0\0\xe84/y\0\0\0\rPLTE\xff\xffS\0\x03t\xb0\xb1S\xff&\x80\0gqK\x01\0\0\0.IDATx\x01\x01#\0\xdc\xff\0\x020\x03\0\x01\0\x02\x03\0\0\x89PNG\r\n\x1a\n"
                .to_vec(),
        ),
        ("png/plte-two-bytes.png", png(2, 2, 8, PALETTE, &[(*b"PLTE", vec![9, 9])], &rows(2, 2, 1, &[0, 0, 0, 0]))),
        ("png/missing-idat.png", {
            let mut p = png(4, 4, 8, GREY, &[], &rows(4, 4, 1, &grey(4, 4)));
            let idat = find_chunk(&p, b"IDAT");
            let len = u32::from_be_bytes(p[idat..idat + 4].try_into().unwrap()) as usize;
            p.drain(idat..idat + 12 + len);
            p
        }),
        ("png/corrupt-crc.png", {
            let mut p = png(4, 4, 8, GREY, &[], &rows(4, 4, 1, &grey(4, 4)));
            let idat = find_chunk(&p, b"IDAT");
            let len = u32::from_be_bytes(p[idat..idat + 4].try_into().unwrap()) as usize;
            p[idat + 8 + len] ^= 0xff; // the CRC
            p
        }),
        ("png/corrupt-zlib.png", {
            let mut body = vec![0x78, 0x01];
            body.extend((0..40).map(|i: u32| (i * 97 % 256) as u8));
            png_raw_idat(4, 4, 8, GREY, &body)
        }),
        ("png/truncated.png", {
            let p = png(16, 16, 8, RGB, &[], &rows(16, 16, 3, &rgb(16, 16)));
            p[..find_chunk(&p, b"IDAT") + 40].to_vec()
        }),
        ("png/huge-chunk-length.png", {
            let p = png(8, 8, 8, GREY, &[], &[]);
            let idat = find_chunk(&p, b"IDAT");
            let mut p = p[..idat].to_vec();
            p.extend(0x7fff_fff0u32.to_be_bytes());
            p.extend(b"IDAT\x78\x01\x01\x00");
            p
        }),
        (
            "png/bad-colour-type.png",
            png(4, 4, 8, 5, &[], &rows(4, 4, 1, &grey(4, 4))),
        ),
        (
            "png/bad-bit-depth.png",
            png(4, 4, 4, RGB, &[], &rows(4, 4, 3, &rgb(4, 4))),
        ),
        ("png/signature-only.png", PNG_SIGNATURE.to_vec()),
        ("png/empty.png", Vec::new()),
        (
            "png/not-png-text.png",
            b"this is not a PNG, only text under a .png name\n".to_vec(),
        ),
        (
            "png/gif-named-png.png",
            b"GIF89a\x01\x00\x01\x00\x80\x00\x00\xff\xff\xff\x00\x00\x00!\xf9\x04\x01\x00\x00\x00\x00,\x00\x00\x00\x00\x01\x00\x01\x00\x00\x02\x02D\x01\x00;"
                .to_vec(),
        ),
        ("png/exr-named-png.png", b"\x76\x2f\x31\x01\x02\x00\x00\x00channels\x00chlist\x00\x12\x00\x00\x00".to_vec()),
        ("png/jpeg-named-png.png", {
            let mut j = vec![0xff, 0xd8, 0xff, 0xe0, 0x00, 0x10];
            j.extend(b"JFIF\0\x01\x01\0\0\x01\0\x01\0\0\xff\xd9");
            j
        }),
    ];
    // Deterministic binary garbage (an LCG), including NULs, lone CRs and invalid UTF-8.
    let mut x: u32 = 0x1234_5678;
    let garbage = (0..4096)
        .map(|_| {
            x = x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (x >> 24) as u8
        })
        .collect();
    v.push(("obj/binary-garbage.obj", garbage));
    v
}

const PNG_SIGNATURE: &[u8] = b"\x89PNG\r\n\x1a\n";
const GREY: u8 = 0;
const RGB: u8 = 2;
const PALETTE: u8 = 3;
const GREY_ALPHA: u8 = 4;
const RGBA: u8 = 6;

fn chunk(out: &mut Vec<u8>, ty: &[u8; 4], data: &[u8]) {
    out.extend((data.len() as u32).to_be_bytes());
    let start = out.len();
    out.extend(ty);
    out.extend(data);
    let crc = crc32fast::hash(&out[start..]);
    out.extend(crc.to_be_bytes());
}

/// A zlib stream of stored (uncompressed) deflate blocks.
fn zlib_stored(data: &[u8]) -> Vec<u8> {
    let mut out = vec![0x78, 0x01];
    let blocks: Vec<&[u8]> = if data.is_empty() {
        vec![&[]]
    } else {
        data.chunks(65_535).collect()
    };
    for (i, block) in blocks.iter().enumerate() {
        out.push((i + 1 == blocks.len()) as u8);
        out.extend((block.len() as u16).to_le_bytes());
        out.extend((!(block.len() as u16)).to_le_bytes());
        out.extend(*block);
    }
    let (mut a, mut b) = (1u32, 0u32);
    for &byte in data {
        a = (a + byte as u32) % 65_521;
        b = (b + a) % 65_521;
    }
    out.extend(((b << 16) | a).to_be_bytes());
    out
}

fn ihdr(w: u32, h: u32, depth: u8, colour: u8, interlace: u8) -> Vec<u8> {
    let mut d = Vec::new();
    d.extend(w.to_be_bytes());
    d.extend(h.to_be_bytes());
    d.extend([depth, colour, 0, 0, interlace]);
    d
}

/// A PNG with the given header, extra chunks before the image data, and filtered scanlines.
fn png(w: u32, h: u32, depth: u8, colour: u8, extra: &[([u8; 4], Vec<u8>)], scanlines: &[u8]) -> Vec<u8> {
    let mut p = PNG_SIGNATURE.to_vec();
    chunk(&mut p, b"IHDR", &ihdr(w, h, depth, colour, 0));
    for (ty, data) in extra {
        chunk(&mut p, ty, data);
    }
    chunk(&mut p, b"IDAT", &zlib_stored(scanlines));
    chunk(&mut p, b"IEND", &[]);
    p
}

/// A PNG whose IDAT holds `body` as is (not a valid zlib stream, for instance).
fn png_raw_idat(w: u32, h: u32, depth: u8, colour: u8, body: &[u8]) -> Vec<u8> {
    let mut p = PNG_SIGNATURE.to_vec();
    chunk(&mut p, b"IHDR", &ihdr(w, h, depth, colour, 0));
    chunk(&mut p, b"IDAT", body);
    chunk(&mut p, b"IEND", &[]);
    p
}

/// Scanlines of whole-byte pixels (`bpp` bytes each), filter type 0.
fn rows(w: u32, h: u32, bpp: usize, pixels: &[u8]) -> Vec<u8> {
    let stride = w as usize * bpp;
    assert_eq!(pixels.len(), stride * h as usize);
    pixels
        .chunks(stride)
        .flat_map(|r| std::iter::once(0).chain(r.iter().copied()))
        .collect()
}

/// Scanlines of `bits`-bit samples packed MSB first, filter type 0.
fn rows_packed(w: u32, h: u32, bits: u32, sample: impl Fn(u32, u32) -> u8) -> Vec<u8> {
    let mut out = Vec::new();
    for y in 0..h {
        out.push(0);
        let mut row = vec![0u8; (w * bits).div_ceil(8) as usize];
        for x in 0..w {
            let bit = x * bits;
            row[(bit / 8) as usize] |= sample(x, y) << (8 - bits - bit % 8);
        }
        out.extend(row);
    }
    out
}

/// An Adam7-interlaced 8-bit RGB PNG.
fn png_interlaced_rgb(w: u32, h: u32) -> Vec<u8> {
    const PASSES: [(u32, u32, u32, u32); 7] = [
        (0, 0, 8, 8),
        (4, 0, 8, 8),
        (0, 4, 4, 8),
        (2, 0, 4, 4),
        (0, 2, 2, 4),
        (1, 0, 2, 2),
        (0, 1, 1, 2),
    ];
    let mut data = Vec::new();
    for (x0, y0, dx, dy) in PASSES {
        let xs: Vec<u32> = (x0..w).step_by(dx as usize).collect();
        if xs.is_empty() {
            continue;
        }
        for y in (y0..h).step_by(dy as usize) {
            data.push(0);
            for &x in &xs {
                data.extend([(x * 36) as u8, (y * 50) as u8, 200]);
            }
        }
    }
    let mut p = PNG_SIGNATURE.to_vec();
    chunk(&mut p, b"IHDR", &ihdr(w, h, 8, RGB, 1));
    chunk(&mut p, b"IDAT", &zlib_stored(&data));
    chunk(&mut p, b"IEND", &[]);
    p
}

/// Offset of the first chunk of type `ty` (its length field).
fn find_chunk(png: &[u8], ty: &[u8; 4]) -> usize {
    png.windows(4).position(|w| w == ty).expect("chunk") - 4
}

/// The committed binary files hold exactly what [`binary_corpus`] makes (regenerate them with
/// `cargo test --test corpus -- --ignored regenerate_binary_corpus`).
#[test]
fn corpus_binary_files_match_their_generator() {
    for (name, bytes) in binary_corpus() {
        let path = Path::new(CORPUS).join(name);
        let on_disk = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(
            on_disk == bytes,
            "{name} differs from its generator; regenerate the binary corpus"
        );
    }
    // The decoder this project uses agrees with the hand-made valid PNGs.
    let img = image::load_from_memory(&binary_corpus()[0].1).unwrap();
    assert_eq!((img.width(), img.height()), (8, 6));
}

#[test]
#[ignore = "writes tests/corpus/: run by hand after changing binary_corpus()"]
fn regenerate_binary_corpus() {
    for (name, bytes) in binary_corpus() {
        std::fs::write(Path::new(CORPUS).join(name), bytes).unwrap();
    }
}
