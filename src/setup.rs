//! Turning flags, presets and files into the inputs of a render: parameters and textures.

use std::path::Path;

use anyhow::{bail, Context, Result};
use inkwash_math::image::Image;
use inkwash_math::params::Preset;
use inkwash_math::texture::{paper_normals, ProceduralTextures};
use inkwash_math::{Params, Style};

use crate::cli::EffectArgs;

/// Parses a TOML preset file. Errors name the file, the line and the problem, and suggest
/// the closest key for an unknown one.
pub fn load_preset(path: &Path) -> Result<Preset> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read preset {}", path.display()))?;
    parse_preset(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
}

/// Parses preset text; the error is one line (`line N: message`).
pub fn parse_preset(text: &str) -> std::result::Result<Preset, String> {
    toml::from_str::<Preset>(text).map_err(|e| {
        let line = e.span().map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
        let mut msg = e.message().replace('\n', " ");
        if let Some(key) = msg.strip_prefix("unknown field `").and_then(|r| r.split('`').next()) {
            let best = Preset::KEYS.iter().map(|k| (strsim::levenshtein(key, k), *k)).min();
            msg = match best {
                Some((dist, k)) if dist <= 3 => format!("unknown key `{key}` (did you mean `{k}`?)"),
                _ => format!("unknown key `{key}` (valid keys: {})", Preset::KEYS.join(", ")),
            };
        }
        match line {
            Some(l) => format!("line {l}: {msg}"),
            None => msg,
        }
    })
}

/// The effective parameters: the style's defaults, then the preset, then the flags.
pub fn build_params(style_flag: Option<Style>, effect: &EffectArgs) -> Result<Params> {
    let preset = match &effect.preset {
        Some(p) => load_preset(p)?,
        None => Preset::default(),
    };
    let style = style_flag.or(preset.style).unwrap_or_default();
    let mut p = Params::for_style(style);
    preset.apply(&mut p);
    p.style = style;
    macro_rules! flag {
        ($($f:ident),*) => { $( if let Some(v) = effect.$f { p.$f = v; } )* };
    }
    flag!(
        color, light, cel_thresholds, cel_scales, silhouette_width, ink_darkness, wobble, edge_threshold,
        edge_density, turbulence_beta, dispersion_beta, paper_strength, paper_light, texture_scale, seed
    );
    if effect.wobble_centred {
        p.wobble_centred = true;
    }
    validate_params(&p).with_context(|| match &effect.preset {
        Some(path) => format!("invalid parameters (from flags or preset {})", path.display()),
        None => "invalid parameters".to_string(),
    })?;
    Ok(p)
}

/// Rejects parameters that no render can use: non-finite values and a non-positive
/// texture scale. (Flags are checked at parse time; this catches presets.)
pub fn validate_params(p: &Params) -> Result<()> {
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
    for (name, v) in scalars {
        if !v.is_finite() {
            bail!("{name} = {v} is not a finite number");
        }
    }
    let vectors: [(&str, &[f32]); 5] = [
        ("color", &p.color),
        ("light", &p.light),
        ("cel_thresholds", &p.cel_thresholds),
        ("cel_scales", &p.cel_scales),
        ("paper_light", &p.paper_light),
    ];
    for (name, v) in vectors {
        if v.iter().any(|x| !x.is_finite()) {
            bail!("{name} = {v:?} has a non-finite component");
        }
    }
    if p.texture_scale <= 0.0 {
        bail!("texture_scale = {} must be greater than 0", p.texture_scale);
    }
    Ok(())
}

/// Decodes a PNG (or any image the `image` crate's enabled decoders accept, detected from
/// its bytes, not its name).
pub fn read_image(path: &Path) -> Result<image::DynamicImage> {
    let reader = image::ImageReader::open(path)
        .with_context(|| format!("cannot read {}", path.display()))?
        .with_guessed_format()
        .with_context(|| format!("cannot read {}", path.display()))?;
    let img = reader.decode().with_context(|| format!("{}: not a readable PNG", path.display()))?;
    if img.width() == 0 || img.height() == 0 {
        bail!("{}: image is empty ({}×{})", path.display(), img.width(), img.height());
    }
    Ok(img)
}

/// Reads a grey texture as its luma, one byte per texel.
pub fn read_grey_texture(path: &Path) -> Result<Image<u8>> {
    let luma = read_image(path)?.to_luma8();
    Ok(Image { width: luma.width(), height: luma.height(), data: luma.into_raw() })
}

/// Reads a normal-map texture as RGBA bytes (alpha forced to 255).
pub fn read_normal_texture(path: &Path) -> Result<Image<[u8; 4]>> {
    let rgb = read_image(path)?.to_rgb8();
    Ok(Image {
        width: rgb.width(),
        height: rgb.height(),
        data: rgb.pixels().map(|p| [p[0], p[1], p[2], 255]).collect(),
    })
}

/// Reads a colour image as RGB in [0,1] (bytes / 255, no sRGB decode).
pub fn read_color_image(path: &Path) -> Result<Image<[f32; 3]>> {
    let rgb = read_image(path)?.to_rgb8();
    Ok(Image {
        width: rgb.width(),
        height: rgb.height(),
        data: rgb.pixels().map(|p| p.0.map(|b| b as f32 / 255.0)).collect(),
    })
}

/// The effect textures for an output of `width × height`: procedural from the seed, each
/// replaced by the user's PNG where one is given. A user paper texture without a user normal
/// map gets a normal map derived from it.
pub fn build_textures(width: u32, height: u32, params: &Params, effect: &EffectArgs) -> Result<ProceduralTextures> {
    let mut t = ProceduralTextures::generate(width, height, params.seed);
    if let Some(p) = &effect.paper_texture {
        t.paper = read_grey_texture(p)?;
        t.normals = paper_normals(&t.paper);
    }
    if let Some(p) = &effect.turbulence_texture {
        t.turbulence = read_grey_texture(p)?;
    }
    if let Some(p) = &effect.paper_normal {
        t.normals = read_normal_texture(p)?;
    }
    Ok(t)
}
