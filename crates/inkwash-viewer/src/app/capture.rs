//! The whole-window capture of `--screenshot-window`: the UI rendered once more offscreen
//! and read back.
//!
//! This is the viewer's one readback of its own: `inkwash_gpu::readback` cannot serve it yet
//! (its copy and map functions are crate-private and take the crate's own image type, and
//! it decodes no BGRA surface format). The painting itself comes back through the GPU
//! renderer's readback (`GpuFrame::output`).

use std::sync::mpsc;

use anyhow::{anyhow, Result};

use super::Running;

impl Running {
    /// Renders the UI once more into an offscreen texture of the surface's format and reads
    /// it back: the whole window, panel and painting.
    pub(super) fn capture_window(
        &mut self,
        jobs: &[egui::ClippedPrimitive],
        screen: &egui_wgpu::ScreenDescriptor,
    ) -> Result<image::RgbaImage> {
        let (w, h) = (self.config.width, self.config.height);
        let format = self.config.format;
        let tex = self.ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("window capture"),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = tex.create_view(&wgpu::TextureViewDescriptor::default());
        self.paint_egui(&view, jobs, screen);
        let bpp = 4u32;
        let padded = (w * bpp).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let buf = self.ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("window capture readback"),
            size: u64::from(padded) * u64::from(h),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("capture") });
        enc.copy_texture_to_buffer(
            tex.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buf,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        self.ctx.queue.submit([enc.finish()]);
        let slice = buf.slice(..);
        let (tx, rx) = mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.ctx.wait_idle()?;
        rx.recv()
            .map_err(|_| anyhow!("the window capture was not mapped"))?
            .map_err(|e| anyhow!("cannot read the window capture back: {e}"))?;
        let data = slice
            .get_mapped_range()
            .map_err(|e| anyhow!("cannot read the window capture back: {e}"))?;
        let bgra = matches!(
            format,
            wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
        );
        let mut img = image::RgbaImage::new(w, h);
        for (y, row) in data.chunks(padded as usize).take(h as usize).enumerate() {
            for x in 0..w as usize {
                let p = &row[x * 4..x * 4 + 4];
                let px = if bgra {
                    [p[2], p[1], p[0], 255]
                } else {
                    [p[0], p[1], p[2], 255]
                };
                img.put_pixel(x as u32, y as u32, image::Rgba(px));
            }
        }
        drop(data);
        buf.unmap();
        Ok(img)
    }
}
