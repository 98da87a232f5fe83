//! The options that select a pipeline variant: [`IntermediateFormat`] and [`Variant`].

use std::fmt;
use std::str::FromStr;

/// Texel format of the intermediate images (the geometry colour and every post pass
/// output). The final output is always `Rgba8Unorm`.
///
/// The default is [`IntermediateFormat::Rgba16Float`]. The performance issue measures each;
/// the GPU-vs-CPU tolerances of each are stated in `tests/passes.rs`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum IntermediateFormat {
    /// 8-bit unorm per channel: 1/255 quantisation after every pass.
    Rgba8Unorm,
    /// Half float per channel (11-bit significand).
    #[default]
    Rgba16Float,
    /// Single float per channel: the intermediates hold exactly what the shaders computed.
    /// Needs the adapter to render to `rgba32float` (Vulkan does).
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
    /// One pass doing all four effects (`fused.wgsl`), recomputing the wobble for each of
    /// the edge detector's 9 neighbours.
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
        assert_eq!(IntermediateFormat::default(), IntermediateFormat::Rgba16Float);
    }
}
