//! GPU images, content fingerprints, and the caches of uploaded effect textures and
//! generated procedural textures.

use crate::error::GpuError;
use inkwash_math::image::Image;
use inkwash_math::texture::{ProceduralTextures, TextureKind};
use std::collections::VecDeque;
use std::sync::Arc;

/// A 2D texture with its default view.
#[derive(Clone, Debug)]
pub(crate) struct GpuImage {
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
    pub width: u32,
    pub height: u32,
    pub format: wgpu::TextureFormat,
    /// What the image is known to hold outside the painted region: `Some(k)` when it was
    /// last cleared to the colour that `k` names, or had the blank paper that `k` names copied
    /// in, for the spans `k` names, and nothing has written it whole since (the frame graph's
    /// `outside_load` and `output_load` set and read it); `None` when unknown. Shared by the
    /// image's clones. [`GpuImage::write`] and [`GpuImage::copy_from`] forget it.
    outside: Arc<std::sync::Mutex<Option<u64>>>,
}

/// Usages of render targets: drawn to, read by later passes, read back, copied into.
pub(crate) const TARGET_USAGE: wgpu::TextureUsages = wgpu::TextureUsages::RENDER_ATTACHMENT
    .union(wgpu::TextureUsages::TEXTURE_BINDING)
    .union(wgpu::TextureUsages::COPY_SRC)
    .union(wgpu::TextureUsages::COPY_DST);

/// Usages of render targets that compute passes also write (where the device has compute
/// shaders and storage textures of the format).
pub(crate) const STORAGE_TARGET_USAGE: wgpu::TextureUsages = TARGET_USAGE.union(wgpu::TextureUsages::STORAGE_BINDING);

/// Usages of uploaded inputs.
pub(crate) const INPUT_USAGE: wgpu::TextureUsages = wgpu::TextureUsages::TEXTURE_BINDING
    .union(wgpu::TextureUsages::COPY_SRC)
    .union(wgpu::TextureUsages::COPY_DST);

impl GpuImage {
    pub fn new(
        device: &wgpu::Device,
        label: &str,
        width: u32,
        height: u32,
        format: wgpu::TextureFormat,
        usage: wgpu::TextureUsages,
    ) -> Self {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        GpuImage {
            texture,
            view,
            width,
            height,
            format,
            outside: Arc::default(),
        }
    }

    /// A render target of the given size and format.
    pub fn target(device: &wgpu::Device, label: &str, width: u32, height: u32, format: wgpu::TextureFormat) -> Self {
        Self::new(device, label, width, height, format, TARGET_USAGE)
    }

    /// Writes tightly packed texel bytes (`bytes_per_texel` each) into the whole image.
    pub fn write(&self, queue: &wgpu::Queue, bytes: &[u8], bytes_per_texel: u32) {
        self.forget_outside();
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &self.texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            bytes,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(self.width * bytes_per_texel),
                rows_per_image: Some(self.height),
            },
            self.size(),
        );
    }

    pub fn size(&self) -> wgpu::Extent3d {
        wgpu::Extent3d {
            width: self.width,
            height: self.height,
            depth_or_array_layers: 1,
        }
    }

    /// Records a whole-image copy from `src` (same size and format) into `self`.
    pub fn copy_from(&self, encoder: &mut wgpu::CommandEncoder, src: &GpuImage) {
        self.forget_outside();
        encoder.copy_texture_to_texture(src.texture.as_image_copy(), self.texture.as_image_copy(), self.size());
    }

    /// The image's [`GpuImage::outside`] memo, poisoning ignored (it holds a plain value).
    fn outside_memo(&self) -> std::sync::MutexGuard<'_, Option<u64>> {
        self.outside.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// Whether the image holds what `key` names outside the painted region
    /// ([`GpuImage::outside`]).
    pub fn holds_outside(&self, key: u64) -> bool {
        *self.outside_memo() == Some(key)
    }

    /// Records that the image now holds what `key` names outside the painted region.
    pub fn set_outside(&self, key: u64) {
        *self.outside_memo() = Some(key);
    }

    /// Forgets what the image holds outside the painted region ([`GpuImage::outside`]): for
    /// every write that may reach outside it.
    pub fn forget_outside(&self) {
        *self.outside_memo() = None;
    }

    /// Writes an RGB float image into this `Rgba32Float` image of the same size.
    pub fn write_rgb32(&self, queue: &wgpu::Queue, img: &Image<[f32; 3]>) {
        let texels: Vec<[f32; 4]> = img.data.iter().map(|c| [c[0], c[1], c[2], 1.0]).collect();
        self.write(queue, bytemuck::cast_slice(&texels), 16);
    }
}

/// A 64-bit content hash (FxHash-style over 8-byte words; not cryptographic). Used to tell
/// whether a mesh, texture or input image changed since the last frame.
pub(crate) fn fingerprint(bytes: &[u8]) -> u64 {
    const K: u64 = 0x517c_c1b7_2722_0a95;
    let mut h = (bytes.len() as u64).wrapping_mul(K);
    let mut chunks = bytes.chunks_exact(8);
    for c in &mut chunks {
        let w = u64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]);
        h = (h.rotate_left(5) ^ w).wrapping_mul(K);
    }
    for &b in chunks.remainder() {
        h = (h.rotate_left(5) ^ u64::from(b)).wrapping_mul(K);
    }
    h
}

/// A cheap identity of a byte slice: its address and length, plus a hash of 1024 evenly
/// spaced 8-byte words. Two calls with the same `QuickKey` are taken to see the same data
/// (a slice re-filled in place at the same address with differences only between the
/// sampled words would be missed; [`crate::GpuRenderer::invalidate`] exists for that).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct QuickKey {
    ptr: usize,
    len: usize,
    sample: u64,
}

impl QuickKey {
    pub fn of(bytes: &[u8]) -> Self {
        const SAMPLES: usize = 1024;
        let words = bytes.len() / 8;
        let mut sampled = Vec::with_capacity(SAMPLES * 8 + 8);
        if words > 0 {
            let step = (words / SAMPLES).max(1);
            for w in (0..words).step_by(step).take(SAMPLES) {
                sampled.extend_from_slice(&bytes[w * 8..w * 8 + 8]);
            }
        }
        sampled.extend_from_slice(&bytes[words * 8..]);
        QuickKey {
            ptr: bytes.as_ptr() as usize,
            len: bytes.len(),
            sample: fingerprint(&sampled),
        }
    }
}

/// Remembers the full fingerprint of the last data seen with a given [`QuickKey`], so
/// repeated calls with the same slices skip hashing everything.
#[derive(Default, Debug)]
pub(crate) struct FingerprintMemo {
    last: Option<(QuickKey, u64)>,
}

impl FingerprintMemo {
    pub fn get(&mut self, bytes: &[u8]) -> u64 {
        let q = QuickKey::of(bytes);
        if let Some((k, h)) = self.last {
            if k == q {
                return h;
            }
        }
        let h = fingerprint(bytes);
        self.last = Some((q, h));
        h
    }

    pub fn clear(&mut self) {
        self.last = None;
    }
}

/// The three effect textures on the GPU, with their content ids.
#[derive(Clone, Debug)]
pub(crate) struct GpuTextures {
    pub paper: GpuImage,
    pub turbulence: GpuImage,
    pub normals: GpuImage,
    /// Content ids (kind, size, bytes) of paper, turbulence, normals.
    pub ids: [u64; 3],
}

/// Uploaded effect textures, cached by (kind, size, content): a seed's procedural tile, or a
/// user's PNGs, is uploaded once and reused. Keeps the last 4 of each kind.
#[derive(Default)]
pub(crate) struct TextureCache {
    entries: VecDeque<(TextureKind, u64, GpuImage)>,
    memos: [FingerprintMemo; 3],
    /// Uploads done so far (for tests).
    pub uploads: u64,
}

const KEEP_PER_KIND: usize = 4;

impl TextureCache {
    /// The GPU textures of `t`, uploading those not cached: all three `Rgba8Unorm`, the normal
    /// map byte for byte, each grey byte `v` as `(v, v, v, 255)`.
    pub fn get(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        t: &ProceduralTextures,
        max_dim: u32,
    ) -> Result<GpuTextures, GpuError> {
        let mut imgs = Vec::with_capacity(3);
        let mut ids = [0u64; 3];
        for (k, kind) in TextureKind::ALL.into_iter().enumerate() {
            let (w, h) = match kind {
                TextureKind::PaperGrain => (t.paper.width, t.paper.height),
                TextureKind::Turbulence => (t.turbulence.width, t.turbulence.height),
                TextureKind::PaperNormals => (t.normals.width, t.normals.height),
            };
            if w == 0 || h == 0 {
                return Err(GpuError::InvalidInput(format!(
                    "the {} texture is empty ({w}×{h})",
                    kind.name()
                )));
            }
            if w > max_dim || h > max_dim {
                return Err(GpuError::TooLarge {
                    width: w,
                    height: h,
                    max: max_dim,
                });
            }
            let bytes = t.bytes(kind);
            let bpt = if kind == TextureKind::PaperNormals { 4 } else { 1 };
            if bytes.len() != (w as usize) * (h as usize) * bpt {
                return Err(GpuError::InvalidInput(format!(
                    "the {} texture has {} bytes, expected {w}×{h}×{bpt}",
                    kind.name(),
                    bytes.len()
                )));
            }
            let id = fingerprint(
                &[
                    self.memos[k].get(bytes).to_le_bytes(),
                    (u64::from(w) << 32 | u64::from(h)).to_le_bytes(),
                    (k as u64).to_le_bytes(),
                ]
                .concat(),
            );
            ids[k] = id;
            let found = self
                .entries
                .iter()
                .find(|(kk, i, _)| *kk == kind && *i == id)
                .map(|e| e.2.clone());
            let img = match found {
                Some(img) => img,
                None => {
                    // Every effect texture is Rgba8Unorm: the grey layers carry their byte in
                    // r, g and b (alpha 255). The texels read are the same `byte / 255`, and
                    // Rgba8Unorm is the format CPU rasterisers (lavapipe) load fastest — an
                    // R8Unorm load costs about twice as much there.
                    let format = wgpu::TextureFormat::Rgba8Unorm;
                    let img = GpuImage::new(device, kind.name(), w, h, format, INPUT_USAGE);
                    if bpt == 4 {
                        img.write(queue, bytes, 4);
                    } else {
                        let rgba: Vec<u8> = bytes.iter().flat_map(|&b| [b, b, b, 255]).collect();
                        img.write(queue, &rgba, 4);
                    }
                    self.uploads += 1;
                    if self.entries.iter().filter(|(kk, _, _)| *kk == kind).count() >= KEEP_PER_KIND {
                        if let Some(pos) = self.entries.iter().position(|(kk, _, _)| *kk == kind) {
                            self.entries.remove(pos);
                        }
                    }
                    self.entries.push_back((kind, id, img.clone()));
                    img
                }
            };
            imgs.push(img);
        }
        let normals = imgs.pop().expect("3 textures");
        let turbulence = imgs.pop().expect("3 textures");
        let paper = imgs.pop().expect("3 textures");
        Ok(GpuTextures {
            paper,
            turbulence,
            normals,
            ids,
        })
    }

    pub fn clear_memos(&mut self) {
        for m in &mut self.memos {
            m.clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fingerprint_sees_every_byte() {
        let a = vec![7u8; 4099];
        let mut b = a.clone();
        b[4098] = 8;
        assert_ne!(fingerprint(&a), fingerprint(&b));
        b[4098] = 7;
        b[3] = 0;
        assert_ne!(fingerprint(&a), fingerprint(&b));
        assert_ne!(fingerprint(&a[..8]), fingerprint(&a[..9]));
    }

    #[test]
    fn memo_reuses_and_detects_new_data() {
        let mut m = FingerprintMemo::default();
        let a = vec![1u8; 1 << 16];
        let h = m.get(&a);
        assert_eq!(m.get(&a), h);
        let b: Vec<u8> = (0..1 << 16).map(|i| i as u8).collect();
        assert_ne!(m.get(&b), h);
    }
}
