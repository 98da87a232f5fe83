//! `cargo xtask golden [--bless] [--filter NAME]`: render every case in `goldens/` on the
//! current adapter and compare it with its golden PNG.
//!
//! - A case is `goldens/<name>.toml` (see [`case`]) with its golden `goldens/<name>.png`.
//! - Each is compared with FLIP mean and 99th percentile plus max and mean absolute error
//!   ([`compare`]) against its tolerance: on a measured device (`goldens/devices/`, see
//!   [`devices`]; lavapipe, exact) that device's, otherwise the case's own `[tolerance]`.
//! - A failing case writes `<out>/<name>-actual.png` and `<name>-diff.png` (the FLIP error
//!   map, magma); every run writes `<out>/report.html` ([`report`]), where `<out>` is
//!   `target/golden/`.
//! - `--bless` rewrites the goldens that fail or are missing, and with `--filter` every
//!   golden the filter names. Nothing else writes to `goldens/`.
//! - GPU cases follow the rule of [`crate::gpu`]: skipped loudly without an adapter, a
//!   failure with `INKWASH_REQUIRE_GPU=1`.

pub mod case;
pub mod compare;
pub mod devices;
pub mod inputs;
pub mod report;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use image::RgbImage;
use inkwash_engine::pipeline::{Engine, EngineOptions, Rendered, Scene};
use inkwash_math::texture::ProceduralTextures;

use case::{Case, CaseBackend, Command, Tolerance};
use compare::Metrics;

/// What to run and where.
#[derive(Clone, Debug)]
pub struct Options {
    /// The directory of cases and goldens (`<root>/goldens`).
    pub goldens: PathBuf,
    /// Where actual and diff images and the report go (`<target>/golden`).
    pub out: PathBuf,
    /// Rewrite failing and missing goldens (and, with `filter`, every selected one).
    pub bless: bool,
    /// Run only cases whose name contains this.
    pub filter: Option<String>,
    /// Treat a missing GPU as a failure (`INKWASH_REQUIRE_GPU=1`).
    pub require_gpu: bool,
    /// Print one line per case to stderr.
    pub verbose: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            goldens: crate::paths::root().join("goldens"),
            out: crate::paths::target_dir().join("golden"),
            bless: false,
            filter: None,
            require_gpu: crate::gpu::required(),
            verbose: true,
        }
    }
}

/// How a case ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    /// Within every tolerance.
    Pass,
    /// Over a tolerance, a size mismatch, or no golden: the reasons.
    Fail(Vec<String>),
    /// The case could not run (bad scene, render error): the error.
    Error(String),
    /// A GPU case on a machine with no GPU (and `INKWASH_REQUIRE_GPU` unset): why.
    Skipped(String),
    /// `--bless` wrote the golden; the status it had before.
    Blessed(Box<Status>),
}

impl Status {
    /// `PASS`, `FAIL`, `ERROR`, `SKIPPED`, `BLESSED`.
    pub fn label(&self) -> &'static str {
        match self {
            Status::Pass => "PASS",
            Status::Fail(_) => "FAIL",
            Status::Error(_) => "ERROR",
            Status::Skipped(_) => "SKIPPED",
            Status::Blessed(_) => "BLESSED",
        }
    }
    /// True for a failure or an error (what fails the run).
    pub fn is_failure(&self) -> bool {
        matches!(self, Status::Fail(_) | Status::Error(_))
    }
}

/// One case's outcome, with its images for the report.
pub struct CaseResult {
    /// The case.
    pub case: Case,
    /// How it ended.
    pub status: Status,
    /// The metrics against the golden, when both images exist and have the same size.
    pub metrics: Option<Metrics>,
    /// The golden as it was before this run (None if missing).
    pub expected: Option<RgbImage>,
    /// What this run rendered.
    pub actual: Option<RgbImage>,
    /// The FLIP error map, magma-coloured.
    pub diff: Option<RgbImage>,
    /// Where any channel differs ([`compare::abs_diff_map`]).
    pub abs_diff: Option<RgbImage>,
    /// The backend that ran, as the pipeline reports it.
    pub ran_on: Option<&'static str>,
    /// The bound the case was held to here: the measured device's for a GPU case on a device
    /// in `goldens/devices/`, otherwise the case's own `[tolerance]`.
    pub tolerance: Tolerance,
    /// Where that bound is written: `devices/<name>.toml` or `case`.
    pub tolerance_from: String,
    /// Render time (not counting the comparison).
    pub render_time: Duration,
}

/// The outcome of a run.
pub struct Summary {
    /// Every selected case, in name order.
    pub results: Vec<CaseResult>,
    /// Wall time of the whole run.
    pub elapsed: Duration,
    /// The report written.
    pub report: PathBuf,
    /// Whether this was a `--bless` run.
    pub bless: bool,
    /// The GPU adapter the GPU cases ran on, or why there was none (when any GPU case ran).
    pub adapter: Option<String>,
    /// The measured device (`goldens/devices/<name>.toml`) that adapter is, if any: its GPU
    /// cases were held to that file's bounds.
    pub device: Option<String>,
}

impl Summary {
    fn count(&self, f: impl Fn(&Status) -> bool) -> usize {
        self.results.iter().filter(|r| f(&r.status)).count()
    }
    /// Cases within tolerance.
    pub fn passed(&self) -> usize {
        self.count(|s| *s == Status::Pass)
    }
    /// Cases that failed or could not run.
    pub fn failed(&self) -> usize {
        self.count(Status::is_failure)
    }
    /// GPU cases skipped for want of a GPU.
    pub fn skipped(&self) -> usize {
        self.count(|s| matches!(s, Status::Skipped(_)))
    }
    /// Goldens written by `--bless`.
    pub fn blessed(&self) -> usize {
        self.count(|s| matches!(s, Status::Blessed(_)))
    }
    /// True when some case rendered but differs from (or lacks) its golden: what `--bless`
    /// would rewrite.
    pub fn blessable(&self) -> bool {
        self.results.iter().any(|r| matches!(r.status, Status::Fail(_)))
    }
    /// True when nothing failed.
    pub fn ok(&self) -> bool {
        self.failed() == 0
    }
    /// `14 passed, 0 failed` (then `, N skipped`, `, N blessed` where non-zero) and the time.
    pub fn line(&self) -> String {
        let mut s = format!("{} passed, {} failed", self.passed(), self.failed());
        if self.skipped() > 0 {
            s += &format!(", {} skipped", self.skipped());
        }
        if self.blessed() > 0 {
            s += &format!(", {} blessed", self.blessed());
        }
        s + &format!(" ({:.1} s)", self.elapsed.as_secs_f64())
    }
}

/// Runs the selected cases, blesses if asked, and writes the report.
///
/// Returns an error only when the cases cannot be read or the report cannot be written; a
/// failing case is in the [`Summary`].
pub fn run(opts: &Options) -> Result<Summary> {
    run_with(opts, Engines::default(), &|_| true)
}

/// [`run`] with the given engines and only the cases `keep` selects (`cargo xtask mutate`
/// renders the GPU cases with [`Engines::with_shader_dir`]).
pub fn run_with(opts: &Options, mut engines: Engines, keep: &dyn Fn(&Case) -> bool) -> Result<Summary> {
    let start = Instant::now();
    let cases = case::load_all(&opts.goldens)?;
    let names: Vec<&str> = cases.iter().map(|c| c.name.as_str()).collect();
    let devices = devices::load_all(&opts.goldens, &names)?;
    let selected: Vec<Case> = match &opts.filter {
        Some(f) => cases.into_iter().filter(|c| c.name.contains(f.as_str())).collect(),
        None => cases,
    };
    let selected: Vec<Case> = selected.into_iter().filter(|c| keep(c)).collect();
    if selected.is_empty() {
        match &opts.filter {
            Some(f) => bail!(
                "no golden case matches --filter {f:?} in {}",
                crate::paths::display(&opts.goldens)
            ),
            None => bail!("no golden cases (*.toml) in {}", crate::paths::display(&opts.goldens)),
        }
    }
    std::fs::create_dir_all(&opts.out).with_context(|| format!("cannot create {}", opts.out.display()))?;
    if opts.bless {
        for path in write_inputs(&opts.goldens, false)? {
            eprintln!("golden: wrote missing input {}", crate::paths::display(&path));
        }
    }
    let mut results = Vec::new();
    for case in selected {
        let result = run_case(case, opts, &devices, &mut engines);
        if opts.verbose {
            eprintln!("{}", result_line(&result));
        }
        results.push(result);
    }
    let report = opts.out.join("report.html");
    let adapter = engines.adapter();
    let device = engines
        .adapter_report()
        .and_then(|a| devices::find(&devices, &a))
        .map(|d| d.name.clone());
    let summary = Summary {
        results,
        elapsed: start.elapsed(),
        report: report.clone(),
        bless: opts.bless,
        adapter,
        device,
    };
    let html = report::html(&summary, opts);
    std::fs::write(&report, html).with_context(|| format!("cannot write {}", report.display()))?;
    Ok(summary)
}

/// `PASS  teapot-ink  flip_mean 0.00000 …` for the console.
pub fn result_line(r: &CaseResult) -> String {
    let mut line = format!("golden {:<8} {}", r.status.label(), r.case.name);
    if let Some(m) = &r.metrics {
        line += &format!(
            "  flip_mean {:.5} flip_p99 {:.5} max_abs {:.0} mean_abs {:.3}",
            m.flip_mean, m.flip_p99, m.max_abs, m.mean_abs
        );
    }
    line += &format!(
        "  [{} {:.2} s; bounds: {}]",
        r.ran_on.unwrap_or(r.case.backend.name()),
        r.render_time.as_secs_f64(),
        r.tolerance_from
    );
    let reasons = match &r.status {
        Status::Fail(v) => v.clone(),
        Status::Error(e) => vec![e.clone()],
        Status::Skipped(_) => vec!["no GPU adapter (see the notice above)".to_string()],
        Status::Blessed(prev) => match prev.as_ref() {
            Status::Fail(v) => v.iter().map(|r| format!("was FAIL: {r}")).collect(),
            other => vec![format!("was {} (named by --filter)", other.label())],
        },
        Status::Pass => vec![],
    };
    for reason in reasons {
        line += &format!("\n    {reason}");
    }
    line
}

/// One engine per backend, created on first use and reused by every case (as a batch of
/// renders would), so the GPU device and pipelines are made once per run. A GPU case renders
/// twice: on the command line's default chain ([`inkwash_engine::pipeline::default_variant`],
/// the fused kernel) and on the multipass chain, one shader per pass, which `--dump-passes`
/// and the viewer run. Both are held to the same golden and bound.
#[derive(Default)]
pub struct Engines {
    cpu: Option<Engine>,
    /// The GPU engine, or the error creating it (kept, so each GPU case reports it).
    gpu: Option<std::result::Result<Engine, anyhow::Error>>,
    /// The multipass GPU engine, on the GPU engine's device, created on first use.
    multipass: Option<Engine>,
    /// Where both GPU renderers read their WGSL at run time (`cargo xtask mutate`).
    shader_dir: Option<PathBuf>,
}

impl Engines {
    /// Engines whose GPU renderers read their WGSL from `dir` at run time
    /// (`GpuRenderer::with_shader_dir`); the CPU engine is the usual one.
    pub fn with_shader_dir(dir: &Path) -> Engines {
        Engines {
            shader_dir: Some(dir.to_path_buf()),
            ..Engines::default()
        }
    }

    /// A GPU renderer on `ctx` running `variant`, reading the shaders from `shader_dir`
    /// when set; otherwise as `inkwash render` makes it.
    fn gpu_engine(
        ctx: &inkwash_gpu::GpuContext,
        variant: inkwash_gpu::Variant,
        shader_dir: Option<&Path>,
    ) -> Result<Engine> {
        let format = inkwash_gpu::IntermediateFormat::best_supported(ctx)
            .context("the GPU adapter renders to none of the intermediate formats")?;
        let opts = inkwash_gpu::RenderOptions {
            variant,
            intermediate_format: format,
            ..inkwash_gpu::RenderOptions::default()
        };
        let r = match shader_dir {
            Some(dir) => inkwash_gpu::GpuRenderer::with_shader_dir(ctx, opts, dir)?,
            None => inkwash_gpu::GpuRenderer::new(ctx, opts)?,
        };
        Ok(Engine::Gpu(Box::new(r)))
    }

    /// The engine for `backend`, created on first use: for the GPU, the command line's
    /// default chain.
    pub fn get(&mut self, backend: CaseBackend) -> Result<&mut Engine> {
        match backend {
            CaseBackend::Cpu => {
                if self.cpu.is_none() {
                    self.cpu = Some(Engine::new(EngineOptions {
                        backend: backend.backend(),
                        ..EngineOptions::default()
                    })?);
                }
                Ok(self.cpu.as_mut().expect("just set"))
            }
            CaseBackend::Gpu => {
                let dir = self.shader_dir.clone();
                let slot = self.gpu.get_or_insert_with(|| {
                    let ctx = inkwash_gpu::GpuContext::new().context("--backend gpu")?;
                    Self::gpu_engine(&ctx, inkwash_engine::pipeline::default_variant(false), dir.as_deref())
                });
                match slot {
                    Ok(engine) => Ok(engine),
                    // anyhow::Error is not Clone: hand out an equivalent error that keeps the
                    // typed GpuError (for the no-adapter test) when there is one.
                    Err(e) => Err(
                        match e.chain().find_map(|c| c.downcast_ref::<inkwash_gpu::GpuError>()) {
                            Some(inkwash_gpu::GpuError::NoAdapter { reason }) => {
                                anyhow::Error::new(inkwash_gpu::GpuError::NoAdapter { reason: reason.clone() })
                                    .context("--backend gpu")
                            }
                            _ => anyhow::anyhow!("{e:#}"),
                        },
                    ),
                }
            }
        }
    }

    /// The multipass GPU engine, on the default GPU engine's device (created first).
    pub fn multipass(&mut self) -> Result<&mut Engine> {
        if self.multipass.is_none() {
            let ctx = match self.get(CaseBackend::Gpu)? {
                Engine::Gpu(r) => r.context().clone(),
                Engine::Cpu { .. } => bail!("the GPU engine runs on the CPU"),
            };
            self.multipass = Some(Self::gpu_engine(
                &ctx,
                inkwash_gpu::Variant::Multipass,
                self.shader_dir.as_deref(),
            )?);
        }
        Ok(self.multipass.as_mut().expect("just set"))
    }

    /// The adapter the GPU engine runs on, as its report (`None` if no GPU case ran or
    /// there is no adapter).
    pub fn adapter_report(&self) -> Option<inkwash_gpu::AdapterReport> {
        match self.gpu.as_ref()? {
            Ok(Engine::Gpu(r)) => Some(r.context().adapter_report().clone()),
            _ => None,
        }
    }

    /// The adapter the GPU engine runs on (`None` if no GPU case ran).
    pub fn adapter(&self) -> Option<String> {
        match self.gpu.as_ref()? {
            Ok(Engine::Gpu(r)) => Some(r.context().adapter_report().to_string()),
            Ok(_) => None,
            Err(e) => Some(format!("none: {e:#}")),
        }
    }
}

/// The bound `case` is held to on the engines' adapter, and where it is written: a GPU case
/// on a device of `devices` takes that device's, everything else its own `[tolerance]`.
fn tolerance_here(case: &Case, devices: &[devices::Device], engines: &Engines) -> (Tolerance, String) {
    let adapter = (case.backend == CaseBackend::Gpu)
        .then(|| engines.adapter_report())
        .flatten();
    match adapter.and_then(|a| devices::find(devices, &a)) {
        Some(d) => (d.tolerance_for(&case.name), d.source_for(&case.name)),
        None if case.backend == CaseBackend::Gpu => (case.tolerance, "case (unknown device)".to_string()),
        None => (case.tolerance, "case".to_string()),
    }
}

fn run_case(case: Case, opts: &Options, devices: &[devices::Device], engines: &mut Engines) -> CaseResult {
    let actual_path = opts.out.join(format!("{}-actual.png", case.name));
    let diff_path = opts.out.join(format!("{}-diff.png", case.name));
    // Stale images from an earlier run would mislead.
    let _ = std::fs::remove_file(&actual_path);
    let _ = std::fs::remove_file(&diff_path);

    let expected = read_golden(&case.png_path);
    let tolerance = case.tolerance;
    let mut result = CaseResult {
        case,
        tolerance,
        tolerance_from: "case".to_string(),
        status: Status::Pass,
        metrics: None,
        expected: None,
        actual: None,
        diff: None,
        abs_diff: None,
        ran_on: None,
        render_time: Duration::ZERO,
    };
    let t = Instant::now();
    let rendered = render_case(&result.case, engines, false);
    result.render_time = t.elapsed();
    let rendered = match rendered {
        Ok(r) => r,
        Err(e) if result.case.backend == CaseBackend::Gpu && crate::gpu::is_unavailable(&e) => {
            let reason = format!("{e:#}");
            if opts.require_gpu {
                result.status = Status::Error(format!(
                    "{}=1 but the GPU backend is unavailable: {reason}",
                    crate::gpu::REQUIRE_GPU_ENV
                ));
            } else {
                crate::gpu::skip_notice(&format!("golden case {}", result.case.name), &reason);
                result.status = Status::Skipped(reason);
            }
            result.expected = expected.ok().flatten();
            return result;
        }
        Err(e) => {
            result.status = Status::Error(format!("{e:#}"));
            result.expected = expected.ok().flatten();
            return result;
        }
    };
    result.ran_on = Some(rendered.backend);
    (result.tolerance, result.tolerance_from) = tolerance_here(&result.case, devices, engines);
    let actual = rendered.output;

    let mut reasons = Vec::new();
    if rendered.backend != result.case.backend.name() {
        reasons.push(format!(
            "ran on {} but the case says backend = {:?}",
            rendered.backend,
            result.case.backend.name()
        ));
    }
    match expected {
        Err(e) => reasons.push(format!("{e:#}")),
        Ok(None) => reasons.push(format!(
            "no golden {} (run with --bless to create it)",
            crate::paths::display(&result.case.png_path)
        )),
        Ok(Some(exp)) => {
            // The GPU's multipass chain is held to the same golden and bound.
            if result.case.backend == CaseBackend::Gpu {
                let t = Instant::now();
                match render_case(&result.case, engines, true) {
                    Ok(m) if m.output.dimensions() != exp.dimensions() => {
                        reasons.push(format!("multipass: size {}×{}", m.output.width(), m.output.height()))
                    }
                    Ok(m) => {
                        let (metrics, _) = compare::compare(&exp, &m.output);
                        reasons.extend(
                            metrics
                                .violations(&result.tolerance)
                                .into_iter()
                                .map(|v| format!("multipass: {v}")),
                        );
                    }
                    Err(e) => reasons.push(format!("multipass: {e:#}")),
                }
                result.render_time += t.elapsed();
            }
            if exp.dimensions() != actual.dimensions() {
                reasons.push(format!(
                    "size: golden is {}×{}, actual is {}×{}",
                    exp.width(),
                    exp.height(),
                    actual.width(),
                    actual.height()
                ));
            } else {
                let (metrics, diff) = compare::compare(&exp, &actual);
                reasons.extend(metrics.violations(&result.tolerance));
                result.metrics = Some(metrics);
                result.diff = Some(diff);
                result.abs_diff = Some(compare::abs_diff_map(&exp, &actual));
            }
            result.expected = Some(exp);
        }
    }
    let failing = !reasons.is_empty();
    result.status = if failing { Status::Fail(reasons) } else { Status::Pass };

    let named = opts.filter.is_some();
    if opts.bless && (failing || named) {
        match write_png(&result.case.png_path, &actual) {
            Ok(()) => result.status = Status::Blessed(Box::new(result.status.clone())),
            Err(e) => result.status = Status::Error(format!("--bless: {e:#}")),
        }
    } else if failing {
        let mut write_errors = Vec::new();
        if let Err(e) = write_png(&actual_path, &actual) {
            write_errors.push(format!("{e:#}"));
        }
        if let Some(diff) = &result.diff {
            if let Err(e) = write_png(&diff_path, diff) {
                write_errors.push(format!("{e:#}"));
            }
        }
        if let Status::Fail(reasons) = &mut result.status {
            reasons.extend(write_errors);
        }
    }
    result.actual = Some(actual);
    result
}

/// Renders a case on its backend's engine; with `multipass`, a GPU case on the multipass
/// chain instead of the default one.
pub fn render_case(case: &Case, engines: &mut Engines, multipass: bool) -> Result<Rendered> {
    let engine = match multipass {
        true => engines.multipass()?,
        false => engines.get(case.backend)?,
    };
    match case.command {
        Command::Render => {
            let spec = case.scene_spec().context("render case without a scene")?;
            let (w, h) = case.size.context("render case without a size")?;
            let mut scene = Scene::load(&spec, w, h)?;
            scene.direct(&case.preset.material)?;
            if let Some(camera) = &case.camera {
                scene.look_through(camera)?;
            }
            let textures = ProceduralTextures::tile(case.params.seed);
            engine.render(&scene, &scene.raster, &case.params, &textures)
        }
        Command::Stylize => {
            let path = case.input.as_ref().context("stylize case without an input")?;
            let input = inkwash_engine::setup::read_color_image(path)?;
            if let Some((w, h)) = case.size {
                if (w, h) != (input.width, input.height) {
                    bail!(
                        "width × height = {w}×{h} but the input {} is {}×{}",
                        crate::paths::display(path),
                        input.width,
                        input.height
                    );
                }
            }
            let textures = ProceduralTextures::tile(case.params.seed);
            engine.stylize(&input, &case.params, &textures)
        }
    }
}

/// The golden at `path` as RGB8, `None` if it does not exist.
fn read_golden(path: &Path) -> Result<Option<RgbImage>> {
    if !path.exists() {
        return Ok(None);
    }
    let img = image::open(path).with_context(|| format!("cannot read golden {}", crate::paths::display(path)))?;
    Ok(Some(img.into_rgb8()))
}

/// Writes a PNG via a temporary file and a rename.
pub fn write_png(path: &Path, img: &RgbImage) -> Result<()> {
    // The level blessing always wrote (the image crate's default), so a re-bless of an
    // unchanged golden rewrites the same bytes.
    inkwash_engine::output::write_png_atomic(
        path,
        &image::DynamicImage::ImageRgb8(img.clone()),
        inkwash_engine::output::PngCompression::Fast,
    )
}

/// Writes the generated `stylize` inputs that are missing under `<goldens>/inputs/` (with
/// `force`, all of them). Returns the files written.
pub fn write_inputs(goldens: &Path, force: bool) -> Result<Vec<PathBuf>> {
    let dir = goldens.join("inputs");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut written = Vec::new();
    for (name, generate) in inputs::INPUTS {
        let path = dir.join(name);
        if force || !path.exists() {
            write_png(&path, &generate())?;
            written.push(path);
        }
    }
    Ok(written)
}
