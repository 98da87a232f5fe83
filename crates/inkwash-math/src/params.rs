//! Every user-facing parameter, with the defaults of each style, and the TOML preset form.

pub use crate::pigment::PigmentSpace;

/// Which painting style the geometry pass shades with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Style {
    /// Cel shading (four bands) followed by the post passes.
    #[default]
    #[cfg_attr(feature = "serde", serde(alias = "watercolor"))]
    Watercolour,
    /// Ink shading (dark silhouette, grey-to-white interior) followed by the post passes.
    Ink,
}

impl Style {
    /// Parses `watercolour`, `watercolor` or `ink` (case-insensitive).
    pub fn parse(s: &str) -> Option<Style> {
        match s.to_ascii_lowercase().as_str() {
            "watercolour" | "watercolor" => Some(Style::Watercolour),
            "ink" => Some(Style::Ink),
            _ => None,
        }
    }

    /// The canonical name: `watercolour` or `ink`.
    pub fn name(self) -> &'static str {
        match self {
            Style::Watercolour => "watercolour",
            Style::Ink => "ink",
        }
    }
}

/// Every effect parameter. Plain `f32`s, as uploaded to the GPU; the CPU reference converts
/// them to its float type.
///
/// Directions (`light`, `paper_light`) are in view space: x right, y up, z towards the
/// viewer. Colours are RGB in \[0,1\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// Shading style of the geometry pass.
    pub style: Style,
    /// Paint colour (watercolour) or ink colour (ink), for objects without an MTL `Kd`.
    pub color: [f32; 3],
    /// Light direction L, view space (normalised before use; zero or NaN → (0, 0, 1)).
    pub light: [f32; 3],
    /// Cel band thresholds on `N·L`, compared with strict `>` in order.
    pub cel_thresholds: [f32; 3],
    /// Cel band scales: above threshold 0, 1, 2, and below all.
    pub cel_scales: [f32; 4],
    /// Ink: width of the dark silhouette band in `|N·V|` (0 < w).
    pub silhouette_width: f32,
    /// Ink: how dark the unlit interior is (0 = white, 1 = full ink).
    pub ink_darkness: f32,
    /// Wobble distortion D in uv units; 0 is the identity.
    pub wobble: f32,
    /// Use the centred wobble `(paper − 0.5)·D` instead of `paper·D`.
    pub wobble_centred: bool,
    /// Edge measure above which a pixel counts as an edge.
    pub edge_threshold: f32,
    /// Edge darkening density `d_edge` for eq. 3.1; 1 is the identity.
    pub edge_density: f32,
    /// Turbulence-flow β for eq. 3.2; 0 is the identity.
    pub turbulence_beta: f32,
    /// Pigment-dispersion β for eq. 3.2; 0 is the identity.
    pub dispersion_beta: f32,
    /// Where the turbulence and dispersion noise lives: on the screen (default) or on the
    /// surface (`object`, temporally coherent; see [`PigmentSpace`]).
    pub pigment_space: PigmentSpace,
    /// Paper lighting strength s; 0 is the identity, 1 the seed's form.
    pub paper_strength: f32,
    /// Light direction for the paper normal map, view space.
    pub paper_light: [f32; 3],
    /// Texture tiling: one texture texel covers `texture_scale` output pixels.
    pub texture_scale: f32,
    /// Seed of the procedural textures.
    pub seed: u64,
}

/// Why a [`Params`] cannot be rendered (see [`Params::check`]).
#[derive(Clone, Debug, PartialEq)]
pub enum ParamError {
    /// A parameter (named by its preset key) holds NaN or ±Inf.
    NotFinite {
        /// The preset key, e.g. `edge_density`.
        key: &'static str,
        /// Its value (one element for a scalar).
        value: Vec<f32>,
    },
    /// `texture_scale` is zero or negative.
    TextureScale(f32),
}

impl ParamError {
    /// The preset key of the offending parameter.
    pub fn key(&self) -> &'static str {
        match self {
            ParamError::NotFinite { key, .. } => key,
            ParamError::TextureScale(_) => "texture_scale",
        }
    }
}

impl std::fmt::Display for ParamError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParamError::NotFinite { key, value } if value.len() == 1 => {
                write!(f, "{key} = {} is not a finite number", value[0])
            }
            ParamError::NotFinite { key, value } => write!(f, "{key} = {value:?} has a non-finite component"),
            ParamError::TextureScale(s) => write!(f, "texture_scale = {s} must be greater than 0"),
        }
    }
}

impl std::error::Error for ParamError {}

impl Params {
    /// Rejects what no render can use: a NaN or ±Inf in any parameter, or a
    /// `texture_scale` ≤ 0. (The formulas themselves are total — the shaders and mirrors
    /// sanitise — but a user who typed `nan` should hear about it rather than get the
    /// identity.) Scalars are checked before vectors, in the preset's key order.
    pub fn check(&self) -> Result<(), ParamError> {
        let p = self;
        let scalars = [
            ("silhouette_width", p.silhouette_width),
            ("ink_darkness", p.ink_darkness),
            ("wobble", p.wobble),
            ("edge_threshold", p.edge_threshold),
            ("edge_density", p.edge_density),
            ("turbulence_beta", p.turbulence_beta),
            ("dispersion_beta", p.dispersion_beta),
            ("paper_strength", p.paper_strength),
            ("texture_scale", p.texture_scale),
        ];
        let vectors: [(&'static str, &[f32]); 5] = [
            ("color", &p.color),
            ("light", &p.light),
            ("cel_thresholds", &p.cel_thresholds),
            ("cel_scales", &p.cel_scales),
            ("paper_light", &p.paper_light),
        ];
        let all = scalars
            .iter()
            .map(|(k, v)| (*k, std::slice::from_ref(v)))
            .chain(vectors);
        for (key, value) in all {
            if value.iter().any(|x| !x.is_finite()) {
                return Err(ParamError::NotFinite {
                    key,
                    value: value.to_vec(),
                });
            }
        }
        if p.texture_scale <= 0.0 {
            return Err(ParamError::TextureScale(p.texture_scale));
        }
        Ok(())
    }

    /// The defaults of a style.
    ///
    /// Watercolour: a blue wash on cold-press paper. Ink: near-black ink with strong
    /// edges and dispersion, the seed's "ink painting on watercolour paper".
    pub fn for_style(style: Style) -> Params {
        let watercolour = Params {
            style: Style::Watercolour,
            color: [0.42, 0.62, 0.95],
            light: [-0.45, 0.6, 0.65],
            cel_thresholds: [0.95, 0.5, 0.25],
            cel_scales: [1.0, 0.6, 0.4, 0.2],
            silhouette_width: 0.35,
            ink_darkness: 0.75,
            wobble: 0.003,
            wobble_centred: false,
            edge_threshold: 0.02,
            edge_density: 1.5,
            turbulence_beta: 0.6,
            dispersion_beta: 0.5,
            pigment_space: PigmentSpace::Screen,
            paper_strength: 0.5,
            paper_light: [0.0, 0.0, 1.0],
            texture_scale: 1.0,
            seed: 1,
        };
        match style {
            Style::Watercolour => watercolour,
            Style::Ink => Params {
                style: Style::Ink,
                color: [0.06, 0.06, 0.08],
                wobble: 0.002,
                edge_threshold: 0.03,
                edge_density: 2.0,
                turbulence_beta: 0.9,
                dispersion_beta: 0.9,
                paper_strength: 0.7,
                ..watercolour
            },
        }
    }

    /// The identity parameters of every post pass (D = 0, d_edge = 1, β = 0, s = 0), keeping
    /// the shading parameters. With these the post chain returns its input.
    pub fn with_identity_post(self) -> Params {
        Params {
            wobble: 0.0,
            edge_density: 1.0,
            turbulence_beta: 0.0,
            dispersion_beta: 0.0,
            paper_strength: 0.0,
            ..self
        }
    }
}

impl Default for Params {
    fn default() -> Self {
        Params::for_style(Style::Watercolour)
    }
}

/// A partial [`Params`], as written in a TOML preset (`render --preset`, the viewer's
/// save/load). Keys are the field names of [`Params`]; a missing key keeps its current value.
#[cfg(feature = "serde")]
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct Preset {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub style: Option<Style>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub color: Option<[f32; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub light: Option<[f32; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cel_thresholds: Option<[f32; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cel_scales: Option<[f32; 4]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub silhouette_width: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ink_darkness: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wobble: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wobble_centred: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub edge_threshold: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub edge_density: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub turbulence_beta: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dispersion_beta: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pigment_space: Option<PigmentSpace>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub paper_strength: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub paper_light: Option<[f32; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub texture_scale: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
}

#[cfg(feature = "serde")]
impl Preset {
    /// The TOML keys a preset accepts, for "did you mean" suggestions.
    pub const KEYS: &'static [&'static str] = &[
        "style",
        "color",
        "light",
        "cel_thresholds",
        "cel_scales",
        "silhouette_width",
        "ink_darkness",
        "wobble",
        "wobble_centred",
        "edge_threshold",
        "edge_density",
        "turbulence_beta",
        "dispersion_beta",
        "pigment_space",
        "paper_strength",
        "paper_light",
        "texture_scale",
        "seed",
    ];

    /// Overwrites the fields of `p` that this preset sets.
    pub fn apply(&self, p: &mut Params) {
        macro_rules! set {
            ($($f:ident),*) => { $( if let Some(v) = self.$f { p.$f = v; } )* };
        }
        set!(
            style,
            color,
            light,
            cel_thresholds,
            cel_scales,
            silhouette_width,
            ink_darkness,
            wobble,
            wobble_centred,
            edge_threshold,
            edge_density,
            turbulence_beta,
            dispersion_beta,
            pigment_space,
            paper_strength,
            paper_light,
            texture_scale,
            seed
        );
    }

    /// A preset that sets every field to `p`'s value (for saving).
    pub fn from_params(p: &Params) -> Preset {
        Preset {
            style: Some(p.style),
            color: Some(p.color),
            light: Some(p.light),
            cel_thresholds: Some(p.cel_thresholds),
            cel_scales: Some(p.cel_scales),
            silhouette_width: Some(p.silhouette_width),
            ink_darkness: Some(p.ink_darkness),
            wobble: Some(p.wobble),
            wobble_centred: Some(p.wobble_centred),
            edge_threshold: Some(p.edge_threshold),
            edge_density: Some(p.edge_density),
            turbulence_beta: Some(p.turbulence_beta),
            dispersion_beta: Some(p.dispersion_beta),
            pigment_space: Some(p.pigment_space),
            paper_strength: Some(p.paper_strength),
            paper_light: Some(p.paper_light),
            texture_scale: Some(p.texture_scale),
            seed: Some(p.seed),
        }
    }
}
