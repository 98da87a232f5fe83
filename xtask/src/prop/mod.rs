//! `cargo xtask prop [--cases N] [--seed S] [--pass NAME] [--replay TOKEN]`: differential
//! property tests, GPU against the pure-Rust mirror, pass by pass.
//!
//! | pass | what one case is | compared with |
//! |---|---|---|
//! | `geometry` | a random triangle soup (NDC) or a sphere/torus under an orbited camera, random shading parameters, rendered with the G-buffer | `geometry::shade` re-run on the GPU's own normal and position of each covered pixel |
//! | `wobble`, `edge`, `pigment`, `paper` | one pass on a random image, textures and parameters (`GpuRenderer::run_pass`) | the pass's CPU mirror (`inkwash_math::<pass>`) |
//! | `pigment-object` | the object-space pigment pass (`--pigment-space object`) on a random image, object positions and noise frame (`GpuRenderer::run_pigment_object`) | `inkwash_math::pigment::pigment_object` ([`object`]) |
//! | `fused` | the fused chain, compute and fragment kernels | `reference::post_process` (before its final clamp) |
//! | `frame` | teapot + `../shared/models/*.obj`, both styles, multipass and fused | `reference::render`, by FLIP and an error histogram ([`frame`]) |
//!
//! Generation is in [`gen`] (sizes 1×1–64×64, colours at 0, 1, 1 − 1 ULP, NaN/∞ where the
//! format holds them, parameters beyond their ranges); the acceptance of a GPU texel is the
//! [`oracle`]'s interval evaluation of the WGSL formula with Vulkan's error bounds and both
//! sides of every decision within rounding, snapped to the intermediate format by
//! [`value::accepts`] (ULP-style for floats, half an LSB plus 0.1 for unorm). The f32 and the
//! f64 mirror outputs are always accepted too.
//!
//! A failure is shrunk by proptest and printed with its seed, a table of the failing texels
//! (input, expected, actual, error) and a command that reruns exactly that case
//! (`--replay`, the case encoded bit-exactly by [`codec`]).
//!
//! Every case of a run shares one [`Gpu`] (one device, one renderer per intermediate format
//! and fused kernel), so a case costs one small draw and readback. `cargo test` runs
//! `xtask/tests/prop.rs` at [`CI_CASES`] cases per pass; `--cases 10000` is the deep run.

pub mod codec;
pub mod frame;
pub mod gen;
pub mod geometry;
pub mod object;
pub mod oracle;
pub mod post;
pub mod value;

use std::cell::{Cell, RefCell};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{bail, Result};
use inkwash_gpu::{
    EdgeNeighbours, FusedKernel, GpuContext, GpuError, GpuRenderer, IntermediateFormat, PostPass, RenderOptions,
    Variant,
};
use proptest::strategy::BoxedStrategy;
use proptest::test_runner::{Config as PtConfig, RngAlgorithm, TestCaseError, TestError, TestRng, TestRunner};

use oracle::C3;

/// Every property, in pipeline order (`frame` last).
pub const PASSES: &[&str] = &[
    "geometry",
    "wobble",
    "edge",
    "pigment",
    "pigment-object",
    "paper",
    "fused",
    "frame",
];

/// Cases per pass under `cargo test` and `cargo xtask ci`.
pub const CI_CASES: u32 = 256;

/// The default seed (any run can be repeated with `--seed`).
pub const DEFAULT_SEED: u64 = 0x1a2b_3c4d;

/// The output size of the whole-frame comparison.
pub const FRAME_SIZE: (u32, u32) = (192, 144);

/// One device and its renderers, shared by every case of a run.
pub struct Gpu {
    ctx: GpuContext,
    shader_dir: Option<PathBuf>,
    renderers: Vec<((IntermediateFormat, Variant, FusedKernel, EdgeNeighbours), GpuRenderer)>,
}

impl Gpu {
    /// Renderers on `ctx`, with the WGSL read from `shader_dir` when given (mutation
    /// testing), else the embedded shaders.
    pub fn new(ctx: GpuContext, shader_dir: Option<PathBuf>) -> Gpu {
        Gpu {
            ctx,
            shader_dir,
            renderers: Vec::new(),
        }
    }

    /// The context.
    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// The intermediate formats the device can render to.
    pub fn formats(&self) -> Vec<IntermediateFormat> {
        IntermediateFormat::ALL
            .into_iter()
            .filter(|f| self.ctx.supports_format(*f))
            .collect()
    }

    /// The multipass renderer for `format` (fused passes with `kernel`), created on first use
    /// with the G-buffer on.
    pub fn renderer(&mut self, format: IntermediateFormat, kernel: FusedKernel) -> Result<&mut GpuRenderer, GpuError> {
        self.renderer_with(format, Variant::Multipass, kernel)
    }

    /// The renderer for `(format, variant, kernel)`, created on first use.
    pub fn renderer_with(
        &mut self,
        format: IntermediateFormat,
        variant: Variant,
        kernel: FusedKernel,
    ) -> Result<&mut GpuRenderer, GpuError> {
        self.renderer_full(format, variant, kernel, EdgeNeighbours::Eight)
    }

    /// The renderer for `(format, variant, kernel, edge measure)`, created on first use.
    pub fn renderer_full(
        &mut self,
        format: IntermediateFormat,
        variant: Variant,
        kernel: FusedKernel,
        edge: EdgeNeighbours,
    ) -> Result<&mut GpuRenderer, GpuError> {
        let key = (format, variant, kernel, edge);
        if let Some(i) = self.renderers.iter().position(|(k, _)| *k == key) {
            return Ok(&mut self.renderers[i].1);
        }
        let opts = RenderOptions {
            intermediate_format: format,
            variant,
            fused_kernel: kernel,
            edge_neighbours: edge,
            collect_passes: true,
            ..RenderOptions::default()
        };
        let r = match &self.shader_dir {
            Some(dir) => GpuRenderer::with_shader_dir(&self.ctx, opts, dir)?,
            None => GpuRenderer::new(&self.ctx, opts)?,
        };
        self.renderers.push((key, r));
        Ok(&mut self.renderers.last_mut().expect("just pushed").1)
    }
}

/// One failing texel, for the table.
#[derive(Clone, Debug)]
pub struct Texel {
    /// Position.
    pub x: u32,
    /// Position.
    pub y: u32,
    /// The input at this texel (the colour; for geometry, the GPU's normal).
    pub input: [f32; 3],
    /// The f32 CPU mirror.
    pub e32: [f32; 3],
    /// The f64 CPU mirror.
    pub e64: [f64; 3],
    /// The oracle's candidate boxes.
    pub cands: Vec<String>,
    /// The GPU's value.
    pub gpu: [f32; 3],
    /// The error against the f32 mirror, in the format's unit.
    pub err: String,
}

fn err_units(e: f32, g: f32, format: IntermediateFormat) -> (f64, &'static str) {
    let (e, g) = (f64::from(e), f64::from(g));
    let d = g - e;
    match format {
        IntermediateFormat::Rgba32Float => (d / value::ulp32(e.abs().max(f64::from(f32::MIN_POSITIVE))), "ULP"),
        IntermediateFormat::Rgba16Float => {
            let a = e.abs().max(2f64.powi(-14));
            (d / 2f64.powi(a.log2().floor() as i32 - 10), "f16 ULP")
        }
        IntermediateFormat::Rgba8Unorm => (d * 255.0, "LSB"),
    }
}

impl Texel {
    /// A row of the table.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        x: u32,
        y: u32,
        input: [f32; 3],
        e32: [f32; 3],
        e64: [f64; 3],
        cands: &[C3],
        gpu: [f32; 3],
        format: IntermediateFormat,
    ) -> Texel {
        let mut worst: Option<(f64, &str)> = None;
        let mut nan = false;
        for k in 0..3 {
            if e32[k].is_nan() != gpu[k].is_nan() {
                nan = true;
                continue;
            }
            if e32[k].is_nan() || (e32[k] == gpu[k]) {
                continue;
            }
            let (d, unit) = err_units(e32[k], gpu[k], format);
            if worst.is_none_or(|(w, _)| d.abs() > w.abs()) {
                worst = Some((d, unit));
            }
        }
        let err = match (worst, nan) {
            (_, true) => "NaN vs number".to_string(),
            (Some((d, unit)), _) => format!("{d:+.1} {unit}"),
            (None, _) => "0".to_string(),
        };
        Texel {
            x,
            y,
            input,
            e32,
            e64,
            cands: cands
                .iter()
                .map(|c| format!("({}, {}, {})", c[0], c[1], c[2]))
                .collect(),
            gpu,
            err,
        }
    }
}

/// What one case found wrong.
#[derive(Clone, Debug, Default)]
pub struct Mismatch {
    /// Texels the GPU got outside the acceptance.
    pub texels: Vec<Texel>,
    /// Texels where the oracle rejects the f32 mirror itself: a bug of the oracle.
    pub oracle: Vec<Texel>,
    /// Other findings (one line each).
    pub extra: Vec<String>,
    /// The case could not run.
    pub error: Option<String>,
    /// Texels compared.
    pub total: usize,
}

impl Mismatch {
    /// A case that could not run.
    pub fn error(msg: String) -> Mismatch {
        Mismatch {
            error: Some(msg),
            ..Mismatch::default()
        }
    }

    /// Nothing found.
    pub fn is_empty(&self) -> bool {
        self.texels.is_empty() && self.oracle.is_empty() && self.extra.is_empty() && self.error.is_none()
    }

    /// The table of failing texels (at most 12 rows each).
    pub fn render(&self) -> String {
        let total = self.total;
        let mut s = String::new();
        if let Some(e) = &self.error {
            let _ = writeln!(s, "error: {e}");
        }
        let fmt3 = |c: [f32; 3]| format!("[{:?}, {:?}, {:?}]", c[0], c[1], c[2]);
        let table = |s: &mut String, rows: &[Texel]| {
            let _ = writeln!(
                s,
                "  {:<10} {:<40} {:<40} {:<40} {}",
                "texel", "input", "expected (f32 mirror)", "actual (GPU)", "error"
            );
            for t in rows.iter().take(12) {
                let _ = writeln!(
                    s,
                    "  {:<10} {:<40} {:<40} {:<40} {}",
                    format!("({}, {})", t.x, t.y),
                    fmt3(t.input),
                    fmt3(t.e32),
                    fmt3(t.gpu),
                    t.err
                );
                let _ = writeln!(
                    s,
                    "  {:<10} f64 mirror [{:.9}, {:.9}, {:.9}]; accepted: {}",
                    "",
                    t.e64[0],
                    t.e64[1],
                    t.e64[2],
                    if t.cands.is_empty() {
                        "—".to_string()
                    } else {
                        t.cands.join(" or ")
                    }
                );
            }
            if rows.len() > 12 {
                let _ = writeln!(s, "  … and {} more", rows.len() - 12);
            }
        };
        if !self.texels.is_empty() {
            let _ = writeln!(
                s,
                "{} of {total} texels outside the acceptance (GPU vs CPU mirror, see xtask/src/prop/oracle.rs):",
                self.texels.len()
            );
            table(&mut s, &self.texels);
        }
        if !self.oracle.is_empty() {
            let _ = writeln!(
                s,
                "ORACLE BUG: at {} texels the oracle rejects the f32 CPU mirror itself (xtask/src/prop/oracle.rs is wrong, not the shader):",
                self.oracle.len()
            );
            table(&mut s, &self.oracle);
        }
        for e in &self.extra {
            let _ = writeln!(s, "{e}");
        }
        s
    }
}

/// How a run is set up.
#[derive(Clone, Debug)]
pub struct Config {
    /// Cases per pass.
    pub cases: u32,
    /// The seed; each pass derives its own from it and its name.
    pub seed: u64,
    /// The passes to run (names of [`PASSES`]).
    pub passes: Vec<String>,
    /// Read the WGSL from this directory instead of the embedded copies.
    pub shader_dir: Option<PathBuf>,
    /// Restrict to these intermediate formats (default: every format the device renders).
    pub formats: Option<Vec<IntermediateFormat>>,
    /// Shrink failures (off for mutation testing, where the first failure is enough).
    pub shrink: bool,
    /// The whole-frame check also renders the shared models.
    pub models: bool,
    /// Print one line per pass as it finishes.
    pub verbose: bool,
    /// `INKWASH_REQUIRE_GPU=1`: no adapter is a failure.
    pub require_gpu: bool,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            cases: CI_CASES,
            seed: DEFAULT_SEED,
            passes: PASSES.iter().map(|s| s.to_string()).collect(),
            shader_dir: None,
            formats: None,
            shrink: true,
            models: true,
            verbose: true,
            require_gpu: crate::gpu::required(),
        }
    }
}

/// How a pass ended.
#[derive(Clone, Debug)]
pub enum Status {
    /// Every case passed.
    Pass,
    /// A case failed: the full report (shrunk case, table, commands).
    Fail(String),
    /// No adapter (and not required).
    Skipped(String),
    /// It could not run.
    Error(String),
}

/// One pass's result.
#[derive(Clone, Debug)]
pub struct PassResult {
    /// The pass.
    pub pass: String,
    /// Cases that passed.
    pub cases: u32,
    /// Texels compared over those cases.
    pub texels: u64,
    /// The outcome.
    pub status: Status,
    /// Wall time.
    pub elapsed: Duration,
    /// For a failure: the replay token of the minimal case.
    pub token: Option<String>,
}

impl PassResult {
    /// `prop edge: 256 cases passed (…)`.
    pub fn line(&self) -> String {
        let t = self.elapsed.as_secs_f64();
        match &self.status {
            Status::Pass => format!(
                "prop {}: {} cases passed ({} texels compared) in {t:.1} s",
                self.pass, self.cases, self.texels
            ),
            Status::Fail(_) => format!(
                "prop {}: FAILED after {} passing cases ({t:.1} s)",
                self.pass, self.cases
            ),
            Status::Skipped(r) => format!("prop {}: SKIPPED ({r})", self.pass),
            Status::Error(e) => format!("prop {}: ERROR {e}", self.pass),
        }
    }
}

/// Every pass's result.
pub struct Summary {
    /// In order.
    pub results: Vec<PassResult>,
    /// The adapter.
    pub adapter: String,
    /// Wall time.
    pub elapsed: Duration,
}

impl Summary {
    /// Passes that passed.
    pub fn passed(&self) -> usize {
        self.results.iter().filter(|r| matches!(r.status, Status::Pass)).count()
    }
    /// Passes that failed or could not run.
    pub fn failed(&self) -> usize {
        self.results
            .iter()
            .filter(|r| matches!(r.status, Status::Fail(_) | Status::Error(_)))
            .count()
    }
    /// Passes skipped.
    pub fn skipped(&self) -> usize {
        self.results
            .iter()
            .filter(|r| matches!(r.status, Status::Skipped(_)))
            .count()
    }
}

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

/// Runs the property of one pass with `cases` cases.
#[allow(clippy::too_many_arguments)]
fn run_prop<T: std::fmt::Debug + Clone>(
    name: &str,
    cfg: &Config,
    gpu: &RefCell<Gpu>,
    strategy: BoxedStrategy<T>,
    check: fn(&mut Gpu, &T) -> Result<usize, Mismatch>,
    encode: fn(&T) -> String,
    reduce: fn(&T) -> Vec<T>,
) -> PassResult {
    let start = Instant::now();
    let mut runner = TestRunner::new_with_rng(pt_config(cfg.cases, cfg.shrink), rng_for(cfg.seed, name));
    let passed = Cell::new(0u32);
    let texels = Cell::new(0u64);
    let result = runner.run(&strategy, |case| {
        let r = check(&mut gpu.borrow_mut(), &case);
        match r {
            Ok(n) => {
                passed.set(passed.get() + 1);
                texels.set(texels.get() + n as u64);
                Ok(())
            }
            Err(mm) => Err(TestCaseError::fail(mm.render())),
        }
    });
    let elapsed = start.elapsed();
    // Counted once per successful case, including re-runs during shrinking; the run passes
    // exactly `cases` on success.
    let cases = if result.is_ok() { cfg.cases } else { passed.get() };
    match result {
        Ok(()) => PassResult {
            pass: name.to_string(),
            cases,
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
                texels: texels.get(),
                status: Status::Fail(s),
                elapsed,
                token: Some(token),
            }
        }
        Err(TestError::Abort(r)) => PassResult {
            pass: name.to_string(),
            cases,
            texels: texels.get(),
            status: Status::Error(format!("proptest aborted: {r}")),
            elapsed,
            token: None,
        },
    }
}

fn formats(cfg: &Config, gpu: &Gpu) -> Vec<IntermediateFormat> {
    let have = gpu.formats();
    match &cfg.formats {
        Some(f) => f.iter().copied().filter(|x| have.contains(x)).collect(),
        None => have,
    }
}

fn post_pass(name: &str) -> Option<PostPass> {
    PostPass::ALL.into_iter().find(|p| p.name() == name)
}

fn run_frame(cfg: &Config, gpu: &RefCell<Gpu>) -> PassResult {
    let start = Instant::now();
    let mut lines = String::new();
    let mut failures = String::new();
    let mut n = 0;
    for (name, spec) in frame::scenes(cfg.models) {
        match frame::check_scene(&mut gpu.borrow_mut(), &name, &spec, FRAME_SIZE) {
            Ok(results) => {
                for r in results {
                    n += 1;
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
        Status::Fail(format!(
            "prop frame: FAILED (bounds: flip mean ≤ {}, p99 ≤ {}, > 2 LSB ≤ {}%, > 31 LSB ≤ {}%)\n{lines}{failures}",
            frame::FLIP_MEAN_MAX,
            frame::FLIP_P99_MAX,
            100.0 * frame::OVER_2_LSB_MAX,
            100.0 * frame::OVER_32_LSB_MAX
        ))
    };
    PassResult {
        pass: "frame".to_string(),
        cases: n,
        texels: u64::from(n) * u64::from(FRAME_SIZE.0 * FRAME_SIZE.1),
        status,
        elapsed: start.elapsed(),
        token: None,
    }
}

/// Runs the configured passes on an existing device (what `cargo xtask mutate` calls once
/// per mutant, with `shader_dir` set).
pub fn run_on(cfg: &Config, gpu: Gpu) -> Vec<PassResult> {
    let gpu = RefCell::new(gpu);
    let fmts = formats(cfg, &gpu.borrow());
    let mut results = Vec::new();
    for name in &cfg.passes {
        let r = match name.as_str() {
            "geometry" => run_prop(
                name,
                cfg,
                &gpu,
                geometry::strategy(fmts.clone()),
                geometry::check,
                geometry::GeoCase::encode,
                geometry::GeoCase::reductions,
            ),
            "frame" => run_frame(cfg, &gpu),
            "pigment-object" => run_prop(
                name,
                cfg,
                &gpu,
                object::strategy(fmts.clone()),
                object::check,
                object::ObjectCase::encode,
                object::ObjectCase::reductions,
            ),
            other => match post_pass(other) {
                Some(p) => run_prop(
                    name,
                    cfg,
                    &gpu,
                    post::strategy(p, fmts.clone()),
                    post::check,
                    post::PostCase::encode,
                    post::PostCase::reductions,
                ),
                None => PassResult {
                    pass: other.to_string(),
                    cases: 0,
                    texels: 0,
                    status: Status::Error(format!(
                        "unknown pass {other:?} (expected one of {})",
                        PASSES.join(", ")
                    )),
                    elapsed: Duration::ZERO,
                    token: None,
                },
            },
        };
        if cfg.verbose {
            eprintln!("{}", r.line());
            if let Status::Fail(report) = &r.status {
                eprintln!("{report}");
            }
        }
        let failed = matches!(r.status, Status::Fail(_) | Status::Error(_));
        results.push(r);
        if failed && !cfg.shrink {
            break; // mutation testing: one failure kills the mutant
        }
    }
    results
}

/// The device, or why there is none (a failure when `require_gpu`).
pub fn context(require_gpu: bool) -> Result<Option<GpuContext>> {
    match GpuContext::new() {
        Ok(ctx) => Ok(Some(ctx)),
        Err(GpuError::NoAdapter { reason }) => {
            if require_gpu {
                bail!(
                    "{}=1 but there is no GPU adapter: {reason}",
                    crate::gpu::REQUIRE_GPU_ENV
                );
            }
            crate::gpu::skip_notice("cargo xtask prop (GPU vs CPU mirror properties)", &reason);
            Ok(None)
        }
        Err(e) => Err(anyhow::Error::new(e).context("creating the GPU context")),
    }
}

/// Runs the configured passes.
pub fn run(cfg: &Config) -> Result<Summary> {
    let start = Instant::now();
    let Some(ctx) = context(cfg.require_gpu)? else {
        return Ok(Summary {
            results: cfg
                .passes
                .iter()
                .map(|p| PassResult {
                    pass: p.clone(),
                    cases: 0,
                    texels: 0,
                    status: Status::Skipped("no GPU adapter".to_string()),
                    elapsed: Duration::ZERO,
                    token: None,
                })
                .collect(),
            adapter: "none".to_string(),
            elapsed: start.elapsed(),
        });
    };
    let adapter = ctx.adapter_report().to_string();
    if cfg.verbose {
        eprintln!(
            "prop: {} cases per pass, seed {}, on {adapter}{}",
            cfg.cases,
            cfg.seed,
            cfg.shader_dir
                .as_ref()
                .map(|d| format!(", shaders from {}", d.display()))
                .unwrap_or_default()
        );
    }
    let results = run_on(cfg, Gpu::new(ctx, cfg.shader_dir.clone()));
    Ok(Summary {
        results,
        adapter,
        elapsed: start.elapsed(),
    })
}

/// Reruns exactly the case of a replay token (or `@FILE` holding one).
pub fn replay(token: &str, shader_dir: Option<PathBuf>, require_gpu: bool) -> Result<PassResult> {
    let token = match token.strip_prefix('@') {
        Some(path) => std::fs::read_to_string(path)?,
        None => token.to_string(),
    };
    let (pass, mut dec) = codec::Dec::parse(&token)?;
    let Some(ctx) = context(require_gpu)? else {
        bail!("no GPU adapter to replay on");
    };
    let mut gpu = Gpu::new(ctx, shader_dir);
    let start = Instant::now();
    let (debug, result) = if pass == "geometry" {
        let case = geometry::GeoCase::decode(&mut dec)?;
        (format!("{case:?}"), geometry::check(&mut gpu, &case))
    } else if pass == "pigment-object" {
        let case = object::ObjectCase::decode(&mut dec)?;
        (format!("{case:?}"), object::check(&mut gpu, &case))
    } else if let Some(p) = post_pass(&pass) {
        let case = post::PostCase::decode(p, &mut dec)?;
        (format!("{case:?}"), post::check(&mut gpu, &case))
    } else {
        bail!("replay token for unknown pass {pass:?}");
    };
    let mut s = format!("replayed case:\n");
    for line in debug.lines() {
        let _ = writeln!(s, "  {line}");
    }
    let (status, texels) = match result {
        Ok(n) => (Status::Pass, n as u64),
        Err(mm) => {
            s += &mm.render();
            (Status::Fail(s.clone()), 0)
        }
    };
    if matches!(status, Status::Pass) {
        eprint!("{s}");
    }
    Ok(PassResult {
        pass,
        cases: u32::from(matches!(status, Status::Pass)),
        texels,
        status,
        elapsed: start.elapsed(),
        token: Some(token),
    })
}
