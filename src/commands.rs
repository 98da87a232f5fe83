//! The subcommands: `render` and `stylize`.

use anyhow::{Context, Result};
use inkwash_math::image::Image;
use inkwash_math::raster::{RasterParams, Triangles};
use inkwash_math::reference::{self, PostImages, Textures};
use inkwash_math::texture::ProceduralTextures;

use crate::cli::{Backend, Cli, Command, RenderArgs, StylizeArgs};
use crate::output::{dump_passes, grey8, rgb8, write_png_atomic};
use crate::setup::{build_params, build_textures, read_color_image};

/// Runs one parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Render(args) => render(args),
        Command::Stylize(args) => stylize(args),
    }
}

/// Which renderer actually runs, after `--backend auto` is resolved.
enum Resolved {
    Cpu,
}

fn resolve_backend(b: Backend) -> Result<Resolved> {
    match b {
        Backend::Cpu => Ok(Resolved::Cpu),
        Backend::Auto => {
            eprintln!("notice: no GPU backend in this build; using the CPU reference renderer");
            Ok(Resolved::Cpu)
        }
        Backend::Gpu => anyhow::bail!("--backend gpu: this build has no GPU backend yet; use --backend cpu"),
    }
}

fn render(args: RenderArgs) -> Result<()> {
    let params = build_params(args.style, &args.effect)?;
    let mesh = inkwash_scene::load_scene(&args.scene).map_err(anyhow::Error::new)?;
    let (w, h) = (args.width, args.height);
    let aspect = w as f32 / h as f32;
    let camera = inkwash_scene::framed_camera(&mesh, aspect);
    let raster = RasterParams {
        view: camera.view().as_dmat4(),
        proj: camera.proj(aspect).as_dmat4(),
        width: w,
        height: h,
        cull_back_faces: false,
    };
    let textures = build_textures(w, h, &params, &args.effect)?;
    let tris = Triangles {
        positions: &mesh.positions,
        normals: &mesh.normals,
        colors: &mesh.colors,
        indices: &mesh.indices,
    };
    match resolve_backend(args.backend)? {
        Resolved::Cpu => {
            let tex = Textures::<f32>::from_procedural(&textures);
            let frame = reference::render::<f32>(tris, &raster, &params, &tex);
            if let Some(dir) = &args.dump_passes {
                let mut buffers = vec![
                    ("geometry_color", rgb8(&frame.geometry)),
                    ("normals", rgb8(&frame.gbuffer.normal.map(encode_normal))),
                    ("depth", grey8(&frame.gbuffer.depth)),
                ];
                buffers.extend(post_buffers(&frame.post));
                dump_passes(dir, &buffers)?;
            }
            write_png_atomic(&args.out, &rgb8(frame.output()))
        }
    }
}

fn stylize(args: StylizeArgs) -> Result<()> {
    let params = build_params(args.style, &args.effect)?;
    let input = read_color_image(&args.input)?;
    let textures = build_textures(input.width, input.height, &params, &args.effect)?;
    match resolve_backend(args.backend)? {
        Resolved::Cpu => {
            let post = stylize_cpu(&input, &textures, &params);
            if let Some(dir) = &args.dump_passes {
                let mut buffers = vec![("input", rgb8(&input))];
                buffers.extend(post_buffers(&post));
                dump_passes(dir, &buffers)?;
            }
            write_png_atomic(&args.out, &rgb8(&post.paper)).context("stylize")
        }
    }
}

fn stylize_cpu(input: &Image<[f32; 3]>, textures: &ProceduralTextures, params: &inkwash_math::Params) -> PostImages<f32> {
    let tex = Textures::<f32>::from_procedural(textures);
    reference::post_process(input, &tex, params)
}

/// A view-space normal as a colour: `n·0.5 + 0.5` of the normalised normal (zero stays grey).
fn encode_normal(n: [f32; 3]) -> [f32; 3] {
    let n = inkwash_math::common::normalize_or(n, [0.0, 0.0, 0.0]);
    n.map(|v| v * 0.5 + 0.5)
}

fn post_buffers(post: &PostImages<f32>) -> Vec<(&'static str, image::DynamicImage)> {
    vec![
        ("wobble", rgb8(&post.wobble)),
        ("edge", rgb8(&post.edge)),
        ("pigment", rgb8(&post.pigment)),
        ("paper", rgb8(&post.paper)),
    ]
}
