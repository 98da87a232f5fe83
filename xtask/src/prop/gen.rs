//! proptest strategies: colours, images, textures and parameters, over their ranges and
//! beyond them.
//!
//! - Colours hit exactly 0, exactly 1, 1 − 1 ULP (of f32 and of f16), 254/255, 0.5, any
//!   byte/255, uniform [0, 1] and out-of-range values; for float intermediate formats
//!   (which can hold them) also NaN (several payloads, quiet and signalling), ±∞, ±10³⁰,
//!   a denormal and −0.
//! - Images are 1×1 to 64×64 (odd sizes included, small ones favoured), painted from a
//!   small palette plus free pixels, so flat regions (edge measure exactly 0) and edges both
//!   occur.
//! - Textures are the procedural ones at a random size and seed, or random bytes biased to
//!   0, 1, 127, 128, 254, 255 (so a bilinear grey of exactly 0.5 is reachable).
//! - Parameters: the identities (D = 0, d = 1, β = 0, s = 0), typical ranges, extremes
//!   (d and β up to ±10⁶, ±10³⁰, ±∞, NaN; D up to 10⁴ so samples land far outside the
//!   image; thresholds 0, 1, negative, NaN and *within a few ULP of an actual edge measure
//!   of the image*), texture scales 1 (the single-load shader path), 0.5, 1/3, log-uniform
//!   over [2⁻¹⁰, 2¹⁰] and invalid ones.

use inkwash_math::image::Image;
use inkwash_math::texture::ProceduralTextures;
use proptest::prelude::*;
use proptest::sample::select;
use proptest::test_runner::TestRng;

/// 1 − 1 ULP in f32.
pub const ONE_MINUS_ULP32: f32 = 0.999_999_94;
/// 1 − 1 ULP in binary16 (1 − 2⁻¹¹).
pub const ONE_MINUS_ULP16: f32 = 0.999_511_7;

/// NaNs with different payloads (quiet, signalling-pattern, negative, all-ones).
pub const NANS: [u32; 4] = [0x7fc0_0000, 0x7f80_0001, 0xffc0_0000, 0x7fff_ffff];

fn specials(v: &'static [f32]) -> BoxedStrategy<f32> {
    select(v.to_vec()).boxed()
}

fn signed(mag: impl Strategy<Value = f32> + 'static) -> BoxedStrategy<f32> {
    (mag, any::<bool>())
        .prop_map(|(m, neg)| if neg { -m } else { m })
        .boxed()
}

/// A strategy drawn straight from the runner's RNG by `f`, with no value tree per element.
///
/// The per-texel values (colours, masks, texture bytes, object positions) are drawn this
/// way: as proptest unions, each texel channel built a tree of lazy alternatives (each
/// holding a fork of the runner), and building and dropping them was about 75% of a case
/// of the oracle self-test (`perf record`, edge pass). It does not shrink: a failing case
/// is made smaller by the greedy crop of `reductions` instead, which keeps every texel's
/// coordinates.
pub fn sampled<T: Clone + std::fmt::Debug + 'static>(f: impl Fn(&mut TestRng) -> T + 'static) -> BoxedStrategy<T> {
    Just(()).prop_perturb(move |(), mut rng| f(&mut rng)).boxed()
}

/// An index into `weights`, drawn with those weights (as `prop_oneof!`'s).
pub fn pick(rng: &mut TestRng, weights: &[u32]) -> usize {
    let mut r = rng.random_range(0..weights.iter().sum::<u32>());
    for (i, &w) in weights.iter().enumerate() {
        if r < w {
            return i;
        }
        r -= w;
    }
    weights.len() - 1
}

/// One of `v`, uniformly.
fn one_of<T: Copy>(rng: &mut TestRng, v: &[T]) -> T {
    v[rng.random_range(0..v.len())]
}

/// One colour channel (see the module docs), drawn from `rng`. `float_format`: the
/// intermediate format can hold NaN/∞.
pub fn channel_in(rng: &mut TestRng, float_format: bool) -> f32 {
    if float_format {
        match pick(rng, &[30, 2, 2, 1, 1]) {
            1 => return f32::from_bits(one_of(rng, &NANS)),
            2 => return one_of(rng, &[f32::INFINITY, f32::NEG_INFINITY]),
            3 => return one_of(rng, &[1e30, -1e30, 3.0, -2.0]),
            4 => return one_of(rng, &[1e-40, -0.0, f32::MIN_POSITIVE]),
            _ => {}
        }
    }
    match pick(rng, &[4, 4, 2, 6, 10, 2]) {
        0 => 0.0,
        1 => 1.0,
        2 => one_of(
            rng,
            &[ONE_MINUS_ULP32, ONE_MINUS_ULP16, 254.0 / 255.0, 0.5, 1.0 / 255.0],
        ),
        3 => f32::from(rng.random::<u8>()) / 255.0,
        4 => rng.random_range(0.0f32..=1.0),
        _ => rng.random_range(-0.5f32..1.5),
    }
}

/// One colour channel, as a strategy ([`channel_in`]).
pub fn channel(float_format: bool) -> BoxedStrategy<f32> {
    sampled(move |rng| channel_in(rng, float_format))
}

/// An RGB colour: three channels, a grey, or pure white.
pub fn colour_in(rng: &mut TestRng, float_format: bool) -> [f32; 3] {
    match pick(rng, &[6, 2, 2, 1]) {
        0 => [0; 3].map(|_| channel_in(rng, float_format)),
        1 => [channel_in(rng, float_format); 3],
        2 => [1.0; 3],
        _ => [0.0; 3],
    }
}

/// Image sizes: 1..=64 on each side, mostly small (fast), odd sizes as likely as even.
pub fn size() -> BoxedStrategy<(u32, u32)> {
    prop_oneof![
        6 => (1u32..=12, 1u32..=12),
        3 => (1u32..=64, 1u32..=64),
        1 => (prop_oneof![Just(1u32), Just(2), Just(63), Just(64)], prop_oneof![Just(1u32), Just(3), Just(64)]),
    ]
    .boxed()
}

/// A colour image of `w × h` from a palette of 1 to 4 colours plus free pixels (3 in 4
/// texels take a palette colour).
pub fn image_of(w: u32, h: u32, float_format: bool) -> BoxedStrategy<Image<[f32; 3]>> {
    let n = (w * h) as usize;
    sampled(move |rng| {
        let pal: Vec<[f32; 3]> = (0..rng.random_range(1..=4usize))
            .map(|_| colour_in(rng, float_format))
            .collect();
        let data = (0..n)
            .map(|_| match pick(rng, &[3, 1]) {
                0 => pal[rng.random_range(0..4usize) % pal.len()],
                _ => colour_in(rng, float_format),
            })
            .collect();
        Image {
            width: w,
            height: h,
            data,
        }
    })
}

/// An image of any [`size`].
pub fn image(float_format: bool) -> BoxedStrategy<Image<[f32; 3]>> {
    size().prop_flat_map(move |(w, h)| image_of(w, h, float_format)).boxed()
}

/// A texture byte, biased to 0, 1, 127, 128, 254 and 255 (3 in 8).
fn texture_byte_in(rng: &mut TestRng) -> u8 {
    match pick(rng, &[3, 5]) {
        0 => one_of(rng, &[0u8, 1, 127, 128, 254, 255]),
        _ => rng.random::<u8>(),
    }
}

/// A texture of 1..=9 × 1..=9 texels, each drawn by `texel`.
fn small_texture<T: Clone + std::fmt::Debug + 'static>(texel: fn(&mut TestRng) -> T) -> BoxedStrategy<Image<T>> {
    sampled(move |rng| {
        let (w, h) = (rng.random_range(1u32..=9), rng.random_range(1u32..=9));
        Image {
            width: w,
            height: h,
            data: (0..w * h).map(|_| texel(rng)).collect(),
        }
    })
}

fn grey_texture() -> BoxedStrategy<Image<u8>> {
    small_texture(texture_byte_in)
}

fn normal_texture() -> BoxedStrategy<Image<[u8; 4]>> {
    small_texture(|rng| match pick(rng, &[2, 1, 6]) {
        0 => [128u8, 128, 255, 255],
        1 => [127u8, 128, 128, 255],
        _ => [texture_byte_in(rng), texture_byte_in(rng), texture_byte_in(rng), 255],
    })
}

/// The three effect textures.
pub fn textures() -> BoxedStrategy<ProceduralTextures> {
    prop_oneof![
        1 => (1u32..=24, 1u32..=24, 0u64..1000).prop_map(|(w, h, s)| ProceduralTextures::generate(w, h, s)),
        1 => (grey_texture(), grey_texture(), normal_texture()).prop_map(|(paper, turbulence, normals)| ProceduralTextures {
            paper,
            turbulence,
            normals,
        }),
    ]
    .boxed()
}

fn non_finite() -> BoxedStrategy<f32> {
    specials(&[1e30, -1e30, f32::INFINITY, f32::NEG_INFINITY, f32::NAN])
}

/// Wobble D.
pub fn wobble() -> BoxedStrategy<f32> {
    prop_oneof![
        3 => Just(0.0f32),
        3 => signed(0.0f32..0.05),
        2 => signed(0.05f32..2.0),
        1 => signed(2.0f32..1e4),
        1 => non_finite(),
    ]
    .boxed()
}

/// Edge threshold (see [`near_measure`] for thresholds at an actual measure).
pub fn threshold() -> BoxedStrategy<f32> {
    prop_oneof![
        3 => Just(0.0f32),
        2 => Just(1.0f32),
        4 => 0.0f32..0.3,
        2 => 0.0f32..=1.0,
        1 => specials(&[-1.0, 2.0, f32::NAN, f32::MIN_POSITIVE, ONE_MINUS_ULP32]),
    ]
    .boxed()
}

/// Edge density d.
pub fn density() -> BoxedStrategy<f32> {
    prop_oneof![
        2 => Just(1.0f32),
        4 => 0.0f32..3.0,
        2 => -3.0f32..8.0,
        1 => signed(8.0f32..1e6),
        1 => non_finite(),
        1 => specials(&[0.0, 2.0, -1.0]),
    ]
    .boxed()
}

/// A β.
pub fn beta() -> BoxedStrategy<f32> {
    prop_oneof![
        2 => Just(0.0f32),
        4 => -2.0f32..2.0,
        1 => signed(2.0f32..1e6),
        1 => non_finite(),
    ]
    .boxed()
}

/// Paper strength s.
pub fn strength() -> BoxedStrategy<f32> {
    prop_oneof![
        2 => Just(0.0f32),
        1 => Just(1.0f32),
        3 => 0.0f32..=1.0,
        2 => -3.0f32..3.0,
        1 => signed(3.0f32..1e6),
        1 => non_finite(),
    ]
    .boxed()
}

/// A direction (normalised on the host): unit-ish, zero, NaN, huge.
pub fn direction() -> BoxedStrategy<[f32; 3]> {
    prop_oneof![
        2 => Just([0.0f32, 0.0, 1.0]),
        5 => (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0).prop_map(|(x, y, z)| [x, y, z]),
        1 => specials(&[0.0, f32::NAN, 1e30, -1e-30]).prop_map(|v| [v, 0.5, 0.0]),
        1 => Just([0.0f32; 3]),
    ]
    .boxed()
}

/// Texture scale.
pub fn texture_scale() -> BoxedStrategy<f32> {
    prop_oneof![
        8 => Just(1.0f32),
        3 => specials(&[0.5, 2.0, 1.0 / 3.0, 3.0, 0.37, 1.0 / 1024.0, 1024.0]),
        3 => (-10.0f32..10.0).prop_map(f32::exp2),
        1 => specials(&[0.0, -1.0, f32::NAN, 1e9, 1e-9, f32::INFINITY]),
    ]
    .boxed()
}

/// The post parameters (the shading ones stay at their defaults).
#[derive(Clone, Debug)]
pub struct Post {
    /// D.
    pub wobble: f32,
    /// Centred wobble.
    pub centred: bool,
    /// Edge threshold.
    pub threshold: f32,
    /// Edge density.
    pub density: f32,
    /// Turbulence β.
    pub turbulence: f32,
    /// Dispersion β.
    pub dispersion: f32,
    /// Paper strength.
    pub strength: f32,
    /// Paper light.
    pub light: [f32; 3],
    /// Texture scale.
    pub scale: f32,
    /// The other post parameters ([`other_post_params`]: those of passes added since these
    /// fields), in that order, each drawn like a β ([`others_for`]); empty: their defaults.
    pub others: Vec<f32>,
}

/// The numeric post parameters that [`Post`] has no field of its own for (a pass added to the
/// registry since, such as granulation or the paper colour): the `f32` and `vec3<f32>` fields
/// of the uniform block, in table order. [`Post::others`] holds their components one after
/// the other ([`other_len`] each).
pub fn other_post_params() -> Vec<&'static str> {
    const OWN: &[&str] = &[
        "wobble",
        "wobble_centred",
        "edge_threshold",
        "edge_density",
        "turbulence_beta",
        "dispersion_beta",
        "paper_strength",
        "paper_light",
        "texture_scale",
    ];
    use inkwash_math::params::UniformKind;
    inkwash_math::params::POST_UNIFORM_FIELDS
        .iter()
        .filter(|(n, k)| matches!(k, UniformKind::F32 | UniformKind::Vec3) && !OWN.contains(n))
        .map(|(n, _)| *n)
        .collect()
}

/// The number of components of the post parameter `name` (1 for a number, 3 for a colour).
pub fn other_len(name: &str) -> usize {
    inkwash_math::params::ParamKey::from_name(name)
        .expect("a parameter of the table")
        .floats(&inkwash_math::Params::default())
        .len()
}

/// A channel of a colour parameter (the paper colour): mostly in \[0,1\], often exactly 1
/// (the identity) or 0, sometimes out of range or not finite (the host clamps them).
pub fn colour_channel() -> BoxedStrategy<f32> {
    prop_oneof![
        2 => Just(1.0f32),
        1 => Just(0.0f32),
        5 => 0.0f32..=1.0,
        1 => -2.0f32..3.0,
        1 => non_finite(),
    ]
    .boxed()
}

/// Every post parameter.
pub fn post() -> BoxedStrategy<Post> {
    (
        (wobble(), any::<bool>(), threshold(), density()),
        (beta(), beta(), strength(), direction(), texture_scale()),
    )
        .prop_map(
            |((wobble, centred, threshold, density), (turbulence, dispersion, strength, light, scale))| Post {
                wobble,
                centred,
                threshold,
                density,
                turbulence,
                dispersion,
                strength,
                light,
                scale,
                others: Vec::new(),
            },
        )
        .boxed()
}

/// An effect amount for the post parameter `name`: often its identity, mostly within its
/// range (the viewer's), otherwise drawn like a β (negative, huge, not finite).
pub fn effect_amount(name: &str) -> BoxedStrategy<f32> {
    let info = inkwash_math::params::ParamKey::from_name(name)
        .expect("a parameter of the table")
        .info();
    let (lo, hi) = info.range.unwrap_or((-2.0, 2.0));
    prop_oneof![
        2 => Just(info.identity.unwrap_or(0.0)),
        4 => lo..=hi,
        2 => beta(),
    ]
    .boxed()
}

/// Values for [`other_post_params`] (a number by [`effect_amount`], a colour's channels by
/// [`colour_channel`]), for a pass that reads one of them; nothing (no randomness drawn, so
/// the other passes' cases stay as they were) otherwise.
pub fn others_for(reads: &[&str]) -> BoxedStrategy<Vec<f32>> {
    let names = other_post_params();
    if names.iter().any(|n| reads.contains(n)) {
        let channels: Vec<BoxedStrategy<f32>> = names
            .iter()
            .flat_map(|n| {
                let len = other_len(n);
                (0..len).map(move |_| if len == 1 { effect_amount(n) } else { colour_channel() })
            })
            .collect();
        channels.boxed()
    } else {
        Just(Vec::new()).boxed()
    }
}

/// The geometry's view-space normals for a dry-brush case, from the same mask as [`wobbled`]:
/// facing the viewer (0, 0, 1) where the mask says 0, for 1 and 4 a tilt from the mask's free
/// colour (each channel mapped to \[−1, 1\]: every stroke direction), for 2 a tilt just
/// past the flying white's threshold (`|(n.x, n.y)|² = 1.0005·10⁻⁶` with `n.y = 0`, so the
/// f32 square is the one rounding and the decision is exact), and for 3 the free colour
/// itself (NaN, ±∞, values past ±1).
pub fn normals(input: &Image<[f32; 3]>, mask: &[(u8, [f32; 3])]) -> Image<[f32; 3]> {
    let edge = (inkwash_math::dry_brush::FLYING_WHITE_MIN_TILT * 1.0005).sqrt();
    from_mask(input, mask, |_, k, other| match k {
        0 => [0.0, 0.0, 1.0],
        2 => [edge, 0.0, 1.0],
        3 => other,
        _ => other.map(|c| {
            if c.is_finite() {
                c.clamp(0.0, 1.0) * 2.0 - 1.0
            } else {
                0.5
            }
        }),
    })
}

/// Sets the other post parameter `name` (a number) in `others`, as [`others_for`] lays them
/// out.
pub fn set_other(others: &mut [f32], name: &str, value: f32) {
    if let Some(x) = other_offset(name).and_then(|at| others.get_mut(at)) {
        *x = value;
    }
}

/// Where the other post parameter `name`'s values start in the list [`others_for`] draws
/// (and replay tokens carry); `None` for a name that is not one of them.
pub fn other_offset(name: &str) -> Option<usize> {
    let names = other_post_params();
    let i = names.iter().position(|n| *n == name)?;
    Some(names[..i].iter().map(|n| other_len(n)).sum())
}

/// An image of `input`'s size whose texel is `f` of the input's texel and the mask's entry:
/// the second images a case derives from one [`white_mask`] ([`wobbled`], [`depth`],
/// [`normals`]).
fn from_mask<T>(input: &Image<[f32; 3]>, mask: &[(u8, [f32; 3])], f: impl Fn([f32; 3], u8, [f32; 3]) -> T) -> Image<T> {
    Image {
        width: input.width,
        height: input.height,
        data: input
            .data
            .iter()
            .zip(mask)
            .map(|(&c, &(k, other))| f(c, k, other))
            .collect(),
    }
}

/// A mask for [`wobbled`] over `n` pixels.
pub fn white_mask(n: usize, float_format: bool) -> BoxedStrategy<Vec<(u8, [f32; 3])>> {
    sampled(move |rng| {
        (0..n)
            .map(|_| (rng.random_range(0u8..5), colour_in(rng, float_format)))
            .collect()
    })
}

/// The wobble pass's output for a pigment case: `input` where the mask says 0 or 1, paper
/// white (2), white but for 1 − 1 ULP in green (3), or the mask's free colour otherwise, so
/// the pigment's white test sees exact and nearly white pixels.
pub fn wobbled(input: &Image<[f32; 3]>, mask: &[(u8, [f32; 3])]) -> Image<[f32; 3]> {
    from_mask(input, mask, |c, k, other| match k {
        0 | 1 => c,
        2 => [1.0; 3],
        3 => [1.0, ONE_MINUS_ULP32, 1.0],
        _ => other,
    })
}

/// The geometry's depth for a colour-bleeding case, from the same mask as [`wobbled`]: the
/// paper (1) where the mask says 0, a nearer surface (0.25) for 1, `z = 0.5 + θ` (in f32)
/// for 2, and for 4 exactly `z − θ` (in f32), so that `behind` between the two is the tie
/// `z − θ > z − θ` (false; `>=` would say true), and for 3 the mask's free colour's red,
/// which brings NaN, ±∞, denormals and values outside [0, 1].
pub fn depth(input: &Image<[f32; 3]>, mask: &[(u8, [f32; 3])]) -> Image<f32> {
    let theta = inkwash_math::bleeding::BLEEDING_DEPTH_THRESHOLD;
    let behind = 0.5f32 + theta;
    let tie = behind - theta;
    from_mask(input, mask, |_, k, other| match k {
        0 => 1.0,
        1 => 0.25,
        2 => behind,
        3 => other[0],
        _ => tie,
    })
}

/// As [`near_measure`], for the 4-neighbour measure (`post::edge_measure4`).
pub fn near_measure4(img: &Image<[f32; 3]>, i: usize, ulps: i32) -> f32 {
    near(img, i, ulps, super::post::edge_measure4)
}

/// The f32 edge measure of pixel `i` of `img` (as the CPU mirror computes it), moved by
/// `ulps` ULPs: a threshold on which the decision is within rounding.
pub fn near_measure(img: &Image<[f32; 3]>, i: usize, ulps: i32) -> f32 {
    near(img, i, ulps, inkwash_math::edge_measure)
}

/// Pixel `i` and a neighbour made two washes whose largest channel difference is the gaps
/// and overlaps threshold moved by `ulps` (black against that difference in red, so the
/// difference is exact and the red one is the lighter wash), so the seam decision `d > 0.1`
/// is taken at its boundary. The neighbour is
/// the next pixel of the row (the previous one at the row's end, the one below in a
/// one-pixel-wide image); nothing for a one-pixel image.
pub fn seam_at_threshold(img: &mut Image<[f32; 3]>, i: usize, ulps: i32) {
    let w = img.width as usize;
    let j = if w > 1 {
        if (i % w) + 1 < w {
            i + 1
        } else {
            i - 1
        }
    } else if i + 1 < img.data.len() {
        i + 1
    } else if i > 0 {
        i - 1
    } else {
        return;
    };
    let mut t = inkwash_math::gaps_overlaps::GAPS_OVERLAPS_THRESHOLD;
    for _ in 0..ulps.unsigned_abs() {
        t = if ulps > 0 {
            super::value::next_up32(t)
        } else {
            super::value::next_down32(t)
        };
    }
    img.data[i] = [0.0, 0.0, 0.0];
    img.data[j] = [t, 0.0, 0.0];
}

/// `measure` of the 3×3 intensities around pixel `i` (clamp-addressed), moved by `ulps`.
fn near(img: &Image<[f32; 3]>, i: usize, ulps: i32, measure: fn([[f32; 3]; 3]) -> f32) -> f32 {
    let (x, y) = ((i as u32) % img.width, (i as u32) / img.width);
    let mut n = [[0f32; 3]; 3];
    for dy in -1i32..=1 {
        for dx in -1i32..=1 {
            n[(dy + 1) as usize][(dx + 1) as usize] =
                inkwash_math::intensity(img.load_clamped(x as i32 + dx, y as i32 + dy));
        }
    }
    let mut m = measure(n);
    for _ in 0..ulps.unsigned_abs() {
        m = if ulps > 0 {
            super::value::next_up32(m)
        } else {
            super::value::next_down32(m)
        };
    }
    m
}
