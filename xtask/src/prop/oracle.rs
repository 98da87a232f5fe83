//! The acceptance oracle: for each output texel of a post pass, the set of values a
//! conforming GPU may produce from exactly these inputs, as a short list of candidate boxes
//! (one per outcome of a decision that rounding can flip), each channel a [`V`].
//!
//! # What it is, and why
//!
//! The GPU runs the same formulas as the CPU mirror in the same order, but Vulkan lets it
//! (a) contract `a·b + c` into an FMA, (b) divide within 2.5 ULP, (c) take `sqrt` within its
//! inherited precision and (d) flush denormals. A fixed tolerance on `|gpu − cpu|` is either
//! too loose to catch bugs or wrong where the formula amplifies a rounding difference: a
//! huge β turns one ULP of the grey value into a large change of density; a texel coordinate
//! of 60 000 has an ULP of 2⁻⁸ texel; the ink silhouette divides by a width as small as
//! 10⁻⁶; and *decisions* (edge measure > threshold, the cel bands, `is_white`, which
//! bilinear cell `floor` picks) can go either way within rounding of the boundary.
//!
//! So the oracle follows the WGSL step by step in interval arithmetic (f64 bounds), widening
//! each step by the error bound of that step, and branching where a decision is within that
//! error of its boundary (both outcomes become candidates; a decision clear of its boundary,
//! or one on exact values, has one outcome). Bounds, with u = 2⁻²⁴ (f32 unit roundoff):
//!
//! | step | bound (on top of the exact interval of its inputs) |
//! |---|---|
//! | `texture_position` `q / scale` | 2.5 ULP relative (5u); exact when scale = 1 |
//! | `turbulence_position` `q / (2·scale)` | the same; exact when scale = 1 (a halving) |
//! | `p = q − 0.5` | 1 ULP of p |
//! | bilinear (3 `lerp`s) | 10u·max\|tap\| + 3·2⁻¹²⁶ (a flushed denormal intermediate per lerp); exact when the four taps are equal or both weights are 0 |
//! | `intensity` | 11u (two adds, a division); exact for black |
//! | `edge_measure` | 16u·m (nine adds and abs-differences, one division); exact when every difference is exactly 0 |
//! | `darken` (eq. 3.1) | 8u·max(1, \|C'\|) before the clamp; exact for C ∈ {0, 1} or d = 1 |
//! | `density` (eq. 3.2) | 2u·(1 + \|β\|/2 + \|d\|); exact for β = 0 or I = 0.5 |
//! | `wobble_offset`, `q + o·size` | u·\|o\|, then u·(\|o·size\| + \|pos\|)·2; exact for D = 0 |
//! | paper `normalize` + `dot` | 20u, plus 2·(box half-diagonal)/\|n\| for the direction; any diffuse in [0, 1] when the box reaches 0 |
//! | paper `1 − s + s·diffuse`, `c·k` | 3u·(1 + 2\|s\|), then u·\|c·k\|; exact for s = 0 |
//! | ink diffusion: reach, weights, the two sums, their quotient | 5u; u, 5u, u·max(1, ·); (2n + 2)u of the sum over n taps; 5u, then u (see `ink_diffusion_px`) |
//! | abstraction: minima and maxima of clamped channels (NaN, denormals → 0) | exact (see `abstraction_candidates`) |
//! | bleeding: per draw, the decisions exact or both; `q − s` u (+ 2⁻¹²⁶, a flushed denormal), `w·(q − s)` u, the sum (n + 1)u of its magnitude, `/ W` 5u, `s + ·` u; the blend's `5·α` u, then `c + (B − c)·m` u each | see `bleeding_draw`, `bleeding_candidates` |
//! | `paper_tint` `c·paper` | u·\|c·paper\| (one product, no sum to contract); exact for a paper channel of 1 or 0 |
//!
//! Identical inputs give identical results (the GPU is deterministic), so a neighbour whose
//! colour is bit-identical to the centre's contributes exactly 0 to the edge measure: that
//! keeps threshold 0 decisions on flat regions exact.
//!
//! The f32 CPU mirror is one conforming evaluation, so it must lie inside the oracle's set:
//! [`super`] checks that on every case (a violation is reported as a bug of this file, not of
//! the shader). The f32 and f64 mirror results are also accepted directly (the f64 mirror
//! takes the exact-arithmetic side of every decision).

use inkwash_math::image::Image;
use inkwash_math::post::PostParams;

use super::value::{f32_down, f32_up, F32_MIN_NORMAL, U, V};

/// One candidate colour: a set per channel.
pub type C3 = [V; 3];

/// An exact colour as a shader reads it from an `rgba32float` texture (denormals may be
/// flushed).
pub fn input3(c: [f32; 3]) -> C3 {
    c.map(V::input)
}

/// `clamp01`: NaN → 0, then clamp (exact).
pub fn clamp01(v: V) -> V {
    clamp01_nan_as(v, 0.0)
}

/// The clamp to \[0,1\] with a NaN read as `nan_as` (exact): [`clamp01`] (0) and the ink
/// diffusion's `ink_channel` (1).
fn clamp01_nan_as(v: V, nan_as: f64) -> V {
    let mut r = v.map_monotone(|x| x.clamp(0.0, 1.0));
    r.nan = false;
    if v.nan {
        r = r.join(V::exact(nan_as));
    }
    r
}

/// `1 − v`, exactly (the caller adds the subtraction's rounding); a NaN is dropped.
fn one_minus(v: V) -> V {
    V::of([1.0 - v.hi, 1.0 - v.lo])
}

/// The points, as `(cell, fraction)`, where a piecewise-bilinear function of one coordinate
/// in `[lo, hi]` can take its extremes: the ends, and at every integer (cell boundary) `k`
/// between both the limit of the cell below (`(k − 1, 1)`) and the start of the cell above
/// (`(k, 0)`). They differ where a tap is not finite (a NaN or ∞ tap of the cell above
/// poisons its start but not the cell below), so both are evaluated. `None` when the range
/// spans more than a few cells (then the hull of the taps is used).
fn axis_points(lo: f64, hi: f64) -> Option<Vec<(f64, f64)>> {
    let at = |x: f64| (x.floor(), x - x.floor());
    if lo == hi {
        return Some(vec![at(lo)]);
    }
    let (a, b) = (lo.floor(), hi.floor());
    if b - a > 4.0 {
        return None;
    }
    let mut v = vec![at(lo)];
    let mut k = a + 1.0;
    while k <= hi {
        v.push((k - 1.0, 1.0));
        v.push((k, 0.0));
        k += 1.0;
    }
    if hi != b {
        v.push(at(hi));
    }
    Some(v)
}

fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + (b - a) * t
}

/// The set of bilinear samples (`chans` channels) at positions `p` (already `q − 0.5` and
/// clamped, as `bilinear_setup` leaves it) in the box `px × py`, with `tap(i, j)` the
/// (addressed) texel.
fn bilinear_box(px: V, py: V, chans: usize, tap: &dyn Fn(i32, i32) -> [f64; 3]) -> C3 {
    let mut out = [V::EMPTY; 3];
    let (xs, ys) = (axis_points(px.lo, px.hi), axis_points(py.lo, py.hi));
    match (xs, ys) {
        (Some(xs), Some(ys)) => {
            for &(ix, fx) in &xs {
                for &(iy, fy) in &ys {
                    let (ix, iy) = (ix as i32, iy as i32);
                    let t = [tap(ix, iy), tap(ix + 1, iy), tap(ix, iy + 1), tap(ix + 1, iy + 1)];
                    for (k, o) in out.iter_mut().enumerate().take(chans) {
                        let v = lerp(lerp(t[0][k], t[1][k], fx), lerp(t[2][k], t[3][k], fx), fy);
                        let equal = t.iter().all(|tt| tt[k].to_bits() == t[0][k].to_bits());
                        let exact = equal || (fx == 0.0 && fy == 0.0);
                        let m = t
                            .iter()
                            .fold(0f64, |m, tt| if tt[k].is_finite() { m.max(tt[k].abs()) } else { m });
                        let mut s = V::exact(v);
                        if !exact {
                            // Rounding, plus the flush of a denormal intermediate in each of
                            // the three lerps (each loses less than the smallest normal).
                            s = s.widen(10.0 * U * m + 3.0 * super::value::F32_MIN_NORMAL);
                        } else if v.abs() < super::value::F32_MIN_NORMAL && v != 0.0 {
                            s = s.join(V::exact(0.0)); // a denormal texel may be flushed
                        }
                        // An infinite tap with weight 0 gives NaN in f32 as in f64; a
                        // weight that rounding may make 0 or not can give either.
                        if t.iter().any(|tt| !tt[k].is_finite()) && !exact {
                            s = s.join(V::NAN);
                        }
                        *o = o.join(s);
                    }
                }
            }
        }
        _ => {
            // Many cells: every sample is a convex combination of taps in the window.
            let (x0, x1) = (px.lo.floor() as i64, px.hi.floor() as i64 + 1);
            let (y0, y1) = (py.lo.floor() as i64, py.hi.floor() as i64 + 1);
            let step = |a: i64, b: i64| ((b - a) / 512).max(1);
            let (sx, sy) = (step(x0, x1), step(y0, y1));
            let mut y = y0;
            while y <= y1 {
                let mut x = x0;
                while x <= x1 {
                    let t = tap(x as i32, y as i32);
                    for (k, o) in out.iter_mut().enumerate().take(chans) {
                        *o = o.join(V::exact(t[k]));
                        if !t[k].is_finite() {
                            *o = o.join(V::NAN);
                        }
                    }
                    x += sx;
                }
                y += sy;
            }
            for o in out.iter_mut().take(chans) {
                *o = o.widen(10.0 * U * o.magnitude());
            }
        }
    }
    out
}

/// `bilinear_setup`'s `p`: `q − 0.5` (one correctly rounded f32 subtraction, monotone, so
/// the bounds round outwards), clamped to `[lo, hi]`, NaN → lo.
fn setup_axis(q: V, lo: f64, hi: f64) -> V {
    let mut p = if q.is_empty_range() {
        V::EMPTY
    } else {
        V {
            lo: f64::from(f32_down(q.lo - 0.5)),
            hi: f64::from(f32_up(q.hi - 0.5)),
            nan: false,
        }
    };
    p.nan = false;
    let mut r = p.map_monotone(|x| x.clamp(lo, hi));
    if q.nan {
        r = r.join(V::exact(lo));
    }
    r
}

/// `bilinear_repeat` (`bilinear_repeat3` for 3 channels) of `img` at texel-space `q`.
pub fn sample_repeat(img: &dyn Fn(u32, u32) -> [f64; 3], size: (u32, u32), chans: usize, q: [V; 2]) -> C3 {
    let lim = inkwash_math::common::COORD_LIMIT;
    let px = setup_axis(q[0], -lim, lim);
    let py = setup_axis(q[1], -lim, lim);
    let tap = |i: i32, j: i32| {
        img(
            inkwash_math::common::repeat_texel(i, size.0),
            inkwash_math::common::repeat_texel(j, size.1),
        )
    };
    bilinear_box(px, py, chans, &tap)
}

/// `bilinear_clamp` of `img` at texel-space `q`.
pub fn sample_clamp(img: &Image<[f32; 3]>, q: [V; 2]) -> C3 {
    let px = setup_axis(q[0], -1.0, f64::from(img.width));
    let py = setup_axis(q[1], -1.0, f64::from(img.height));
    let tap = |i: i32, j: i32| img.load_clamped(i, j).map(tap_value);
    bilinear_box(px, py, 3, &tap)
}

/// A tap as the shader reads it (denormals kept: the flush is allowed for by widening).
fn tap_value(x: f32) -> f64 {
    f64::from(x)
}

/// `texture_position(q, scale)` for the pixel centre of `(x, y)`: `q / scale`, within
/// 2.5 ULP (exact for scale 1).
pub fn texture_position(x: u32, y: u32, scale: f32) -> [V; 2] {
    pixel_over(x, y, scale, scale == 1.0)
}

/// `turbulence_position(q, scale)` for the pixel centre of `(x, y)`: `q / (2·scale)` (the
/// product is exact), within 2.5 ULP; exact for scale 1, a division by two.
pub fn turbulence_position(x: u32, y: u32, scale: f32) -> [V; 2] {
    let magnified = scale * inkwash_math::common::TURBULENCE_MAGNIFICATION as f32;
    pixel_over(x, y, magnified, scale == 1.0)
}

/// The pixel centre of `(x, y)` divided by `divisor`: exact where `exact` (the division is
/// by a power of two), else within 2.5 ULP (5u relative).
fn pixel_over(x: u32, y: u32, divisor: f32, exact: bool) -> [V; 2] {
    let q = [f64::from(x) + 0.5, f64::from(y) + 0.5];
    q.map(|c| {
        let t = c / f64::from(divisor);
        if exact {
            V::exact(t)
        } else {
            V::exact(t).widen(5.0 * U * t.abs())
        }
    })
}

/// The textures as f32 texel values (`byte / 255`, what `textureLoad` returns).
pub struct Tex<'a> {
    /// Paper grain.
    pub paper: &'a Image<f32>,
    /// Turbulence.
    pub turbulence: &'a Image<f32>,
    /// Normal map.
    pub normals: &'a Image<[f32; 3]>,
}

/// How far a texture tap may be from `byte / 255`: every texture is `Rgba8Unorm`, and
/// lavapipe converts a texel byte as `byte · (1/255)`, which is not correctly rounded (±1
/// ULP of `byte / 255`, at most `u` for a value below 1; 255 gives exactly 1). A bilinear
/// sample is a convex combination of its taps, so it moves by at most the same. Harmless
/// where a sample is used as it is, but `g − ½` (the centred wobble), `1 − h` (granulation),
/// `B − h` (dry brush) and `2n − 1` (the normals) cancel, so it is kept for every sample,
/// here and only here.
const UNORM8_TAP: f64 = U;

fn grey_sample(img: &Image<f32>, q: [V; 2]) -> V {
    let f = |x: u32, y: u32| {
        let v = f64::from(img.get(x, y));
        [v, v, v]
    };
    sample_repeat(&f, (img.width, img.height), 1, q)[0].widen(UNORM8_TAP)
}

fn rgb_sample(img: &Image<[f32; 3]>, q: [V; 2]) -> C3 {
    let f = |x: u32, y: u32| img.get(x, y).map(f64::from);
    sample_repeat(&f, (img.width, img.height), 3, q).map(|v| v.widen(UNORM8_TAP))
}

/// `wobble_offset(paper, d, centred)`.
fn wobble_offset(g: V, d: f32, centred: bool) -> V {
    let g0 = clamp01(g);
    let gc = if centred {
        let s = g0.map_monotone(|x| x - 0.5);
        // Exact (Sterbenz) for g0 in [0.25, 1]; else one rounding.
        if g0.lo >= 0.25 {
            s
        } else {
            s.widen(0.5 * U)
        }
    } else {
        g0
    };
    let d = f64::from(d);
    if d == 0.0 {
        return V::exact(0.0);
    }
    let o = V::of([gc.lo * d, gc.hi * d]);
    o.widen(U * o.magnitude())
}

/// One pixel of the wobble pass.
pub fn wobble_px(input: &Image<[f32; 3]>, paper: &Image<f32>, x: u32, y: u32, p: &PostParams<f32>) -> C3 {
    let t = texture_position(x, y, p.texture_scale);
    let g = grey_sample(paper, t);
    let o = wobble_offset(g, p.wobble, p.wobble_centred);
    let q = [f64::from(x) + 0.5, f64::from(y) + 0.5];
    let size = [f64::from(input.width), f64::from(input.height)];
    let pos = [0, 1].map(|k| {
        if o.single() == Some(0.0) {
            return V::exact(q[k]);
        }
        let r = V::of([q[k] + o.lo * size[k], q[k] + o.hi * size[k]]);
        r.widen(2.0 * U * (o.magnitude() * size[k] + r.magnitude()))
    });
    sample_clamp(input, pos)
}

/// `intensity(c)`.
pub fn intensity(c: &C3) -> V {
    let k = c.map(clamp01);
    if k.iter().any(V::is_empty_range) {
        return V::EMPTY;
    }
    let lo = (k[0].lo + k[1].lo + k[2].lo) / 3.0;
    let hi = (k[0].hi + k[1].hi + k[2].hi) / 3.0;
    let r = V { lo, hi, nan: false };
    if r.single() == Some(0.0) {
        r
    } else {
        r.widen(11.0 * U)
    }
}

/// True when two colour sets are one and the same exact value (so the GPU computed the
/// same thing from them).
fn same(a: &C3, b: &C3) -> bool {
    (0..3).all(|k| match (a[k].single(), b[k].single()) {
        (Some(x), Some(y)) => x.to_bits() == y.to_bits(),
        _ => false,
    })
}

/// `edge_measure` of the 3×3 neighbourhood `n` (row-major, centre at `[1][1]`).
pub fn edge_measure(n: &[[C3; 3]; 3]) -> V {
    let centre = &n[1][1];
    let ic = intensity(centre);
    let mut others: Vec<V> = Vec::new();
    for (r, row) in n.iter().enumerate() {
        for (c, col) in row.iter().enumerate() {
            if (r, c) == (1, 1) || same(col, centre) {
                continue; // exactly 0
            }
            others.push(intensity(col));
        }
    }
    if others.is_empty() {
        return V::exact(0.0);
    }
    let dmin = |x: f64, i: &V| (i.lo - x).max(x - i.hi).max(0.0);
    let dmax = |x: f64, i: &V| (i.lo - x).abs().max((i.hi - x).abs());
    let mut xs = vec![ic.lo, ic.hi];
    for o in &others {
        for b in [o.lo, o.hi] {
            if b > ic.lo && b < ic.hi {
                xs.push(b);
            }
        }
    }
    let lo = xs
        .iter()
        .map(|&x| others.iter().map(|o| dmin(x, o)).sum::<f64>())
        .fold(f64::INFINITY, f64::min)
        / 8.0;
    let hi = [ic.lo, ic.hi]
        .iter()
        .map(|&x| others.iter().map(|o| dmax(x, o)).sum::<f64>())
        .fold(0.0, f64::max)
        / 8.0;
    V { lo, hi, nan: false }.widen(16.0 * U * hi)
}

/// `darken(c, d)` (eq. 3.1) for every c in `c` and d in `d`.
pub fn darken(c: V, d: V) -> V {
    let cc = clamp01(c);
    if cc.is_empty_range() || d.is_empty_range() {
        return V::EMPTY;
    }
    if let Some(x) = cc.single() {
        if x == 0.0 || x == 1.0 {
            return cc;
        }
    }
    if d.single() == Some(1.0) {
        return cc;
    }
    let f = |c: f64, d: f64| c * (1.0 - (1.0 - c) * (d - 1.0));
    let mut vals = Vec::new();
    for dd in [d.lo, d.hi] {
        let mut cs = vec![cc.lo, cc.hi];
        if dd != 1.0 {
            let vertex = (dd - 2.0) / (2.0 * (dd - 1.0));
            if vertex > cc.lo && vertex < cc.hi {
                cs.push(vertex);
            }
        }
        for c in cs {
            vals.push(f(c, dd));
        }
    }
    let raw = V::of(vals);
    let wide = V {
        lo: raw.lo - 8.0 * U * raw.lo.abs().max(1.0),
        hi: raw.hi + 8.0 * U * raw.hi.abs().max(1.0),
        nan: false,
    };
    clamp01(wide.widen(0.0))
}

/// `darken3`.
pub fn darken3(c: &C3, d: V) -> C3 {
    [darken(c[0], d), darken(c[1], d), darken(c[2], d)]
}

/// `density(i, beta)` (eq. 3.2) for every i in `g`.
pub fn density(g: V, beta: f32) -> V {
    let beta = f64::from(beta);
    if beta == 0.0 {
        return V::exact(1.0);
    }
    let i = clamp01(g);
    if i.single() == Some(0.5) {
        return V::exact(1.0);
    }
    let d = V::of([1.0 + beta * (i.lo - 0.5), 1.0 + beta * (i.hi - 0.5)]);
    d.widen(2.0 * U * (1.0 + beta.abs() * 0.5 + d.magnitude()))
}

/// Pigment of one pixel with edge-darkened colour `c` and wobbled colour `w`: one candidate
/// per possible outcome of the `is_white(w)` test.
pub fn pigment_px(c: &C3, w: &C3, tex: &Tex<'_>, x: u32, y: u32, p: &PostParams<f32>) -> Vec<C3> {
    unless_white(w, c, || {
        let t = texture_position(x, y, p.texture_scale);
        let u = turbulence_position(x, y, p.texture_scale);
        let d1 = density(grey_sample(tex.turbulence, u), p.turbulence_beta);
        let c1 = darken3(c, d1);
        let d2 = density(grey_sample(tex.paper, t), p.dispersion_beta);
        darken3(&c1, d2)
    })
}

/// The candidates of a pass that leaves a pixel alone where `w` is pure white: `c` when `w`
/// may be white, `paint()` when it may be anything else.
fn unless_white(w: &C3, c: &C3, paint: impl FnOnce() -> C3) -> Vec<C3> {
    let mut out = Vec::new();
    if w.iter().all(|v| v.contains(1.0)) {
        out.push(*c);
    }
    if w.iter().any(|v| v.single() != Some(1.0)) {
        out.push(paint());
    }
    out
}

/// `granulation_density(h, i, g) = 1 + g·(1 − h)·i` for every paper grain `h` and intensity
/// `i` in the sets: `1 − h` one rounding, the two products two more (or one fused), the sum
/// one; each bounded relative to its magnitude.
pub fn granulation_density(h: V, i: V, g: f32) -> V {
    let g = f64::from(g);
    if g == 0.0 {
        return V::exact(1.0); // 1 + 0·(1 − h)·i = 1 exactly for finite h, i
    }
    // `h` carries the unorm8 conversion's ULP (UNORM8_TAP), which 1 − h amplifies.
    let depth = V::of([1.0 - h.lo, 1.0 - h.hi]).widen_rel(1.0, 0.0);
    let corners = [depth.lo, depth.hi]
        .into_iter()
        .flat_map(|a| [i.lo, i.hi].map(move |b| g * a * b));
    let prod = V::of(corners).widen_rel(3.0, 0.0);
    V::of([1.0 + prod.lo, 1.0 + prod.hi]).widen_rel(1.0, 1.0)
}

/// Granulation of one pixel of colour `c`: one candidate per possible outcome of the
/// `is_white(c)` test (a pure-white pixel is left alone).
pub fn granulation_px(c: &C3, tex: &Tex<'_>, x: u32, y: u32, p: &PostParams<f32>) -> Vec<C3> {
    unless_white(c, c, || {
        let t = texture_position(x, y, p.texture_scale);
        let d = granulation_density(grey_sample(tex.paper, t), intensity(c), p.granulation);
        darken3(c, d)
    })
}

/// `dry_brush_share(h, b) = clamp01((b − h)·15)` for every paper grain `h` in the set: the
/// difference one rounding, the product by 15 one (or one fused rounding for both), then the
/// clamp, which is monotone.
pub fn dry_brush_share(h: V, b: f32) -> V {
    let b = f64::from(b);
    // `h` carries the unorm8 conversion's ULP (UNORM8_TAP): b − h cancels near the
    // threshold and 15 amplifies it.
    let sharp = f64::from(inkwash_math::dry_brush::DRY_BRUSH_SHARPNESS);
    let diff = V::of([b - h.hi, b - h.lo]).widen_rel(1.0, 0.0);
    clamp01(V::of([diff.lo * sharp, diff.hi * sharp]).widen_rel(1.0, 0.0))
}

/// The grain the dry brush reads at `(x, y)` (`dry_brush_grain`) for the view-space normal
/// `n` (exact f32 values): at the pixel centre, and in the ink style where the surface turns
/// away, its mean along the stroke.
///
/// - `len2 = ax² + ay²` (the components clamped, exact) within 2u (two products and a sum,
///   or a fused product); exact where a component is 0 (one product, rounded once, fused or
///   not): where its set straddles the threshold 10⁻⁶, both grains (their hull: the share
///   and the colour are monotone in the grain).
/// - `a = (ax, ay)/√len2`: `√` within 3 ULP (6u) of the rounded `len2` (u), the quotient
///   within 2.5 ULP (5u): 14u relative per component, with `len2`'s rounding halved by `√`.
/// - Each `q + s·t`: the product and the sum one rounding each (or one fused), u of each
///   term's magnitude; then `/scale` 5u unless it is 1.
/// - The grain at each box: [`grey_sample`] (any box; the GPU reads all four taps there);
///   the 13 grains in \[0, 1\] summed, 13u of the sum (each addition one rounding), then
///   `/ 13` within 2.5 ULP (5u).
fn dry_brush_grain(tex: &Tex<'_>, x: u32, y: u32, n: [f32; 3], p: &PostParams<f32>) -> V {
    use inkwash_math::dry_brush::{flying_white_component, FLYING_WHITE_MIN_TILT, FLYING_WHITE_REACH};
    let plain = grey_sample(tex.paper, texture_position(x, y, p.texture_scale));
    if p.style != inkwash_math::params::Style::Ink {
        return plain;
    }
    let (ax32, ay32) = (flying_white_component(n[0]), -flying_white_component(n[1]));
    let (ax, ay) = (f64::from(ax32), f64::from(ay32));
    let len2 = if ax32 == 0.0 || ay32 == 0.0 {
        V::exact(f64::from(ax32 * ax32 + ay32 * ay32))
    } else {
        V::exact(ax * ax + ay * ay).widen_rel(2.0, 0.0)
    };
    let tilt = f64::from(FLYING_WHITE_MIN_TILT);
    if len2.hi <= tilt {
        return plain;
    }
    let len = (ax * ax + ay * ay).sqrt();
    let t = [-ay / len, ax / len].map(|c| V::exact(c).widen_rel(14.0, 0.0));
    let q = [f64::from(x) + 0.5, f64::from(y) + 0.5];
    let scale = f64::from(p.texture_scale);
    let mut h = plain;
    for s in -FLYING_WHITE_REACH..=FLYING_WHITE_REACH {
        if s == 0 {
            continue;
        }
        let o = f64::from(s);
        let at = [0, 1].map(|k| {
            let prod = V::of([o * t[k].lo, o * t[k].hi]);
            let sum = V::of([q[k] + prod.lo, q[k] + prod.hi]).widen(U * (prod.magnitude() + q[k].abs()) * 2.0);
            if p.texture_scale == 1.0 {
                sum
            } else {
                V::of([sum.lo / scale, sum.hi / scale]).widen_rel(5.0, 0.0)
            }
        });
        let g = grey_sample(tex.paper, at);
        h = V::of([h.lo + g.lo, h.hi + g.hi]);
    }
    let taps = f64::from(2 * FLYING_WHITE_REACH + 1);
    let h = h.widen(taps * U * h.magnitude());
    let mut h = V::of([h.lo / taps, h.hi / taps]).widen_rel(5.0, 0.0);
    if len2.lo <= tilt {
        // Either side of the threshold: the plain grain or the streak's.
        h = h.join(plain);
    }
    h
}

/// Dry brush of one pixel of colour `c` with the normal `n`: `c·(1 − k) + k` per channel
/// for every share `k` of the grain ([`dry_brush_grain`]), `1 − k` one rounding, the product
/// and the sum one each (or one fused). The expression is
/// monotone in `c` (for `k ≤ 1`) and in `k` (for `c ≤ 1`), so its corners bound it; a
/// non-finite `c` gives NaN as in f32 (`±∞·(1 − k) + k` is ±∞ or NaN: the corners carry it).
pub fn dry_brush_px(c: &C3, tex: &Tex<'_>, x: u32, y: u32, n: [f32; 3], p: &PostParams<f32>) -> C3 {
    let k = dry_brush_share(dry_brush_grain(tex, x, y, n, p), p.dry_brush);
    // 1 − k for k in [0, 1] rounds into [0, 1]: clamping the widened bounds keeps the exact
    // 0 (k = 1), where ±∞·0 is NaN.
    let keep = one_minus(k).widen_rel(1.0, 0.0);
    let keep = V::of([keep.lo.max(0.0), keep.hi.min(1.0)]);
    c.map(|ch| {
        if ch.is_empty_range() {
            return ch; // NaN only: NaN·(1 − k) + k is NaN
        }
        let mut out = V::of(
            [ch.lo, ch.hi]
                .into_iter()
                .flat_map(|a| [keep.lo, keep.hi].map(move |q| a * q))
                .flat_map(|prod| [prod + k.lo, prod + k.hi]),
        )
        .widen_rel(3.0, 1.0);
        if ch.nan {
            out = out.join(V::NAN);
        }
        out
    })
}

/// `paper_light(c, n_rgb, l, s)` for every normal in the box `n`.
pub fn paper_light(c: &C3, n: &C3, l: [f32; 3], s: f32) -> C3 {
    let s = f64::from(s);
    if s == 0.0 {
        // k = 1 − 0 + 0·diffuse = 1 exactly; c·1 = c.
        return c.map(clamp01);
    }
    // n0 = 2n − 1 (2n exact; − 1 one rounding).
    let n0: [V; 3] = n.map(|v| v.map_monotone(|x| 2.0 * x - 1.0).widen(U));
    let mid: [f64; 3] = n0.map(|v| 0.5 * (v.lo + v.hi));
    let half = n0.map(|v| 0.5 * (v.hi - v.lo));
    let half_diag = (half[0] * half[0] + half[1] * half[1] + half[2] * half[2]).sqrt();
    let len = (mid[0] * mid[0] + mid[1] * mid[1] + mid[2] * mid[2]).sqrt();
    let l = l.map(f64::from);
    let diffuse = if len - half_diag <= 1e-30 {
        // The box reaches the zero vector: any direction (or the fallback) is possible.
        V {
            lo: 0.0,
            hi: 1.0,
            nan: false,
        }
    } else {
        let d = (l[0] * mid[0] + l[1] * mid[1] + l[2] * mid[2]) / len;
        let e = 20.0 * U + 2.0 * half_diag / (len - half_diag);
        V::of([(d - e).max(0.0), (d + e).max(0.0)])
    };
    let k = V::of([1.0 - s + s * diffuse.lo, 1.0 - s + s * diffuse.hi]);
    let k = k.widen(3.0 * U * (1.0 + 2.0 * s.abs()));
    c.map(|cv| {
        if cv.is_empty_range() {
            return if cv.nan { V::exact(0.0) } else { V::EMPTY };
        }
        let prods = [cv.lo * k.lo, cv.lo * k.hi, cv.hi * k.lo, cv.hi * k.hi];
        let mut r = V::of(prods);
        r = r.widen(U * r.magnitude());
        let mut out = clamp01(r);
        if cv.nan {
            out = out.join(V::exact(0.0));
        }
        out
    })
}

/// `paper_tint(c, paper)`: each channel times the sanitised paper colour's (in \[0,1\], so
/// the product is monotone in the channel), one rounding, a denormal product possibly
/// flushed; exact for a paper channel of 1 (the identity) or 0.
pub fn paper_tint(c: &C3, paper: [f32; 3]) -> C3 {
    std::array::from_fn(|i| {
        let k = f64::from(paper[i]);
        if k == 1.0 {
            return c[i];
        }
        let mut r = c[i].map_monotone(|x| x * k);
        r.nan = false;
        if k != 0.0 {
            r = r.widen(U * r.magnitude());
        }
        if c[i].nan {
            // NaN · k is NaN; paper_light's clamp never lets one through, but keep it.
            r = r.join(V::NAN);
        }
        r
    })
}

/// One pixel of the paper pass with incoming colour `c`.
pub fn paper_px(c: &C3, tex: &Tex<'_>, x: u32, y: u32, p: &PostParams<f32>) -> C3 {
    let t = texture_position(x, y, p.texture_scale);
    let n = rgb_sample(tex.normals, t);
    let lit = paper_light(c, &n, p.paper_light, p.paper_strength);
    paper_tint(&lit, p.paper_color)
}

/// Edge darkening of the pixel whose 3×3 neighbourhood (of incoming colours) is `n`: the
/// candidates "not an edge" and/or "an edge".
pub fn edge_from(n: &[[C3; 3]; 3], p: &PostParams<f32>) -> Vec<C3> {
    let m = edge_measure(n);
    // A denormal threshold may be flushed to 0 in the comparison.
    let thr = V::input(p.edge_threshold);
    let c = n[1][1];
    let mut out = Vec::new();
    let edge_possible = !thr.nan && m.hi > thr.lo;
    let plain_possible = thr.nan || m.lo <= thr.hi;
    if plain_possible {
        out.push(c);
    }
    if edge_possible {
        out.push(darken3(&c, V::exact(f64::from(p.edge_density))));
    }
    out
}

fn neighbourhood(img: &Image<C3>, x: u32, y: u32) -> [[C3; 3]; 3] {
    let mut n = [[[V::EMPTY; 3]; 3]; 3];
    for dy in -1i32..=1 {
        for dx in -1i32..=1 {
            n[(dy + 1) as usize][(dx + 1) as usize] = img.load_clamped(x as i32 + dx, y as i32 + dy);
        }
    }
    n
}

/// The 4-neighbour measure as an 8-neighbour one: each corner replaced by an edge neighbour
/// (up, right, left, down), so the eight differences are the four twice and their mean is the
/// mean of the four; the 8-neighbour bounds cover the 4-term sum's rounding.
fn four_as_eight(mut n: [[C3; 3]; 3]) -> [[C3; 3]; 3] {
    n[0][0] = n[0][1];
    n[0][2] = n[1][2];
    n[2][0] = n[1][0];
    n[2][2] = n[2][1];
    n
}

/// `ink_channel(x)` of a channel set: clamped to \[0,1\] (monotone, exact), NaN read as 1.
fn ink_channel(v: V) -> V {
    clamp01_nan_as(v, 1.0)
}

/// One pixel of ink diffusion at `(x, y)` of `exact` (the input as the shader reads it).
///
/// - The reach `a = (R_c + 1)·(0.25 + 0.75·t·h)`: `0.75` is exact; `R_c + 1`, the three
///   products and the other sum round (or fuse) once each, 5u relative; `t`, `h` ≥ 0 (unorm
///   taps), so the corners of the tap boxes bound it.
/// - Each weight `saturate(1 − d²/a²)`: `a²` one rounding, `d²/a²` within 2.5 ULP (5u),
///   `1 − ·` one rounding relative to `max(1, ·)`, then the clamp, which is monotone; the
///   centre's is exactly 1 (`0/a² = 0`).
/// - `1 − ink` one rounding, never below 0 (`ink ≤ 1`). The weights and densities are ≥ 0,
///   so each sum's exact range is the sum of the products' ends, and its rounding — n
///   additions, each product rounded or fused into its addition — is at most
///   (2n + 2)·u of the largest partial sum, the last.
/// - `Σ w·(1 − ink) / Σ w` within 2.5 ULP; `1 − ·` one rounding.
/// - `min_` of the centre and the diffused colour is exact and monotone. A NaN centre stays
///   NaN (`min_(NaN, c)` is NaN); the diffused colour is never NaN (`Σ w ≥ 1`, `ink` has no
///   NaN).
pub fn ink_diffusion_px(exact: &Image<C3>, tex: &Tex<'_>, x: u32, y: u32, p: &PostParams<f32>) -> C3 {
    use inkwash_math::ink_diffusion::{ink_diffusion_amount, ink_diffusion_radius, INK_ABSORBENCY_MIN};
    let centre = exact.get(x, y);
    let amount = f64::from(ink_diffusion_amount(p.ink_diffusion));
    let r = ink_diffusion_radius(p.ink_diffusion);
    if r == 0 {
        return centre;
    }
    let m = f64::from(INK_ABSORBENCY_MIN);
    let t = texture_position(x, y, p.texture_scale);
    let u = turbulence_position(x, y, p.texture_scale);
    let (tv, hv) = (grey_sample(tex.turbulence, u), grey_sample(tex.paper, t));
    let reach = |t: f64, h: f64| (amount + 1.0) * (m + (1.0 - m) * t.max(0.0) * h.max(0.0));
    let a = V::of([reach(tv.lo, hv.lo), reach(tv.hi, hv.hi)]).widen_rel(5.0, 0.0);
    let a_lo = a.lo.max(0.0);
    let a2 = V::of([a_lo * a_lo, a.hi * a.hi]).widen_rel(1.0, 0.0);
    let (mut num, mut den, mut n) = ([[0.0f64; 2]; 3], [0.0f64; 2], 0u32);
    for dy in -r..=r {
        for dx in -r..=r {
            let d2 = dx * dx + dy * dy;
            if d2 > r * r {
                continue;
            }
            n += 1;
            let w = if d2 == 0 {
                V::exact(1.0)
            } else {
                let d2 = f64::from(d2);
                let ratio_hi = if a2.lo > 0.0 { d2 / a2.lo } else { f64::INFINITY };
                let ratio = V::of([d2 / a2.hi, ratio_hi]).widen_rel(5.0, 0.0);
                clamp01(one_minus(ratio).widen_rel(1.0, 1.0))
            };
            let q = exact.load_clamped(x as i32 + dx, y as i32 + dy);
            for k in 0..3 {
                let ink = ink_channel(q[k]);
                let om = one_minus(ink).widen_rel(1.0, 0.0);
                num[k][0] += w.lo * om.lo.max(0.0);
                num[k][1] += w.hi * om.hi.max(0.0);
            }
            den[0] += w.lo;
            den[1] += w.hi;
        }
    }
    let sums = f64::from(2 * n + 2) * U;
    let den = V::of(den).widen(sums * den[1]);
    let mut out = centre;
    for k in 0..3 {
        let nk = V::of(num[k]).widen(sums * num[k][1]);
        let ratio = V::of([nk.lo.max(0.0) / den.hi, nk.hi / den.lo]).widen_rel(5.0, 0.0);
        let spread = one_minus(ratio).widen_rel(1.0, 1.0);
        let o = out[k];
        if o.is_empty_range() {
            continue; // NaN only: stays NaN
        }
        out[k] = V {
            lo: o.lo.min(spread.lo),
            hi: o.hi.min(spread.hi),
            nan: o.nan,
        };
    }
    out
}

/// Every texel of gaps and overlaps on `input`: the f32 mirror's value, exactly. The pass is
/// subtractions, absolute values, comparisons, minima and one product per channel, each
/// correctly rounded in f32 (Vulkan's precision for OpFSub and OpFMul; no sum for a
/// contraction to fuse), on colours whose denormal channels it reads as 0 itself
/// (`flush_wash`), so no operation has a denormal operand that a GPU might flush, and a
/// conforming GPU computes exactly what the mirror does. A denormal result (an unchanged
/// denormal channel, or a product) may still be flushed when stored: the target format's
/// acceptance ([`super::value::accepted`]) admits 0 there.
fn gaps_overlaps_candidates(input: &Image<[f32; 3]>, p: &PostParams<f32>) -> Vec<Vec<C3>> {
    let exact = |c: [f32; 3]| c.map(|v| if v.is_nan() { V::NAN } else { V::exact(f64::from(v)) });
    inkwash_math::gaps_overlaps::gaps_overlaps(input, p)
        .data
        .into_iter()
        .map(|c| vec![exact(c)])
        .collect()
}

/// Every texel of the abstraction: `m32`, the f32 mirror's value on the input, exactly (the
/// mirror the check already computed; the pass is the costliest to recompute). Each of its
/// four draws is minima and maxima of values clamped to \[0,1\] with NaN and denormals read
/// as 0 (`clamp01_flushed`), so no operation rounds or has an operand a GPU may flush,
/// and every value a draw writes is a value its input held: exactly representable in every
/// intermediate format, so the scratch images between the draws lose nothing either.
fn abstraction_candidates(m32: &Image<[f32; 3]>) -> Vec<Vec<C3>> {
    m32.data
        .iter()
        .map(|c| vec![c.map(|v| V::exact(f64::from(v)))])
        .collect()
}

/// `clamp01_flushed` of a set: clamped to \[0,1\], then below the smallest normal read as 0
/// (`flush_denormal ∘ clamp01` is non-decreasing, so the ends map to the ends); NaN → 0.
fn clamp01_flushed(v: V) -> V {
    let f = |x: f64| {
        let c = x.clamp(0.0, 1.0);
        if c < F32_MIN_NORMAL {
            0.0
        } else {
            c
        }
    };
    let mut r = v.map_monotone(f);
    r.nan = false;
    if v.nan {
        r = r.join(V::exact(0.0));
    }
    r
}

/// The exact f32 value of `x` as a set.
fn exact32(x: f32) -> V {
    V::exact(f64::from(x))
}

/// True, false, or `None` (either) for a decision `f` that is monotone in a value known to
/// lie in `v`, evaluated in f32 at the ends of `v` rounded outwards.
fn decide(v: V, f: impl Fn(f32) -> bool) -> Option<bool> {
    let (a, b) = (f(f32_down(v.lo)), f(f32_up(v.hi)));
    (a == b).then_some(a)
}

/// One output texel of one bleeding draw at `(x, y)` (`horizontal` or not) from `texel`, the
/// draw's input texels as sets (colour and control, as `bleeding_texel` reads them), and
/// the exact depths `depth` (as `clamp01_flushed` reads them).
///
/// - The taps' decisions (`bleeding_bleeds`): the depth comparisons are on exact f32 depths
///   (a correctly rounded subtraction of a normal constant, then a comparison: exact, and no
///   operand a GPU may flush); `k > 0` and the reach `max(k_s, k_q)·R ≥ |a|` are monotone in
///   the controls, so a decision is settled where it is the same at both ends of their
///   sets. An unsettled tap (only possible in the vertical draw, whose controls carry the
///   horizontal's rounding) contributes either 0 or its increment: the hull of both.
/// - Each increment `w·(q − s)`: the subtraction correctly rounded (u·|q − s|, plus
///   2⁻¹²⁶ for a denormal difference a GPU may flush), the weight an exact integer, the
///   product rounded (u). The sum of the n ≤ 48 increments rounds at most (n + 1)·u of the
///   sum of their magnitudes (each product rounded or fused into its addition). In the
///   horizontal draw every operand is exact, and the control's increments are integers whose
///   sum stays below W < 2²⁴: exact.
/// - `sum / W` within 2.5 ULP (5u), then `s + ·` one rounding (u); the result stored
///   unrounded (`Rgba32Float` scratch).
fn bleeding_draw(
    texel: &dyn Fn(i32, i32) -> [V; 4],
    depth: &Image<f32>,
    x: u32,
    y: u32,
    r: i32,
    horizontal: bool,
) -> [V; 4] {
    use inkwash_math::bleeding::{bleeding_behind, bleeding_weight, bleeding_weight_sum};
    use inkwash_math::common::clamp01_flushed;
    let (dx, dy) = if horizontal { (1, 0) } else { (0, 1) };
    let (x, y) = (x as i32, y as i32);
    let z = |x: i32, y: i32| clamp01_flushed(depth.load_clamped(x, y));
    let s = texel(x, y);
    let zs = z(x, y);
    let mut sum = [[0.0f64; 2]; 4];
    let mut magnitude = [0.0f64; 4];
    let mut n = 0u32;
    for a in -r..=r {
        if a == 0 {
            continue;
        }
        let (qx, qy) = (x + a * dx, y + a * dy);
        let q = texel(qx, qy);
        let zq = z(qx, qy);
        // max(k_s, k_q) lies between the larger lower end and the larger upper end.
        let m = V::of([s[3].lo.max(q[3].lo), s[3].hi.max(q[3].hi)]);
        let reach = decide(m, |m| m * r as f32 >= a.abs() as f32);
        let wet = |k: V| decide(k, |k| k > 0.0);
        let bleeds = match reach {
            Some(false) => Some(false),
            reach => {
                let by_depth = if bleeding_behind(zs, zq) {
                    wet(q[3])
                } else if bleeding_behind(zq, zs) {
                    Some(false)
                } else {
                    wet(s[3])
                };
                match (reach, by_depth) {
                    (_, Some(false)) => Some(false),
                    (Some(true), Some(true)) => Some(true),
                    _ => None,
                }
            }
        };
        if bleeds == Some(false) {
            continue;
        }
        n += 1;
        let w = f64::from(bleeding_weight(a, r));
        for c in 0..4 {
            let d = V::of([q[c].lo - s[c].hi, q[c].hi - s[c].lo])
                .widen_rel(1.0, 0.0)
                .widen(F32_MIN_NORMAL);
            let t = V::of([w * d.lo, w * d.hi]).widen_rel(1.0, 0.0);
            let (lo, hi) = if bleeds == Some(true) {
                (t.lo, t.hi)
            } else {
                (t.lo.min(0.0), t.hi.max(0.0))
            };
            sum[c][0] += lo;
            sum[c][1] += hi;
            magnitude[c] += t.lo.abs().max(t.hi.abs());
        }
    }
    let total = f64::from(bleeding_weight_sum(r));
    let mut out = [V::EMPTY; 4];
    for c in 0..4 {
        let exact_sum = horizontal && c == 3;
        let sc = V::of(sum[c]);
        let sc = if exact_sum {
            sc
        } else {
            sc.widen(f64::from(n + 1) * U * magnitude[c])
        };
        let quotient = V::of([sc.lo / total, sc.hi / total]).widen_rel(5.0, 0.0);
        out[c] = V::of([s[c].lo + quotient.lo, s[c].hi + quotient.hi]).widen_rel(1.0, 0.0);
    }
    out
}

/// Every texel of colour bleeding on `input` at the exact depths `depth`: the horizontal
/// draw's sets at every texel ([`bleeding_draw`] on the exact input, the control from the
/// depth), then the vertical draw's on them (each read through `clamp01_flushed`), then the
/// blend `c + (B − c)·m`, `m = saturate(5·α)`: the product one rounding (u), the clamp
/// monotone; `B − c`, its product with `m` and the sum one rounding each (or fused into
/// one): u·|B − c|, u·|(B − c)·m| and u·|result| on the exact hull.
fn bleeding_candidates(input: &Image<[f32; 3]>, depth: &Image<f32>, p: &PostParams<f32>) -> Vec<Vec<C3>> {
    use inkwash_math::bleeding::{bleeding_control, bleeding_radius, BLEEDING_BLEND};
    use inkwash_math::common::clamp01_flushed as channel32;
    let r = bleeding_radius(p.bleeding);
    let (w, h) = (input.width, input.height);
    let first = |x: i32, y: i32| {
        let c = input.load_clamped(x, y);
        let k = bleeding_control(channel32(depth.load_clamped(x, y)));
        [c[0], c[1], c[2], k].map(|v| exact32(channel32(v)))
    };
    let horizontal = Image::from_fn(w, h, |x, y| bleeding_draw(&first, depth, x, y, r, true));
    let second = |x: i32, y: i32| horizontal.load_clamped(x, y).map(clamp01_flushed);
    per_texel(w, h, |x, y| {
        let b = bleeding_draw(&second, depth, x, y, r, false);
        let m = clamp01(b[3].map_monotone(|v| f64::from(BLEEDING_BLEND) * v).widen_rel(1.0, 0.0));
        let c = input.get(x, y);
        let mut out = [V::EMPTY; 3];
        for k in 0..3 {
            let cc = f64::from(channel32(c[k]));
            let d = V::of([b[k].lo - cc, b[k].hi - cc]).widen_rel(1.0, 0.0);
            let prods = [d.lo * m.lo, d.lo * m.hi, d.hi * m.lo, d.hi * m.hi];
            let t = V::of(prods).widen_rel(1.0, 0.0);
            out[k] = V::of([cc + t.lo, cc + t.hi]).widen_rel(1.0, 0.0);
        }
        vec![out]
    })
}

/// The candidates of every texel of one post pass (or the fused chain) on exact inputs.
pub enum Pass<'a> {
    /// `wobble.wgsl` on `input`.
    Wobble,
    /// `edge.wgsl` on `input`.
    Edge,
    /// `edge.wgsl` with the 4-neighbour measure (`EDGE_FOUR`).
    EdgeFour,
    /// `pigment.wgsl` on `input` with the wobbled image.
    Pigment(&'a Image<[f32; 3]>),
    /// `paper.wgsl` on `input`.
    Paper,
    /// `granulation.wgsl` on `input`.
    Granulation,
    /// `dry_brush.wgsl` on `input` with the normals held (none: 0 everywhere).
    DryBrush(Option<&'a Image<[f32; 3]>>),
    /// `gaps_overlaps.wgsl` on `input`.
    GapsOverlaps,
    /// `ink_diffusion.wgsl` on `input`.
    InkDiffusion,
    /// `abstraction.wgsl` (its four draws) on `input`, whose f32 mirror is the image held.
    Abstraction(&'a Image<[f32; 3]>),
    /// `bleeding.wgsl` (its two draws) on `input` at the depth held.
    Bleeding(&'a Image<f32>),
    /// The fused chain with its identity skips.
    Fused,
    /// A pass without an interval oracle of its own (a new pass, until it has one): the hull
    /// of its f32 and f64 mirrors' values widened by [`MIRROR_ROUNDOFF`] units of roundoff.
    /// Not sound the way the interval oracles are: it bounds a short per-pixel formula
    /// evaluated in another order, not every rounding of every decision.
    Mirror(&'a Image<[f32; 3]>, &'a Image<[f64; 3]>),
}

impl<'a> Pass<'a> {
    /// The oracle of the registered post pass `name` (`four`: the 4-neighbour edge measure;
    /// `wobbled`: the pigment pass's second input; `depth`, `normal`: the geometry's depth
    /// and normals, for a pass that binds them); [`Pass::Mirror`] of `m32` and `m64` for a
    /// pass that has none yet.
    pub fn of(
        name: &str,
        four: bool,
        wobbled: &'a Image<[f32; 3]>,
        depth: Option<&'a Image<f32>>,
        normal: Option<&'a Image<[f32; 3]>>,
        m32: &'a Image<[f32; 3]>,
        m64: &'a Image<[f64; 3]>,
    ) -> Pass<'a> {
        match name {
            "wobble" => Pass::Wobble,
            "edge" if four => Pass::EdgeFour,
            "edge" => Pass::Edge,
            "pigment" => Pass::Pigment(wobbled),
            "paper" => Pass::Paper,
            "granulation" => Pass::Granulation,
            "dry_brush" => Pass::DryBrush(normal),
            "gaps_overlaps" => Pass::GapsOverlaps,
            "ink_diffusion" => Pass::InkDiffusion,
            "abstraction" => Pass::Abstraction(m32),
            "bleeding" => match depth {
                Some(d) => Pass::Bleeding(d),
                None => Pass::Mirror(m32, m64),
            },
            _ => Pass::Mirror(m32, m64),
        }
    }
}

/// Units of roundoff around the mirrors that [`Pass::Mirror`] admits.
pub const MIRROR_ROUNDOFF: f64 = 16.0;

/// Row-major, one list per texel.
fn per_texel(w: u32, h: u32, mut f: impl FnMut(u32, u32) -> Vec<C3>) -> Vec<Vec<C3>> {
    let mut v = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            v.push(f(x, y));
        }
    }
    v
}

/// The candidates for every output texel of `pass` on `input`, row-major.
pub fn expected(pass: &Pass<'_>, input: &Image<[f32; 3]>, tex: &Tex<'_>, p: &PostParams<f32>) -> Vec<Vec<C3>> {
    let exact = Image {
        width: input.width,
        height: input.height,
        data: input.data.iter().map(|&c| input3(c)).collect(),
    };
    let (w, h) = (input.width, input.height);
    match pass {
        Pass::Wobble => per_texel(w, h, |x, y| vec![wobble_px(input, tex.paper, x, y, p)]),
        Pass::Edge => per_texel(w, h, |x, y| edge_from(&neighbourhood(&exact, x, y), p)),
        Pass::EdgeFour => per_texel(w, h, |x, y| edge_from(&four_as_eight(neighbourhood(&exact, x, y)), p)),
        Pass::Pigment(wob) => per_texel(w, h, |x, y| {
            pigment_px(&exact.get(x, y), &input3(wob.get(x, y)), tex, x, y, p)
        }),
        Pass::Paper => per_texel(w, h, |x, y| vec![paper_px(&exact.get(x, y), tex, x, y, p)]),
        Pass::Granulation => per_texel(w, h, |x, y| granulation_px(&exact.get(x, y), tex, x, y, p)),
        Pass::DryBrush(normal) => per_texel(w, h, |x, y| {
            let n = normal.map_or([0.0; 3], |img| img.load_clamped(x as i32, y as i32));
            vec![dry_brush_px(&exact.get(x, y), tex, x, y, n, p)]
        }),
        Pass::GapsOverlaps => gaps_overlaps_candidates(input, p),
        Pass::Abstraction(m32) => abstraction_candidates(m32),
        Pass::Bleeding(depth) => bleeding_candidates(input, depth, p),
        Pass::InkDiffusion => per_texel(w, h, |x, y| vec![ink_diffusion_px(&exact, tex, x, y, p)]),
        Pass::Mirror(m32, m64) => per_texel(w, h, |x, y| {
            let (a, b) = (m32.get(x, y), m64.get(x, y));
            vec![[0, 1, 2].map(|k| V::of([f64::from(a[k]), b[k]]).widen_rel(MIRROR_ROUNDOFF, 1.0))]
        }),
        Pass::Fused => {
            let wob = if inkwash_math::registry::WOBBLE.is_identity(p) {
                exact.clone()
            } else {
                Image::from_fn(w, h, |x, y| wobble_px(input, tex.paper, x, y, p))
            };
            per_texel(w, h, |x, y| {
                let wc = wob.get(x, y);
                let mut cands = if inkwash_math::registry::EDGE.is_identity(p) {
                    vec![wc]
                } else {
                    edge_from(&neighbourhood(&wob, x, y), p)
                };
                if !inkwash_math::registry::PIGMENT.is_identity(p) {
                    cands = cands.iter().flat_map(|c| pigment_px(c, &wc, tex, x, y, p)).collect();
                }
                if !inkwash_math::registry::PAPER.is_identity(p) {
                    cands = cands.iter().map(|c| paper_px(c, tex, x, y, p)).collect();
                }
                cands
            })
        }
    }
}
