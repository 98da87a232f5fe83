//! Writing PNGs safely: to a temporary file beside the target, then renamed, so a failure
//! never leaves a partial file and never clobbers an earlier one.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use inkwash_math::image::Image;
use inkwash_math::reference::to_unorm8;

/// Encodes `img` as PNG to `path` atomically (temporary file + rename).
pub fn write_png_atomic(path: &Path, img: &image::DynamicImage) -> Result<()> {
    write_atomic_with(path, |w| img.write_to(w, image::ImageFormat::Png).map_err(|e| e.to_string()))
}

/// Writes `bytes` to `path` atomically (temporary file + rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |w| std::io::Write::write_all(w, bytes).map_err(|e| e.to_string()))
}

/// Writes `path` atomically: `write` fills a temporary file beside it, which is synced and
/// renamed over `path` only on success; on failure it is removed and `path` is untouched.
fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::result::Result<(), String>,
) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path.file_name().with_context(|| format!("cannot write {}: not a file path", path.display()))?;
    let tmp = dir.join(format!(".{}.{}.tmp", name.to_string_lossy(), std::process::id()));
    let result = (|| -> Result<()> {
        let file = std::fs::File::create(&tmp).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
        let mut w = std::io::BufWriter::new(file);
        write(&mut w).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
        let file = w.into_inner().map_err(|e| anyhow::anyhow!("cannot write {}: {}", path.display(), e.error()))?;
        file.sync_all().map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
        std::fs::rename(&tmp, path).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// An RGB float image in [0,1] as 8-bit RGB (round to nearest, NaN → 0).
pub fn rgb8(img: &Image<[f32; 3]>) -> image::DynamicImage {
    let data = img.data.iter().flat_map(|c| c.map(to_unorm8)).collect();
    image::DynamicImage::ImageRgb8(image::RgbImage::from_raw(img.width, img.height, data).expect("size matches"))
}

/// A grey float image in [0,1] as 8-bit grey.
pub fn grey8(img: &Image<f32>) -> image::DynamicImage {
    let data = img.data.iter().map(|&v| to_unorm8(v)).collect();
    image::DynamicImage::ImageLuma8(image::GrayImage::from_raw(img.width, img.height, data).expect("size matches"))
}

/// Writes the named buffers into `dir` (created if missing) as `<name>.png`.
pub fn dump_passes(dir: &Path, buffers: &[(&str, image::DynamicImage)]) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    for (name, img) in buffers {
        write_png_atomic(&dir.join(format!("{name}.png")), img)?;
    }
    Ok(())
}
