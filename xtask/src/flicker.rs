//! `cargo xtask flicker`: the flicker of the pigment layer over a turntable, screen against
//! object pigment space (the measure of temporal coherence).
//!
//! Renders `frames` turntable frames of a scene on the CPU reference renderer (f32; the GPU
//! agrees with it to rounding), once per pigment space, and averages
//! [`inkwash_math::flicker::flicker`] over consecutive frame pairs (the last frame to the
//! first included: the turntable loops). The tolerance of the visibility test is 4 pixels'
//! worth of object space at the default framing: `4 · diagonal / height` (the bounding
//! box's diagonal spans about the image height).

use anyhow::Result;
use inkwash_engine::pipeline::Scene;
use inkwash_math::flicker::{darkening_factor, flicker, FlickerFrame};
use inkwash_math::params::{Params, PigmentSpace, Style};
use inkwash_math::reference::{render, Textures};
use inkwash_math::texture::ProceduralTextures;

/// What to measure.
#[derive(Clone, Debug)]
pub struct Options {
    /// Scene (a built-in name or an OBJ path).
    pub scene: String,
    /// Style.
    pub style: Style,
    /// Frames in one orbit.
    pub frames: u32,
    /// Image size.
    pub width: u32,
    /// Image size.
    pub height: u32,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            scene: "teapot".into(),
            style: Style::Watercolour,
            frames: 36,
            width: 256,
            height: 256,
        }
    }
}

/// The flicker of one pigment space.
#[derive(Clone, Copy, Debug)]
pub struct SpaceFlicker {
    /// The space.
    pub space: PigmentSpace,
    /// Mean over the frame pairs of the per-pair mean `|Δk|`.
    pub mean: f64,
    /// Pixels measured per pair, on average.
    pub pixels: f64,
}

/// Measures both spaces; returns `[screen, object]`.
pub fn run(opts: &Options) -> Result<[SpaceFlicker; 2]> {
    let scene = Scene::load(&opts.scene, opts.width, opts.height)?;
    let b = scene.mesh.bounds();
    let tolerance = 4.0 * f64::from((b.max - b.min).length()) / f64::from(opts.height);
    let textures = ProceduralTextures::tile(Params::default().seed);
    let tex = Textures::<f32>::from_procedural(&textures);
    let n = opts.frames.max(2);
    let measure = |space: PigmentSpace| {
        let params = Params {
            pigment_space: space,
            ..Params::for_style(opts.style)
        };
        let frames: Vec<_> = (0..n)
            .map(|i| {
                let raster = scene.orbited(std::f32::consts::TAU * i as f32 / n as f32);
                let f = render::<f32>(scene.triangles(), &raster, &params, &tex);
                let k = darkening_factor(f.post.get("edge"), f.post.get("pigment"));
                (f, k, raster.proj * raster.view)
            })
            .collect();
        let view = |i: usize| FlickerFrame {
            factor: &frames[i].1,
            object: &frames[i].0.gbuffer.object_position,
            covered: &frames[i].0.gbuffer.covered,
            view_proj: frames[i].2,
        };
        let (mut sum, mut pixels) = (0.0, 0.0);
        for i in 0..n as usize {
            let j = (i + 1) % n as usize;
            let f = flicker(&view(i), &view(j), tolerance);
            sum += f.mean;
            pixels += f.pixels as f64;
        }
        SpaceFlicker {
            space,
            mean: sum / f64::from(n),
            pixels: pixels / f64::from(n),
        }
    };
    Ok([measure(PigmentSpace::Screen), measure(PigmentSpace::Object)])
}
