//! Command-line definitions (clap). Names here are a contract: later work and outside
//! checks depend on them.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

use crate::output::{DumpFormat, PngCompression};
use inkwash_math::params::{Flag, ParamInfo, ParamKey, Preset, PARAMS};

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
    /// A .obj, .gltf or .glb path, or a built-in scene: teapot | sphere | torus | still-life
    /// [default: teapot].
    pub scene: Option<String>,
    /// The scene of a glTF file to render, by index or name [default: the file's default
    /// scene].
    #[arg(long, value_name = "N|NAME")]
    pub gltf_scene: Option<String>,
    /// Render through a camera of the glTF file, by index or name, instead of framing the
    /// scene (its vertical field of view kept, the horizontal following the output's aspect).
    #[arg(long, value_name = "NAME|INDEX", conflicts_with = "turntable")]
    pub camera: Option<String>,
    /// Say on stderr what the scene file holds that is not rendered (a glTF file's
    /// animations, which leave the rest pose; a base colour texture without its texture
    /// coordinates).
    #[arg(long)]
    pub verbose: bool,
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
    /// PNG compression of the outputs and dumps: fast | default | best (the pixels are the
    /// same; only the file size and the time to write it differ).
    #[arg(long, value_enum, default_value_t = PngCompression::Fast)]
    pub png_compression: PngCompression,
    /// Render N frames (for timing); the last one is written.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub repeat: u32,
    /// Write per-pass GPU timings as JSON here.
    #[arg(long, value_name = "PATH.json")]
    pub timings: Option<PathBuf>,
    /// GPU post chain: multipass | fused [default: fused, or multipass with --dump-passes].
    #[arg(long, value_parser = parse_variant)]
    pub variant: Option<inkwash_gpu::Variant>,
    /// GPU intermediate format: rgba8unorm | rgba16float | rgba32float [default: rgba32float,
    /// or the most precise one the adapter renders to].
    #[arg(long, value_parser = parse_format)]
    pub intermediate_format: Option<inkwash_gpu::IntermediateFormat>,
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
    /// A .obj, .gltf or .glb path, or a built-in scene: teapot | sphere | torus | still-life
    /// [default: teapot].
    pub scene: Option<String>,
    /// The scene of a glTF file to show, by index or name [default: the file's default
    /// scene].
    #[arg(long, value_name = "N|NAME")]
    pub gltf_scene: Option<String>,
    /// Start looking through a camera of the glTF file, by index or name (a perspective
    /// camera, levelled: the orbit camera keeps y up).
    #[arg(long, value_name = "NAME|INDEX")]
    pub camera: Option<String>,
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
    /// The parameters' flags, one per row of the parameter table.
    #[command(flatten)]
    pub params: ParamFlags,
    /// Grey paper texture PNG (read as luma), replacing the procedural grain.
    #[arg(long, value_name = "PNG")]
    pub paper_texture: Option<PathBuf>,
    /// Grey turbulence texture PNG (read as luma), replacing the procedural noise.
    #[arg(long, value_name = "PNG")]
    pub turbulence_texture: Option<PathBuf>,
    /// Paper normal-map PNG (rgb = normal·0.5 + 0.5), replacing the one derived from the grain.
    #[arg(long, value_name = "PNG")]
    pub paper_normal: Option<PathBuf>,
}

/// The parameters set on the command line, as a partial [`Preset`]: one flag per row of the
/// parameter table with a [`ParamInfo::flag`], `--<name with - for _>`, its value parsed
/// as the field's type ([`Preset::parse_field`]). Built from the table, so a new parameter
/// needs no edit here.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParamFlags(pub Preset);

/// The rows of the parameter table that have a flag, with the flag's long name.
fn param_flags() -> impl Iterator<Item = (&'static ParamInfo, Flag, &'static str)> {
    static LONGS: std::sync::LazyLock<Vec<String>> =
        std::sync::LazyLock::new(|| PARAMS.iter().map(|i| i.name.replace('_', "-")).collect());
    PARAMS
        .iter()
        .zip(LONGS.iter())
        .filter_map(|(info, long)| Some((info, info.flag?, long.as_str())))
}

impl clap::FromArgMatches for ParamFlags {
    fn from_arg_matches(m: &clap::ArgMatches) -> Result<Self, clap::Error> {
        let mut flags = ParamFlags::default();
        flags.update_from_arg_matches(m)?;
        Ok(flags)
    }

    fn update_from_arg_matches(&mut self, m: &clap::ArgMatches) -> Result<(), clap::Error> {
        for (info, flag, _) in param_flags() {
            let text = match flag.value {
                None => m.get_flag(info.name).then_some("true"),
                Some(_) => m.get_one::<String>(info.name).map(String::as_str),
            };
            if let Some(text) = text {
                self.0
                    .parse_field(info.key, text)
                    .map_err(|e| clap::Error::raw(clap::error::ErrorKind::ValueValidation, e))?;
            }
        }
        Ok(())
    }
}

impl clap::Args for ParamFlags {
    fn augment_args(cmd: clap::Command) -> clap::Command {
        cmd.args(param_flags().map(|(info, flag, long)| {
            let help = flag.help.strip_suffix('.').unwrap_or(flag.help);
            let arg = clap::Arg::new(info.name).long(long).help(help);
            match flag.value {
                None => arg.action(clap::ArgAction::SetTrue),
                Some(value_name) => {
                    let key = info.key;
                    arg.value_name(value_name)
                        .allow_hyphen_values(true)
                        .value_parser(move |s: &str| check_flag(key, flag, s))
                }
            }
        }))
    }

    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        Self::augment_args(cmd)
    }
}

/// A flag's value as clap validates it (a usage error, exit code 2, when it is not a value
/// of the parameter's type, or not > 0 for a `positive` flag); the text itself is kept and
/// parsed again into the preset.
fn check_flag(key: ParamKey, flag: Flag, s: &str) -> Result<String, String> {
    let mut scratch = Preset::default();
    scratch.parse_field(key, s)?;
    if flag.positive && parse_f32(s)? <= 0.0 {
        return Err(format!("'{s}' must be greater than 0"));
    }
    Ok(s.to_string())
}

fn parse_style(s: &str) -> Result<inkwash_math::Style, String> {
    <inkwash_math::Style as inkwash_math::params::ParamValue>::parse_text(s)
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

/// A finite `f32`; NaN and infinities are rejected (see [`inkwash_math::params::parse_f32`]).
pub use inkwash_math::params::parse_f32;
