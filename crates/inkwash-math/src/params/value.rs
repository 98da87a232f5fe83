//! The values parameters hold ([`ParamValue`]: parsing from the command line, the
//! components for checks and cache keys) and their generic editor form ([`ParamMut`]).

use super::{PigmentSpace, Style};

/// A parameter's value as a generic editor sees it ([`crate::params::ParamKey::value_mut`]).
#[derive(Debug)]
pub enum ParamMut<'a> {
    /// A number.
    F32(&'a mut f32),
    /// Three numbers (a direction or a colour).
    Vec3(&'a mut [f32; 3]),
    /// A switch.
    Bool(&'a mut bool),
    /// Anything else (a style, a space, a seed, four numbers).
    Other,
}

/// A value a parameter holds: its `f32` components, for the finiteness check and the
/// bitwise comparison of cache keys.
pub trait ParamValue: Copy + PartialEq + Sized {
    /// Parses the value from its command-line text: a finite number, `N` comma-separated
    /// finite numbers, a whole number, a name.
    ///
    /// # Errors
    /// Why `s` is not such a value, in one line.
    fn parse_text(s: &str) -> Result<Self, String>;

    /// The value for an editor; [`ParamMut::Other`] for one without a generic editor.
    fn editor(&mut self) -> ParamMut<'_> {
        ParamMut::Other
    }

    /// The value's `f32` components; empty for a value that is not a number (a style, a
    /// switch, the seed).
    fn floats(&self) -> &[f32] {
        &[]
    }

    /// The value as cache-key words: the bits of each float, or one word for a value that
    /// is not a number.
    fn words(&self) -> Vec<u64> {
        self.floats().iter().map(|x| u64::from(x.to_bits())).collect()
    }

    /// True when `self` and `other` differ: bitwise for floats (so `-0.0` and `0.0` differ,
    /// as the GPU's cache keys do), `!=` otherwise.
    fn differs(&self, other: &Self) -> bool {
        let (a, b) = (self.floats(), other.floats());
        if a.is_empty() {
            self != other
        } else {
            a.iter().zip(b).any(|(x, y)| x.to_bits() != y.to_bits())
        }
    }
}

/// A finite `f32`; NaN and infinities are rejected.
///
/// # Errors
/// `'<s>' is not a number` or `… is not a finite number`.
pub fn parse_f32(s: &str) -> Result<f32, String> {
    let v: f32 = s.trim().parse().map_err(|_| format!("'{s}' is not a number"))?;
    if !v.is_finite() {
        return Err(format!("'{s}' is not a finite number"));
    }
    Ok(v)
}

impl ParamValue for f32 {
    fn editor(&mut self) -> ParamMut<'_> {
        ParamMut::F32(self)
    }
    fn parse_text(s: &str) -> Result<Self, String> {
        parse_f32(s)
    }
    fn floats(&self) -> &[f32] {
        std::slice::from_ref(self)
    }
}
impl<const N: usize> ParamValue for [f32; N] {
    fn editor(&mut self) -> ParamMut<'_> {
        match self.as_mut_slice().try_into() {
            Ok(v3) => ParamMut::Vec3(v3),
            Err(_) => ParamMut::Other,
        }
    }
    fn parse_text(s: &str) -> Result<Self, String> {
        let parts: Vec<&str> = s.split(',').collect();
        if parts.len() != N {
            return Err(format!("'{s}' needs {N} comma-separated numbers, got {}", parts.len()));
        }
        let mut out = [0.0; N];
        for (o, p) in out.iter_mut().zip(parts) {
            *o = parse_f32(p)?;
        }
        Ok(out)
    }
    fn floats(&self) -> &[f32] {
        self
    }
}
impl ParamValue for bool {
    fn editor(&mut self) -> ParamMut<'_> {
        ParamMut::Bool(self)
    }
    fn parse_text(s: &str) -> Result<Self, String> {
        s.trim().parse().map_err(|_| format!("'{s}' is neither true nor false"))
    }
    fn words(&self) -> Vec<u64> {
        vec![u64::from(*self)]
    }
}
impl ParamValue for u64 {
    fn parse_text(s: &str) -> Result<Self, String> {
        s.trim()
            .parse()
            .map_err(|_| format!("'{s}' is not a whole number from 0 to {}", u64::MAX))
    }
    fn words(&self) -> Vec<u64> {
        vec![*self]
    }
}
impl ParamValue for Style {
    fn parse_text(s: &str) -> Result<Self, String> {
        Style::parse(s).ok_or_else(|| format!("unknown style '{s}' (expected watercolour, watercolor or ink)"))
    }
    fn words(&self) -> Vec<u64> {
        vec![*self as u64]
    }
}
impl ParamValue for PigmentSpace {
    fn parse_text(s: &str) -> Result<Self, String> {
        PigmentSpace::parse(s).ok_or_else(|| format!("unknown pigment space '{s}' (expected screen or object)"))
    }
    fn words(&self) -> Vec<u64> {
        vec![*self as u64]
    }
}
