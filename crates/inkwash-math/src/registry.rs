//! The pass registry: one declaration per pass, from which every list of passes is derived.
//!
//! A pass's [`Pass::name`] is the name it has everywhere: `shaders/<name>.wgsl`, the mirror
//! module `inkwash_math::<name>`, the goldens that exercise it, the frame graph's step, the
//! `--timings` entry, the viewer's HUD row and debug view. The GPU crate's enable bits, the
//! frame graph's dependency keys, the timing and HUD order, the dump names, the golden
//! `passes` derivation, the prop suite's pass list and the bench's variants are all read
//! from [`PASSES`]; `cargo xtask tidy` checks that each pass has its three places (WGSL,
//! mirror, golden).
//!
//! Adding a post pass starts here: a `const` [`Pass`] and an entry in [`PASSES`] (see
//! ARCHITECTURE.md, "Adding a pass").

use crate::post::PostParams;

/// One pass of the pipeline, declared once.
#[derive(Clone, Copy, Debug)]
pub struct Pass {
    /// The shared name (see the module docs).
    pub name: &'static str,
    /// One line: what the pass does.
    pub summary: &'static str,
    /// The `PostUniforms.enabled` bit (WGSL `ENABLE_<NAME>`) set while the pass is not its
    /// identity; 0 for the geometry pass, which always runs.
    pub enable_bit: u32,
    /// What it reads besides its input images: parameter names (fields of
    /// [`crate::Params`]) and the frame's other inputs (`camera`, `mesh`, `size`,
    /// `cull_back_faces`, and `textures`, the procedural or user textures). The frame graph
    /// keys the pass's output on exactly these.
    pub reads: &'static [&'static str],
    /// Its input images, by the name of the pass that writes them. A skipped pass's output
    /// is its first input's.
    pub inputs: &'static [&'static str],
    /// The images it writes: `(GPU frame name, dump name)`, the dump name being the stable
    /// file name of `--dump-passes`.
    pub outputs: &'static [(&'static str, &'static str)],
    /// True when the pass is its identity under these parameters: it is then skipped, and
    /// skipping is byte-identical to running it. Never true for the geometry pass.
    pub is_identity: fn(&PostParams<f32>) -> bool,
    /// Pure white (blank paper) is a fixed point of the pass, so outside the painted region
    /// its output is white. False for paper lighting, which lights the blank paper too
    /// (the frame graph then takes the outside from the cached blank paper).
    pub keeps_white: bool,
}

impl Pass {
    /// True when this pass is a post pass (anything but the geometry pass).
    pub fn is_post(&self) -> bool {
        self.enable_bit != 0
    }
}

fn never(_: &PostParams<f32>) -> bool {
    false
}

/// Rasterises and shades the mesh (cel or ink): `shaders/geometry.wgsl`, [`crate::geometry`].
pub const GEOMETRY: Pass = Pass {
    name: "geometry",
    summary: "rasterise the mesh and shade it (cel bands or ink tones), with normals, depth and object positions",
    enable_bit: 0,
    reads: &[
        "style",
        "color",
        "light",
        "cel_thresholds",
        "cel_scales",
        "silhouette_width",
        "ink_darkness",
        "camera",
        "mesh",
        "size",
        "cull_back_faces",
        // Object space needs the geometry's object positions (another target).
        "pigment_space",
    ],
    inputs: &[],
    outputs: &[
        ("geometry", "geometry_color"),
        ("geometry.normal", "normals"),
        ("geometry.depth", "depth"),
        ("geometry.object", "object_position"),
    ],
    is_identity: never,
    keeps_white: true,
};

/// Paper wobble, `uv + paper·D`: `shaders/wobble.wgsl`, [`crate::wobble`].
pub const WOBBLE: Pass = Pass {
    name: "wobble",
    summary: "resample the colour at uv + paper·D (D = 0: identity)",
    enable_bit: 1,
    reads: &["wobble", "wobble_centred", "texture_scale", "textures"],
    inputs: &["geometry"],
    outputs: &[("wobble", "wobble")],
    is_identity: PostParams::wobble_is_identity,
    keeps_white: true,
};

/// Edge darkening, eq. 3.1 on edges: `shaders/edge.wgsl`, [`crate::edge`].
pub const EDGE: Pass = Pass {
    name: "edge",
    summary: "darken edges with eq. 3.1 at d_edge (d_edge = 1: identity)",
    enable_bit: 2,
    reads: &["edge_threshold", "edge_density"],
    inputs: &["wobble"],
    outputs: &[("edge", "edge")],
    is_identity: PostParams::edge_is_identity,
    keeps_white: true,
};

/// Turbulence flow and pigment dispersion, eq. 3.2 + 3.1: `shaders/pigment.wgsl`,
/// [`crate::pigment`].
pub const PIGMENT: Pass = Pass {
    name: "pigment",
    summary: "turbulence flow and pigment dispersion, d = 1 + β(I − 0.5) (both β = 0: identity)",
    enable_bit: 4,
    reads: &[
        "turbulence_beta",
        "dispersion_beta",
        "pigment_space",
        "texture_scale",
        "textures",
    ],
    // The edge output, and the wobbled image for the paper-white test.
    inputs: &["edge", "wobble"],
    outputs: &[("pigment", "pigment")],
    is_identity: PostParams::pigment_is_identity,
    keeps_white: true,
};

/// Paper normal-map lighting: `shaders/paper.wgsl`, [`crate::paper`].
pub const PAPER: Pass = Pass {
    name: "paper",
    summary: "light the paper normal map, lerp(1, max(N·L, 0), s) (s = 0: identity)",
    enable_bit: 8,
    reads: &["paper_strength", "paper_light", "texture_scale", "textures"],
    inputs: &["pigment"],
    outputs: &[("paper", "paper")],
    is_identity: PostParams::paper_is_identity,
    keeps_white: false,
};

/// Every pass, in pipeline order: the geometry pass, then the post passes.
pub const PASSES: &[Pass] = &[GEOMETRY, WOBBLE, EDGE, PIGMENT, PAPER];

/// The names of [`PASSES`], in order.
pub const PASS_NAMES: [&str; PASSES.len()] = {
    let mut names = [""; PASSES.len()];
    let mut i = 0;
    while i < PASSES.len() {
        names[i] = PASSES[i].name;
        i += 1;
    }
    names
};

/// The frame's steps that are not passes of the chain, in the order they are timed after
/// the passes: the split fused kernel's wobble, the fused chain, the 8-bit output, the
/// blank paper outside the painted region.
pub const OTHER_STEPS: &[&str] = &["fused.wobble", "fused", "output", "blank_paper"];

/// Images of a frame that no pass of [`PASSES`] writes: `(GPU frame name, dump name)` —
/// the `stylize` input and the fused chain's output.
pub const OTHER_OUTPUTS: &[(&str, &str)] = &[("input", "input"), ("fused", "fused")];

/// The post passes ([`PASSES`] without the geometry pass), in order.
pub fn post_passes() -> impl Iterator<Item = &'static Pass> {
    PASSES.iter().filter(|p| p.is_post())
}

/// The pass called `name`.
pub fn pass(name: &str) -> Option<&'static Pass> {
    PASSES.iter().find(|p| p.name == name)
}

/// The enable bits of every post pass: `ENABLE_WOBBLE | ENABLE_EDGE | …`.
pub fn all_enabled_bits() -> u32 {
    post_passes().fold(0, |bits, p| bits | p.enable_bit)
}

/// The enable bits of the post passes that are not their identity under `p`. WGSL: the
/// `enabled` field of `PostUniforms`.
pub fn enabled_bits(p: &PostParams<f32>) -> u32 {
    post_passes()
        .filter(|pass| !(pass.is_identity)(p))
        .fold(0, |bits, pass| bits | pass.enable_bit)
}

/// Every timed step, in the order `--timings` lists them: [`PASSES`], then [`OTHER_STEPS`].
pub fn timed_steps() -> impl Iterator<Item = &'static str> {
    PASSES.iter().map(|p| p.name).chain(OTHER_STEPS.iter().copied())
}

/// The stable dump name of the GPU frame's image `gpu_name` (see [`Pass::outputs`] and
/// [`OTHER_OUTPUTS`]).
pub fn dump_name(gpu_name: &str) -> Option<&'static str> {
    PASSES
        .iter()
        .flat_map(|p| p.outputs.iter())
        .chain(OTHER_OUTPUTS)
        .find(|(g, _)| *g == gpu_name)
        .map(|(_, d)| *d)
}

/// The passes that read `input` (a parameter name or a frame input such as `textures`).
pub fn readers_of(input: &str) -> impl Iterator<Item = &'static Pass> + '_ {
    PASSES.iter().filter(move |p| p.reads.contains(&input))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{ParamKey, Params, Style};

    #[test]
    fn names_are_unique_and_bits_distinct_powers_of_two() {
        for (i, a) in PASSES.iter().enumerate() {
            for b in &PASSES[i + 1..] {
                assert_ne!(a.name, b.name);
                assert_eq!(a.enable_bit & b.enable_bit, 0, "{} and {}", a.name, b.name);
            }
            assert!(a.enable_bit == 0 || a.enable_bit.is_power_of_two(), "{}", a.name);
        }
        assert_eq!(PASSES.iter().filter(|p| !p.is_post()).count(), 1, "one geometry pass");
    }

    #[test]
    fn inputs_name_earlier_passes() {
        for (i, p) in PASSES.iter().enumerate() {
            for input in p.inputs {
                let j = PASSES.iter().position(|q| q.name == *input);
                assert!(
                    j.is_some_and(|j| j < i),
                    "{}: input {input} is not an earlier pass",
                    p.name
                );
            }
        }
    }

    #[test]
    fn reads_are_parameters_or_frame_inputs() {
        const FRAME_INPUTS: &[&str] = &["camera", "mesh", "size", "cull_back_faces", "textures"];
        for p in PASSES {
            for r in p.reads {
                assert!(
                    ParamKey::from_name(r).is_some() || FRAME_INPUTS.contains(r),
                    "{}: reads {r}, which is neither a parameter nor a frame input",
                    p.name
                );
            }
        }
        // Every parameter feeds some pass (the seed through the textures).
        for key in ParamKey::ALL {
            let fed = readers_of(key.name()).count() + usize::from(*key == ParamKey::Seed);
            assert!(fed > 0, "parameter {} feeds no pass", key.name());
        }
    }

    #[test]
    fn identity_parameters_make_every_post_pass_the_identity() {
        for style in [Style::Watercolour, Style::Ink] {
            let defaults = PostParams::<f32>::new(&Params::for_style(style));
            assert_eq!(
                enabled_bits(&defaults),
                all_enabled_bits(),
                "{style:?} defaults enable every pass"
            );
            let identity = PostParams::<f32>::new(&Params::for_style(style).with_identity_post());
            assert_eq!(enabled_bits(&identity), 0);
        }
    }

    #[test]
    fn dump_names_are_unique() {
        let all: Vec<_> = PASSES
            .iter()
            .flat_map(|p| p.outputs.iter())
            .chain(OTHER_OUTPUTS)
            .collect();
        for (i, a) in all.iter().enumerate() {
            for b in &all[i + 1..] {
                assert!(a.0 != b.0 && a.1 != b.1, "{a:?} and {b:?}");
            }
        }
        assert_eq!(dump_name("geometry.depth"), Some("depth"));
        assert_eq!(dump_name("nonsense"), None);
    }
}
