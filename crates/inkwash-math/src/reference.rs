//! The CPU reference renderer: rasterise, shade, then every post pass, in `f32` or `f64`.
//!
//! It is the oracle for every GPU test and the fallback when there is no adapter. Each
//! step is a function of its inputs that returns its output; a pass whose parameters make
//! it the identity is a plain `if` that returns its input (the GPU frame graph does the
//! same, so the two are comparable pass by pass).

use crate::common::clamp01_3;
use crate::float::Float;
use crate::geometry::{shade_gbuffer, ShadeParams};
use crate::image::Image;
use crate::material::{compose, Materials};
use crate::params::{Params, PigmentSpace};
use crate::pigment::{ObjectFrame, ObjectInputs};
use crate::post::PostParams;
use crate::raster::{rasterize, GBuffer, RasterParams, Triangles};
use crate::registry::{self, CpuFloat, GeometryBuffers, StepArgs};
use crate::texture::ProceduralTextures;

/// The three effect textures converted to float, as the GPU's `textureLoad` of the
/// `R8Unorm` / `Rgba8Unorm` uploads sees them: `byte / 255`.
#[derive(Clone, Debug)]
pub struct Textures<F> {
    /// Grey paper grain (wobble and dispersion).
    pub paper: Image<F>,
    /// Grey Perlin turbulence.
    pub turbulence: Image<F>,
    /// Paper normal map, rgb in \[0,1\].
    pub normals: Image<[F; 3]>,
}

/// `byte / 255` in `F`.
#[inline]
pub fn unorm8<F: Float>(b: u8) -> F {
    F::from_f64(b as f64) / F::from_f64(255.0)
}

impl<F: Float> Textures<F> {
    /// Converts texture bytes (procedural or user PNGs, as uploaded to the GPU).
    /// Precondition: none of the images is empty.
    pub fn from_bytes(paper: &Image<u8>, turbulence: &Image<u8>, normals: &Image<[u8; 4]>) -> Self {
        Textures {
            paper: paper.map(unorm8),
            turbulence: turbulence.map(unorm8),
            normals: normals.map(|n| [unorm8(n[0]), unorm8(n[1]), unorm8(n[2])]),
        }
    }

    /// Converts a set of procedural textures.
    pub fn from_procedural(t: &ProceduralTextures) -> Self {
        Self::from_bytes(&t.paper, &t.turbulence, &t.normals)
    }
}

/// The output of every post pass, in pass order. A skipped pass's image is its input's.
#[derive(Clone, Debug)]
pub struct PostImages<F> {
    /// Each post pass's output, by pass name, in [`registry::PASSES`] order.
    pub images: Vec<(&'static str, Image<[F; 3]>)>,
    /// The last pass's output clamped to \[0,1\]: the final image.
    pub output: Image<[F; 3]>,
    /// Names of the passes that were skipped because their parameters are the identity.
    pub skipped: Vec<&'static str>,
}

impl<F> PostImages<F> {
    /// The output of post pass `name`; for the last pass, the clamped final image (what
    /// `--dump-passes` writes and the GPU's output pass reads back).
    ///
    /// # Panics
    /// If `name` is not a post pass of the registry.
    pub fn get(&self, name: &str) -> &Image<[F; 3]> {
        let i = self
            .images
            .iter()
            .position(|(n, _)| *n == name)
            .unwrap_or_else(|| panic!("{name} is not a post pass"));
        if i + 1 == self.images.len() {
            &self.output
        } else {
            &self.images[i].1
        }
    }
}

/// Runs the post chain on a colour image (the geometry pass's output, or a `stylize` input):
/// every post pass of the registry in order, each on the outputs of its declared inputs
/// (wobble → edge darkening of the wobbled image → turbulence and dispersion, with the
/// wobbled image for the white test → paper lighting), then a final clamp to \[0,1\].
///
/// The pigment noise is in screen space here (an image has no object-space positions; a
/// `stylize` with `pigment_space = object` is the screen form). See [`post_process_with`].
pub fn post_process<F: CpuFloat>(input: &Image<[F; 3]>, tex: &Textures<F>, params: &Params) -> PostImages<F> {
    post_process_with(input, None, None, None, tex, params)
}

/// [`post_process`] with the geometry's object-space positions: when
/// `params.pigment_space` is [`PigmentSpace::Object`] and `object` is given, the passes that
/// bind `object` (the pigment pass: [`crate::pigment::pigment_object`], solid noise on the
/// surface) run their object-space form. `geometry` holds the geometry's depth and normals,
/// which the passes that bind `depth` or `normal` read (the colour bleeding,
/// [`crate::bleeding`]; the dry brush's flying white, [`crate::dry_brush`]); without them
/// (`stylize`) they read depth 0 and normal 0 everywhere. Every other pass is unchanged.
/// `materials` holds the geometry's control buffer and each material slot's parameters
/// ([`crate::material`]): a pass is run once more for each slot that overrides one of its
/// reads, and that run's output replaces the pass's at the slot's pixels.
///
/// Each pass is a plain `if`: a pass whose parameters are its identity returns its first
/// input; otherwise its registered CPU step ([`registry::Pass::cpu`]) runs.
pub fn post_process_with<F: CpuFloat>(
    input: &Image<[F; 3]>,
    object: Option<&ObjectInputs<'_, F>>,
    geometry: Option<&GeometryBuffers<'_, F>>,
    materials: Option<&Materials<'_>>,
    tex: &Textures<F>,
    params: &Params,
) -> PostImages<F> {
    post_chain(input, object, geometry, materials, tex, params, |_| true)
}

/// [`post_process_with`] over the post passes `keep` accepts only (the others are left
/// out, as if absent): `|p| p.fused` is what the fused kernel alone computes.
pub fn post_chain<F: CpuFloat>(
    input: &Image<[F; 3]>,
    object: Option<&ObjectInputs<'_, F>>,
    geometry: Option<&GeometryBuffers<'_, F>>,
    materials: Option<&Materials<'_>>,
    tex: &Textures<F>,
    params: &Params,
    keep: impl Fn(&registry::Pass) -> bool,
) -> PostImages<F> {
    let p = PostParams::<F>::new(params);
    let object = object.filter(|_| params.pigment_space == PigmentSpace::Object);
    let mut skipped = Vec::new();
    let mut images: Vec<(&'static str, Image<[F; 3]>)> = Vec::new();
    for pass in registry::post_passes().filter(|p| keep(p)) {
        let inputs: Vec<&Image<[F; 3]>> = pass
            .inputs
            .iter()
            .map(|name| match images.iter().find(|(n, _)| n == name) {
                Some((_, img)) => img,
                None => input, // the geometry pass's output
            })
            .collect();
        let args = StepArgs {
            inputs,
            tex,
            object,
            geometry,
            post: &p,
        };
        let out = directed_step(pass, &args, params, materials).unwrap_or_else(|| {
            skipped.push(pass.name);
            args.inputs[0].clone()
        });
        images.push((pass.name, out));
    }
    let output = images
        .last()
        .map_or_else(|| input.clone(), |(_, img)| img.clone())
        .map(clamp01_3);
    PostImages {
        images,
        output,
        skipped,
    }
}

/// One post pass of the chain on `args` (its inputs, the textures and geometry, and
/// `args.post`, the sanitised `params`): the plain `if` of the identity skip, else its
/// registered CPU step; then, for each directed material slot that overrides what the pass
/// reads ([`Materials::overriding`]), the pass again at the slot's parameters, composed at
/// the slot's pixels ([`compose`]). `None` when nothing ran: the output is the first input.
///
/// See also: the frame graph's `post_step` in `inkwash-gpu`, its GPU twin.
pub fn directed_step<F: CpuFloat>(
    pass: &registry::Pass,
    args: &StepArgs<'_, F>,
    params: &Params,
    materials: Option<&Materials<'_>>,
) -> Option<Image<[F; 3]>> {
    let run = |post: &PostParams<F>| match pass.cpu {
        Some(cpu) if !pass.is_identity(post) => Some(F::step(&cpu)(&StepArgs {
            inputs: args.inputs.clone(),
            tex: args.tex,
            object: args.object,
            geometry: args.geometry,
            post,
        })),
        _ => None,
    };
    let mut out = run(args.post);
    let mut ran_any = out.is_some();
    for (slot, slot_params) in materials.iter().flat_map(|m| m.overriding(pass, params)) {
        let ran = run(&PostParams::new(slot_params));
        ran_any |= ran.is_some();
        let base = out.get_or_insert_with(|| args.inputs[0].clone());
        let control = materials.expect("a slot comes from materials").control;
        compose(base, ran.as_ref().unwrap_or(args.inputs[0]), control, slot);
    }
    if ran_any {
        out
    } else {
        None
    }
}

/// A whole rendered frame: the geometry buffers, the shaded colour and every post pass.
#[derive(Clone, Debug)]
pub struct Frame<F> {
    /// Rasterised geometry buffers (normals, positions, depth, coverage).
    pub gbuffer: GBuffer<F>,
    /// Geometry pass colour: cel or ink shading on white paper.
    pub geometry: Image<[F; 3]>,
    /// The post passes.
    pub post: PostImages<F>,
}

impl<F: Float> Frame<F> {
    /// The final image.
    pub fn output(&self) -> &Image<[F; 3]> {
        &self.post.output
    }
}

/// The object-space noise frame of `tris` drawn with `raster` under `params`
/// ([`ObjectFrame::new`] of [`crate::raster::mesh_bounds`]); the unit frame at the origin
/// for an empty mesh. The GPU renderer computes exactly this.
pub fn object_frame<F: Float>(tris: &Triangles<'_>, raster: &RasterParams, params: &Params) -> ObjectFrame<F> {
    let (lo, hi) = crate::raster::mesh_bounds(tris).unwrap_or(([0.0; 3], [0.0; 3]));
    let scale = PostParams::<F>::new(params).texture_scale;
    ObjectFrame::new(lo, hi, raster.height, scale, params.seed)
}

/// Renders a frame on the CPU: [`rasterize`], [`shade_gbuffer`], [`post_process_with`]
/// (with the G-buffer's object positions, for `pigment_space = object`). No material
/// overrides: [`render_with_materials`] with none.
pub fn render<F: CpuFloat>(tris: Triangles<'_>, raster: &RasterParams, params: &Params, tex: &Textures<F>) -> Frame<F> {
    render_with_materials(tris, raster, params, &[], tex)
}

/// [`render`] with art direction per material ([`crate::material`]): `materials[s - 1]` are
/// the parameters of the faces whose control slot ([`Triangles::control`]) is `s`. The
/// rasteriser writes the control buffer ([`GBuffer::control`]) and each post pass is run
/// again for the slots that override what it reads. With no slots this is [`render`].
///
/// See also: `GpuRenderer::render_with_materials`, the GPU twin.
pub fn render_with_materials<F: CpuFloat>(
    tris: Triangles<'_>,
    raster: &RasterParams,
    params: &Params,
    materials: &[Params],
    tex: &Textures<F>,
) -> Frame<F> {
    let frame = object_frame(&tris, raster, params);
    let gbuffer = rasterize::<F>(tris, raster);
    let geometry = shade_gbuffer(&gbuffer, &ShadeParams::new(params));
    let object = ObjectInputs {
        position: &gbuffer.object_position,
        covered: &gbuffer.covered,
        frame,
    };
    let buffers = GeometryBuffers {
        depth: &gbuffer.depth,
        normal: &gbuffer.normal,
    };
    let directed = Materials {
        control: &gbuffer.control,
        params: materials,
    };
    let materials = (!materials.is_empty()).then_some(&directed);
    let post = post_process_with(&geometry, Some(&object), Some(&buffers), materials, tex, params);
    Frame {
        gbuffer,
        geometry,
        post,
    }
}

/// Converts a colour in \[0,1\] to 8-bit with round-to-nearest: `floor(clamp(c)·255 + 0.5)`,
/// the Vulkan unorm conversion rule.
#[inline]
pub fn to_unorm8<F: Float>(c: F) -> u8 {
    let v = crate::common::clamp01(c).to_f64() * 255.0 + 0.5;
    v.floor() as u8
}
