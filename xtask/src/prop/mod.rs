//! `cargo xtask prop [--cases N] [--seed S] [--pass NAME] [--replay TOKEN]`: differential
//! property tests, GPU against the pure-Rust mirror, pass by pass.
//!
//! | pass | what one case is | compared with |
//! |---|---|---|
//! | `geometry` | a random triangle soup (NDC) or a sphere/torus under an orbited camera, random shading parameters, in half the cases one or two random paint textures, rendered with the G-buffer | `geometry::shade` re-run on the GPU's own normal and position of each covered pixel, its paint texture re-sampled at the GPU's own uv |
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
//!
//! A failing case's texels and their table are [`mismatch`]'s; one property under proptest
//! (seeded per pass, shrunk, with the replay command) and the whole-frame check are run by
//! the private `runner`; the geometry pass's shading oracle is [`shade`].

pub mod codec;
pub mod frame;
pub mod gen;
pub mod geometry;
pub mod helpers;
pub mod mismatch;
pub mod object;
pub mod oracle;
pub mod post;
mod runner;
pub mod shade;
pub mod value;

use std::cell::RefCell;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{bail, Result};
use inkwash_gpu::{
    EdgeNeighbours, FusedKernel, GpuContext, GpuError, GpuRenderer, IntermediateFormat, PostPass, RenderOptions,
    Variant,
};

pub use mismatch::{Mismatch, Texel};
use runner::{run_frame, run_prop};

/// Every property, in pipeline order (`frame` last): one per pass of
/// `inkwash_math::registry::PASSES` under its name (a post pass through its registered CPU
/// step, see [`post`]), `pigment-object` after `pigment`, then `fused` and `frame`.
pub static PASSES: std::sync::LazyLock<Vec<&'static str>> = std::sync::LazyLock::new(|| {
    // The helpers first: cheapest, and what a mutant of common.wgsl most often breaks.
    let mut v = vec!["helpers"];
    for pass in inkwash_math::registry::PASSES {
        v.push(pass.name);
        if pass.name == "pigment" {
            v.push("pigment-object");
        }
    }
    v.extend(["fused", "frame"]);
    v
});

/// Cases per pass under `cargo test` and `cargo xtask ci`.
pub const CI_CASES: u32 = 256;

/// The default seed (any run can be repeated with `--seed`).
pub const DEFAULT_SEED: u64 = 0x1a2b_3c4d;

/// The seed `cargo test` runs prop with: a hash of the source tree (the path and content of
/// every `.rs`, `.wgsl` and `.toml` file under `crates/`, `shaders/`, `src/` and `xtask/`,
/// in path order), so every change to the code explores new cases, while a clean clone of
/// one commit draws exactly the cases its author's run drew. Printed with each run, and in
/// every failure's `--seed`.
pub fn tree_seed() -> u64 {
    fn walk(dir: &std::path::Path, out: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else { return };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs" || x == "wgsl" || x == "toml") {
                out.push(p);
            }
        }
    }
    let root = crate::paths::root();
    let mut files = Vec::new();
    for d in ["crates", "shaders", "src", "xtask"] {
        walk(&root.join(d), &mut files);
    }
    files.sort();
    let mut bytes = Vec::new();
    for f in files {
        let rel = f.strip_prefix(&root).unwrap_or(&f);
        bytes.extend_from_slice(rel.to_string_lossy().as_bytes());
        bytes.push(0);
        bytes.extend_from_slice(&std::fs::read(&f).unwrap_or_default());
        bytes.push(0);
    }
    // Kept below 2^53 so that it prints and parses as any integer does.
    inkwash_math::texture::fnv1a64(&bytes) >> 11
}

/// The output size of the whole-frame comparison.
pub const FRAME_SIZE: (u32, u32) = (192, 144);

/// What tells a run's renderers apart: format, variant, fused kernel, edge measure, whether
/// the G-buffer is collected, whether the depth copy is split.
type RendererKey = (IntermediateFormat, Variant, FusedKernel, EdgeNeighbours, bool, bool);

/// One device and its renderers, shared by every case of a run.
pub struct Gpu {
    ctx: GpuContext,
    shader_dir: Option<PathBuf>,
    renderers: Vec<(RendererKey, GpuRenderer)>,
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

    /// Where the WGSL is read from (`None`: the embedded shaders).
    pub fn shader_dir(&self) -> Option<&std::path::Path> {
        self.shader_dir.as_deref()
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
        self.renderer_key((format, variant, kernel, edge, true, false))
    }

    /// The multipass renderer for `format` that collects the passes but not the G-buffer
    /// ([`RenderOptions::collect_gbuffer`] off): its geometry pass draws with the default
    /// frame's entries (`fs_color`, `fs_object`). Created on first use.
    pub fn renderer_colour_only(&mut self, format: IntermediateFormat) -> Result<&mut GpuRenderer, GpuError> {
        self.renderer_key((
            format,
            Variant::Multipass,
            FusedKernel::default(),
            EdgeNeighbours::Eight,
            false,
            false,
        ))
    }

    /// The multipass renderer for `format` with the G-buffer and the depth copy split over
    /// two half floats ([`RenderOptions::split_depth`]: the GL path, on any device). Created
    /// on first use.
    pub fn renderer_split_depth(&mut self, format: IntermediateFormat) -> Result<&mut GpuRenderer, GpuError> {
        self.renderer_key((
            format,
            Variant::Multipass,
            FusedKernel::default(),
            EdgeNeighbours::Eight,
            true,
            true,
        ))
    }

    fn renderer_key(&mut self, key: RendererKey) -> Result<&mut GpuRenderer, GpuError> {
        let (format, variant, kernel, edge, collect_gbuffer, split_depth) = key;
        if let Some(i) = self.renderers.iter().position(|(k, _)| *k == key) {
            return Ok(&mut self.renderers[i].1);
        }
        let opts = RenderOptions {
            intermediate_format: format,
            variant,
            fused_kernel: kernel,
            edge_neighbours: edge,
            collect_passes: true,
            collect_gbuffer,
            split_depth,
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
    /// The oracle self-test on the CPU alone ([`run_oracle`]) instead of the GPU checks.
    pub oracle_only: bool,
    /// `--deep`: [`DEEP_CASES`] cases per pass *per intermediate format* (per kernel and
    /// format for the fused pass), each kind its own run, instead of `cases` over all.
    pub deep: bool,
    /// Restrict the fused pass to these kernels (default: all three).
    pub kernels: Option<Vec<FusedKernel>>,
}

/// Cases per pass and kind (format, and kernel for fused) of `--deep`.
pub const DEEP_CASES: u32 = 10_000;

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
            oracle_only: false,
            deep: false,
            kernels: None,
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
    /// Of those, how many per kind of case (intermediate format, and kernel for the fused
    /// pass), in name order.
    pub by_kind: Vec<(String, u32)>,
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
    /// A pass that could not run: `msg`.
    fn error(pass: &str, msg: String) -> PassResult {
        PassResult {
            pass: pass.to_string(),
            cases: 0,
            by_kind: Vec::new(),
            texels: 0,
            status: Status::Error(msg),
            elapsed: Duration::ZERO,
            token: None,
        }
    }

    /// With `verbose`, prints its line and, for a failure, its report (as each pass ends).
    fn print_if(&self, verbose: bool) {
        if verbose {
            eprintln!("{}", self.line());
            if let Status::Fail(report) = &self.status {
                eprintln!("{report}");
            }
        }
    }

    /// `prop edge: 256 cases passed (…)`.
    pub fn line(&self) -> String {
        let t = self.elapsed.as_secs_f64();
        match &self.status {
            Status::Pass => format!(
                "prop {}: {} cases passed ({} texels compared{}) in {t:.1} s",
                self.pass,
                self.cases,
                self.texels,
                self.by_kind
                    .iter()
                    .map(|(k, n)| format!("; {k} {n}"))
                    .collect::<String>()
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

fn formats(cfg: &Config, gpu: &Gpu) -> Vec<IntermediateFormat> {
    let have = gpu.formats();
    match &cfg.formats {
        Some(f) => f.iter().copied().filter(|x| have.contains(x)).collect(),
        None => have,
    }
}

fn post_pass(name: &str) -> Option<PostPass> {
    PostPass::all().into_iter().find(|p| p.name() == name)
}

/// Runs the configured passes on an existing device (what `cargo xtask mutate` calls once
/// per mutant, with `shader_dir` set).
pub fn run_on(cfg: &Config, gpu: Gpu) -> Vec<PassResult> {
    let gpu = RefCell::new(gpu);
    let fmts = formats(cfg, &gpu.borrow());
    let mut results = Vec::new();
    for name in &cfg.passes {
        if cfg.deep && name != "frame" && name != "helpers" {
            // One run per kind, each at DEEP_CASES: the format, and for fused the kernel too.
            let kernels = match (name.as_str(), &cfg.kernels) {
                ("fused", Some(k)) => k.clone(),
                ("fused", None) => FusedKernel::ALL.to_vec(),
                _ => vec![FusedKernel::default()],
            };
            for f in &fmts {
                for k in &kernels {
                    let kind = Config {
                        cases: DEEP_CASES,
                        passes: vec![name.clone()],
                        formats: Some(vec![*f]),
                        kernels: Some(vec![*k]),
                        deep: false,
                        ..cfg.clone()
                    };
                    let mut r = run_on_shared(&kind, &gpu, &[*f]);
                    for x in &mut r {
                        x.pass = if name == "fused" {
                            format!("{name} {}/{}", k.name(), f.name())
                        } else {
                            format!("{name} {}", f.name())
                        };
                    }
                    let failed = r.iter().any(|x| matches!(x.status, Status::Fail(_) | Status::Error(_)));
                    results.extend(r);
                    if failed && !cfg.shrink {
                        return results;
                    }
                }
            }
            continue;
        }
        results.extend(run_on_shared(
            &Config {
                passes: vec![name.clone()],
                ..cfg.clone()
            },
            &gpu,
            &fmts,
        ));
        if !cfg.shrink
            && results
                .iter()
                .any(|x| matches!(x.status, Status::Fail(_) | Status::Error(_)))
        {
            break; // mutation testing: one failure kills the mutant
        }
    }
    results
}

/// [`run_on`]'s loop over `cfg.passes` on a shared device, with the formats `fmts`.
fn run_on_shared(cfg: &Config, gpu: &RefCell<Gpu>, fmts: &[IntermediateFormat]) -> Vec<PassResult> {
    let fmts = fmts.to_vec();
    let kernels = cfg.kernels.clone().unwrap_or_else(|| FusedKernel::ALL.to_vec());
    let mut results = Vec::new();
    for name in &cfg.passes {
        let r = match name.as_str() {
            "geometry" => run_prop(
                name,
                cfg,
                gpu,
                geometry::strategy(fmts.clone()),
                geometry::check,
                geometry::GeoCase::encode,
                geometry::GeoCase::reductions,
                |c| c.format.name().to_string(),
            ),
            "frame" => run_frame(cfg, gpu),
            "helpers" => helpers::run(&gpu.borrow(), cfg.seed),
            "pigment-object" => run_prop(
                name,
                cfg,
                gpu,
                object::strategy(fmts.clone()),
                object::check,
                object::ObjectCase::encode,
                object::ObjectCase::reductions,
                |c| c.format.name().to_string(),
            ),
            other => match post_pass(other) {
                Some(p) => run_prop(
                    name,
                    cfg,
                    gpu,
                    post::strategy_with(p, fmts.clone(), kernels.clone()),
                    post::check,
                    post::PostCase::encode,
                    post::PostCase::reductions,
                    post::PostCase::kind,
                ),
                None => PassResult::error(
                    other,
                    format!("unknown pass {other:?} (expected one of {})", PASSES.join(", ")),
                ),
            },
        };
        r.print_if(cfg.verbose);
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

/// The passes that have an oracle self-test ([`run_oracle`]): every post pass of the
/// registry, the fused chain (whose oracle is `oracle::expected`) and the object-space
/// pigment pass (its hull). Not geometry, whose oracle is judged on the GPU's own normals.
pub fn oracle_passes() -> Vec<String> {
    let mut v: Vec<String> = PostPass::all().into_iter().map(|p| p.name().to_string()).collect();
    v.push("pigment-object".to_string());
    v
}

/// The oracle self-test of one pass ([`run_oracle`]).
fn oracle_pass(name: &str, cfg: &Config) -> PassResult {
    let cpu = RefCell::new(());
    match post_pass(name) {
        Some(p) => run_prop(
            name,
            cfg,
            &cpu,
            post::strategy(p, IntermediateFormat::ALL.to_vec()),
            post::oracle_check,
            post::PostCase::encode,
            post::PostCase::reductions,
            post::PostCase::kind,
        ),
        None if name == "pigment-object" => run_prop(
            name,
            cfg,
            &cpu,
            object::strategy(IntermediateFormat::ALL.to_vec()),
            object::oracle_check,
            object::ObjectCase::encode,
            object::ObjectCase::reductions,
            |c| c.format.name().to_string(),
        ),
        None => PassResult::error(
            name,
            format!(
                "no oracle self-test for {name:?} (one of {})",
                oracle_passes().join(", ")
            ),
        ),
    }
}

/// The oracle self-test, on the CPU alone: each configured post pass's cases, from the
/// same generators and seeds as [`run`], judged by the oracle only. The oracle must admit
/// the f32 and the f64 mirror at every texel (an oracle that rejects either is wrong).
/// Cases of every intermediate format, as the GPU run draws them. The passes run on one
/// thread per core (each pass's cases in order, on its own seed, so the result does not
/// depend on the thread count); the results are in the configured order.
pub fn run_oracle(cfg: &Config) -> Summary {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let start = Instant::now();
    let next = AtomicUsize::new(0);
    let done = std::sync::Mutex::new(Vec::new());
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(cfg.passes.len().max(1));
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| {
                while let Some(name) = cfg.passes.get(next.fetch_add(1, Ordering::Relaxed)) {
                    let r = oracle_pass(name, cfg);
                    r.print_if(cfg.verbose);
                    done.lock().expect("results").push(r);
                }
            });
        }
    });
    let mut results = done.into_inner().expect("results");
    results.sort_by_key(|r| cfg.passes.iter().position(|p| *p == r.pass));
    Summary {
        results,
        adapter: "the CPU (oracle self-test)".to_string(),
        elapsed: start.elapsed(),
    }
}

/// Runs the configured passes (the oracle self-test, [`run_oracle`], with
/// [`Config::oracle_only`]).
pub fn run(cfg: &Config) -> Result<Summary> {
    if cfg.oracle_only {
        return Ok(run_oracle(cfg));
    }
    let start = Instant::now();
    let Some(ctx) = context(cfg.require_gpu)? else {
        return Ok(Summary {
            results: cfg
                .passes
                .iter()
                .map(|p| PassResult {
                    pass: p.clone(),
                    cases: 0,
                    by_kind: Vec::new(),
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
        let cases = if cfg.deep {
            format!("{DEEP_CASES} cases per pass per format (per kernel and format for fused)")
        } else {
            format!("{} cases per pass", cfg.cases)
        };
        eprintln!(
            "prop: {cases}, seed {}, on {adapter}{}",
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
    let mut s = "replayed case:\n".to_string();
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
        by_kind: Vec::new(),
        texels,
        status,
        elapsed: start.elapsed(),
        token: Some(token),
    })
}

#[cfg(test)]
mod registry_tests {
    #[test]
    fn every_registered_pass_has_a_property() {
        for pass in inkwash_math::registry::PASSES {
            assert!(
                super::PASSES.contains(&pass.name),
                "prop has no property for pass {}",
                pass.name
            );
        }
    }
}
