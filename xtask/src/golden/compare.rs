//! Comparing an actual image with its golden: FLIP (NVIDIA's perceptual metric, through the
//! `nv-flip` crate, as wgpu and vello use it) plus absolute error per channel.

use image::RgbImage;

use super::case::Tolerance;

/// Upper bounds (inclusive, 8-bit units) of the absolute-error histogram buckets.
pub const HISTOGRAM_BUCKETS: [u8; 9] = [0, 1, 3, 7, 15, 31, 63, 127, 255];

/// Everything measured between a golden and an actual image of the same size.
#[derive(Clone, Debug)]
pub struct Metrics {
    /// Mean of the FLIP error map, in [0, 1].
    pub flip_mean: f64,
    /// 99th percentile (nearest rank) of the FLIP error map.
    pub flip_p99: f64,
    /// Largest FLIP error of any pixel.
    pub flip_max: f64,
    /// Largest absolute difference over every channel, 8-bit units.
    pub max_abs: f64,
    /// Mean absolute difference over every channel, 8-bit units.
    pub mean_abs: f64,
    /// Largest absolute difference per channel (R, G, B).
    pub max_abs_rgb: [u8; 3],
    /// Mean absolute difference per channel (R, G, B).
    pub mean_abs_rgb: [f64; 3],
    /// Pixels where any channel differs.
    pub differing_pixels: u64,
    /// Per channel, the number of values whose absolute error falls in each bucket of
    /// [`HISTOGRAM_BUCKETS`] (`0`, `1`, `2–3`, `4–7`, …, `128–255`).
    pub histogram: [[u64; HISTOGRAM_BUCKETS.len()]; 3],
}

impl Metrics {
    /// The value of a metric named like a [`Tolerance`] field.
    pub fn get(&self, metric: &str) -> f64 {
        match metric {
            "flip_mean" => self.flip_mean,
            "flip_p99" => self.flip_p99,
            "max_abs" => self.max_abs,
            "mean_abs" => self.mean_abs,
            _ => f64::NAN,
        }
    }

    /// The metrics over their bounds, as `metric = value > bound` lines (empty: it passes).
    pub fn violations(&self, tol: &Tolerance) -> Vec<String> {
        tol.bounds()
            .into_iter()
            .filter(|&(m, bound)| self.get(m).is_nan() || self.get(m) > bound)
            .map(|(m, bound)| format!("{m} = {} > {}", fmt_metric(m, self.get(m)), fmt_metric(m, bound)))
            .collect()
    }
}

/// A metric for display: FLIP with 5 decimals, abs error with 3 (max as an integer).
pub fn fmt_metric(metric: &str, v: f64) -> String {
    match metric {
        "max_abs" if v.is_infinite() => "unbounded".to_string(),
        "max_abs" => format!("{v:.0}"),
        "mean_abs" => format!("{v:.3}"),
        _ => format!("{v:.5}"),
    }
}

/// The label of histogram bucket `i`: `0`, `1`, `2–3`, …
pub fn bucket_label(i: usize) -> String {
    let hi = HISTOGRAM_BUCKETS[i];
    let lo = if i == 0 { 0 } else { HISTOGRAM_BUCKETS[i - 1] + 1 };
    if lo == hi {
        format!("{hi}")
    } else {
        format!("{lo}–{hi}")
    }
}

fn bucket(err: u8) -> usize {
    HISTOGRAM_BUCKETS
        .iter()
        .position(|&hi| err <= hi)
        .unwrap_or(HISTOGRAM_BUCKETS.len() - 1)
}

/// Where two images differ at all: each pixel's largest channel difference `d`, black for
/// 0 and through FLIP's magma LUT as `0.3 + 0.7·sqrt(d/255)` otherwise, so even a 1-LSB
/// difference shows (the FLIP map is near black for those).
pub fn abs_diff_map(expected: &RgbImage, actual: &RgbImage) -> RgbImage {
    let lut = nv_flip::magma_lut().to_vec();
    RgbImage::from_fn(expected.width(), expected.height(), |x, y| {
        let (e, a) = (expected.get_pixel(x, y), actual.get_pixel(x, y));
        let d = (0..3).map(|c| e[c].abs_diff(a[c])).max().unwrap_or(0);
        if d == 0 {
            return image::Rgb([0, 0, 0]);
        }
        let t = 0.3 + 0.7 * (f64::from(d) / 255.0).sqrt();
        let i = ((t * 255.0).round() as usize).min(255) * 3;
        image::Rgb([lut[i], lut[i + 1], lut[i + 2]])
    })
}

/// Compares `actual` with `expected` (same size), returning the metrics and the FLIP error
/// map coloured with FLIP's magma LUT (black = identical).
///
/// # Panics
/// If the sizes differ (callers check first).
pub fn compare(expected: &RgbImage, actual: &RgbImage) -> (Metrics, RgbImage) {
    assert_eq!(expected.dimensions(), actual.dimensions(), "compare: size mismatch");
    let (w, h) = expected.dimensions();

    let mut max_abs_rgb = [0u8; 3];
    let mut sum_rgb = [0u64; 3];
    let mut histogram = [[0u64; HISTOGRAM_BUCKETS.len()]; 3];
    let mut differing_pixels = 0;
    for (e, a) in expected.pixels().zip(actual.pixels()) {
        let mut differs = false;
        for c in 0..3 {
            let d = e[c].abs_diff(a[c]);
            max_abs_rgb[c] = max_abs_rgb[c].max(d);
            sum_rgb[c] += u64::from(d);
            histogram[c][bucket(d)] += 1;
            differs |= d != 0;
        }
        differing_pixels += u64::from(differs);
    }
    let n = f64::from(w) * f64::from(h);
    let mean_abs_rgb = sum_rgb.map(|s| if n > 0.0 { s as f64 / n } else { 0.0 });

    let flip_ref = nv_flip::FlipImageRgb8::with_data(w, h, expected.as_raw());
    let flip_test = nv_flip::FlipImageRgb8::with_data(w, h, actual.as_raw());
    let error_map = nv_flip::flip(flip_ref, flip_test, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    let pool = nv_flip::FlipPool::from_image(&error_map);
    let mut errors = error_map.to_vec();
    errors.sort_by(f32::total_cmp);
    let flip_p99 = percentile(&errors, 0.99);
    let flip_max = errors.last().copied().unwrap_or(0.0);
    let coloured = error_map.apply_color_lut(&nv_flip::magma_lut());
    let diff = RgbImage::from_raw(w, h, coloured.to_vec()).expect("FLIP map has the image's size");

    let metrics = Metrics {
        flip_mean: if errors.is_empty() { 0.0 } else { f64::from(pool.mean()) },
        flip_p99: f64::from(flip_p99),
        flip_max: f64::from(flip_max),
        max_abs: f64::from(*max_abs_rgb.iter().max().unwrap_or(&0)),
        mean_abs: mean_abs_rgb.iter().sum::<f64>() / 3.0,
        max_abs_rgb,
        mean_abs_rgb,
        differing_pixels,
        histogram,
    };
    (metrics, diff)
}

/// Nearest-rank percentile of sorted `values` (`p` in [0, 1]); 0 for none.
fn percentile(sorted: &[f32], p: f64) -> f32 {
    if sorted.is_empty() {
        return 0.0;
    }
    let rank = (p * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gradient(w: u32, h: u32) -> RgbImage {
        RgbImage::from_fn(w, h, |x, y| {
            image::Rgb([(x * 7) as u8, (y * 5) as u8, ((x + y) * 3) as u8])
        })
    }

    #[test]
    fn identical_images_measure_zero() {
        let a = gradient(33, 17);
        let (m, diff) = compare(&a, &a);
        assert_eq!(
            (m.flip_mean, m.flip_p99, m.flip_max, m.max_abs, m.mean_abs),
            (0.0, 0.0, 0.0, 0.0, 0.0)
        );
        assert_eq!(m.differing_pixels, 0);
        assert_eq!(m.histogram[0][0], 33 * 17);
        assert_eq!(diff.dimensions(), (33, 17));
        let tol = Tolerance {
            flip_mean: 0.0,
            flip_p99: 0.0,
            max_abs: Some(0.0),
            mean_abs: 0.0,
        };
        assert!(m.violations(&tol).is_empty());
    }

    #[test]
    fn one_changed_pixel_is_measured_per_channel() {
        let a = gradient(20, 10);
        let mut b = a.clone();
        b.get_pixel_mut(4, 3)[1] = b.get_pixel(4, 3)[1].wrapping_add(100);
        let (m, diff) = compare(&a, &b);
        assert_eq!(m.max_abs_rgb, [0, 100, 0]);
        assert_eq!(m.max_abs, 100.0);
        assert!((m.mean_abs_rgb[1] - 100.0 / 200.0).abs() < 1e-12);
        assert_eq!(m.differing_pixels, 1);
        assert_eq!(m.histogram[1][bucket(100)], 1);
        assert!(m.flip_mean > 0.0 && m.flip_max > 0.0);
        assert_ne!(diff.get_pixel(4, 3), diff.get_pixel(15, 8), "the diff map shows where");
        let abs = abs_diff_map(&a, &b);
        assert_eq!(abs.get_pixel(15, 8).0, [0, 0, 0]);
        assert_ne!(abs.get_pixel(4, 3).0, [0, 0, 0]);
        let tol = Tolerance {
            flip_mean: 1.0,
            flip_p99: 1.0,
            max_abs: Some(99.0),
            mean_abs: 1.0,
        };
        assert_eq!(m.violations(&tol), vec!["max_abs = 100 > 99".to_string()]);
    }

    #[test]
    fn buckets_cover_every_error() {
        assert_eq!(bucket(0), 0);
        assert_eq!(bucket(1), 1);
        assert_eq!(bucket(2), 2);
        assert_eq!(bucket(3), 2);
        assert_eq!(bucket(4), 3);
        assert_eq!(bucket(255), 8);
        assert_eq!(bucket_label(0), "0");
        assert_eq!(bucket_label(3), "4–7");
    }

    #[test]
    fn percentile_is_nearest_rank() {
        let v: Vec<f32> = (1..=100).map(|i| i as f32).collect();
        assert_eq!(percentile(&v, 0.99), 99.0);
        assert_eq!(percentile(&v, 1.0), 100.0);
        assert_eq!(percentile(&[], 0.99), 0.0);
    }
}
