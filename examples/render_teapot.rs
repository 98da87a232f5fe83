//! Render the built-in teapot with the library API: load, set parameters, render, save.
//!
//! `cargo run --release --example render_teapot [OUT.png]` (GPU if there is an adapter,
//! else the CPU reference renderer).

use inkwash::pipeline::{Engine, EngineOptions, Scene};
use inkwash_math::params::{Params, PigmentSpace, Style};
use inkwash_math::texture::ProceduralTextures;

/// Renders the teapot `width × height` in ink, its pigment attached to the surface, to `out`.
pub fn run(out: &std::path::Path, width: u32, height: u32) -> anyhow::Result<()> {
    let scene = Scene::load("teapot", width, height)?;
    let params = Params {
        edge_density: 2.4,
        pigment_space: PigmentSpace::Object,
        ..Params::for_style(Style::Ink)
    };
    let textures = ProceduralTextures::generate(width, height, params.seed);
    let mut engine = Engine::new(EngineOptions::default())?;
    let frame = engine.render(&scene, &scene.raster, &params, &textures)?;
    frame.output.save(out)?;
    Ok(())
}

#[allow(dead_code)]
fn main() -> anyhow::Result<()> {
    let out = std::env::args().nth(1).unwrap_or_else(|| "teapot.png".into());
    run(out.as_ref(), 640, 480)
}
