//! The flicker metric of the pigment layer in animation (`cargo xtask flicker`).
//!
//! The pigment pass darkens each pixel by a factor `k = I(pigment) / I(edge)` (the pass's
//! output intensity over its input's). With screen-space noise `k` stays on the screen
//! while the object turns under it ("shower door"); with object-space noise it moves with
//! the surface. The metric compensates the geometry's own motion with the object-space
//! position buffer: for each pixel of frame `t+1`, the surface point's object position is
//! reprojected with frame `t`'s camera, `k` of frame `t` is interpolated there (bilinearly,
//! over four texels that all show that same surface point), and the mean of
//! `|k_{t+1} − k_t|` over the pixels covered in both frames is the flicker.
//!
//! Not a pass: no WGSL twin. It measures the CPU reference's frames (the GPU agrees with them
//! to rounding, see the GPU crate's tests).

use crate::common::intensity;
use crate::image::Image;
use glam::{DMat4, DVec4};

/// Below this input intensity the factor is undefined (black ink stays black) and the pixel
/// is not measured.
pub const MIN_INTENSITY: f32 = 1e-3;

/// The pigment darkening factor per pixel: `I(after) / I(before)` where `I(before) ≥`
/// [`MIN_INTENSITY`], `None` elsewhere. `before` is the pigment pass's input (the edge
/// output), `after` its output. Precondition: same size.
pub fn darkening_factor(before: &Image<[f32; 3]>, after: &Image<[f32; 3]>) -> Image<Option<f32>> {
    Image::from_fn(before.width, before.height, |x, y| {
        let i0 = intensity(before.get(x, y));
        (i0 >= MIN_INTENSITY).then(|| intensity(after.get(x, y)) / i0)
    })
}

/// One animation frame as the metric sees it.
#[derive(Clone, Copy, Debug)]
pub struct FlickerFrame<'a> {
    /// [`darkening_factor`] of the frame.
    pub factor: &'a Image<Option<f32>>,
    /// Object-space position per pixel (the geometry's `object_position`).
    pub object: &'a Image<[f32; 3]>,
    /// Coverage per pixel.
    pub covered: &'a Image<bool>,
    /// Object space → clip space (`proj · view`) of the frame's camera.
    pub view_proj: DMat4,
}

/// The result of comparing two consecutive frames.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Flicker {
    /// Mean `|k_{t+1} − k_t|` over the measured pixels (0 when none).
    pub mean: f64,
    /// Pixels measured (covered in both frames, the same surface point, factor defined).
    pub pixels: usize,
}

/// The flicker between `prev` (frame `t`) and `next` (frame `t+1`); see the module docs.
///
/// A pixel of `next` is measured when it is covered with a defined factor, its object
/// position `X` projects inside `prev`'s image (`(x/w·½ + ½)·W`, `(½ − y/w·½)·H`, the
/// rasteriser's viewport), and the four `prev` texels around the projection are covered,
/// have defined factors and hold points within `tolerance` (object units) of `X` (so `X`
/// was visible there, not occluded). Precondition: both frames have the same size.
pub fn flicker(prev: &FlickerFrame<'_>, next: &FlickerFrame<'_>, tolerance: f64) -> Flicker {
    let (w, h) = (prev.factor.width, prev.factor.height);
    let (wf, hf) = (f64::from(w), f64::from(h));
    let mut sum = 0.0;
    let mut pixels = 0usize;
    for y in 0..next.factor.height {
        for x in 0..next.factor.width {
            let (Some(k1), true) = (next.factor.get(x, y), next.covered.get(x, y)) else {
                continue;
            };
            let p = next.object.get(x, y).map(f64::from);
            let c = prev.view_proj * DVec4::new(p[0], p[1], p[2], 1.0);
            if c.w.is_nan() || c.w <= 0.0 {
                continue;
            }
            let xs = (c.x / c.w * 0.5 + 0.5) * wf - 0.5;
            let ys = (0.5 - c.y / c.w * 0.5) * hf - 0.5;
            if !(xs >= 0.0 && ys >= 0.0 && xs < wf - 1.0 && ys < hf - 1.0) {
                continue;
            }
            let (x0, y0) = (xs.floor() as u32, ys.floor() as u32);
            let (fx, fy) = (xs - f64::from(x0), ys - f64::from(y0));
            let mut k = [0.0f64; 4];
            let mut ok = true;
            for (n, (dx, dy)) in [(0, 0), (1, 0), (0, 1), (1, 1)].into_iter().enumerate() {
                let (tx, ty) = (x0 + dx, y0 + dy);
                let q = prev.object.get(tx, ty).map(f64::from);
                let d2 = (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) + (q[2] - p[2]).powi(2);
                match (prev.covered.get(tx, ty), prev.factor.get(tx, ty)) {
                    (true, Some(v)) if d2 <= tolerance * tolerance => k[n] = f64::from(v),
                    _ => ok = false,
                }
            }
            if !ok {
                continue;
            }
            let top = k[0] + (k[1] - k[0]) * fx;
            let bottom = k[2] + (k[3] - k[2]) * fx;
            let k0 = top + (bottom - top) * fy;
            sum += (f64::from(k1) - k0).abs();
            pixels += 1;
        }
    }
    Flicker {
        mean: if pixels > 0 { sum / pixels as f64 } else { 0.0 },
        pixels,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic turntable: a flat plane z = 0 facing an orthographic-like camera that
    /// translates by one pixel per frame. A factor painted on the surface (a function of the
    /// object position) does not flicker at all; one painted on the screen (a function of the
    /// pixel) flickers by its own change under a one-pixel shift.
    #[test]
    fn surface_attached_factor_does_not_flicker_and_screen_attached_does() {
        let (w, h) = (32u32, 24u32);
        // Object x,y in [-1, 1] map to the image; frame t shifts the camera by t pixels.
        let camera = |t: f64| DMat4::from_translation(glam::DVec3::new(-t * 2.0 / f64::from(w), 0.0, 0.0));
        let object_at = |t: f64, x: u32, y: u32| {
            let xn = (f64::from(x) + 0.5) / f64::from(w) * 2.0 - 1.0 + t * 2.0 / f64::from(w);
            let yn = 1.0 - (f64::from(y) + 0.5) / f64::from(h) * 2.0;
            [xn as f32, yn as f32, 0.0]
        };
        let surface = |p: [f32; 3]| 0.8 + 0.1 * (p[0] * 3.0).sin() * (p[1] * 2.0).cos();
        let screen = |x: u32, y: u32| if (x + y).is_multiple_of(2) { 0.7 } else { 0.9 };
        let covered = Image::filled(w, h, true);
        type Frame = (Image<[f32; 3]>, Image<Option<f32>>, Image<Option<f32>>);
        let frames: Vec<Frame> = (0..2)
            .map(|t| {
                let obj = Image::from_fn(w, h, |x, y| object_at(f64::from(t), x, y));
                let surf = obj.map(|p| Some(surface(p)));
                let scr = Image::from_fn(w, h, |x, y| Some(screen(x, y)));
                (obj, surf, scr)
            })
            .collect();
        let frame = |t: usize, screen_space: bool| FlickerFrame {
            factor: if screen_space { &frames[t].2 } else { &frames[t].1 },
            object: &frames[t].0,
            covered: &covered,
            view_proj: camera(t as f64),
        };
        let s = flicker(&frame(0, false), &frame(1, false), 0.2);
        let c = flicker(&frame(0, true), &frame(1, true), 0.2);
        assert!(s.pixels > (w * h / 2) as usize, "{s:?}");
        assert_eq!(s.pixels, c.pixels);
        assert!(s.mean < 1e-6, "{s:?}");
        assert!((c.mean - 0.2).abs() < 1e-6, "{c:?}");
        // Nothing covered: nothing measured.
        let none = Image::filled(w, h, false);
        let empty = FlickerFrame {
            covered: &none,
            ..frame(1, true)
        };
        assert_eq!(flicker(&frame(0, true), &empty, 0.2).pixels, 0);
    }

    #[test]
    fn factor_is_output_over_input_intensity() {
        let a = Image::from_fn(2, 1, |x, _| if x == 0 { [0.5; 3] } else { [0.0; 3] });
        let b = Image::from_fn(2, 1, |_, _| [0.25; 3]);
        let k = darkening_factor(&a, &b);
        assert_eq!(k.get(0, 0), Some(0.5));
        assert_eq!(k.get(1, 0), None);
    }
}
