//! One pass alone on given inputs, for the differential tests: [`GpuRenderer::run_pass`]
//! and [`GpuRenderer::run_pigment_object`].

use super::*;

impl GpuRenderer {
    /// Runs one post pass alone, full-screen, on exactly the given inputs (uploaded
    /// bit-exactly as `Rgba32Float`), and reads its output back. The pass runs even when its
    /// parameters are the identity; [`PostPass::Fused`] makes the skips `post_process` makes.
    /// For the GPU-vs-CPU checks: the CPU mirror is `inkwash_math::<pass>::<pass>` on the
    /// same images.
    ///
    /// `wobbled` is the pigment pass's second input (the wobble output; `input` itself when
    /// `None`), ignored by the other passes. The output has `input`'s size.
    ///
    /// # Errors
    /// As [`GpuRenderer::render`]; [`GpuError::InvalidInput`] if `wobbled`'s size differs.
    pub fn run_pass(
        &mut self,
        pass: PostPass,
        input: &Image<[f32; 3]>,
        wobbled: Option<&Image<[f32; 3]>>,
        params: &Params,
        textures: &ProceduralTextures,
    ) -> Result<PassBuffer, GpuError> {
        self.run_pass_with(pass, input, wobbled, None, params, textures)
    }

    /// The object-space pigment pass (`fs_object` of `pigment.wgsl`) alone, full-screen, on
    /// exactly the given inputs, as [`GpuRenderer::run_pass`] runs the others: `object` holds
    /// the object-space position per pixel in xyz and the coverage in w (0 = not covered),
    /// uploaded bit-exactly as `Rgba32Float`; `frame` is the noise frame. The CPU mirror is
    /// `inkwash_math::pigment::pigment_object` on the same images.
    ///
    /// # Errors
    /// As [`GpuRenderer::run_pass`]; [`GpuError::InvalidInput`] if `object`'s size differs.
    pub fn run_pigment_object(
        &mut self,
        input: &Image<[f32; 3]>,
        wobbled: Option<&Image<[f32; 3]>>,
        object: &Image<[f32; 4]>,
        frame: &inkwash_math::pigment::ObjectFrame<f32>,
        params: &Params,
        textures: &ProceduralTextures,
    ) -> Result<PassBuffer, GpuError> {
        self.run_pass_with(
            PostPass::Step(&inkwash_math::registry::PIGMENT),
            input,
            wobbled,
            Some((object, frame)),
            params,
            textures,
        )
    }

    #[allow(clippy::type_complexity)]
    fn run_pass_with(
        &mut self,
        pass: PostPass,
        input: &Image<[f32; 3]>,
        wobbled: Option<&Image<[f32; 3]>>,
        object: Option<(&Image<[f32; 4]>, &inkwash_math::pigment::ObjectFrame<f32>)>,
        params: &Params,
        textures: &ProceduralTextures,
    ) -> Result<PassBuffer, GpuError> {
        let (w, h) = (input.width, input.height);
        if let Some((o, _)) = object {
            if (o.width, o.height) != (w, h) || o.data.len() != w as usize * h as usize {
                return Err(GpuError::InvalidInput(format!(
                    "object position image is {}×{}, input {w}×{h}",
                    o.width, o.height
                )));
            }
        }
        self.check_size(w, h)?;
        if let Some(wb) = wobbled {
            if (wb.width, wb.height) != (w, h) {
                return Err(GpuError::InvalidInput(format!(
                    "wobbled image is {}×{}, input {w}×{h}",
                    wb.width, wb.height
                )));
            }
        }
        let dev = self.ctx.device.clone();
        let queue = self.ctx.queue.clone();
        let tex = self
            .textures
            .get(&dev, &queue, textures, self.ctx.max_texture_dimension())?;
        let post = PostParams::<f32>::new(params);
        let enabled = passes::enabled_bits(&post);
        self.write_post_uniforms(&post, enabled);
        self.pipes.set_texture_scale(post.texture_scale);
        let fused_compute = pass == PostPass::Fused && self.fused_compute;
        if fused_compute {
            queue.write_buffer(
                &self.region_ubo,
                0,
                bytemuck::bytes_of(&passes::RegionUniforms {
                    origin: [0, 0],
                    end: [w, h],
                }),
            );
        }
        let src = GpuImage::upload_rgb32(&dev, &queue, "pass input", input);
        let wob = wobbled.map(|wb| GpuImage::upload_rgb32(&dev, &queue, "pass wobbled", wb));
        let obj = match object {
            Some((o, f)) => {
                let img = GpuImage::new(
                    &dev,
                    "pass object",
                    w,
                    h,
                    wgpu::TextureFormat::Rgba32Float,
                    crate::resources::INPUT_USAGE,
                );
                img.write(&queue, bytemuck::cast_slice(&o.data), 16);
                let block = pigment::ObjectUniforms::new(f);
                queue.write_buffer(&self.object_ubo, 0, bytemuck::bytes_of(&block));
                img
            }
            None => GpuImage::new(
                &dev,
                "pass object placeholder",
                1,
                1,
                wgpu::TextureFormat::Rgba32Float,
                crate::resources::INPUT_USAGE,
            ),
        };
        let object_space = object.is_some();
        let object_ubo = &self.object_ubo;
        let fmt = self.opts.intermediate_format.wgpu();
        let usage = if fused_compute {
            crate::resources::STORAGE_TARGET_USAGE
        } else {
            crate::resources::TARGET_USAGE
        };
        let dst = GpuImage::new(&dev, pass.name(), w, h, fmt, usage);
        let scope = dev.push_error_scope(wgpu::ErrorFilter::Validation);
        self.rec.begin();
        let pipes = &mut self.pipes;
        let ubo = &self.post_ubo;
        let wv = wob.as_ref().map_or(&src.view, |i| &i.view);
        let split = (pass == PostPass::Fused && !fused_compute)
            .then_some(self.fused_split)
            .flatten()
            .map(|f| (f, enabled & passes::ENABLE_WOBBLE != 0));
        if let Some((split_format, wobble_on)) = split {
            // The split fused kernel, as the graph runs it.
            let full = Some([0, 0, w, h]);
            let wimg = GpuImage::target(&dev, "pass fused wobble", w, h, split_format.wgpu());
            let iimg = GpuImage::target(&dev, "pass fused intensity", w, h, wgpu::TextureFormat::Rgba8Unorm);
            if wobble_on {
                let paper_tex = &tex.paper.view;
                self.rec.pass("pass", |enc, ts| {
                    let c = (&wimg.view, wimg.format);
                    fused::encode_split_wobble(enc, pipes, ubo, &src.view, paper_tex, c, &iimg.view, true, full, ts)
                })?;
            }
            let from = if wobble_on { &wimg.view } else { &src.view };
            let entry = crate::graph::split_entry(enabled);
            self.rec.pass("pass", |enc, ts| {
                let t = Target::of(&dst, wgpu::LoadOp::Load, full, ts);
                fused::encode(
                    enc,
                    pipes,
                    entry,
                    ubo,
                    from,
                    &tex.paper.view,
                    &tex.turbulence.view,
                    &tex.normals.view,
                    wobble_on.then_some(&iimg.view),
                    false,
                    t,
                )
            })?;
        } else if fused_compute {
            let region_ubo = &self.region_ubo;
            self.rec.compute("pass", |enc, ts| {
                let t = passes::ComputeTarget {
                    view: &dst.view,
                    format: fmt,
                    rect: [0, 0, w, h],
                    region_ubo,
                    timestamps: ts,
                };
                fused::encode_compute(
                    enc,
                    pipes,
                    ubo,
                    &src.view,
                    &tex.paper.view,
                    &tex.turbulence.view,
                    &tex.normals.view,
                    t,
                )
            })?;
        } else {
            self.rec.pass("pass", |enc, ts| {
                let t = Target::of(&dst, wgpu::LoadOp::Load, Some([0, 0, w, h]), ts);
                let object = pigment::ObjectBinding {
                    object_space,
                    position: &obj.view,
                    frame: object_ubo,
                };
                match pass.registered() {
                    Some(step) => {
                        let b = passes::post::StepBindings {
                            inputs: &[&src.view, wv][..step.inputs.len()],
                            params: ubo,
                            paper: &tex.paper.view,
                            turbulence: &tex.turbulence.view,
                            normals: &tex.normals.view,
                            object,
                        };
                        passes::post::encode(enc, pipes, step, &b, t)
                    }
                    None => fused::encode(
                        enc,
                        pipes,
                        "fs_main",
                        ubo,
                        &src.view,
                        &tex.paper.view,
                        &tex.turbulence.view,
                        &tex.normals.view,
                        None,
                        false,
                        t,
                    ),
                }
            })?;
        }
        let p = readback::copy_to_buffer(&dev, self.rec.encoder(), &dst);
        self.rec.finish()?;
        let bytes = readback::map_all(&dev, &[&p])?;
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Device(e.to_string()));
        }
        Ok(p.decode(&bytes[0]))
    }
}
