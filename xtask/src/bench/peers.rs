//! The peers, each a whole process timed against inkwash's in the same run:
//! - `inkwash stylize` against OpenCV's `cv2.stylization`
//!   (`crates/inkwash-gpu/benches/peer.py`) on the same photo-like image ([`peer`]);
//! - `inkwash render` against Blender's EEVEE toon shading
//!   (`crates/inkwash-gpu/benches/blender_peer.py`) on the same mesh at the same size, one
//!   frame and a turntable ([`blender`]).

use std::path::Path;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use inkwash_gpu::{GpuContext, GpuRenderer};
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
    /// The `peer.py --once` process end to end (read, stylize, write), median wall ms.
    #[serde(default)]
    pub opencv_process_ms: Option<f64>,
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
    let mut r = GpuRenderer::new(ctx, super::config::default_options())?;
    let tex = inkwash_math::texture::ProceduralTextures::tile(params.seed);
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
    // Whole processes, in turn with inkwash's above: read, stylize, write.
    let mut v_once = Vec::new();
    for _ in 0..3 {
        let mut cmd = std::process::Command::new("python3");
        cmd.arg(&script)
            .arg("--once")
            .arg(&png)
            .arg(dir.join("opencv-once.png"));
        v_once.push(wall_ms(&mut cmd, "peer.py --once")?);
    }
    Ok(Peer {
        inkwash_ms,
        inkwash_cli_ms,
        opencv_ms,
        opencv_process_ms: Some(median(&v_once)),
        opencv_version: v["opencv"].as_str().unwrap_or("?").to_string(),
        ratio: opencv_ms / inkwash_ms,
    })
}

/// The wall time of running `cmd` to completion, in ms; an error (naming `what`) if it fails.
fn wall_ms(cmd: &mut std::process::Command, what: &str) -> Result<f64> {
    let start = Instant::now();
    let o = cmd.output().with_context(|| format!("cannot run {what}"))?;
    let ms = start.elapsed().as_secs_f64() * 1e3;
    if !o.status.success() {
        let err = String::from_utf8_lossy(&o.stderr);
        let last = err.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("").trim();
        bail!("{what} failed ({}): {last}", o.status);
    }
    Ok(ms)
}

/// The Blender peer, against `inkwash render` of the same mesh at the same size.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BlenderPeer {
    /// Blender's version line.
    pub version: String,
    /// The mesh (a file of `../shared/models`).
    pub mesh: String,
    /// Width and height.
    pub size: (u32, u32),
    /// Frames of the turntable.
    pub frames: u32,
    /// `inkwash render`, one frame, whole process, median wall ms.
    pub inkwash_one_ms: f64,
    /// Blender, one frame, whole process (under `xvfb-run`), median wall ms.
    pub blender_one_ms: f64,
    /// `inkwash render --turntable N`, whole process, wall ms.
    pub inkwash_turntable_ms: f64,
    /// Blender's animation of N frames, whole process, wall ms.
    pub blender_turntable_ms: f64,
}

impl BlenderPeer {
    /// Steady state per frame: what N frames cost beyond one, over N − 1.
    fn per_frame(turntable_ms: f64, one_ms: f64, frames: u32) -> f64 {
        (turntable_ms - one_ms) / f64::from(frames - 1)
    }

    /// inkwash's steady-state turntable frame, ms.
    pub fn inkwash_per_frame_ms(&self) -> f64 {
        Self::per_frame(self.inkwash_turntable_ms, self.inkwash_one_ms, self.frames)
    }

    /// Blender's steady-state animation frame, ms.
    pub fn blender_per_frame_ms(&self) -> f64 {
        Self::per_frame(self.blender_turntable_ms, self.blender_one_ms, self.frames)
    }
}

/// The mesh, size and turntable length of the Blender comparison.
const BLENDER_MESH: &str = "stanford-bunny.obj";
const BLENDER_SIZE: (u32, u32) = (1280, 720);
/// Long enough that what the frames cost beyond the first stands well above the
/// run-to-run noise of one process (8 frames left 0.7–2.6× between two runs).
const BLENDER_FRAMES: u32 = 24;

/// `inkwash render` of the Stanford bunny at 1280×720 (the release binary, watercolour
/// defaults), one frame and a 24-frame turntable, against `blender_peer.py` rendering the
/// same, all whole processes in turn. Needs `blender` and `xvfb-run` on the PATH (Debian's
/// `blender` and `xvfb`), the release binary and `../shared/models`; the error says which is
/// missing (the report then says "peer skipped: …").
pub(super) fn blender(out: &Path) -> Result<BlenderPeer> {
    let on_path = |tool: &str| {
        std::env::var_os("PATH").is_some_and(|p| std::env::split_paths(&p).any(|d| d.join(tool).is_file()))
    };
    for tool in ["blender", "xvfb-run"] {
        if !on_path(tool) {
            bail!("{tool} is not on the PATH (Debian: apt-get install blender xvfb)");
        }
    }
    let cli = crate::paths::target_dir().join("release").join("inkwash");
    if !cli.exists() {
        bail!("{} is not built (cargo build --release)", cli.display());
    }
    let mesh = crate::paths::root().join("../shared/models").join(BLENDER_MESH);
    if !mesh.is_file() {
        bail!("{} is missing", mesh.display());
    }
    let dir = out.join("blender");
    std::fs::create_dir_all(&dir)?;
    let script = crate::paths::root().join("crates/inkwash-gpu/benches/blender_peer.py");
    let (w, h) = BLENDER_SIZE;
    let n = BLENDER_FRAMES;
    let version = std::process::Command::new("blender")
        .arg("--version")
        .output()
        .ok()
        .and_then(|o| String::from_utf8_lossy(&o.stdout).lines().next().map(str::to_string))
        .unwrap_or_else(|| "Blender (version unknown)".into());
    let blender = |target: &Path, frames: u32| {
        let mut c = std::process::Command::new("xvfb-run");
        c.args(["-a", "blender", "-b", "--factory-startup", "-P"])
            .arg(&script)
            .arg("--")
            .arg(&mesh)
            .arg(w.to_string())
            .arg(h.to_string())
            .arg(target)
            .arg(frames.to_string());
        c
    };
    let inkwash = |target: &Path, turntable: Option<u32>| {
        let mut c = std::process::Command::new(&cli);
        c.arg("render")
            .arg(&mesh)
            .args([
                "--backend",
                "gpu",
                "--width",
                &w.to_string(),
                "--height",
                &h.to_string(),
                "-o",
            ])
            .arg(target);
        if let Some(n) = turntable {
            c.args(["--turntable", &n.to_string()]);
        }
        c
    };
    let (mut ink1, mut bl1) = (Vec::new(), Vec::new());
    for _ in 0..3 {
        ink1.push(wall_ms(&mut inkwash(&dir.join("inkwash.png"), None), "inkwash render")?);
        bl1.push(wall_ms(&mut blender(&dir.join("blender.png"), 1), "blender_peer.py")?);
    }
    let ink_n = wall_ms(
        &mut inkwash(&dir.join("inkwash-turntable").join("%04d.png"), Some(n)),
        "inkwash render --turntable",
    )?;
    let bl_n = wall_ms(
        &mut blender(&dir.join("blender-turntable").join("####.png"), n),
        "blender_peer.py (turntable)",
    )?;
    Ok(BlenderPeer {
        version,
        mesh: BLENDER_MESH.into(),
        size: BLENDER_SIZE,
        frames: n,
        inkwash_one_ms: median(&ink1),
        blender_one_ms: median(&bl1),
        inkwash_turntable_ms: ink_n,
        blender_turntable_ms: bl_n,
    })
}

/// What `benches/peer.py` promises.
mod peer_py {
    /// Its exit status when `import cv2` fails.
    pub const NO_OPENCV: i32 = 3;
}
