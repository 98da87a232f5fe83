//! Recording a frame: [`GpuRenderer::frame`], the shared body of `render` and `stylize`
//! (the graph's steps, the readbacks, the timings), and [`GpuRenderer::builder`], the
//! [`FrameBuilder`] every frame and every restricted step ([`super::single`]) records with.

use super::*;

/// How a frame is recorded ([`GpuRenderer::builder`]).
pub(super) struct FrameSettings {
    /// The pigment runs in object space, with this fingerprint of its frame uniform.
    pub(super) object: Option<u64>,
    /// The painted region: the tiles the post passes draw in (none: nothing is painted).
    pub(super) painted: TileMask,
    /// Identity passes are skipped.
    pub(super) skip_identity: bool,
    /// Cached outputs are reused.
    pub(super) reuse: bool,
    /// Every intermediate is valid over the whole image (for reading them back).
    pub(super) whole_intermediates: bool,
}

/// What a frame is recorded from ([`GpuRenderer::frame`]).
pub(super) struct FrameIn<'a> {
    /// Width and height.
    pub(super) size: (u32, u32),
    pub(super) params: &'a Params,
    /// The directed materials' parameters, by slot (`render_with_materials`).
    pub(super) materials: &'a [Params],
    pub(super) textures: &'a ProceduralTextures,
    /// The tiles the geometry can cover ([`inkwash_math::raster::covered_tiles`]; every
    /// tile for `stylize`).
    pub(super) covered: Arc<TileMask>,
    /// The pigment runs in object space, with this fingerprint of its frame uniform.
    pub(super) object: Option<u64>,
}

impl GpuRenderer {
    /// The shared body of `render` and `stylize`: `first` produces the colour image the post
    /// chain starts from. `object`: the pigment runs in object space (the geometry writes the
    /// object positions), with this fingerprint of the frame uniform.
    ///
    /// In object space [`Variant::Fused`] falls back to the multipass chain for the frame
    /// (the fused shaders have no object-space pigment); the output is the multipass one. So
    /// it does when a directed material overrides what a pass of the kernel reads.
    pub(super) fn frame(
        &mut self,
        input: FrameIn<'_>,
        first: impl FnOnce(&mut FrameBuilder<'_>) -> Result<Handle, GpuError>,
    ) -> Result<GpuFrame, GpuError> {
        let FrameIn {
            size: (w, h),
            params,
            materials,
            textures,
            covered,
            object,
        } = input;
        let wall = Instant::now();
        let (host_before, pipelines_before) = (self.host, self.pipes.created_ms());
        let max = self.ctx.max_texture_dimension();
        let tex = self.textures.get(&self.ctx.device, &self.ctx.queue, textures, max)?;
        self.host.upload_ms += wall.elapsed().as_secs_f64() * 1e3;
        self.graph.ensure_size(w, h);
        let post = PostParams::<f32>::new(params);
        let enabled = if self.opts.skip_identity {
            passes::enabled_bits(&post)
        } else {
            inkwash_math::registry::all_enabled_bits()
        };
        self.write_post_uniforms(&post, enabled);
        let material_posts = self.write_material_uniforms(materials);
        // The region holds what every slot's parameters paint (each run is exact inside it).
        let posts = || std::iter::once(&post).chain(&material_posts);
        let spread = posts().map(inkwash_math::registry::spread_px).max().unwrap_or(0);
        let wobble = posts().map(|p| p.wobble.abs()).fold(0.0, f32::max);
        let painted = if self.opts.painted_region && self.custom.is_empty() {
            painted_tiles(&covered, spread, wobble)
        } else {
            TileMask::full(w, h, inkwash_math::raster::TILE)
        };
        self.pipes.set_texture_scale(post.texture_scale);

        let kernel_overridden = materials.iter().any(|m| {
            inkwash_math::registry::fused_passes().any(|p| inkwash_math::registry::reads_differ(p, params, m))
        });
        let variant = if object.is_some() || kernel_overridden {
            Variant::Multipass
        } else {
            self.opts.variant
        };
        let direct = self.direct_output() && variant == Variant::Fused && self.custom.is_empty();
        let scope = self.ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let oom = self.ctx.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        self.rec.begin();
        let collect = self.opts.collect_passes;
        let custom = std::mem::take(&mut self.custom);
        let settings = FrameSettings {
            object,
            painted,
            skip_identity: self.opts.skip_identity,
            reuse: self.opts.reuse_outputs,
            whole_intermediates: collect,
        };
        let directed: Vec<(Params, PostParams<f32>)> = materials.iter().copied().zip(material_posts).collect();
        let mut fb = self.builder(&tex, post, params, settings, directed);
        let built = (|| {
            let start = first(&mut fb)?;
            let mut named: Vec<(&'static str, Handle)> =
                vec![(if fb.is_input(start) { "input" } else { "geometry" }, start)];
            let (mut last, paper_ran) = match variant {
                Variant::Multipass => {
                    let p = fb.multipass(start)?;
                    named.extend(p.outputs.iter().copied());
                    (p.last(), p.paper_ran)
                }
                Variant::Fused => {
                    // The passes outside the kernel run as their own steps around it.
                    let (before, after) = inkwash_math::registry::around_fused();
                    let mut outs = vec![(inkwash_math::registry::GEOMETRY.name, start)];
                    let mut lit = fb.steps(&mut outs, &before)?;
                    named.extend(outs[1..].iter().copied());
                    let s = outs.last().expect("the start").1;
                    if direct && fb.all_skipped(&after) {
                        if let Some(out) = fb.fused_to_output(s)? {
                            return Ok::<_, GpuError>((named, out));
                        }
                        (s, lit)
                    } else {
                        let f = fb.fused(s)?;
                        named.push(("fused", f));
                        lit |= f != s && (enabled & passes::ENABLE_PAPER) != 0;
                        outs.extend(inkwash_math::registry::fused_passes().map(|p| (p.name, f)));
                        let n = outs.len();
                        lit |= fb.steps(&mut outs, &after)?;
                        named.extend(outs[n..].iter().copied());
                        (outs.last().expect("the fused output").1, lit)
                    }
                }
            };
            for (i, pass) in custom.iter().enumerate() {
                last = fb.custom(last, pass, i)?;
                named.push(("custom", last));
            }
            let out = fb.output(last, paper_ran)?;
            Ok::<_, GpuError>((named, out))
        })();
        let report = std::mem::take(&mut fb.report);
        // Whether this frame's geometry wrote the G-buffer: the graph keeps the images of an
        // earlier frame that did, which must not be collected as this frame's.
        let gbuffer_written = fb.normals_written;
        drop(fb);
        self.custom = custom;
        let (named, out) = match built {
            Ok(v) => v,
            Err(e) => {
                self.rec.submit();
                return Err(e);
            }
        };

        // Readbacks, recorded into the same submission.
        let mut pending: Vec<(String, Pending)> = Vec::new();
        let device = self.ctx.device.clone();
        let enc = self.rec.encoder();
        let out_pending = self
            .opts
            .read_back_output
            .then(|| readback::copy_to_buffer(&device, enc, &out));
        if collect {
            let is_geometry = named[0].0 == "geometry";
            let mut images: Vec<(String, GpuImage)> = vec![(named[0].0.to_string(), self.graph.image(named[0].1))];
            if is_geometry {
                if let (true, Some((n, p)), Some(d)) =
                    (gbuffer_written, self.graph.gbuffer.clone(), self.graph.depth.clone())
                {
                    images.push(("geometry.normal".into(), n));
                    images.push(("geometry.position".into(), p));
                    images.push(("geometry.depth".into(), d));
                }
                if let (true, Some(o)) = (object.is_some(), self.graph.object.clone()) {
                    images.push(("geometry.object".into(), o));
                }
                if let (false, Some(c)) = (materials.is_empty(), self.graph.control.clone()) {
                    images.push(("geometry.control".into(), c));
                }
                if let Some(u) = self.graph.uv.clone() {
                    images.push(("geometry.uv".into(), u));
                }
                // The split depth, where this frame's geometry wrote it (fs_depth_split).
                if let (passes::copy::DepthCopy::SplitF16, Some(d)) =
                    (self.graph.depth_copy_kind(), self.graph.depth_copy_image_if_any())
                {
                    images.push(("geometry.depth_split".into(), d));
                }
            }
            for (name, hnd) in &named[1..] {
                images.push((name.to_string(), self.graph.image(*hnd)));
            }
            let enc = self.rec.encoder();
            for (name, img) in images {
                pending.push((name, readback::copy_to_buffer(&device, enc, &img)));
            }
        }
        // A failure from here on (a map that fails) is usually the symptom of an error the
        // scopes caught (a texture that could not be allocated): report that cause.
        let measured = match self.rec.finish() {
            Ok(m) => m,
            Err(e) => return Err(frame_error(&self.ctx, oom, scope, e)),
        };
        let readback_start = Instant::now();
        let mut all: Vec<&Pending> = out_pending.iter().collect();
        all.extend(pending.iter().map(|(_, p)| p));
        let bytes = match readback::map_all(&device, &all) {
            Ok(b) => b,
            Err(e) => return Err(frame_error(&self.ctx, oom, scope, e)),
        };
        let mut bytes = bytes.into_iter();
        let output = match out_pending {
            Some(_) => readback::rgba8_image(w, h, bytes.next().expect("output readback")),
            None => image::RgbaImage::new(0, 0),
        };
        let passes_out: Vec<(String, PassBuffer)> = pending
            .iter()
            .zip(bytes)
            .map(|((n, p), b)| (n.clone(), p.decode(&b)))
            .collect();
        self.host.readback_ms += readback_start.elapsed().as_secs_f64() * 1e3;

        let copy_floors = if self.opts.measure_copy_floor {
            let c = self.copy_floors(&out, named[0].1)?;
            self.host.copy_floor_ms += c.wall_ms;
            Some(c)
        } else {
            None
        };
        if let Some(e) = pollster::block_on(oom.pop()) {
            return Err(GpuError::Device(e.to_string()));
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Device(e.to_string()));
        }
        let frame_ms = if self.ctx.has_timestamps() {
            measured.frame_ms
        } else {
            wall.elapsed().as_secs_f64() * 1e3
        };
        self.timings.add_frame(
            (w, h),
            &measured.durations,
            &report.skipped,
            &report.reused,
            frame_ms,
            copy_floors,
        );
        self.timings.set_region(report.region, report.tiles, report.shaded);
        // The frame's own time: its wall time less the phases it contains.
        let inside = (self.host.upload_ms - host_before.upload_ms)
            + (self.host.readback_ms - host_before.readback_ms)
            + (self.host.copy_floor_ms - host_before.copy_floor_ms)
            + (self.pipes.created_ms() - pipelines_before);
        self.host.frames_ms += wall.elapsed().as_secs_f64() * 1e3 - inside;
        Ok(GpuFrame {
            output,
            output_texture: out.texture.clone(),
            passes: passes_out,
            skipped: report.skipped.clone(),
            report,
        })
    }

    /// Writes the post uniforms and the slot of each directed material (creating their
    /// buffers when first wanted) and returns their sanitised parameters.
    fn write_material_uniforms(&mut self, materials: &[Params]) -> Vec<PostParams<f32>> {
        let device = &self.ctx.device;
        while self.material_ubos.len() < materials.len() {
            let ubo = |label: &str, size: u64| {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size,
                    usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            };
            let slot_size = std::mem::size_of::<passes::material::SlotUniforms>() as u64;
            self.material_ubos.push((
                ubo("material post uniforms", passes::POST_UNIFORMS_SIZE),
                ubo("material slot", slot_size),
            ));
        }
        let mut posts = Vec::with_capacity(materials.len());
        for (i, (p, (post_ubo, slot_ubo))) in materials.iter().zip(&self.material_ubos).enumerate() {
            let post = PostParams::<f32>::new(p);
            let enabled = if self.opts.skip_identity {
                passes::enabled_bits(&post)
            } else {
                inkwash_math::registry::all_enabled_bits()
            };
            let queue = &self.ctx.queue;
            queue.write_buffer(post_ubo, 0, passes::PostUniforms::new(&post, enabled).bytes());
            let slot = passes::material::SlotUniforms {
                slot: [i as u32 + 1, 0, 0, 0],
            };
            queue.write_buffer(slot_ubo, 0, bytemuck::bytes_of(&slot));
            posts.push(post);
        }
        posts
    }

    /// A frame being recorded over this renderer's graph, pipelines and recorder, with
    /// `post` (the sanitised `params`), `settings` and the directed materials' parameters by
    /// slot (their uniforms written, [`Self::write_material_uniforms`]).
    pub(super) fn builder<'a>(
        &'a mut self,
        tex: &'a crate::resources::GpuTextures,
        post: PostParams<f32>,
        params: &Params,
        settings: FrameSettings,
        materials: Vec<(Params, PostParams<f32>)>,
    ) -> FrameBuilder<'a> {
        let materials = materials
            .into_iter()
            .zip(&self.material_ubos)
            .enumerate()
            .map(|(i, ((params, post), (post_ubo, slot_ubo)))| MaterialRun {
                slot: i as u8 + 1,
                params,
                post,
                post_ubo,
                slot_ubo,
            })
            .collect();
        let spans = settings.painted.spans();
        let region = inkwash_math::raster::bounds_of(&spans);
        let shaded = inkwash_math::raster::area_of(&spans);
        FrameBuilder {
            device: &self.ctx.device,
            graph: &mut self.graph,
            pipes: &mut self.pipes,
            rec: &mut self.rec,
            tex,
            post_ubo: &self.post_ubo,
            geo_ubo: &self.geo_ubo,
            object_ubo: &self.object_ubo,
            object_space: settings.object.is_some(),
            object_key: settings.object.unwrap_or(0),
            region_ubo: &self.region_ubo,
            queue: &self.ctx.queue,
            fused_compute: self.fused_compute,
            fused_split: self.fused_split.map(IntermediateFormat::wgpu),
            post,
            params: *params,
            region,
            spans,
            full: settings.painted.is_full(),
            painted: settings.painted.clone(),
            skip_identity: settings.skip_identity,
            reuse: settings.reuse,
            whole_intermediates: settings.whole_intermediates,
            depth_source: DepthSource::Placeholder,
            normals_written: false,
            materials,
            report: FrameReport {
                region,
                tiles: settings.painted.count(),
                shaded,
                ..Default::default()
            },
        }
    }
}
