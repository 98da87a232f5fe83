//! Every user-facing parameter, with the defaults of each style, and the TOML preset form.

use crate::common::{clamp_param, normalize_or, sanitize_colour, sanitize_texture_scale, DEFAULT_DIRECTION};
use crate::float::Float;

#[macro_use]
mod post_macros;
mod value;

pub use post_macros::{UniformKind, UniformValue};
pub use value::{parse_f32, ParamMut, ParamValue};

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

/// Where the pigment pass's turbulence and dispersion noise lives.
///
/// `Screen` (the default, the thesis's form): the grey textures are sampled at the pixel.
/// `Object`: a solid noise is evaluated at the object-space position the geometry pass
/// wrote, so the pigment sticks to the surface in animation. The paper grain of the wobble
/// and the paper lighting stay on the screen in both.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum PigmentSpace {
    /// Noise fixed to the screen (texture at the pixel centre).
    #[default]
    Screen,
    /// Noise attached to the surface (solid noise at the object-space position).
    Object,
}

impl PigmentSpace {
    /// Parses `screen` or `object` (case-insensitive).
    pub fn parse(s: &str) -> Option<PigmentSpace> {
        match s.to_ascii_lowercase().as_str() {
            "screen" => Some(PigmentSpace::Screen),
            "object" => Some(PigmentSpace::Object),
            _ => None,
        }
    }

    /// The canonical name: `screen` or `object`.
    pub fn name(self) -> &'static str {
        match self {
            PigmentSpace::Screen => "screen",
            PigmentSpace::Object => "object",
        }
    }
}

/// What the parameter table says of one parameter (one row of [`PARAMS`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamInfo {
    /// Its key.
    pub key: ParamKey,
    /// The field of [`Params`], the preset key and (with `-` for `_`) the CLI flag.
    pub name: &'static str,
    /// The viewer's label.
    pub label: &'static str,
    /// The viewer's slider or drag range, for numeric parameters.
    pub range: Option<(f32, f32)>,
    /// The value that makes the passes reading it their identity (its `post` form is
    /// `(clamp v)`): the viewer's effect switch sets it while the effect is off.
    pub identity: Option<f32>,
    /// Its command-line flag `--<name with - for _>` (`None`: not a flag of the effect
    /// arguments; the style has its own `--style`).
    pub flag: Option<Flag>,
    /// What the control does, in a painter's words (the viewer's tooltip).
    pub tooltip: &'static str,
}

impl ParamInfo {
    /// A value that switches the passes reading this parameter on, for tests and the
    /// bench: the middle of its range, or, when that is the identity (a signed parameter
    /// such as the gaps and overlaps), the middle of the range's part above it; `None` for a
    /// parameter without an identity or a range.
    pub fn switched_on(&self) -> Option<f32> {
        let (lo, hi) = self.range?;
        let id = self.identity?;
        let mid = 0.5 * (lo + hi);
        Some(if mid == id { 0.5 * (mid + hi) } else { mid })
    }
}

/// A parameter's command-line flag (see [`ParamInfo::flag`]): `inkwash_engine::cli` builds
/// the clap arguments of `render`, `stylize` and `view` from these.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Flag {
    /// The value's placeholder in `--help` (`D`, `R,G,B`); `None` for a switch, which takes
    /// no value and sets the parameter to true.
    pub value: Option<&'static str>,
    /// The flag's `--help` line.
    pub help: &'static str,
    /// The value must be greater than 0 (a usage error otherwise).
    pub positive: bool,
}

/// A flag taking a value shown as `value` in `--help`.
const fn value(value: &'static str, help: &'static str) -> Option<Flag> {
    Some(Flag {
        value: Some(value),
        help,
        positive: false,
    })
}

/// A flag taking a value that must be greater than 0.
const fn positive(value: &'static str, help: &'static str) -> Option<Flag> {
    Some(Flag {
        value: Some(value),
        help,
        positive: true,
    })
}

/// A switch: no value, sets the parameter to true.
const fn switch(help: &'static str) -> Option<Flag> {
    Some(Flag {
        value: None,
        help,
        positive: false,
    })
}

/// Declares every parameter once; from the one table come [`Params`] (its fields and docs),
/// [`ParamKey`], [`PARAMS`], the style defaults ([`Params::for_style`]), [`Params::check`],
/// and [`Preset`] with its keys, `apply` and `from_params`.
macro_rules! params {
    ($(
        $(#[doc = $doc:literal])*
        $field:ident: $ty:ty = ($wc:expr, $ink:expr), $Key:ident,
            label $label:literal, range $range:expr, post $post:tt, flag $flag:expr,
            tip $tip:literal;
    )*) => {
        post_params! { [] $( ($(#[doc = $doc])*; $field; $post) )* }

        /// Every effect parameter. Plain `f32`s, as uploaded to the GPU; the CPU reference
        /// converts them to its float type.
        ///
        /// Directions (`light`, `paper_light`) are in view space: x right, y up, z towards
        /// the viewer. Colours are RGB in \[0,1\]. Declared once, in the table of
        /// `params.rs`, with [`ParamKey`] and [`PARAMS`].
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Params {
            $( $(#[doc = $doc])* pub $field: $ty, )*
        }

        /// One user parameter (a field of [`Params`]).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum ParamKey {
            $( $(#[doc = $doc])* $Key, )*
        }

        /// Every parameter, in the order of [`Params`]: the table the CLI, the presets and
        /// the viewer's controls are checked against or built from.
        pub const PARAMS: &[ParamInfo] = &[
            $( ParamInfo {
                key: ParamKey::$Key,
                name: stringify!($field),
                label: $label,
                range: $range,
                identity: identity_of!($post),
                flag: $flag,
                tooltip: $tip,
            }, )*
        ];

        impl ParamKey {
            /// Every parameter, in the order of [`Params`].
            pub const ALL: &'static [ParamKey] = &[$(ParamKey::$Key),*];

            /// The field name (= preset key).
            pub fn name(self) -> &'static str {
                self.info().name
            }

            /// The viewer's tooltip: what the control does, in a painter's words.
            pub fn tooltip(self) -> &'static str {
                self.info().tooltip
            }

            /// The viewer's label.
            pub fn label(self) -> &'static str {
                self.info().label
            }

            /// The name in the passes' declared reads (`registry::Pass::reads`) that this
            /// parameter feeds: its own name, except the seed, which feeds the passes
            /// through the procedural `textures`.
            pub fn graph_input(self) -> &'static str {
                match self {
                    ParamKey::Seed => "textures",
                    k => k.name(),
                }
            }

            /// Its row of [`PARAMS`].
            pub fn info(self) -> &'static ParamInfo {
                &PARAMS[self as usize]
            }

            /// Copies this field from `from` into `to`.
            pub fn copy(self, from: &Params, to: &mut Params) {
                match self {
                    $( ParamKey::$Key => to.$field = from.$field, )*
                }
            }

            /// True when this field differs between `a` and `b` (see [`ParamValue::differs`]).
            pub fn differs(self, a: &Params, b: &Params) -> bool {
                match self {
                    $( ParamKey::$Key => a.$field.differs(&b.$field), )*
                }
            }

            /// The field's value in `p` as cache-key words (see [`ParamValue::words`]).
            pub fn words(self, p: &Params) -> Vec<u64> {
                match self {
                    $( ParamKey::$Key => p.$field.words(), )*
                }
            }

            /// The field's `f32` components in `p` (empty for a non-numeric one).
            pub fn floats(self, p: &Params) -> &[f32] {
                match self {
                    $( ParamKey::$Key => p.$field.floats(), )*
                }
            }

            /// The field in `p`, for an editor (see [`ParamMut`]).
            pub fn value_mut(self, p: &mut Params) -> ParamMut<'_> {
                match self {
                    $( ParamKey::$Key => p.$field.editor(), )*
                }
            }

            /// The key of the field called `name`.
            pub fn from_name(name: &str) -> Option<ParamKey> {
                PARAMS.iter().find(|i| i.name == name).map(|i| i.key)
            }
        }

        impl Params {
            /// The defaults of a style.
            ///
            /// Watercolour: a blue wash on cold-press paper. Ink: near-black ink with strong
            /// edges and dispersion, the seed's "ink painting on watercolour paper".
            pub fn for_style(style: Style) -> Params {
                match style {
                    Style::Watercolour => Params { $( $field: $wc, )* },
                    Style::Ink => Params { $( $field: $ink, )* },
                }
            }
        }

        /// A partial [`Params`], as written in a TOML preset (`render --preset`, the
        /// viewer's save/load). Keys are the field names of [`Params`]; a missing key keeps
        /// its current value. `[material."NAME"]` tables ([`Preset::material`]) direct the
        /// faces of material NAME ([`crate::material`]).
        #[cfg(feature = "serde")]
        #[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        #[allow(missing_docs)]
        pub struct Preset {
            $(
                #[serde(skip_serializing_if = "Option::is_none")]
                pub $field: Option<$ty>,
            )*
            /// Per-material overrides by material name, in name order: each a partial preset
            /// of the keys that [`crate::registry::per_material`] allows (checked by the
            /// preset parser), applied over the frame's parameters for that material's faces.
            #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
            pub material: std::collections::BTreeMap<String, Preset>,
        }

        #[cfg(feature = "serde")]
        impl Preset {
            /// The parameter keys a preset accepts, for "did you mean" suggestions (the
            /// `material` tables besides).
            pub const KEYS: &'static [&'static str] = &[$( stringify!($field) ),*];

            /// The parameters this preset sets, in the table's order (not its material
            /// tables').
            pub fn keys_set(&self) -> Vec<ParamKey> {
                let mut keys = Vec::new();
                $( if self.$field.is_some() { keys.push(ParamKey::$Key); } )*
                keys
            }

            /// Sets field `key` from its command-line text (see [`ParamValue::parse_text`]);
            /// a switch's text is `true`.
            ///
            /// # Errors
            /// Why the text is not a value of the field, in one line.
            pub fn parse_field(&mut self, key: ParamKey, text: &str) -> Result<(), String> {
                match key {
                    $( ParamKey::$Key => self.$field = Some(<$ty as ParamValue>::parse_text(text)?), )*
                }
                Ok(())
            }

            /// Overwrites the fields of `p` that this preset sets (its own keys; the
            /// material tables are applied per material, [`Preset::material`]).
            pub fn apply(&self, p: &mut Params) {
                $( if let Some(v) = self.$field { p.$field = v; } )*
            }

            /// Sets field `key` to `from`'s (set or not).
            pub fn copy_field(&mut self, key: ParamKey, from: &Preset) {
                match key {
                    $( ParamKey::$Key => self.$field = from.$field, )*
                }
            }

            /// Unsets field `key`.
            pub fn clear_field(&mut self, key: ParamKey) {
                match key {
                    $( ParamKey::$Key => self.$field = None, )*
                }
            }

            /// Sets the fields that `other` sets to its values (its material tables
            /// aside): `other` over `self`.
            pub fn merge(&mut self, other: &Preset) {
                $( if other.$field.is_some() { self.$field = other.$field; } )*
            }

            /// A preset that sets every field to `p`'s value (for saving).
            pub fn from_params(p: &Params) -> Preset {
                Preset { $( $field: Some(p.$field), )* material: Default::default() }
            }
        }
    };
}

params! {
    /// Shading style of the geometry pass.
    style: Style = (Style::Watercolour, Style::Ink), Style,
        label "style", range None, post style,
        flag None,
        tip "Watercolour: flat washes in four tones of one colour, like laying glazes. \
             Ink (sumi-e): a dark brushed outline around the form, the body left in greys \
             down to bare paper where the light falls.";
    /// Paint colour (watercolour) or ink colour (ink), for objects without an MTL `Kd`.
    color: [f32; 3] = ([0.42, 0.62, 0.95], [0.06, 0.06, 0.08]), Color,
        label "paint colour", range Some((0.0, 1.0)), post -,
        flag value("R,G,B", "Paint colour R,G,B in [0, 1] (ink colour in the ink style)."),
        tip "The pigment on your brush. Objects whose material has its own colour keep it.";
    /// Light direction L, view space (normalised before use; zero or NaN → (0, 0, 1)).
    light: [f32; 3] = ([-0.45, 0.6, 0.65], [-0.45, 0.6, 0.65]), Light,
        label "light", range None, post -,
        flag value("X,Y,Z", "Light direction X,Y,Z in view space (x right, y up, z towards the viewer)."),
        tip "Where the light comes from (x right, y up, z toward you). The lit side gets \
             the lightest wash, the far side the deepest.";
    /// Cel band thresholds on `N·L`, compared with strict `>` in order.
    cel_thresholds: [f32; 3] = ([0.95, 0.5, 0.25], [0.95, 0.5, 0.25]), CelThresholds,
        label "band edges", range Some((-1.0, 1.0)), post -,
        flag value("A,B,C", "Cel band thresholds on N·L, strict `>`, in order."),
        tip "Where one wash ends and the next begins, from the highlight down to the \
             shadow. Raise them for more shadow, lower them for a brighter painting.";
    /// Cel band scales: above threshold 0, 1, 2, and below all.
    cel_scales: [f32; 4] = ([1.0, 0.84, 0.68, 0.52], [1.0, 0.6, 0.4, 0.2]), CelScales,
        label "tones", range Some((0.0, 2.0)), post -,
        flag value("A,B,C,D", "Cel band colour scales, brightest band first."),
        tip "How much pigment each wash carries: 1 is the full colour, lower is darker. \
             Brightest wash first, the deepest shadow last.";
    /// Ink: width of the dark silhouette band in `|N·V|` (0 < w).
    silhouette_width: f32 = (0.35, 0.35), SilhouetteWidth,
        label "outline width", range Some((0.01, 1.0)), post -,
        flag value("W", "Ink: width of the dark silhouette band in |N·V|."),
        tip "Ink: how wide the dark outline stroke is. Wider gives a heavier, bolder brush \
             around the form.";
    /// Ink: how dark the unlit interior is (0 = white, 1 = full ink).
    ink_darkness: f32 = (0.6, 0.6), InkDarkness,
        label "ink darkness", range Some((0.0, 1.0)), post -,
        flag value("K", "Ink: darkness of the unlit interior, 0 (white) to 1 (full ink)."),
        tip "Ink: how much ink the shadowed body takes. 0 leaves it as bare paper, 1 \
             fills the unlit side with full-strength ink.";
    /// Abstraction K in px: an opening then a closing with a disk of radius K removes
    /// details smaller than the brush; 0 is the identity.
    abstraction: f32 = (0.0, 0.0), Abstraction,
        label "abstraction", range Some((0.0, 8.0)), post (clamp 0.0),
        flag value("K", "Abstraction: remove details smaller than a brush of radius K px, an opening then a closing (0 = off)."),
        tip "Paint with a broader brush: specks, thin lines and narrow gaps smaller than a \
             brush this many pixels wide melt into the wash around them, while larger \
             shapes keep their colour. 0 paints every detail.";
    /// Colour bleeding R in px: wet washes run into each other and onto the paper around
    /// them, the nearer onto the farther; 0 is the identity.
    bleeding: f32 = (3.0, 0.0), Bleeding,
        label "bleeding", range Some((0.0, 24.0)), post (clamp 0.0),
        flag value("R", "Colour bleeding: wet washes run into each other and onto the paper, up to R px (0 = off)."),
        tip "Wet-in-wet: where two washes touch, each runs softly into the other, and the \
             paint seeps a little onto the paper around the object. A nearer shape bleeds \
             over what is behind it, never the other way. The reach is in pixels; 0 keeps \
             every edge dry and crisp.";
    /// Gaps and overlaps K in px: negative leaves paper between washes, positive overlaps
    /// them; 0 is the identity.
    gaps_overlaps: f32 = (0.0, 0.0), GapsOverlaps,
        label "gaps / overlaps", range Some((-4.0, 4.0)), post (clamp 0.0),
        flag value("K", "Gaps (K < 0) or overlaps (K > 0) where two washes meet, K px wide (0 = off)."),
        tip "Where two washes meet: below 0 the darker one stops short and a thin line of \
             bare paper shows between them; above 0 it runs over the lighter one and the \
             seam darkens. The width is in pixels; 0 lets the washes just touch.";
    /// Ink diffusion R in px: ink spreads from the strokes into the paper, at most R px and
    /// as far as the paper's absorbency lets it; 0 is the identity.
    ink_diffusion: f32 = (0.0, 3.0), InkDiffusion,
        label "ink diffusion", range Some((0.0, 8.0)), post (clamp 0.0),
        flag value("R", "Ink diffusion: ink bleeds from the strokes into the paper, up to R px, with a soft, irregular border (0 = off)."),
        tip "Ink soaking into absorbent paper: a soft, uneven fringe grows around every \
             stroke, wider where the paper is wetter and along its fibres, and fading to \
             bare paper at its edge. The width is at most this many pixels; 0 keeps the \
             strokes crisp.";
    /// Granulation G: how much pigment settles in the paper's valleys; 0 is the identity.
    granulation: f32 = (0.4, 0.0), Granulation,
        label "granulation", range Some((0.0, 4.0)), post (clamp 0.0),
        flag value("G", "Granulation G: pigment settles in the paper's valleys (0 = off)."),
        tip "Pigment that settles into the low spots of the paper as the wash dries, a \
             mottled darkening that follows the grain; strongest in the lighter washes. \
             0 gives a smooth wash.";
    /// Dry brush B: the paper height under which a dry brush skips; 0 is the identity.
    dry_brush: f32 = (0.0, 0.0), DryBrush,
        label "dry brush", range Some((0.0, 1.0)), post (clamp 0.0),
        flag value("B", "Dry brush B: paper shows through the wash in the grain's valleys, 0 (wet, off) to 1 (bone dry); in the ink style, streaks along the strokes (flying white)."),
        tip "A brush low on water skims the paper's peaks and skips its valleys, leaving \
             flecks of bare paper in the wash where the grain is low. In ink it is the \
             flying white: streaks of paper run inside the strokes, the way the brush \
             was dragged along the outline. 0 is a wet brush; 1 leaves only the highest \
             peaks painted.";
    /// Wobble distortion D in uv units; 0 is the identity.
    wobble: f32 = (0.003, 0.002), Wobble,
        label "distortion D", range Some((0.0, 0.03)), post (clamp 0.0),
        flag value("D", "Wobble distortion D in uv units (0 = off)."),
        tip "How much the wet paper pulls the paint off the drawn line: the edges of each \
             wash wander with the paper's grain. 0 keeps the lines crisp.";
    /// Use the centred wobble `(paper − 0.5)·D` instead of `paper·D`.
    wobble_centred: bool = (false, false), WobbleCentred,
        label "centred", range None, post switch,
        flag switch("Use the centred wobble (paper − 0.5)·D."),
        tip "Let the wash wander both ways around the line, instead of drifting in one \
             direction.";
    /// Edge measure above which a pixel counts as an edge.
    edge_threshold: f32 = (0.045, 0.03), EdgeThreshold,
        label "threshold", range Some((0.0, 0.2)), post raw,
        flag value("T", "Edge measure above which a pixel is an edge."),
        tip "How strong a change of tone must be before pigment gathers there. Lower \
             catches softer transitions; higher keeps the dark rims to the boldest edges.";
    /// Edge darkening density `d_edge` for eq. 3.1; 1 is the identity.
    edge_density: f32 = (1.5, 2.0), EdgeDensity,
        label "density", range Some((0.0, 4.0)), post (clamp 1.0),
        flag value("D", "Edge darkening density (1 = off)."),
        tip "How much pigment collects at the rim of a wash as it dries (the dark \
             'coffee-ring' edge). 1 is none; higher is darker.";
    /// Turbulence-flow β for eq. 3.2; 0 is the identity.
    turbulence_beta: f32 = (0.45, 0.9), TurbulenceBeta,
        label "turbulence β", range Some((0.0, 2.0)), post (clamp 0.0),
        flag value("B", "Turbulence-flow β (0 = off)."),
        tip "Uneven pigment flow: low-frequency blotches where the wet paint pooled and \
             thinned. 0 gives an even wash.";
    /// Pigment-dispersion β for eq. 3.2; 0 is the identity.
    dispersion_beta: f32 = (0.35, 0.9), DispersionBeta,
        label "dispersion β", range Some((0.0, 2.0)), post (clamp 0.0),
        flag value("B", "Pigment-dispersion β (0 = off)."),
        tip "Pigment settling into the paper's grain: fine speckle where particles caught \
             in the tooth of the paper. 0 gives a smooth wash.";
    /// Where the turbulence and dispersion noise lives: on the screen (default) or on the
    /// surface (`object`, temporally coherent; see [`PigmentSpace`]).
    pigment_space: PigmentSpace = (PigmentSpace::Screen, PigmentSpace::Screen), PigmentSpace,
        label "on the object", range None, post -,
        flag value(
            "SPACE",
            "Where the turbulence and dispersion noise lives: `screen` (fixed to the image, the \
             thesis's form) or `object` (attached to the surface, so it moves with the object in a \
             turntable; no \"shower door\"). The paper grain and paper lighting stay on the screen.",
        ),
        tip "Where the pooling and the speckle of the pigment live: on the screen (the \
             thesis's way; in motion the object slides under them) or on the object \
             itself, so they turn with it. The paper always stays on the screen.";
    /// Paper lighting strength s; 0 is the identity, 1 the seed's form.
    paper_strength: f32 = (0.35, 0.45), PaperStrength,
        label "strength", range Some((0.0, 1.5)), post (clamp 0.0),
        flag value("S", "Paper lighting strength (0 = off, 1 = full)."),
        tip "How much the paper's texture shows through, lit from the paper light: the \
             feel of cold-press paper under the paint. 0 is a flat, smooth sheet.";
    /// Light direction for the paper normal map, view space.
    paper_light: [f32; 3] = ([0.0, 0.0, 1.0], [0.0, 0.0, 1.0]), PaperLight,
        label "paper light", range None, post direction,
        flag value("X,Y,Z", "Light direction for the paper normal map, view space."),
        tip "Where the light grazing the paper comes from. A low, sideways light brings out \
             the paper's tooth.";
    /// Paper colour: the picture is multiplied by it, after the paper lighting; (1, 1, 1),
    /// white paper, is the identity. Which pixels are blank paper is decided before it.
    paper_color: [f32; 3] = ([0.97, 0.94, 0.87], [0.96, 0.93, 0.86]), PaperColor,
        label "paper colour", range Some((0.0, 1.0)), post colour,
        flag value("R,G,B", "Paper colour R,G,B in [0, 1]: the picture is multiplied by it (1,1,1 = white paper, off)."),
        tip "The colour of the sheet itself. Real paper is rarely pure white: a warm \
             cream or an old ivory tints the bare paper and every wash laid on it, as a \
             glaze over the whole picture. White leaves the picture as painted.";
    /// Texture tiling: one texture texel covers `texture_scale` output pixels (one
    /// turbulence texel `2·texture_scale`, [`crate::common::TURBULENCE_MAGNIFICATION`]).
    texture_scale: f32 = (1.0, 1.0), TextureScale,
        label "scale", range Some((0.25, 8.0)), post scale,
        flag positive("K", "Texture tiling: one texture texel covers K output pixels (a turbulence texel 2K)."),
        tip "The coarseness of the paper and of the pigment blotches: how many screen pixels \
             one grain of paper covers. Higher is a rougher, larger-grained sheet.";
    /// Seed of the procedural textures.
    seed: u64 = (1, 1), Seed,
        label "seed", range None, post -,
        flag value("N", "Seed of the procedural textures."),
        tip "Picks a different sheet of paper and a different flow of pigment; the same \
             number always gives the same sheet.";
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
    /// identity.) Scalars are checked before vectors, each in the table's order.
    pub fn check(&self) -> Result<(), ParamError> {
        let scalars = ParamKey::ALL.iter().filter(|k| k.floats(self).len() == 1);
        let vectors = ParamKey::ALL.iter().filter(|k| k.floats(self).len() > 1);
        for key in scalars.chain(vectors) {
            let value = key.floats(self);
            if value.iter().any(|x| !x.is_finite()) {
                return Err(ParamError::NotFinite {
                    key: key.name(),
                    value: value.to_vec(),
                });
            }
        }
        if self.texture_scale <= 0.0 {
            return Err(ParamError::TextureScale(self.texture_scale));
        }
        Ok(())
    }
}

impl Default for Params {
    fn default() -> Self {
        Params::for_style(Style::Watercolour)
    }
}
