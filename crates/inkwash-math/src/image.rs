//! A plain row-major image container shared by every CPU pass.
//!
//! Row 0 is the top of the image; pixel `(x, y)` lives at `data[y * width + x]`.
//! The texel type is usually `[F; 3]` (an RGB colour in \[0,1\]), `F` (a grey layer) or
//! `u8` / `[u8; 4]` (texture bytes exactly as uploaded to the GPU).

/// A `width × height` image of texels of type `T`, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Image<T> {
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// Row-major texels, `width * height` of them.
    pub data: Vec<T>,
}

impl<T: Copy> Image<T> {
    /// An image filled with `value`.
    pub fn filled(width: u32, height: u32, value: T) -> Self {
        Self {
            width,
            height,
            data: vec![value; width as usize * height as usize],
        }
    }

    /// An image whose texel `(x, y)` is `f(x, y)`.
    pub fn from_fn(width: u32, height: u32, mut f: impl FnMut(u32, u32) -> T) -> Self {
        let mut data = Vec::with_capacity(width as usize * height as usize);
        for y in 0..height {
            for x in 0..width {
                data.push(f(x, y));
            }
        }
        Self { width, height, data }
    }

    /// Texel `(x, y)`. Precondition: `x < width`, `y < height`.
    #[inline]
    pub fn get(&self, x: u32, y: u32) -> T {
        self.data[y as usize * self.width as usize + x as usize]
    }

    /// Mutable texel `(x, y)`. Precondition: `x < width`, `y < height`.
    #[inline]
    pub fn get_mut(&mut self, x: u32, y: u32) -> &mut T {
        &mut self.data[y as usize * self.width as usize + x as usize]
    }

    /// Texel at signed coordinates with clamp-to-edge addressing
    /// (see [`crate::common::clamp_texel`]). Precondition: the image is not empty.
    #[inline]
    pub fn load_clamped(&self, x: i32, y: i32) -> T {
        let (cx, cy) = (
            crate::common::clamp_texel(x, self.width),
            crate::common::clamp_texel(y, self.height),
        );
        self.get(cx, cy)
    }

    /// Texel at signed coordinates with repeat addressing
    /// (see [`crate::common::repeat_texel`]). Precondition: the image is not empty.
    #[inline]
    pub fn load_repeat(&self, x: i32, y: i32) -> T {
        let (rx, ry) = (
            crate::common::repeat_texel(x, self.width),
            crate::common::repeat_texel(y, self.height),
        );
        self.get(rx, ry)
    }

    /// Applies `f` to every texel, producing a new image of the same size.
    pub fn map<U>(&self, f: impl Fn(T) -> U) -> Image<U> {
        Image {
            width: self.width,
            height: self.height,
            data: self.data.iter().map(|&t| f(t)).collect(),
        }
    }

    /// True when the image has no texels.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }
}

/// The size under which [`Image::par_from_fn`] stays on the calling thread: 64 × 64.
pub const PAR_MIN_TEXELS: usize = 4096;

impl<T: Copy + Send + Sync + Default> Image<T> {
    /// Like [`Image::from_fn`], but rows are computed in parallel with rayon. The result does
    /// not depend on scheduling: each texel is a pure function of its coordinates. An image
    /// under [`PAR_MIN_TEXELS`] texels is computed on the calling thread: handing it to the
    /// pool costs more than it saves (the prop oracle's small cases spent a fifth of their
    /// time in the kernel, waking pool threads).
    pub fn par_from_fn(width: u32, height: u32, f: impl Fn(u32, u32) -> T + Sync) -> Self {
        use rayon::prelude::*;
        if (width as usize) * (height as usize) < PAR_MIN_TEXELS {
            return Self::from_fn(width, height, f);
        }
        let mut data = vec![T::default(); width as usize * height as usize];
        if width > 0 {
            data.par_chunks_mut(width as usize).enumerate().for_each(|(y, row)| {
                for (x, t) in row.iter_mut().enumerate() {
                    *t = f(x as u32, y as u32);
                }
            });
        }
        Self { width, height, data }
    }
}

/// A test and benchmark image, `width × height`, deterministic in `seed`: by `(x + 3y) mod 11`
/// exact black, exact (paper) white, magenta, two classes of smooth gradient, and xorshift
/// noise otherwise (a tenth of it with an exact 1 in blue), so flat regions, edges and the
/// blank-paper test all occur.
///
/// The noise is xorshift64 (13, 7, 17) from `seed · 0x9e3779b97f4a7c15 | 1`, its top 24
/// bits as a float in \[0, 1).
pub fn test_pattern(width: u32, height: u32, seed: u64) -> Image<[f32; 3]> {
    let mut state = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    let mut rnd = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32
    };
    Image::from_fn(width, height, |x, y| {
        let r = rnd();
        match (x + 3 * y) % 11 {
            0 => [0.0, 0.0, 0.0],
            1 => [1.0, 1.0, 1.0],
            2 => [1.0, 0.0, 1.0],
            3 | 4 => {
                let v = (x as f32 / width as f32 + y as f32 / height as f32) * 0.5;
                [v, 0.5 * v, 1.0 - v]
            }
            _ => [r, rnd(), if r > 0.9 { 1.0 } else { rnd() }],
        }
    })
}
