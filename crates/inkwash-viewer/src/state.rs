//! The viewer's UI state, with no window or GPU in it: the slider values, the per-effect
//! enable switches, the style switch, resets, and the mapping from a change of state to the
//! passes of the frame graph that must rerun.
//!
//! Everything here is pure and unit-tested; `app` only draws it and hands
//! [`UiState::effective`] to the renderer.

use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};

use inkwash_gpu::Variant;
use inkwash_math::post::PostParams;
use inkwash_math::{Params, Style};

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

/// A post effect that can be switched off, and the parameter that switches it (set to its
/// identity value while the effect is off).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Effect {
    /// Wobble: D = 0.
    Wobble,
    /// Edge darkening: d_edge = 1.
    Edge,
    /// Turbulence flow: β = 0.
    Turbulence,
    /// Pigment dispersion: β = 0.
    Dispersion,
    /// Paper lighting: s = 0.
    Paper,
}

impl Effect {
    /// Every effect, in pipeline order.
    pub const ALL: [Effect; 5] = [
        Effect::Wobble,
        Effect::Edge,
        Effect::Turbulence,
        Effect::Dispersion,
        Effect::Paper,
    ];

    /// The parameter that is set to its identity value while the effect is off.
    pub fn key(self) -> ParamKey {
        match self {
            Effect::Wobble => ParamKey::Wobble,
            Effect::Edge => ParamKey::EdgeDensity,
            Effect::Turbulence => ParamKey::TurbulenceBeta,
            Effect::Dispersion => ParamKey::DispersionBeta,
            Effect::Paper => ParamKey::PaperStrength,
        }
    }

    /// The identity value of [`Effect::key`] (the value that makes the pass a no-op, which the
    /// frame graph then skips).
    pub fn identity(self) -> f32 {
        match self {
            Effect::Edge => 1.0,
            _ => 0.0,
        }
    }

    fn slot(self, p: &mut Params) -> &mut f32 {
        match self {
            Effect::Wobble => &mut p.wobble,
            Effect::Edge => &mut p.edge_density,
            Effect::Turbulence => &mut p.turbulence_beta,
            Effect::Dispersion => &mut p.dispersion_beta,
            Effect::Paper => &mut p.paper_strength,
        }
    }

    fn value(self, p: &Params) -> f32 {
        let mut q = *p;
        *self.slot(&mut q)
    }

    /// Checkbox label.
    pub fn label(self) -> &'static str {
        match self {
            Effect::Wobble => "wobble",
            Effect::Edge => "edge darkening",
            Effect::Turbulence => "turbulence flow",
            Effect::Dispersion => "pigment dispersion",
            Effect::Paper => "paper",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// Everything the side panel edits.
#[derive(Clone, Debug, PartialEq)]
pub struct UiState {
    /// The slider values (a disabled effect keeps its value here, so re-enabling restores it).
    pub params: Params,
    /// Per-effect switches, indexed like [`Effect::ALL`].
    pub enabled: [bool; 5],
}

impl UiState {
    /// The state showing `params`: an effect whose parameter is already its identity value
    /// starts switched off, with its slider at the style's default, so that switching it on
    /// shows something.
    pub fn new(params: Params) -> UiState {
        let mut s = UiState {
            params,
            enabled: [true; 5],
        };
        let defaults = Params::for_style(params.style);
        for e in Effect::ALL {
            if e.value(&params) == e.identity() {
                s.enabled[e.index()] = false;
                let d = e.value(&defaults);
                *e.slot(&mut s.params) = if d == e.identity() { e.identity() } else { d };
            }
        }
        s
    }

    /// The parameters to render with: the sliders, with every disabled effect at its identity
    /// value.
    pub fn effective(&self) -> Params {
        let mut p = self.params;
        for e in Effect::ALL {
            if !self.enabled[e.index()] {
                *e.slot(&mut p) = e.identity();
            }
        }
        p
    }

    /// Whether `e` is switched on.
    pub fn is_enabled(&self, e: Effect) -> bool {
        self.enabled[e.index()]
    }

    /// Switches `e` on or off.
    pub fn set_enabled(&mut self, e: Effect, on: bool) {
        self.enabled[e.index()] = on;
    }

    /// The defaults that the reset buttons restore: those of the current style.
    pub fn defaults(&self) -> Params {
        Params::for_style(self.params.style)
    }

    /// True when `key` differs from the current style's default (its reset button is live).
    pub fn is_modified(&self, key: ParamKey) -> bool {
        let eff = self.effective();
        let d = self.defaults();
        key.differs(&eff, &d)
    }

    /// Resets `key` to the current style's default (and switches its effect back on).
    pub fn reset(&mut self, key: ParamKey) {
        let d = self.defaults();
        key.copy(&d, &mut self.params);
        if let Some(e) = Effect::ALL.into_iter().find(|e| e.key() == key) {
            self.enabled[e.index()] = true;
        }
    }

    /// Resets every parameter to the current style's defaults.
    pub fn reset_all(&mut self) {
        *self = UiState::new(self.defaults());
    }

    /// Switches the style. Every parameter still at the old style's default moves to the new
    /// style's default (so switching to ink gives ink colours and edges); parameters the user
    /// has changed keep their values.
    pub fn set_style(&mut self, style: Style) {
        if style == self.params.style {
            return;
        }
        let old = Params::for_style(self.params.style);
        let new = Params::for_style(style);
        for key in ParamKey::ALL {
            if !key.differs(&self.params, &old) {
                key.copy(&new, &mut self.params);
            }
        }
        self.params.style = style;
    }
}

/// Everything a frame depends on, for predicting what the frame graph reruns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameInputs {
    /// The effective parameters ([`UiState::effective`]).
    pub params: Params,
    /// A hash of the camera (view and projection).
    pub camera: u64,
    /// The mesh's identity (changes when another mesh is loaded).
    pub mesh: u64,
    /// The frame size in pixels.
    pub size: (u32, u32),
    /// Multipass or fused.
    pub variant: Variant,
}

/// The graph's input names that differ between two frames' inputs, as named in
/// [`inkwash_gpu::graph::PASS_DEPENDENCIES`] (`camera`, `mesh`, `size`, `textures` for the
/// seed, and the parameter names).
pub fn changed_inputs(old: &FrameInputs, new: &FrameInputs) -> Vec<&'static str> {
    let mut out: Vec<&'static str> = Vec::new();
    for key in ParamKey::ALL {
        if key.differs(&old.params, &new.params) {
            out.push(key.graph_input());
        }
    }
    if old.camera != new.camera {
        out.push("camera");
    }
    if old.mesh != new.mesh {
        out.push("mesh");
    }
    if old.size != new.size {
        out.push("size");
        // New procedural textures are generated at the new size.
        out.push("textures");
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// What a frame does with each pass, as predicted by [`predict`] and as reported by the GPU
/// renderer (`inkwash_gpu::FrameReport`).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Invalidation {
    /// Passes that rerun (their inputs or parameters changed).
    pub rerun: Vec<&'static str>,
    /// Passes skipped because their parameters make them the identity.
    pub skipped: Vec<&'static str>,
    /// Passes whose cached output is reused.
    pub reused: Vec<&'static str>,
}

impl Invalidation {
    /// A pass that reruns.
    pub fn reruns(&self, pass: &str) -> bool {
        self.rerun.contains(&pass)
    }
}

fn hash_of(parts: &[u64]) -> u64 {
    let mut h = DefaultHasher::new();
    parts.hash(&mut h);
    h.finish()
}

fn bits(x: f32) -> u64 {
    u64::from(x.to_bits())
}

/// The cache key of each pass output (or `None` for a skipped pass) and the handle it leaves
/// for the next pass, mirroring `inkwash_gpu::graph`: each key covers the pass's input
/// handles and exactly the parameters listed in `PASS_DEPENDENCIES`; a skipped pass passes
/// its input handle through.
fn pass_keys(f: &FrameInputs) -> Vec<(&'static str, Option<u64>)> {
    let p = &f.params;
    let post = PostParams::<f32>::new(p);
    let size = (u64::from(f.size.0) << 32) | u64::from(f.size.1);
    let textures = hash_of(&[p.seed, size]);
    let geo = hash_of(&[
        1,
        p.style as u64,
        hash_of(&p.color.map(bits)),
        hash_of(&p.light.map(bits)),
        hash_of(&p.cel_thresholds.map(bits)),
        hash_of(&p.cel_scales.map(bits)),
        bits(p.silhouette_width),
        bits(p.ink_darkness),
        // Object space adds the object-position target.
        u64::from(p.pigment_space == inkwash_math::params::PigmentSpace::Object),
        f.camera,
        f.mesh,
        size,
    ]);
    // The painted region: the geometry's screen bounds grown by the wobble reach.
    let region = hash_of(&[f.camera, f.mesh, size, bits(post.wobble)]);
    let paper_key = hash_of(&[
        bits(post.paper_strength),
        hash_of(&post.paper_light.map(bits)),
        bits(post.texture_scale),
        textures,
    ]);
    let mut out = vec![("geometry", Some(geo))];
    // In object space the fused variant falls back to the multipass chain.
    let object = p.pigment_space == inkwash_math::params::PigmentSpace::Object;
    let variant = if object { Variant::Multipass } else { f.variant };
    match variant {
        Variant::Multipass => {
            let wobble = (!post.wobble_is_identity()).then(|| {
                hash_of(&[
                    2,
                    geo,
                    bits(post.wobble),
                    u64::from(post.wobble_centred),
                    bits(post.texture_scale),
                    textures,
                    region,
                ])
            });
            let wob_h = wobble.unwrap_or(geo);
            let edge = (!post.edge_is_identity())
                .then(|| hash_of(&[3, wob_h, bits(post.edge_threshold), bits(post.edge_density), region]));
            let edge_h = edge.unwrap_or(wob_h);
            let pigment = (!post.pigment_is_identity()).then(|| {
                hash_of(&[
                    4,
                    edge_h,
                    wob_h,
                    bits(post.turbulence_beta),
                    bits(post.dispersion_beta),
                    bits(post.texture_scale),
                    textures,
                    region,
                    u64::from(object),
                ])
            });
            let pig_h = pigment.unwrap_or(edge_h);
            let paper = (!post.paper_is_identity()).then(|| hash_of(&[5, pig_h, paper_key, region]));
            out.extend([
                ("wobble", wobble),
                ("edge", edge),
                ("pigment", pigment),
                ("paper", paper),
            ]);
        }
        Variant::Fused => {
            let all_identity = post.wobble_is_identity()
                && post.edge_is_identity()
                && post.pigment_is_identity()
                && post.paper_is_identity();
            let fused = (!all_identity).then(|| {
                hash_of(&[
                    6,
                    geo,
                    u64::from(post.wobble_is_identity()),
                    u64::from(post.edge_is_identity()),
                    u64::from(post.pigment_is_identity()),
                    u64::from(post.paper_is_identity()),
                    bits(post.wobble),
                    u64::from(post.wobble_centred),
                    bits(post.edge_threshold),
                    bits(post.edge_density),
                    bits(post.turbulence_beta),
                    bits(post.dispersion_beta),
                    paper_key,
                    region,
                ])
            });
            out.push(("fused", fused));
        }
    }
    out
}

/// Predicts what the frame graph does when the inputs go from `old` (the previous frame;
/// `None` for the first frame or after the renderer was rebuilt) to `new`: which passes
/// rerun, which are skipped as the identity, and which keep their cached output.
///
/// A slider drag on paper strength, for example, reruns only `paper`: the geometry and the
/// other post passes are reused. (The final 8-bit conversion, `output`, follows whatever
/// changed and is not listed.)
pub fn predict(old: Option<&FrameInputs>, new: &FrameInputs) -> Invalidation {
    let before = old.map(pass_keys);
    let mut inv = Invalidation::default();
    for (i, (name, key)) in pass_keys(new).into_iter().enumerate() {
        match key {
            None => inv.skipped.push(name),
            Some(k) => {
                let was = before
                    .as_ref()
                    .and_then(|b| b.get(i))
                    .and_then(|(n, k)| (*n == name).then_some(*k));
                if was == Some(Some(k)) {
                    inv.reused.push(name)
                } else {
                    inv.rerun.push(name)
                }
            }
        }
    }
    inv
}

/// A stable hash of a camera's matrices (for [`FrameInputs::camera`]).
pub fn camera_hash(view: &glam::DMat4, proj: &glam::DMat4) -> u64 {
    let v: Vec<u64> = view
        .to_cols_array()
        .iter()
        .chain(proj.to_cols_array().iter())
        .map(|x| x.to_bits())
        .collect();
    hash_of(&v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use inkwash_gpu::graph::PASS_DEPENDENCIES;

    fn inputs(params: Params) -> FrameInputs {
        FrameInputs {
            params,
            camera: 7,
            mesh: 11,
            size: (320, 240),
            variant: Variant::Multipass,
        }
    }

    /// A visible change of one parameter (non-identity before and after).
    fn perturb(key: ParamKey, p: &mut Params) {
        match key {
            ParamKey::Style => {
                p.style = match p.style {
                    Style::Ink => Style::Watercolour,
                    Style::Watercolour => Style::Ink,
                }
            }
            ParamKey::Color => p.color[1] += 0.1,
            ParamKey::Light => p.light[0] += 0.1,
            ParamKey::CelThresholds => p.cel_thresholds[1] += 0.05,
            ParamKey::CelScales => p.cel_scales[2] += 0.05,
            ParamKey::SilhouetteWidth => p.silhouette_width += 0.05,
            ParamKey::InkDarkness => p.ink_darkness += 0.05,
            ParamKey::Wobble => p.wobble += 0.001,
            ParamKey::WobbleCentred => p.wobble_centred = !p.wobble_centred,
            ParamKey::EdgeThreshold => p.edge_threshold += 0.01,
            ParamKey::EdgeDensity => p.edge_density += 0.25,
            ParamKey::TurbulenceBeta => p.turbulence_beta += 0.1,
            ParamKey::DispersionBeta => p.dispersion_beta += 0.1,
            ParamKey::PigmentSpace => {
                p.pigment_space = match p.pigment_space {
                    inkwash_math::params::PigmentSpace::Screen => inkwash_math::params::PigmentSpace::Object,
                    inkwash_math::params::PigmentSpace::Object => inkwash_math::params::PigmentSpace::Screen,
                }
            }
            ParamKey::PaperStrength => p.paper_strength += 0.1,
            ParamKey::PaperLight => p.paper_light[0] += 0.3,
            ParamKey::TextureScale => p.texture_scale += 1.0,
            ParamKey::Seed => p.seed += 1,
        }
    }

    const CHAIN: [&str; 5] = ["geometry", "wobble", "edge", "pigment", "paper"];

    #[test]
    fn paper_strength_reruns_only_the_paper_pass() {
        let mut ui = UiState::new(Params::default());
        let before = inputs(ui.effective());
        ui.params.paper_strength = 0.8;
        let after = inputs(ui.effective());
        assert_eq!(changed_inputs(&before, &after), vec!["paper_strength"]);
        let inv = predict(Some(&before), &after);
        assert_eq!(inv.rerun, vec!["paper"]);
        assert_eq!(inv.reused, vec!["geometry", "wobble", "edge", "pigment"]);
        assert!(inv.skipped.is_empty());
        // Nothing changed: everything is reused.
        let same = predict(Some(&after), &after);
        assert!(same.rerun.is_empty(), "{same:?}");
        // First frame: everything runs.
        assert_eq!(predict(None, &after).rerun, CHAIN.to_vec());
    }

    /// Each parameter reruns exactly the passes that read it (as the GPU's dependency table
    /// says) and every pass downstream of those; the passes upstream are reused.
    #[test]
    fn every_parameter_maps_to_the_graph_dependency_table() {
        for style in [Style::Watercolour, Style::Ink] {
            for key in ParamKey::ALL {
                let base = Params::for_style(style);
                let mut changed = base;
                perturb(key, &mut changed);
                let (a, b) = (inputs(base), inputs(changed));
                let names = changed_inputs(&a, &b);
                assert_eq!(names, vec![key.graph_input()], "{key:?}");
                let first = CHAIN
                    .iter()
                    .position(|pass| {
                        let deps = PASS_DEPENDENCIES.iter().find(|(p, _)| p == pass).unwrap().1;
                        names.iter().any(|n| deps.contains(n))
                    })
                    .unwrap_or_else(|| panic!("{key:?} ({names:?}) is read by no pass"));
                let inv = predict(Some(&a), &b);
                assert_eq!(inv.rerun, CHAIN[first..].to_vec(), "{style:?} {key:?}");
                assert_eq!(inv.reused, CHAIN[..first].to_vec(), "{style:?} {key:?}");
            }
        }
        // The camera, the mesh and the size are geometry inputs: everything reruns.
        let a = inputs(Params::default());
        for b in [
            FrameInputs { camera: 8, ..a },
            FrameInputs { mesh: 12, ..a },
            FrameInputs { size: (321, 240), ..a },
        ] {
            assert_eq!(predict(Some(&a), &b).rerun, CHAIN.to_vec());
        }
    }

    #[test]
    fn disabled_effects_are_identity_and_skipped() {
        let mut ui = UiState::new(Params::default());
        let before = inputs(ui.effective());
        ui.set_enabled(Effect::Paper, false);
        let p = ui.effective();
        assert_eq!(p.paper_strength, 0.0);
        assert_eq!(ui.params.paper_strength, 0.5, "the slider keeps its value");
        let inv = predict(Some(&before), &inputs(p));
        assert_eq!(inv.skipped, vec!["paper"]);
        assert!(inv.rerun.is_empty(), "{inv:?}");

        // Switching pigment off skips pigment and reruns paper (its input changed).
        let before = inputs(ui.effective());
        ui.set_enabled(Effect::Paper, true);
        ui.set_enabled(Effect::Turbulence, false);
        ui.set_enabled(Effect::Dispersion, false);
        let inv = predict(Some(&before), &inputs(ui.effective()));
        assert_eq!(inv.skipped, vec!["pigment"]);
        assert_eq!(inv.rerun, vec!["paper"]);

        // Every effect off: the identity values the frame graph skips.
        for e in Effect::ALL {
            ui.set_enabled(e, false);
        }
        let p = ui.effective();
        assert_eq!(p, Params::default().with_identity_post());
        let inv = predict(None, &inputs(p));
        assert_eq!(inv.skipped, vec!["wobble", "edge", "pigment", "paper"]);
        assert_eq!(inv.rerun, vec!["geometry"]);
        // Changing a disabled effect's slider changes nothing.
        let before = inputs(ui.effective());
        ui.params.edge_density = 3.0;
        assert_eq!(
            predict(Some(&before), &inputs(ui.effective())).rerun,
            Vec::<&str>::new()
        );

        // Fused: one pass for the whole chain.
        let mut f = inputs(Params::default());
        f.variant = Variant::Fused;
        let mut g = f;
        g.params.paper_strength = 0.9;
        assert_eq!(predict(Some(&f), &g).rerun, vec!["fused"]);
        assert_eq!(predict(Some(&f), &g).reused, vec!["geometry"]);
    }

    #[test]
    fn new_state_switches_off_identity_effects() {
        let p = Params {
            wobble: 0.0,
            edge_density: 1.0,
            ..Params::default()
        };
        let ui = UiState::new(p);
        assert!(!ui.is_enabled(Effect::Wobble) && !ui.is_enabled(Effect::Edge));
        assert!(ui.is_enabled(Effect::Paper));
        assert_eq!(ui.effective(), p);
        // The sliders sit at the defaults, ready to be switched on.
        assert_eq!(ui.params.wobble, Params::default().wobble);
        let mut on = ui.clone();
        on.set_enabled(Effect::Wobble, true);
        assert_eq!(on.effective().wobble, Params::default().wobble);
    }

    #[test]
    fn reset_and_style_switch() {
        let mut ui = UiState::new(Params::default());
        ui.params.edge_density = 3.0;
        ui.params.color = [1.0, 0.0, 0.0];
        ui.set_enabled(Effect::Paper, false);
        assert!(ui.is_modified(ParamKey::EdgeDensity));
        assert!(ui.is_modified(ParamKey::PaperStrength));
        assert!(!ui.is_modified(ParamKey::Wobble));
        ui.reset(ParamKey::EdgeDensity);
        ui.reset(ParamKey::PaperStrength);
        assert!(!ui.is_modified(ParamKey::EdgeDensity));
        assert!(ui.is_enabled(Effect::Paper));

        // To ink: untouched parameters take the ink defaults, the user's colour stays.
        ui.set_style(Style::Ink);
        let ink = Params::for_style(Style::Ink);
        assert_eq!(ui.params.style, Style::Ink);
        assert_eq!(ui.params.color, [1.0, 0.0, 0.0]);
        assert_eq!(ui.params.edge_density, ink.edge_density);
        assert_eq!(ui.params.dispersion_beta, ink.dispersion_beta);
        assert_eq!(ui.defaults(), ink);
        ui.reset(ParamKey::Color);
        assert_eq!(ui.effective(), ink);
        ui.set_style(Style::Watercolour);
        assert_eq!(ui.effective(), Params::default());
        ui.params.seed = 9;
        ui.reset_all();
        assert_eq!(ui, UiState::new(Params::default()));
    }

    #[test]
    fn every_key_has_a_tooltip_and_copies() {
        let a = Params::for_style(Style::Ink);
        for key in ParamKey::ALL {
            assert!(key.tooltip().len() > 40, "{key:?}");
            let mut b = Params::default();
            perturb(key, &mut b);
            assert!(key.differs(&b, &Params::default()), "{key:?}");
            let mut c = b;
            key.copy(&Params::default(), &mut c);
            assert_eq!(c, Params::default(), "{key:?}");
            assert!(inkwash_math::params::Preset::KEYS.contains(&key.name()));
        }
        assert_eq!(ParamKey::ALL.len(), inkwash_math::params::Preset::KEYS.len());
        let _ = a;
    }
}
