//! The wobble pass: the colour image resampled at `uv + paper(uv)·D`.
//!
//! Shader: `shaders/wobble.wgsl` (math in `wobble.lib.wgsl`: `wobble_offset`, `wobble_pixel`).
//! CPU mirror: `inkwash_math::wobble::wobble_pixel`. Identity (skipped) when `D = 0`.

use super::{post_pass, texture, PassLayout, Pipelines, Res, Target, POST_UNIFORMS};
use crate::error::GpuError;

/// Bindings: `params`, `input` (the colour image), `paper_tex` (the grain, Rgba8Unorm).
pub const LAYOUT: PassLayout = PassLayout {
    name: "wobble",
    file: "wobble.wgsl",
    vertex_entry: "vs_fullscreen",
    fragment_entries: &["fs_main", "fs_with_intensity"],
    bindings: &[POST_UNIFORMS, texture(1, "input"), texture(2, "paper_tex")],
};

/// Records the pass: `input` wobbled by `paper` into `target`.
pub(crate) fn encode(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    params: &wgpu::Buffer,
    input: &wgpu::TextureView,
    paper: &wgpu::TextureView,
    target: Target<'_>,
) -> Result<(), GpuError> {
    encode_entry(encoder, pipes, "fs_main", params, input, paper, target)
}

/// Records entry `fs_main` (the wobble pass) into `target`.
fn encode_entry(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    entry: &'static str,
    params: &wgpu::Buffer,
    input: &wgpu::TextureView,
    paper: &wgpu::TextureView,
    target: Target<'_>,
) -> Result<(), GpuError> {
    post_pass(
        encoder,
        pipes,
        &LAYOUT,
        entry,
        &[Res::Buffer(params), Res::View(input), Res::View(paper)],
        target,
    )
}

/// Records entry `fs_with_intensity`, the split fused kernel's first pass: the wobbled colour
/// into `color` (rgba32float) and its intensity, an f32 carried by an Rgba8Unorm texel, into
/// `intensity`; both cleared to white outside `scissor` unless `load` is `Load` (white's
/// intensity is 1).
#[allow(clippy::too_many_arguments)]
pub(crate) fn encode_with_intensity(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    params: &wgpu::Buffer,
    input: &wgpu::TextureView,
    paper: &wgpu::TextureView,
    color: (&wgpu::TextureView, wgpu::TextureFormat),
    intensity: &wgpu::TextureView,
    full: bool,
    scissor: Option<super::Rect>,
    timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> Result<(), GpuError> {
    let pipeline = pipes.pipeline(
        &LAYOUT,
        "fs_with_intensity",
        &[color.1, wgpu::TextureFormat::Rgba8Unorm],
        false,
        false,
    )?;
    let bgl = pipes.bind_group_layout(&LAYOUT);
    let bg = super::bind_group(
        &pipes.ctx.device,
        &bgl,
        &LAYOUT,
        &[Res::Buffer(params), Res::View(input), Res::View(paper)],
    );
    // White and its intensity 1.0 (bytes 00 00 80 3f, as encode_f32_unorm8 writes them).
    let one = 1.0f32.to_bits().to_le_bytes().map(|b| (f64::from(b) + 0.25) / 255.0);
    let clear = |c: wgpu::Color| {
        if full {
            wgpu::LoadOp::Load
        } else {
            wgpu::LoadOp::Clear(c)
        }
    };
    let attachments = [
        Some(wgpu::RenderPassColorAttachment {
            view: color.0,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: clear(super::WHITE),
                store: wgpu::StoreOp::Store,
            },
        }),
        Some(wgpu::RenderPassColorAttachment {
            view: intensity,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: clear(wgpu::Color {
                    r: one[0],
                    g: one[1],
                    b: one[2],
                    a: one[3],
                }),
                store: wgpu::StoreOp::Store,
            },
        }),
    ];
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("fused wobble"),
        color_attachments: &attachments,
        depth_stencil_attachment: None,
        timestamp_writes: timestamps,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    if let Some([x0, y0, x1, y1]) = scissor {
        if x1 > x0 && y1 > y0 {
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &bg, &[]);
            pass.set_scissor_rect(x0, y0, x1 - x0, y1 - y0);
            pass.draw(0..3, 0..1);
        }
    }
    Ok(())
}
