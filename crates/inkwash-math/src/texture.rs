//! Deterministic, tileable procedural textures: paper grain, Perlin turbulence and the
//! paper normal map.
//!
//! These textures are generated on the CPU only. The GPU crate uploads the bytes exactly
//! as produced here (`paper` and `turbulence` as `R8Unorm`, `normals` as `Rgba8Unorm`),
//! so a byte here is a byte there; there is no WGSL mirror of this module.
//!
//! # Determinism
//!
//! Every texture is a pure function of `(width, height, seed)`. Lattice gradients and
//! phases come from integer hashing (a splitmix64 finaliser chained over
//! `(seed, stream, lattice x, lattice y)`), and the floating-point work uses only
//! correctly rounded IEEE `f64` operations (`+ − × ÷`, `sqrt`, `floor`, comparisons) with
//! no fused multiply-add and no libm transcendental functions. Parallelism (rayon, over
//! rows) only distributes independent per-texel work, and every reduction is summed
//! sequentially in row order, so the bytes never depend on thread scheduling.
//!
//! # Tileability
//!
//! Each noise octave uses a lattice that is periodic over the image: with `Px` lattice
//! periods across the width and `Py` down the height (positive integers derived from the
//! image size and the octave's feature size), texel `(x, y)` samples the noise at
//! `X = (x + 0.5)·Px/width + φx`, `Y = (y + 0.5)·Py/height + φy` (through an integer
//! rotation of the lattice, which keeps Perlin noise's axis-aligned artefacts off the image
//! axes), and the lattice gradients repeat whenever `X` moves by `Px` or `Y` by `Py`.
//! Column `width` (row `height`) would therefore sample the same noise as column 0 (row 0),
//! up to rounding, so the textures wrap seamlessly with repeat addressing at every size,
//! including 1×1 and odd sizes.

use crate::image::Image;
use rayon::prelude::*;
use std::collections::VecDeque;
use std::sync::{Arc, Mutex};

/// Which procedural texture.
///
/// See also: [`paper_grain`], [`turbulence`], [`paper_normals`], [`ProceduralTextures`].
/// All three are CPU-only and uploaded to the GPU byte for byte (`R8Unorm` for the two
/// grey layers, `Rgba8Unorm` for the normal map).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TextureKind {
    /// The paper grain height field ([`paper_grain`]), one grey byte per texel.
    PaperGrain,
    /// The Perlin turbulence layer ([`turbulence`]), one grey byte per texel.
    Turbulence,
    /// The paper normal map ([`paper_normals`]), RGBA bytes per texel.
    PaperNormals,
}

impl TextureKind {
    /// Every kind, in declaration order.
    pub const ALL: [TextureKind; 3] = [
        TextureKind::PaperGrain,
        TextureKind::Turbulence,
        TextureKind::PaperNormals,
    ];

    /// A short lowercase name (`"paper"`, `"turbulence"`, `"normals"`), matching the
    /// field names of [`ProceduralTextures`].
    pub fn name(self) -> &'static str {
        match self {
            TextureKind::PaperGrain => "paper",
            TextureKind::Turbulence => "turbulence",
            TextureKind::PaperNormals => "normals",
        }
    }
}

/// Bump strength `s` used by [`paper_normals`]: the height field `h ∈ [0, 1]` (byte / 255)
/// is scaled by `s` before its slope is taken, so a height step of one full byte range per
/// texel tilts the normal by `atan(s)`.
pub const PAPER_BUMP_STRENGTH: f64 = 2.0;

/// Values further than this many standard deviations from the mean saturate at 0 or 255
/// when a raw noise field is normalised to bytes (see [`paper_grain`], [`turbulence`]).
const NORMALISE_SIGMAS: f64 = 2.5;

// ---------------------------------------------------------------------------------------
// Hashing
// ---------------------------------------------------------------------------------------

/// The splitmix64 finaliser: a bijective avalanche mix of a 64-bit word. Also the output
/// step of the test generators' splitmix64 (state += 0x9e37_79b9_7f4a_7c15, then this).
///
/// CPU only (the textures are generated on the host; no WGSL twin).
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The per-octave hash key of `(seed, stream)`: two chained splitmix64 mixes.
#[inline]
fn hash_key(seed: u64, stream: u64) -> u64 {
    let h = mix64(seed.wrapping_add(0x9e37_79b9_7f4a_7c15));
    mix64(h ^ stream.wrapping_mul(0xd1b5_4a32_d192_ed03))
}

/// Hash of `(key, a, b)` for a key from [`hash_key`]: two more chained mixes.
#[inline]
fn hash3(key: u64, a: u64, b: u64) -> u64 {
    let h = mix64(key ^ a.wrapping_mul(0xaef1_7502_108e_f2d9));
    mix64(h ^ b.wrapping_mul(0x9e37_79b9_7f4a_7c15))
}

/// The top 53 bits of `h` as an exact `f64` in `[0, 1)`.
#[inline]
fn unit_f64(h: u64) -> f64 {
    (h >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0) // 2^-53
}

/// A unit gradient for lattice point `(iu, iv)` of the octave with hash `key`:
/// rejection-sampled from the unit disk (so directions are uniform; attempt `i > 0`
/// rehashes with `i`) and normalised with `sqrt`.
fn lattice_gradient(key: u64, iu: u64, iv: u64) -> [f64; 2] {
    let base = hash3(key, iu, iv);
    for attempt in 0u64..64 {
        let h = if attempt == 0 {
            base
        } else {
            mix64(base ^ attempt.wrapping_mul(0xd6e8_feb8_6659_fd93))
        };
        let gx = (h >> 32) as f64 * (1.0 / 2_147_483_648.0) - 1.0; // [-1, 1)
        let gy = (h & 0xffff_ffff) as f64 * (1.0 / 2_147_483_648.0) - 1.0;
        let r2 = gx * gx + gy * gy;
        if (0.01..=1.0).contains(&r2) {
            let r = r2.sqrt();
            return [gx / r, gy / r];
        }
    }
    // Unreachable in practice (probability ~0.2^64); any fixed unit vector keeps it total.
    [1.0, 0.0]
}

// ---------------------------------------------------------------------------------------
// Periodic gradient noise on a rotated lattice
// ---------------------------------------------------------------------------------------
//
// Octave coordinates. Texel (x, y) of a W×H image maps to the "image lattice" coordinates
//     X = (x + 0.5)·Px/W + φx,   Y = (y + 0.5)·Py/H + φy
// (Px, Py ≥ 1 integers, φ a random phase), and then to noise-lattice coordinates by an
// integer rotation-and-scale (a, b):
//     U = a·X − b·Y,   V = b·X + a·Y.
// Moving one whole image to the right (x → x + W) moves (U, V) by e1 = (a·Px, b·Px); one
// whole image down moves it by e2 = (−b·Py, a·Py). Both are integer vectors, so if the
// lattice gradients are periodic under the integer lattice Λ = Z·e1 + Z·e2 the noise tiles
// the image exactly. Gradients are therefore hashed at the canonical representative of a
// lattice point modulo Λ, found with Λ's Hermite normal form basis f1 = (A, C), f2 = (0, B)
// (A, B > 0, 0 ≤ C < B, A·B = (a² + b²)·Px·Py): reduce u into [0, A) with multiples of f1,
// then v into [0, B) with multiples of f2. The rotation keeps the lattice's axis-aligned
// artefacts (Perlin noise's "+" streaks) off the image axes; (a, b) = (1, 0) is the plain
// unrotated lattice.

/// `floor(x)` as an integer, for `|x| < 2^52` (truncate, then step down when the
/// truncation rounded up); exact, and inlined where `f64::floor` would be a libm call.
#[inline]
fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x {
        t - 1
    } else {
        t
    }
}

/// `(floor(y), y − floor(y))` for `0 ≤ y < 2^51`, branch-light and exact: adding `2^52`
/// rounds `y` to the nearest integer (IEEE round-to-nearest), whose bits then hold it;
/// one comparison turns round-to-nearest into floor. (`f64 as i64` would add saturation
/// checks to the hottest loop.)
#[inline(always)]
fn floor_split(y: f64) -> (usize, f64) {
    const MAGIC: f64 = 4_503_599_627_370_496.0; // 2^52
    const MAGIC_BITS: u64 = 0x4330_0000_0000_0000; // MAGIC.to_bits()
    let t = y + MAGIC;
    let r = t - MAGIC;
    let down = r > y;
    let i = (t.to_bits() - MAGIC_BITS) as usize - usize::from(down);
    let f = if down { r - 1.0 } else { r };
    (i, y - f)
}

/// Perlin's quintic fade `6t⁵ − 15t⁴ + 10t³` (Horner form).
#[inline]
fn fade(t: f64) -> f64 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

/// One octave of a fractal sum, described in texel units.
#[derive(Clone, Copy, Debug)]
struct OctaveSpec {
    /// Feature size along the image x axis: lattice cell edge in texels (before the period
    /// is rounded to an integer).
    cell_x: f64,
    /// Feature size along the image y axis, in texels.
    cell_y: f64,
    /// Weight of this octave in the sum.
    amp: f64,
    /// `true`: the octave enters the sum as `|noise|` (Perlin's turbulence fold: rounded
    /// billows meeting in sharp creases); `false`: as signed `noise`.
    fold: bool,
    /// Integer lattice rotation `(a, b)`: the lattice is turned by `atan2(b, a)` and its
    /// cells are kept at `cell_x × cell_y` texels. Not both zero.
    rot: (i64, i64),
}

/// Number of lattice cells across `n` texels for a feature size of `cell` texels:
/// `max(1, round(n / cell))` (capped so that lattice sizes stay far inside `i64`).
fn period(n: u32, cell: f64) -> i64 {
    let p = (f64::from(n) / cell + 0.5).floor();
    if p < 1.0 {
        1
    } else if p > 1_048_576.0 {
        1_048_576
    } else {
        p as i64
    }
}

/// Extended Euclid: `(g, m, n)` with `g = gcd(p, q) ≥ 0` and `m·p + n·q = g`.
fn ext_gcd(p: i64, q: i64) -> (i64, i64, i64) {
    let (mut r0, mut r1) = (p, q);
    let (mut m0, mut m1) = (1i64, 0i64);
    let (mut n0, mut n1) = (0i64, 1i64);
    while r1 != 0 {
        let t = r0.div_euclid(r1);
        (r0, r1) = (r1, r0 - t * r1);
        (m0, m1) = (m1, m0 - t * m1);
        (n0, n1) = (n1, n0 - t * n1);
    }
    if r0 < 0 {
        (-r0, -m0, -n0)
    } else {
        (r0, m0, n0)
    }
}

/// The Hermite normal form basis `f1 = (A, C)`, `f2 = (0, B)` of the period lattice
/// `Λ = Z·(a·px, b·px) + Z·(−b·py, a·py)`, returned as `(A, B, C)` with `0 ≤ C < B`.
fn period_lattice(a: i64, b: i64, px: i64, py: i64) -> (i64, i64, i64) {
    let (e1, e2) = ((a * px, b * px), (-b * py, a * py));
    let (g, m, n) = ext_gcd(e1.0, e2.0);
    let c = m * e1.1 + n * e2.1;
    let big_b = (a * a + b * b) * px * py / g;
    (g, big_b, c.rem_euclid(big_b))
}

/// The canonical representative of lattice point `(u, v)` modulo the period lattice with
/// Hermite basis `(la, lc)`, `(0, lb)`: `u` reduced into `[0, la)`, then `v` into `[0, lb)`.
fn canonical(la: i64, lb: i64, lc: i64, u: i64, v: i64) -> (i64, i64) {
    let k = u.div_euclid(la);
    (u - k * la, (v - k * lc).rem_euclid(lb))
}

/// The texel-centre coordinate `(i + 0.5)·p/n + phase` of texel `i` of `n` on an axis with
/// `p` lattice periods.
#[inline]
fn axis_coord(i: u32, n: u32, p: i64, phase: f64) -> f64 {
    (f64::from(i) + 0.5) * (p as f64) / f64::from(n) + phase
}

/// [`axis_coord`] for `i in 0..n`.
fn axis_coords(n: u32, p: i64, phase: f64) -> Vec<f64> {
    (0..n).map(|i| axis_coord(i, n, p, phase)).collect()
}

/// The random phase `(φx, φy) ∈ [0, 1)²` of the octave with hash `key`. It keeps lattice
/// points of different octaves from lining up, and shifts the whole texture, so
/// periodicity is kept.
fn octave_phase(key: u64) -> (f64, f64) {
    let h = hash3(key, u64::MAX, u64::MAX);
    (unit_f64(h), unit_f64(mix64(h)))
}

/// One octave, ready to evaluate: a gradient table covering every lattice point the image
/// touches (each entry hashed at its canonical representative modulo the period lattice,
/// so no per-texel modular reduction is needed), and the per-column / per-row
/// image-lattice coordinates.
struct Octave {
    amp: f64,
    fold: bool,
    /// Rotation `(a, b)` as floats.
    a: f64,
    b: f64,
    /// Lattice coordinates `(u, v)` of table entry 0 (integers, as floats).
    u_min: f64,
    v_min: f64,
    /// Table row length (entries per lattice `v`).
    stride: usize,
    /// Unit gradients, indexed `(v − v_min)·stride + (u − u_min)`.
    grads: Vec<[f64; 2]>,
    /// `X` per texel column.
    cols: Vec<f64>,
    /// `Y` per texel row.
    rows: Vec<f64>,
}

impl Octave {
    fn new(spec: OctaveSpec, width: u32, height: u32, seed: u64, stream: u64) -> Self {
        let (a, b) = spec.rot;
        // One lattice cell spans 1/r image-lattice units, r = |(a, b)|.
        let r = ((a * a + b * b) as f64).sqrt();
        let px = period(width, spec.cell_x * r);
        let py = period(height, spec.cell_y * r);
        let (la, lb, lc) = period_lattice(a, b, px, py);
        let key = hash_key(seed, stream);
        let (phase_x, phase_y) = octave_phase(key);
        let cols = axis_coords(width, px, phase_x);
        let rows = axis_coords(height, py, phase_y);
        let (af, bf) = (a as f64, b as f64);
        // U and V are monotone in X and Y (also after rounding), so their extremes over
        // the image are at the four corners; one cell of margin covers the `+1` corners.
        let (x0, x1) = (cols[0], cols[cols.len() - 1]);
        let (y0, y1) = (rows[0], rows[rows.len() - 1]);
        let corners = [(x0, y0), (x0, y1), (x1, y0), (x1, y1)];
        let us = corners.map(|(x, y)| floor_i64(af * x - bf * y));
        let vs = corners.map(|(x, y)| floor_i64(bf * x + af * y));
        let (u_min, u_max) = (us.iter().min().unwrap() - 1, us.iter().max().unwrap() + 2);
        let (v_min, v_max) = (vs.iter().min().unwrap() - 1, vs.iter().max().unwrap() + 2);
        // Gradients of the canonical representatives (u, v) ∈ [0, A) × [0, B), then the
        // table over the image's bounding box, walking each lattice row with f1 wraps.
        let reps: Vec<[f64; 2]> = (0..la)
            .flat_map(|u| (0..lb).map(move |v| lattice_gradient(key, u as u64, v as u64)))
            .collect();
        let stride = (u_max - u_min + 1) as usize;
        let mut grads = Vec::with_capacity(stride * (v_max - v_min + 1) as usize);
        for v in v_min..=v_max {
            let (mut cu, mut cv) = canonical(la, lb, lc, u_min, v);
            for _ in 0..stride {
                grads.push(reps[(cu * lb + cv) as usize]);
                cu += 1;
                if cu == la {
                    cu = 0;
                    cv -= lc;
                    if cv < 0 {
                        cv += lb;
                    }
                }
            }
        }
        Octave {
            amp: spec.amp,
            fold: spec.fold,
            a: af,
            b: bf,
            u_min: u_min as f64,
            v_min: v_min as f64,
            stride,
            grads,
            cols,
            rows,
        }
    }

    /// Periodic 2D Perlin gradient noise at image-lattice coordinates `(x, y)`; range
    /// about `[-0.71, 0.71]`. Precondition: `(x, y)` is one of this octave's texel samples
    /// (or close enough that the table's one-cell margin covers it).
    #[inline(always)]
    fn noise(&self, x: f64, y: f64) -> f64 {
        // Lattice coordinates relative to the table origin: positive by construction.
        let u = (self.a * x - self.b * y) - self.u_min;
        let v = (self.b * x + self.a * y) - self.v_min;
        let (iu, tu) = floor_split(u);
        let (iv, tv) = floor_split(v);
        let i = iv * self.stride + iu;
        let (low, high) = (&self.grads[i..i + 2], &self.grads[i + self.stride..i + self.stride + 2]);
        let (g00, g10, g01, g11) = (low[0], low[1], high[0], high[1]);
        let (tu1, tv1) = (tu - 1.0, tv - 1.0);
        let n00 = g00[0] * tu + g00[1] * tv;
        let n10 = g10[0] * tu1 + g10[1] * tv;
        let n01 = g01[0] * tu + g01[1] * tv1;
        let n11 = g11[0] * tu1 + g11[1] * tv1;
        let (su, sv) = (fade(tu), fade(tv));
        let p = n00 + su * (n10 - n00);
        let q = n01 + su * (n11 - n01);
        p + sv * (q - p)
    }
}

/// Evaluates `Σ_k amp_k · g_k(noise_k(x, y))` for every texel (row-major), where `g_k` is
/// `|·|` for folded octaves and the identity otherwise.
fn fractal_field(width: u32, height: u32, seed: u64, stream_base: u64, specs: &[OctaveSpec]) -> Vec<f64> {
    let octaves: Vec<Octave> = specs
        .par_iter()
        .enumerate()
        .map(|(k, &spec)| Octave::new(spec, width, height, seed, stream_base + k as u64))
        .collect();
    let w = width as usize;
    let mut field = vec![0.0f64; w * height as usize];
    field.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        // Octaves are accumulated in a fixed order for every texel.
        for oct in &octaves {
            let oy = oct.rows[y];
            if oct.fold {
                for (v, &ox) in row.iter_mut().zip(&oct.cols) {
                    *v += oct.amp * oct.noise(ox, oy).abs();
                }
            } else {
                for (v, &ox) in row.iter_mut().zip(&oct.cols) {
                    *v += oct.amp * oct.noise(ox, oy);
                }
            }
        }
    });
    field
}

/// Quantises `v ∈ [0, 1]` to a byte: `clamp(floor(v·255 + 0.5), 0, 255)`.
#[inline]
fn quantise(v: f64) -> u8 {
    let q = v * 255.0 + 0.5;
    if q < 1.0 {
        0 // floor(q) ≤ 0
    } else if q >= 255.0 {
        255
    } else {
        q as u8 // truncation is floor for q ≥ 1
    }
}

/// Normalises a raw field to bytes: `quantise(0.5 + (v − mean) / (2·2.5·σ))`, so the mean
/// lands on mid-grey and ±2.5σ spans the byte range. Mean and σ are summed per row, then
/// over rows in order (deterministic). A constant field (σ = 0) becomes all 128.
fn normalise_to_bytes(width: u32, height: u32, field: &[f64]) -> Image<u8> {
    let w = width as usize;
    let n = field.len() as f64;
    let row_sums: Vec<f64> = field.par_chunks(w).map(|r| r.iter().sum()).collect();
    let mean = row_sums.iter().sum::<f64>() / n;
    let row_sq: Vec<f64> = field
        .par_chunks(w)
        .map(|r| r.iter().map(|&v| (v - mean) * (v - mean)).sum())
        .collect();
    let var = row_sq.iter().sum::<f64>() / n;
    let sigma = var.sqrt();
    let data = if sigma > 1e-12 {
        let scale = 1.0 / (2.0 * NORMALISE_SIGMAS * sigma);
        field.par_iter().map(|&v| quantise(0.5 + (v - mean) * scale)).collect()
    } else {
        vec![128u8; field.len()]
    };
    Image { width, height, data }
}

/// The empty image of a degenerate size (`width` or `height` is 0).
fn empty<T>(width: u32, height: u32) -> Image<T> {
    Image {
        width,
        height,
        data: Vec::new(),
    }
}

// ---------------------------------------------------------------------------------------
// Public textures
// ---------------------------------------------------------------------------------------

/// Hash stream bases, one per texture, so the textures are independent for one seed.
const STREAM_PAPER: u64 = 0x7061_7065_7200_0000; // "paper"
const STREAM_TURBULENCE: u64 = 0x7475_7262_0000_0000; // "turb"

/// An [`OctaveSpec`] (keeps the octave tables one line per octave).
const fn octave(cell_x: f64, cell_y: f64, amp: f64, fold: bool, rot: (i64, i64)) -> OctaveSpec {
    OctaveSpec {
        cell_x,
        cell_y,
        amp,
        fold,
        rot,
    }
}

/// The paper grain octaves, in texels (see [`paper_grain`]).
const PAPER_OCTAVES: [OctaveSpec; 4] = [
    octave(64.0, 64.0, 0.30, false, (2, 1)), // broad mottling of the sheet
    octave(3.0, 3.0, 1.0, false, (3, 1)),    // the cold-press tooth
    octave(1.6, 1.6, 0.4, false, (1, -2)),   // fine roughness
    octave(24.0, 2.5, 0.12, false, (1, 0)),  // fibres along the machine direction
];

/// Paper grain height field, grey bytes (`0..=255` maps to `[0, 1]` by `/255`).
///
/// A fine-scale fractal sum of periodic Perlin gradient noise that reads as the tooth of
/// cold-press watercolour paper, `h(x, y) = Σ_k a_k · noise_k(x, y)`, with lattice cells
/// (in texels) and weights: 3×3 (1.0, the paper's tooth), 1.6×1.6 (0.4, fine roughness),
/// 64×64 (0.30, broad mottling of the sheet) and a faint anisotropic 24×2.5 octave (0.12,
/// fibres along the x axis). The tooth is a fine grain of a few pixels: a coarser one
/// (a 7-texel octave was the first design) lights, through [`paper_normals`], as a
/// sheet of worm-like ridges. The isotropic lattices are turned by integer rotations
/// (atan 1/3, −atan 2, atan 1/2) so no lattice axis lines up with the image. Feature sizes
/// are in texels, so the grain keeps its scale at every resolution (one texel per pixel is
/// the intended use). The raw sum is normalised by its own statistics,
/// `byte = clamp(floor((0.5 + (h − mean)/(5σ))·255 + 0.5), 0, 255)`: the mean sits at
/// about 128 and ±2.5σ spans the byte range (about 1% of texels saturate).
///
/// Preconditions: none. Any size works and the result tiles seamlessly under repeat
/// addressing (the lattice of every octave is periodic over the image); a size with
/// `width == 0` or `height == 0` gives an empty image. Deterministic in
/// `(width, height, seed)` on every platform.
///
/// See also: [`paper_normals`] (derived from this), [`ProceduralTextures::generate`]. CPU-
/// only: uploaded to the GPU byte for byte as an `R8Unorm` texture.
pub fn paper_grain(width: u32, height: u32, seed: u64) -> Image<u8> {
    if width == 0 || height == 0 {
        return empty(width, height);
    }
    let field = fractal_field(width, height, seed, STREAM_PAPER, &PAPER_OCTAVES);
    normalise_to_bytes(width, height, &field)
}

/// The coarsest turbulence octave's lattice cell, as a fraction of the shorter image side.
const TURBULENCE_COARSEST: f64 = 1.0 / 10.0;
/// The finest turbulence octave's lattice cell, in texels (finer octaves are dropped).
const TURBULENCE_FINEST_CELL: f64 = 6.0;
/// At most this many turbulence octaves.
const TURBULENCE_MAX_OCTAVES: usize = 8;

/// The turbulence octaves for an image whose shorter side is `short` texels: cell
/// `c_k = short/10 / 2^k` with weight `2^-k`, for `k = 0, 1, …` while `c_k ≥ 6` texels
/// (at least one octave, at most 8).
fn turbulence_octaves(short: u32) -> Vec<OctaveSpec> {
    let mut cell = f64::from(short) * TURBULENCE_COARSEST;
    let mut amp = 1.0;
    let mut specs = Vec::new();
    while specs.is_empty() || (cell >= TURBULENCE_FINEST_CELL && specs.len() < TURBULENCE_MAX_OCTAVES) {
        const ROTATIONS: [(i64, i64); 4] = [(2, 1), (1, -2), (3, 1), (-1, 3)];
        let rot = ROTATIONS[specs.len() % ROTATIONS.len()];
        specs.push(octave(cell, cell, amp, true, rot));
        cell *= 0.5;
        amp *= 0.5;
    }
    specs
}

/// Perlin turbulence, grey bytes: the fractal sum of `|noise|` over octaves (Perlin 1985).
///
/// `t(x, y) = Σ_k 2^-k · |noise_k(x, y)|`, where octave `k` has a periodic lattice of cell
/// `c_k = min(width, height)/10 / 2^k` texels, for every `k` with `c_k ≥ 6` texels (at
/// least one octave, at most 8).
/// Successive octaves use different integer lattice rotations, so no crease direction is
/// favoured. The `|·|` folds make the dark
/// creases and soft cloudy blobs of pigment flow. The sum is normalised by its own
/// statistics, `byte = clamp(floor((0.5 + (t − mean)/(5σ))·255 + 0.5), 0, 255)`: mean
/// about 128, ±2.5σ spans the byte range. Features scale with the image: the default set
/// is generated at the fixed [`TILE`] (1024²), whose cells are 102.4, 51.2, 25.6, 12.8 and
/// 6.4 texels. The passes read the turbulence magnified
/// ([`crate::common::TURBULENCE_MAGNIFICATION`], two pixels per texel), so on screen the
/// cells are 204.8 to 12.8 px at every frame size (a 1920×1080 frame's own size gave 216 to
/// 13.5), and the tile repeats every 2048 px.
///
/// Preconditions: none. Any size works and the result tiles seamlessly under repeat
/// addressing; `width == 0` or `height == 0` gives an empty image. Deterministic in
/// `(width, height, seed)` on every platform, and independent of [`paper_grain`] for the
/// same seed.
///
/// See also: [`ProceduralTextures::generate`]. CPU-only: uploaded to the GPU byte for byte
/// as an `R8Unorm` texture.
pub fn turbulence(width: u32, height: u32, seed: u64) -> Image<u8> {
    if width == 0 || height == 0 {
        return empty(width, height);
    }
    let specs = turbulence_octaves(width.min(height));
    let field = fractal_field(width, height, seed, STREAM_TURBULENCE, &specs);
    normalise_to_bytes(width, height, &field)
}

/// Encodes a unit-vector component `c ∈ [-1, 1]` as `round((c·0.5 + 0.5)·255)`.
#[inline]
fn encode_unit(c: f64) -> u8 {
    quantise(c * 0.5 + 0.5)
}

/// Paper normal map derived from a grain height field, RGBA bytes.
///
/// With `h = byte/255` and repeat addressing, the central differences are
/// `dx = (h[x+1, y] − h[x−1, y]) / 2` and `dr = (h[x, y+1] − h[x, y−1]) / 2` (rows grow
/// downwards). In the tangent frame x right, y **up**, z out of the paper, the slope
/// along y is `∂h/∂y = −dr` (row 0 is the top), so the normal is
/// `n = normalize(−s·∂h/∂x, −s·∂h/∂y, 1) = normalize(−s·dx, s·dr, 1)` with bump strength
/// `s =` [`PAPER_BUMP_STRENGTH`] (2.0). It is encoded
/// `rgb = clamp(floor((n·0.5 + 0.5)·255 + 0.5), 0, 255)`, `a = 255`; decode with
/// `n ≈ rgb/255·2 − 1`. A flat grain gives `(128, 128, 255, 255)`, and `z > 0` always.
///
/// Preconditions: `grain.data.len() == width·height` (as for every [`Image`]); an empty
/// grain gives an empty map of the same size. The map tiles whenever the grain does.
///
/// See also: [`paper_grain`], [`ProceduralTextures::generate`]. CPU-only: uploaded to the
/// GPU byte for byte as an `Rgba8Unorm` texture.
pub fn paper_normals(grain: &Image<u8>) -> Image<[u8; 4]> {
    let (width, height) = (grain.width, grain.height);
    if grain.is_empty() {
        return empty(width, height);
    }
    let (w, h) = (width as usize, height as usize);
    let lut = normal_lut();
    let mut data = vec![[0u8; 4]; w * h];
    // Repeat addressing, precomputed: the left/right neighbour column of every column.
    let wrap = |i: i64, n: usize| i.rem_euclid(n as i64) as usize;
    let left: Vec<usize> = (0..w).map(|x| wrap(x as i64 - 1, w)).collect();
    let right: Vec<usize> = (0..w).map(|x| wrap(x as i64 + 1, w)).collect();
    data.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        let at = |yy: usize| &grain.data[yy * w..(yy + 1) * w];
        let (mid, up, down) = (at(y), at(wrap(y as i64 - 1, h)), at(wrap(y as i64 + 1, h)));
        for (x, out) in row.iter_mut().enumerate() {
            let dx = i32::from(mid[right[x]]) - i32::from(mid[left[x]]);
            let dr = i32::from(down[x]) - i32::from(up[x]);
            *out = lut[normal_lut_index(dx, dr)];
        }
    });
    Image { width, height, data }
}

/// The encoded normal for byte differences `dx = g[x+1] − g[x−1]` and
/// `dr = g[row+1] − g[row−1]` (each in `−255..=255`): the formula of [`paper_normals`].
fn encode_normal(dx: i32, dr: i32) -> [u8; 4] {
    let s = PAPER_BUMP_STRENGTH;
    let (nx, ny) = (-s * (f64::from(dx) / 510.0), s * (f64::from(dr) / 510.0));
    let len = (nx * nx + ny * ny + 1.0).sqrt();
    [
        encode_unit(nx / len),
        encode_unit(ny / len),
        encode_unit(1.0 / len),
        255,
    ]
}

/// Index of `(dx, dr)` in [`normal_lut`].
#[inline]
fn normal_lut_index(dx: i32, dr: i32) -> usize {
    (dr + 255) as usize * 511 + (dx + 255) as usize
}

/// [`encode_normal`] for every `(dx, dr) ∈ [−255, 255]²` (511² entries, built once per
/// process): the normal map needs one lookup per texel instead of a `sqrt` and three
/// divisions, with identical bytes.
fn normal_lut() -> &'static [[u8; 4]] {
    static LUT: std::sync::OnceLock<Vec<[u8; 4]>> = std::sync::OnceLock::new();
    LUT.get_or_init(|| {
        (0..511 * 511)
            .into_par_iter()
            .map(|i| encode_normal(i % 511 - 255, i / 511 - 255))
            .collect()
    })
}

/// The edge of the square tile at which the default textures are generated
/// ([`ProceduralTextures::tile`]), whatever the frame's size: 1024 texels.
///
/// The textures tile seamlessly, and every pass reads them with repeat addressing, so one
/// tile serves frames of every size: the paper grain and its normals one texel per pixel at
/// the default texture scale, the turbulence two pixels per texel
/// ([`crate::common::TURBULENCE_MAGNIFICATION`]). So the paper repeats every 1024 px and
/// the turbulence every 2048 px, and a 1920×1080 frame shows no repeat of either; the
/// turbulence's cells on screen, 204.8 to 12.8 px, are within 6% of the 216 to 13.5 px
/// that generating at that frame's own size gave. The tile takes a third of the time that
/// generating at 1920×1080 took, and the same at every frame size.
pub const TILE: u32 = 1024;

/// How many seeds' tiles [`ProceduralTextures::tile`] keeps in process (6 MiB each).
pub const TILE_CACHE_SEEDS: usize = 4;

/// The three default procedural textures at one size.
///
/// See also: [`paper_grain`], [`turbulence`], [`paper_normals`], [`TILE`]. CPU-only: the GPU
/// crate uploads `paper` and `turbulence` as `R8Unorm` and `normals` as `Rgba8Unorm`, byte
/// for byte.
#[derive(Clone, Debug, PartialEq)]
pub struct ProceduralTextures {
    /// Paper grain height field ([`paper_grain`]).
    pub paper: Image<u8>,
    /// Perlin turbulence ([`turbulence`]).
    pub turbulence: Image<u8>,
    /// Paper normal map, derived from `paper` ([`paper_normals`]).
    pub normals: Image<[u8; 4]>,
}

impl ProceduralTextures {
    /// Generates all three at `width × height` from `seed`:
    /// `paper = paper_grain(w, h, seed)`, `turbulence = turbulence(w, h, seed)`,
    /// `normals = paper_normals(&paper)`.
    ///
    /// Preconditions: none (a zero dimension gives three empty images). Deterministic in
    /// `(width, height, seed)`; the two grey layers are generated in parallel, which does
    /// not affect the bytes.
    ///
    /// See also: [`ProceduralTextures::tile`], the set every frame uses by default.
    pub fn generate(width: u32, height: u32, seed: u64) -> Self {
        let (paper, turbulence) = rayon::join(|| paper_grain(width, height, seed), || turbulence(width, height, seed));
        let normals = paper_normals(&paper);
        ProceduralTextures {
            paper,
            turbulence,
            normals,
        }
    }

    /// The default textures of `seed`: [`ProceduralTextures::generate`]`(TILE, TILE, seed)`,
    /// one [`TILE`]-square tile whatever the frame's size. Cached in process: the last
    /// [`TILE_CACHE_SEEDS`] seeds asked for are generated once and then shared.
    ///
    /// Preconditions: none. Deterministic in `seed`.
    pub fn tile(seed: u64) -> Arc<Self> {
        static CACHE: Mutex<VecDeque<(u64, Arc<ProceduralTextures>)>> = Mutex::new(VecDeque::new());
        let lookup = |cache: &mut VecDeque<(u64, Arc<ProceduralTextures>)>| {
            let i = cache.iter().position(|(s, _)| *s == seed)?;
            let hit = cache.remove(i)?;
            cache.push_back(hit.clone());
            Some(hit.1)
        };
        // A poisoned lock only means another thread panicked while holding it; the cache
        // holds finished sets only, so it is still sound to use.
        let cached = lookup(&mut CACHE.lock().unwrap_or_else(|e| e.into_inner()));
        if let Some(t) = cached {
            return t;
        }
        // Generated outside the lock, so that other seeds are not held up.
        let t = Arc::new(ProceduralTextures::generate(TILE, TILE, seed));
        let mut cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
        if lookup(&mut cache).is_none() {
            if cache.len() >= TILE_CACHE_SEEDS {
                cache.pop_front();
            }
            cache.push_back((seed, t.clone()));
        }
        t
    }

    /// The named texture's bytes, row-major (4 bytes per texel for the normal map), exactly
    /// as uploaded to the GPU.
    pub fn bytes(&self, kind: TextureKind) -> &[u8] {
        match kind {
            TextureKind::PaperGrain => &self.paper.data,
            TextureKind::Turbulence => &self.turbulence.data,
            TextureKind::PaperNormals => self.normals.data.as_flattened(),
        }
    }
}

/// A fingerprint of this module's source, the generator of every procedural texture: the
/// FNV-1a ([`fnv1a64`]) of `texture.rs`. Caches of generated textures
/// (`inkwash_engine::texture_cache`) key on it, so any change to the generator misses them.
pub const GENERATOR_KEY: u64 = fnv1a64(include_bytes!("texture.rs"));

/// 64-bit FNV-1a hash of `bytes`: `h = 0xcbf29ce484222325`, then for each byte
/// `h = (h ^ byte) · 0x100000001b3` (wrapping). Used to pin texture contents in tests.
///
/// Preconditions: none (the empty slice hashes to the offset basis).
///
/// See also: [`ProceduralTextures::bytes`] for the bytes of a texture.
pub const fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h = FNV1A64_BASIS;
    let mut i = 0;
    // A `while` over the index, so that it runs in `const` too (`GENERATOR_KEY`).
    while i < bytes.len() {
        h = fnv1a64_step(h, bytes[i] as u64);
        i += 1;
    }
    h
}

/// The 64-bit FNV-1a offset basis, where every [`fnv1a64`] starts.
pub const FNV1A64_BASIS: u64 = 0xcbf2_9ce4_8422_2325;

/// One 64-bit FNV-1a step, `(h ^ v) · 0x100000001b3` (wrapping): `v` is a byte in
/// [`fnv1a64`], a 64-bit word in the texture cache's checksum.
pub const fn fnv1a64_step(h: u64, v: u64) -> u64 {
    (h ^ v).wrapping_mul(0x0000_0100_0000_01b3)
}

#[cfg(test)]
mod tests;
