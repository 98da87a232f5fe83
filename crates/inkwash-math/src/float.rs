//! The [`Float`] trait: the handful of operations the effect math needs, implemented for
//! `f32` (what the GPU computes) and `f64` (the reference that error is measured against).

use core::fmt::Debug;
use core::ops::{Add, Div, Mul, Neg, Sub};

/// A floating-point scalar: `f32` or `f64`.
///
/// Only correctly rounded IEEE operations are used (`+ - * /`, `sqrt`, `floor`, comparisons),
/// so results are bit-identical on every platform.
pub trait Float:
    Copy
    + PartialOrd
    + Debug
    + Default
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// 0.5.
    const HALF: Self;
    /// Converts from `f64` (rounding to nearest for `f32`).
    fn from_f64(v: f64) -> Self;
    /// Converts to `f64` (exact).
    fn to_f64(self) -> f64;
    /// Converts from `f32` (exact).
    fn from_f32(v: f32) -> Self;
    /// Converts to `f32` (rounding to nearest).
    fn to_f32(self) -> f32;
    /// Absolute value.
    fn abs(self) -> Self;
    /// Largest integer not greater than `self`.
    fn floor(self) -> Self;
    /// Square root (correctly rounded).
    fn sqrt(self) -> Self;
    /// True for NaN.
    fn is_nan(self) -> bool;
    /// Truncating conversion to `i32`. Precondition: `self` is finite and within `i32`.
    fn to_i32(self) -> i32;
    /// Converts an integer exactly (for `|v| < 2^24`).
    fn from_i32(v: i32) -> Self;
    /// `min` with the WGSL-mirroring rule used here: returns `b` if `b < a`, else `a`.
    #[inline]
    fn min_(self, b: Self) -> Self {
        if b < self {
            b
        } else {
            self
        }
    }
    /// `max`: returns `b` if `b > a`, else `a`.
    #[inline]
    fn max_(self, b: Self) -> Self {
        if b > self {
            b
        } else {
            self
        }
    }
}

macro_rules! impl_float {
    ($t:ty) => {
        impl Float for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const HALF: Self = 0.5;
            #[inline]
            fn from_f64(v: f64) -> Self {
                v as $t
            }
            #[inline]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline]
            fn from_f32(v: f32) -> Self {
                v as $t
            }
            #[inline]
            fn to_f32(self) -> f32 {
                self as f32
            }
            #[inline]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline]
            fn floor(self) -> Self {
                <$t>::floor(self)
            }
            #[inline]
            fn sqrt(self) -> Self {
                <$t>::sqrt(self)
            }
            #[inline]
            fn is_nan(self) -> bool {
                <$t>::is_nan(self)
            }
            #[inline]
            fn to_i32(self) -> i32 {
                self as i32
            }
            #[inline]
            fn from_i32(v: i32) -> Self {
                v as $t
            }
        }
    };
}
impl_float!(f32);
impl_float!(f64);
