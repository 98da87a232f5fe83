//! Paint an existing picture: the post passes (wobble, edge darkening, pigment, paper) applied
//! to a PNG as if it were the geometry pass's output.
//!
//! `cargo run --release --example stylize_image [IN.png] [OUT.png]` (default input: the
//! golden suite's landscape).

use inkwash::pipeline::{Engine, EngineOptions};
use inkwash::setup::read_color_image;
use inkwash_math::params::{Params, Style};
use inkwash_math::texture::ProceduralTextures;

/// Stylizes `input` as a watercolour with strong edges and writes `out`.
pub fn run(input: &std::path::Path, out: &std::path::Path) -> anyhow::Result<()> {
    let image = read_color_image(input)?;
    let params = Params {
        edge_density: 2.0,
        turbulence_beta: 0.8,
        ..Params::for_style(Style::Watercolour)
    };
    let textures = ProceduralTextures::generate(image.width, image.height, params.seed);
    let mut engine = Engine::new(EngineOptions::default())?;
    let painted = engine.stylize(&image, &params, &textures)?;
    painted.output.save(out)?;
    Ok(())
}

#[allow(dead_code)]
fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let input = args
        .next()
        .unwrap_or_else(|| concat!(env!("CARGO_MANIFEST_DIR"), "/goldens/inputs/landscape.png").into());
    let out = args.next().unwrap_or_else(|| "stylized.png".into());
    run(input.as_ref(), out.as_ref())
}
