//! The object-space pigment pass (`pigment-object`: `fs_object` of `pigment.wgsl`,
//! `--pigment-space object`): one case is the pass on a random image, wobbled image,
//! object-position image (some pixels uncovered, positions up to ±1e30, NaN) and noise frame
//! (`GpuRenderer::run_pigment_object`), against its CPU mirror
//! `inkwash_math::pigment::pigment_object` on identical inputs.
//!
//! Acceptance per texel: the hull of the mirror evaluated with each noise grey moved by
//! ±[`NOISE_SLACK`] (the solid noise is integer hashing, exact, plus f32 sums of products
//! that the GPU may contract into FMAs; 1e-5 is 80 ULP at 1), and with denormal inputs and
//! intermediate results flushed to zero or not (GPUs may flush), widened by 16 ULP, snapped
//! to the intermediate format by [`value::accepts`]; the f32 and f64 mirror outputs are
//! always accepted too.

use std::fmt;

use anyhow::Result;
use inkwash_gpu::{FusedKernel, IntermediateFormat};
use inkwash_math::common::{darken3, density, is_white};
use inkwash_math::image::Image;
use inkwash_math::params::PigmentSpace;
use inkwash_math::pigment::{
    dispersion_noise, object_texel_position, pigment_object, turbulence_noise, ObjectFrame, ObjectInputs,
};
use inkwash_math::post::PostParams;
use inkwash_math::Params;
use proptest::prelude::*;
use proptest::sample::select;

use super::codec::{Dec, Enc};
use super::gen;
use super::oracle::C3;
use super::value::{self, V};
use super::{Gpu, Mismatch};

/// How far the GPU's noise grey may be from the f32 mirror's (see the module docs).
pub const NOISE_SLACK: f32 = 1e-5;

/// One case.
#[derive(Clone)]
pub struct ObjectCase {
    /// Target format.
    pub format: IntermediateFormat,
    /// The edge output.
    pub input: Image<[f32; 3]>,
    /// The wobbled image.
    pub wobbled: Image<[f32; 3]>,
    /// Object position (xyz) and coverage (w ≠ 0).
    pub object: Image<[f32; 4]>,
    /// Bounding box and image height of the frame.
    pub lo: [f32; 3],
    /// Bounding box.
    pub hi: [f32; 3],
    /// Frame height.
    pub height: u32,
    /// Parameters (β, texture scale, seed vary).
    pub params: Params,
}

impl fmt::Debug for ObjectCase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = &self.params;
        writeln!(
            f,
            "pigment-object pass, {} target, {}×{}",
            self.format.name(),
            self.input.width,
            self.input.height
        )?;
        writeln!(
            f,
            "  turbulence_beta {:?} dispersion_beta {:?} texture_scale {:?} seed {}",
            p.turbulence_beta, p.dispersion_beta, p.texture_scale, p.seed
        )?;
        writeln!(f, "  frame box {:?}..{:?} height {}", self.lo, self.hi, self.height)?;
        if self.input.data.len() <= 16 {
            for (i, ((c, w), o)) in self
                .input
                .data
                .iter()
                .zip(&self.wobbled.data)
                .zip(&self.object.data)
                .enumerate()
            {
                writeln!(f, "  texel {i}: input {c:?} wobbled {w:?} object {o:?}")?;
            }
        }
        Ok(())
    }
}

fn position() -> BoxedStrategy<f32> {
    prop_oneof![
        8 => -3.0f32..3.0,
        1 => -1e4f32..1e4,
        1 => gen::channel(true),
    ]
    .boxed()
}

/// Object-space pigment parameters with the case's β's, texture scale and seed.
fn object_params(turbulence_beta: f32, dispersion_beta: f32, texture_scale: f32, seed: u64) -> Params {
    Params {
        turbulence_beta,
        dispersion_beta,
        texture_scale,
        seed,
        pigment_space: PigmentSpace::Object,
        ..Params::default()
    }
}

/// The cases on the given formats.
pub fn strategy(formats: Vec<IntermediateFormat>) -> BoxedStrategy<ObjectCase> {
    (select(formats), gen::size())
        .prop_flat_map(|(format, (w, h))| {
            let float = format != IntermediateFormat::Rgba8Unorm;
            let n = (w * h) as usize;
            (
                Just(format),
                gen::image_of(w, h, float),
                gen::white_mask(n, float),
                proptest::collection::vec((position(), position(), position(), 0u8..6), n),
                (gen::beta(), gen::beta(), gen::texture_scale(), any::<u64>()),
                (
                    [-2.0f32..0.0, -2.0f32..0.0, -2.0f32..0.0],
                    [0.0f32..2.0, 0.0f32..2.0, 0.0f32..2.0],
                    1u32..2000,
                ),
            )
        })
        .prop_map(|(format, input, wmask, obj, (tb, db, scale, seed), (lo, hi, height))| {
            let (w, h) = (input.width, input.height);
            let wobbled = gen::wobbled(&input, &wmask);
            let object = Image {
                width: w,
                height: h,
                data: obj
                    .iter()
                    .map(|&(x, y, z, c)| [x, y, z, if c == 0 { 0.0 } else { 1.0 }])
                    .collect(),
            };
            let params = object_params(tb, db, scale, seed);
            ObjectCase {
                format,
                input,
                wobbled,
                object,
                lo,
                hi,
                height,
                params,
            }
        })
        .boxed()
}

impl ObjectCase {
    fn frame<F: inkwash_math::Float>(&self) -> ObjectFrame<F> {
        let scale = PostParams::<F>::new(&self.params).texture_scale;
        ObjectFrame::new(self.lo, self.hi, self.height, scale, self.params.seed)
    }

    fn mirror<F: inkwash_math::Float>(&self) -> Image<[F; 3]> {
        let conv = |img: &Image<[f32; 3]>| img.map(|c| c.map(F::from_f32));
        let position = self.object.map(|o| [o[0], o[1], o[2]].map(F::from_f32));
        let covered = self.object.map(|o| o[3] != 0.0);
        let o = ObjectInputs {
            position: &position,
            covered: &covered,
            frame: self.frame::<F>(),
        };
        pigment_object(
            &conv(&self.input),
            &conv(&self.wobbled),
            &o,
            &PostParams::<F>::new(&self.params),
        )
    }

    /// The replay token.
    pub fn encode(&self) -> String {
        let mut e = Enc::default();
        e.u8(IntermediateFormat::ALL
            .iter()
            .position(|f| *f == self.format)
            .unwrap_or(0) as u8);
        e.u32(self.input.width);
        e.u32(self.input.height);
        for ((c, w), o) in self.input.data.iter().zip(&self.wobbled.data).zip(&self.object.data) {
            c.iter().chain(w).chain(o).for_each(|&v| e.f32(v));
        }
        self.lo.iter().chain(&self.hi).for_each(|&v| e.f32(v));
        e.u32(self.height);
        let p = &self.params;
        [p.turbulence_beta, p.dispersion_beta, p.texture_scale]
            .iter()
            .for_each(|&v| e.f32(v));
        e.f64(f64::from_bits(p.seed));
        e.token("pigment-object")
    }

    /// Reads a case written by [`ObjectCase::encode`].
    pub fn decode(d: &mut Dec) -> Result<ObjectCase> {
        let format = IntermediateFormat::ALL[usize::from(d.u8()?).min(2)];
        let (w, h) = (d.u32()?, d.u32()?);
        anyhow::ensure!(w >= 1 && h >= 1 && w * h <= 1 << 16, "implausible size {w}×{h}");
        let (mut input, mut wobbled, mut object) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..w * h {
            input.push([d.f32()?, d.f32()?, d.f32()?]);
            wobbled.push([d.f32()?, d.f32()?, d.f32()?]);
            object.push([d.f32()?, d.f32()?, d.f32()?, d.f32()?]);
        }
        let lo = [d.f32()?, d.f32()?, d.f32()?];
        let hi = [d.f32()?, d.f32()?, d.f32()?];
        let height = d.u32()?;
        let (tb, db, scale) = (d.f32()?, d.f32()?, d.f32()?);
        let seed = d.f64()?.to_bits();
        d.finish()?;
        let img = |data| Image {
            width: w,
            height: h,
            data,
        };
        Ok(ObjectCase {
            format,
            input: img(input),
            wobbled: img(wobbled),
            object: Image {
                width: w,
                height: h,
                data: object,
            },
            lo,
            hi,
            height,
            params: object_params(tb, db, scale, seed),
        })
    }

    /// Smaller cases (none: the generator's sizes are already small).
    pub fn reductions(&self) -> Vec<ObjectCase> {
        Vec::new()
    }
}

/// The acceptance hull of one texel (see the module docs).
fn accepted(case: &ObjectCase, x: u32, y: u32, p: &PostParams<f32>, frame: &ObjectFrame<f32>) -> [V; 3] {
    let c = case.input.get(x, y);
    if is_white(case.wobbled.get(x, y)) {
        return c.map(|v| V::exact(f64::from(v)));
    }
    let o = case.object.get(x, y);
    let (turb, grain) = if o[3] != 0.0 {
        let t = object_texel_position([o[0], o[1], o[2]], frame);
        (
            turbulence_noise(t, frame.turbulence_seed),
            dispersion_noise(t, frame.dispersion_seed),
        )
    } else {
        (0.5, 0.5)
    };
    let slack = if o[3] != 0.0 { NOISE_SLACK } else { 0.0 };
    // The GPU may flush denormal inputs (and results) to zero.
    let flushed = c.map(|v| if v.abs() < f32::MIN_POSITIVE { 0.0 } else { v });
    let mut hull = [V::EMPTY; 3];
    for c in [c, flushed] {
        for dt in [-slack, 0.0, slack] {
            for dg in [-slack, 0.0, slack] {
                let c1 = darken3(c, density(turb + dt, p.turbulence_beta));
                let c1 = [c1, c1.map(|v| if v.abs() < f32::MIN_POSITIVE { 0.0 } else { v })];
                for c1 in c1 {
                    let c2 = darken3(c1, density(grain + dg, p.dispersion_beta));
                    for k in 0..3 {
                        hull[k] = hull[k].join(V::exact(f64::from(c2[k])));
                    }
                }
            }
        }
    }
    hull.map(|v| v.widen_rel(16.0, 1.0))
}

/// Runs one case and compares: `Ok(texels compared)` or the mismatches.
pub fn check(gpu: &mut Gpu, case: &ObjectCase) -> Result<usize, Mismatch> {
    let r = gpu
        .renderer(case.format, FusedKernel::default())
        .map_err(|e| Mismatch::error(format!("renderer: {e:#}")))?;
    let frame = case.frame::<f32>();
    let tex = inkwash_math::texture::ProceduralTextures::generate(1, 1, 1);
    let out = r
        .run_pigment_object(
            &case.input,
            Some(&case.wobbled),
            &case.object,
            &frame,
            &case.params,
            &tex,
        )
        .map_err(|e| Mismatch::error(format!("run_pigment_object: {e}")))?;
    judge(case, Some(&out))
}

/// The oracle self-test of one case, on the CPU alone (`cargo xtask prop --oracle-only`):
/// the hull must admit the f32 and the f64 mirror at every texel.
pub fn oracle_check(_: &mut (), case: &ObjectCase) -> Result<usize, Mismatch> {
    judge(case, None)
}

/// Judges one case: with the GPU's output `out`, it must be within the hull or equal to a
/// mirror; without (the self-test), the hull must admit the f32 and the f64 mirror (rounded
/// to f32) at every texel. The GPU check does not ask the hull to admit the mirrors: it does
/// not admit the f64 one (a known failure, see `KNOWN_ORACLE_FAILURES` in
/// `xtask/tests/prop.rs`), and a GPU equal to either mirror passes anyway.
fn judge(case: &ObjectCase, out: Option<&inkwash_gpu::readback::PassBuffer>) -> Result<usize, Mismatch> {
    let frame = case.frame::<f32>();
    let m32 = case.mirror::<f32>();
    let m64 = case.mirror::<f64>();
    let p = PostParams::<f32>::new(&case.params);
    let f32_ok =
        |hull: &C3, v: [f32; 3]| (0..3).all(|k| value::accepts(&hull[k], IntermediateFormat::Rgba32Float, v[k]));
    let mut mm = Mismatch::default();
    for y in 0..case.input.height {
        for x in 0..case.input.width {
            let (e32, e64) = (m32.get(x, y), m64.get(x, y));
            let hull = accepted(case, x, y, &p, &frame);
            let texel =
                |gpu3: [f32; 3], format| super::Texel::new(x, y, case.input.get(x, y), e32, e64, &[hull], gpu3, format);
            let Some(out) = out else {
                if !f32_ok(&hull, e32) {
                    mm.oracle.push(texel(e32, IntermediateFormat::Rgba32Float));
                }
                if !f32_ok(&hull, e64.map(|v| v as f32)) {
                    mm.oracle64.push(texel(e32, IntermediateFormat::Rgba32Float));
                }
                continue;
            };
            let g = out.get(x, y);
            let gpu3 = [g[0], g[1], g[2]];
            let all = [hull, e32.map(|v| V::exact(f64::from(v))), e64.map(V::exact)];
            if !all
                .iter()
                .any(|c| (0..3).all(|k| value::accepts(&c[k], case.format, gpu3[k])))
            {
                mm.texels.push(texel(gpu3, case.format));
            }
        }
    }
    mm.total = case.input.data.len();
    if mm.is_empty() {
        Ok(mm.total)
    } else {
        Err(mm)
    }
}
