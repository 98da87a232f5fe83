//! A golden case: `goldens/<name>.toml`, what it renders and how closely it must match
//! `goldens/<name>.png`.
//!
//! ```toml
//! description = "The teapot in the watercolour style, default parameters"
//! command = "render"            # render | stylize
//! scene = "teapot"              # a built-in | models/<file>.obj (../shared/models) | tests/<file> (the repository's fixtures)
//! camera = "view"               # optional: a glTF scene's camera (`render --camera`)
//! style = "watercolour"         # watercolour | ink
//! width = 256
//! height = 192
//! backend = "gpu"               # gpu | cpu
//! passes = ["geometry", "wobble", "edge", "pigment", "paper"]   # checked by `cargo xtask tidy`
//!
//! [params]                      # a preset (`inkwash render --preset`): any parameter
//! edge_density = 1.8
//!
//! [params.material."apple"]     # its material tables: the faces of material `apple`
//! bleeding = 4.0
//!
//! [tolerance]                   # each line names the device that bounds it
//! flip_mean = 0.0   # <device>: <why>
//! flip_p99 = 0.0    # …
//! max_abs = 0       # … (8-bit units)
//! mean_abs = 0.0    # … (8-bit units)
//! ```
//!
//! `stylize` cases name an `input` (under `goldens/`) instead of a scene and take its size.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use inkwash_engine::cli::Backend;
use inkwash_math::params::Preset;
use inkwash_math::post::PostParams;
use inkwash_math::{Params, Style};
use serde::Deserialize;

/// The longest side a golden may have, to keep the repository light.
pub const MAX_SIDE: u32 = 256;

/// What a case runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Command {
    /// `inkwash render`: a scene through the whole pipeline.
    Render,
    /// `inkwash stylize`: the post passes over an input image.
    Stylize,
}

/// The backend a case runs on. `auto` is not allowed: a golden states where it was made.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CaseBackend {
    /// The wgpu pipeline (lavapipe in CI).
    Gpu,
    /// The CPU reference renderer.
    Cpu,
}

impl CaseBackend {
    /// The pipeline's backend.
    pub fn backend(self) -> Backend {
        match self {
            CaseBackend::Gpu => Backend::Gpu,
            CaseBackend::Cpu => Backend::Cpu,
        }
    }
    /// `gpu` or `cpu`, as `Rendered::backend` names it.
    pub fn name(self) -> &'static str {
        match self {
            CaseBackend::Gpu => "gpu",
            CaseBackend::Cpu => "cpu",
        }
    }
}

/// How far the actual image may be from the golden. Each bound is inclusive.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerance {
    /// Mean of the FLIP error map (0 = identical, 1 = maximally different).
    pub flip_mean: f64,
    /// 99th percentile of the FLIP error map.
    pub flip_p99: f64,
    /// Largest absolute difference of any channel of any pixel, 8-bit units. `None`
    /// (left out): not bounded, allowed only in a GPU case's bound for unknown devices, where
    /// another rasteriser may cover a silhouette pixel the other way and change it fully
    /// (the FLIP and mean bounds still hold the image); a measured device
    /// (`goldens/devices/`) and every CPU case bound it.
    #[serde(default)]
    pub max_abs: Option<f64>,
    /// Mean absolute difference over every channel of every pixel, 8-bit units.
    pub mean_abs: f64,
}

impl Tolerance {
    /// The bounds as `(metric name, bound)`, in report order.
    pub fn bounds(&self) -> [(&'static str, f64); 4] {
        [
            ("flip_mean", self.flip_mean),
            ("flip_p99", self.flip_p99),
            ("max_abs", self.max_abs.unwrap_or(f64::INFINITY)),
            ("mean_abs", self.mean_abs),
        ]
    }
}

/// The TOML form of a case, as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CaseFile {
    description: String,
    command: Command,
    scene: Option<String>,
    /// A camera of a glTF scene (its index or name), instead of framing.
    camera: Option<String>,
    input: Option<String>,
    style: Style,
    width: Option<u32>,
    height: Option<u32>,
    backend: CaseBackend,
    passes: Vec<String>,
    #[serde(default)]
    params: Preset,
    tolerance: Tolerance,
}

/// A loaded, checked golden case.
#[derive(Clone, Debug)]
pub struct Case {
    /// The file stem: `goldens/<name>.toml`, `goldens/<name>.png`.
    pub name: String,
    /// The case's TOML file.
    pub toml_path: PathBuf,
    /// The golden PNG (it may not exist yet).
    pub png_path: PathBuf,
    /// One line saying what the case covers.
    pub description: String,
    /// render or stylize.
    pub command: Command,
    /// The scene spec as written (`teapot`, `models/ogre.obj`), render only.
    pub scene: Option<String>,
    /// The glTF camera it renders through (`render --camera`), if any.
    pub camera: Option<String>,
    /// The input PNG, stylize only.
    pub input: Option<PathBuf>,
    /// The painting style.
    pub style: Style,
    /// Output size; for stylize, checked against the input's size when given.
    pub size: Option<(u32, u32)>,
    /// Where it runs.
    pub backend: CaseBackend,
    /// The passes the TOML says it exercises (checked against [`Case::exercised_passes`]).
    pub declared_passes: Vec<String>,
    /// The preset as written.
    pub preset: Preset,
    /// The effective parameters: the style's defaults with the preset applied.
    pub params: Params,
    /// The thresholds.
    pub tolerance: Tolerance,
}

impl Case {
    /// Parses and checks `goldens/<name>.toml`.
    pub fn load(path: &Path) -> Result<Case> {
        let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
        Case::parse(path, &text)
    }

    /// Parses and checks case text read from `path`.
    pub fn parse(path: &Path, text: &str) -> Result<Case> {
        let shown = crate::paths::display(path);
        let file: CaseFile =
            toml::from_str(text).map_err(|e| anyhow::anyhow!("{shown}: {}", e.to_string().trim_end()))?;
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .with_context(|| format!("{shown}: bad file name"))?
            .to_string();
        let dir = path.parent().unwrap_or(Path::new("."));
        if let Some(s) = file.params.style {
            if s != file.style {
                bail!(
                    "{shown}: [params] style = {:?} contradicts style = {:?}; set it once, at the top",
                    s.name(),
                    file.style.name()
                );
            }
        }
        let mut params = Params::for_style(file.style);
        file.params.apply(&mut params);
        params.style = file.style;
        inkwash_engine::setup::validate_params(&params).with_context(|| format!("{shown}: [params]"))?;
        for (name, table) in &file.params.material {
            if let Some(problem) = inkwash_engine::setup::table_problem(table) {
                bail!("{shown}: [params.material.{name:?}]: {problem}");
            }
        }
        let size = match (file.width, file.height) {
            (Some(w), Some(h)) => {
                if w == 0 || h == 0 || w.max(h) > MAX_SIDE {
                    bail!("{shown}: {w}×{h}: each side must be 1..={MAX_SIDE} (goldens stay small)");
                }
                Some((w, h))
            }
            (None, None) => None,
            _ => bail!("{shown}: give both width and height, or neither"),
        };
        let (scene, input) = match file.command {
            Command::Render => {
                let Some(scene) = file.scene.clone() else {
                    bail!("{shown}: command = \"render\" needs a scene")
                };
                if file.input.is_some() {
                    bail!("{shown}: command = \"render\" takes a scene, not an input");
                }
                if size.is_none() {
                    bail!("{shown}: command = \"render\" needs width and height");
                }
                (Some(scene), None)
            }
            Command::Stylize => {
                let Some(input) = &file.input else {
                    bail!("{shown}: command = \"stylize\" needs an input PNG")
                };
                if file.scene.is_some() {
                    bail!("{shown}: command = \"stylize\" takes an input, not a scene");
                }
                (None, Some(dir.join(input)))
            }
        };
        if file.tolerance.max_abs.is_none() && file.backend == CaseBackend::Cpu {
            bail!("{shown}: [tolerance] needs max_abs: the CPU reference renderer is exact");
        }
        for (metric, bound) in file.tolerance.bounds() {
            if metric == "max_abs" && file.tolerance.max_abs.is_none() {
                continue;
            }
            if !(bound >= 0.0 && bound.is_finite()) {
                bail!("{shown}: [tolerance] {metric} = {bound} must be a finite number ≥ 0");
            }
        }
        Ok(Case {
            png_path: dir.join(format!("{name}.png")),
            toml_path: path.to_path_buf(),
            name,
            description: file.description,
            command: file.command,
            scene,
            camera: file.camera,
            input,
            style: file.style,
            size,
            backend: file.backend,
            declared_passes: file.passes,
            preset: file.params,
            params,
            tolerance: file.tolerance,
        })
    }

    /// The scene spec the pipeline loads: built-ins as written, `models/<file>` resolved to
    /// `../shared/models/<file>`.
    pub fn scene_spec(&self) -> Option<String> {
        let scene = self.scene.as_deref()?;
        Some(if let Some(file) = scene.strip_prefix("models/") {
            crate::paths::shared_models().join(file).display().to_string()
        } else if let Some(file) = scene.strip_prefix("tests/") {
            // The repository's own fixtures (tests/gltf/).
            crate::paths::root().join("tests").join(file).display().to_string()
        } else {
            scene.to_string()
        })
    }

    /// The passes this case exercises, computed from its parameters, in pipeline order:
    /// `geometry` for every render, and each post pass whose parameters are not its identity
    /// (exactly the test the pipelines use to skip a pass).
    pub fn exercised_passes(&self) -> Vec<&'static str> {
        exercised_passes(self.command, &self.params, &self.material_params())
    }

    /// The parameters of each `[params.material."NAME"]` table: the case's with the table
    /// applied, in name order.
    pub fn material_params(&self) -> Vec<Params> {
        self.material_tables()
            .values()
            .map(|t| {
                let mut p = self.params;
                t.apply(&mut p);
                p
            })
            .collect()
    }

    /// The material tables the case renders with: a glTF scene's own (its materials'
    /// `extras.inkwash`, `inkwash_engine::pipeline::file_tables`) with the case's
    /// `[params.material."NAME"]` tables over them. A scene that fails to load has none here
    /// (rendering the case reports why).
    pub fn material_tables(&self) -> inkwash_engine::setup::MaterialTables {
        let mut tables = inkwash_engine::setup::MaterialTables::new();
        let is_gltf = |s: &str| s.ends_with(".gltf") || s.ends_with(".glb");
        if let Some(spec) = self.scene_spec().filter(|s| is_gltf(s)) {
            if let Ok(mesh) = inkwash_scene::load_scene(&spec) {
                tables = inkwash_engine::pipeline::file_tables(&mesh).unwrap_or_default();
            }
        }
        inkwash_engine::setup::merge_tables(&mut tables, &self.preset.material);
        tables
    }
}

/// The passes a `command` with `params` runs, with `materials` the parameters of its
/// directed materials (see [`Case::exercised_passes`]): a post pass runs when it is not
/// its identity under the frame's parameters or under a material's.
pub fn exercised_passes(command: Command, params: &Params, materials: &[Params]) -> Vec<&'static str> {
    let posts: Vec<PostParams<f32>> = std::iter::once(params).chain(materials).map(PostParams::new).collect();
    inkwash_math::registry::PASSES
        .iter()
        .filter(|p| {
            if p.is_post() {
                posts.iter().any(|post| !p.is_identity(post))
            } else {
                command == Command::Render
            }
        })
        .map(|p| p.name)
        .collect()
}

/// Every case in `dir` (`*.toml`), sorted by name. Any that fails to load is an error.
pub fn load_all(dir: &Path) -> Result<Vec<Case>> {
    toml_files(dir)?.iter().map(|p| Case::load(p)).collect()
}

/// The `*.toml` files directly in `dir`, in name order (the cases of `goldens/`, the device
/// files of `goldens/devices/`).
///
/// # Errors
///
/// `dir` cannot be read.
pub fn toml_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot read {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    Ok(paths)
}
