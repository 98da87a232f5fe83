//! Target T6: the viewer's own painter path (`inkwash_viewer::painter::Painter::paint`, as the
//! viewer calls it each frame), headless, at 1280×720 with one post parameter changing every
//! frame. The painter leaves the painting on the GPU (the viewport draws its output texture
//! as an egui native texture), so this is what the viewer shows per second; what the
//! readback it no longer does would cost is timed beside it.

use std::time::Instant;

use anyhow::Result;
use inkwash_gpu::{GpuContext, IntermediateFormat, Variant};
use inkwash_math::Params;
use inkwash_viewer::camera::CameraController;
use inkwash_viewer::painter::{Painter, PipelineChoice, SceneMesh};
use inkwash_viewer::state::UiState;
use inkwash_viewer::views::View;
use inkwash_viewer::TextureOverrides;
use serde::{Deserialize, Serialize};

use super::measure::median;

/// The viewer's painter path, measured.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ViewerRun {
    /// Width and height.
    pub size: (u32, u32),
    /// Frames timed (after two warm-up frames).
    pub frames: u32,
    /// Median wall time of one `paint` (the render call; the painting stays on the GPU), ms.
    pub paint_ms: f64,
    /// Median wall time of reading that painting back (`Painter::output_image`), which the
    /// viewer no longer does per frame, ms.
    #[serde(default)]
    pub readback_ms: f64,
    /// Median GPU frame time of those frames (timestamps), ms.
    pub gpu_frame_ms: f64,
    /// Passes that reran per frame, in the last frame (the steps downstream of the
    /// parameter).
    pub reran: Vec<String>,
}

impl ViewerRun {
    /// Frames per second of the painter path.
    pub fn fps(&self) -> f64 {
        1000.0 / self.paint_ms
    }
}

/// The viewer's default pipeline (`ViewerConfig`'s): multipass, rgba32float.
const CHOICE: PipelineChoice = PipelineChoice {
    variant: Variant::Multipass,
    format: IntermediateFormat::Rgba32Float,
};

/// Paints the default teapot (watercolour defaults) at 1280×720 `frames` times through the
/// viewer's painter, the paper strength changing every frame, as dragging its slider does.
pub(super) fn viewer(ctx: &GpuContext, wc: &Params, frames: u32) -> Result<ViewerRun> {
    let size = (1280, 720);
    let mut painter = Painter::new(ctx, CHOICE, None, TextureOverrides::default())?;
    let scene = SceneMesh::new(
        inkwash_scene::teapot(inkwash_scene::DEFAULT_TEAPOT_SUBDIVISIONS),
        "teapot".into(),
    );
    let camera = CameraController::new(&scene.mesh, size.0, size.1);
    let ui = UiState::new(*wc);
    let direction = ui.directed(&scene.mesh);
    let (mut wall, mut gpu, mut readback) = (Vec::new(), Vec::new(), Vec::new());
    let mut reran = Vec::new();
    for i in 0..frames + 2 {
        let params = Params {
            paper_strength: wc.paper_strength * (0.5 + 0.5 * (i % 2) as f32) + 0.01 * i as f32,
            ..*wc
        };
        let start = Instant::now();
        let painted = painter.paint(&scene, &camera, size, &params, &direction, View::Final)?;
        let ms = start.elapsed().as_secs_f64() * 1e3;
        anyhow::ensure!(
            painted,
            "the painter did not repaint frame {i} after a parameter change"
        );
        if i >= 2 {
            wall.push(ms);
            let last = painter.last.as_ref().expect("a painted frame");
            gpu.push(last.timings.frame_median_ms);
            reran = last.report.ran.iter().map(|s| s.to_string()).collect();
            let start = Instant::now();
            painter.output_image()?;
            readback.push(start.elapsed().as_secs_f64() * 1e3);
        }
    }
    Ok(ViewerRun {
        size,
        frames,
        paint_ms: median(&wall),
        readback_ms: median(&readback),
        gpu_frame_ms: median(&gpu),
        reran,
    })
}
