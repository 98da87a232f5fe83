//! The frame graph's steps: the methods of [`FrameBuilder`] that record a frame — the
//! generic post step, the fused chain (the one copy of the split kernel), the blank paper,
//! the output, the geometry pass, user passes and the `stylize` input.

use super::*;

impl<'a> FrameBuilder<'a> {
    /// What a post step binds, with `inputs` as its input images.
    fn bindings<'b>(
        &self,
        inputs: &'b [&'b wgpu::TextureView],
        params: &'b wgpu::Buffer,
        object: &'b GpuImage,
        depth: &'b GpuImage,
        normal: &'b GpuImage,
    ) -> passes::post::StepBindings<'b>
    where
        'a: 'b,
    {
        let tex: &'a GpuTextures = self.tex;
        passes::post::StepBindings {
            inputs,
            params,
            paper: &tex.paper.view,
            turbulence: &tex.turbulence.view,
            normals: &tex.normals.view,
            depth: &depth.view,
            normal: &normal.view,
            bleeding_radius: 0,
            object: pigment::ObjectBinding {
                object_space: self.object_space,
                position: &object.view,
                frame: self.object_ubo,
            },
        }
    }
}

impl FrameBuilder<'_> {
    fn skip(&mut self, name: &'static str) {
        *self.graph.counters.skipped.entry(name).or_default() += 1;
        self.report.skipped.push(name);
    }

    fn ran(&mut self, name: &'static str) {
        *self.graph.counters.runs.entry(name).or_default() += 1;
        self.report.ran.push(name);
    }

    fn reused(&mut self, name: &'static str) {
        *self.graph.counters.reused.entry(name).or_default() += 1;
        self.report.reused.push(name);
    }

    /// The painted region's key: its spans.
    fn region_key(&self) -> u64 {
        let words: Vec<u64> = self.spans.iter().flat_map(|r| r.map(u64::from)).collect();
        key_of(&words)
    }

    /// How `img` starts when its outside of the painted region must hold `clear` (white for
    /// a pass that keeps white): `Load` when every texel is drawn (the region is the whole
    /// image); `Load` too when the image already holds `clear` there, because its last start
    /// was a clear to `clear` for these same spans and nothing has written it whole since
    /// ([`GpuImage::outside`]; the draws write only inside the spans, and every texel of
    /// them); otherwise a clear. Skipping the clear never changes a byte: the skipping tests
    /// render frames in turn on one renderer against fresh full-screen ones.
    fn outside_load(&self, img: &GpuImage, clear: wgpu::Color) -> wgpu::LoadOp<wgpu::Color> {
        if self.full {
            img.forget_outside();
            return wgpu::LoadOp::Load; // every texel is drawn
        }
        let colour = key_of(&[clear.r, clear.g, clear.b, clear.a].map(f64::to_bits));
        let key = self.outside_key(colour);
        if img.holds_outside(key) {
            wgpu::LoadOp::Load
        } else {
            img.set_outside(key);
            wgpu::LoadOp::Clear(clear)
        }
    }

    /// The [`GpuImage::outside`] key of an image that holds what `what` names (a clear
    /// colour, the blank paper) outside these spans.
    fn outside_key(&self, what: u64) -> u64 {
        key_of(&[self.region_key(), what])
    }

    /// Looks up a cached result.
    fn lookup(&mut self, slot: Slot, name: &'static str, key: u64) -> Option<Handle> {
        if !self.reuse {
            return None;
        }
        let h = self.graph.cached(slot, key)?;
        self.reused(name);
        Some(h)
    }

    /// Runs the declared post step `pass` on `inputs` (the handles of its declared
    /// [`Pass::inputs`], in order): the identity skip (its first input's handle is its
    /// output), the cache key from its declared [`Pass::reads`], the cached output, or the
    /// pass recorded into its slot by the one post encoder, [`passes::post::encode`]. Outside the painted
    /// region the output is white for a pass that keeps white, and otherwise what
    /// [`Self::paper_outside`] says.
    ///
    /// With directed materials ([`FrameBuilder::materials`]), the pass runs once more for
    /// each that overrides what it reads, into [`Slot::Material`], and that run replaces the
    /// output at the material's pixels ([`passes::material::encode_compose`]): the GPU twin
    /// of `inkwash_math::reference::post_chain`'s composition. Where the frame's parameters
    /// make the pass its identity, its output starts as a copy of its input.
    pub fn post_step(&mut self, index: usize, pass: &'static Pass, inputs: &[Handle]) -> Result<Handle, GpuError> {
        let runs: Vec<usize> = (0..self.materials.len())
            .filter(|&i| registry::reads_differ(pass, &self.params, &self.materials[i].params))
            .collect();
        let identity = self.skip_identity && pass.is_identity(&self.post);
        if identity && runs.is_empty() {
            self.skip(pass.name);
            return Ok(inputs[0]);
        }
        let slot = Slot::Post(index);
        let mut key = self.step_key(pass, inputs);
        if !runs.is_empty() {
            let mut parts = vec![key];
            for &i in &runs {
                let m = &self.materials[i];
                parts.push(u64::from(m.slot));
                self.read_words_at(pass, &m.params, &m.post, &mut parts);
            }
            key = key_of(&parts);
        }
        if let Some(h) = self.lookup(slot, pass.name, key) {
            return Ok(h);
        }
        let dst = self.graph.slot_image(self.device, slot);
        if identity {
            let src = self.graph.image(inputs[0]);
            dst.forget_outside();
            let whole = [[0, 0, dst.width, dst.height]];
            let pipes = &mut *self.pipes;
            self.rec.pass(pass.name, |enc, ts| {
                let t = Target::of(&dst, wgpu::LoadOp::Load, &whole, ts);
                copy::encode_copy(enc, pipes, &src.view, t)
            })?;
        } else {
            let load = if pass.keeps_white {
                self.outside_load(&dst, WHITE)
            } else {
                self.paper_outside(&dst)?
            };
            let (ubo, radius) = (self.post_ubo, bleeding_radius(&self.post));
            self.record_step(pass, inputs, &dst, load, ubo, radius)?;
        }
        for i in runs {
            let m = &self.materials[i];
            let (post_ubo, slot_ubo, radius) = (m.post_ubo, m.slot_ubo, bleeding_radius(&m.post));
            let src = if self.skip_identity && pass.is_identity(&m.post) {
                self.graph.image(inputs[0])
            } else {
                let run = self.graph.slot_image(self.device, Slot::Material);
                let load = self.outside_load(&run, WHITE);
                self.record_step(pass, inputs, &run, load, post_ubo, radius)?;
                run
            };
            let control = self.graph.control_image(self.device);
            let scissor = &self.spans;
            let pipes = &mut *self.pipes;
            self.rec.pass(pass.name, |enc, ts| {
                let t = Target::of(&dst, wgpu::LoadOp::Load, scissor, ts);
                passes::material::encode_compose(enc, pipes, &src.view, &control.view, slot_ubo, t)
            })?;
        }
        self.ran(pass.name);
        Ok(self.graph.commit(slot, key))
    }

    /// Records `pass` on `inputs` into `dst` (starting with `load`) with the post uniforms
    /// `params` (whose bleeding radius is `radius`): its depth copy first when it binds
    /// `depth` and the depth image does not hold the geometry's yet, then its draws, inside
    /// the painted region.
    fn record_step(
        &mut self,
        pass: &'static Pass,
        inputs: &[Handle],
        dst: &GpuImage,
        load: wgpu::LoadOp<wgpu::Color>,
        params: &wgpu::Buffer,
        radius: i32,
    ) -> Result<(), GpuError> {
        let srcs: Vec<GpuImage> = inputs.iter().map(|h| self.graph.image(*h)).collect();
        let object_img = self.object_image();
        let (depth_img, depth_copy) = self.depth_image(pass);
        let normal_img = self.normal_image(pass);
        // A pass of several draws ping-pongs between the two scratch slots, white outside
        // the region; the second only from the third draw on.
        let mut scratch = Vec::new();
        for slot in [Slot::Scratch0, Slot::Scratch1]
            .into_iter()
            .take(pass.steps.len().saturating_sub(1).min(2))
        {
            let img = self.graph.slot_image(self.device, slot);
            let load = self.outside_load(&img, WHITE);
            scratch.push((img, load));
        }
        let scissor = &self.spans;
        let views: Vec<&wgpu::TextureView> = srcs.iter().map(|i| &i.view).collect();
        let mut bindings = self.bindings(&views, params, &object_img, &depth_img, &normal_img);
        bindings.bleeding_radius = radius;
        // The depth copy, when the pass needs one: over the painted region, and depth 1.0
        // (the depth buffer's clear) around it. That is exact everywhere: the region holds
        // the covered tiles, and outside them nothing is drawn, so the depth buffer is 1.0
        // there too; the draws may read depth up to their radius past the region.
        let far = wgpu::Color {
            r: 1.0,
            g: 0.0,
            b: 0.0,
            a: 1.0,
        };
        let depth_copy = depth_copy.map(|depth| (depth, self.outside_load(&depth_img, far)));
        let pipes = &mut *self.pipes;
        self.rec.pass(pass.name, |enc, mut ts| {
            // The depth copy before the pass's own draws, timed as part of the pass (it
            // opens the timestamps).
            if let Some((depth, depth_load)) = &depth_copy {
                let opening = ts.as_ref().map(|t| wgpu::RenderPassTimestampWrites {
                    query_set: t.query_set,
                    beginning_of_pass_write_index: t.beginning_of_pass_write_index,
                    end_of_pass_write_index: None,
                });
                let t = Target::of(&depth_img, *depth_load, scissor, opening);
                passes::copy::encode_depth(enc, pipes, &depth.view, t)?;
                if let Some(t) = &mut ts {
                    t.beginning_of_pass_write_index = None;
                }
            }
            let t = Target::of(dst, load, scissor, ts);
            passes::post::encode(enc, pipes, pass, &bindings, t, &scratch)
        })?;
        if depth_copy.is_some() {
            if let DepthSource::Geometry(version) = self.depth_source {
                self.graph.set_depth_copied(Some(version));
            }
        }
        Ok(())
    }

    /// The depth image `pass` binds (the placeholder for a pass that binds no `depth`, or
    /// with no geometry), and the depth buffer to copy into it first when it does not hold
    /// the geometry's current depth yet.
    fn depth_image(&mut self, pass: &Pass) -> (GpuImage, Option<GpuImage>) {
        if !pass.binds.contains(&"depth") {
            return (self.graph.placeholder_image(self.device), None);
        }
        match self.depth_source {
            DepthSource::Placeholder => (self.graph.placeholder_image(self.device), None),
            DepthSource::Given => (self.graph.depth_copy_image(self.device).0, None),
            DepthSource::Geometry(version) => {
                let (img, copied) = self.graph.depth_copy_image(self.device);
                let copy = (copied != Some(version)).then(|| self.graph.depth_image(self.device));
                (img, copy)
            }
        }
    }

    /// The normals `pass` binds: the geometry's G-buffer normal target when it wrote one
    /// this frame (or `run_pass` uploaded one), else the placeholder (no stroke direction).
    fn normal_image(&mut self, pass: &Pass) -> GpuImage {
        if !pass.binds.contains(&"normal") || !self.normals_written {
            return self.graph.placeholder_image(self.device);
        }
        match self.graph.gbuffer.clone() {
            Some((normal, _)) => normal,
            None => self.graph.placeholder_image(self.device),
        }
    }

    /// The object positions a post step binds: the geometry's in object space, else a
    /// placeholder.
    fn object_image(&mut self) -> GpuImage {
        match (self.object_space, self.graph.object.clone()) {
            (true, Some(o)) => o,
            _ => self.graph.placeholder_image(self.device),
        }
    }

    /// The cache key of a post step: its name, its inputs' versions, the values of its
    /// declared reads and the region (and, for a pass that does not keep white, whether the
    /// intermediates are whole).
    fn step_key(&self, pass: &Pass, inputs: &[Handle]) -> u64 {
        let mut parts: Vec<u64> = pass.name.bytes().map(u64::from).collect();
        parts.extend(inputs.iter().map(|h| h.version));
        self.read_words(pass, &mut parts);
        parts.push(self.region_key());
        if !pass.keeps_white {
            // Its outside is the blank paper when the intermediates are whole, else left.
            parts.push(u64::from(self.whole_intermediates));
        }
        key_of(&parts)
    }

    /// Appends the words of `pass`'s declared reads ([`registry::dependency_words`]).
    fn read_words(&self, pass: &Pass, parts: &mut Vec<u64>) {
        self.read_words_at(pass, &self.params, &self.post, parts);
    }

    /// [`Self::read_words`] at other parameters (a directed material's).
    fn read_words_at(&self, pass: &Pass, params: &inkwash_math::Params, post: &PostParams<f32>, parts: &mut Vec<u64>) {
        let frame = registry::FrameWords {
            textures: self.tex.ids,
            object: (self.object_space, self.object_key),
            ..Default::default()
        };
        for read in pass.reads {
            let known = registry::dependency_words(read, params, post, &frame, parts);
            debug_assert!(known, "{}: no value for {read}", pass.name);
        }
    }

    /// The key of what paper lighting reads (its declared reads), for the blank paper and
    /// the output.
    fn paper_key(&self) -> u64 {
        let mut parts = Vec::new();
        self.read_words(&registry::PAPER, &mut parts);
        key_of(&parts)
    }

    /// The effects the fused chain applies: those of its passes not at their identity, or
    /// all of them without `skip_identity`.
    fn fused_bits(&self) -> u32 {
        let bits = if self.skip_identity {
            passes::enabled_bits(&self.post)
        } else {
            inkwash_math::registry::all_enabled_bits()
        };
        bits & registry::fused_bits()
    }

    /// The split kernel's first pass ("fused.wobble"): the wobble once per pixel into an
    /// exact image and its intensities (white outside the region, as the wobble pass). With
    /// the wobble off, the input itself and no intensities (`fs_after_input` reads both).
    fn split_wobble(
        &mut self,
        src: GpuImage,
        format: wgpu::TextureFormat,
        bits_enabled: u32,
        factors: Option<&GpuImage>,
    ) -> Result<(GpuImage, Option<GpuImage>), GpuError> {
        if bits_enabled & passes::ENABLE_WOBBLE == 0 {
            return Ok((src, None));
        }
        let (wob, inten) = self.graph.split_images(self.device, format);
        let loads = [
            self.outside_load(&wob, WHITE),
            self.outside_load(&inten, fused::intensity_one()),
        ];
        let (pipes, ubo) = (&mut *self.pipes, self.post_ubo);
        let tex = fused_textures(self.tex, factors);
        let scissor = &self.spans;
        self.rec.pass("fused.wobble", |enc, ts| {
            let c = (&wob.view, wob.format);
            fused::encode_split_wobble(enc, pipes, ubo, &src.view, tex, c, &inten.view, loads, scissor, ts)
        })?;
        Ok((wob, Some(inten)))
    }

    /// The split kernel's static factors (`inkwash_math::factors`), valid over the painted
    /// tiles: `None` where the device does not render to `rgba32float` (the only format that
    /// holds them exactly; the kernel then computes them itself). They depend on the
    /// textures and on what the wobble, pigment and paper passes read, which key them; a
    /// frame draws `fs_factors` ("fused.factors") only over the painted tiles that do not
    /// hold its key's factors yet, so a turntable or a repeated frame computes each tile
    /// once. `src` is bound, not read.
    pub(crate) fn static_factors(&mut self, src: &GpuImage) -> Result<Option<GpuImage>, GpuError> {
        if self.fused_split != Some(wgpu::TextureFormat::Rgba32Float) {
            return Ok(None);
        }
        let mut parts = Vec::new();
        for pass in [&registry::WOBBLE, &registry::PIGMENT, &registry::PAPER] {
            self.read_words(pass, &mut parts);
        }
        let (img, held) = self.graph.factors_image(self.device, key_of(&parts));
        let missing = self.painted.without(&held);
        if missing.count() == 0 {
            return Ok(Some(img));
        }
        let spans = missing.spans();
        let (pipes, ubo) = (&mut *self.pipes, self.post_ubo);
        let tex = fused_textures(self.tex, None);
        self.rec.pass("fused.factors", |enc, ts| {
            let t = Target::of(&img, wgpu::LoadOp::Load, &spans, ts);
            fused::encode_factors(enc, pipes, ubo, &src.view, tex, t)
        })?;
        self.graph.factors_hold(&missing);
        Ok(Some(img))
    }

    /// The fused post chain (wobble, edge, pigment, paper in one pass, with the same skips).
    /// Skipped entirely when all four are the identity.
    pub fn fused(&mut self, input: Handle) -> Result<Handle, GpuError> {
        let bits_enabled = self.fused_bits();
        if bits_enabled == 0 {
            self.skip("fused");
            return Ok(input);
        }
        // The fused chain reads what every pass of the kernel declares.
        let mut parts = vec![input.version, u64::from(bits_enabled)];
        for pass in registry::fused_passes() {
            self.read_words(pass, &mut parts);
        }
        parts.extend([self.region_key(), u64::from(self.whole_intermediates)]);
        let key = key_of(&parts);
        if let Some(h) = self.lookup(Slot::Fused, "fused", key) {
            return Ok(h);
        }
        let src = self.graph.image(input);
        let dst = self.graph.slot_image(self.device, Slot::Fused);
        let load = if bits_enabled & passes::ENABLE_PAPER != 0 {
            self.paper_outside(&dst)?
        } else if self.fused_compute {
            // The compute kernel writes its whole rectangle, outside the spans too.
            dst.forget_outside();
            if self.full {
                wgpu::LoadOp::Load
            } else {
                wgpu::LoadOp::Clear(WHITE)
            }
        } else {
            self.outside_load(&dst, WHITE)
        };
        let (scissor, ubo) = (&self.spans, self.post_ubo);
        let tex = fused_textures(self.tex, None);
        let pipes = &mut *self.pipes;
        if self.fused_compute {
            // A compute pass has no load op: the outside of the region is cleared (white)
            // or already holds what `paper_outside` put there.
            if let wgpu::LoadOp::Clear(c) = load {
                passes::clear(self.rec.encoder(), &dst.view, c);
            }
            let rect = self.region.unwrap_or([0, 0, 0, 0]);
            self.queue.write_buffer(
                self.region_ubo,
                0,
                bytemuck::bytes_of(&RegionUniforms {
                    origin: [rect[0], rect[1]],
                    end: [rect[2], rect[3]],
                }),
            );
            let region_ubo = self.region_ubo;
            self.rec.compute("fused", |enc, ts| {
                let t = ComputeTarget {
                    view: &dst.view,
                    format: dst.format,
                    rect,
                    region_ubo,
                    timestamps: ts,
                };
                fused::encode_compute(enc, pipes, ubo, &src.view, tex, t)
            })?;
        } else if let Some(split_format) = self.fused_split {
            // The split kernel: the wobble once per pixel into an exact f32 image and its
            // intensities (white outside the region, as the wobble pass), then fused.wgsl's
            // fs_after_wobble on them. Timed as "fused.wobble" and "fused".
            self.split_fused(src, &dst, load, split_format, bits_enabled, false)?;
        } else {
            self.rec.pass("fused", |enc, ts| {
                let t = Target::of(&dst, load, scissor, ts);
                fused::encode(enc, pipes, "fs_main", ubo, &src.view, tex, None, false, t)
            })?;
        }
        self.ran("fused");
        Ok(self.graph.commit(Slot::Fused, key))
    }

    /// The split fused kernel writing the final output directly (no fused intermediate, no
    /// output pass): byte for byte what `fused` then `output` give (`finish_output` applies
    /// the output conversion's clamp), for frames that neither collect intermediates nor
    /// reuse outputs, with rgba8unorm or rgba32float intermediates (whose rounding is none,
    /// or the output's own; see the renderer's `direct_output`). `None` when the chain is all identity (the
    /// caller then runs the output pass on `input`).
    pub fn fused_to_output(&mut self, input: Handle) -> Result<Option<GpuImage>, GpuError> {
        let Some(split_format) = self.fused_split else {
            return Ok(None);
        };
        let bits_enabled = self.fused_bits();
        if bits_enabled == 0 {
            return Ok(None);
        }
        let out = self.graph.output_image(self.device);
        let load = self.output_load(&out, bits_enabled & passes::ENABLE_PAPER != 0)?;
        let src = self.graph.image(input);
        self.split_fused(src, &out, load, split_format, bits_enabled, true)?;
        self.ran("fused");
        if let Some(o) = &mut self.graph.output {
            o.1 = None;
        }
        Ok(Some(out))
    }

    /// The split fused kernel, the one copy of it: the wobble once per pixel
    /// ("fused.wobble", see [`Self::split_wobble`]), then `fused.wgsl`'s second pass on the
    /// wobbled image and its intensities into `dst` ("fused"). With `direct` the pass applies
    /// the output conversion's clamp itself (the `DIRECT_OUTPUT` override, for
    /// [`Self::fused_to_output`]).
    fn split_fused(
        &mut self,
        src: GpuImage,
        dst: &GpuImage,
        load: wgpu::LoadOp<wgpu::Color>,
        split_format: wgpu::TextureFormat,
        bits_enabled: u32,
        direct: bool,
    ) -> Result<(), GpuError> {
        let factors = self.static_factors(&src)?;
        let (src, inten) = self.split_wobble(src, split_format, bits_enabled, factors.as_ref())?;
        let (scissor, ubo) = (&self.spans, self.post_ubo);
        let tex = fused_textures(self.tex, factors.as_ref());
        let pipes = &mut *self.pipes;
        let entry = split_entry(bits_enabled);
        self.rec.pass("fused", |enc, ts| {
            let t = Target::of(dst, load, scissor, ts);
            let iv = inten.as_ref().map(|i| &i.view);
            fused::encode(enc, pipes, entry, ubo, &src.view, tex, iv, direct, t)
        })
    }

    /// How the 8-bit output starts outside the region: drawn everywhere (the region is the
    /// whole image), the blank paper copied in when paper lighting ran, or white.
    /// The blank paper is copied only when the image does not hold it outside these spans
    /// already ([`GpuImage::outside`], keyed by the spans and the blank paper's own key).
    fn output_load(&mut self, out: &GpuImage, paper_lit: bool) -> Result<wgpu::LoadOp<wgpu::Color>, GpuError> {
        if self.full || !paper_lit {
            return Ok(self.outside_load(out, WHITE));
        }
        let key = self.outside_key(self.blank_key());
        let (_, blank) = self.blank_paper()?;
        if !out.holds_outside(key) {
            out.copy_from(self.rec.encoder(), &blank);
            out.set_outside(key);
        }
        Ok(wgpu::LoadOp::Load)
    }

    /// How a paper-lit target starts outside the region: when the intermediates must be
    /// whole, the blank paper is copied in (then `Load`); otherwise the outside is never
    /// read (the output takes the blank paper instead) and is left as it is (the copy forgets
    /// what the image held there, [`GpuImage::outside`]; leaving it keeps that true).
    fn paper_outside(&mut self, dst: &GpuImage) -> Result<wgpu::LoadOp<wgpu::Color>, GpuError> {
        if self.full {
            return Ok(wgpu::LoadOp::Load);
        }
        if self.whole_intermediates {
            let (blank, _) = self.blank_paper()?;
            dst.copy_from(self.rec.encoder(), &blank);
        }
        Ok(wgpu::LoadOp::Load)
    }

    /// What the blank paper depends on: the paper parameters and the identity skip.
    fn blank_key(&self) -> u64 {
        key_of(&[self.paper_key(), u64::from(self.skip_identity)])
    }

    /// The blank paper: paper lighting of pure white over the whole image, in the
    /// intermediate format and converted to rgba8. Rebuilt only when the paper parameters,
    /// the normal map or the size change.
    fn blank_paper(&mut self) -> Result<(GpuImage, GpuImage), GpuError> {
        let key = self.blank_key();
        if let Some((k, f, o)) = &self.graph.blank {
            if *k == key {
                return Ok((f.clone(), o.clone()));
            }
        }
        let (w, h) = self.graph.size;
        let format = self.graph.format;
        let device = self.device;
        let white = self
            .graph
            .white
            .get_or_insert_with(|| GpuImage::target(device, "white", w, h, format))
            .clone();
        let (float, rgba8) = match self.graph.blank.take() {
            Some((_, f, o)) => (f, o),
            None => (
                GpuImage::target(device, "blank paper", w, h, format),
                GpuImage::target(device, "blank paper rgba8", w, h, wgpu::TextureFormat::Rgba8Unorm),
            ),
        };
        let full = [[0, 0, w, h]];
        let object_img = self.object_image();
        let inputs = [&white.view];
        let bindings = self.bindings(&inputs, self.post_ubo, &object_img, &object_img, &object_img);
        let pipes = &mut *self.pipes;
        self.rec.pass("blank_paper", |enc, ts| {
            // White everywhere (a clear), then paper lighting of it.
            passes::clear(enc, &white.view, WHITE);
            let t = Target::of(&float, wgpu::LoadOp::Load, &full, ts);
            passes::post::encode(enc, pipes, &registry::PAPER, &bindings, t, &[])
        })?;
        self.rec.pass("blank_paper", |enc, ts| {
            let t = Target::of(&rgba8, wgpu::LoadOp::Load, &full, ts);
            copy::encode_output(enc, pipes, &float.view, t)
        })?;
        self.ran("blank_paper");
        self.graph.blank = Some((key, float.clone(), rgba8.clone()));
        Ok((float, rgba8))
    }

    /// The final output: `clamp01_3` of `input` into the rgba8 output image, with the blank
    /// paper (paper lit) or white (paper skipped) outside the region.
    pub fn output(&mut self, input: Handle, paper_ran: bool) -> Result<GpuImage, GpuError> {
        let key = key_of(&[input.version, u64::from(paper_ran), self.region_key(), self.paper_key()]);
        let out = self.graph.output_image(self.device);
        if self.reuse {
            if let Some((_, Some(k))) = &self.graph.output {
                if *k == key {
                    self.reused("output");
                    return Ok(out);
                }
            }
        }
        let load = self.output_load(&out, paper_ran)?;
        let src = self.graph.image(input);
        let scissor = &self.spans;
        let pipes = &mut *self.pipes;
        self.rec.pass("output", |enc, ts| {
            let t = Target::of(&out, load, scissor, ts);
            copy::encode_output(enc, pipes, &src.view, t)
        })?;
        self.ran("output");
        if let Some(o) = &mut self.graph.output {
            o.1 = Some(key);
        }
        Ok(out)
    }
}

impl FrameBuilder<'_> {
    /// The geometry pass: `mesh` rasterised and shaded into the geometry slot (and the
    /// G-buffer when `gbuffer`, the object positions when `object`). `key` covers everything
    /// it reads (mesh, camera, shading parameters, culling).
    pub fn geometry(
        &mut self,
        mesh: &crate::passes::geometry::GpuMesh,
        key: u64,
        cull_back_faces: bool,
        gbuffer: bool,
        object: bool,
    ) -> Result<Handle, GpuError> {
        // The control buffer is written when a material is directed.
        let control = !self.materials.is_empty();
        let key = key_of(&[key, u64::from(gbuffer), u64::from(object), u64::from(control)]);
        self.normals_written = gbuffer;
        if let Some(h) = self.lookup(Slot::Geometry, "geometry", key) {
            self.depth_source = DepthSource::Geometry(h.version);
            return Ok(h);
        }
        let color = self.graph.slot_image(self.device, Slot::Geometry);
        let gb = gbuffer.then(|| self.graph.gbuffer_images(self.device));
        let ob = object.then(|| self.graph.object_image(self.device));
        let cb = control.then(|| self.graph.control_image(self.device));
        // The uv, for the CPU to re-sample the GPU's own, beside the G-buffer of a textured
        // mesh.
        let ub = if gbuffer && mesh.textured {
            Some(self.graph.uv_image(self.device))
        } else {
            self.graph.uv = None;
            None
        };
        let depth = self.graph.depth_image(self.device);
        // Where the depth cannot be copied (GL), the geometry writes its split depth itself.
        let split_depth = (self.graph.depth_copy_kind() == passes::copy::DepthCopy::SplitF16)
            .then(|| self.graph.depth_copy_image(self.device).0);
        let geo_ubo = self.geo_ubo;
        let pipes = &mut *self.pipes;
        self.rec.pass("geometry", |enc, ts| {
            let t = passes::geometry::GeometryTargets {
                color: &color.view,
                color_format: color.format,
                gbuffer: gb.as_ref().map(|(n, p)| (&n.view, &p.view)),
                object: ob.as_ref().map(|o| &o.view),
                control: cb.as_ref().map(|c| &c.view),
                uv: ub.as_ref().map(|u| &u.view),
                split_depth: split_depth.as_ref().map(|d| &d.view),
                depth: &depth.view,
                timestamps: ts,
            };
            passes::geometry::encode(enc, pipes, geo_ubo, mesh, cull_back_faces, t)
        })?;
        self.ran("geometry");
        let h = self.graph.commit(Slot::Geometry, key);
        self.depth_source = DepthSource::Geometry(h.version);
        if split_depth.is_some() {
            self.graph.set_depth_copied(Some(h.version));
        }
        Ok(h)
    }

    /// The `i`-th user pass on `input` (see [`crate::custom`]): full screen, into the
    /// alternating custom slots. Reused when its input and shader are unchanged.
    pub fn custom(&mut self, input: Handle, pass: &crate::CustomPass, i: usize) -> Result<Handle, GpuError> {
        let slot = if i.is_multiple_of(2) {
            Slot::Custom0
        } else {
            Slot::Custom1
        };
        let key = key_of(&[input.version, pass.id, i as u64, 0xc057]);
        if let Some(h) = self.lookup(slot, "custom", key) {
            return Ok(h);
        }
        let src = self.graph.image(input);
        let dst = self.graph.slot_image(self.device, slot);
        let bg = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(&pass.name),
            layout: &pass.layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&src.view),
            }],
        });
        let full = [[0, 0, dst.width, dst.height]];
        self.rec.pass("custom", |enc, ts| {
            passes::encode_fullscreen(
                enc,
                &pass.name,
                &pass.pipeline,
                &bg,
                &dst.view,
                wgpu::LoadOp::Load,
                &full,
                ts,
            );
            Ok(())
        })?;
        self.ran("custom");
        Ok(self.graph.commit(slot, key))
    }

    /// True when `h` is the `stylize` input (not a geometry pass output).
    pub fn is_input(&self, h: Handle) -> bool {
        h.slot == Slot::Input
    }

    /// The `stylize` input: `img` written bit-exactly into the `Rgba32Float` input slot
    /// (`id` is its content fingerprint). Not a pass: an upload.
    pub fn input(&mut self, queue: &wgpu::Queue, img: &inkwash_math::image::Image<[f32; 3]>, id: u64) -> Handle {
        let key = key_of(&[id, 0x1a9u64]);
        if let Some(h) = self.graph.cached(Slot::Input, key) {
            return h;
        }
        let dst = self.graph.slot_image(self.device, Slot::Input);
        dst.write_rgb32(queue, img);
        self.graph.commit(Slot::Input, key)
    }

    /// A second given image for a step restricted to itself (the pigment pass's wobbled
    /// image in [`crate::GpuRenderer::run_pass`]): `img` written bit-exactly into the
    /// `Rgba32Float` slot `Given`. Never cached.
    pub fn given(&mut self, queue: &wgpu::Queue, img: &inkwash_math::image::Image<[f32; 3]>) -> Handle {
        let dst = self.graph.slot_image(self.device, Slot::Given);
        dst.write_rgb32(queue, img);
        self.graph.commit(Slot::Given, key_of(&[0x9e1u64]))
    }

    /// The depth for a step restricted to itself ([`crate::GpuRenderer::run_pass_geometry`]):
    /// `depth` written bit-exactly into the depth image that the passes binding `depth` read.
    pub fn given_depth(&mut self, queue: &wgpu::Queue, depth: &inkwash_math::image::Image<f32>) {
        let (img, _) = self.graph.depth_copy_image(self.device);
        let kind = self.graph.depth_copy_kind();
        let mut bytes = Vec::with_capacity(depth.data.len() * kind.texel_bytes() as usize);
        for &z in &depth.data {
            kind.push_texel(z, &mut bytes);
        }
        img.write(queue, &bytes, kind.texel_bytes());
        self.graph.set_depth_copied(None);
        self.depth_source = DepthSource::Given;
    }

    /// The normals for a step restricted to itself ([`crate::GpuRenderer::run_pass_geometry`]):
    /// `normal` written bit-exactly (w = 1) into the G-buffer normal target that the passes
    /// binding `normal` read.
    pub fn given_normal(&mut self, queue: &wgpu::Queue, normal: &inkwash_math::image::Image<[f32; 3]>) {
        let (img, _) = self.graph.gbuffer_images(self.device);
        let texels: Vec<[f32; 4]> = normal.data.iter().map(|n| [n[0], n[1], n[2], 1.0]).collect();
        img.write(queue, bytemuck::cast_slice(&texels), 16);
        self.normals_written = true;
    }

    /// Runs `passes` (post passes of the registry, in order), each on the outputs of its
    /// declared inputs, looked up last-first in `outputs` (which holds the geometry's or the
    /// input's handle under the geometry pass's name, and after the fused kernel its handle
    /// under each of its passes' names); each pass's output is appended. True when a pass
    /// that does not keep white ran or was reused (the output then needs the blank paper
    /// outside the region).
    pub fn steps(
        &mut self,
        outputs: &mut Vec<(&'static str, Handle)>,
        passes: &[&'static Pass],
    ) -> Result<bool, GpuError> {
        let mut lights_outside = false;
        for pass in passes {
            let index = registry::PASSES
                .iter()
                .position(|p| p.name == pass.name)
                .expect("a registered pass");
            let inputs: Vec<Handle> = pass
                .inputs
                .iter()
                .map(|name| {
                    outputs
                        .iter()
                        .rfind(|(n, _)| n == name)
                        .expect("registry: inputs are earlier passes")
                        .1
                })
                .collect();
            let out = self.post_step(index, pass, &inputs)?;
            lights_outside |= !pass.keeps_white && out != inputs[0];
            outputs.push((pass.name, out));
        }
        Ok(lights_outside)
    }

    /// The multipass post chain: every post pass of the registry in order, each on the
    /// outputs of its declared inputs (wobble → edge of the wobbled image → pigment, with the
    /// wobbled image for the white test → paper), as `reference::post_process`.
    pub fn multipass(&mut self, input: Handle) -> Result<PostHandles, GpuError> {
        let mut outputs: Vec<(&'static str, Handle)> = vec![(registry::GEOMETRY.name, input)];
        let all: Vec<&'static Pass> = registry::post_passes().collect();
        let paper_ran = self.steps(&mut outputs, &all)?;
        outputs.remove(0);
        Ok(PostHandles { outputs, paper_ran })
    }

    /// True when every pass of `passes` is skipped as its identity in this frame.
    pub fn all_skipped(&self, passes: &[&'static Pass]) -> bool {
        self.skip_identity && passes.iter().all(|p| p.is_identity(&self.post))
    }
}

/// The effect textures the fused entries sample, with the static factors `factors`.
fn fused_textures<'b>(tex: &'b GpuTextures, factors: Option<&'b GpuImage>) -> fused::FusedTextures<'b> {
    fused::FusedTextures {
        paper: &tex.paper.view,
        turbulence: &tex.turbulence.view,
        normals: &tex.normals.view,
        factors: factors.map(|f| &f.view),
    }
}

/// The bleeding radius of the post parameters `post`, which its pipelines are specialised for
/// (`BLEEDING_R`): `inkwash_math::bleeding::bleeding_radius`, as the shader computes it.
fn bleeding_radius(post: &PostParams<f32>) -> i32 {
    inkwash_math::bleeding::bleeding_radius(post.bleeding)
}
