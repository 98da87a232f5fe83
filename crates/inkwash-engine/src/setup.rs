//! Turning flags, presets and files into the inputs of a render: parameters and textures.

use std::path::Path;

use anyhow::{bail, Context, Result};
use inkwash_math::image::Image;
use inkwash_math::params::{ParamKey, Preset};
use inkwash_math::registry::per_material;
use inkwash_math::texture::{paper_normals, ProceduralTextures};
use inkwash_math::{Params, Style};
use std::collections::BTreeMap;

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

/// The candidate nearest to `name` by edit distance, when it is within 3 edits (ties: the
/// first in alphabetical order): the "did you mean" of an unknown preset key or material.
pub fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (strsim::levenshtein(name, c), c))
        .min()
        .filter(|&(dist, _)| dist <= 3)
        .map(|(_, c)| c)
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
        // Count bytes, not chars: a span need not fall on a char boundary.
        let line = e.span().map(|s| {
            let upto = &text.as_bytes()[..s.start.min(text.len())];
            upto.iter().filter(|&&b| b == b'\n').count() + 1
        });
        let mut msg = e.message().replace('\n', " ");
        if let Some(key) = msg.strip_prefix("unknown field `").and_then(|r| r.split('`').next()) {
            let keys: Vec<&str> = Preset::KEYS.iter().copied().chain(["material"]).collect();
            msg = match closest(key, keys.iter().copied()) {
                Some(k) => format!("unknown key `{key}` (did you mean `{k}`?)"),
                None => format!("unknown key `{key}` (valid keys: {})", keys.join(", ")),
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
            l.strip_prefix(key)
                .is_some_and(|r| r.trim_start_matches('"').trim_start().starts_with('='))
        });
        match line {
            Some(i) => format!("line {}: {msg}", i + 1),
            None => msg,
        }
    };
    const WHY: &str = "NaN, inf and values beyond ±3.4e38 (the f32 range) are rejected";
    // Unset keys keep their (finite) defaults, so the first key `Params::check` names is
    // one the preset set.
    let mut params = Params::default();
    p.apply(&mut params);
    params.check().map_err(|e| match e {
        inkwash_math::params::ParamError::NotFinite { .. } => at(e.key(), format!("{e} ({WHY})")),
        inkwash_math::params::ParamError::TextureScale(_) => at(e.key(), e.to_string()),
    })?;
    for (name, table) in &p.material {
        // The line of the table's header, where one can be found.
        let header = text.lines().position(|l| {
            let l = l.trim_start();
            l.starts_with("[material.") && l.contains(name.as_str())
        });
        let here = |msg: String| match header {
            Some(i) => format!("line {}: [material.{name:?}]: {msg}", i + 1),
            None => format!("[material.{name:?}]: {msg}"),
        };
        if let Some(problem) = table_problem(table) {
            return Err(here(problem));
        }
    }
    Ok(())
}

/// What is wrong with a `[material."NAME"]` table, if anything: a nested table, a key
/// that cannot differ per material ([`per_material`]), or a value no render can use.
pub fn table_problem(table: &Preset) -> Option<String> {
    if !table.material.is_empty() {
        return Some("a material table cannot hold material tables".into());
    }
    if let Some(key) = table.keys_set().into_iter().find(|k| !per_material(*k)) {
        let allowed: Vec<&str> = ParamKey::ALL
            .iter()
            .filter(|k| per_material(**k))
            .map(|k| k.name())
            .collect();
        return Some(format!(
            "`{}` cannot differ per material (a material table sets the effects of the post \
             passes: {})",
            key.name(),
            allowed.join(", ")
        ));
    }
    let mut params = Params::default();
    table.apply(&mut params);
    params
        .check()
        .err()
        .map(|e| format!("{e} (NaN, inf and values beyond ±3.4e38 (the f32 range) are rejected)"))
}

/// The effective parameters: the style's defaults, then the preset, then the flags.
pub fn build_params(style_flag: Option<Style>, effect: &EffectArgs) -> Result<Params> {
    build_look(style_flag, effect).map(|(p, _)| p)
}

/// The per-material tables of a preset, by material name ([`Preset::material`]).
pub type MaterialTables = BTreeMap<String, Preset>;

/// [`build_params`] and the preset's `[material."NAME"]` tables, which a scene takes with
/// `Scene::direct` (each over the effective parameters, for its material's faces).
pub fn build_look(style_flag: Option<Style>, effect: &EffectArgs) -> Result<(Params, MaterialTables)> {
    let preset = match &effect.preset {
        Some(p) => load_preset(p)?,
        None => Preset::default(),
    };
    let style = style_flag.or(preset.style).unwrap_or_default();
    let mut p = Params::for_style(style);
    preset.apply(&mut p);
    p.style = style;
    effect.params.0.apply(&mut p);
    validate_params(&p).with_context(|| match &effect.preset {
        Some(path) => format!("invalid parameters (from flags or preset {})", path.display()),
        None => "invalid parameters".to_string(),
    })?;
    Ok((p, preset.material))
}

/// Adds `more`'s tables to `tables`: a material in both takes `more`'s keys over its own
/// (a batch job's preset and `[job.params]` over the command's preset).
pub fn merge_tables(tables: &mut MaterialTables, more: &MaterialTables) {
    for (name, table) in more {
        tables.entry(name.clone()).or_default().merge(table);
    }
}

/// Rejects parameters that no render can use: non-finite values and a non-positive
/// texture scale. (Flags are checked at parse time; this catches presets.)
pub fn validate_params(p: &Params) -> Result<()> {
    p.check().map_err(anyhow::Error::from)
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

/// Decodes a PNG from a file, under [`image_limits`]. The format is detected from the bytes,
/// not the name: anything but PNG is an error naming what it is.
pub fn read_image(path: &Path) -> Result<image::DynamicImage> {
    let file = std::fs::File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
    decode_image(&path.display().to_string(), std::io::BufReader::new(file))
}

/// Decodes an image held in memory, exactly as [`read_image`] decodes a file; `name` is used
/// only in messages. Never panics, whatever the bytes are (the fuzzing entry point).
pub fn decode_image_bytes(name: &str, bytes: &[u8]) -> Result<image::DynamicImage> {
    decode_image(name, std::io::Cursor::new(bytes))
}

/// Decodes an image from `reader` under [`image_limits`]: a declared size beyond them is
/// rejected before anything is allocated, and so is an empty (0-pixel) image.
pub fn decode_image<R: std::io::BufRead + std::io::Seek>(name: &str, mut reader: R) -> Result<image::DynamicImage> {
    let declared = png_declared_size(&mut reader);
    if let Some(problem) = png_structure_problem(&mut reader) {
        bail!("{name}: not a readable PNG: {problem}");
    }
    let mut decoder = image::ImageReader::new(reader)
        .with_guessed_format()
        .with_context(|| format!("cannot read {name}"))?;
    decoder.limits(image_limits());
    // Only PNG is read, whatever other decoders the build has (GIF and EXR are enabled for
    // writing): a smaller attack surface, and what the flags document. Unrecognised bytes go to
    // the PNG decoder, which names what is wrong with them.
    match decoder.format() {
        Some(image::ImageFormat::Png) | None => decoder.set_format(image::ImageFormat::Png),
        Some(other) => bail!("{name}: not a readable PNG: the bytes are {other:?}, and only PNG is read"),
    }
    let img = decoder.decode().map_err(|e| match &e {
        image::ImageError::Limits(_) => {
            let size = match declared {
                Some((w, h, Some(bytes))) => format!("{w}×{h}, {} MiB decoded; ", bytes.div_ceil(1 << 20)),
                Some((w, h, None)) => format!("{w}×{h}; "),
                None => String::new(),
            };
            anyhow::anyhow!(
                "{name}: image is too large ({size}at most {MAX_IMAGE_SIDE}×{MAX_IMAGE_SIDE} pixels and {} MiB decoded)",
                MAX_IMAGE_BYTES >> 20
            )
        }
        _ => anyhow::anyhow!("{name}: not a readable PNG: {e}"),
    })?;
    if img.width() == 0 || img.height() == 0 {
        bail!("{name}: image is empty ({}×{})", img.width(), img.height());
    }
    Ok(img)
}

/// The width, height and (where the colour type is valid) decoded size in bytes that a PNG's
/// IHDR declares, for messages. The reader is left where it was.
fn png_declared_size<R: std::io::Read + std::io::Seek>(reader: &mut R) -> Option<(u32, u32, Option<u64>)> {
    let start = reader.stream_position().ok()?;
    let mut head = [0u8; 26];
    let read = reader.read_exact(&mut head);
    reader.seek(std::io::SeekFrom::Start(start)).ok()?;
    read.ok()?;
    if &head[..8] != b"\x89PNG\r\n\x1a\n" || &head[12..16] != b"IHDR" {
        return None;
    }
    let be = |i: usize| u32::from_be_bytes([head[i], head[i + 1], head[i + 2], head[i + 3]]);
    let (w, h) = (be(16), be(20));
    // Channels as decoded (palettes expand to RGB) and bytes per sample (16-bit stays 16-bit).
    let channels = match head[25] {
        0 => Some(1u64),
        2 | 3 => Some(3),
        4 => Some(2),
        6 => Some(4),
        _ => None,
    };
    let sample = if head[24] == 16 { 2 } else { 1 };
    Some((w, h, channels.map(|c| (w as u64 * h as u64).saturating_mul(c * sample))))
}

/// Structural problems in a PNG's chunk list that crash the `png` decoder (0.18.1) instead of
/// being reported, found by fuzzing: a `PLTE` whose length is not a multiple of 3 (a slice
/// index panic while expanding the palette). Walks the chunk headers only (seeking over the
/// data), and leaves the reader where it was. `None` for anything that is not a PNG.
fn png_structure_problem<R: std::io::Read + std::io::Seek>(reader: &mut R) -> Option<String> {
    use std::io::SeekFrom;
    let start = reader.stream_position().ok()?;
    let mut problem = None;
    let mut head = [0u8; 8];
    if reader.read_exact(&mut head).is_ok() && &head == b"\x89PNG\r\n\x1a\n" {
        // At most a million chunks: a bound, not a limit any real file meets.
        for _ in 0..1_000_000 {
            if reader.read_exact(&mut head).is_err() {
                break;
            }
            let len = u32::from_be_bytes([head[0], head[1], head[2], head[3]]);
            match &head[4..8] {
                b"PLTE" if len % 3 != 0 || len > 3 * 256 => {
                    problem = Some(format!(
                        "its PLTE chunk is {len} bytes (a palette is 1 to 256 RGB triples)"
                    ));
                    break;
                }
                b"IEND" => break,
                _ => {}
            }
            if reader.seek(SeekFrom::Current(i64::from(len) + 4)).is_err() {
                break;
            }
        }
    }
    reader.seek(SeekFrom::Start(start)).ok()?;
    problem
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

/// A colour image from any image: RGB in \[0,1\] (8-bit values / 255, no sRGB decode; alpha
/// ignored).
pub fn color_image(img: &image::DynamicImage) -> Image<[f32; 3]> {
    // An RGB8 image is read in place; any other is converted first.
    let converted;
    let rgb = match img.as_rgb8() {
        Some(rgb) => rgb,
        None => {
            converted = img.to_rgb8();
            &converted
        }
    };
    Image {
        width: rgb.width(),
        height: rgb.height(),
        data: rgb.pixels().map(|p| p.0.map(|b| b as f32 / 255.0)).collect(),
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

/// Reads a colour image as RGB in \[0,1\] (bytes / 255, no sRGB decode).
pub fn read_color_image(path: &Path) -> Result<Image<[f32; 3]>> {
    Ok(color_image(&read_image(path)?))
}

/// The effect textures, for an output of any size: the procedural tile of the seed
/// ([`crate::texture_cache::tile`], through the disk cache), each texture replaced by the
/// user's PNG where one is given. A user paper texture without a user normal map gets a
/// normal map derived from it.
pub fn build_textures(params: &Params, effect: &EffectArgs) -> Result<ProceduralTextures> {
    let mut t = crate::texture_cache::tile(params.seed);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn preset_values_are_checked_with_their_line() {
        assert_eq!(parse_preset("").unwrap(), Preset::default());
        let e = parse_preset("wobble = 0.1\nedge_density = nan\n").unwrap_err();
        assert!(
            e.starts_with("line 2: edge_density = NaN is not a finite number"),
            "{e}"
        );
        let e = parse_preset("\n\ndispersion_beta = 1e39\n").unwrap_err();
        assert!(
            e.starts_with("line 3: dispersion_beta = inf is not a finite number"),
            "{e}"
        );
        assert!(e.contains("beyond ±3.4e38"), "{e}");
        let e = parse_preset("light = [0, -inf, 1]").unwrap_err();
        assert!(
            e.starts_with("line 1: light = [0.0, -inf, 1.0] has a non-finite component"),
            "{e}"
        );
        let e = parse_preset("seed = 3\n\"texture_scale\" = -1\n").unwrap_err();
        assert_eq!(e, "line 2: texture_scale = -1 must be greater than 0");
        // Wild but finite: accepted, and then accepted by the parameter check too.
        let p =
            parse_preset("edge_density = -1e6\nturbulence_beta = 1e6\nwobble = 10\ntexture_scale = 1e-30\n").unwrap();
        let mut params = Params::default();
        p.apply(&mut params);
        validate_params(&params).unwrap();
    }

    #[test]
    fn preset_error_lines_count_bytes_not_chars() {
        // Multi-byte characters before the error: the line number is still right.
        let e = parse_preset("# ümlaut ✓ 水墨\n# 🖌\nwobble = \"x\"\n").unwrap_err();
        assert!(e.starts_with("line 3: "), "{e}");
    }

    /// Fuzz crash (texture target, crash-f8cafa8f): an IHDR of 0xffffffff × 0xffffffff made the
    /// decoded-size estimate for the message overflow u64 (a panic with overflow checks).
    #[test]
    fn fuzz_regression_ihdr_max_dimensions() {
        let crash = b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR\xff\xff\xff\xff\xff\xff\xff\xff\x08\x03\0\0\0\x51\x86\x6c\xdb\x3d\0\xa8\x0cPLTiE\xff\xff\xff\0\r\x01";
        let e = decode_image_bytes("crash.png", crash).unwrap_err().to_string();
        assert!(e.starts_with("crash.png: "), "{e}");
    }

    /// Fuzz crash (texture target, crash-c29ac140, here with valid CRCs so it also reaches the
    /// decoder outside fuzzing builds): a 13-byte PLTE made the png crate's palette expansion
    /// index out of bounds (png 0.18.1, src/decoder/transform/palette.rs:74).
    #[test]
    fn fuzz_regression_plte_length_not_a_multiple_of_three() {
        let crash = b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\0\x05\0\0\0@\x01\x03\0\0\0\xe84/y\0\0\0\rPLTE\xff\xffS\0\x03t\xb0\xb1S\xff&\x80\0gqK\x01\0\0\0.IDATx\x01\x01#\0\xdc\xff\0\x020\x03\0\x01\0\x02\x03\0\0\x89PNG\r\n\x1a\n";
        let e = decode_image_bytes("plte.png", crash).unwrap_err().to_string();
        assert_eq!(
            e,
            "plte.png: not a readable PNG: its PLTE chunk is 13 bytes (a palette is 1 to 256 RGB triples)"
        );
        // Every length that is not a whole number of triples, in a PNG that is otherwise fine.
        for len in [1usize, 2, 4, 5, 769, 771] {
            let mut p = b"\x89PNG\r\n\x1a\n".to_vec();
            chunk(&mut p, b"IHDR", &[0, 0, 0, 2, 0, 0, 0, 2, 8, 3, 0, 0, 0]);
            chunk(&mut p, b"PLTE", &vec![200; len]);
            chunk(
                &mut p,
                b"IDAT",
                &[
                    0x78, 0x01, 0x01, 0x06, 0x00, 0xf9, 0xff, 0, 0, 0, 0, 0, 0, 0x00, 0x06, 0x00, 0x01,
                ],
            );
            chunk(&mut p, b"IEND", &[]);
            let e = decode_image_bytes("p.png", &p).unwrap_err().to_string();
            assert!(e.contains(&format!("its PLTE chunk is {len} bytes")), "{e}");
        }
    }

    fn chunk(out: &mut Vec<u8>, ty: &[u8; 4], data: &[u8]) {
        out.extend((data.len() as u32).to_be_bytes());
        let start = out.len();
        out.extend(ty);
        out.extend(data);
        let crc = crc32fast::hash(&out[start..]);
        out.extend(crc.to_be_bytes());
    }

    #[test]
    fn images_are_png_only_and_size_checked_first() {
        let gif = b"GIF89a\x01\x00\x01\x00\x80\x00\x00\xff\xff\xff\x00\x00\x00!\xf9\x04\x01\x00\x00\x00\x00,\x00\x00\x00\x00\x01\x00\x01\x00\x00\x02\x02D\x01\x00;";
        let e = decode_image_bytes("a.png", gif).unwrap_err().to_string();
        assert_eq!(e, "a.png: not a readable PNG: the bytes are Gif, and only PNG is read");
        let e = decode_image_bytes("b.png", b"").unwrap_err().to_string();
        assert!(e.starts_with("b.png: not a readable PNG"), "{e}");

        // A valid PNG round-trips; one declaring 100000×100000 is refused from its header alone.
        let mut bytes = Vec::new();
        image::DynamicImage::ImageLuma8(image::GrayImage::from_pixel(3, 2, image::Luma([7])))
            .write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
            .unwrap();
        let img = decode_image_bytes("c.png", &bytes).unwrap();
        assert_eq!(grey_texture(&img).data, vec![7; 6]);
        let mut huge = bytes.clone();
        huge[16..24].copy_from_slice(&[0, 1, 0x86, 0xa0, 0, 1, 0x86, 0xa0]); // IHDR 100000×100000
        let crc = crc32fast::hash(&huge[12..29]);
        huge[29..33].copy_from_slice(&crc.to_be_bytes());
        let e = decode_image_bytes("d.png", &huge).unwrap_err().to_string();
        assert_eq!(
            e,
            "d.png: image is too large (100000×100000, 9537 MiB decoded; at most 16384×16384 pixels and 512 MiB decoded)"
        );
    }
}
