//! One pass alone on given inputs, for the differential tests: [`GpuRenderer::run_pass`]
//! and [`GpuRenderer::run_pigment_object`]. Each is the frame graph restricted to that one
//! step: the inputs are written into the graph's input slots and the step is the graph's own
//! ([`FrameBuilder::post_step`] or [`FrameBuilder::fused`]), so the property tests exercise
//! the code that `render` runs.

use super::frame::FrameSettings;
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
        let given = Given {
            wobbled,
            ..Given::default()
        };
        self.run_pass_with(pass, input, given, params, textures)
    }

    /// [`GpuRenderer::run_pass`] with the geometry's buffers (each the size of `input`): the
    /// NDC depth `depth`, for the passes that bind `depth` (the colour bleeding), uploaded
    /// bit-exactly as the `r32float` image they read, and the view-space normals `normal`,
    /// for those that bind `normal` (the dry brush's flying white), uploaded as the G-buffer
    /// normal target. The CPU mirror reads the same images (`StepArgs::geometry`).
    ///
    /// # Errors
    /// As [`GpuRenderer::run_pass`]; [`GpuError::InvalidInput`] if a size differs.
    pub fn run_pass_geometry(
        &mut self,
        pass: PostPass,
        input: &Image<[f32; 3]>,
        depth: Option<&Image<f32>>,
        normal: Option<&Image<[f32; 3]>>,
        params: &Params,
        textures: &ProceduralTextures,
    ) -> Result<PassBuffer, GpuError> {
        let n = input.width as usize * input.height as usize;
        let sizes = [
            depth.map(|d| ("depth", d.width, d.height, d.data.len())),
            normal.map(|d| ("normal", d.width, d.height, d.data.len())),
        ];
        for (what, w, h, len) in sizes.into_iter().flatten() {
            if (w, h) != (input.width, input.height) || len != n {
                return Err(GpuError::InvalidInput(format!(
                    "{what} image is {w}×{h}, input {}×{}",
                    input.width, input.height
                )));
            }
        }
        let given = Given {
            depth,
            normal,
            ..Given::default()
        };
        self.run_pass_with(pass, input, given, params, textures)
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
        let given = Given {
            wobbled,
            object: Some((object, frame)),
            ..Given::default()
        };
        self.run_pass_with(
            PostPass::Step(&inkwash_math::registry::PIGMENT),
            input,
            given,
            params,
            textures,
        )
    }

    /// The split fused kernel's static factors (`fused.wgsl`'s `fs_factors`) of a
    /// `width × height` frame, full-screen, as the kernel reads them: each texel is
    /// `[wobble offset, turbulence density, dispersion density, paper-lighting factor]`.
    /// For the parity check against their CPU mirror,
    /// `inkwash_math::factors::static_factors_image` on the same textures.
    ///
    /// # Errors
    /// As [`GpuRenderer::render`]; [`GpuError::InvalidInput`] for an empty size, or where
    /// the renderer does not precompute the factors (no `rgba32float` render targets).
    pub fn run_static_factors(
        &mut self,
        width: u32,
        height: u32,
        params: &Params,
        textures: &ProceduralTextures,
    ) -> Result<PassBuffer, GpuError> {
        self.check_size(width, height)?;
        let dev = self.ctx.device.clone();
        let (tex, post) = self.single_setup(width, height, params, textures)?;
        let scope = dev.push_error_scope(wgpu::ErrorFilter::Validation);
        self.rec.begin();
        let settings = FrameSettings {
            object: None,
            painted: TileMask::full(width, height, inkwash_math::raster::TILE),
            skip_identity: false,
            reuse: false,
            whole_intermediates: true,
        };
        let mut fb = self.builder(&tex, post, params, settings, Vec::new());
        let bound = fb.graph.placeholder_image(&dev);
        let built = fb.static_factors(&bound);
        drop(fb);
        let built = built.and_then(|img| {
            img.ok_or_else(|| {
                GpuError::InvalidInput("the static factors are precomputed only with rgba32float render targets".into())
            })
        });
        self.read_back(built, scope)
    }

    /// What every single-pass run sets up first: the effect textures uploaded (or cached),
    /// the post uniforms and texture scale of `params`, and the graph at `width × height`.
    fn single_setup(
        &mut self,
        width: u32,
        height: u32,
        params: &Params,
        textures: &ProceduralTextures,
    ) -> Result<(crate::resources::GpuTextures, PostParams<f32>), GpuError> {
        let (dev, queue) = (self.ctx.device.clone(), self.ctx.queue.clone());
        let tex = self
            .textures
            .get(&dev, &queue, textures, self.ctx.max_texture_dimension())?;
        let post = PostParams::<f32>::new(params);
        self.write_post_uniforms(&post, passes::enabled_bits(&post));
        self.pipes.set_texture_scale(post.texture_scale);
        self.graph.ensure_size(width, height);
        Ok((tex, post))
    }

    /// Submits the single-pass run recorded so far and reads `built` back, or submits and
    /// returns its error; a validation error caught by `scope` is the result's error.
    fn read_back(
        &mut self,
        built: Result<GpuImage, GpuError>,
        scope: wgpu::ErrorScopeGuard,
    ) -> Result<PassBuffer, GpuError> {
        let out = match built {
            Ok(img) => img,
            Err(e) => {
                self.rec.submit();
                return Err(e);
            }
        };
        let dev = self.ctx.device.clone();
        let p = readback::copy_to_buffer(&dev, self.rec.encoder(), &out);
        self.rec.finish()?;
        let bytes = readback::map_all(&dev, &[&p])?;
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Device(e.to_string()));
        }
        Ok(p.decode(&bytes[0]))
    }

    fn run_pass_with(
        &mut self,
        pass: PostPass,
        input: &Image<[f32; 3]>,
        given: Given<'_>,
        params: &Params,
        textures: &ProceduralTextures,
    ) -> Result<PassBuffer, GpuError> {
        let Given {
            wobbled,
            depth,
            normal,
            object,
        } = given;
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
        let (tex, post) = self.single_setup(w, h, params, textures)?;
        // The input is keyed by its content, as `stylize` keys it; nothing else is reused
        // (`reuse: false`), and the second input is written afresh.
        let id = self.input_memo.get(bytemuck::cast_slice(&input.data));
        if let Some((o, f)) = object {
            self.graph
                .object_image(&dev)
                .write(&queue, bytemuck::cast_slice(&o.data), 16);
            let block = pigment::ObjectUniforms::new(f);
            queue.write_buffer(&self.object_ubo, 0, bytemuck::bytes_of(&block));
        }
        let full = [0, 0, w, h];
        let scope = dev.push_error_scope(wgpu::ErrorFilter::Validation);
        self.rec.begin();
        let settings = FrameSettings {
            object: object.map(|_| 0),
            painted: TileMask::full(full[2], full[3], inkwash_math::raster::TILE),
            // A step runs even at its identity; the fused kernel makes post_process's skips.
            skip_identity: pass == PostPass::Fused,
            reuse: false,
            whole_intermediates: true,
        };
        let mut fb = self.builder(&tex, post, params, settings, Vec::new());
        let built = {
            if let Some(d) = depth {
                fb.given_depth(&queue, d);
            }
            if let Some(n) = normal {
                fb.given_normal(&queue, n);
            }
            let first = fb.input(&queue, input, id);
            match pass {
                PostPass::Step(step) => {
                    let mut inputs = vec![first];
                    if step.inputs.len() > 1 {
                        inputs.push(fb.given(&queue, wobbled.unwrap_or(input)));
                    }
                    let index = inkwash_math::registry::PASSES
                        .iter()
                        .position(|p| p.name == step.name)
                        .expect("a registered pass");
                    fb.post_step(index, step, &inputs)
                }
                PostPass::Fused => fb.fused(first),
            }
        };
        drop(fb);
        let built = built.map(|h| self.graph.image(h));
        self.read_back(built, scope)
    }
}

/// What a single-pass run takes besides its first input: the pigment pass's wobbled image,
/// the geometry's depth and normals, the object positions with their noise frame.
#[derive(Clone, Copy, Default)]
struct Given<'a> {
    wobbled: Option<&'a Image<[f32; 3]>>,
    depth: Option<&'a Image<f32>>,
    normal: Option<&'a Image<[f32; 3]>>,
    object: Option<(&'a Image<[f32; 4]>, &'a inkwash_math::pigment::ObjectFrame<f32>)>,
}
