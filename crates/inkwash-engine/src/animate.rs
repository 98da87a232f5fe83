//! Animated outputs for turntables: APNG (via the `png` crate, which the `image` crate
//! wraps but whose animation API it does not expose) and GIF (via `image`'s encoder).
//!
//! Frames are streamed to a temporary file beside the target and renamed on success, so a
//! failed or interrupted turntable never leaves a half-written animation.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context, Result};

/// Frames per second of the animations.
pub const FPS: u16 = 24;

/// An animation being written: its final path, its temporary path and the encoder.
pub struct Animation {
    path: PathBuf,
    tmp: PathBuf,
    encoder: Encoder,
}

enum Encoder {
    Apng(png::Writer<BufWriter<File>>),
    Gif(Box<image::codecs::gif::GifEncoder<BufWriter<File>>>),
}

fn temp_beside(path: &Path) -> Result<PathBuf> {
    let name = path
        .file_name()
        .with_context(|| format!("cannot write {}: not a file path", path.display()))?;
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let tmp = dir.join(format!(".{}.{}.tmp", name.to_string_lossy(), std::process::id()));
    crate::interrupt::register_temp(&tmp);
    Ok(tmp)
}

impl Animation {
    /// Starts an animated PNG of `frames` frames of `width × height`, looping forever.
    pub fn apng(path: &Path, width: u32, height: u32, frames: u32) -> Result<Animation> {
        let tmp = temp_beside(path)?;
        let err = |e: &dyn std::fmt::Display| anyhow!("cannot write {}: {e}", path.display());
        let file = File::create(&tmp).map_err(|e| err(&e))?;
        let mut enc = png::Encoder::new(BufWriter::new(file), width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let header = (|| {
            enc.set_animated(frames, 0)?;
            enc.set_frame_delay(1, FPS)?;
            enc.write_header()
        })();
        match header {
            Ok(w) => Ok(Animation {
                path: path.to_path_buf(),
                tmp,
                encoder: Encoder::Apng(w),
            }),
            Err(e) => {
                let _ = std::fs::remove_file(&tmp);
                Err(err(&e))
            }
        }
    }

    /// Starts an animated GIF, looping forever.
    pub fn gif(path: &Path) -> Result<Animation> {
        let tmp = temp_beside(path)?;
        let file = File::create(&tmp).map_err(|e| anyhow!("cannot write {}: {e}", path.display()))?;
        let mut enc = image::codecs::gif::GifEncoder::new_with_speed(BufWriter::new(file), 10);
        if let Err(e) = enc.set_repeat(image::codecs::gif::Repeat::Infinite) {
            let _ = std::fs::remove_file(&tmp);
            return Err(anyhow!("cannot write {}: {e}", path.display()));
        }
        Ok(Animation {
            path: path.to_path_buf(),
            tmp,
            encoder: Encoder::Gif(Box::new(enc)),
        })
    }

    /// Appends one frame.
    pub fn push(&mut self, frame: &image::RgbImage) -> Result<()> {
        let path = self.path.clone();
        let err = |e: &dyn std::fmt::Display| anyhow!("cannot write {}: {e}", path.display());
        match &mut self.encoder {
            Encoder::Apng(w) => w.write_image_data(frame.as_raw()).map_err(|e| err(&e)),
            Encoder::Gif(g) => {
                let rgba = image::DynamicImage::ImageRgb8(frame.clone()).into_rgba8();
                let delay = image::Delay::from_numer_denom_ms(1000, u32::from(FPS));
                g.encode_frame(image::Frame::from_parts(rgba, 0, 0, delay))
                    .map_err(|e| err(&e))
            }
        }
    }

    /// Finishes the file and renames it into place.
    pub fn finish(self) -> Result<()> {
        let Animation { path, tmp, encoder } = self;
        let result = match encoder {
            Encoder::Apng(w) => w.finish().map_err(|e| anyhow!("cannot write {}: {e}", path.display())),
            // The GIF trailer is written when the encoder is dropped.
            Encoder::Gif(g) => {
                drop(g);
                Ok(())
            }
        }
        .and_then(|()| std::fs::rename(&tmp, &path).map_err(|e| anyhow!("cannot write {}: {e}", path.display())));
        if result.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        crate::interrupt::unregister_temp(&tmp);
        result
    }

    /// Abandons the file, removing the temporary.
    pub fn abandon(self) {
        let tmp = self.tmp.clone();
        drop(self);
        let _ = std::fs::remove_file(&tmp);
        crate::interrupt::unregister_temp(&tmp);
    }
}

/// Expands a frame-number pattern: `%d` or `%0Nd` (e.g. `frames/%04d.png`) replaced by
/// `index`. `None` if the path has no pattern.
pub fn frame_path(pattern: &Path, index: u32) -> Option<PathBuf> {
    let s = pattern.to_string_lossy();
    let start = s.find('%')?;
    let rest = &s[start + 1..];
    let digits: String = rest.chars().take_while(|c| c.is_ascii_digit()).collect();
    if !rest[digits.len()..].starts_with('d') {
        return None;
    }
    let width: usize = digits.parse().unwrap_or(0);
    let number = format!("{index:0width$}");
    Some(PathBuf::from(format!(
        "{}{}{}",
        &s[..start],
        number,
        &rest[digits.len() + 1..]
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_patterns() {
        assert_eq!(
            frame_path(Path::new("f/%04d.png"), 7),
            Some(PathBuf::from("f/0007.png"))
        );
        assert_eq!(frame_path(Path::new("%d.png"), 12), Some(PathBuf::from("12.png")));
        assert_eq!(
            frame_path(Path::new("x%3d-y.png"), 5),
            Some(PathBuf::from("x005-y.png"))
        );
        assert_eq!(frame_path(Path::new("plain.png"), 1), None);
        assert_eq!(frame_path(Path::new("odd%x.png"), 1), None);
    }
}
