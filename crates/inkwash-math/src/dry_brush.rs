//! Dry brush: a brush low on water skims the paper's peaks and skips its valleys, so the
//! paper shows through the wash where the grain is low.
//!
//! MNPR (Montesdeoca et al.) lerps the colour to the paper where the paper height plus the
//! dry-brush amount falls below zero, `lerp(C, paper, saturate(|h + a|·15))`. Here the paper
//! grain `h` is in \[0, 1\] (1 a peak) and the amount `B` in \[0, 1\] (0 a wet brush, 1 bone
//! dry) is the height under which the brush skips:
//!
//! ```text
//! k  = saturate((B − h) · 15)       the share of paper showing (15: MNPR's sharpness)
//! C' = C · (1 − k) + k              the colour towards paper white
//! ```
//!
//! written as `C·(1 − k) + k` rather than `C + (1 − C)·k` so that both ends are exact:
//! `k = 0` gives `C` and `k = 1` gives exactly 1, blank paper, for every finite `C` (a
//! contracted `fma(C, 1 − k, k)` too). `B = 0` is the identity (`k = 0` for every `h ≥ 0`,
//! and the pass is skipped); the share of painted pixels that show paper grows with `B`,
//! and they are where `h` is lowest (`k` falls as `h` rises). White is a fixed point. The
//! pass runs on the colour before the wobble (after the granulation), outside the fused
//! kernel, so the paper lighting later shades the paper it uncovers like any other.
//!
//! **Flying white** (飛白), in the ink style: a dry brush dragged along a stroke leaves
//! streaks of paper inside it, running the way the brush moved. The stroke runs along the
//! silhouette, whose tangent the screen-space normal gives: with the view-space normal `n`
//! (x right, y up), `a = (n.x, −n.y)/|(n.x, n.y)|` points across the stroke on the screen
//! (y down) and `t = (−a.y, a.x)` along it. The brush meets the grain averaged along its
//! path, over 6 px either side (a line integral convolution of the grain along the local
//! tangent),
//!
//! ```text
//! h = (Σ over s = −6 … 6 of grain((q + s·t) / scale)) / 13     q the pixel centre
//! ```
//!
//! and the same `k = saturate((B − h)·15)` opens streaks along the stroke where that average
//! is low: dashes of paper drawn out the way the brush ran, following the silhouette's
//! curve. Chosen over two others, looked at on the teapot and the ogre: reading the grain in
//! a frame rotated about the image's origin, `(q·a, q·t)`, sweeps the texture hundreds of
//! texels per pixel wherever `a` turns and draws fans, not streaks; the minimum along the
//! tangent instead of the mean bares nearly the whole stroke at `B = 0.35`. The mean keeps
//! the grain's mean, so `B` means about what it means in watercolour. Where the surface faces the viewer (`|(n.x, n.y)|² ≤ 10⁻⁶`, which
//! includes the paper, where the geometry writes no normal, and `stylize`, which has none)
//! there is no stroke direction, and the grain is read as in the watercolour style. The
//! normal's components are read clamped to \[−1, 1\] with NaN as 0, so the frame is always
//! finite. Only the grain's position changes: the properties above hold for `h` as read.
//!
//! Mirror of `shaders/dry_brush.wgsl`.

use crate::common::{bilinear_repeat, clamp01, pixel_centre, texture_position};
use crate::float::Float;
use crate::image::Image;
use crate::params::Style;
use crate::post::PostParams;
use crate::registry::StepArgs;

/// How far along the stroke, either side, the flying white averages the grain, in px: the
/// streaks are about twice this long. WGSL twin: `FLYING_WHITE_REACH`.
pub const FLYING_WHITE_REACH: i32 = 6;

/// Below this `|(n.x, n.y)|²` the surface faces the viewer and has no stroke direction.
/// WGSL twin: `FLYING_WHITE_MIN_TILT`.
pub const FLYING_WHITE_MIN_TILT: f32 = 1e-6;

/// A normal's component as the flying white reads it: clamped to \[−1, 1\], NaN → 0.
/// WGSL twin: `flying_white_component`.
#[inline]
pub fn flying_white_component<F: Float>(x: F) -> F {
    if x.is_nan() {
        F::ZERO
    } else {
        x.max_(-F::ONE).min_(F::ONE)
    }
}

/// The unit vector across the stroke on the screen, `(n.x, −n.y)` normalised, for the
/// view-space normal `n`; `None` where the surface faces the viewer
/// ([`FLYING_WHITE_MIN_TILT`]). WGSL twin: `flying_white_across` (which returns (0, 0) for
/// `None`).
#[inline]
pub fn flying_white_across<F: Float>(n: [F; 3]) -> Option<[F; 2]> {
    let ax = flying_white_component(n[0]);
    let ay = -flying_white_component(n[1]);
    let len2 = ax * ax + ay * ay;
    if len2 <= F::from_f32(FLYING_WHITE_MIN_TILT) {
        return None;
    }
    let len = len2.sqrt();
    Some([ax / len, ay / len])
}

/// The paper grain the dry brush reads at pixel `(x, y)`, with repeat addressing: at the
/// pixel centre over the texture scale, and in the ink style where the surface turns away,
/// its mean along the stroke, at `q + s·t` for `s = −6 … 6`, the centre first
/// ([`flying_white_across`]; the GPU reads the positions off the centre with all four taps
/// whatever the scale, since they are no texel centres). WGSL twin: `dry_brush_grain`.
#[inline]
pub fn dry_brush_grain<F: Float>(paper: &Image<F>, x: u32, y: u32, normal: [F; 3], p: &PostParams<F>) -> F {
    let q = pixel_centre::<F>(x, y);
    let mut h = bilinear_repeat(paper, texture_position(q, p.texture_scale));
    let across = if p.style == Style::Ink {
        flying_white_across(normal)
    } else {
        None
    };
    let Some(a) = across else {
        return h;
    };
    let t = [-a[1], a[0]];
    for s in -FLYING_WHITE_REACH..=FLYING_WHITE_REACH {
        if s == 0 {
            continue;
        }
        let o = F::from_i32(s);
        let at = [q[0] + o * t[0], q[1] + o * t[1]];
        h = h + bilinear_repeat(paper, texture_position(at, p.texture_scale));
    }
    h / F::from_i32(2 * FLYING_WHITE_REACH + 1)
}

/// How sharply the paper shows through past the threshold: `k` goes from 0 to 1 over
/// `1/15` of the grain's range (MNPR's constant). WGSL twin: `DRY_BRUSH_SHARPNESS`.
pub const DRY_BRUSH_SHARPNESS: f32 = 15.0;

/// The share of paper showing, `k = saturate((B − h) · 15)`, where the paper grain is `h`
/// and the dry-brush amount `b`. WGSL twin: `dry_brush_share`.
#[inline]
pub fn dry_brush_share<F: Float>(h: F, b: F) -> F {
    clamp01((b - h) * F::from_f32(DRY_BRUSH_SHARPNESS))
}

/// One output pixel of the dry-brush pass: `c · (1 − k) + k` with `k` the
/// [`dry_brush_share`] of the paper grain [`dry_brush_grain`] (at `q / texture_scale`, or in
/// the ink style the flying white's streaks along the stroke that the view-space normal
/// `normal` gives). WGSL twin:
/// `dry_brush_pixel` in `shaders/dry_brush.wgsl`.
#[inline]
pub fn dry_brush_pixel<F: Float>(
    c: [F; 3],
    paper: &Image<F>,
    normal: [F; 3],
    x: u32,
    y: u32,
    p: &PostParams<F>,
) -> [F; 3] {
    let h = dry_brush_grain(paper, x, y, normal, p);
    let k = dry_brush_share(h, p.dry_brush);
    let keep = F::ONE - k;
    [c[0] * keep + k, c[1] * keep + k, c[2] * keep + k]
}

/// The dry-brush pass over a whole image, with the geometry's view-space normals `normal`
/// (read with clamp-to-edge; one texel of 0 with no geometry). See [`dry_brush_pixel`].
pub fn dry_brush<F: Float>(
    input: &Image<[F; 3]>,
    paper: &Image<F>,
    normal: &Image<[F; 3]>,
    p: &PostParams<F>,
) -> Image<[F; 3]> {
    Image::par_from_fn(input.width, input.height, |x, y| {
        let n = normal.load_clamped(x as i32, y as i32);
        dry_brush_pixel(input.get(x, y), paper, n, x, y, p)
    })
}

/// The dry brush as a step of the reference chain ([`crate::registry::Pass::cpu`]):
/// [`dry_brush`] of the first input with the paper grain and the geometry's normals (none,
/// in `stylize`: no stroke direction).
pub fn step<F: Float>(a: &StepArgs<'_, F>) -> Image<[F; 3]> {
    match a.geometry {
        Some(g) => dry_brush(a.inputs[0], &a.tex.paper, g.normal, a.post),
        None => dry_brush(a.inputs[0], &a.tex.paper, &Image::filled(1, 1, [F::ZERO; 3]), a.post),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::common::is_white;
    use crate::params::Params;
    use crate::texture::ProceduralTextures;

    fn setup(b: f32) -> (Image<[f64; 3]>, crate::reference::Textures<f64>, PostParams<f64>) {
        let img = Image::from_fn(64, 48, |x, y| {
            if x < 8 {
                [1.0; 3]
            } else {
                [0.2 + 0.005 * f64::from(x), 0.4, 0.3 + 0.01 * f64::from(y)]
            }
        });
        let tex = crate::reference::Textures::from_procedural(&ProceduralTextures::generate(64, 48, 5));
        let p = PostParams::new(&Params {
            dry_brush: b,
            ..Params::default()
        });
        (img, tex, p)
    }

    /// No geometry: no stroke direction.
    fn flat() -> Image<[f64; 3]> {
        Image::filled(1, 1, [0.0; 3])
    }

    fn grain(tex: &crate::reference::Textures<f64>, p: &PostParams<f64>, x: u32, y: u32) -> f64 {
        bilinear_repeat(&tex.paper, texture_position(pixel_centre::<f64>(x, y), p.texture_scale))
    }

    #[test]
    fn zero_is_the_identity_one_is_bare_paper_and_white_stays_white() {
        let (img, tex, p) = setup(0.0);
        assert_eq!(dry_brush(&img, &tex.paper, &flat(), &p), img);
        let (img, tex, p) = setup(1.0);
        let out = dry_brush(&img, &tex.paper, &flat(), &p);
        for y in 0..img.height {
            for x in 0..img.width {
                let c = out.get(x, y);
                if x < 8 {
                    assert_eq!(c, [1.0; 3], "white at ({x}, {y})");
                }
                // Fully shown paper is exactly blank paper (the later passes' white test).
                if dry_brush_share(grain(&tex, &p, x, y), p.dry_brush) == 1.0 {
                    assert!(is_white(c), "({x}, {y}): {c:?}");
                }
                assert!(c.iter().all(|v| (0.0..=1.0).contains(v)));
            }
        }
    }

    /// The properties of the issue: the share of painted pixels that show paper grows with
    /// B, and those pixels are where the grain is lowest.
    #[test]
    fn paper_shows_where_the_grain_is_lowest_and_more_as_it_dries() {
        let mut last = 0usize;
        for b in [0.2, 0.4, 0.6, 0.8] {
            let (img, tex, p) = setup(b);
            let out = dry_brush(&img, &tex.paper, &flat(), &p);
            let (mut shown, mut kept) = (Vec::new(), Vec::new());
            for y in 0..img.height {
                for x in 8..img.width {
                    let h = grain(&tex, &p, x, y);
                    if out.get(x, y) != img.get(x, y) {
                        shown.push(h);
                    } else {
                        kept.push(h);
                    }
                }
            }
            assert!(
                shown.len() > last,
                "B = {b}: {} pixels show paper, {last} at the drier B before",
                shown.len()
            );
            last = shown.len();
            let highest_shown = shown.iter().copied().fold(f64::MIN, f64::max);
            let lowest_kept = kept.iter().copied().fold(f64::MAX, f64::min);
            assert!(
                highest_shown < lowest_kept + 1e-12 && highest_shown < f64::from(b),
                "B = {b}: paper shows up to grain {highest_shown}, paint stays from {lowest_kept}"
            );
        }
        assert!(last < 64 * 48, "B = 0.8 still leaves paint");
    }

    /// Flying white, the issue's property: in the ink style the paper shows in streaks along
    /// the stroke, the way the silhouette runs. With the normals tilted to +x everywhere
    /// (strokes running down the screen) the output changes less than half as much from a
    /// pixel to the one below it as to the one beside it; tilted to −y (strokes across), the
    /// other way round. In the watercolour style the normals change nothing.
    #[test]
    fn flying_white_streaks_run_along_the_stroke() {
        let tex = crate::reference::Textures::from_procedural(&ProceduralTextures::generate(64, 64, 9));
        let img = Image::filled(64, 64, [0.05f64; 3]);
        let shares = |normal: [f64; 3], style: Style| {
            let mut params = Params::for_style(style);
            params.dry_brush = 0.45;
            let p = PostParams::<f64>::new(&params);
            let out = dry_brush(&img, &tex.paper, &Image::filled(1, 1, normal), &p);
            (out.map(|c| c[0]), dry_brush(&img, &tex.paper, &flat(), &p))
        };
        // Mean |Δ| of the output to the pixel (dx, dy) away.
        let change = |o: &Image<f64>, dx: u32, dy: u32| {
            let mut s = 0.0;
            for y in 0..60 {
                for x in 0..60 {
                    s += (o.get(x, y) - o.get(x + dx, y + dy)).abs();
                }
            }
            s / 3600.0
        };
        let (down, _) = shares([0.9, 0.0, 0.3], Style::Ink);
        let (across, _) = shares([0.0, -0.9, 0.3], Style::Ink);
        // Measured: 3.3× and 2.9× (the isotropic grain: about 1×).
        assert!(
            change(&down, 0, 1) * 2.0 < change(&down, 1, 0),
            "streaks down the screen"
        );
        assert!(
            change(&across, 1, 0) * 2.0 < change(&across, 0, 1),
            "streaks across the screen"
        );
        // Paper shows in both (the streaks are there), as much as without the streaks.
        let shown = |o: &Image<f64>| o.data.iter().filter(|&&v| v > 0.05).count();
        assert!(shown(&down) > 200 && shown(&across) > 200);
        // Watercolour, and ink facing the viewer: the isotropic grain.
        let (wc, wc_flat) = shares([0.9, 0.0, 0.3], Style::Watercolour);
        assert_eq!(wc.data, wc_flat.map(|c| c[0]).data);
        let (facing, facing_flat) = shares([0.0, 0.0, 1.0], Style::Ink);
        assert_eq!(facing.data, facing_flat.map(|c| c[0]).data);
    }

    #[test]
    fn the_stroke_frame_is_finite_for_any_normal() {
        for n in [
            [f64::NAN, 0.5, 0.0],
            [f64::INFINITY, -f64::INFINITY, 1.0],
            [1e-300, 0.0, 1.0],
            [3.0, 4.0, 0.0],
        ] {
            if let Some(a) = flying_white_across(n) {
                assert!(
                    a.iter().all(|v| v.is_finite()) && ((a[0] * a[0] + a[1] * a[1]) - 1.0).abs() < 1e-12,
                    "{n:?}: {a:?}"
                );
            }
        }
        assert_eq!(flying_white_across([0.0, 0.0, 1.0f64]), None);
        assert_eq!(flying_white_across([0.6, 0.8, 0.0f64]), Some([0.6, -0.8]));
    }
}
