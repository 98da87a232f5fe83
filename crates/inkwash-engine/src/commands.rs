//! The engine's subcommands: `render` (single frames, turntables, batches) and `stylize`.
//! (`view` is the root `inkwash` crate's, which adds the viewer.)

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use inkwash_math::params::Preset;
use inkwash_math::texture::ProceduralTextures;
use inkwash_math::Style;

use crate::animate::{frame_path, Animation};
use crate::cli::{Backend, CommonArgs, RenderArgs, StylizeArgs};
use crate::output::{dump_passes, write_atomic, write_png_atomic};
use crate::pipeline::{Engine, EngineOptions, Rendered, Scene};
use crate::setup::{
    build_look, build_params, build_textures, load_preset, merge_tables, read_color_image, MaterialTables,
};

/// `inkwash render`: a single frame, a turntable (`--turntable N`) or a batch (`--batch`),
/// as the flags ask.
pub fn render(args: &RenderArgs) -> Result<()> {
    if let Some(batch) = &args.batch {
        render_batch(args, batch)
    } else if let Some(n) = args.turntable {
        render_turntable(args, n)
    } else {
        render_frame(args)
    }
}

/// When the process started, as near as the engine can tell: the first call of this fn. The
/// CLI calls it first thing in `main`, so `--timings`' `phases.total_ms` is the process's
/// wall time.
pub fn process_start() -> Instant {
    static START: OnceLock<Instant> = OnceLock::new();
    *START.get_or_init(Instant::now)
}

/// The CLI's own phases of `--timings`' `phases`, in ms (the renderer counts its own:
/// [`Engine::phases`]).
#[derive(Clone, Copy, Debug, Default)]
struct Clock {
    /// Creating the engine (instance, adapter, device, renderer).
    adapter_device: f64,
    /// The pipelines the renderer warmed up while it was created.
    warm_pipelines: f64,
    textures: f64,
    decode: f64,
    encode: f64,
}

/// Runs `f`, adding its wall time in ms to `slot`.
fn timed<R>(slot: &mut f64, f: impl FnOnce() -> R) -> R {
    let start = Instant::now();
    let r = f();
    *slot += start.elapsed().as_secs_f64() * 1e3;
    r
}

impl Clock {
    /// The engine for `c`, its creation timed; with `verbose`, a note of the intermediate
    /// format it chose and its accuracy when none was asked for and the default was not
    /// available.
    fn engine(&mut self, c: &CommonArgs, verbose: bool) -> Result<Engine> {
        let engine = timed(&mut self.adapter_device, || engine(c))?;
        if let (true, None, Some(t)) = (verbose, c.intermediate_format, engine.timings()) {
            if t.intermediate_format != inkwash_gpu::IntermediateFormat::default().name() {
                eprintln!(
                    "note: {} renders to no {} targets; the intermediate format is {}: {}",
                    t.adapter.name,
                    inkwash_gpu::IntermediateFormat::default(),
                    t.intermediate_format,
                    t.accuracy
                );
            }
        }
        self.warm_pipelines = engine.phases().map_or(0.0, |p| p.pipelines_ms);
        Ok(engine)
    }

    /// Writes `engine`'s timings with the process's phases to `--timings`' path, if given.
    fn write_timings(&self, c: &CommonArgs, engine: &Engine) -> Result<()> {
        let (Some(path), Some(mut t), Some(r)) = (&c.timings, engine.timings(), engine.phases()) else {
            return Ok(());
        };
        t.phases = Some(inkwash_gpu::Phases::new(
            r,
            self.adapter_device,
            self.warm_pipelines,
            self.textures,
            self.decode,
            self.encode,
            process_start().elapsed().as_secs_f64() * 1e3,
        ));
        write_atomic(path, t.to_json().as_bytes())
    }
}

fn engine(c: &CommonArgs) -> Result<Engine> {
    if c.timings.is_some() && c.backend == Backend::Cpu {
        bail!("--timings measures GPU passes; it needs --backend gpu or auto");
    }
    let engine = Engine::new(EngineOptions {
        backend: c.backend,
        variant: c.variant,
        intermediate_format: c.intermediate_format,
        collect_buffers: c.dump_passes.is_some(),
        measure_copy_floor: c.timings.is_some(),
    })?;
    if c.timings.is_some() && engine.name() != "gpu" {
        bail!("--timings measures GPU passes, but no GPU adapter is available");
    }
    Ok(engine)
}

fn scene_spec(args: &RenderArgs) -> &str {
    args.scene.as_deref().unwrap_or("teapot")
}

/// The command's scene, framed for its size and directed by the preset's material tables.
fn directed_scene(args: &RenderArgs, tables: &MaterialTables) -> Result<Scene> {
    let view = SceneView {
        spec: scene_spec(args),
        gltf_scene: args.gltf_scene.as_deref(),
        camera: args.camera.as_deref(),
        size: (args.width, args.height),
        tables_from: preset_context(&args.effect.preset),
    };
    view.load(args, tables)
}

/// What a render sees: a scene spec, its glTF scene and camera, the frame size.
struct SceneView<'a> {
    spec: &'a str,
    gltf_scene: Option<&'a str>,
    camera: Option<&'a str>,
    size: (u32, u32),
    /// Where the material tables came from, for an error of theirs.
    tables_from: String,
}

impl SceneView<'_> {
    /// Loads the scene (framed for the size), says its notes with `--verbose`, directs it by
    /// `tables` and looks through the camera, if any.
    fn load(&self, args: &RenderArgs, tables: &MaterialTables) -> Result<Scene> {
        let gltf = inkwash_scene::GltfOptions {
            scene: gltf_scene_choice(self.gltf_scene),
        };
        let mut scene = Scene::load_with(self.spec, &gltf, self.size.0, self.size.1)?;
        say_notes(args, self.spec, &scene);
        scene.direct(tables).with_context(|| self.tables_from.clone())?;
        if let Some(camera) = self.camera {
            scene.look_through(camera).with_context(|| self.spec.to_string())?;
        }
        Ok(scene)
    }
}

/// `--gltf-scene N|NAME`: an index when it is a number, else a name.
pub fn gltf_scene_choice(arg: Option<&str>) -> inkwash_scene::SceneChoice {
    match arg {
        None => inkwash_scene::SceneChoice::Default,
        Some(s) => match s.trim().parse::<usize>() {
            Ok(i) => inkwash_scene::SceneChoice::Index(i),
            Err(_) => inkwash_scene::SceneChoice::Name(s.to_string()),
        },
    }
}

/// With `--verbose`, what the scene file `spec` holds that is not rendered, one `note:` line
/// each on stderr.
fn say_notes(args: &RenderArgs, spec: &str, scene: &Scene) {
    if args.verbose {
        for note in &scene.mesh.notes {
            eprintln!("note: {spec}: {note}");
        }
    }
}

/// Where material tables came from, for an error.
fn preset_context(preset: &Option<PathBuf>) -> String {
    match preset {
        Some(p) => format!("preset {}", p.display()),
        None => "the preset".to_string(),
    }
}

fn render_frame(args: &RenderArgs) -> Result<()> {
    if args.apng.is_some() || args.gif.is_some() {
        bail!("--apng and --gif write turntables: add --turntable N");
    }
    let c = &args.common;
    let mut clock = Clock::default();
    let (params, scene) = timed(&mut clock.decode, || -> Result<_> {
        let (params, tables) = build_look(c.style, &args.effect)?;
        Ok((params, directed_scene(args, &tables)?))
    })?;
    crate::memory::check_frame_fits(args.width, args.height)?;
    let textures = timed(&mut clock.textures, || build_textures(&params, &args.effect))?;
    let mut engine = clock.engine(c, args.verbose)?;
    let mut last = None;
    for _ in 0..c.repeat {
        last = Some(engine.render(&scene, &scene.raster, &params, &textures)?);
    }
    finish(c, &args.out, &engine, last.expect("repeat ≥ 1"), clock)
}

/// `inkwash stylize`: the post passes applied to an image.
pub fn stylize(args: StylizeArgs) -> Result<()> {
    let c = &args.common;
    let mut clock = Clock::default();
    let (params, input) = timed(&mut clock.decode, || -> Result<_> {
        Ok((build_params(c.style, &args.effect)?, read_color_image(&args.input)?))
    })?;
    crate::memory::check_frame_fits(input.width, input.height)?;
    let textures = timed(&mut clock.textures, || build_textures(&params, &args.effect))?;
    let mut engine = clock.engine(c, false)?;
    let mut last = None;
    for _ in 0..c.repeat {
        last = Some(engine.stylize(&input, &params, &textures)?);
    }
    finish(c, &args.out, &engine, last.expect("repeat ≥ 1"), clock)
}

/// Writes the pass dumps (if asked for), the output and then the timings (if asked for),
/// whose phases include the writes before them.
fn finish(c: &CommonArgs, out: &Path, engine: &Engine, r: Rendered, mut clock: Clock) -> Result<()> {
    timed(&mut clock.encode, || -> Result<()> {
        if let Some(dir) = &c.dump_passes {
            dump_passes(dir, &r.buffers, c.format, c.png_compression)?;
        }
        write_png_atomic(out, &image::DynamicImage::ImageRgb8(r.output), c.png_compression)
    })?;
    clock.write_timings(c, engine)
}

/// A progress bar for `n` frames on stderr; indicatif hides it when stderr is not a terminal.
fn progress(n: u64, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(n);
    let style = indicatif::ProgressStyle::with_template(&format!(
        "{{bar:40}} {{pos}}/{{len}} {what}, {{per_sec}}, ETA {{eta}}"
    ))
    .expect("valid template");
    bar.set_style(style);
    bar
}

/// `render --turntable N`: N frames, one full orbit, reusing one engine (pipelines, mesh
/// and textures are uploaded once).
fn render_turntable(args: &RenderArgs, n: u32) -> Result<()> {
    let c = &args.common;
    let patterned = frame_path(&args.out, 0).is_some();
    if !patterned && args.apng.is_none() && args.gif.is_none() {
        bail!(
            "--turntable {n}: -o {} has no frame-number pattern (use e.g. frames/%04d.png) and no --apng/--gif was given",
            args.out.display()
        );
    }
    if c.dump_passes.is_some() {
        bail!("--dump-passes writes one frame's buffers; it cannot be combined with --turntable");
    }
    let mut clock = Clock::default();
    let (params, scene) = timed(&mut clock.decode, || -> Result<_> {
        let (params, tables) = build_look(c.style, &args.effect)?;
        Ok((params, directed_scene(args, &tables)?))
    })?;
    crate::memory::check_frame_fits(args.width, args.height)?;
    let textures = timed(&mut clock.textures, || build_textures(&params, &args.effect))?;
    let mut engine = clock.engine(c, args.verbose)?;
    let mut anims = Vec::new();
    if let Some(p) = &args.apng {
        anims.push(Animation::apng(
            p,
            args.width,
            args.height,
            n,
            args.common.png_compression,
        )?);
    }
    if let Some(p) = &args.gif {
        anims.push(Animation::gif(p)?);
    }
    let bar = progress(u64::from(n), "frames");
    let level = args.common.png_compression;
    // Each frame is encoded and written on the writer thread while the next one renders.
    let mut encode = 0.0;
    let result = with_writer(
        |(i, frame): (u32, image::RgbImage)| timed(&mut encode, || write_frame(&args.out, i, frame, level, &mut anims)),
        |send| {
            for i in 0..n {
                let yaw = std::f32::consts::TAU * i as f32 / n as f32;
                let r = engine.render(&scene, &scene.orbited(yaw), &params, &textures)?;
                if !send((i, r.output)) {
                    break; // the writer stopped on an error, which it returns
                }
                bar.inc(1);
            }
            Ok(())
        },
    );
    bar.finish_and_clear();
    clock.encode = encode;
    match result {
        Ok(()) => {
            timed(&mut clock.encode, || -> Result<()> {
                for a in anims {
                    a.finish()?;
                }
                Ok(())
            })?;
            clock.write_timings(c, &engine)
        }
        Err(e) => {
            anims.into_iter().for_each(Animation::abandon);
            Err(e)
        }
    }
}

/// Turntable frame `i`: to every animation, and to its PNG when `out` is a frame-number
/// pattern.
fn write_frame(
    out: &Path,
    i: u32,
    frame: image::RgbImage,
    level: crate::output::PngCompression,
    anims: &mut [Animation],
) -> Result<()> {
    for a in anims.iter_mut() {
        a.push(&frame)?;
    }
    if let Some(path) = frame_path(out, i) {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        }
        write_png_atomic(&path, &image::DynamicImage::ImageRgb8(frame), level)?;
    }
    Ok(())
}

/// Runs `render` with `write` on a writer thread of its own, so that encoding and writing an
/// output overlaps the next render (a PNG encode is a large share of a frame on a CPU
/// adapter). `render` hands each finished item to the `send` it is given, which says `false`
/// once the writer has stopped; `write` takes the items in order, one in flight. The first
/// error in the items' order is returned: a write's (of an earlier item) before a render's.
fn with_writer<T: Send>(
    mut write: impl FnMut(T) -> Result<()> + Send,
    render: impl FnOnce(&mut dyn FnMut(T) -> bool) -> Result<()>,
) -> Result<()> {
    std::thread::scope(|s| {
        let (tx, rx) = std::sync::mpsc::sync_channel::<T>(1);
        let writer = s.spawn(move || -> Result<()> {
            for item in rx {
                write(item)?;
            }
            Ok(())
        });
        let rendered = render(&mut |item| tx.send(item).is_ok());
        drop(tx);
        let written = writer
            .join()
            .unwrap_or_else(|_| Err(anyhow::anyhow!("internal error: the writer thread stopped")));
        written.and(rendered)
    })
}

/// A batch file: `[[job]]` tables.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct BatchFile {
    job: Vec<Job>,
}

/// One job of a batch. Paths are relative to the batch file. Its parameters start from the
/// command line's (style defaults, `--preset`, flags), then its own `preset` file, then its
/// `[job.params]` table.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Job {
    /// A scene (an OBJ path or a built-in), for a render job.
    scene: Option<String>,
    /// An input image, for a stylize job.
    input: Option<PathBuf>,
    /// The output PNG.
    out: PathBuf,
    style: Option<Style>,
    width: Option<u32>,
    height: Option<u32>,
    preset: Option<PathBuf>,
    /// The scene of a glTF file (as `--gltf-scene`; default: the command's).
    gltf_scene: Option<String>,
    /// Render through this camera of the glTF file (as `--camera`; default: the command's).
    camera: Option<String>,
    /// Its parameters over the command's, with `[job.params.material."NAME"]` tables over
    /// the command's and its preset's.
    params: Option<Preset>,
}

/// `render --batch jobs.toml`: every job in one process, with one engine.
fn render_batch(args: &RenderArgs, batch: &Path) -> Result<()> {
    let text = std::fs::read_to_string(batch).with_context(|| format!("cannot read {}", batch.display()))?;
    let file: BatchFile = toml::from_str(&text)
        .map_err(|e| anyhow::anyhow!("{}: {}", batch.display(), e.message().replace('\n', " ")))?;
    let mut engine = engine(&args.common)?;
    let mut textures: HashMap<u64, ProceduralTextures> = HashMap::new();
    let bar = progress(file.job.len() as u64, "jobs");
    let level = args.common.png_compression;
    // Each job's output is encoded and written on the writer thread while the next renders.
    let written =
        |(out, img): (PathBuf, image::RgbImage)| write_png_atomic(&out, &image::DynamicImage::ImageRgb8(img), level);
    with_writer(written, |send| {
        for (i, job) in file.job.iter().enumerate() {
            let r = render_job(args, &mut engine, &mut textures, batch, i, job)?;
            if !send((resolve_in(batch, &job.out), r.output)) {
                break; // the writer stopped on an error, which it returns
            }
            bar.inc(1);
        }
        Ok(())
    })?;
    bar.finish_and_clear();
    Ok(())
}

/// Job `i` (from 0) of the batch file `batch`, rendered (or stylized) by `engine`; the
/// procedural textures are cached in `textures` by size and seed.
fn render_job(
    args: &RenderArgs,
    engine: &mut Engine,
    textures: &mut HashMap<u64, ProceduralTextures>,
    batch: &Path,
    i: usize,
    job: &Job,
) -> Result<Rendered> {
    let c = &args.common;
    let resolve = |p: &Path| resolve_in(batch, p);
    let ctx = || format!("{}: job {}", batch.display(), i + 1);
    let (mut params, mut tables) = build_look(job.style.or(c.style), &args.effect).with_context(ctx)?;
    if let Some(p) = &job.preset {
        let preset = load_preset(&resolve(p))?;
        preset.apply(&mut params);
        merge_tables(&mut tables, &preset.material);
    }
    if let Some(p) = &job.params {
        p.apply(&mut params);
        merge_tables(&mut tables, &p.material);
        for (name, table) in &p.material {
            if let Some(problem) = crate::setup::table_problem(table) {
                bail!("{}: [job.params.material.{name:?}]: {problem}", ctx());
            }
        }
    }
    if let Some(s) = job.style {
        params.style = s;
    }
    crate::setup::validate_params(&params).with_context(ctx)?;
    Ok(match (&job.scene, &job.input) {
        (Some(_), Some(_)) | (None, None) => {
            bail!("{}: give exactly one of scene or input", ctx())
        }
        (Some(spec), None) => {
            let spec = if inkwash_scene::BUILTIN_SCENES.contains(&spec.trim().to_ascii_lowercase().as_str()) {
                spec.clone()
            } else {
                resolve(Path::new(spec)).to_string_lossy().into_owned()
            };
            let (w, h) = (job.width.unwrap_or(args.width), job.height.unwrap_or(args.height));
            if w == 0 || h == 0 || w > crate::cli::MAX_SIZE || h > crate::cli::MAX_SIZE {
                bail!(
                    "{}: width and height must be 1 to {} pixels",
                    ctx(),
                    crate::cli::MAX_SIZE
                );
            }
            crate::memory::check_frame_fits(w, h).with_context(ctx)?;
            let view = SceneView {
                spec: &spec,
                gltf_scene: job.gltf_scene.as_deref().or(args.gltf_scene.as_deref()),
                camera: job.camera.as_deref().or(args.camera.as_deref()),
                size: (w, h),
                tables_from: ctx(),
            };
            let scene = view.load(args, &tables)?;
            let tex = cached_textures(textures, &params, args)?;
            engine.render(&scene, &scene.raster, &params, tex)?
        }
        (None, Some(input)) => {
            let img = read_color_image(&resolve(input))?;
            crate::memory::check_frame_fits(img.width, img.height).with_context(ctx)?;
            let tex = cached_textures(textures, &params, args)?;
            engine.stylize(&img, &params, tex)?
        }
    })
}

/// `p` of the batch file `batch`: as it is when absolute, else relative to the file.
fn resolve_in(batch: &Path, p: &Path) -> PathBuf {
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        batch.parent().unwrap_or(Path::new(".")).join(p)
    }
}

fn cached_textures<'a>(
    cache: &'a mut HashMap<u64, ProceduralTextures>,
    params: &inkwash_math::Params,
    args: &RenderArgs,
) -> Result<&'a ProceduralTextures> {
    Ok(match cache.entry(params.seed) {
        std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
        std::collections::hash_map::Entry::Vacant(e) => e.insert(build_textures(params, &args.effect)?),
    })
}
