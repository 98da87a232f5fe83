//! The options that select a pipeline variant: [`IntermediateFormat`] and [`Variant`].

use std::fmt;
use std::str::FromStr;

/// Texel format of the intermediate images (the geometry colour and every post pass
/// output). The final output is always `Rgba8Unorm`.
///
/// The default is [`IntermediateFormat::Rgba32Float`]: the only format with which the
/// multipass chain stays within 1/255 of the f64 reference (rgba16float's rounding of the
/// four intermediates adds up to just over one LSB, and flips edge decisions near the
/// threshold; see the README's Performance section). The performance issue measures each;
/// the GPU-vs-CPU tolerances of each are stated in `tests/passes.rs`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum IntermediateFormat {
    /// 8-bit unorm per channel: 1/255 quantisation after every pass.
    Rgba8Unorm,
    /// Half float per channel (11-bit significand): half the memory and bandwidth of
    /// rgba32float, about one LSB of error.
    Rgba16Float,
    /// Single float per channel (the default): the intermediates hold exactly what the
    /// shaders computed. Needs the adapter to render to `rgba32float` (Vulkan does).
    #[default]
    Rgba32Float,
}

impl IntermediateFormat {
    /// Every format, in increasing precision.
    pub const ALL: [IntermediateFormat; 3] = [
        IntermediateFormat::Rgba8Unorm,
        IntermediateFormat::Rgba16Float,
        IntermediateFormat::Rgba32Float,
    ];

    /// The wgpu texture format.
    pub fn wgpu(self) -> wgpu::TextureFormat {
        match self {
            IntermediateFormat::Rgba8Unorm => wgpu::TextureFormat::Rgba8Unorm,
            IntermediateFormat::Rgba16Float => wgpu::TextureFormat::Rgba16Float,
            IntermediateFormat::Rgba32Float => wgpu::TextureFormat::Rgba32Float,
        }
    }

    /// The CLI spelling: `rgba8unorm`, `rgba16float` or `rgba32float`.
    pub fn name(self) -> &'static str {
        match self {
            IntermediateFormat::Rgba8Unorm => "rgba8unorm",
            IntermediateFormat::Rgba16Float => "rgba16float",
            IntermediateFormat::Rgba32Float => "rgba32float",
        }
    }

    /// The accuracy of the default chain in this format, as `--timings` (`accuracy`) and
    /// `--verbose` state it: the max error of the 8-bit output against the f64 reference, as
    /// `cargo xtask bench` measured it on lavapipe (21 Dec 2026; README, "Run time against
    /// error"). "Edge decisions" are the texels whose edge measure lies within rounding of
    /// the threshold, where the two outcomes differ by a full edge darkening.
    pub fn accuracy(self) -> &'static str {
        match self {
            IntermediateFormat::Rgba32Float => "within 0.5 LSB of the f64 reference (the final 8-bit rounding alone)",
            IntermediateFormat::Rgba16Float => {
                "within 1.2 LSB of the f64 reference, except where an edge decision flips (up to 56 LSB, about 0.1% of texels)"
            }
            IntermediateFormat::Rgba8Unorm => {
                "within 2.6 LSB of the f64 reference, except where an edge decision flips (up to 64 LSB, about 0.1% of texels)"
            }
        }
    }

    /// The most precise format `ctx` renders to (`Rgba32Float` on Vulkan, `Rgba16Float` on
    /// GL), the default when none is asked for; `None` when it renders to none of them.
    pub fn best_supported(ctx: &crate::GpuContext) -> Option<IntermediateFormat> {
        IntermediateFormat::ALL
            .into_iter()
            .rev()
            .find(|&f| ctx.supports_format(f))
    }

    /// Bytes per texel.
    pub fn bytes_per_texel(self) -> u32 {
        match self {
            IntermediateFormat::Rgba8Unorm => 4,
            IntermediateFormat::Rgba16Float => 8,
            IntermediateFormat::Rgba32Float => 16,
        }
    }
}

impl fmt::Display for IntermediateFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for IntermediateFormat {
    type Err = String;
    /// Parses `rgba8unorm`, `rgba16float` or `rgba32float` (case-insensitive).
    fn from_str(s: &str) -> Result<Self, String> {
        let l = s.trim().to_ascii_lowercase();
        IntermediateFormat::ALL
            .into_iter()
            .find(|f| f.name() == l)
            .ok_or_else(|| {
                format!("unknown intermediate format {s:?}: expected rgba8unorm, rgba16float or rgba32float")
            })
    }
}

/// How the post chain runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Variant {
    /// One pass per effect (`wobble.wgsl`, `edge.wgsl`, `pigment.wgsl`, `paper.wgsl`), each
    /// writing an intermediate image; identity passes are skipped.
    #[default]
    Multipass,
    /// The four effects fused into one computation in f32, rounded to the intermediate
    /// format once (`fused.wgsl`, `fused_compute.wgsl`); see [`FusedKernel`] for how.
    Fused,
}

impl Variant {
    /// Both variants.
    pub const ALL: [Variant; 2] = [Variant::Multipass, Variant::Fused];

    /// The CLI spelling: `multipass` or `fused`.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Multipass => "multipass",
            Variant::Fused => "fused",
        }
    }
}

impl fmt::Display for Variant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Variant {
    type Err = String;
    /// Parses `multipass` or `fused` (case-insensitive).
    fn from_str(s: &str) -> Result<Self, String> {
        let l = s.trim().to_ascii_lowercase();
        Variant::ALL
            .into_iter()
            .find(|v| v.name() == l)
            .ok_or_else(|| format!("unknown variant {s:?}: expected multipass or fused"))
    }
}

/// Which implementation runs [`Variant::Fused`]. All three compute the same values with the
/// same `common.wgsl` functions, in f32 from the input to the fused output (the tests hold
/// them to each other and to the CPU mirror).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum FusedKernel {
    /// Two fragment passes (the default): `wobble.wgsl` into an internal `rgba32float`
    /// image (exact f32, so no rounding is added), then `fused.wgsl` with the wobble bit
    /// off, which reads the wobbled 3×3 neighbourhood from it. The wobble is computed once
    /// per pixel instead of 9 times.
    #[default]
    Split,
    /// `shaders/fused_compute.wgsl`: 4×4 pixel blocks per invocation, the wobble computed
    /// once per block texel plus a 1-texel ring. Falls back to [`FusedKernel::Split`] where
    /// the device has no compute shaders or storage textures of the format. On lavapipe it
    /// is slower than `Split` (CPU rasterisers run compute invocations less efficiently).
    Compute,
    /// `shaders/fused.wgsl` alone: one fragment per pixel, the wobble recomputed for each of
    /// the edge detector's 9 neighbours (the reference implementation; slow).
    Fragment,
}

impl FusedKernel {
    /// Every choice.
    pub const ALL: [FusedKernel; 3] = [FusedKernel::Split, FusedKernel::Compute, FusedKernel::Fragment];

    /// `split`, `compute` or `fragment`.
    pub fn name(self) -> &'static str {
        match self {
            FusedKernel::Split => "split",
            FusedKernel::Compute => "compute",
            FusedKernel::Fragment => "fragment",
        }
    }
}

impl fmt::Display for FusedKernel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for FusedKernel {
    type Err = String;
    /// Parses `split`, `compute` or `fragment` (case-insensitive).
    fn from_str(s: &str) -> Result<Self, String> {
        let l = s.trim().to_ascii_lowercase();
        FusedKernel::ALL
            .into_iter()
            .find(|v| v.name() == l)
            .ok_or_else(|| format!("unknown fused kernel {s:?}: expected split, compute or fragment"))
    }
}

/// The edge measure: the reference's 8 neighbours, or 4 (an approximation with fewer loads,
/// offered for the time-vs-error table; it has no CPU mirror of its own and is measured
/// against the 8-neighbour reference).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum EdgeNeighbours {
    /// Mean absolute intensity difference to the 8 neighbours (the design; the default).
    #[default]
    Eight,
    /// Mean over the 4 edge-adjacent neighbours.
    Four,
}

impl EdgeNeighbours {
    /// `8` or `4`.
    pub fn count(self) -> u32 {
        match self {
            EdgeNeighbours::Eight => 8,
            EdgeNeighbours::Four => 4,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_round_trips() {
        for f in IntermediateFormat::ALL {
            assert_eq!(f.name().parse::<IntermediateFormat>().unwrap(), f);
            assert_eq!(f.to_string().to_uppercase().parse::<IntermediateFormat>().unwrap(), f);
        }
        for v in Variant::ALL {
            assert_eq!(v.name().parse::<Variant>().unwrap(), v);
        }
        assert!("rgba16"
            .parse::<IntermediateFormat>()
            .unwrap_err()
            .contains("rgba16float"));
        assert!("single".parse::<Variant>().unwrap_err().contains("multipass"));
        assert_eq!(IntermediateFormat::default(), IntermediateFormat::Rgba32Float);
    }
}
