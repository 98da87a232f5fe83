//! The configuration matrix: what a run does ([`Options`]) and every pipeline variant of the
//! time-vs-error table ([`Config`], [`configs`]).

use std::path::PathBuf;

use inkwash_gpu::{EdgeNeighbours, FusedKernel, IntermediateFormat, RenderOptions, Variant};

/// What `cargo xtask bench` does.
#[derive(Clone, Debug)]
pub struct Options {
    /// Output directory (`target/bench`).
    pub out: PathBuf,
    /// Fewer frames and no 4K / 1M-triangle cases (a quick look; still a real measurement).
    pub quick: bool,
    /// Frames timed per configuration (after 2 warm-up frames).
    pub frames: u32,
    /// Save this run as `baselines/NAME.json`.
    pub save_baseline: Option<String>,
    /// Compare with `baselines/NAME.json`.
    pub baseline: Option<String>,
    /// Run the OpenCV peer comparison (needs `python3` with `cv2`).
    pub peer: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            out: crate::paths::target_dir().join("bench"),
            quick: false,
            frames: 12,
            save_baseline: None,
            baseline: None,
            peer: true,
        }
    }
}

/// One pipeline variant of the table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Config {
    /// Multipass or fused.
    pub variant: Variant,
    /// The fused kernel (ignored for multipass).
    pub kernel: FusedKernel,
    /// Intermediate format.
    pub format: IntermediateFormat,
    /// The edge measure.
    pub edge: EdgeNeighbours,
}

impl Config {
    /// `multipass/rgba16float`, `fused-split/rgba32float`, `…/4-edge`.
    pub fn key(&self) -> String {
        let base = match self.variant {
            Variant::Multipass => format!("multipass/{}", self.format.name()),
            Variant::Fused => format!("fused-{}/{}", self.kernel.name(), self.format.name()),
        };
        match self.edge {
            EdgeNeighbours::Eight => base,
            EdgeNeighbours::Four => base + "/4-edge",
        }
    }

    /// Its renderer options, with the copy floor measured.
    pub(super) fn options(&self) -> RenderOptions {
        RenderOptions {
            variant: self.variant,
            fused_kernel: self.kernel,
            intermediate_format: self.format,
            edge_neighbours: self.edge,
            measure_copy_floor: true,
            ..RenderOptions::default()
        }
    }

    /// The default path: `inkwash render`'s, [`inkwash_engine::pipeline::default_variant`]
    /// with `RenderOptions::default()`'s kernel, format and edge measure.
    pub fn is_default(&self) -> bool {
        let d = RenderOptions::default();
        self.variant == inkwash_engine::pipeline::default_variant(false)
            && self.format == d.intermediate_format
            && self.edge == d.edge_neighbours
            && (self.variant == Variant::Multipass || self.kernel == d.fused_kernel)
    }
}

/// `inkwash render`'s renderer options: [`RenderOptions::default`] on the command line's
/// default chain ([`inkwash_engine::pipeline::default_variant`]).
pub fn default_options() -> RenderOptions {
    RenderOptions {
        variant: inkwash_engine::pipeline::default_variant(false),
        ..RenderOptions::default()
    }
}

/// Every configuration of the table, in order.
pub fn configs() -> Vec<Config> {
    let c = |variant, kernel, format, edge| Config {
        variant,
        kernel,
        format,
        edge,
    };
    let (eight, four) = (EdgeNeighbours::Eight, EdgeNeighbours::Four);
    let mut v = Vec::new();
    for format in IntermediateFormat::ALL {
        v.push(c(Variant::Multipass, FusedKernel::default(), format, eight));
    }
    for kernel in [FusedKernel::Split, FusedKernel::Compute] {
        for format in IntermediateFormat::ALL {
            v.push(c(Variant::Fused, kernel, format, eight));
        }
    }
    for format in [IntermediateFormat::Rgba8Unorm, IntermediateFormat::Rgba16Float] {
        v.push(c(Variant::Multipass, FusedKernel::default(), format, four));
        v.push(c(Variant::Fused, FusedKernel::Split, format, four));
    }
    v.push(c(
        Variant::Fused,
        FusedKernel::Fragment,
        IntermediateFormat::Rgba16Float,
        eight,
    ));
    v
}
