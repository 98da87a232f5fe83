//! The post passes (wobble, edge, pigment, paper, fused): one case is a pass run on the GPU
//! (`GpuRenderer::run_pass`, inputs uploaded bit-exactly as `rgba32float`) and through its
//! CPU mirror on identical inputs, compared texel by texel through the [`oracle`].

use std::fmt;

use anyhow::{bail, Result};
use inkwash_gpu::{EdgeNeighbours, FusedKernel, IntermediateFormat, PostPass, Variant};
use inkwash_math::image::Image;
use inkwash_math::post::PostParams;
use inkwash_math::reference::Textures;
use inkwash_math::texture::ProceduralTextures;
use inkwash_math::Params;
use proptest::prelude::*;
use proptest::sample::select;

use super::codec::{Dec, Enc};
use super::gen;
use super::oracle::{self, C3};
use super::value::V;
use super::{Gpu, Mismatch};

/// One post-pass case: everything `run_pass` takes.
#[derive(Clone)]
pub struct PostCase {
    /// The pass.
    pub pass: PostPass,
    /// The intermediate format of the pass's target.
    pub format: IntermediateFormat,
    /// For [`PostPass::Fused`]: which implementation (compute or fragment).
    pub kernel: FusedKernel,
    /// For [`PostPass::Step(&inkwash_math::registry::EDGE)`]: the 4-neighbour measure (`EdgeNeighbours::Four`, the
    /// `EDGE_FOUR` override) instead of the 8-neighbour one.
    pub four: bool,
    /// The input colour image.
    pub input: Image<[f32; 3]>,
    /// The pigment pass's wobbled image (same size); `None` for the other passes.
    pub wobbled: Option<Image<[f32; 3]>>,
    /// The geometry's NDC depth (same size) for a pass that binds `depth` (the colour
    /// bleeding); `None` for the other passes.
    pub depth: Option<Image<f32>>,
    /// The geometry's view-space normals (same size) for a pass that binds `normal` (the dry
    /// brush, whose flying white reads them in the ink style: `params.style`); `None` for
    /// the other passes.
    pub normal: Option<Image<[f32; 3]>>,
    /// The effect textures.
    pub tex: ProceduralTextures,
    /// The parameters (only the post ones vary).
    pub params: Params,
}

/// The name of a post pass as `--pass` spells it.
pub fn pass_name(p: PostPass) -> &'static str {
    p.name()
}

fn fmt_colour(c: [f32; 3]) -> String {
    format!("[{:?}, {:?}, {:?}]", c[0], c[1], c[2])
}

fn fmt_image(f: &mut fmt::Formatter<'_>, name: &str, img: &Image<[f32; 3]>) -> fmt::Result {
    writeln!(f, "  {name}: {}×{}", img.width, img.height)?;
    if img.data.len() <= 64 {
        for y in 0..img.height {
            let row: Vec<String> = (0..img.width).map(|x| fmt_colour(img.get(x, y))).collect();
            writeln!(f, "    row {y}: {}", row.join(" "))?;
        }
    }
    Ok(())
}

fn fmt_grey(img: &Image<u8>) -> String {
    if img.data.len() <= 32 {
        format!("{}×{} {:?}", img.width, img.height, img.data)
    } else {
        format!(
            "{}×{} (fnv {:016x})",
            img.width,
            img.height,
            inkwash_math::texture::fnv1a64(&img.data)
        )
    }
}

impl fmt::Debug for PostCase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = &self.params;
        writeln!(
            f,
            "{} pass, {} target{}{}",
            self.pass.name(),
            self.format.name(),
            if self.pass == PostPass::Fused {
                format!(", {} kernel", self.kernel.name())
            } else {
                String::new()
            },
            if self.four { ", 4-neighbour edge measure" } else { "" }
        )?;
        writeln!(
            f,
            "  params: wobble {:?}{}, edge_threshold {:?}, edge_density {:?}, turbulence_beta {:?}, dispersion_beta {:?}, paper_strength {:?}, paper_light {:?}, texture_scale {:?}",
            p.wobble,
            if p.wobble_centred { " (centred)" } else { "" },
            p.edge_threshold,
            p.edge_density,
            p.turbulence_beta,
            p.dispersion_beta,
            p.paper_strength,
            p.paper_light,
            p.texture_scale
        )?;
        let others: Vec<String> = gen::other_post_params()
            .into_iter()
            .filter_map(|n| {
                let v = inkwash_math::params::ParamKey::from_name(n)?.floats(p);
                Some(match v {
                    [x] => format!("{n} {x:?}"),
                    _ => format!("{n} {v:?}"),
                })
            })
            .collect();
        writeln!(f, "  other params: {}", others.join(", "))?;
        fmt_image(f, "input", &self.input)?;
        if let Some(w) = &self.wobbled {
            fmt_image(f, "wobbled", w)?;
        }
        if let Some(n) = &self.normal {
            fmt_image(f, &format!("normal ({:?} style)", self.params.style), n)?;
        }
        if let Some(d) = &self.depth {
            writeln!(f, "  depth: {}×{}", d.width, d.height)?;
            if d.data.len() <= 64 {
                for y in 0..d.height {
                    let row: Vec<String> = (0..d.width).map(|x| format!("{:?}", d.get(x, y))).collect();
                    writeln!(f, "    row {y}: {}", row.join(" "))?;
                }
            }
        }
        let n = &self.tex.normals;
        writeln!(
            f,
            "  textures: paper {}, turbulence {}, normals {}×{}{}",
            fmt_grey(&self.tex.paper),
            fmt_grey(&self.tex.turbulence),
            n.width,
            n.height,
            if n.data.len() <= 8 {
                format!(" {:?}", n.data)
            } else {
                String::new()
            }
        )
    }
}

fn pass_code(p: PostPass) -> u8 {
    PostPass::all().iter().position(|q| *q == p).unwrap_or(0) as u8
}

fn format_code(f: IntermediateFormat) -> u8 {
    IntermediateFormat::ALL.iter().position(|q| *q == f).unwrap_or(0) as u8
}

fn kernel_code(k: FusedKernel) -> u8 {
    FusedKernel::ALL.iter().position(|q| *q == k).unwrap_or(0) as u8
}

fn enc_image(e: &mut Enc, img: &Image<[f32; 3]>) {
    e.u32(img.width);
    e.u32(img.height);
    for c in &img.data {
        for v in c {
            e.f32(*v);
        }
    }
}

fn dec_image(d: &mut Dec) -> Result<Image<[f32; 3]>> {
    let (w, h) = (d.u32()?, d.u32()?);
    if w == 0 || h == 0 || w > 4096 || h > 4096 {
        bail!("replay token: bad image size {w}×{h}");
    }
    let mut data = Vec::with_capacity((w * h) as usize);
    for _ in 0..w * h {
        data.push([d.f32()?, d.f32()?, d.f32()?]);
    }
    Ok(Image {
        width: w,
        height: h,
        data,
    })
}

fn enc_bytes_image<T: Copy>(e: &mut Enc, img: &Image<T>, bytes: &[u8]) {
    e.u32(img.width);
    e.u32(img.height);
    e.bytes(bytes);
}

impl PostCase {
    /// The replay token.
    pub fn encode(&self) -> String {
        let mut e = Enc::default();
        e.u8(format_code(self.format));
        e.u8(kernel_code(self.kernel));
        enc_image(&mut e, &self.input);
        match &self.wobbled {
            Some(w) => {
                e.u8(1);
                enc_image(&mut e, w);
            }
            None => e.u8(0),
        }
        // The depth, only in the tokens of a pass that binds it (older tokens stay valid).
        if binds_depth(self.pass) {
            let d = self.depth.as_ref().expect("a depth case has a depth");
            e.u32(d.width);
            e.u32(d.height);
            for v in &d.data {
                e.f32(*v);
            }
        }
        // The style and the normals, only in the tokens of a pass that binds them.
        if binds_normal(self.pass) {
            e.u8(u8::from(self.params.style == inkwash_math::params::Style::Ink));
            enc_image(&mut e, self.normal.as_ref().expect("a normal case has normals"));
        }
        enc_bytes_image(&mut e, &self.tex.paper, &self.tex.paper.data);
        enc_bytes_image(&mut e, &self.tex.turbulence, &self.tex.turbulence.data);
        enc_bytes_image(&mut e, &self.tex.normals, self.tex.normals.data.as_flattened());
        let p = &self.params;
        for v in [
            p.wobble,
            p.edge_threshold,
            p.edge_density,
            p.turbulence_beta,
            p.dispersion_beta,
            p.paper_strength,
            p.paper_light[0],
            p.paper_light[1],
            p.paper_light[2],
            p.texture_scale,
        ] {
            e.f32(v);
        }
        e.u8(u8::from(p.wobble_centred));
        e.u8(u8::from(self.four));
        // The other post parameters (gen::other_post_params) as name and value, so that a
        // token stays valid when the table gains one.
        for name in gen::other_post_params() {
            let key = inkwash_math::params::ParamKey::from_name(name).expect("a parameter");
            e.bytes(name.as_bytes());
            for &v in key.floats(p) {
                e.f32(v);
            }
        }
        let _ = pass_code(self.pass);
        e.token(self.pass.name())
    }

    /// Smaller variants of the case for the final greedy crop: the top-left part of the
    /// images (pixel coordinates, hence texture positions, unchanged).
    pub fn reductions(&self) -> Vec<PostCase> {
        let (w, h) = (self.input.width, self.input.height);
        let mut sizes = vec![(w.div_ceil(2), h), (w, h.div_ceil(2)), (w - 1, h), (w, h - 1)];
        sizes.retain(|&(a, b)| a >= 1 && b >= 1 && (a, b) != (w, h));
        sizes.dedup();
        let crop = |img: &Image<[f32; 3]>, a: u32, b: u32| Image::from_fn(a, b, |x, y| img.get(x, y));
        sizes
            .into_iter()
            .map(|(a, b)| PostCase {
                input: crop(&self.input, a, b),
                wobbled: self.wobbled.as_ref().map(|wb| crop(wb, a, b)),
                depth: self.depth.as_ref().map(|d| Image::from_fn(a, b, |x, y| d.get(x, y))),
                normal: self.normal.as_ref().map(|n| crop(n, a, b)),
                ..self.clone()
            })
            .collect()
    }

    /// Reads a token written by [`PostCase::encode`] for `pass`.
    pub fn decode(pass: PostPass, d: &mut Dec) -> Result<PostCase> {
        let format = *IntermediateFormat::ALL
            .get(d.u8()? as usize)
            .ok_or_else(|| anyhow::anyhow!("replay token: bad format"))?;
        let kernel = *FusedKernel::ALL
            .get(d.u8()? as usize)
            .ok_or_else(|| anyhow::anyhow!("replay token: bad kernel"))?;
        let input = dec_image(d)?;
        let wobbled = if d.u8()? == 1 { Some(dec_image(d)?) } else { None };
        let depth = if binds_depth(pass) {
            let (w, h) = (d.u32()?, d.u32()?);
            if (w, h) != (input.width, input.height) {
                bail!(
                    "replay token: depth is {w}×{h}, the input {}×{}",
                    input.width,
                    input.height
                );
            }
            let mut data = Vec::with_capacity((w * h) as usize);
            for _ in 0..w * h {
                data.push(d.f32()?);
            }
            Some(Image {
                width: w,
                height: h,
                data,
            })
        } else {
            None
        };
        let (ink, normal) = if binds_normal(pass) {
            let ink = d.u8()? == 1;
            let n = dec_image(d)?;
            if (n.width, n.height) != (input.width, input.height) {
                bail!(
                    "replay token: normals are {}×{}, the input {}×{}",
                    n.width,
                    n.height,
                    input.width,
                    input.height
                );
            }
            (ink, Some(n))
        } else {
            (false, None)
        };
        let grey = |d: &mut Dec| -> Result<Image<u8>> {
            let (w, h) = (d.u32()?, d.u32()?);
            let data = d.bytes()?;
            if data.len() != (w * h) as usize || data.is_empty() {
                bail!("replay token: bad texture");
            }
            Ok(Image {
                width: w,
                height: h,
                data,
            })
        };
        let paper = grey(d)?;
        let turbulence = grey(d)?;
        let (nw, nh) = (d.u32()?, d.u32()?);
        let nb = d.bytes()?;
        if nb.len() != (nw * nh * 4) as usize || nb.is_empty() {
            bail!("replay token: bad normal map");
        }
        let normals = Image {
            width: nw,
            height: nh,
            data: nb.chunks_exact(4).map(|c| [c[0], c[1], c[2], c[3]]).collect(),
        };
        let mut v = [0f32; 10];
        for x in &mut v {
            *x = d.f32()?;
        }
        let centred = d.u8()? == 1;
        let four = d.u8()? == 1;
        // The other post parameters by name (those a token does not name keep their
        // defaults; a token made before they existed ends here).
        let names = gen::other_post_params();
        let mut others: Vec<f32> = names
            .iter()
            .flat_map(|n| {
                let key = inkwash_math::params::ParamKey::from_name(n).expect("a parameter");
                key.floats(&Params::default()).to_vec()
            })
            .collect();
        while !d.at_end() {
            let name = String::from_utf8(d.bytes()?)?;
            let at = gen::other_offset(&name)
                .ok_or_else(|| anyhow::anyhow!("replay token: unknown post parameter {name:?}"))?;
            for x in &mut others[at..at + gen::other_len(&name)] {
                *x = d.f32()?;
            }
        }
        d.finish()?;
        Ok(PostCase {
            pass,
            format,
            kernel,
            four,
            input,
            wobbled,
            depth,
            normal,
            tex: ProceduralTextures {
                paper,
                turbulence,
                normals,
            },
            params: with_style(
                with_post(
                    &gen::Post {
                        wobble: v[0],
                        centred,
                        threshold: v[1],
                        density: v[2],
                        turbulence: v[3],
                        dispersion: v[4],
                        strength: v[5],
                        light: [v[6], v[7], v[8]],
                        scale: v[9],
                        others,
                    },
                    None,
                ),
                ink,
            ),
        })
    }
}

/// `params` in the ink style when `ink` (the only style a post pass reads: the dry brush's
/// flying white).
fn with_style(mut params: Params, ink: bool) -> Params {
    if ink {
        params.style = inkwash_math::params::Style::Ink;
    }
    params
}

/// `Params::default()` with the post parameters of `p` (and `threshold` instead of
/// `p.threshold` when given).
pub fn with_post(p: &gen::Post, threshold: Option<f32>) -> Params {
    let mut params = Params {
        wobble: p.wobble,
        wobble_centred: p.centred,
        edge_threshold: threshold.unwrap_or(p.threshold),
        edge_density: p.density,
        turbulence_beta: p.turbulence,
        dispersion_beta: p.dispersion,
        paper_strength: p.strength,
        paper_light: p.light,
        texture_scale: p.scale,
        ..Params::default()
    };
    let mut values = p.others.iter().copied();
    for name in gen::other_post_params() {
        if p.others.is_empty() {
            break;
        }
        let key = inkwash_math::params::ParamKey::from_name(name).expect("a parameter");
        match key.value_mut(&mut params) {
            inkwash_math::params::ParamMut::F32(x) => *x = values.next().expect("a value per component"),
            inkwash_math::params::ParamMut::Vec3(x) => {
                for c in x {
                    *c = values.next().expect("a value per component");
                }
            }
            _ => {}
        }
    }
    params
}

/// The cases of `pass` on the given formats.
pub fn strategy(pass: PostPass, formats: Vec<IntermediateFormat>) -> BoxedStrategy<PostCase> {
    strategy_with(pass, formats, FusedKernel::ALL.to_vec())
}

/// [`strategy`] with the fused pass's kernels restricted to `kernels` (`--deep` runs each
/// kernel × format on its own); the other passes ignore it.
pub fn strategy_with(
    pass: PostPass,
    formats: Vec<IntermediateFormat>,
    kernels: Vec<FusedKernel>,
) -> BoxedStrategy<PostCase> {
    let kernels = if pass == PostPass::Fused {
        kernels
    } else {
        vec![FusedKernel::default()]
    };
    // The parameters the pass reads (for the fused kernel: its passes').
    let reads: &'static [&'static str] = match pass.registered() {
        Some(p) => p.reads,
        None => &[],
    };
    (select(formats), select(kernels))
        .prop_flat_map(|(format, kernel)| {
            let float = format != IntermediateFormat::Rgba8Unorm;
            (Just(format), Just(kernel), gen::image(float))
        })
        .prop_flat_map(move |(format, kernel, input)| {
            let n = input.data.len();
            let float = format != IntermediateFormat::Rgba8Unorm;
            (
                Just((format, kernel, input)),
                (gen::textures(), gen::post(), gen::others_for(reads)),
                // The pigment pass's wobbled image ([`gen::wobbled`]).
                gen::white_mask(n, float),
                // A threshold at an actual edge measure of the image (± 2 ULP), sometimes.
                (0..n, -2i32..=2, 0u8..4),
            )
        })
        .prop_map(
            move |((format, kernel, mut input), (tex, mut post, others), wmask, (i, ulps, pick))| {
                post.others = others;
                // Gaps and overlaps: a seam at (± 2 ULP) its threshold in a quarter of the
                // cases (from values already drawn, so the other passes' cases stay as they were).
                if pass == PostPass::Step(&inkwash_math::registry::GAPS_OVERLAPS) && pick == 1 {
                    gen::seam_at_threshold(&mut input, i, ulps);
                }
                // Colour bleeding: a radius past its 24 px cap in a quarter of the cases (from
                // values already drawn), so that the cap is seen.
                if pass == PostPass::Step(&inkwash_math::registry::BLEEDING) && pick == 3 {
                    gen::set_other(&mut post.others, "bleeding", 24.0 + (i % 25) as f32 + 0.5);
                }
                // The 4-neighbour measure for 2 in 5 edge cases (from a value already drawn, so
                // that the other passes' cases stay as they were).
                let four = pass == PostPass::Step(&inkwash_math::registry::EDGE) && ulps % 2 != 0;
                // The fused kernels have separate paths for a wobble that is the identity
                // (`fs_after_input` of the split kernel): half the fused cases take them.
                if pass == PostPass::Fused && ulps >= 0 && post.wobble != 0.0 && i % 2 == 0 {
                    post.wobble = 0.0;
                }
                // A threshold at (± 2 ULP) an edge measure of the input: in a quarter of the
                // cases, and in half the fused ones with the wobble off (where the measure is
                // the input's), whose neighbourhood loads are only seen through the decision.
                let near = pick == 0 || (pass == PostPass::Fused && post.wobble == 0.0 && pick == 1);
                let threshold = near.then(|| {
                    if four {
                        gen::near_measure4(&input, i, ulps)
                    } else {
                        gen::near_measure(&input, i, ulps)
                    }
                });
                let wobbled =
                    (pass == PostPass::Step(&inkwash_math::registry::PIGMENT)).then(|| gen::wobbled(&input, &wmask));
                // The depth from the same mask (so the other passes' cases stay as they were).
                let depth = binds_depth(pass).then(|| gen::depth(&input, &wmask));
                // The normals from it too, and the ink style in half the cases (the flying
                // white), from a value already drawn.
                let normal = binds_normal(pass).then(|| gen::normals(&input, &wmask));
                let ink = binds_normal(pass) && i % 2 == 1;
                PostCase {
                    pass,
                    format,
                    kernel,
                    four,
                    input,
                    wobbled,
                    depth,
                    normal,
                    tex,
                    params: with_style(with_post(&post, threshold), ink),
                }
            },
        )
        .boxed()
}

/// True when `pass` binds the geometry's depth (its cases carry one).
fn binds_depth(pass: PostPass) -> bool {
    matches!(pass, PostPass::Step(p) if p.binds.contains(&"depth"))
}

/// True when `pass` binds the geometry's normals (its cases carry them, and a style).
fn binds_normal(pass: PostPass) -> bool {
    matches!(pass, PostPass::Step(p) if p.binds.contains(&"normal"))
}

/// The CPU mirror of the case's pass in `F`, as `run_pass` defines its output: the pass's
/// whole-image function, or for fused `post_process` before its final clamp.
fn mirror<F: inkwash_math::registry::CpuFloat>(case: &PostCase) -> Image<[F; 3]> {
    let conv = |img: &Image<[f32; 3]>| img.map(|c| c.map(F::from_f32));
    let input = conv(&case.input);
    let tex = Textures::<F>::from_procedural(&case.tex);
    let p = PostParams::<F>::new(&case.params);
    match case.pass {
        PostPass::Step(pass) if pass.name == "edge" && case.four => edge4(&input, &p),
        PostPass::Step(pass) => {
            // The pass's registered CPU step, on the case's inputs: the input, and for a
            // second declared input (the pigment's wobbled image) the case's image.
            let second = conv(case.wobbled.as_ref().unwrap_or(&case.input));
            let inputs = [&input, &second][..pass.inputs.len()].to_vec();
            let cpu = pass.cpu.expect("a post pass has a CPU step");
            // The case's depth and normals (a 1×1 zero image for the one it lacks, as the
            // GPU's placeholder).
            let depth = case
                .depth
                .as_ref()
                .map_or_else(|| Image::filled(1, 1, F::ZERO), |d| d.map(F::from_f32));
            let normal = case
                .normal
                .as_ref()
                .map_or_else(|| Image::filled(1, 1, [F::ZERO; 3]), |n| n.map(|c| c.map(F::from_f32)));
            let buffers = inkwash_math::registry::GeometryBuffers {
                depth: &depth,
                normal: &normal,
            };
            let geometry = (case.depth.is_some() || case.normal.is_some()).then_some(&buffers);
            let args = inkwash_math::registry::StepArgs {
                inputs,
                tex: &tex,
                object: None,
                geometry,
                post: &p,
            };
            F::step(&cpu)(&args)
        }
        PostPass::Fused => {
            let mut post =
                inkwash_math::reference::post_chain(&input, None, None, None, &tex, &case.params, |p| p.fused);
            // post_process clamps at the end; the fused pass leaves that to the output
            // conversion: the last pass's unclamped image.
            post.images.pop().expect("post passes").1
        }
    }
}

/// The 4-neighbour edge measure of a 3×3 neighbourhood of intensities, as the `EDGE_FOUR`
/// branch of `edge_measure` in `shaders/common.wgsl` computes it: the mean of
/// |I_n − I_centre| over up, left, right, down, in that order. (The CPU reference has only
/// the 8-neighbour measure; this is the mirror of the approximation.)
pub fn edge_measure4<F: inkwash_math::Float>(n: [[F; 3]; 3]) -> F {
    use inkwash_math::common::clamp01;
    let centre = clamp01(n[1][1]);
    let up = (clamp01(n[0][1]) - centre).abs();
    let left = (clamp01(n[1][0]) - centre).abs();
    let right = (clamp01(n[1][2]) - centre).abs();
    let down = (clamp01(n[2][1]) - centre).abs();
    (up + left + right + down) / F::from_f64(4.0)
}

/// Edge darkening with [`edge_measure4`] (otherwise `inkwash_math::edge::edge`).
fn edge4<F: inkwash_math::Float>(input: &Image<[F; 3]>, p: &PostParams<F>) -> Image<[F; 3]> {
    Image::from_fn(input.width, input.height, |x, y| {
        let mut n = [[F::ZERO; 3]; 3];
        for dy in -1i32..=1 {
            for dx in -1i32..=1 {
                n[(dy + 1) as usize][(dx + 1) as usize] =
                    inkwash_math::intensity(input.load_clamped(x as i32 + dx, y as i32 + dy));
            }
        }
        let c = input.get(x, y);
        if edge_measure4(n) > p.edge_threshold {
            inkwash_math::common::darken3(c, p.edge_density)
        } else {
            c
        }
    })
}

impl PostCase {
    /// The kind of case, for the per-kind counts: its intermediate format, and for the fused
    /// pass its kernel too (`split/rgba16float`).
    pub fn kind(&self) -> String {
        if self.pass == PostPass::Fused {
            format!("{}/{}", self.kernel.name(), self.format.name())
        } else {
            self.format.name().to_string()
        }
    }
}

/// Runs one case and compares: `Ok(texels compared)` or the mismatches.
pub fn check(gpu: &mut Gpu, case: &PostCase) -> Result<usize, Mismatch> {
    let edge = if case.four {
        EdgeNeighbours::Four
    } else {
        EdgeNeighbours::Eight
    };
    let r = gpu
        .renderer_full(case.format, Variant::Multipass, case.kernel, edge)
        .map_err(|e| Mismatch::error(format!("renderer: {e:#}")))?;
    let out = if case.depth.is_some() || case.normal.is_some() {
        r.run_pass_geometry(
            case.pass,
            &case.input,
            case.depth.as_ref(),
            case.normal.as_ref(),
            &case.params,
            &case.tex,
        )
    } else {
        r.run_pass(case.pass, &case.input, case.wobbled.as_ref(), &case.params, &case.tex)
    }
    .map_err(|e| Mismatch::error(format!("run_pass: {e}")))?;
    judge(case, Some(&out))
}

/// The oracle self-test of one case, on the CPU alone (`cargo xtask prop --oracle-only`):
/// the oracle must admit the f32 and the f64 mirror at every texel.
pub fn oracle_check(_: &mut (), case: &PostCase) -> Result<usize, Mismatch> {
    judge(case, None)
}

/// True when one of the candidate boxes `cands` admits `v` as an exact f32 result.
fn admits(cands: &[C3], v: [f32; 3]) -> bool {
    cands
        .iter()
        .any(|c| (0..3).all(|k| super::value::accepts(&c[k], IntermediateFormat::Rgba32Float, v[k])))
}

/// Judges one case: the oracle must admit the f32 and the f64 mirror (rounded to f32) at
/// every texel, and the GPU's output `out`, when given, must be within the acceptance.
fn judge(case: &PostCase, out: Option<&inkwash_gpu::readback::PassBuffer>) -> Result<usize, Mismatch> {
    let m32 = mirror::<f32>(case);
    let m64 = mirror::<f64>(case);
    let tex32 = Textures::<f32>::from_procedural(&case.tex);
    let tex = oracle::Tex {
        paper: &tex32.paper,
        turbulence: &tex32.turbulence,
        normals: &tex32.normals,
    };
    let p = PostParams::<f32>::new(&case.params);
    let opass = match case.pass {
        PostPass::Step(pass) => oracle::Pass::of(
            pass.name,
            case.four,
            case.wobbled.as_ref().unwrap_or(&case.input),
            case.depth.as_ref(),
            case.normal.as_ref(),
            &m32,
            &m64,
        ),
        PostPass::Fused => oracle::Pass::Fused,
    };
    let cands = oracle::expected(&opass, &case.input, &tex, &p);
    // With every pass of the fused chain at its identity the kernel is skipped, as
    // post_process skips it, and its output is its input itself: here the bit-exact
    // Rgba32Float upload, never converted to the case's target format.
    let skipped = case.pass == PostPass::Fused
        && inkwash_math::registry::enabled_bits(&p) & inkwash_math::registry::fused_bits() == 0;
    let stored = if skipped {
        IntermediateFormat::Rgba32Float
    } else {
        case.format
    };
    let mut mm = Mismatch::default();
    for y in 0..case.input.height {
        for x in 0..case.input.width {
            let e32 = m32.get(x, y);
            let e64 = m64.get(x, y);
            let mut all: Vec<C3> = cands[(y * case.input.width + x) as usize].clone();
            let texel = |gpu3: [f32; 3], all: &[C3], format| {
                super::Texel::new(x, y, case.input.get(x, y), e32, e64, all, gpu3, format)
            };
            // The oracle must admit both mirrors (two conforming evaluations, the f64 one
            // rounded once to f32).
            if !admits(&all, e32) {
                mm.oracle.push(texel(e32, &all, IntermediateFormat::Rgba32Float));
            }
            if !admits(&all, e64.map(|v| v as f32)) {
                mm.oracle64.push(texel(e32, &all, IntermediateFormat::Rgba32Float));
            }
            let Some(out) = out else { continue };
            let g = out.get(x, y);
            let gpu3 = [g[0], g[1], g[2]];
            mm.require_opaque(x, y, &"the output", g[3]);
            let n = all.len();
            all.push(e32.map(|v| V::exact(f64::from(v))));
            all.push(e64.map(V::exact));
            let ok = all
                .iter()
                .any(|c| (0..3).all(|k| super::value::accepts(&c[k], stored, gpu3[k])));
            if !ok {
                mm.texels.push(texel(gpu3, &all[..n], stored));
            }
        }
    }
    mm.total = case.input.data.len();
    if mm.is_empty() {
        Ok(case.input.data.len())
    } else {
        Err(mm)
    }
}
