//! Writing PNGs safely: to a temporary file beside the target, then renamed, so a failure
//! never leaves a partial file and never clobbers an earlier one.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use inkwash_math::image::Image;
use inkwash_math::reference::to_unorm8;

/// How hard the PNG encoder compresses (`--png-compression`). The pixels are the same at
/// every level; only the file size and the time to encode differ.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum PngCompression {
    /// Fastest encoding, larger files (the default: users wait for the process).
    #[default]
    Fast,
    /// The encoder's balanced default.
    Default,
    /// Smallest files, slowest encoding.
    Best,
}

impl PngCompression {
    fn image(self) -> image::codecs::png::CompressionType {
        use image::codecs::png::CompressionType;
        match self {
            PngCompression::Fast => CompressionType::Fast,
            PngCompression::Default => CompressionType::Default,
            PngCompression::Best => CompressionType::Best,
        }
    }

    /// The same level for the `png` crate's streamed encoder (animated PNGs).
    pub fn png(self) -> png::Compression {
        match self {
            PngCompression::Fast => png::Compression::Fast,
            PngCompression::Default => png::Compression::Balanced,
            PngCompression::Best => png::Compression::High,
        }
    }

    /// Encodes `img` as PNG into `w` at this level (adaptive row filters).
    fn encode(self, img: &image::DynamicImage, w: &mut dyn std::io::Write) -> Result<(), String> {
        let enc =
            image::codecs::png::PngEncoder::new_with_quality(w, self.image(), image::codecs::png::FilterType::Adaptive);
        img.write_with_encoder(enc).map_err(|e| e.to_string())
    }
}

/// Encodes `img` as PNG at `level` to `path` atomically (temporary file + rename).
pub fn write_png_atomic(path: &Path, img: &image::DynamicImage, level: PngCompression) -> Result<()> {
    write_atomic_with(path, |w| level.encode(img, w))
}

/// Writes `bytes` to `path` atomically (temporary file + rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |w| std::io::Write::write_all(w, bytes).map_err(|e| e.to_string()))
}

/// A file being written atomically: a temporary file beside its target (registered with
/// [`crate::interrupt`], so Ctrl-C removes it), synced and renamed over the target by
/// [`AtomicFile::commit`], removed by [`AtomicFile::abandon`]. Until the commit the target is
/// untouched. The one atomic write: [`write_atomic`], [`write_png_atomic`] and the streamed
/// animations ([`crate::animate`]) all go through it.
#[derive(Debug)]
pub struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
}

impl AtomicFile {
    /// Creates the temporary file for `path` and a buffered writer to it.
    ///
    /// # Errors
    /// `cannot write PATH: …` if `path` has no file name or the temporary cannot be created.
    pub fn create(path: &Path) -> Result<(AtomicFile, std::io::BufWriter<std::fs::File>)> {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let name = path
            .file_name()
            .with_context(|| format!("cannot write {}: not a file path", path.display()))?;
        let tmp = dir.join(format!(".{}.{}.tmp", name.to_string_lossy(), std::process::id()));
        crate::interrupt::register_temp(&tmp);
        let file = AtomicFile {
            path: path.to_path_buf(),
            tmp,
        };
        match std::fs::File::create(&file.tmp) {
            Ok(f) => Ok((file, std::io::BufWriter::new(f))),
            Err(e) => {
                let err = file.error(&e);
                file.abandon();
                Err(err)
            }
        }
    }

    /// The target path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// `cannot write PATH: e`, naming the target (never the temporary).
    pub fn error(&self, e: &dyn std::fmt::Display) -> anyhow::Error {
        anyhow::anyhow!("cannot write {}: {e}", self.path.display())
    }

    /// Syncs the (fully written and closed) temporary to disk and renames it over the target;
    /// on failure removes it and leaves the target untouched. For writers that consume their
    /// file (the animation encoders); one that can hand the file back uses
    /// [`AtomicFile::commit_file`].
    ///
    /// # Errors
    /// `cannot write PATH: …` if the sync or the rename fails.
    pub fn commit(self) -> Result<()> {
        match std::fs::File::open(&self.tmp) {
            Ok(file) => self.commit_file(file),
            Err(e) => {
                let err = self.error(&e);
                self.abandon();
                Err(err)
            }
        }
    }

    /// [`AtomicFile::commit`] with the temporary's own (flushed) file handle, synced without
    /// opening it again.
    ///
    /// # Errors
    /// `cannot write PATH: …` if the sync or the rename fails.
    pub fn commit_file(self, file: std::fs::File) -> Result<()> {
        let result = file
            .sync_all()
            .and_then(|()| {
                drop(file);
                std::fs::rename(&self.tmp, &self.path)
            })
            .map_err(|e| self.error(&e));
        if result.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
        }
        crate::interrupt::unregister_temp(&self.tmp);
        result
    }

    /// Removes the temporary; the target is untouched.
    pub fn abandon(self) {
        let _ = std::fs::remove_file(&self.tmp);
        crate::interrupt::unregister_temp(&self.tmp);
    }
}

/// Writes `path` atomically: `write` fills a temporary file beside it, which is synced and
/// renamed over `path` only on success; on failure it is removed and `path` is untouched.
fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::result::Result<(), String>,
) -> Result<()> {
    let (file, mut w) = AtomicFile::create(path)?;
    let written = write(&mut w).and_then(|()| w.into_inner().map_err(|e| e.error().to_string()));
    match written {
        Ok(handle) => file.commit_file(handle),
        Err(e) => {
            let err = file.error(&e);
            file.abandon();
            Err(err)
        }
    }
}

/// An intermediate buffer, in float, as the pipeline produced it.
#[derive(Clone, Debug)]
pub enum Buffer {
    /// RGB in \[0,1\] (colours; normals encoded as `n·0.5 + 0.5`).
    Rgb(Image<[f32; 3]>),
    /// One channel (depth).
    Grey(Image<f32>),
}

impl Buffer {
    /// Width and height.
    pub fn size(&self) -> (u32, u32) {
        match self {
            Buffer::Rgb(i) => (i.width, i.height),
            Buffer::Grey(i) => (i.width, i.height),
        }
    }

    /// As an 8-bit image (round to nearest, NaN → 0).
    pub fn to_8bit(&self) -> image::DynamicImage {
        match self {
            Buffer::Rgb(i) => rgb8(i),
            Buffer::Grey(i) => grey8(i),
        }
    }

    /// Encoded for `format`: 8- or 16-bit PNG, or 32-bit float EXR.
    pub fn encode(&self, format: DumpFormat) -> image::DynamicImage {
        let q16 = |v: f32| (inkwash_math::common::clamp01(v) as f64 * 65535.0 + 0.5).floor() as u16;
        match (format, self) {
            (DumpFormat::Png, b) => b.to_8bit(),
            (DumpFormat::Png16, Buffer::Rgb(i)) => image::DynamicImage::ImageRgb16(
                image::ImageBuffer::from_raw(i.width, i.height, i.data.iter().flat_map(|c| c.map(q16)).collect())
                    .expect("size matches"),
            ),
            (DumpFormat::Png16, Buffer::Grey(i)) => image::DynamicImage::ImageLuma16(
                image::ImageBuffer::from_raw(i.width, i.height, i.data.iter().map(|&v| q16(v)).collect())
                    .expect("size matches"),
            ),
            (DumpFormat::Exr, Buffer::Rgb(i)) => image::DynamicImage::ImageRgb32F(
                image::ImageBuffer::from_raw(i.width, i.height, i.data.iter().flatten().copied().collect())
                    .expect("size matches"),
            ),
            (DumpFormat::Exr, Buffer::Grey(i)) => image::DynamicImage::ImageRgb32F(
                image::ImageBuffer::from_raw(i.width, i.height, i.data.iter().flat_map(|&v| [v, v, v]).collect())
                    .expect("size matches"),
            ),
        }
    }
}

/// The file format of `--dump-passes`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum DumpFormat {
    /// 8-bit PNG.
    #[default]
    Png,
    /// 16-bit PNG.
    Png16,
    /// 32-bit float OpenEXR (the float intermediates without quantisation).
    Exr,
}

impl DumpFormat {
    /// The file extension.
    pub fn extension(self) -> &'static str {
        match self {
            DumpFormat::Png | DumpFormat::Png16 => "png",
            DumpFormat::Exr => "exr",
        }
    }

    fn describe(self, b: &Buffer) -> &'static str {
        match (self, b) {
            (DumpFormat::Png, Buffer::Rgb(_)) => "png rgb8",
            (DumpFormat::Png, Buffer::Grey(_)) => "png luma8",
            (DumpFormat::Png16, Buffer::Rgb(_)) => "png rgb16",
            (DumpFormat::Png16, Buffer::Grey(_)) => "png luma16",
            (DumpFormat::Exr, _) => "exr rgb32f",
        }
    }
}

/// An RGB float image in \[0,1\] as 8-bit RGB (round to nearest, NaN → 0).
pub fn rgb8(img: &Image<[f32; 3]>) -> image::DynamicImage {
    let data = img.data.iter().flat_map(|c| c.map(to_unorm8)).collect();
    image::DynamicImage::ImageRgb8(image::RgbImage::from_raw(img.width, img.height, data).expect("size matches"))
}

/// A grey float image in \[0,1\] as 8-bit grey.
pub fn grey8(img: &Image<f32>) -> image::DynamicImage {
    let data = img.data.iter().map(|&v| to_unorm8(v)).collect();
    image::DynamicImage::ImageLuma8(image::GrayImage::from_raw(img.width, img.height, data).expect("size matches"))
}

/// Writes the named buffers into `dir` (created if missing) as `<name>.<ext>`, plus a
/// `passes.json` sidecar listing each file with its size and format.
pub fn dump_passes(dir: &Path, buffers: &[(&str, Buffer)], format: DumpFormat, level: PngCompression) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut listing = Vec::new();
    for (name, buf) in buffers {
        let file = format!("{name}.{}", format.extension());
        let img = buf.encode(format);
        write_atomic_with(&dir.join(&file), |w| match format {
            DumpFormat::Exr => img.write_to(w, image::ImageFormat::OpenExr).map_err(|e| e.to_string()),
            DumpFormat::Png | DumpFormat::Png16 => level.encode(&img, w),
        })?;
        let (w, h) = buf.size();
        listing.push(
            serde_json::json!({ "name": name, "file": file, "width": w, "height": h, "format": format.describe(buf) }),
        );
    }
    let json = serde_json::to_string_pretty(&serde_json::json!({ "passes": listing })).expect("json");
    write_atomic(&dir.join("passes.json"), json.as_bytes())
}
