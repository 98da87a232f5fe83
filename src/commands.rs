//! The subcommands: `render` and `stylize`.

use std::path::Path;

use anyhow::Result;

use crate::cli::{Cli, Command, CommonArgs, RenderArgs, StylizeArgs};
use crate::output::{dump_passes, write_png_atomic};
use crate::pipeline::{render_scene, stylize_image, Rendered, Scene};
use crate::setup::{build_params, build_textures, read_color_image};

/// Runs one parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Render(args) => render(args),
        Command::Stylize(args) => stylize(args),
    }
}

fn render(args: RenderArgs) -> Result<()> {
    let c = &args.common;
    let params = build_params(c.style, &args.effect)?;
    let scene = Scene::load(&args.scene, args.width, args.height)?;
    let textures = build_textures(args.width, args.height, &params, &args.effect)?;
    let r = render_scene(&scene, &params, &textures, c.backend, c.dump_passes.is_some())?;
    finish(c, &args.out, r)
}

fn stylize(args: StylizeArgs) -> Result<()> {
    let c = &args.common;
    let params = build_params(c.style, &args.effect)?;
    let input = read_color_image(&args.input)?;
    let textures = build_textures(input.width, input.height, &params, &args.effect)?;
    let r = stylize_image(&input, &params, &textures, c.backend, c.dump_passes.is_some())?;
    finish(c, &args.out, r)
}

/// Writes the pass dumps (if asked for) and then the output.
fn finish(c: &CommonArgs, out: &Path, r: Rendered) -> Result<()> {
    if let Some(dir) = &c.dump_passes {
        dump_passes(dir, &r.buffers)?;
    }
    write_png_atomic(out, &image::DynamicImage::ImageRgb8(r.output))
}
