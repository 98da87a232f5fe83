//! Command-line definitions (clap). Names here are a contract: later work and outside
//! checks depend on them.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

use crate::output::DumpFormat;

/// inkwash: render 3D scenes as watercolour or Chinese-ink paintings.
#[derive(Parser, Debug)]
#[command(name = "inkwash", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render a scene (an OBJ file or a built-in) as a painting.
    Render(RenderArgs),
    /// Apply the post passes (wobble, edges, pigment, paper) to an image.
    Stylize(StylizeArgs),
    /// Open the interactive viewer: every parameter live, orbit camera, debug views.
    View(ViewArgs),
}

/// Which renderer runs the frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Backend {
    /// The GPU if an adapter exists, else the CPU reference with a notice on stderr.
    Auto,
    /// The GPU (wgpu); an error if there is no adapter.
    Gpu,
    /// The CPU reference renderer.
    Cpu,
}

/// `inkwash render`.
#[derive(Args, Debug)]
pub struct RenderArgs {
    /// A .obj path, or a built-in scene: teapot | sphere | torus [default: teapot].
    pub scene: Option<String>,
    /// Output PNG path.
    #[arg(short, long, default_value = "inkwash.png")]
    pub out: PathBuf,
    /// Output width in pixels.
    #[arg(long, default_value_t = 1280, value_parser = parse_size)]
    pub width: u32,
    /// Output height in pixels.
    #[arg(long, default_value_t = 720, value_parser = parse_size)]
    pub height: u32,
    /// Render N frames orbiting the object (one full turn); `-o` takes a frame-number
    /// pattern such as `frames/%04d.png`.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub turntable: Option<u32>,
    /// Also write the frames as one animated PNG.
    #[arg(long, value_name = "PATH")]
    pub apng: Option<PathBuf>,
    /// Also write the frames as one animated GIF.
    #[arg(long, value_name = "PATH")]
    pub gif: Option<PathBuf>,
    /// Render every job of a TOML batch file in one process (see the README).
    #[arg(long, value_name = "JOBS.toml", conflicts_with_all = ["scene", "turntable"])]
    pub batch: Option<PathBuf>,
    /// Style, backend, pass dumps.
    #[command(flatten)]
    pub common: CommonArgs,
    /// Effect parameters.
    #[command(flatten)]
    pub effect: EffectArgs,
}

/// The options `render` and `stylize` share, besides the effect parameters.
#[derive(Args, Debug)]
pub struct CommonArgs {
    /// Painting style: watercolour (or watercolor) | ink.
    #[arg(long, value_parser = parse_style)]
    pub style: Option<inkwash_math::Style>,
    /// Renderer: auto | gpu | cpu.
    #[arg(long, value_enum, default_value_t = Backend::Auto)]
    pub backend: Backend,
    /// Write every intermediate buffer (geometry colour, normals, depth, each pass) here,
    /// with a `passes.json` sidecar.
    #[arg(long, value_name = "DIR")]
    pub dump_passes: Option<PathBuf>,
    /// File format of --dump-passes: png | png16 | exr.
    #[arg(long, value_enum, default_value_t = DumpFormat::Png, requires = "dump_passes")]
    pub format: DumpFormat,
    /// Render N frames (for timing); the last one is written.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub repeat: u32,
    /// Write per-pass GPU timings as JSON here.
    #[arg(long, value_name = "PATH.json")]
    pub timings: Option<PathBuf>,
    /// GPU post chain: multipass | fused.
    #[arg(long, default_value = "multipass", value_parser = parse_variant)]
    pub variant: inkwash_gpu::Variant,
    /// GPU intermediate format: rgba8unorm | rgba16float | rgba32float.
    #[arg(long, default_value = "rgba32float", value_parser = parse_format)]
    pub intermediate_format: inkwash_gpu::IntermediateFormat,
}

fn parse_variant(s: &str) -> Result<inkwash_gpu::Variant, String> {
    s.parse::<inkwash_gpu::Variant>().map_err(|e| e.to_string())
}

fn parse_format(s: &str) -> Result<inkwash_gpu::IntermediateFormat, String> {
    s.parse::<inkwash_gpu::IntermediateFormat>().map_err(|e| e.to_string())
}

/// `inkwash stylize`.
#[derive(Args, Debug)]
pub struct StylizeArgs {
    /// The input PNG, treated as the geometry pass's output.
    pub input: PathBuf,
    /// Output PNG path.
    #[arg(short, long)]
    pub out: PathBuf,
    /// Style (whose post-pass defaults apply), backend, pass dumps.
    #[command(flatten)]
    pub common: CommonArgs,
    /// Effect parameters.
    #[command(flatten)]
    pub effect: EffectArgs,
}

/// `inkwash view`.
#[derive(Args, Debug)]
pub struct ViewArgs {
    /// A .obj path, or a built-in scene: teapot | sphere | torus [default: teapot].
    pub scene: Option<String>,
    /// Initial window width in pixels.
    #[arg(long, default_value_t = 1280, value_parser = parse_size)]
    pub width: u32,
    /// Initial window height in pixels.
    #[arg(long, default_value_t = 800, value_parser = parse_size)]
    pub height: u32,
    /// Rebuild the pipelines when a file in shaders/ changes (errors show in the window).
    #[arg(long)]
    pub watch_shaders: bool,
    /// Exit after N frames have been shown (for tests and screenshots).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub exit_after_frames: Option<u64>,
    /// With --exit-after-frames: write the 3D view (not the panel) to this PNG.
    #[arg(long, value_name = "PATH", requires = "exit_after_frames")]
    pub screenshot: Option<PathBuf>,
    /// With --exit-after-frames: write the whole window (panel and painting) to this PNG.
    #[arg(long, value_name = "PATH", requires = "exit_after_frames")]
    pub screenshot_window: Option<PathBuf>,
    /// Style, backend (the viewer needs the GPU), pipeline variant and format.
    #[command(flatten)]
    pub common: CommonArgs,
    /// Effect parameters.
    #[command(flatten)]
    pub effect: EffectArgs,
}

/// Every effect parameter; each overrides the preset, which overrides the style's defaults.
#[derive(Args, Debug, Default)]
pub struct EffectArgs {
    /// TOML preset with any of the parameters below (keys are the flag names with `_`).
    #[arg(long, value_name = "PATH.toml")]
    pub preset: Option<PathBuf>,
    /// Paint colour R,G,B in [0, 1] (ink colour in the ink style).
    #[arg(long, value_name = "R,G,B", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub color: Option<[f32; 3]>,
    /// Light direction X,Y,Z in view space (x right, y up, z towards the viewer).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub light: Option<[f32; 3]>,
    /// Cel band thresholds on N·L, strict `>`, in order.
    #[arg(long, value_name = "A,B,C", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub cel_thresholds: Option<[f32; 3]>,
    /// Cel band colour scales, brightest band first.
    #[arg(long, value_name = "A,B,C,D", value_parser = parse_vec4, allow_hyphen_values = true)]
    pub cel_scales: Option<[f32; 4]>,
    /// Ink: width of the dark silhouette band in |N·V|.
    #[arg(long, value_name = "W", value_parser = parse_f32, allow_hyphen_values = true)]
    pub silhouette_width: Option<f32>,
    /// Ink: darkness of the unlit interior, 0 (white) to 1 (full ink).
    #[arg(long, value_name = "K", value_parser = parse_f32, allow_hyphen_values = true)]
    pub ink_darkness: Option<f32>,
    /// Wobble distortion D in uv units (0 = off).
    #[arg(long, value_name = "D", value_parser = parse_f32, allow_hyphen_values = true)]
    pub wobble: Option<f32>,
    /// Use the centred wobble (paper − 0.5)·D.
    #[arg(long)]
    pub wobble_centred: bool,
    /// Edge measure above which a pixel is an edge.
    #[arg(long, value_name = "T", value_parser = parse_f32, allow_hyphen_values = true)]
    pub edge_threshold: Option<f32>,
    /// Edge darkening density (1 = off).
    #[arg(long, value_name = "D", value_parser = parse_f32, allow_hyphen_values = true)]
    pub edge_density: Option<f32>,
    /// Turbulence-flow β (0 = off).
    #[arg(long, value_name = "B", value_parser = parse_f32, allow_hyphen_values = true)]
    pub turbulence_beta: Option<f32>,
    /// Pigment-dispersion β (0 = off).
    #[arg(long, value_name = "B", value_parser = parse_f32, allow_hyphen_values = true)]
    pub dispersion_beta: Option<f32>,
    /// Where the turbulence and dispersion noise lives: `screen` (fixed to the image, the
    /// thesis's form) or `object` (attached to the surface, so it moves with the object in a
    /// turntable; no "shower door"). The paper grain and paper lighting stay on the screen.
    #[arg(long, value_name = "SPACE", value_parser = parse_pigment_space)]
    pub pigment_space: Option<inkwash_math::params::PigmentSpace>,
    /// Paper lighting strength (0 = off, 1 = full).
    #[arg(long, value_name = "S", value_parser = parse_f32, allow_hyphen_values = true)]
    pub paper_strength: Option<f32>,
    /// Light direction for the paper normal map, view space.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub paper_light: Option<[f32; 3]>,
    /// Grey paper texture PNG (read as luma), replacing the procedural grain.
    #[arg(long, value_name = "PNG")]
    pub paper_texture: Option<PathBuf>,
    /// Grey turbulence texture PNG (read as luma), replacing the procedural noise.
    #[arg(long, value_name = "PNG")]
    pub turbulence_texture: Option<PathBuf>,
    /// Paper normal-map PNG (rgb = normal·0.5 + 0.5), replacing the one derived from the grain.
    #[arg(long, value_name = "PNG")]
    pub paper_normal: Option<PathBuf>,
    /// Texture tiling: one texture texel covers K output pixels.
    #[arg(long, value_name = "K", value_parser = parse_positive, allow_hyphen_values = true)]
    pub texture_scale: Option<f32>,
    /// Seed of the procedural textures.
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub seed: Option<u64>,
}

fn parse_pigment_space(s: &str) -> Result<inkwash_math::params::PigmentSpace, String> {
    inkwash_math::params::PigmentSpace::parse(s)
        .ok_or_else(|| format!("unknown pigment space '{s}' (expected screen or object)"))
}

fn parse_style(s: &str) -> Result<inkwash_math::Style, String> {
    inkwash_math::Style::parse(s)
        .ok_or_else(|| format!("unknown style '{s}' (expected watercolour, watercolor or ink)"))
}

/// The largest output side: the 2D texture-size limit of common GPUs and of lavapipe; a CPU
/// render of that size still fits in memory.
pub const MAX_SIZE: u32 = 16384;

fn parse_size(s: &str) -> Result<u32, String> {
    let v: u32 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a whole number of pixels"))?;
    if v == 0 {
        return Err("must be at least 1 pixel".into());
    }
    if v > MAX_SIZE {
        return Err(format!("{v} pixels is above the maximum of {MAX_SIZE}"));
    }
    Ok(v)
}

/// A finite `f32`; NaN and infinities are rejected.
pub fn parse_f32(s: &str) -> Result<f32, String> {
    let v: f32 = s.trim().parse().map_err(|_| format!("'{s}' is not a number"))?;
    if !v.is_finite() {
        return Err(format!("'{s}' is not a finite number"));
    }
    Ok(v)
}

fn parse_positive(s: &str) -> Result<f32, String> {
    let v = parse_f32(s)?;
    if v <= 0.0 {
        return Err(format!("'{s}' must be greater than 0"));
    }
    Ok(v)
}

fn parse_list<const N: usize>(s: &str) -> Result<[f32; N], String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != N {
        return Err(format!("'{s}' needs {N} comma-separated numbers, got {}", parts.len()));
    }
    let mut out = [0.0; N];
    for (o, p) in out.iter_mut().zip(parts) {
        *o = parse_f32(p)?;
    }
    Ok(out)
}

fn parse_vec3(s: &str) -> Result<[f32; 3], String> {
    parse_list::<3>(s)
}

fn parse_vec4(s: &str) -> Result<[f32; 4], String> {
    parse_list::<4>(s)
}
