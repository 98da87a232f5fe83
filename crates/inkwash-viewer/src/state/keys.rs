//! [`ParamKey`]: the user parameters by name, with their tooltips, comparison and copy.

use inkwash_math::Params;

/// One user parameter (a field of [`Params`]), with the name the preset files, the CLI
/// flags (with `-`) and the frame graph's dependency table use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[allow(missing_docs)]
pub enum ParamKey {
    Style,
    Color,
    Light,
    CelThresholds,
    CelScales,
    SilhouetteWidth,
    InkDarkness,
    Wobble,
    WobbleCentred,
    EdgeThreshold,
    EdgeDensity,
    TurbulenceBeta,
    DispersionBeta,
    PigmentSpace,
    PaperStrength,
    PaperLight,
    TextureScale,
    Seed,
}

impl ParamKey {
    /// Every parameter, in the order of [`Params`].
    pub const ALL: [ParamKey; 18] = [
        ParamKey::Style,
        ParamKey::Color,
        ParamKey::Light,
        ParamKey::CelThresholds,
        ParamKey::CelScales,
        ParamKey::SilhouetteWidth,
        ParamKey::InkDarkness,
        ParamKey::Wobble,
        ParamKey::WobbleCentred,
        ParamKey::EdgeThreshold,
        ParamKey::EdgeDensity,
        ParamKey::TurbulenceBeta,
        ParamKey::DispersionBeta,
        ParamKey::PigmentSpace,
        ParamKey::PaperStrength,
        ParamKey::PaperLight,
        ParamKey::TextureScale,
        ParamKey::Seed,
    ];

    /// The field name (= preset key).
    pub fn name(self) -> &'static str {
        match self {
            ParamKey::Style => "style",
            ParamKey::Color => "color",
            ParamKey::Light => "light",
            ParamKey::CelThresholds => "cel_thresholds",
            ParamKey::CelScales => "cel_scales",
            ParamKey::SilhouetteWidth => "silhouette_width",
            ParamKey::InkDarkness => "ink_darkness",
            ParamKey::Wobble => "wobble",
            ParamKey::WobbleCentred => "wobble_centred",
            ParamKey::EdgeThreshold => "edge_threshold",
            ParamKey::EdgeDensity => "edge_density",
            ParamKey::TurbulenceBeta => "turbulence_beta",
            ParamKey::DispersionBeta => "dispersion_beta",
            ParamKey::PigmentSpace => "pigment_space",
            ParamKey::PaperStrength => "paper_strength",
            ParamKey::PaperLight => "paper_light",
            ParamKey::TextureScale => "texture_scale",
            ParamKey::Seed => "seed",
        }
    }

    /// The name in the frame graph's dependency table
    /// ([`inkwash_gpu::graph::PASS_DEPENDENCIES`]) that this parameter feeds: its own name,
    /// except the seed, which feeds the passes through the procedural `textures`.
    pub fn graph_input(self) -> &'static str {
        match self {
            ParamKey::Seed => "textures",
            k => k.name(),
        }
    }

    /// Copies this field from `from` into `to`.
    pub fn copy(self, from: &Params, to: &mut Params) {
        match self {
            ParamKey::Style => to.style = from.style,
            ParamKey::Color => to.color = from.color,
            ParamKey::Light => to.light = from.light,
            ParamKey::CelThresholds => to.cel_thresholds = from.cel_thresholds,
            ParamKey::CelScales => to.cel_scales = from.cel_scales,
            ParamKey::SilhouetteWidth => to.silhouette_width = from.silhouette_width,
            ParamKey::InkDarkness => to.ink_darkness = from.ink_darkness,
            ParamKey::Wobble => to.wobble = from.wobble,
            ParamKey::WobbleCentred => to.wobble_centred = from.wobble_centred,
            ParamKey::EdgeThreshold => to.edge_threshold = from.edge_threshold,
            ParamKey::EdgeDensity => to.edge_density = from.edge_density,
            ParamKey::TurbulenceBeta => to.turbulence_beta = from.turbulence_beta,
            ParamKey::DispersionBeta => to.dispersion_beta = from.dispersion_beta,
            ParamKey::PigmentSpace => to.pigment_space = from.pigment_space,
            ParamKey::PaperStrength => to.paper_strength = from.paper_strength,
            ParamKey::PaperLight => to.paper_light = from.paper_light,
            ParamKey::TextureScale => to.texture_scale = from.texture_scale,
            ParamKey::Seed => to.seed = from.seed,
        }
    }

    /// True when this field differs between `a` and `b` (bitwise for floats, so `-0.0` and
    /// `0.0` differ as the GPU's cache keys do).
    pub fn differs(self, a: &Params, b: &Params) -> bool {
        fn f(a: &[f32], b: &[f32]) -> bool {
            a.iter().zip(b).any(|(x, y)| x.to_bits() != y.to_bits())
        }
        match self {
            ParamKey::Style => a.style != b.style,
            ParamKey::Color => f(&a.color, &b.color),
            ParamKey::Light => f(&a.light, &b.light),
            ParamKey::CelThresholds => f(&a.cel_thresholds, &b.cel_thresholds),
            ParamKey::CelScales => f(&a.cel_scales, &b.cel_scales),
            ParamKey::SilhouetteWidth => f(&[a.silhouette_width], &[b.silhouette_width]),
            ParamKey::InkDarkness => f(&[a.ink_darkness], &[b.ink_darkness]),
            ParamKey::Wobble => f(&[a.wobble], &[b.wobble]),
            ParamKey::WobbleCentred => a.wobble_centred != b.wobble_centred,
            ParamKey::EdgeThreshold => f(&[a.edge_threshold], &[b.edge_threshold]),
            ParamKey::EdgeDensity => f(&[a.edge_density], &[b.edge_density]),
            ParamKey::TurbulenceBeta => f(&[a.turbulence_beta], &[b.turbulence_beta]),
            ParamKey::DispersionBeta => f(&[a.dispersion_beta], &[b.dispersion_beta]),
            ParamKey::PigmentSpace => a.pigment_space != b.pigment_space,
            ParamKey::PaperStrength => f(&[a.paper_strength], &[b.paper_strength]),
            ParamKey::PaperLight => f(&a.paper_light, &b.paper_light),
            ParamKey::TextureScale => f(&[a.texture_scale], &[b.texture_scale]),
            ParamKey::Seed => a.seed != b.seed,
        }
    }

    /// What the control does, in a painter's words (the tooltip).
    pub fn tooltip(self) -> &'static str {
        match self {
            ParamKey::Style => {
                "Watercolour: flat washes in four tones of one colour, like laying glazes. \
                 Ink (sumi-e): a dark brushed outline around the form, the body left in greys \
                 down to bare paper where the light falls."
            }
            ParamKey::Color => "The pigment on your brush. Objects whose material has its own colour keep it.",
            ParamKey::Light => {
                "Where the light comes from (x right, y up, z toward you). The lit side gets \
                 the lightest wash, the far side the deepest."
            }
            ParamKey::CelThresholds => {
                "Where one wash ends and the next begins, from the highlight down to the \
                 shadow. Raise them for more shadow, lower them for a brighter painting."
            }
            ParamKey::CelScales => {
                "How much pigment each wash carries: 1 is the full colour, lower is darker. \
                 Brightest wash first, the deepest shadow last."
            }
            ParamKey::SilhouetteWidth => {
                "Ink: how wide the dark outline stroke is. Wider gives a heavier, bolder brush \
                 around the form."
            }
            ParamKey::InkDarkness => {
                "Ink: how much ink the shadowed body takes. 0 leaves it as bare paper, 1 \
                 fills the unlit side with full-strength ink."
            }
            ParamKey::Wobble => {
                "How much the wet paper pulls the paint off the drawn line: the edges of each \
                 wash wander with the paper's grain. 0 keeps the lines crisp."
            }
            ParamKey::WobbleCentred => {
                "Let the wash wander both ways around the line, instead of drifting in one \
                 direction."
            }
            ParamKey::EdgeThreshold => {
                "How strong a change of tone must be before pigment gathers there. Lower \
                 catches softer transitions; higher keeps the dark rims to the boldest edges."
            }
            ParamKey::EdgeDensity => {
                "How much pigment collects at the rim of a wash as it dries (the dark \
                 'coffee-ring' edge). 1 is none; higher is darker."
            }
            ParamKey::TurbulenceBeta => {
                "Uneven pigment flow: low-frequency blotches where the wet paint pooled and \
                 thinned. 0 gives an even wash."
            }
            ParamKey::DispersionBeta => {
                "Pigment settling into the paper's grain: fine speckle where particles caught \
                 in the tooth of the paper. 0 gives a smooth wash."
            }
            ParamKey::PigmentSpace => {
                "Where the pooling and the speckle of the pigment live: on the screen (the \
                 thesis's way; in motion the object slides under them) or on the object \
                 itself, so they turn with it. The paper always stays on the screen."
            }
            ParamKey::PaperStrength => {
                "How much the paper's texture shows through, lit from the paper light: the \
                 feel of cold-press paper under the paint. 0 is a flat, smooth sheet."
            }
            ParamKey::PaperLight => {
                "Where the light grazing the paper comes from. A low, sideways light brings out \
                 the paper's tooth."
            }
            ParamKey::TextureScale => {
                "The coarseness of the paper and of the pigment blotches: how many screen pixels \
                 one grain of paper covers. Higher is a rougher, larger-grained sheet."
            }
            ParamKey::Seed => {
                "Picks a different sheet of paper and a different flow of pigment; the same \
                 number always gives the same sheet."
            }
        }
    }
}
