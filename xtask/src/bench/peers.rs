//! The peer: `inkwash stylize` against OpenCV's `cv2.stylization`
//! (`crates/inkwash-gpu/benches/peer.py`) on the same photo-like image.

use std::path::Path;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use inkwash_gpu::{GpuContext, GpuRenderer, RenderOptions};
use inkwash_math::image::Image;
use inkwash_math::{Params, Style};
use serde::{Deserialize, Serialize};

use super::error::photo_image;
use super::measure::median;

/// The peer comparison.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Peer {
    /// `inkwash stylize` in-process (upload, post chain, readback), median wall ms.
    pub inkwash_ms: f64,
    /// The `inkwash stylize` binary end to end (PNG in, PNG out), median wall ms, if run.
    pub inkwash_cli_ms: Option<f64>,
    /// `cv2.stylization`, median wall ms.
    pub opencv_ms: f64,
    /// OpenCV version.
    pub opencv_version: String,
    /// opencv / inkwash (in-process).
    pub ratio: f64,
}

/// The peer comparison: `inkwash stylize` (in-process and the release binary, when built)
/// against `cv2.stylization` on the same 1920×1080 photo-like image.
pub(super) fn peer(ctx: &GpuContext, out: &Path) -> Result<Peer> {
    let dir = out.join("peer");
    std::fs::create_dir_all(&dir)?;
    let img = photo_image(1920, 1080);
    let png = dir.join("photo.png");
    image::RgbImage::from_fn(1920, 1080, |x, y| {
        image::Rgb(img.get(x, y).map(inkwash_math::reference::to_unorm8))
    })
    .save(&png)?;
    // The stylize input is what the PNG decodes to.
    let input = Image::from_fn(1920, 1080, |x, y| {
        img.get(x, y)
            .map(|c| f32::from(inkwash_math::reference::to_unorm8(c)) / 255.0)
    });
    let params = Params::for_style(Style::Watercolour);
    let mut r = GpuRenderer::new(ctx, RenderOptions::default())?;
    let tex = r.procedural_textures(1920, 1080, params.seed);
    r.stylize(&input, &params, &tex)?;
    let mut ms = Vec::new();
    for _ in 0..5 {
        let start = Instant::now();
        r.stylize(&input, &params, &tex)?;
        ms.push(start.elapsed().as_secs_f64() * 1e3);
    }
    let inkwash_ms = median(&ms);
    let cli = crate::paths::target_dir().join("release").join("inkwash");
    let inkwash_cli_ms = if cli.exists() {
        let mut v = Vec::new();
        for _ in 0..3 {
            let start = Instant::now();
            let st = std::process::Command::new(&cli)
                .args(["stylize"])
                .arg(&png)
                .arg("-o")
                .arg(dir.join("inkwash.png"))
                .args(["--backend", "gpu"])
                .status()?;
            if !st.success() {
                bail!("{} stylize failed", cli.display());
            }
            v.push(start.elapsed().as_secs_f64() * 1e3);
        }
        Some(median(&v))
    } else {
        None
    };
    let script = crate::paths::root().join("crates/inkwash-gpu/benches/peer.py");
    let o = match std::process::Command::new("python3")
        .arg(&script)
        .arg(&png)
        .arg(dir.join("opencv.png"))
        .output()
    {
        Ok(o) => o,
        Err(e) => bail!("cannot run python3 ({e}); the peer needs python3 with `pip install opencv-python-headless`"),
    };
    if o.status.code() == Some(peer_py::NO_OPENCV) {
        bail!("OpenCV is missing: python3 cannot import cv2 (`pip install opencv-python-headless`)");
    }
    if !o.status.success() {
        bail!(
            "{} failed: {}",
            script.display(),
            String::from_utf8_lossy(&o.stderr).trim()
        );
    }
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).context("peer.py output")?;
    let opencv_ms = v["median_ms"].as_f64().context("peer.py: median_ms")?;
    Ok(Peer {
        inkwash_ms,
        inkwash_cli_ms,
        opencv_ms,
        opencv_version: v["opencv"].as_str().unwrap_or("?").to_string(),
        ratio: opencv_ms / inkwash_ms,
    })
}

/// What `benches/peer.py` promises.
mod peer_py {
    /// Its exit status when `import cv2` fails.
    pub const NO_OPENCV: i32 = 3;
}
