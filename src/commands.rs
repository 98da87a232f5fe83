//! The subcommands: `render` (single frames, turntables, batches) and `stylize` from the
//! engine ([`inkwash_engine::commands`]), and `view`, the interactive viewer.

use anyhow::{bail, Result};

use crate::cli::{Backend, Cli, Command};
use crate::setup::build_look;

/// Runs one parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Render(args) => inkwash_engine::commands::render(&args),
        Command::Stylize(args) => inkwash_engine::commands::stylize(args),
        Command::View(args) => view(args),
    }
}

/// `inkwash view`: the interactive viewer, starting from the parameters `render` would use.
fn view(args: crate::cli::ViewArgs) -> Result<()> {
    let c = &args.common;
    if c.backend == Backend::Cpu {
        bail!("the viewer runs on the GPU; --backend cpu is for render and stylize");
    }
    if c.dump_passes.is_some() || c.timings.is_some() || c.repeat != 1 {
        bail!("--dump-passes, --timings and --repeat are render options; the viewer shows passes and timings live");
    }
    let (params, materials) = build_look(c.style, &args.effect)?;
    let e = &args.effect;
    let textures = inkwash_viewer::TextureOverrides {
        paper: e
            .paper_texture
            .as_deref()
            .map(crate::setup::read_grey_texture)
            .transpose()?,
        turbulence: e
            .turbulence_texture
            .as_deref()
            .map(crate::setup::read_grey_texture)
            .transpose()?,
        normals: e
            .paper_normal
            .as_deref()
            .map(crate::setup::read_normal_texture)
            .transpose()?,
    };
    inkwash_viewer::run(inkwash_viewer::ViewerConfig {
        scene: args.scene.clone().unwrap_or_else(|| "teapot".into()),
        gltf: inkwash_scene::GltfOptions {
            scene: inkwash_engine::commands::gltf_scene_choice(args.gltf_scene.as_deref()),
        },
        camera: args.camera.clone(),
        params,
        materials,
        // The viewer starts multipass: a changed parameter reruns only the passes after it,
        // and every pass has its debug view.
        variant: c.variant.unwrap_or(inkwash_gpu::Variant::Multipass),
        intermediate_format: c.intermediate_format,
        textures,
        watch_shaders: args.watch_shaders,
        exit_after_frames: args.exit_after_frames,
        screenshot: args.screenshot.clone(),
        window_screenshot: args.screenshot_window.clone(),
        width: args.width,
        height: args.height,
        png_compression: c.png_compression,
        ..Default::default()
    })
}
