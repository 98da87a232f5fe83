//! Recording passes: bind groups, full-screen render passes and compute passes into a
//! target (the post passes' one encoder is [`super::post::encode`]).

use super::*;

/// A binding's resource for [`bind_group`].
pub(crate) enum Res<'a> {
    Buffer(&'a wgpu::Buffer),
    View(&'a wgpu::TextureView),
}

/// The bind group entries of `bindings` holding `resources`, pairwise.
fn entries<'a>(bindings: &[BindingLayout], resources: &'a [Res<'a>]) -> Vec<wgpu::BindGroupEntry<'a>> {
    bindings
        .iter()
        .zip(resources)
        .map(|(b, r)| wgpu::BindGroupEntry {
            binding: b.binding,
            resource: match r {
                Res::Buffer(buf) => buf.as_entire_binding(),
                Res::View(v) => wgpu::BindingResource::TextureView(v),
            },
        })
        .collect()
}

/// Creates group 0 of `layout` from resources in binding order.
pub(crate) fn bind_group(
    device: &wgpu::Device,
    bgl: &wgpu::BindGroupLayout,
    layout: &PassLayout,
    resources: &[Res<'_>],
) -> wgpu::BindGroup {
    debug_assert_eq!(resources.len(), layout.bindings.len(), "{}", layout.name);
    let entries = entries(layout.bindings, resources);
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(layout.name),
        layout: bgl,
        entries: &entries,
    })
}

/// Creates group 0 of compute `layout` from its bindings' resources, then its storage
/// textures', each in binding order.
pub(crate) fn compute_bind_group(
    device: &wgpu::Device,
    bgl: &wgpu::BindGroupLayout,
    layout: &ComputeLayout,
    resources: &[Res<'_>],
    storage: &[&wgpu::TextureView],
) -> wgpu::BindGroup {
    debug_assert_eq!(resources.len(), layout.bindings.len(), "{}", layout.name);
    debug_assert_eq!(storage.len(), layout.storage_textures.len(), "{}", layout.name);
    let mut entries = entries(layout.bindings, resources);
    entries.extend(
        layout
            .storage_textures
            .iter()
            .zip(storage)
            .map(|(&(binding, _), v)| wgpu::BindGroupEntry {
                binding,
                resource: wgpu::BindingResource::TextureView(v),
            }),
    );
    entries.sort_by_key(|e| e.binding);
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(layout.name),
        layout: bgl,
        entries: &entries,
    })
}

/// Where a compute pass writes: the storage view, the rectangle to shade, the uniform
/// buffer holding that rectangle ([`RegionUniforms`], written by the caller before the
/// submission), and the optional timestamp writes.
pub(crate) struct ComputeTarget<'a> {
    pub view: &'a wgpu::TextureView,
    pub format: wgpu::TextureFormat,
    pub rect: Rect,
    pub region_ubo: &'a wgpu::Buffer,
    pub timestamps: Option<wgpu::ComputePassTimestampWrites<'a>>,
}

/// Records one compute pass of `layout` over `target.rect` (nothing for an empty one), with
/// `resources` (the bindings before the region uniform, in order) and the storage target.
pub(crate) fn compute_pass(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    layout: &ComputeLayout,
    resources: &[Res<'_>],
    target: ComputeTarget<'_>,
) -> Result<(), GpuError> {
    let pipeline = pipes.compute_pipeline(layout, target.format)?;
    let bgl = pipes.compute_bind_group_layout(layout, target.format);
    let mut res: Vec<Res<'_>> = resources
        .iter()
        .map(|r| match r {
            Res::Buffer(b) => Res::Buffer(b),
            Res::View(v) => Res::View(v),
        })
        .collect();
    res.push(Res::Buffer(target.region_ubo));
    let bg = compute_bind_group(&pipes.ctx.device, &bgl, layout, &res, &[target.view]);
    let [x0, y0, x1, y1] = target.rect;
    let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
        label: Some(layout.name),
        timestamp_writes: target.timestamps,
    });
    if x1 > x0 && y1 > y0 {
        let (wx, wy) = layout.workgroup_size;
        let (bx, by) = layout.block;
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bg, &[]);
        pass.dispatch_workgroups((x1 - x0).div_ceil(wx * bx), (y1 - y0).div_ceil(wy * by), 1);
    }
    Ok(())
}

/// Records one full-screen-triangle pass of `pipeline` into `target`: the target is first
/// loaded or cleared per `load`, then the triangle is drawn inside each rectangle of
/// `scissor` (nothing is drawn for none, an empty region).
#[allow(clippy::too_many_arguments)]
pub(crate) fn encode_fullscreen(
    encoder: &mut wgpu::CommandEncoder,
    label: &str,
    pipeline: &wgpu::RenderPipeline,
    bind_group: &wgpu::BindGroup,
    target: &wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
    scissor: &[Rect],
    timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
) {
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: target,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load,
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: None,
        timestamp_writes: timestamps,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    draw_in(&mut pass, pipeline, bind_group, scissor);
}

/// Draws the full-screen triangle of `pipeline` with `bind_group` inside each rectangle of
/// `scissor` (the painted region's spans; nothing for none, and an empty rectangle is
/// passed over).
pub(crate) fn draw_in(
    pass: &mut wgpu::RenderPass<'_>,
    pipeline: &wgpu::RenderPipeline,
    bind_group: &wgpu::BindGroup,
    scissor: &[Rect],
) {
    let mut bound = false;
    for &[x0, y0, x1, y1] in scissor {
        if x1 > x0 && y1 > y0 {
            if !bound {
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, bind_group, &[]);
                bound = true;
            }
            pass.set_scissor_rect(x0, y0, x1 - x0, y1 - y0);
            pass.draw(0..3, 0..1);
        }
    }
}

/// Records a render pass that only clears `view` to `color`.
pub(crate) fn clear(encoder: &mut wgpu::CommandEncoder, view: &wgpu::TextureView, color: wgpu::Color) {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("clear"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(color),
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: None,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
}

/// Pure white, the blank paper the intermediates are cleared to.
pub(crate) const WHITE: wgpu::Color = wgpu::Color {
    r: 1.0,
    g: 1.0,
    b: 1.0,
    a: 1.0,
};

/// Where a pass writes: the view, its format, how it starts (load or clear), the scissor
/// (the painted region's rectangles; none draws nothing) and the optional timestamp writes.
pub(crate) struct Target<'a> {
    pub view: &'a wgpu::TextureView,
    pub format: wgpu::TextureFormat,
    pub load: wgpu::LoadOp<wgpu::Color>,
    pub scissor: &'a [Rect],
    pub timestamps: Option<wgpu::RenderPassTimestampWrites<'a>>,
}

impl<'a> Target<'a> {
    /// The whole of `image` as the target, loaded with `load`, drawn inside `scissor`.
    pub fn of(
        image: &'a crate::resources::GpuImage,
        load: wgpu::LoadOp<wgpu::Color>,
        scissor: &'a [Rect],
        timestamps: Option<wgpu::RenderPassTimestampWrites<'a>>,
    ) -> Self {
        Target {
            view: &image.view,
            format: image.format,
            load,
            scissor,
            timestamps,
        }
    }
}

/// Records a full-screen post pass of `layout` (entry `fragment`) with `resources` bound in
/// binding order, under `overrides` (`None`: the frame's).
pub(crate) fn post_pass(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    layout: &PassLayout,
    fragment: &'static str,
    resources: &[Res<'_>],
    target: Target<'_>,
    overrides: Option<Overrides>,
) -> Result<(), GpuError> {
    let pipeline = pipes.pipeline(layout, fragment, &[target.format], Depth::Off, false, overrides)?;
    let bgl = pipes.bind_group_layout(layout);
    let bg = bind_group(&pipes.ctx.device, &bgl, layout, resources);
    encode_fullscreen(
        encoder,
        layout.name,
        &pipeline,
        &bg,
        target.view,
        target.load,
        target.scissor,
        target.timestamps,
    );
    Ok(())
}
