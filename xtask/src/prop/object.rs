//! The object-space pigment pass (`pigment-object`: `fs_object` of `pigment.wgsl`,
//! `--pigment-space object`): one case is the pass on a random image, wobbled image,
//! object-position image (some pixels uncovered, positions up to ±1e30, NaN) and noise frame
//! (`GpuRenderer::run_pigment_object`), against its CPU mirror
//! `inkwash_math::pigment::pigment_object` on identical inputs.
//!
//! Acceptance per texel: the hull of the mirror evaluated with each noise grey anywhere in
//! ±[`noise_slack`] of the f32 mirror's: [`NOISE_SLACK`] for the noise's own arithmetic (the
//! solid noise is integer hashing, exact, plus f32 sums of products that the GPU may contract
//! into FMAs; 1e-5 is 80 ULP at 1), plus the noise's Lipschitz constant times how far the
//! rounding of the position `(p − origin) · scale` may move it, which at large object
//! frames is most of the grey's range (f32 keeps 1.2e-4 of fraction at 1649 texels per
//! unit). With denormal inputs and intermediate results flushed to zero or not (GPUs may
//! flush), widened by 16 ULP, snapped to the intermediate format by [`value::accepts`]; the
//! f32 and f64 mirror outputs are always accepted too.

use std::fmt;

use anyhow::Result;
use inkwash_gpu::{FusedKernel, IntermediateFormat};
use inkwash_math::common::{darken, density, is_white};
use inkwash_math::image::Image;
use inkwash_math::params::PigmentSpace;
use inkwash_math::pigment::{
    dispersion_noise, object_texel_position, pigment_object, turbulence_noise, ObjectFrame, ObjectInputs,
    DISPERSION_OCTAVES, TURBULENCE_OCTAVES,
};
use inkwash_math::post::PostParams;
use inkwash_math::Params;
use proptest::prelude::*;
use proptest::sample::select;
use proptest::test_runner::TestRng;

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

/// One coordinate of an object position: mostly near the frame, some far, some special.
fn position_in(rng: &mut TestRng) -> f32 {
    match gen::pick(rng, &[8, 1, 1]) {
        0 => rng.random_range(-3.0f32..3.0),
        1 => rng.random_range(-1e4f32..1e4),
        _ => gen::channel_in(rng, true),
    }
}

/// `n` object positions and coverage codes (0: uncovered, 1 in 6).
fn positions(n: usize) -> BoxedStrategy<Vec<(f32, f32, f32, u8)>> {
    gen::sampled(move |rng| {
        (0..n)
            .map(|_| {
                (
                    position_in(rng),
                    position_in(rng),
                    position_in(rng),
                    rng.random_range(0u8..6),
                )
            })
            .collect()
    })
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
                positions(n),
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

/// How far the noise position of one octave may move, summed over its three coordinates:
/// the bound on `|q_f32 − q_f64|`, where `q = t · s` and `t = (p − origin) · scale`.
///
/// The f32 evaluation (the mirror's, and every conforming GPU's: WGSL's `−` and `*` are
/// correctly rounded, and `(a − b) · c` has no product to contract) rounds the origin and
/// the scale to f32 (one `u = 2⁻²⁴` each), then `p − origin` and the product (one `u` each):
/// `|t₃₂ − t| ≤ scale · (3u·|p − origin| + u·|origin|)` to first order, with `t` the exact
/// value; the f64 one is within `2⁻⁵⁰·|t|` of `t`. The bound takes `4u` and `2u` for the
/// second-order terms, and `scale · 2⁻¹²⁶` for a flushed denormal difference. `s` is a
/// power of two, exact. A coordinate that both evaluations clamp to the same `±COORD_LIMIT`
/// (or that is not finite in both, equally) does not move.
fn octave_motion(p: [f32; 3], f32_frame: &ObjectFrame<f32>, f64_frame: &ObjectFrame<f64>, s: f64) -> f64 {
    const U: f64 = 1.0 / 16_777_216.0;
    let lim = inkwash_math::common::COORD_LIMIT;
    let t32 = object_texel_position(p, f32_frame);
    let t64 = object_texel_position(p.map(f64::from), f64_frame);
    let scale = f64_frame.scale;
    (0..3)
        .map(|k| {
            let (p, o) = (f64::from(p[k]), f64_frame.origin[k]);
            if !p.is_finite() {
                return 0.0;
            }
            let (q32, q64) = (f64::from(t32[k]) * s, t64[k] * s);
            if (q32 >= lim && q64 >= lim) || (q32 <= -lim && q64 <= -lim) {
                return 0.0;
            }
            let dt = scale * (4.0 * U * (p - o).abs() + 2.0 * U * o.abs() + f64::from(f32::MIN_POSITIVE))
                + t64[k].abs() * (2.0f64).powi(-50);
            dt * s
        })
        .sum()
}

/// The bound on how far a conforming evaluation of the solid noise grey at `p` (f32 or f64)
/// may be from the f32 mirror's: [`NOISE_SLACK`] for the noise's own arithmetic, plus its
/// Lipschitz constant times how far the position may move ([`octave_motion`]). Value noise
/// moves by at most `max fade′ · Σ|Δq| = 1.5 · Σ|Δq|` (its lattice values are in [0, 1)),
/// and the grey `½ + gain · Σ w (n − ½)` by `gain · Σ w · 1.5 · Σ|Δq|` over the octaves;
/// the final clamp only shrinks it.
fn noise_slack<const N: usize>(
    p: [f32; 3],
    f32_frame: &ObjectFrame<f32>,
    f64_frame: &ObjectFrame<f64>,
    octaves: &[[f64; 2]; N],
) -> f32 {
    let gain = inkwash_math::pigment::NOISE_GAIN;
    let moved: f64 = octaves
        .iter()
        .map(|o| o[1] * 1.5 * octave_motion(p, f32_frame, f64_frame, o[0]))
        .sum();
    // Rounded up to f32: the grey is an f32.
    let s = f64::from(NOISE_SLACK) + gain * moved;
    let s32 = s as f32;
    if f64::from(s32) < s {
        f32::from_bits(s32.to_bits() + 1)
    } else {
        s32
    }
}

/// `v` moved by `n` representable f32 steps (up for `n > 0`), saturating at ±∞.
fn ulps(v: f32, n: i32) -> f32 {
    (0..n.abs()).fold(v, |v, _| if n > 0 { v.next_up() } else { v.next_down() })
}

/// The acceptance hull of one texel (see the module docs).
///
/// Each grey is known to within its [`noise_slack`]: `g ∈ [g₃₂ − s, g₃₂ + s]`. The
/// density is monotone in the grey and `darken(c, d)` is linear in `d`, so the first darken
/// takes its extremes at the grey's ends. The second, `darken(c₁, d₂)`, is linear in `d₂`
/// and quadratic in `c₁` (`c₁ − c₁(1 − c₁)(d₂ − 1)`, after the clamp of `c₁` to [0, 1]), whose
/// range is widened by its own rounding first: its
/// extremes are at the ends of `c₁`'s range or at the vertex `c₁ = ½ (1 − 1/(d₂ − 1))`
/// where that lies inside. The clamps are monotone. Every evaluation is the f32 mirror's
/// own function, and the hull is widened by 16 ULP for the GPU's contractions.
fn accepted(
    case: &ObjectCase,
    x: u32,
    y: u32,
    p: &PostParams<f32>,
    frame: &ObjectFrame<f32>,
    frame64: &ObjectFrame<f64>,
) -> [V; 3] {
    let c = case.input.get(x, y);
    if is_white(case.wobbled.get(x, y)) {
        return c.map(|v| V::exact(f64::from(v)));
    }
    let o = case.object.get(x, y);
    let pos = [o[0], o[1], o[2]];
    let ((turb, st), (grain, sg)) = if o[3] != 0.0 {
        let t = object_texel_position(pos, frame);
        (
            (
                turbulence_noise(t, frame.turbulence_seed),
                noise_slack(pos, frame, frame64, &TURBULENCE_OCTAVES),
            ),
            (
                dispersion_noise(t, frame.dispersion_seed),
                noise_slack(pos, frame, frame64, &DISPERSION_OCTAVES),
            ),
        )
    } else {
        ((0.5, 0.0), (0.5, 0.0))
    };
    let flush = |v: f32| if v.abs() < f32::MIN_POSITIVE { 0.0 } else { v };
    let d2s = [grain - sg, grain + sg].map(|g| density(g, p.dispersion_beta));
    let mut hull = [V::EMPTY; 3];
    // The GPU may flush denormal inputs (and results) to zero.
    for c in [c, c.map(flush)] {
        for k in 0..3 {
            let mut c1s: Vec<f32> = Vec::with_capacity(4);
            for g in [turb - st, turb + st] {
                let c1 = darken(c[k], density(g, p.turbulence_beta));
                c1s.extend([c1, flush(c1)]);
            }
            // c₁ itself is known to 4 ULP: its five roundings, each within one of the
            // exact value (`(1 − c)` is exact by Sterbenz's lemma near 1, or one rounding),
            // contracted or not. The second darken can amplify that by `d₂ − 1`.
            let lo = ulps(c1s.iter().copied().fold(f32::INFINITY, f32::min), -4);
            let hi = ulps(c1s.iter().copied().fold(f32::NEG_INFINITY, f32::max), 4);
            for d2 in d2s {
                let mut pts = vec![lo, hi];
                let e = f64::from(d2) - 1.0;
                if e != 0.0 {
                    let vertex = 0.5 * (1.0 - 1.0 / e);
                    if f64::from(lo) < vertex && vertex < f64::from(hi) {
                        pts.push(vertex as f32);
                    }
                }
                for c1 in pts {
                    hull[k] = hull[k].join(V::exact(f64::from(darken(c1, d2))));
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
/// to f32) at every texel. The GPU check does not ask the hull to admit the mirrors (the
/// self-test does, under `cargo test`), and a GPU equal to either mirror passes anyway.
fn judge(case: &ObjectCase, out: Option<&inkwash_gpu::readback::PassBuffer>) -> Result<usize, Mismatch> {
    let frame = case.frame::<f32>();
    let frame64 = case.frame::<f64>();
    let m32 = case.mirror::<f32>();
    let m64 = case.mirror::<f64>();
    let p = PostParams::<f32>::new(&case.params);
    let f32_ok =
        |hull: &C3, v: [f32; 3]| (0..3).all(|k| value::accepts(&hull[k], IntermediateFormat::Rgba32Float, v[k]));
    let mut mm = Mismatch::default();
    for y in 0..case.input.height {
        for x in 0..case.input.width {
            let (e32, e64) = (m32.get(x, y), m64.get(x, y));
            let hull = accepted(case, x, y, &p, &frame, &frame64);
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
            mm.require_opaque(x, y, &"the output", g[3]);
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
