//! The geometry pass's oracle ([`super::geometry`]): the candidates of one covered pixel
//! ([`shade_candidates`]). It follows `shade` in interval arithmetic like the post-pass
//! oracle ([`super::oracle`]): `normalize_or` (its `len² > 0`, `< PARAM_LIMIT` decision may go
//! either way near the bounds), `N·L` and `N·V` within 32u and 40u (the normalisations'
//! `sqrt` and divisions, the dot products; u = 2⁻²⁴), the cel bands (a band is a candidate
//! when `N·L` may fall in it: thresholds within rounding give two), and the ink tone, which
//! is monotone in `N·L` and `|N·V|` (so the ends of their intervals bound it; a tiny
//! silhouette width amplifies an N·V interval into a wide tone interval, as it must). The
//! interpolated vertex colour of a mesh with one colour is that colour within 4u (relative).
//! A paint texture's sample at the GPU's own uv ([`paint_candidates`]) multiplies into it.

use inkwash_math::common::COORD_LIMIT;
use inkwash_math::geometry::{paint_texel, wrap_texel, Filter, PaintTexture, ShadeParams};
use inkwash_math::Style;

use super::oracle::{clamp01, C3};
use super::value::{U, V};

/// Relative error of the interpolated value of an attribute that is the same at every
/// vertex. Mesa lavapipe 22.3.6 (llvmpipe, Vulkan): up to 18u (u = 2⁻²⁴) observed with
/// perspective; the bound is 256u ≈ 1.5e-5. Rasterisation, not shading: only the vertex
/// colour carries it (normal and position are read back from the G-buffer).
pub const INTERP_REL: f64 = 256.0 * U;

/// `normalize_or(v, (0,0,1))` for the exact f32 vector `v`: the possible (direction box,
/// is the fallback) outcomes.
fn normalize(v: [f32; 3]) -> Vec<[V; 3]> {
    let v = v.map(f64::from);
    let len2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    let fallback = [V::exact(0.0), V::exact(0.0), V::exact(1.0)];
    let lim = inkwash_math::common::PARAM_LIMIT;
    if len2.is_nan() {
        return vec![fallback];
    }
    // Exact when every square and partial sum is an f32 (normal or zero): then the
    // decisions `len² > 0`, `len² < PARAM_LIMIT` are too.
    let is_f32 = |x: f64| x == 0.0 || (f64::from(x as f32) == x && x.abs() >= f64::from(f32::MIN_POSITIVE));
    let sq = v.map(|c| c * c);
    if sq.iter().all(|&x| is_f32(x)) && is_f32(sq[0] + sq[1]) && is_f32(len2) {
        let lim32 = f64::from(lim as f32);
        if len2 <= 0.0 || len2 >= lim32 {
            return vec![fallback];
        }
    }
    let (lo, hi) = (len2 * (1.0 - 4.0 * U), len2 * (1.0 + 4.0 * U));
    let mut out = Vec::new();
    // The f32 len² may underflow (or be flushed) to 0 below ~1e-38.
    if lo <= 1e-37 || hi >= lim {
        out.push(fallback);
    }
    if hi > 0.0 && lo < lim {
        let len = len2.sqrt();
        if len > 0.0 && len.is_finite() {
            // Below f32's smallest normal the squares and sums are rounded on the absolute
            // denormal grid (2⁻¹⁴⁹, each of the five operations within half of it), not a
            // relative one: len² loses up to 5·2⁻¹⁵⁰ / len² of itself (2·10⁻⁵ at
            // len² = 3·10⁻⁴¹), and each normalised component (at most 1) as much.
            let denormal = if len2 < f64::from(f32::MIN_POSITIVE) {
                5.0 * 2f64.powi(-150) / len2
            } else {
                0.0
            };
            // 0 / len is exactly 0; the other components are within the normalisation's error.
            out.push(v.map(|c| {
                if c == 0.0 {
                    V::exact(0.0)
                } else {
                    V::exact(c / len).widen(16.0 * U + denormal)
                }
            }));
        }
    }
    out
}

/// `a.x·b.x + a.y·b.y + a.z·b.z` as the WGSL `dot3` evaluates it, within `err`; exact when
/// every product and partial sum of exact operands is an f32 (normal or zero), since
/// Vulkan's f32 multiplication and addition are correctly rounded (and a fused
/// multiply-add of exact values is exact too).
fn dot(a: &[V; 3], b: &[f64; 3], err: f64) -> V {
    // A product is exact when b is 0 (and a finite) or when both factors are exact.
    let exact: Vec<Option<f64>> = (0..3)
        .map(|k| {
            if b[k] == 0.0 && !a[k].nan && a[k].lo.is_finite() && a[k].hi.is_finite() {
                Some(0.0)
            } else {
                a[k].single().map(|x| x * b[k])
            }
        })
        .collect();
    if let [Some(p0), Some(p1), Some(p2)] = exact[..] {
        let is_f32 = |v: f64| v == 0.0 || (f64::from(v as f32) == v && v.abs() >= f64::from(f32::MIN_POSITIVE));
        let (s1, s2) = (p0 + p1, p0 + p1 + p2);
        if [p0, p1, p2, s1, s2].iter().all(|&v| is_f32(v)) {
            return V::exact(s2);
        }
    }
    let mid: f64 = (0..3).map(|k| 0.5 * (a[k].lo + a[k].hi) * b[k]).sum();
    let spread: f64 = (0..3).map(|k| 0.5 * (a[k].hi - a[k].lo) * b[k].abs()).sum();
    V::exact(mid).widen(spread + err)
}

fn dot_vv(a: &[V; 3], b: &[V; 3], err: f64) -> V {
    let mut lo = 0.0;
    let mut hi = 0.0;
    for k in 0..3 {
        let p = [
            a[k].lo * b[k].lo,
            a[k].lo * b[k].hi,
            a[k].hi * b[k].lo,
            a[k].hi * b[k].hi,
        ];
        lo += p.iter().copied().fold(f64::INFINITY, f64::min);
        hi += p.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    }
    V { lo, hi, nan: false }.widen(err)
}

fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + (b - a) * t
}

/// The possible samples of paint texture `t` at the exact f32 `uv`, as the WGSL
/// `sample_paint` may compute them. `q = uv·size` is one correctly rounded product, and
/// the clamp, floor and `p − floor(p)` that follow are exact; so nearest filtering has one
/// outcome, or two where a denormal `q` may be flushed to 0. Bilinear computes `p = q − ½`, which a compiler may fuse with the product into
/// one FMA: each axis has the (texel, weight) of both roundings. The texels are
/// `byte · INV_255`, correctly rounded, exactly as the mirror's `paint_texel`; each of the
/// two lerp levels `a + (b − a)·t` rounds three times at most (fewer fused), ≤ 3u of its
/// result's magnitude, which is at most 1.
pub fn paint_candidates(t: &PaintTexture, uv: [f32; 2]) -> Vec<[V; 3]> {
    let size = [t.width, t.height];
    let lim = COORD_LIMIT as f32;
    let clamp = |p: f32| if p.is_nan() { -lim } else { p.max(-lim).min(lim) };
    let texel = |x: i32, y: i32| -> [f64; 3] {
        paint_texel::<f32>(t, wrap_texel(x, size[0], t.wrap[0]), wrap_texel(y, size[1], t.wrap[1])).map(f64::from)
    };
    let q = [0, 1].map(|k| uv[k] * size[k] as f32);
    if t.filter == Filter::Nearest {
        // A denormal uv or product may be flushed to 0 (floor(−denormal) is −1, floor(0) 0):
        // then both.
        let index = |q: f32| {
            let mut v = vec![clamp(q).floor() as i32];
            let flushed = q != 0.0 && q.abs() < f32::MIN_POSITIVE;
            if flushed && !v.contains(&0) {
                v.push(0);
            }
            v
        };
        let (xs, ys) = (index(q[0]), index(q[1]));
        return xs
            .iter()
            .flat_map(|&x| ys.iter().map(move |&y| (x, y)))
            .map(|(x, y)| texel(x, y).map(V::exact))
            .collect();
    }
    let axis = |k: usize| -> Vec<(i32, f64)> {
        let separate = q[k] - 0.5;
        let fused = (f64::from(uv[k]) * f64::from(size[k]) - 0.5) as f32;
        let mut v: Vec<(i32, f64)> = [separate, fused]
            .into_iter()
            .map(|p| {
                let p = clamp(p);
                let fl = p.floor();
                (fl as i32, f64::from(p - fl))
            })
            .collect();
        v.dedup();
        v
    };
    let lerp_v = |a: V, b: V, t: f64| {
        let ends = [a.lo, a.hi]
            .into_iter()
            .flat_map(|x| [b.lo, b.hi].map(|y| lerp(x, y, t)));
        V::of(ends).widen(3.0 * U)
    };
    let mut out = Vec::new();
    for &(ix, fx) in &axis(0) {
        for &(iy, fy) in &axis(1) {
            let [t00, t10, t01, t11] = [(0, 0), (1, 0), (0, 1), (1, 1)].map(|(dx, dy)| texel(ix + dx, iy + dy));
            out.push([0, 1, 2].map(|c| {
                let top = lerp_v(V::exact(t00[c]), V::exact(t10[c]), fx);
                let bottom = lerp_v(V::exact(t01[c]), V::exact(t11[c]), fx);
                lerp_v(top, bottom, fy)
            }));
        }
    }
    out
}

/// The candidates for one covered pixel; `samples` are the paint texture's possible samples
/// ([`paint_candidates`]; empty without one), which multiply the vertex colour's rgb.
pub fn shade_candidates(
    normal: [f32; 3],
    position: [f32; 3],
    vc: [f32; 4],
    samples: &[[V; 3]],
    sp: &ShadeParams<f32>,
) -> Vec<C3> {
    if !samples.is_empty() {
        return samples
            .iter()
            .flat_map(|s| shade_base(normal, position, vc, Some(s), sp))
            .collect();
    }
    shade_base(normal, position, vc, None, sp)
}

/// [`shade_candidates`] for one sample (or none).
fn shade_base(
    normal: [f32; 3],
    position: [f32; 3],
    vc: [f32; 4],
    sample: Option<&[V; 3]>,
    sp: &ShadeParams<f32>,
) -> Vec<C3> {
    let light = sp.light.map(f64::from);
    // Vertex colour: the one colour of the mesh, as the rasteriser interpolates it: exact
    // for 0 (0/w over 1/w), else within INTERP_REL (perspective-correct interpolation of a
    // constant attribute is not exact: 18u observed on lavapipe).
    let a = clamp01(V::exact(f64::from(vc[3])).widen(INTERP_REL * f64::from(vc[3]).abs()));
    let base: C3 = [0, 1, 2].map(|k| {
        let c = f64::from(sp.color[k]);
        let v = f64::from(vc[k]);
        let vs = [v * (1.0 - INTERP_REL), v * (1.0 + INTERP_REL)];
        if a.single() == Some(0.0) {
            return V::exact(c);
        }
        // Painted: the interpolated colour times the sample, one more rounding.
        let vs: Vec<f64> = match sample {
            None => vs.to_vec(),
            Some(s) => {
                let p = V::of(vs.iter().flat_map(|&x| [x * s[k].lo, x * s[k].hi]));
                let p = p.widen(U * p.magnitude());
                vec![p.lo, p.hi]
            }
        };
        let r = V::of(vs.iter().flat_map(|&vv| [lerp(c, vv, a.lo), lerp(c, vv, a.hi)]));
        r.widen(3.0 * U * r.magnitude().max(1.0))
    });
    let mut out = Vec::new();
    for n in normalize(normal) {
        let ndl = dot(&n, &light, 32.0 * U);
        match sp.style {
            Style::Watercolour => {
                // A denormal threshold may be flushed to 0: [lo, hi] per threshold.
                let t = sp.cel_thresholds.map(V::input);
                let mut upper = f64::INFINITY; // x ≤ every earlier non-NaN threshold (its hi)
                                               // The WGSL `cel`'s band order, by index (thresholds 0..3, then the last band).
                #[allow(clippy::needless_range_loop)]
                for band in 0..4 {
                    let lower = if band < 3 { t[band].lo } else { f64::NEG_INFINITY };
                    // Band `band` needs x > lower (not for NaN thresholds) and x ≤ upper.
                    let possible = if band < 3 && t[band].nan {
                        false
                    } else {
                        ndl.hi > lower && ndl.lo <= upper && lower < upper
                    };
                    if possible {
                        let s = f64::from(sp.cel_scales[band]);
                        out.push(base.map(|b| {
                            let r = V::of([b.lo * s, b.hi * s]);
                            clamp01(r.widen(U * r.magnitude()))
                        }));
                    }
                    if band < 3 && !t[band].nan {
                        upper = upper.min(t[band].hi);
                    }
                }
            }
            Style::Ink => {
                let p = position.map(|c| -c);
                for v in normalize(p) {
                    let ndv = dot_vv(&n, &v, 40.0 * U);
                    out.push(ink(ndl, ndv, &base, sp));
                }
            }
        }
    }
    out
}

fn ink(ndl: V, ndv: V, base: &C3, sp: &ShadeParams<f32>) -> C3 {
    let darkness = clamp01(V::exact(f64::from(sp.ink_darkness))).lo;
    let interior = |x: f64| lerp(1.0 - darkness, 1.0, x.clamp(0.0, 1.0));
    let eps = 1e-6f32;
    let sw = sp.silhouette_width;
    let width = f64::from(if !sw.is_nan() && sw > eps { sw } else { eps });
    let (alo, ahi) = if ndv.lo <= 0.0 && ndv.hi >= 0.0 {
        (0.0, ndv.lo.abs().max(ndv.hi.abs()))
    } else {
        (ndv.lo.abs().min(ndv.hi.abs()), ndv.lo.abs().max(ndv.hi.abs()))
    };
    let t = |a: f64, rel: f64| (a / width * (1.0 + rel)).clamp(0.0, 1.0);
    let rim = |t: f64| t * t * (3.0 - 2.0 * t);
    let tone_lo = interior(ndl.lo) * rim(t(alo, -5.0 * U));
    let tone_hi = interior(ndl.hi) * rim(t(ahi, 5.0 * U));
    base.map(|b| {
        let k = clamp01(b);
        let r = V::of([lerp(k.lo, 1.0, tone_lo), lerp(k.hi, 1.0, tone_hi)]);
        clamp01(r.widen(16.0 * U))
    })
}
