//! Edge darkening: pixels whose intensity differs from their 8 neighbours are darkened with
//! eq. 3.1 at the edge density.
//!
//! Mirror of `shaders/edge.wgsl`.

use crate::common::{clamp01, darken3, intensity};
use crate::float::Float;
use crate::image::Image;
use crate::post::PostParams;
use crate::registry::StepArgs;

/// The edge measure of a 3×3 neighbourhood of intensities (row-major, centre at `[1][1]`):
/// the mean of the 8 values `|I_n − I_centre|`.
///
/// Computed as the sum over all 9 (the centre adds exactly 0) divided by 8, in row-major
/// order. Inputs are clamped to \[0,1\] (NaN → 0). WGSL twin: `edge_measure`.
#[inline]
pub fn edge_measure<F: Float>(i: [[F; 3]; 3]) -> F {
    let centre = clamp01(i[1][1]);
    let mut sum = F::ZERO;
    for row in i {
        for v in row {
            sum = sum + (clamp01(v) - centre).abs();
        }
    }
    sum / F::from_f64(8.0)
}

/// One output pixel of edge darkening.
///
/// The 3×3 intensities around `(x, y)` are read with clamp-to-edge; when
/// `edge_measure > edge_threshold` the pixel becomes `darken(c, edge_density)`, else it is
/// unchanged. WGSL twin: `fs_main` in `shaders/edge.wgsl`.
#[inline]
pub fn edge_pixel<F: Float>(input: &Image<[F; 3]>, x: u32, y: u32, p: &PostParams<F>) -> [F; 3] {
    let mut n = [[F::ZERO; 3]; 3];
    for dy in -1i32..=1 {
        for dx in -1i32..=1 {
            let c = input.load_clamped(x as i32 + dx, y as i32 + dy);
            n[(dy + 1) as usize][(dx + 1) as usize] = intensity(c);
        }
    }
    let c = input.get(x, y);
    if edge_measure(n) > p.edge_threshold {
        darken3(c, p.edge_density)
    } else {
        c
    }
}

/// Edge darkening over a whole image (the wobbled image). See [`edge_pixel`].
pub fn edge<F: Float>(input: &Image<[F; 3]>, p: &PostParams<F>) -> Image<[F; 3]> {
    Image::par_from_fn(input.width, input.height, |x, y| edge_pixel(input, x, y, p))
}

/// Edge darkening as a step of the reference chain ([`crate::registry::Pass::cpu`]):
/// [`edge`] of the first input.
pub fn step<F: Float>(a: &StepArgs<'_, F>) -> Image<[F; 3]> {
    edge(a.inputs[0], a.post)
}
