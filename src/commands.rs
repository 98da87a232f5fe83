//! The subcommands: `render` and `stylize`.

use std::path::Path;

use anyhow::{bail, Result};

use crate::cli::{Backend, Cli, Command, CommonArgs, RenderArgs, StylizeArgs};
use crate::output::{dump_passes, write_atomic, write_png_atomic};
use crate::pipeline::{Engine, EngineOptions, Rendered, Scene};
use crate::setup::{build_params, build_textures, read_color_image};

/// Runs one parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Render(args) => render(args),
        Command::Stylize(args) => stylize(args),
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

fn render(args: RenderArgs) -> Result<()> {
    let c = &args.common;
    let params = build_params(c.style, &args.effect)?;
    let scene = Scene::load(&args.scene, args.width, args.height)?;
    let textures = build_textures(args.width, args.height, &params, &args.effect)?;
    let mut engine = engine(c)?;
    let mut last = None;
    for _ in 0..c.repeat {
        last = Some(engine.render(&scene, &scene.raster, &params, &textures)?);
    }
    finish(c, &args.out, &engine, last.expect("repeat ≥ 1"))
}

fn stylize(args: StylizeArgs) -> Result<()> {
    let c = &args.common;
    let params = build_params(c.style, &args.effect)?;
    let input = read_color_image(&args.input)?;
    let textures = build_textures(input.width, input.height, &params, &args.effect)?;
    let mut engine = engine(c)?;
    let mut last = None;
    for _ in 0..c.repeat {
        last = Some(engine.stylize(&input, &params, &textures)?);
    }
    finish(c, &args.out, &engine, last.expect("repeat ≥ 1"))
}

/// Writes the timings and pass dumps (if asked for) and then the output.
fn finish(c: &CommonArgs, out: &Path, engine: &Engine, r: Rendered) -> Result<()> {
    if let (Some(path), Some(t)) = (&c.timings, engine.timings()) {
        write_atomic(path, t.to_json().as_bytes())?;
    }
    if let Some(dir) = &c.dump_passes {
        dump_passes(dir, &r.buffers)?;
    }
    write_png_atomic(out, &image::DynamicImage::ImageRgb8(r.output))
}
