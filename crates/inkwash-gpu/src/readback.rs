//! Reading images back from the GPU: texture → buffer copies with the row padding
//! (`COPY_BYTES_PER_ROW_ALIGNMENT`) handled, and decoding of every format the pipeline
//! writes into `f32` RGBA ([`PassBuffer`]) or an `image::RgbaImage`.

use crate::error::GpuError;
use crate::resources::GpuImage;
use inkwash_math::image::Image;

/// An intermediate image read back from the GPU, as `f32` RGBA, row 0 at the top.
///
/// Decoded exactly: `Rgba8Unorm` as `byte / 255`, `Rgba16Float` from the half floats,
/// `Rgba32Float` as stored. For the geometry buffers the fourth channel carries extra data:
/// `geometry.normal` has w = 1 where covered (0 elsewhere), `geometry.position` has
/// w = the fragment depth (1.0 where not covered).
#[derive(Clone, Debug, PartialEq)]
pub struct PassBuffer {
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// Row-major texels.
    pub data: Vec<[f32; 4]>,
}

impl PassBuffer {
    /// Texel `(x, y)`. Precondition: in range.
    pub fn get(&self, x: u32, y: u32) -> [f32; 4] {
        self.data[y as usize * self.width as usize + x as usize]
    }

    /// The RGB channels as an image (the form the CPU passes use).
    pub fn rgb(&self) -> Image<[f32; 3]> {
        Image {
            width: self.width,
            height: self.height,
            data: self.data.iter().map(|t| [t[0], t[1], t[2]]).collect(),
        }
    }

    /// One channel (0 = r … 3 = a) as a grey image. Precondition: `channel < 4`.
    pub fn channel(&self, channel: usize) -> Image<f32> {
        Image {
            width: self.width,
            height: self.height,
            data: self.data.iter().map(|t| t[channel]).collect(),
        }
    }

    /// As an 8-bit image (for `--dump-passes`): each channel clamped to `[0, 1]` and rounded
    /// to nearest, as `inkwash_math::reference::to_unorm8`; alpha forced to 255.
    pub fn to_rgba8(&self) -> image::RgbaImage {
        let mut out = image::RgbaImage::new(self.width, self.height);
        for (px, t) in out.pixels_mut().zip(&self.data) {
            let c = |v: f32| inkwash_math::reference::to_unorm8(v);
            *px = image::Rgba([c(t[0]), c(t[1]), c(t[2]), 255]);
        }
        out
    }
}

/// A texture → buffer copy recorded but not yet mapped.
pub(crate) struct Pending {
    buffer: wgpu::Buffer,
    width: u32,
    height: u32,
    padded_row: u32,
    unpadded_row: u32,
    format: wgpu::TextureFormat,
}

fn bytes_per_texel(format: wgpu::TextureFormat) -> u32 {
    format.block_copy_size(None).unwrap_or(4)
}

/// Records a copy of the whole of `image` into a new mappable buffer, rows padded to
/// `COPY_BYTES_PER_ROW_ALIGNMENT`.
pub(crate) fn copy_to_buffer(device: &wgpu::Device, encoder: &mut wgpu::CommandEncoder, image: &GpuImage) -> Pending {
    copy_texture_to_buffer(device, encoder, &image.texture)
}

/// [`copy_to_buffer`] of any 2D texture (its whole first mip level and layer).
fn copy_texture_to_buffer(
    device: &wgpu::Device,
    encoder: &mut wgpu::CommandEncoder,
    texture: &wgpu::Texture,
) -> Pending {
    let (width, height, format) = (texture.width(), texture.height(), texture.format());
    let unpadded_row = width * bytes_per_texel(format);
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let padded_row = unpadded_row.div_ceil(align) * align;
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: u64::from(padded_row) * u64::from(height),
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded_row),
                rows_per_image: Some(height),
            },
        },
        wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
    );
    Pending {
        buffer,
        width,
        height,
        padded_row,
        unpadded_row,
        format,
    }
}

/// Reads an 8-bit colour texture back as an opaque RGBA image: `Rgba8Unorm[Srgb]` as stored,
/// `Bgra8Unorm[Srgb]` (the usual swapchain formats) with red and blue swapped; alpha is set to
/// 255. The bytes are the stored ones (no sRGB decoding). Records, submits and waits.
///
/// For what is not a pass output, such as the viewer's whole-window capture; pass outputs come
/// back through [`crate::GpuFrame`].
///
/// # Errors
/// [`GpuError::InvalidInput`] for another format; [`GpuError::Device`] if the copy cannot be
/// mapped.
pub fn read_rgba8_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
) -> Result<image::RgbaImage, GpuError> {
    use wgpu::TextureFormat as T;
    let bgra = match texture.format() {
        T::Rgba8Unorm | T::Rgba8UnormSrgb => false,
        T::Bgra8Unorm | T::Bgra8UnormSrgb => true,
        other => {
            return Err(GpuError::InvalidInput(format!(
                "read_rgba8_texture reads 8-bit RGBA or BGRA textures, not {other:?}"
            )))
        }
    };
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("readback"),
    });
    let pending = copy_texture_to_buffer(device, &mut encoder, texture);
    queue.submit([encoder.finish()]);
    let mut bytes = map_all(device, &[&pending])?.remove(0);
    for px in bytes.chunks_exact_mut(4) {
        if bgra {
            px.swap(0, 2);
        }
        px[3] = 255;
    }
    Ok(rgba8_image(pending.width, pending.height, bytes))
}

type MapResult = std::sync::mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>;

/// Asks for `buffer` to be mapped for reading; the receiver says when it is.
fn map_request(buffer: &wgpu::Buffer) -> MapResult {
    let (tx, rx) = std::sync::mpsc::channel();
    buffer.slice(..).map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    rx
}

/// Waits until the device has finished the submitted work (and the maps asked for).
fn wait(device: &wgpu::Device) -> Result<(), GpuError> {
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map(|_| ())
        .map_err(|e| GpuError::Device(format!("waiting for the readback failed: {e}")))
}

/// The mapped contents of `buffer` once `rx` says it is mapped, passed to `read`; unmaps it.
fn read_mapped<T>(buffer: &wgpu::Buffer, rx: MapResult, read: impl FnOnce(&[u8]) -> T) -> Result<T, GpuError> {
    rx.recv()
        .map_err(|_| GpuError::Device("readback callback never ran".into()))?
        .map_err(|e| GpuError::Device(format!("mapping the readback buffer failed: {e}")))?;
    let view = buffer
        .get_mapped_range(..)
        .map_err(|e| GpuError::Device(format!("reading the mapped buffer failed: {e:?}")))?;
    let out = read(&view);
    drop(view);
    buffer.unmap();
    Ok(out)
}

/// Reads back a `MAP_READ` buffer after the copies into it were submitted: maps it, waits,
/// returns its bytes (for buffers outside the frame graph, such as a test harness's).
///
/// # Errors
/// [`GpuError::Device`] if the wait or the map fails.
pub fn read_buffer(device: &wgpu::Device, buffer: &wgpu::Buffer) -> Result<Vec<u8>, GpuError> {
    let rx = map_request(buffer);
    wait(device)?;
    read_mapped(buffer, rx, <[u8]>::to_vec)
}

/// Maps every buffer (after the copies were submitted), waits once, and returns each
/// image's tightly packed bytes in order.
pub(crate) fn map_all(device: &wgpu::Device, pending: &[&Pending]) -> Result<Vec<Vec<u8>>, GpuError> {
    let results: Vec<MapResult> = pending.iter().map(|p| map_request(&p.buffer)).collect();
    wait(device)?;
    let mut out = Vec::with_capacity(pending.len());
    for (p, rx) in pending.iter().zip(results) {
        out.push(read_mapped(&p.buffer, rx, |view| {
            let mut bytes = Vec::with_capacity((p.unpadded_row * p.height) as usize);
            for row in view.chunks_exact(p.padded_row as usize) {
                bytes.extend_from_slice(&row[..p.unpadded_row as usize]);
            }
            bytes
        })?);
    }
    Ok(out)
}

impl Pending {
    /// Decodes the bytes [`map_all`] returned for this readback.
    pub fn decode(&self, bytes: &[u8]) -> PassBuffer {
        let data = decode(bytes, self.format);
        PassBuffer {
            width: self.width,
            height: self.height,
            data,
        }
    }
}

/// Decodes tightly packed texels of `format` into `f32` RGBA.
pub(crate) fn decode(bytes: &[u8], format: wgpu::TextureFormat) -> Vec<[f32; 4]> {
    use wgpu::TextureFormat as T;
    match format {
        T::Rgba8Unorm => bytes
            .chunks_exact(4)
            .map(|c| std::array::from_fn(|k| f32::from(c[k]) / 255.0))
            .collect(),
        T::R8Unorm => bytes.iter().map(|&b| [f32::from(b) / 255.0, 0.0, 0.0, 1.0]).collect(),
        // The control buffer: the slot number itself.
        T::R8Uint => bytes.iter().map(|&b| [f32::from(b), 0.0, 0.0, 1.0]).collect(),
        T::Rgba16Float => bytes
            .chunks_exact(8)
            .map(|c| std::array::from_fn(|k| f16_to_f32(u16::from_le_bytes([c[2 * k], c[2 * k + 1]]))))
            .collect(),
        T::Rgba32Float => bytes
            .chunks_exact(16)
            .map(|c| std::array::from_fn(|k| f32::from_le_bytes([c[4 * k], c[4 * k + 1], c[4 * k + 2], c[4 * k + 3]])))
            .collect(),
        T::Depth32Float | T::R32Float => bytes
            .chunks_exact(4)
            .map(|c| [f32::from_le_bytes([c[0], c[1], c[2], c[3]]), 0.0, 0.0, 1.0])
            .collect(),
        other => unreachable!("no readback decoder for {other:?}"),
    }
}

/// IEEE binary16 → binary32, exact (subnormals, infinities and NaN included).
pub(crate) fn f16_to_f32(h: u16) -> f32 {
    let sign = u32::from(h >> 15) << 31;
    let exp = u32::from((h >> 10) & 0x1f);
    let man = u32::from(h & 0x3ff);
    let bits = match (exp, man) {
        (0, 0) => sign,
        (0, m) => {
            // Subnormal: value = m · 2^-24; normalise.
            let shift = m.leading_zeros() - 21; // bring the top set bit to bit 10
            let m = (m << shift) & 0x3ff;
            let e = 127 - 15 + 1 - shift;
            sign | (e << 23) | (m << 13)
        }
        (0x1f, 0) => sign | 0x7f80_0000,
        (0x1f, m) => sign | 0x7fc0_0000 | (m << 13),
        (e, m) => sign | ((e + 127 - 15) << 23) | (m << 13),
    };
    f32::from_bits(bits)
}

/// Converts tightly packed `Rgba8Unorm` bytes into an image.
pub(crate) fn rgba8_image(width: u32, height: u32, bytes: Vec<u8>) -> image::RgbaImage {
    image::RgbaImage::from_raw(width, height, bytes).expect("readback size matches the image")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_floats_decode_exactly() {
        assert_eq!(f16_to_f32(0x0000), 0.0);
        assert_eq!(f16_to_f32(0x8000).to_bits(), (-0.0f32).to_bits());
        assert_eq!(f16_to_f32(0x3c00), 1.0);
        assert_eq!(f16_to_f32(0x3800), 0.5);
        assert_eq!(f16_to_f32(0xc000), -2.0);
        assert_eq!(f16_to_f32(0x7bff), 65504.0);
        assert_eq!(f16_to_f32(0x0001), 2f32.powi(-24));
        assert_eq!(f16_to_f32(0x03ff), 1023.0 * 2f32.powi(-24));
        assert_eq!(f16_to_f32(0x0400), 2f32.powi(-14));
        assert_eq!(f16_to_f32(0x7c00), f32::INFINITY);
        assert_eq!(f16_to_f32(0xfc00), f32::NEG_INFINITY);
        assert!(f16_to_f32(0x7e00).is_nan());
        assert_eq!(f16_to_f32(0x3555), 0.333_251_95);
    }
}
