//! The whole-window capture of `--screenshot-window`: the UI rendered once more offscreen
//! and read back.
//!
//! The readback is `inkwash_gpu::readback::read_rgba8_texture`, the GPU crate's one
//! readback (it swaps the BGRA of a swapchain format); the painting itself comes back through
//! the GPU renderer's frame (`GpuFrame::output`).

use anyhow::Result;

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
        let tex = self.ctx.texture_2d(
            "window capture",
            (w, h),
            format,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let view = tex.create_view(&wgpu::TextureViewDescriptor::default());
        self.paint_egui(&view, jobs, screen);
        Ok(inkwash_gpu::readback::read_rgba8_texture(
            &self.ctx.device,
            &self.ctx.queue,
            &tex,
        )?)
    }
}
