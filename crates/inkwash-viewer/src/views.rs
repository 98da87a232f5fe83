//! Debug views: any intermediate buffer of the frame, shown in place of the painting.

use inkwash_gpu::PassBuffer;
use inkwash_math::registry::{self, Pass};

/// What the viewport shows.
#[derive(Clone, Copy, Debug, Default)]
pub enum View {
    /// The finished painting.
    #[default]
    Final,
    /// The geometry pass's colour (cel or ink shading, before any post pass).
    Geometry,
    /// View-space normals (`n·0.5 + 0.5`), paper white where nothing is drawn.
    Normals,
    /// View-space positions, normalised to the visible range.
    Position,
    /// The depth buffer, near dark and far light, normalised to the visible range.
    Depth,
    /// The control buffer: each directed material's pixels in a colour of their own, the
    /// rest white (the painting when no material is directed).
    Control,
    /// The paint textures' coordinates: `fract(u)`, `fract(v)` as red and green, paper white
    /// where nothing is drawn (the painting when the scene has no paint texture).
    Uv,
    /// A post pass's output (one view per post pass of the registry).
    Post(&'static Pass),
    /// The fused pass's output (fused variant).
    Fused,
}

impl PartialEq for View {
    fn eq(&self, other: &Self) -> bool {
        std::mem::discriminant(self) == std::mem::discriminant(other) && self.buffer() == other.buffer()
    }
}

impl Eq for View {}

impl std::hash::Hash for View {
    fn hash<H: std::hash::Hasher>(&self, h: &mut H) {
        std::mem::discriminant(self).hash(h);
        self.buffer().hash(h);
    }
}

impl View {
    /// Every view, in pipeline order: the painting, the geometry's buffers, each post pass
    /// of the registry, the fused kernel's output.
    pub fn all() -> Vec<View> {
        [
            View::Final,
            View::Geometry,
            View::Normals,
            View::Position,
            View::Depth,
            View::Control,
            View::Uv,
        ]
        .into_iter()
        .chain(registry::post_passes().map(View::Post))
        .chain([View::Fused])
        .collect()
    }

    /// The buffer's name in `GpuFrame::passes` (`None` for the final painting).
    pub fn buffer(self) -> Option<&'static str> {
        Some(match self {
            View::Final => return None,
            View::Geometry => "geometry",
            View::Normals => "geometry.normal",
            View::Position => "geometry.position",
            View::Depth => "geometry.depth",
            View::Control => "geometry.control",
            View::Uv => "geometry.uv",
            View::Post(p) => p.outputs[0].0,
            View::Fused => "fused",
        })
    }

    /// The menu label.
    pub fn label(self) -> String {
        match self {
            View::Final => "final painting".into(),
            View::Geometry => "geometry colour".into(),
            View::Normals => "normals".into(),
            View::Position => "position".into(),
            View::Depth => "depth".into(),
            View::Control => "directed materials".into(),
            View::Uv => "texture coordinates".into(),
            View::Post(p) => format!("after {}", p.name),
            View::Fused => "after fused pass".into(),
        }
    }

    /// True for the geometry pass's G-buffer views (which need a device that renders it).
    pub fn is_gbuffer(self) -> bool {
        matches!(self, View::Normals | View::Position | View::Depth | View::Uv)
    }

    /// Whether the view exists for the post-chain variant (`fused` has no images of the
    /// kernel's own passes; the passes outside it run as steps in both).
    pub fn exists_for(self, fused: bool) -> bool {
        match self {
            View::Post(p) => !fused || !p.fused,
            View::Fused => fused,
            _ => true,
        }
    }
}

/// A buffer as an 8-bit image to display.
///
/// Colour buffers are clamped and rounded as `--dump-passes` writes them; normals are
/// `n·0.5 + 0.5`; positions and depth are normalised over the covered pixels (uncovered
/// pixels are white, the blank paper).
pub fn to_display(view: View, buf: &PassBuffer) -> image::RgbaImage {
    match view {
        View::Normals => map(buf, |t| {
            if t[3] > 0.0 {
                let n = inkwash_math::common::normalize_or([t[0], t[1], t[2]], [0.0, 0.0, 0.0]);
                Some(n.map(|v| v * 0.5 + 0.5))
            } else {
                None
            }
        }),
        View::Position => {
            let covered = |t: &[f32; 4]| t[3] < 1.0;
            let (lo, hi) = range(buf, covered, |t| [t[0], t[1], t[2]]);
            map(buf, |t| {
                covered(&t).then(|| std::array::from_fn(|i| norm(t[i], lo[i], hi[i])))
            })
        }
        View::Depth => {
            let covered = |t: &[f32; 4]| t[0] < 1.0;
            let (lo, hi) = range(buf, covered, |t| [t[0]; 3]);
            map(buf, |t| covered(&t).then(|| [0.1 + 0.8 * norm(t[0], lo[0], hi[0]); 3]))
        }
        // Slot s > 0 (read back as the number itself): a hue of its own, golden-angle apart.
        View::Control => map(buf, |t| {
            (t[0] >= 1.0).then(|| {
                let h = (t[0] * 0.618_034).fract() * 6.0;
                let x = 1.0 - (h % 2.0 - 1.0).abs();
                let [r, g, b] = match h as u32 {
                    0 => [1.0, x, 0.0],
                    1 => [x, 1.0, 0.0],
                    2 => [0.0, 1.0, x],
                    3 => [0.0, x, 1.0],
                    4 => [x, 0.0, 1.0],
                    _ => [1.0, 0.0, x],
                };
                [0.2 + 0.6 * r, 0.2 + 0.6 * g, 0.2 + 0.6 * b]
            })
        }),
        View::Uv => map(buf, |t| {
            (t[3] > 0.0).then(|| {
                let fract = |v: f32| if v.is_finite() { v - v.floor() } else { 0.0 };
                [fract(t[0]), fract(t[1]), 0.0]
            })
        }),
        _ => buf.to_rgba8(),
    }
}

fn norm(v: f32, lo: f32, hi: f32) -> f32 {
    if hi > lo {
        ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.5
    }
}

fn range(
    buf: &PassBuffer,
    covered: impl Fn(&[f32; 4]) -> bool,
    f: impl Fn(&[f32; 4]) -> [f32; 3],
) -> ([f32; 3], [f32; 3]) {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for t in buf.data.iter().filter(|t| covered(t)) {
        let v = f(t);
        for i in 0..3 {
            if v[i].is_finite() {
                lo[i] = lo[i].min(v[i]);
                hi[i] = hi[i].max(v[i]);
            }
        }
    }
    (lo, hi)
}

fn map(buf: &PassBuffer, f: impl Fn([f32; 4]) -> Option<[f32; 3]>) -> image::RgbaImage {
    let mut out = image::RgbaImage::new(buf.width, buf.height);
    for (px, t) in out.pixels_mut().zip(&buf.data) {
        let c = f(*t).unwrap_or([1.0; 3]).map(inkwash_math::reference::to_unorm8);
        *px = image::Rgba([c[0], c[1], c[2], 255]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn buf(data: Vec<[f32; 4]>) -> PassBuffer {
        PassBuffer {
            width: data.len() as u32,
            height: 1,
            data,
        }
    }

    #[test]
    fn gbuffer_views_are_readable() {
        let n = buf(vec![[0.0, 0.0, 1.0, 1.0], [0.0, 0.0, 0.0, 0.0]]);
        let img = to_display(View::Normals, &n);
        assert_eq!(img.get_pixel(0, 0).0, [128, 128, 255, 255]);
        assert_eq!(img.get_pixel(1, 0).0, [255, 255, 255, 255], "uncovered is paper");
        let d = buf(vec![[0.2, 0.0, 0.0, 0.0], [0.6, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]]);
        let img = to_display(View::Depth, &d);
        assert!(img.get_pixel(0, 0).0[0] < img.get_pixel(1, 0).0[0], "near is darker");
        assert_eq!(img.get_pixel(2, 0).0, [255; 4]);
        let p = buf(vec![
            [-1.0, 0.0, -5.0, 0.3],
            [1.0, 2.0, -4.0, 0.4],
            [9.0, 9.0, 9.0, 1.0],
        ]);
        let img = to_display(View::Position, &p);
        assert_eq!(img.get_pixel(0, 0).0, [0, 0, 0, 255]);
        assert_eq!(img.get_pixel(1, 0).0, [255, 255, 255, 255]);
        let uv = buf(vec![[0.25, 1.5, 0.0, 1.0], [0.25, 0.5, 0.0, 0.0]]);
        let img = to_display(View::Uv, &uv);
        assert_eq!(img.get_pixel(0, 0).0, [64, 128, 0, 255], "fract(u), fract(v)");
        assert_eq!(img.get_pixel(1, 0).0, [255; 4], "uncovered is paper");
        let c = buf(vec![[0.5, 2.0, -1.0, 1.0]]);
        assert_eq!(
            to_display(View::Post(&registry::EDGE), &c).get_pixel(0, 0).0,
            [128, 255, 0, 255]
        );
    }

    #[test]
    fn views_name_every_collected_buffer() {
        let names: Vec<_> = View::all().iter().filter_map(|v| v.buffer()).collect();
        // Every image a registered pass writes (the object positions are raw coordinates,
        // dumped as EXR but not viewed; the split depth is the depth view's depth in two half
        // floats, GL's copy of it), the positions and the fused chain's output.
        let collected = inkwash_math::registry::PASSES
            .iter()
            .flat_map(|p| p.outputs.iter().map(|o| o.0))
            .filter(|n| *n != "geometry.object" && *n != "geometry.depth_split")
            .chain(["geometry.position", "fused"]);
        for n in collected {
            assert!(names.contains(&n), "no debug view shows {n}");
        }
        assert!(View::Fused.exists_for(true) && !View::Fused.exists_for(false));
        assert!(View::Post(&registry::EDGE).exists_for(false) && !View::Post(&registry::EDGE).exists_for(true));
    }
}
