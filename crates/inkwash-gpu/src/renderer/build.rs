//! Building a [`GpuRenderer`]: the device checks, the pipelines warmed up front, the frame
//! graph and the uniform buffers.

use super::*;
use crate::passes::Depth;

impl GpuRenderer {
    pub(super) fn build(
        ctx: &GpuContext,
        opts: RenderOptions,
        shader_dir: Option<std::path::PathBuf>,
    ) -> Result<Self, GpuError> {
        let fmt = opts.intermediate_format;
        let unsupported = |what: String| GpuError::Unsupported {
            adapter: ctx.adapter_report().name.clone(),
            what,
        };
        if !ctx.supports_format(fmt) {
            return Err(unsupported(format!(
                "{} render targets (try --intermediate-format rgba16float)",
                fmt.name()
            )));
        }
        let gbuffer_fits = gbuffer_supported(ctx, fmt, 0);
        let gbuffer_object_fits = gbuffer_fits && gbuffer_supported(ctx, fmt, 16);
        let gbuffer = opts.collect_passes && opts.collect_gbuffer && gbuffer_fits;
        let fused_compute = opts.fused_kernel == FusedKernel::Compute && compute_supported(ctx, fmt);
        let fused_split =
            opts.fused_kernel == FusedKernel::Split || (opts.fused_kernel == FusedKernel::Compute && !fused_compute);
        let split_format = if ctx.supports_format(IntermediateFormat::Rgba32Float) {
            IntermediateFormat::Rgba32Float
        } else {
            fmt
        };
        // Where the device cannot render to 32-bit floats (GL): the scratch images between a
        // pass's draws in half floats, and the depth copy split over two half floats.
        // (The most precise renderable format: rgba8unorm only where `fmt` is rgba8unorm too.)
        let scratch_format = IntermediateFormat::best_supported(ctx).unwrap_or(fmt).wgpu();
        let depth_copy = if opts.split_depth {
            passes::copy::DepthCopy::SplitF16
        } else {
            passes::copy::DepthCopy::for_device(ctx.renders_to(wgpu::TextureFormat::R32Float))
        };
        let ubo = |label: &str, size: usize| {
            ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: &vec![0u8; size],
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            })
        };
        let mut r = GpuRenderer {
            ctx: ctx.clone(),
            opts,
            pipes: Pipelines::new(ctx, shader_dir),
            graph: FrameGraph::new(fmt.wgpu(), fused_compute, scratch_format, depth_copy),
            rec: Recorder::new(ctx, ctx.has_timestamps()),
            textures: TextureCache::default(),
            mesh: None,
            mesh_memos: Default::default(),
            texture_memos: Vec::new(),
            input_memo: FingerprintMemo::default(),
            covered: None,
            geo_ubo: ubo("geometry uniforms", std::mem::size_of::<geometry::GeometryUniforms>()),
            post_ubo: ubo("post uniforms", passes::POST_UNIFORMS_SIZE as usize),
            object_ubo: ubo("object uniforms", std::mem::size_of::<pigment::ObjectUniforms>()),
            region_ubo: ubo("region uniforms", std::mem::size_of::<passes::RegionUniforms>()),
            material_ubos: Vec::new(),
            fused_compute,
            fused_split: fused_split.then_some(split_format),
            timings: TimingAccumulator::default(),
            mesh_uploads: 0,
            scratch: [None, None],
            host: RendererPhases::default(),
            gbuffer,
            gbuffer_fits,
            gbuffer_object_fits,
            custom: Vec::new(),
        };
        r.pipes.set_edge_four(opts.edge_neighbours == EdgeNeighbours::Four);
        r.warm_pipelines()?;
        Ok(r)
    }

    /// Creates the pipelines the options use, so shader errors surface here and the first
    /// frame is not slowed by compilation.
    fn warm_pipelines(&mut self) -> Result<(), GpuError> {
        let f = self.opts.intermediate_format.wgpu();
        let g = geometry::GBUFFER_FORMAT;
        let geo_targets: &[wgpu::TextureFormat] = if self.gbuffer { &[f, g, g] } else { &[f] };
        let geo_entry = if self.gbuffer { "fs_main" } else { "fs_color" };
        self.pipes
            .pipeline(&geometry::LAYOUT, geo_entry, geo_targets, Depth::Less, true, None)?;
        // The default texture scale (1) first; other scales compile on first use.
        self.pipes.set_texture_scale(1.0);
        // The fused variants run paper lighting alone for the blank paper.
        let paper = passes::post::layout(&inkwash_math::registry::PAPER);
        let post: Vec<&passes::PassLayout> = match self.opts.variant {
            Variant::Multipass => passes::post::POST_LAYOUTS.iter().collect(),
            Variant::Fused if self.fused_compute => vec![paper],
            Variant::Fused => vec![&fused::LAYOUT, paper],
        };
        for l in post {
            // `fs_main`, or for a pass of several draws its steps' entries: each but the
            // last into the scratch images, the last into the intermediate.
            let steps = inkwash_math::registry::pass(l.name).map_or(&[][..], |p| p.steps);
            if steps.is_empty() {
                self.pipes.pipeline(l, "fs_main", &[f], Depth::Off, false, None)?;
            }
            for (i, entry) in steps.iter().enumerate() {
                let target = if i + 1 == steps.len() {
                    f
                } else {
                    self.graph.scratch_format()
                };
                self.pipes.pipeline(l, entry, &[target], Depth::Off, false, None)?;
            }
        }
        if let (Variant::Fused, Some(sf)) = (self.opts.variant, self.fused_split) {
            let targets = [sf.wgpu(), wgpu::TextureFormat::Rgba8Unorm];
            self.pipes.pipeline(
                fused::split_wobble_layout(),
                "fs_with_intensity",
                &targets,
                Depth::Off,
                false,
                None,
            )?;
            let direct = self.direct_output();
            let target = if direct { wgpu::TextureFormat::Rgba8Unorm } else { f };
            let overrides = passes::Overrides {
                direct_output: direct,
                ..self.pipes.overrides_now()
            };
            self.pipes.pipeline(
                &fused::LAYOUT,
                "fs_after_wobble",
                &[target],
                Depth::Off,
                false,
                Some(overrides),
            )?;
        }
        if self.opts.variant == Variant::Fused && self.fused_compute {
            self.pipes.compute_pipeline(&fused::COMPUTE_LAYOUT, f)?;
        }
        self.pipes.pipeline(
            &copy::LAYOUT,
            "fs_output",
            &[wgpu::TextureFormat::Rgba8Unorm],
            Depth::Off,
            false,
            None,
        )?;
        Ok(())
    }
}
