//! Turning flags, presets and files into the inputs of a render: parameters and textures.

use std::path::Path;

use anyhow::{bail, Context, Result};
use inkwash_math::image::Image;
use inkwash_math::params::Preset;
use inkwash_math::texture::{paper_normals, ProceduralTextures};
use inkwash_math::{Params, Style};

use crate::cli::EffectArgs;

/// Largest preset file read: 1 MiB (a full preset is under 1 KiB; this keeps `/dev/zero` from
/// filling memory).
pub const MAX_PRESET_BYTES: u64 = 1 << 20;

/// Parses a TOML preset file. Errors name the file, the line and the problem, and suggest
/// the closest key for an unknown one.
pub fn load_preset(path: &Path) -> Result<Preset> {
    use std::io::Read as _;
    let cannot = || format!("cannot read preset {}", path.display());
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_PRESET_BYTES + 1).read_to_end(&mut bytes))
        .with_context(cannot)?;
    if bytes.len() as u64 > MAX_PRESET_BYTES {
        bail!(
            "{}: preset is larger than {} KiB",
            path.display(),
            MAX_PRESET_BYTES >> 10
        );
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        anyhow::anyhow!(
            "{}: not UTF-8 text (invalid byte at offset {})",
            path.display(),
            e.utf8_error().valid_up_to()
        )
    })?;
    parse_preset(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
}

/// Parses preset text; the error is one line (`line N: message`).
///
/// Besides the TOML syntax and the types, the values are checked: non-finite numbers (TOML's
/// `nan` and `inf`, and finite values beyond the `f32` range such as `1e39`) and a
/// `texture_scale` ≤ 0 are errors. Every other finite value is accepted, however far from the
/// usual range: the effect formulas are total and clamp what needs clamping.
/// Never panics, whatever the text is.
pub fn parse_preset(text: &str) -> std::result::Result<Preset, String> {
    let preset = toml::from_str::<Preset>(text).map_err(|e| {
        let line = e
            .span()
            .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
        let mut msg = e.message().replace('\n', " ");
        if let Some(key) = msg
            .strip_prefix("unknown field `")
            .and_then(|r| r.split('`').next())
        {
            let best = Preset::KEYS
                .iter()
                .map(|k| (strsim::levenshtein(key, k), *k))
                .min();
            msg = match best {
                Some((dist, k)) if dist <= 3 => {
                    format!("unknown key `{key}` (did you mean `{k}`?)")
                }
                _ => format!(
                    "unknown key `{key}` (valid keys: {})",
                    Preset::KEYS.join(", ")
                ),
            };
        }
        match line {
            Some(l) => format!("line {l}: {msg}"),
            None => msg,
        }
    })?;
    check_preset(&preset, text)?;
    Ok(preset)
}

/// The value checks of [`parse_preset`], with the line of the offending key where it can be
/// found.
fn check_preset(p: &Preset, text: &str) -> std::result::Result<(), String> {
    let at = |key: &str, msg: String| {
        let line = text.lines().position(|l| {
            let l = l.trim_start();
            let l = l.strip_prefix('"').unwrap_or(l);
            l.strip_prefix(key).is_some_and(|r| r.trim_start_matches('"').trim_start().starts_with('='))
        });
        match line {
            Some(i) => format!("line {}: {msg}", i + 1),
            None => msg,
        }
    };
    const WHY: &str = "NaN, inf and values beyond ±3.4e38 (the f32 range) are rejected";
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
    for (key, v) in scalars {
        if let Some(v) = v.filter(|v| !v.is_finite()) {
            return Err(at(key, format!("{key} = {v} is not a finite number ({WHY})")));
        }
    }
    let vectors: [(&str, Option<&[f32]>); 5] = [
        ("color", p.color.as_ref().map(|v| &v[..])),
        ("light", p.light.as_ref().map(|v| &v[..])),
        ("cel_thresholds", p.cel_thresholds.as_ref().map(|v| &v[..])),
        ("cel_scales", p.cel_scales.as_ref().map(|v| &v[..])),
        ("paper_light", p.paper_light.as_ref().map(|v| &v[..])),
    ];
    for (key, v) in vectors {
        if let Some(v) = v.filter(|v| v.iter().any(|x| !x.is_finite())) {
            return Err(at(key, format!("{key} = {v:?} has a non-finite component ({WHY})")));
        }
    }
    if let Some(v) = p.texture_scale.filter(|&v| v <= 0.0) {
        return Err(at("texture_scale", format!("texture_scale = {v} must be greater than 0")));
    }
    Ok(())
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
        color,
        light,
        cel_thresholds,
        cel_scales,
        silhouette_width,
        ink_darkness,
        wobble,
        edge_threshold,
        edge_density,
        turbulence_beta,
        dispersion_beta,
        paper_strength,
        paper_light,
        texture_scale,
        seed
    );
    if effect.wobble_centred {
        p.wobble_centred = true;
    }
    validate_params(&p).with_context(|| match &effect.preset {
        Some(path) => format!(
            "invalid parameters (from flags or preset {})",
            path.display()
        ),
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

/// Largest width and height of a user image (a texture or the `stylize` input): 16384, the
/// common GPU texture limit. Checked on the declared size, before any pixel is decoded.
pub const MAX_IMAGE_SIDE: u32 = 16384;

/// Largest decoded size of a user image: 512 MiB (e.g. 11585² RGBA8, or 16384² grey). Checked
/// on the declared size, before the pixel buffer is allocated.
pub const MAX_IMAGE_BYTES: u64 = 512 << 20;

/// The decoder limits every user image is read under ([`MAX_IMAGE_SIDE`], [`MAX_IMAGE_BYTES`]).
pub fn image_limits() -> image::Limits {
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_IMAGE_SIDE);
    limits.max_image_height = Some(MAX_IMAGE_SIDE);
    limits.max_alloc = Some(MAX_IMAGE_BYTES);
    limits
}

/// Decodes a PNG (or any image the `image` crate's enabled decoders accept, detected from
/// its bytes, not its name) from a file, under [`image_limits`].
pub fn read_image(path: &Path) -> Result<image::DynamicImage> {
    let file =
        std::fs::File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
    decode_image(&path.display().to_string(), std::io::BufReader::new(file))
}

/// Decodes an image held in memory, exactly as [`read_image`] decodes a file; `name` is used
/// only in messages. Never panics, whatever the bytes are (the fuzzing entry point).
pub fn decode_image_bytes(name: &str, bytes: &[u8]) -> Result<image::DynamicImage> {
    decode_image(name, std::io::Cursor::new(bytes))
}

/// Decodes an image from `reader` under [`image_limits`]: a declared size beyond them is
/// rejected before anything is allocated, and so is an empty (0-pixel) image.
pub fn decode_image<R: std::io::BufRead + std::io::Seek>(
    name: &str,
    mut reader: R,
) -> Result<image::DynamicImage> {
    let declared = png_declared_size(&mut reader);
    let mut decoder = image::ImageReader::new(reader)
        .with_guessed_format()
        .with_context(|| format!("cannot read {name}"))?;
    decoder.limits(image_limits());
    let img = decoder.decode().map_err(|e| match (&e, declared) {
        (image::ImageError::Limits(_), Some((w, h))) => anyhow::anyhow!(
            "{name}: image is too large ({w}×{h}; at most {MAX_IMAGE_SIDE}×{MAX_IMAGE_SIDE} pixels and {} MiB decoded)",
            MAX_IMAGE_BYTES >> 20
        ),
        (image::ImageError::Limits(_), None) => anyhow::anyhow!(
            "{name}: image is too large (at most {MAX_IMAGE_SIDE}×{MAX_IMAGE_SIDE} pixels and {} MiB decoded)",
            MAX_IMAGE_BYTES >> 20
        ),
        _ => anyhow::anyhow!("{name}: not a readable PNG: {e}"),
    })?;
    if img.width() == 0 || img.height() == 0 {
        bail!("{name}: image is empty ({}×{})", img.width(), img.height());
    }
    Ok(img)
}

/// The width and height a PNG's IHDR declares, for messages; the reader is left where it was.
fn png_declared_size<R: std::io::Read + std::io::Seek>(reader: &mut R) -> Option<(u32, u32)> {
    let start = reader.stream_position().ok()?;
    let mut head = [0u8; 24];
    let read = reader.read_exact(&mut head);
    reader.seek(std::io::SeekFrom::Start(start)).ok()?;
    read.ok()?;
    if &head[..8] != b"\x89PNG\r\n\x1a\n" || &head[12..16] != b"IHDR" {
        return None;
    }
    let be = |i: usize| u32::from_be_bytes([head[i], head[i + 1], head[i + 2], head[i + 3]]);
    Some((be(16), be(20)))
}

/// A grey texture from any image: its luma, one byte per texel (16-bit images are scaled,
/// palettes expanded, alpha ignored).
pub fn grey_texture(img: &image::DynamicImage) -> Image<u8> {
    let luma = img.to_luma8();
    Image {
        width: luma.width(),
        height: luma.height(),
        data: luma.into_raw(),
    }
}

/// A normal-map texture from any image: RGBA bytes, alpha forced to 255.
pub fn normal_texture(img: &image::DynamicImage) -> Image<[u8; 4]> {
    let rgb = img.to_rgb8();
    Image {
        width: rgb.width(),
        height: rgb.height(),
        data: rgb.pixels().map(|p| [p[0], p[1], p[2], 255]).collect(),
    }
}

/// A colour image from any image: RGB in [0,1] (8-bit values / 255, no sRGB decode; alpha
/// ignored).
pub fn color_image(img: &image::DynamicImage) -> Image<[f32; 3]> {
    let rgb = img.to_rgb8();
    Image {
        width: rgb.width(),
        height: rgb.height(),
        data: rgb
            .pixels()
            .map(|p| p.0.map(|b| b as f32 / 255.0))
            .collect(),
    }
}

/// Reads a grey texture as its luma, one byte per texel.
pub fn read_grey_texture(path: &Path) -> Result<Image<u8>> {
    Ok(grey_texture(&read_image(path)?))
}

/// Reads a normal-map texture as RGBA bytes (alpha forced to 255).
pub fn read_normal_texture(path: &Path) -> Result<Image<[u8; 4]>> {
    Ok(normal_texture(&read_image(path)?))
}

/// Reads a colour image as RGB in [0,1] (bytes / 255, no sRGB decode).
pub fn read_color_image(path: &Path) -> Result<Image<[f32; 3]>> {
    Ok(color_image(&read_image(path)?))
}

/// The effect textures for an output of `width × height`: procedural from the seed, each
/// replaced by the user's PNG where one is given. A user paper texture without a user normal
/// map gets a normal map derived from it.
pub fn build_textures(
    width: u32,
    height: u32,
    params: &Params,
    effect: &EffectArgs,
) -> Result<ProceduralTextures> {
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
