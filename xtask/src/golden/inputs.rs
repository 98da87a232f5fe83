//! The inputs of `stylize` cases, generated deterministically (integer arithmetic only) so
//! the committed PNGs under `goldens/inputs/` can be checked against their generator.

use image::{Rgb, RgbImage};

/// A generator of one input image.
pub type Generator = fn() -> RgbImage;

/// The generated inputs: `(file name under goldens/inputs/, generator)`.
pub const INPUTS: &[(&str, Generator)] = &[("landscape.png", landscape)];

/// A small photo-like landscape, 160×120: a sky gradient, a pure-white cloud and a
/// pure-white paper border (which the pigment pass must leave alone), a soft sun, flat
/// green hills with hard edges, a dark tree and a grey road with a smooth ramp.
pub fn landscape() -> RgbImage {
    let (w, h) = (160i32, 120i32);
    RgbImage::from_fn(w as u32, h as u32, |x, y| {
        let (x, y) = (x as i32, y as i32);
        // Paper border: pure white.
        if x < 4 || y < 4 || x >= w - 4 || y >= h - 4 {
            return Rgb([255, 255, 255]);
        }
        // Tree: a dark trunk and a dark round crown.
        let (cx, cy) = (x - 118, y - 52);
        if cx * cx + cy * cy <= 14 * 14 || ((114..=121).contains(&x) && (52..=86).contains(&y)) {
            return Rgb([34, 46 + ((x + y) % 3) as u8, 30]);
        }
        // Road: a grey ramp narrowing towards the horizon.
        let road_half = (y - 70) * 5 / 8;
        if y >= 74 && (x - 70).abs() <= road_half {
            let g = (90 + (y - 74) * 2) as u8;
            return Rgb([g, g, g.saturating_add(6)]);
        }
        // Hills: two flat greens separated by a hard edge.
        let hill_far = 66 + ((x - 40) * (x - 40)) / 160;
        let hill_near = 84 + ((x - 120) * (x - 120)) / 300;
        if y >= hill_near {
            return Rgb([88, 140, 64]);
        }
        if y >= hill_far.min(80) {
            return Rgb([128, 170, 96]);
        }
        // Cloud: pure white.
        let (kx, ky) = (x - 52, y - 26);
        if kx * kx * 4 + ky * ky * 25 <= 2500 || (kx - 14) * (kx - 14) * 9 + (ky + 4) * (ky + 4) * 25 <= 2500 {
            return Rgb([255, 255, 255]);
        }
        // Sun: a warm disc with a soft rim.
        let (sx, sy) = (x - 128, y - 22);
        let r2 = sx * sx + sy * sy;
        if r2 <= 11 * 11 {
            return Rgb([250, 214, 120]);
        }
        if r2 <= 16 * 16 {
            let t = (r2 - 121) * 255 / (256 - 121);
            let mix = |a: i32, b: i32| ((a * (255 - t) + b * t) / 255) as u8;
            let sky = sky(y);
            return Rgb([
                mix(250, sky[0] as i32),
                mix(214, sky[1] as i32),
                mix(120, sky[2] as i32),
            ]);
        }
        Rgb(sky(y))
    })
}

/// The sky at row `y`: a vertical blue gradient, lighter towards the horizon.
fn sky(y: i32) -> [u8; 3] {
    let t = y.clamp(0, 80);
    [(96 + t * 3 / 2) as u8, (150 + t) as u8, (228 + t / 4).min(250) as u8]
}
