//! Sets of floating-point values, and the acceptance rule of each intermediate format.
//!
//! A [`V`] is what the oracle ([`super::oracle`]) says one channel of one texel may be: an
//! interval `[lo, hi]` of reals (f64, ±∞ allowed, empty when `lo > hi`) plus "may be NaN".
//! The oracle builds it from the exact inputs, following the WGSL formula step by step and
//! widening each step by what a conforming Vulkan implementation may do differently from the
//! CPU mirror: fuse `a·b + c` into one FMA (SPIR-V lets the compiler contract unless
//! `NoContraction`), divide within 2.5 ULP, take `sqrt` within its inherited precision, and
//! flush f32 denormals to zero. See the module docs of [`super::oracle`] for the bound used
//! at each step.
//!
//! The GPU's value, read back from the pass's target, is then accepted per format
//! ([`accepts`]):
//!
//! | format | acceptance (on top of the oracle's interval) | why |
//! |---|---|---|
//! | `rgba32float` | `[lo, hi]` rounded outwards to f32; NaN iff the set may be NaN | the store is exact |
//! | `rgba16float` | every binary16 from the one at or below `lo` to the one at or above `hi` (∞ beyond 65504); ±0 near 0 | Vulkan leaves the f32→f16 rounding direction to the implementation (lavapipe 22.3.6 truncates: errors of one f16 ULP are observed) |
//! | `rgba8unorm` | bytes `b` with `|b − 255·v| ≤ 0.6` for some `v ∈ clamp([lo, hi])` | round to nearest is half an LSB; 0.1 LSB more allows the rounding of `255·v` itself (the D3D/Vulkan-conformance 0.6-ULP rule; llvmpipe rounds to nearest, max observed 0.5001 LSB) |
//!
//! Device: Mesa lavapipe 22.3.6 (llvmpipe, LLVM 15, 256-bit SIMD), Vulkan 1.3, via
//! `WGPU_BACKEND=vulkan`. The rules are Vulkan's, so they hold on other conformant devices
//! too, except that a device which rounds f32→unorm8 to either neighbour (Vulkan allows
//! it) needs 1 LSB instead of 0.6.

use inkwash_gpu::IntermediateFormat;

/// f32's unit roundoff, 2⁻²⁴: half an ULP of 1.
pub const U: f64 = 1.0 / 16_777_216.0;

/// The spacing of f32 denormals, 2⁻¹⁴⁹.
pub const DENORM_ULP: f64 = 1.401_298_464_324_817e-45;

/// Smallest positive normal f32: below it the GPU may flush to zero.
pub const F32_MIN_NORMAL: f64 = 1.175_494_350_822_287_5e-38;

/// A set of f32 values: `[lo, hi]` (reals; empty when `lo > hi`) ∪ {NaN if `nan`}.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V {
    /// Lower bound (may be −∞).
    pub lo: f64,
    /// Upper bound (may be +∞).
    pub hi: f64,
    /// NaN is possible.
    pub nan: bool,
}

impl V {
    /// The empty set.
    pub const EMPTY: V = V {
        lo: f64::INFINITY,
        hi: f64::NEG_INFINITY,
        nan: false,
    };
    /// Only NaN.
    pub const NAN: V = V {
        lo: f64::INFINITY,
        hi: f64::NEG_INFINITY,
        nan: true,
    };

    /// Exactly `x` (NaN gives [`V::NAN`]). A denormal f32 input may be flushed to zero by
    /// the GPU, so use [`V::input`] for values read from a texture.
    pub fn exact(x: f64) -> V {
        if x.is_nan() {
            V::NAN
        } else {
            V {
                lo: x,
                hi: x,
                nan: false,
            }
        }
    }

    /// A texel value as a shader reads it: exact, or (a denormal) possibly flushed to ±0.
    pub fn input(x: f32) -> V {
        let v = V::exact(f64::from(x));
        if x != 0.0 && f64::from(x).abs() < F32_MIN_NORMAL {
            v.join(V::exact(0.0))
        } else {
            v
        }
    }

    /// Every value in `xs` (NaN-aware).
    pub fn of(xs: impl IntoIterator<Item = f64>) -> V {
        xs.into_iter().fold(V::EMPTY, |acc, x| acc.join(V::exact(x)))
    }

    /// The smallest set holding both.
    pub fn join(self, o: V) -> V {
        V {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
            nan: self.nan || o.nan,
        }
    }

    /// True when the interval part is empty.
    pub fn is_empty_range(&self) -> bool {
        self.lo > self.hi
    }

    /// The single value, when the set is exactly one non-NaN value.
    pub fn single(&self) -> Option<f64> {
        (!self.nan && self.lo == self.hi).then_some(self.lo)
    }

    /// Widens the interval by `d` on each side (infinite and empty bounds stay), and by the
    /// denormal flush: a bound within the denormal range may also be 0.
    pub fn widen(self, d: f64) -> V {
        if self.is_empty_range() {
            return self;
        }
        // Plus one denormal ULP (2⁻¹⁴⁹): results in the denormal range are rounded on an
        // absolute grid, not a relative one.
        let d = d + DENORM_ULP;
        let mut v = V {
            lo: if self.lo.is_finite() { self.lo - d } else { self.lo },
            hi: if self.hi.is_finite() { self.hi + d } else { self.hi },
            nan: self.nan,
        };
        if v.lo.abs() < F32_MIN_NORMAL || v.hi.abs() < F32_MIN_NORMAL {
            v.lo = v.lo.min(0.0);
            v.hi = v.hi.max(0.0);
        }
        v
    }

    /// Widens by `k` units of roundoff relative to the magnitude of the bounds (at least
    /// `floor`): `k·u·max(|bound|, floor)` on each side.
    pub fn widen_rel(self, k: f64, floor: f64) -> V {
        if self.is_empty_range() {
            return self;
        }
        let m = |x: f64| if x.is_finite() { x.abs().max(floor) } else { 0.0 };
        let d = k * U * m(self.lo).max(m(self.hi));
        self.widen(d)
    }

    /// True when `x` is in the set (exactly, no tolerance).
    pub fn contains(&self, x: f64) -> bool {
        if x.is_nan() {
            self.nan
        } else {
            self.lo <= x && x <= self.hi
        }
    }

    /// The largest |finite bound| (0 if none).
    pub fn magnitude(&self) -> f64 {
        [self.lo, self.hi]
            .into_iter()
            .filter(|x| x.is_finite())
            .fold(0.0, |m, x| m.max(x.abs()))
    }

    /// Applies a monotone non-decreasing function to the bounds (NaN-flag handled by the
    /// caller).
    pub fn map_monotone(self, f: impl Fn(f64) -> f64) -> V {
        if self.is_empty_range() {
            return V {
                nan: self.nan,
                ..V::EMPTY
            };
        }
        V {
            lo: f(self.lo),
            hi: f(self.hi),
            nan: self.nan,
        }
    }
}

impl std::fmt::Display for V {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let nan = if self.nan { " ∪ NaN" } else { "" };
        if self.is_empty_range() {
            return write!(f, "{{}}{nan}");
        }
        if self.lo == self.hi {
            write!(f, "{}{nan}", fmt_f(self.lo))
        } else {
            write!(f, "[{}, {}]{nan}", fmt_f(self.lo), fmt_f(self.hi))
        }
    }
}

/// A number for tables: shortest round-trip form of the f32 when it is one, else f64.
pub fn fmt_f(x: f64) -> String {
    let f = x as f32;
    if f64::from(f) == x {
        format!("{f:?}")
    } else {
        format!("{x:.9e}")
    }
}

/// The largest f32 ≤ x (x itself when representable).
pub fn f32_down(x: f64) -> f32 {
    let f = x as f32; // round to nearest
    if f64::from(f) > x {
        next_down32(f)
    } else {
        f
    }
}

/// The smallest f32 ≥ x.
pub fn f32_up(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) < x {
        next_up32(f)
    } else {
        f
    }
}

/// The next f32 above `f` (∞ stays).
pub fn next_up32(f: f32) -> f32 {
    if f.is_nan() || f == f32::INFINITY {
        return f;
    }
    if f == 0.0 {
        return f32::from_bits(1);
    }
    let b = f.to_bits();
    f32::from_bits(if f > 0.0 { b + 1 } else { b - 1 })
}

/// The next f32 below `f`.
pub fn next_down32(f: f32) -> f32 {
    -next_up32(-f)
}

/// The spacing of f32 at `x`: 2^(e−23) for |x| in [2^e, 2^(e+1)).
pub fn ulp32(x: f64) -> f64 {
    let a = x.abs();
    if !a.is_finite() {
        return f64::INFINITY;
    }
    if a < F32_MIN_NORMAL {
        return 2f64.powi(-149);
    }
    2f64.powi(a.log2().floor() as i32 - 23)
}

/// binary16 → f64, exact.
pub fn f16_to_f64(h: u16) -> f64 {
    let sign = if h >> 15 == 1 { -1.0 } else { 1.0 };
    let e = i32::from((h >> 10) & 0x1f);
    let m = f64::from(h & 0x3ff);
    match e {
        0 => sign * m * 2f64.powi(-24),
        31 => {
            if m == 0.0 {
                sign * f64::INFINITY
            } else {
                f64::NAN
            }
        }
        _ => sign * (1.0 + m / 1024.0) * 2f64.powi(e - 15),
    }
}

/// Every finite binary16 value and ±∞, sorted: the grid the f16 acceptance snaps to.
fn f16_grid() -> &'static [f64] {
    use std::sync::OnceLock;
    static GRID: OnceLock<Vec<f64>> = OnceLock::new();
    GRID.get_or_init(|| {
        let mut v: Vec<f64> = (0u16..=0xffff).map(f16_to_f64).filter(|x| !x.is_nan()).collect();
        v.sort_by(|a, b| a.partial_cmp(b).expect("no NaN"));
        v.dedup();
        v
    })
}

/// The largest binary16 value ≤ x (−∞ below the range).
pub fn f16_down(x: f64) -> f64 {
    let g = f16_grid();
    let i = g.partition_point(|&v| v <= x);
    if i == 0 {
        f64::NEG_INFINITY
    } else {
        g[i - 1]
    }
}

/// The smallest binary16 value ≥ x (+∞ above the range).
pub fn f16_up(x: f64) -> f64 {
    let g = f16_grid();
    let i = g.partition_point(|&v| v < x);
    if i == g.len() {
        f64::INFINITY
    } else {
        g[i]
    }
}

/// The values a GPU texel channel of `format` may hold when the shader computed a value in
/// `v`, as an interval of the decoded (f32) readback value: see the module docs.
pub fn accepted(v: &V, format: IntermediateFormat) -> V {
    if v.is_empty_range() {
        // Only NaN was possible: unorm stores it as 0 (Vulkan: NaN → 0), floats keep it.
        return match format {
            IntermediateFormat::Rgba8Unorm if v.nan => V::exact(0.0),
            _ => *v,
        };
    }
    match format {
        IntermediateFormat::Rgba32Float => {
            let mut r = V {
                lo: f64::from(f32_down(v.lo)),
                hi: f64::from(f32_up(v.hi)),
                nan: v.nan,
            };
            // Vulkan lets f32 results be flushed to zero when denormal.
            if r.lo.abs() < F32_MIN_NORMAL || r.hi.abs() < F32_MIN_NORMAL {
                r.lo = r.lo.min(0.0);
                r.hi = r.hi.max(0.0);
            }
            r
        }
        IntermediateFormat::Rgba16Float => {
            // f32 → f16: either neighbour; the largest finite f16 is 65504, beyond it an
            // implementation rounding towards zero keeps 65504 and one rounding up gives ∞.
            let mut lo = f16_down(v.lo);
            let mut hi = f16_up(v.hi);
            let f16_min_normal = 2f64.powi(-14);
            if lo.abs() < f16_min_normal || hi.abs() < f16_min_normal || (lo < 0.0 && hi > 0.0) {
                lo = lo.min(0.0);
                hi = hi.max(0.0);
            }
            if v.lo > 65504.0 {
                lo = 65504.0;
            }
            if v.hi < -65504.0 {
                hi = -65504.0;
            }
            V { lo, hi, nan: v.nan }
        }
        IntermediateFormat::Rgba8Unorm => {
            let c = |x: f64| if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
            let lo = ((255.0 * c(v.lo) - 0.6).ceil()).max(0.0);
            let hi = ((255.0 * c(v.hi) + 0.6).floor()).min(255.0);
            let mut r = V {
                lo: lo / 255.0,
                hi: hi / 255.0,
                nan: false,
            };
            if v.nan {
                r = r.join(V::exact(0.0));
            }
            r
        }
    }
}

/// True when the decoded GPU value `gpu` is acceptable for a shader value in `v`.
pub fn accepts(v: &V, format: IntermediateFormat, gpu: f32) -> bool {
    let a = accepted(v, format);
    let g = f64::from(gpu);
    if g.is_nan() {
        return a.nan;
    }
    match format {
        // Decoded bytes are k/255 in f32: compare on the byte grid.
        IntermediateFormat::Rgba8Unorm => {
            let b = (g * 255.0).round();
            b >= (a.lo * 255.0).round() && b <= (a.hi * 255.0).round()
        }
        _ => a.lo <= g && g <= a.hi,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f16_grid_bounds() {
        assert_eq!(f16_down(1.0), 1.0);
        assert_eq!(f16_up(1.0), 1.0);
        assert_eq!(f16_up(1.0 + 1e-9), 1.0 + 1.0 / 1024.0);
        assert_eq!(f16_down(0.999_999), 1.0 - 1.0 / 2048.0);
        assert_eq!(f16_up(70000.0), f64::INFINITY);
        assert_eq!(f16_down(f64::INFINITY), f64::INFINITY);
    }

    #[test]
    fn unorm_acceptance_is_half_an_lsb_plus_allowance() {
        let f = IntermediateFormat::Rgba8Unorm;
        let v = V::exact(0.5);
        assert!(accepts(&v, f, 128.0 / 255.0));
        assert!(accepts(&v, f, 127.0 / 255.0));
        assert!(!accepts(&v, f, 126.0 / 255.0));
        let one = V::exact(1.0);
        assert!(accepts(&one, f, 1.0));
        assert!(!accepts(&one, f, 254.0 / 255.0));
        let zero = V::exact(0.0);
        assert!(accepts(&zero, f, 0.0));
        assert!(!accepts(&zero, f, 1.0 / 255.0));
    }

    #[test]
    fn float_acceptance() {
        let v = V::exact(0.1);
        assert!(accepts(&v, IntermediateFormat::Rgba32Float, 0.1));
        assert!(!accepts(&v, IntermediateFormat::Rgba32Float, next_up32(0.1)));
        assert!(accepts(&V::exact(1.0), IntermediateFormat::Rgba16Float, 1.0));
        assert!(!accepts(&V::exact(1.0), IntermediateFormat::Rgba16Float, 0.999_511_7));
        assert!(accepts(&V::NAN, IntermediateFormat::Rgba16Float, f32::NAN));
        assert!(!accepts(&V::exact(0.5), IntermediateFormat::Rgba16Float, f32::NAN));
    }
}
