//! Animated outputs for turntables: APNG (via the `png` crate, which the `image` crate
//! wraps but whose animation API it does not expose) and GIF (via `image`'s encoder).
//!
//! Frames are streamed to an [`AtomicFile`] (a temporary beside the target, synced and renamed
//! on success), so a failed or interrupted turntable never leaves a half-written animation.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use anyhow::Result;

use crate::output::AtomicFile;

/// Frames per second of the animations.
pub const FPS: u16 = 24;

/// An animation being written: its atomic file and the encoder.
pub struct Animation {
    file: AtomicFile,
    encoder: Encoder,
}

enum Encoder {
    Apng(png::Writer<BufWriter<File>>),
    Gif(Box<image::codecs::gif::GifEncoder<BufWriter<File>>>),
}

impl Animation {
    /// Starts an animated PNG of `frames` frames of `width × height`, looping forever,
    /// compressed at `level`.
    pub fn apng(
        path: &Path,
        width: u32,
        height: u32,
        frames: u32,
        level: crate::output::PngCompression,
    ) -> Result<Animation> {
        let (file, w) = AtomicFile::create(path)?;
        let mut enc = png::Encoder::new(w, width, height);
        enc.set_compression(level.png());
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let header = (|| {
            enc.set_animated(frames, 0)?;
            enc.set_frame_delay(1, FPS)?;
            enc.write_header()
        })();
        match header {
            Ok(w) => Ok(Animation {
                file,
                encoder: Encoder::Apng(w),
            }),
            Err(e) => {
                let err = file.error(&e);
                file.abandon();
                Err(err)
            }
        }
    }

    /// Starts an animated GIF, looping forever.
    pub fn gif(path: &Path) -> Result<Animation> {
        let (file, w) = AtomicFile::create(path)?;
        let mut enc = image::codecs::gif::GifEncoder::new_with_speed(w, 10);
        if let Err(e) = enc.set_repeat(image::codecs::gif::Repeat::Infinite) {
            let err = file.error(&e);
            file.abandon();
            return Err(err);
        }
        Ok(Animation {
            file,
            encoder: Encoder::Gif(Box::new(enc)),
        })
    }

    /// Appends one frame.
    pub fn push(&mut self, frame: &image::RgbImage) -> Result<()> {
        let file = &self.file;
        match &mut self.encoder {
            Encoder::Apng(w) => w.write_image_data(frame.as_raw()).map_err(|e| file.error(&e)),
            Encoder::Gif(g) => {
                let rgba = image::DynamicImage::ImageRgb8(frame.clone()).into_rgba8();
                let delay = image::Delay::from_numer_denom_ms(1000, u32::from(FPS));
                g.encode_frame(image::Frame::from_parts(rgba, 0, 0, delay))
                    .map_err(|e| file.error(&e))
            }
        }
    }

    /// Finishes the file and renames it into place.
    pub fn finish(self) -> Result<()> {
        let Animation { file, encoder } = self;
        let finished = match encoder {
            Encoder::Apng(w) => w.finish().map_err(|e| file.error(&e)),
            // The GIF trailer is written (and the file closed) when the encoder is dropped.
            Encoder::Gif(g) => {
                drop(g);
                Ok(())
            }
        };
        match finished {
            Ok(()) => file.commit(),
            Err(e) => {
                file.abandon();
                Err(e)
            }
        }
    }

    /// Abandons the file, removing the temporary.
    pub fn abandon(self) {
        let Animation { file, encoder } = self;
        drop(encoder);
        file.abandon();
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
