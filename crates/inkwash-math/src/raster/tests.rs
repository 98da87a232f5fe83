use super::*;
use glam::{DVec3, Vec3};

/// SplitMix64.
struct Rng(u64);
impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        crate::texture::mix64(self.0)
    }
    /// Uniform in [0, 1).
    fn f(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.f()
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next_u64() % n
    }
}

#[derive(Default, Clone)]
struct Mesh {
    p: Vec<[f32; 3]>,
    n: Vec<[f32; 3]>,
    c: Vec<[f32; 4]>,
    i: Vec<u32>,
}

impl Mesh {
    fn tris(&self) -> Triangles<'_> {
        Triangles {
            positions: &self.p,
            normals: &self.n,
            colors: &self.c,
            indices: &self.i,
            ..Triangles::default()
        }
    }
    fn vertex(&mut self, p: [f32; 3], n: [f32; 3], c: [f32; 4]) -> u32 {
        self.p.push(p);
        self.n.push(n);
        self.c.push(c);
        (self.p.len() - 1) as u32
    }
    /// A flat-coloured triangle with its own three vertices.
    fn tri(&mut self, a: [f32; 3], b: [f32; 3], c: [f32; 3], color: [f32; 4]) {
        for p in [a, b, c] {
            let k = self.vertex(p, [0.0, 0.0, 1.0], color);
            self.i.push(k);
        }
    }
    /// One triangle of this mesh as its own mesh (shares the vertex arrays).
    fn only(&self, t: usize) -> Mesh {
        Mesh {
            p: self.p.clone(),
            n: self.n.clone(),
            c: self.c.clone(),
            i: self.i[3 * t..3 * t + 3].to_vec(),
        }
    }
}

/// Identity camera: clip = position, so positions are NDC directly.
fn ndc_params(width: u32, height: u32, cull: bool) -> RasterParams {
    RasterParams {
        view: DMat4::IDENTITY,
        proj: DMat4::IDENTITY,
        width,
        height,
        cull_back_faces: cull,
    }
}

/// NDC position of screen point `(sx, sy)` at NDC depth `z`.
fn from_screen(sx: f64, sy: f64, z: f64, w: u32, h: u32) -> [f32; 3] {
    [
        (sx / f64::from(w) * 2.0 - 1.0) as f32,
        (1.0 - sy / f64::from(h) * 2.0) as f32,
        z as f32,
    ]
}

fn assert_all_finite<F: Float>(g: &GBuffer<F>) {
    for k in 0..g.depth.data.len() {
        assert!(finite(g.depth.data[k]));
        assert!(g.normal.data[k]
            .iter()
            .chain(&g.position.data[k])
            .chain(&g.color.data[k])
            .all(|&v| finite(v)));
        if !g.covered.data[k] {
            assert_eq!(g.depth.data[k], F::ONE);
            assert!(g.normal.data[k]
                .iter()
                .chain(&g.position.data[k])
                .chain(&g.color.data[k])
                .all(|&v| v == F::ZERO));
        } else {
            assert!(g.depth.data[k] >= F::ZERO && g.depth.data[k] < F::ONE);
        }
    }
}

/// Rasterises each triangle on its own and counts, per pixel, how many covered it.
fn coverage_counts<F: Float>(m: &Mesh, params: &RasterParams) -> Vec<u32> {
    let mut counts = vec![0u32; params.width as usize * params.height as usize];
    for t in 0..m.i.len() / 3 {
        let one = m.only(t);
        let g = rasterize::<F>(one.tris(), params);
        assert_all_finite(&g);
        for (c, &cov) in counts.iter_mut().zip(&g.covered.data) {
            *c += u32::from(cov);
        }
    }
    counts
}

#[test]
fn right_triangle_covers_expected_pixels() {
    let (w, h) = (8, 8);
    let mut m = Mesh::default();
    let red = [1.0, 0.0, 0.0, 1.0];
    // Screen (0,0), (8,0), (0,8): covered iff the centre is strictly left of the
    // hypotenuse (a bottom-right edge; centres on it are excluded): x + y <= 6.
    m.tri(
        from_screen(0.0, 0.0, 0.5, w, h),
        from_screen(8.0, 0.0, 0.5, w, h),
        from_screen(0.0, 8.0, 0.5, w, h),
        red,
    );
    for cull in [false, true] {
        let g = rasterize::<f64>(m.tris(), &ndc_params(w, h, cull));
        assert_all_finite(&g);
        for y in 0..h {
            for x in 0..w {
                // Clockwise in NDC: a back face.
                let expect = !cull && x + y <= 6;
                assert_eq!(g.covered.get(x, y), expect, "pixel ({x},{y}) cull={cull}");
                if expect {
                    assert_eq!(g.depth.get(x, y), 0.5);
                    assert_eq!(g.color.get(x, y), [1.0, 0.0, 0.0, 1.0]);
                    assert_eq!(g.normal.get(x, y), [0.0, 0.0, 1.0]);
                }
            }
        }
    }
    // The complementary triangle, CCW in NDC (front): x + y >= 7, both with and without culling.
    let mut m2 = Mesh::default();
    m2.tri(
        from_screen(8.0, 0.0, 0.5, w, h),
        from_screen(0.0, 8.0, 0.5, w, h),
        from_screen(8.0, 8.0, 0.5, w, h),
        red,
    );
    for cull in [false, true] {
        let g = rasterize::<f32>(m2.tris(), &ndc_params(w, h, cull));
        let n = g.covered.data.iter().filter(|&&c| c).count();
        assert_eq!(n, 36);
        for y in 0..h {
            for x in 0..w {
                assert_eq!(g.covered.get(x, y), x + y >= 7, "pixel ({x},{y})");
            }
        }
    }
}

#[test]
fn pixel_centres_on_edges_follow_top_left_rule() {
    // A triangle whose edges pass exactly through pixel centres: top edge y = 2.5
    // (included), left edge x = 1.5 (included), hypotenuse (excluded).
    let (w, h) = (8, 8);
    let mut m = Mesh::default();
    let c = [0.0, 1.0, 0.0, 1.0];
    m.tri(
        from_screen(1.5, 2.5, 0.5, w, h),
        from_screen(5.5, 2.5, 0.5, w, h),
        from_screen(1.5, 6.5, 0.5, w, h),
        c,
    );
    let g = rasterize::<f64>(m.tris(), &ndc_params(w, h, false));
    for y in 0..h {
        for x in 0..w {
            let expect = x >= 1 && y >= 2 && (x - 1) + (y - 2) < 4;
            assert_eq!(g.covered.get(x, y), expect, "pixel ({x},{y})");
        }
    }
    // The mirrored triangle: its edges are right / bottom, so only strictly interior
    // centres are covered.
    let mut m2 = Mesh::default();
    m2.tri(
        from_screen(5.5, 6.5, 0.5, w, h),
        from_screen(1.5, 6.5, 0.5, w, h),
        from_screen(5.5, 2.5, 0.5, w, h),
        c,
    );
    let g = rasterize::<f64>(m2.tris(), &ndc_params(w, h, false));
    for y in 0..h {
        for x in 0..w {
            // The hypotenuse is a left edge of this one: centres on it are covered.
            let expect = x <= 4 && y <= 5 && (5 - x) + (6 - y) <= 4;
            assert_eq!(g.covered.get(x, y), expect, "pixel ({x},{y})");
        }
    }
}

fn full_screen_quad(z: f32, ccw: bool) -> Mesh {
    let mut m = Mesh::default();
    let a = m.vertex([-1.0, -1.0, z], [0.0, 0.0, 1.0], [0.2, 0.4, 0.6, 1.0]);
    let b = m.vertex([1.0, -1.0, z], [0.0, 0.0, 1.0], [0.2, 0.4, 0.6, 1.0]);
    let c = m.vertex([1.0, 1.0, z], [0.0, 0.0, 1.0], [0.2, 0.4, 0.6, 1.0]);
    let d = m.vertex([-1.0, 1.0, z], [0.0, 0.0, 1.0], [0.2, 0.4, 0.6, 1.0]);
    if ccw {
        m.i.extend([a, b, c, a, c, d]);
    } else {
        m.i.extend([a, c, b, a, d, c]);
    }
    m
}

#[test]
fn full_screen_quad_covers_every_pixel_exactly_once() {
    for (w, h) in [(8, 8), (1, 1), (1, 7), (7, 1), (33, 17), (64, 48)] {
        for ccw in [true, false] {
            let m = full_screen_quad(0.25, ccw);
            let params = ndc_params(w, h, false);
            assert!(
                coverage_counts::<f64>(&m, &params).iter().all(|&c| c == 1),
                "{w}x{h} f64"
            );
            assert!(
                coverage_counts::<f32>(&m, &params).iter().all(|&c| c == 1),
                "{w}x{h} f32"
            );
            let g = rasterize::<f32>(m.tris(), &params);
            assert!(g.covered.data.iter().all(|&c| c));
            assert!(g.depth.data.iter().all(|&d| d == 0.25));
            assert!(g.color.data.iter().all(|&c| c == [0.2, 0.4, 0.6, 1.0]));
        }
    }
}

/// A jittered grid of triangles extending past the screen on every side, all of them
/// with the same (positive, y-down) orientation, so it is a proper triangulation.
fn covering_grid(rng: &mut Rng, w: u32, h: u32, lattice: bool) -> Mesh {
    loop {
        let m = covering_grid_try(rng, w, h, lattice);
        let s = |k: u32| {
            let p = m.p[k as usize];
            (
                (f64::from(p[0]) + 1.0) * 0.5 * f64::from(w),
                (1.0 - f64::from(p[1])) * 0.5 * f64::from(h),
            )
        };
        // No slivers either: an altitude under 0.1 px makes the orientation ambiguous
        // at f32 precision (a genuinely degenerate mesh, which may double-cover).
        let ok = m.i.chunks(3).all(|t| {
            let (a, b, c) = (s(t[0]), s(t[1]), s(t[2]));
            let area2 = (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
            let len = |p: (f64, f64), q: (f64, f64)| ((p.0 - q.0).powi(2) + (p.1 - q.1).powi(2)).sqrt();
            let longest = len(a, b).max(len(b, c)).max(len(c, a));
            area2 > 0.1 * longest
        });
        if ok {
            return m;
        }
    }
}

fn covering_grid_try(rng: &mut Rng, w: u32, h: u32, lattice: bool) -> Mesh {
    let mut m = Mesh::default();
    let (nx, ny) = (2 + rng.below(8) as usize, 2 + rng.below(8) as usize);
    let (x0, x1) = (-0.3 * f64::from(w), 1.3 * f64::from(w));
    let (y0, y1) = (-0.3 * f64::from(h), 1.3 * f64::from(h));
    let mut ids = vec![0u32; (nx + 1) * (ny + 1)];
    for j in 0..=ny {
        for i in 0..=nx {
            let mut sx = x0 + (x1 - x0) * i as f64 / nx as f64;
            let mut sy = y0 + (y1 - y0) * j as f64 / ny as f64;
            if i > 0 && i < nx && j > 0 && j < ny {
                let cw = (x1 - x0) / nx as f64;
                let ch = (y1 - y0) / ny as f64;
                sx += rng.range(-0.4, 0.4) * cw;
                sy += rng.range(-0.4, 0.4) * ch;
                if lattice {
                    // Snap to pixel centres or corners: ties everywhere.
                    let half = if rng.below(2) == 0 { 0.5 } else { 0.0 };
                    sx = sx.floor() + half;
                    sy = sy.floor() + half;
                }
            }
            let p = from_screen(sx, sy, rng.range(0.1, 0.9), w, h);
            ids[j * (nx + 1) + i] = m.vertex(p, [0.0, 0.0, 1.0], [1.0, 1.0, 1.0, 1.0]);
        }
    }
    for j in 0..ny {
        for i in 0..nx {
            let a = ids[j * (nx + 1) + i];
            let b = ids[j * (nx + 1) + i + 1];
            let c = ids[(j + 1) * (nx + 1) + i];
            let d = ids[(j + 1) * (nx + 1) + i + 1];
            if rng.below(2) == 0 {
                m.i.extend([a, b, d, a, d, c]);
            } else {
                m.i.extend([a, b, c, b, d, c]);
            }
        }
    }
    m
}

/// A fan around `centre` whose rim runs along a rectangle well outside the screen.
fn covering_fan(rng: &mut Rng, w: u32, h: u32, centre: [f64; 2]) -> Mesh {
    let (wf, hf) = (f64::from(w), f64::from(h));
    let (x0, x1, y0, y1) = (-0.5 * wf - 3.0, 1.5 * wf + 3.0, -0.5 * hf - 3.0, 1.5 * hf + 3.0);
    // Rim points in order around the rectangle (top, right, bottom, left), including
    // the corners and points that make axis-aligned and diagonal spokes through the centre.
    let mut rim: Vec<[f64; 2]> = Vec::new();
    let side = |rng: &mut Rng, a: [f64; 2], b: [f64; 2], special: Vec<[f64; 2]>, out: &mut Vec<[f64; 2]>| {
        let mut pts: Vec<(f64, [f64; 2])> = Vec::new();
        for _ in 0..rng.below(4) {
            let t = rng.f();
            pts.push((t, [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t]));
        }
        for s in special {
            let t = if (b[0] - a[0]).abs() > 0.0 {
                (s[0] - a[0]) / (b[0] - a[0])
            } else {
                (s[1] - a[1]) / (b[1] - a[1])
            };
            if t > 0.0 && t < 1.0 && rng.below(2) == 0 {
                pts.push((t, s));
            }
        }
        pts.sort_by(|p, q| p.0.partial_cmp(&q.0).unwrap());
        out.push(a);
        out.extend(pts.into_iter().map(|p| p.1));
    };
    let [cx, cy] = centre;
    side(
        rng,
        [x0, y0],
        [x1, y0],
        vec![[cx, y0], [cx - (cy - y0), y0], [cx + (cy - y0), y0]],
        &mut rim,
    );
    side(
        rng,
        [x1, y0],
        [x1, y1],
        vec![[x1, cy], [x1, cy - (x1 - cx)], [x1, cy + (x1 - cx)]],
        &mut rim,
    );
    side(
        rng,
        [x1, y1],
        [x0, y1],
        vec![[cx, y1], [cx + (y1 - cy), y1], [cx - (y1 - cy), y1]],
        &mut rim,
    );
    side(
        rng,
        [x0, y1],
        [x0, y0],
        vec![[x0, cy], [x0, cy + (cx - x0)], [x0, cy - (cx - x0)]],
        &mut rim,
    );
    let mut m = Mesh::default();
    let c = m.vertex(from_screen(cx, cy, 0.5, w, h), [0.0, 0.0, 1.0], [1.0; 4]);
    let rim_ids: Vec<u32> = rim
        .iter()
        .map(|p| m.vertex(from_screen(p[0], p[1], 0.5, w, h), [0.0, 0.0, 1.0], [1.0; 4]))
        .collect();
    for k in 0..rim_ids.len() {
        // The rim runs clockwise on screen; (c, next, this) is counter-clockwise: front.
        m.i.extend([c, rim_ids[(k + 1) % rim_ids.len()], rim_ids[k]]);
    }
    m
}

#[test]
fn shared_edges_random_grids_cover_each_pixel_exactly_once() {
    let mut rng = Rng(7);
    for trial in 0..40 {
        let (w, h) = (8 + rng.below(40) as u32, 8 + rng.below(40) as u32);
        let m = covering_grid(&mut rng, w, h, trial % 2 == 1);
        let params = ndc_params(w, h, false);
        let c64 = coverage_counts::<f64>(&m, &params);
        assert!(
            c64.iter().all(|&c| c == 1),
            "trial {trial} f64: {:?}",
            c64.iter().filter(|&&c| c != 1).count()
        );
        let c32 = coverage_counts::<f32>(&m, &params);
        assert!(
            c32.iter().all(|&c| c == 1),
            "trial {trial} f32: {:?}",
            c32.iter().filter(|&&c| c != 1).count()
        );
        // The whole mesh, through the depth test: everything covered.
        let g = rasterize::<f64>(m.tris(), &params);
        assert!(g.covered.data.iter().all(|&c| c));
    }
}

#[test]
fn shared_edges_random_fans_cover_each_pixel_exactly_once() {
    let mut rng = Rng(11);
    for trial in 0..60 {
        let (w, h) = (4 + rng.below(30) as u32, 4 + rng.below(30) as u32);
        let centre = match trial % 3 {
            // Exactly on a pixel centre: every spoke's edge function is 0 there.
            0 => [
                rng.below(u64::from(w)) as f64 + 0.5,
                rng.below(u64::from(h)) as f64 + 0.5,
            ],
            // On a pixel corner.
            1 => [rng.below(u64::from(w)) as f64, rng.below(u64::from(h)) as f64],
            _ => [rng.range(0.0, f64::from(w)), rng.range(0.0, f64::from(h))],
        };
        let m = covering_fan(&mut rng, w, h, centre);
        let params = ndc_params(w, h, trial % 2 == 0);
        for (name, counts) in [
            ("f64", coverage_counts::<f64>(&m, &params)),
            ("f32", coverage_counts::<f32>(&m, &params)),
        ] {
            let bad: Vec<usize> = (0..counts.len()).filter(|&k| counts[k] != 1).collect();
            assert!(
                bad.is_empty(),
                "trial {trial} {name} {w}x{h} centre {centre:?}: {bad:?}"
            );
        }
    }
}

#[test]
fn back_face_culling_on_and_off() {
    let (w, h) = (16, 16);
    let mut ccw = Mesh::default();
    // CCW in NDC (y up): front.
    ccw.tri([-0.8, -0.8, 0.5], [0.8, -0.8, 0.5], [0.0, 0.8, 0.5], [1.0; 4]);
    let mut cw = Mesh::default();
    cw.tri([-0.8, -0.8, 0.5], [0.0, 0.8, 0.5], [0.8, -0.8, 0.5], [1.0; 4]);
    let count = |m: &Mesh, cull: bool| {
        rasterize::<f64>(m.tris(), &ndc_params(w, h, cull))
            .covered
            .data
            .iter()
            .filter(|&&c| c)
            .count()
    };
    let n = count(&ccw, false);
    assert!(n > 50);
    assert_eq!(count(&ccw, true), n);
    assert_eq!(count(&cw, false), n);
    assert_eq!(count(&cw, true), 0);
    // Through a real camera: a quad facing the camera is front, seen from behind it is back.
    let mut quad = Mesh::default();
    let ids: Vec<u32> = [[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]]
        .iter()
        .map(|&p| quad.vertex(p, [0.0, 0.0, 1.0], [1.0; 4]))
        .collect();
    quad.i.extend([ids[0], ids[1], ids[2], ids[0], ids[2], ids[3]]);
    let proj = DMat4::perspective_rh(1.0, 1.0, 0.1, 100.0);
    for (eye, visible) in [(DVec3::new(0.0, 0.0, 3.0), true), (DVec3::new(0.0, 0.0, -3.0), false)] {
        let view = DMat4::look_at_rh(eye, DVec3::ZERO, DVec3::Y);
        let p = RasterParams {
            view,
            proj,
            width: w,
            height: h,
            cull_back_faces: true,
        };
        let n = rasterize::<f32>(quad.tris(), &p)
            .covered
            .data
            .iter()
            .filter(|&&c| c)
            .count();
        assert_eq!(n > 0, visible, "eye {eye}");
        let p = RasterParams {
            cull_back_faces: false,
            ..p
        };
        assert!(rasterize::<f32>(quad.tris(), &p).covered.data.iter().any(|&c| c));
    }
}

#[test]
fn depth_test_nearer_wins_regardless_of_order() {
    let (w, h) = (16, 16);
    let near = (
        [-0.9, -0.9, 0.3],
        [0.9, -0.9, 0.3],
        [0.0, 0.9, 0.3],
        [1.0, 0.0, 0.0, 1.0],
    );
    let far = (
        [-0.9, 0.9, 0.6],
        [0.0, -0.9, 0.6],
        [0.9, 0.9, 0.6],
        [0.0, 1.0, 0.0, 1.0],
    );
    let mut results = Vec::new();
    for order in [[near, far], [far, near]] {
        let mut m = Mesh::default();
        for (a, b, c, col) in order {
            m.tri(a, b, c, col);
        }
        let g = rasterize::<f64>(m.tris(), &ndc_params(w, h, false));
        let mut overlap = 0;
        for k in 0..g.depth.data.len() {
            if g.covered.data[k] {
                let d = g.depth.data[k];
                if d == f64::from(0.3f32) {
                    assert_eq!(g.color.data[k], [1.0, 0.0, 0.0, 1.0]);
                } else {
                    assert_eq!(d, f64::from(0.6f32));
                    assert_eq!(g.color.data[k], [0.0, 1.0, 0.0, 1.0]);
                }
            }
        }
        // Pixels covered by both must show the near one.
        let alone = |tri: ([f32; 3], [f32; 3], [f32; 3], [f32; 4])| {
            let mut m = Mesh::default();
            m.tri(tri.0, tri.1, tri.2, tri.3);
            rasterize::<f64>(m.tris(), &ndc_params(w, h, false)).covered
        };
        let (cn, cf) = (alone(near), alone(far));
        for k in 0..g.depth.data.len() {
            if cn.data[k] && cf.data[k] {
                overlap += 1;
                assert_eq!(g.depth.data[k], f64::from(0.3f32));
            }
        }
        assert!(overlap > 10);
        results.push(g);
    }
    assert_eq!(results[0], results[1]);
}

#[test]
fn depth_ties_keep_first_triangle_in_index_order() {
    let (w, h) = (40, 40);
    let mut m = Mesh::default();
    for k in 0..200 {
        let col = [k as f32 / 200.0, 0.0, 0.0, 1.0];
        m.tri([-1.0, -1.0, 0.5], [1.0, -1.0, 0.5], [0.0, 1.0, 0.5], col);
    }
    let g = rasterize::<f32>(m.tris(), &ndc_params(w, h, true));
    assert!(g.covered.data.iter().filter(|&&c| c).count() > 500);
    for k in 0..g.depth.data.len() {
        if g.covered.data[k] {
            assert_eq!(g.color.data[k][0], 0.0);
        }
    }
}

#[test]
fn far_plane_rejects_fragments_beyond_depth_one() {
    let (w, h) = (16, 16);
    let mut m = Mesh::default();
    // Depth runs from 0.5 (left) to 1.5 (right): the right half is beyond the far plane.
    let a = m.vertex([-1.0, -1.0, 0.5], [0.0, 0.0, 1.0], [1.0; 4]);
    let b = m.vertex([1.0, -1.0, 1.5], [0.0, 0.0, 1.0], [1.0; 4]);
    let c = m.vertex([1.0, 1.0, 1.5], [0.0, 0.0, 1.0], [1.0; 4]);
    let d = m.vertex([-1.0, 1.0, 0.5], [0.0, 0.0, 1.0], [1.0; 4]);
    m.i.extend([a, b, c, a, c, d]);
    let g = rasterize::<f64>(m.tris(), &ndc_params(w, h, true));
    assert_all_finite(&g);
    for y in 0..h {
        for x in 0..w {
            let z = 0.5 + (f64::from(x) + 0.5) / 16.0;
            assert_eq!(g.covered.get(x, y), z < 1.0, "({x},{y})");
            if z < 1.0 {
                assert!((g.depth.get(x, y) - z).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn perspective_correct_interpolation_matches_ray_plane_intersection() {
    let (w, h) = (33u32, 33u32);
    let fov = 60f64.to_radians();
    let proj = DMat4::perspective_rh(fov, 1.0, 0.5, 20.0);
    let params = RasterParams {
        view: DMat4::IDENTITY,
        proj,
        width: w,
        height: h,
        cull_back_faces: true,
    };
    // The plane z = −3 − x, tilted in depth; red = (1 − x)/2, linear in world space.
    let mut m = Mesh::default();
    let ids: Vec<u32> = [
        [-1.0f32, -1.0, -2.0],
        [1.0, -1.0, -4.0],
        [1.0, 1.0, -4.0],
        [-1.0, 1.0, -2.0],
    ]
    .iter()
    .map(|&p| m.vertex(p, [p[0], p[1], 1.0], [(1.0 - p[0]) / 2.0, 0.0, 0.0, 1.0]))
    .collect();
    m.i.extend([ids[0], ids[1], ids[2], ids[0], ids[2], ids[3]]);
    let tan = (fov / 2.0).tan();
    let check = |g_pos: [f64; 3], g_col: [f64; 4], g_nrm: [f64; 3], g_depth: f64, x: u32, y: u32, tol: f64| {
        let nx = (f64::from(x) + 0.5) / f64::from(w) * 2.0 - 1.0;
        let ny = 1.0 - (f64::from(y) + 0.5) / f64::from(h) * 2.0;
        let d = DVec3::new(nx * tan, ny * tan, -1.0);
        let t = 3.0 / (1.0 - d.x);
        let hit = d * t;
        let clip = proj * hit.extend(1.0);
        assert!(
            (g_pos[0] - hit.x).abs() < tol && (g_pos[1] - hit.y).abs() < tol && (g_pos[2] - hit.z).abs() < tol,
            "pos {g_pos:?} vs {hit}"
        );
        assert!((g_col[0] - (1.0 - hit.x) / 2.0).abs() < tol, "colour at ({x},{y})");
        assert!((g_nrm[0] - hit.x).abs() < tol && (g_nrm[1] - hit.y).abs() < tol && (g_nrm[2] - 1.0).abs() < tol);
        assert!((g_depth - clip.z / clip.w).abs() < tol, "depth");
        hit
    };
    let g = rasterize::<f64>(m.tris(), &params);
    let g32 = rasterize::<f32>(m.tris(), &params);
    assert_all_finite(&g);
    let mut n = 0;
    for y in 0..h {
        for x in 0..w {
            if g.covered.get(x, y) {
                n += 1;
                check(
                    g.position.get(x, y),
                    g.color.get(x, y),
                    g.normal.get(x, y),
                    g.depth.get(x, y),
                    x,
                    y,
                    1e-9,
                );
            }
            if g32.covered.get(x, y) {
                let f = |v: &[f32]| v.iter().map(|&a| f64::from(a)).collect::<Vec<_>>();
                let (p, c, nn) = (
                    f(&g32.position.get(x, y)),
                    f(&g32.color.get(x, y)),
                    f(&g32.normal.get(x, y)),
                );
                check(
                    [p[0], p[1], p[2]],
                    [c[0], c[1], c[2], c[3]],
                    [nn[0], nn[1], nn[2]],
                    f64::from(g32.depth.get(x, y)),
                    x,
                    y,
                    1e-4,
                );
            }
        }
    }
    assert!(n > 200);
    // The centre pixel sees x = 0, colour 0.5; interpolating linearly in screen space
    // would give 1/3 there (the quad spans NDC x from −√3/2 to √3/4 on that row).
    assert!(g.covered.get(16, 16));
    assert!((g.color.get(16, 16)[0] - 0.5).abs() < 1e-12);
    let (xl, xr) = (-1.0 / (2.0 * tan), 1.0 / (4.0 * tan));
    let linear = 1.0 - (0.0 - xl) / (xr - xl);
    assert!((linear - 1.0 / 3.0).abs() < 1e-12 && (g.color.get(16, 16)[0] - linear).abs() > 0.1);
}

#[test]
fn near_plane_clipping_renders_the_visible_part() {
    let (w, h) = (32u32, 32u32);
    let near = 0.1;
    let proj = DMat4::perspective_rh(90f64.to_radians(), 1.0, near, 100.0);
    // A floor triangle at y = −1 that passes under and behind the camera.
    // Counter-clockwise seen from above (from the camera): a front face.
    let tri = [[2.0f32, -1.0, -3.0], [-2.0, -1.0, -3.0], [0.0, -1.0, 5.0]];
    let mut m = Mesh::default();
    for p in tri {
        let k = m.vertex(p, [0.0, 1.0, 0.0], [0.5, 0.5, 0.5, 1.0]);
        m.i.push(k);
    }
    // Barycentrics of the floor point (x, z) in the triangle's xz projection.
    let bary = |x: f64, z: f64| {
        let [a, b, c] = tri.map(|p| (f64::from(p[0]), f64::from(p[2])));
        let det = (b.0 - a.0) * (c.1 - a.1) - (c.0 - a.0) * (b.1 - a.1);
        let l1 = ((x - a.0) * (c.1 - a.1) - (c.0 - a.0) * (z - a.1)) / det;
        let l2 = ((b.0 - a.0) * (z - a.1) - (x - a.0) * (b.1 - a.1)) / det;
        [1.0 - l1 - l2, l1, l2]
    };
    for cull in [false, true] {
        let params = RasterParams {
            view: DMat4::IDENTITY,
            proj,
            width: w,
            height: h,
            cull_back_faces: cull,
        };
        let g64 = rasterize::<f64>(m.tris(), &params);
        let g32 = rasterize::<f32>(m.tris(), &params);
        assert_all_finite(&g64);
        assert_all_finite(&g32);
        let n64 = g64.covered.data.iter().filter(|&&c| c).count();
        assert!(n64 > 100, "{n64}");
        for y in 0..h {
            for x in 0..w {
                let nx = (f64::from(x) + 0.5) / 16.0 - 1.0;
                let ny = 1.0 - (f64::from(y) + 0.5) / 16.0;
                // Ray (nx, ny, −1) (tan 45° = 1) hits y = −1 at t = −1/ny when ny < 0.
                let hit = (ny < 0.0).then(|| DVec3::new(nx, ny, -1.0) * (-1.0 / ny));
                let inside = hit.map(|p| bary(p.x, p.z).iter().all(|&l| l > 1e-3) && -p.z > near + 1e-3);
                if g64.covered.get(x, y) {
                    let p = g64.position.get(x, y);
                    let hit = hit.unwrap();
                    assert!(
                        (p[1] + 1.0).abs() < 1e-9 && (DVec3::from(p) - hit).length() < 1e-9 * hit.length().max(1.0)
                    );
                    assert!(p[2] <= -near + 1e-9);
                    assert!(bary(p[0], p[2]).iter().all(|&l| l > -1e-9));
                    let n = g64.normal.get(x, y);
                    assert!((n[1] - 1.0).abs() < 1e-12 && n[0].abs() < 1e-12 && n[2].abs() < 1e-12);
                    assert!((g64.color.get(x, y)[0] - 0.5).abs() < 1e-12);
                }
                if inside == Some(true) {
                    assert!(g64.covered.get(x, y), "({x},{y}) should be covered");
                    assert!(g32.covered.get(x, y), "({x},{y}) should be covered (f32)");
                }
            }
        }
    }
    // The same triangle wound the other way is a back face.
    let mut back = m.clone();
    back.i.swap(0, 1);
    let params = RasterParams {
        view: DMat4::IDENTITY,
        proj,
        width: w,
        height: h,
        cull_back_faces: true,
    };
    assert!(!rasterize::<f64>(back.tris(), &params).covered.data.iter().any(|&c| c));
    let params = RasterParams {
        cull_back_faces: false,
        ..params
    };
    assert_eq!(
        rasterize::<f64>(back.tris(), &params).covered,
        rasterize::<f64>(m.tris(), &params).covered
    );
    // Entirely behind the camera: nothing.
    let mut behind = Mesh::default();
    behind.tri([-1.0, -1.0, 1.0], [1.0, -1.0, 1.0], [0.0, 1.0, 1.0], [1.0; 4]);
    let params = RasterParams {
        view: DMat4::IDENTITY,
        proj,
        width: w,
        height: h,
        cull_back_faces: false,
    };
    assert!(!rasterize::<f64>(behind.tris(), &params).covered.data.iter().any(|&c| c));
}

/// A bumpy UV sphere with smooth normals and per-vertex colours.
fn bumpy_sphere(rng: &mut Rng, rings: usize, segs: usize) -> Mesh {
    let mut m = Mesh::default();
    for r in 0..=rings {
        let th = std::f64::consts::PI * r as f64 / rings as f64;
        for s in 0..=segs {
            let ph = 2.0 * std::f64::consts::PI * s as f64 / segs as f64;
            let dir = Vec3::new(
                (th.sin() * ph.cos()) as f32,
                th.cos() as f32,
                (th.sin() * ph.sin()) as f32,
            );
            let rad = rng.range(0.95, 1.05) as f32;
            let col = [
                rng.f() as f32,
                rng.f() as f32,
                rng.f() as f32,
                if rng.below(2) == 0 { 1.0 } else { 0.0 },
            ];
            m.vertex((dir * rad).to_array(), dir.to_array(), col);
        }
    }
    for r in 0..rings {
        for s in 0..segs {
            let a = (r * (segs + 1) + s) as u32;
            let b = a + 1;
            let c = a + (segs + 1) as u32;
            let d = c + 1;
            // Outward-facing CCW.
            m.i.extend([a, b, d, a, d, c]);
        }
    }
    m
}

#[test]
fn f32_and_f64_agree_on_random_mesh() {
    let mut rng = Rng(3);
    let m = bumpy_sphere(&mut rng, 24, 48);
    for (trial, eye) in [
        DVec3::new(0.3, 0.5, 3.0),
        DVec3::new(-2.0, 1.0, 1.5),
        DVec3::new(0.0, -0.2, 1.6),
    ]
    .into_iter()
    .enumerate()
    {
        let (w, h) = (96, 64);
        let params = RasterParams {
            view: DMat4::look_at_rh(eye, DVec3::ZERO, DVec3::Y),
            proj: DMat4::perspective_rh(50f64.to_radians(), 1.5, 0.1, 100.0),
            width: w,
            height: h,
            cull_back_faces: trial != 1,
        };
        let a = rasterize::<f64>(m.tris(), &params);
        let b = rasterize::<f32>(m.tris(), &params);
        assert_all_finite(&a);
        assert_all_finite(&b);
        let covered = a.covered.data.iter().filter(|&&c| c).count();
        assert!(covered > 1000, "{covered}");
        let mismatch = (0..a.covered.data.len())
            .filter(|&k| a.covered.data[k] != b.covered.data[k])
            .count();
        assert!(mismatch <= 5 + covered / 200, "trial {trial}: {mismatch} of {covered}");
        let mut far_off = 0;
        for k in 0..a.covered.data.len() {
            if a.covered.data[k] && b.covered.data[k] {
                let dn = (0..3)
                    .map(|i| (a.normal.data[k][i] - f64::from(b.normal.data[k][i])).abs())
                    .fold(0.0, f64::max);
                let dz = (a.depth.data[k] - f64::from(b.depth.data[k])).abs();
                let dp = (0..3)
                    .map(|i| (a.position.data[k][i] - f64::from(b.position.data[k][i])).abs())
                    .fold(0.0, f64::max);
                if dn > 1e-3 || dz > 1e-5 || dp > 1e-3 {
                    far_off += 1;
                }
            }
        }
        assert!(far_off <= 2 + covered / 500, "trial {trial}: {far_off}");
    }
}

#[test]
fn deterministic_across_runs_with_many_overlapping_triangles() {
    let mut rng = Rng(5);
    let mut m = Mesh::default();
    for _ in 0..3000 {
        let (cx, cy, cz) = (rng.range(-1.2, 1.2), rng.range(-1.2, 1.2), rng.range(0.0, 1.0));
        let s = rng.range(0.01, 0.5);
        let mut p = || {
            [
                (cx + rng.range(-s, s)) as f32,
                (cy + rng.range(-s, s)) as f32,
                cz as f32,
            ]
        };
        let (a, b, c) = (p(), p(), p());
        m.tri(a, b, c, [rng.f() as f32, rng.f() as f32, rng.f() as f32, 1.0]);
    }
    let params = ndc_params(123, 77, false);
    let g1 = rasterize::<f32>(m.tris(), &params);
    let g2 = rasterize::<f32>(m.tris(), &params);
    assert_eq!(g1, g2);
    assert_all_finite(&g1);
    // Same as drawing the triangles one at a time in order (a sequential reference).
    let mut depth = vec![1.0f32; 123 * 77];
    let mut colour = vec![[0.0f32; 4]; 123 * 77];
    for t in 0..m.i.len() / 3 {
        let g = rasterize::<f32>(m.only(t).tris(), &params);
        for k in 0..depth.len() {
            if g.covered.data[k] && g.depth.data[k] < depth[k] {
                depth[k] = g.depth.data[k];
                colour[k] = g.color.data[k];
            }
        }
    }
    assert_eq!(g1.depth.data, depth);
    assert_eq!(g1.color.data, colour);
}

#[test]
fn robust_to_nan_inf_huge_coordinates_and_bad_indices() {
    let mut m = Mesh::default();
    let good = [[-0.5f32, -0.5, -2.0], [0.5, -0.5, -2.0], [0.0, 0.5, -2.0]];
    m.tri(good[0], good[1], good[2], [1.0; 4]);
    m.tri([f32::NAN, 0.0, -2.0], [0.5, -0.5, -2.0], [0.0, 0.5, -2.0], [1.0; 4]);
    m.tri(
        [f32::INFINITY, 0.0, -2.0],
        [0.5, -0.5, -2.0],
        [0.0, 0.5, -2.0],
        [1.0; 4],
    );
    m.tri(
        [f32::NEG_INFINITY, 0.0, -2.0],
        [0.5, f32::INFINITY, -2.0],
        [0.0, 0.5, f32::NAN],
        [1.0; 4],
    );
    m.tri([1e30, 1e30, -2.0], [-1e30, 1e30, -2.0], [0.0, -1e30, -2.0], [1.0; 4]);
    m.tri(
        [3e38, -3e38, -1e-30],
        [-3e38, 3e38, 3e38],
        [0.0, -1e-38, -1e38],
        [1.0; 4],
    );
    m.tri([0.0, 0.0, -1e-7], [1e-7, 0.0, -1e-7], [0.0, 1e-7, 1e-7], [1.0; 4]);
    // Degenerate (zero area) and a triangle with NaN normals and colours.
    m.tri([0.0, 0.0, -2.0], [0.1, 0.1, -2.0], [0.2, 0.2, -2.0], [1.0; 4]);
    let k = m.vertex([-0.5, 0.6, -3.0], [f32::NAN, f32::INFINITY, 0.0], [f32::NAN; 4]);
    let k2 = m.vertex([0.5, 0.6, -3.0], [1e38, 1e38, 1e38], [f32::INFINITY; 4]);
    let k3 = m.vertex([0.0, 0.9, -3.0], [-1e38, 0.0, 0.0], [0.0; 4]);
    m.i.extend([k, k2, k3]);
    // Out-of-range indices.
    m.i.extend([0, 1, 1_000_000, u32::MAX, 0, 1]);
    // A vertex with a normal but no colour entry.
    m.p.push([0.0, 0.0, -1.0]);
    m.n.push([0.0, 0.0, 1.0]);
    let missing = (m.p.len() - 1) as u32;
    m.i.extend([0, 1, missing]);
    // Trailing indices that do not make a triangle.
    m.i.extend([0, 1]);
    for cull in [false, true] {
        for (w, h) in [(40, 30), (1, 1), (1, 9), (9, 1)] {
            let params = RasterParams {
                view: DMat4::look_at_rh(DVec3::new(0.0, 0.0, 0.5), DVec3::new(0.0, 0.0, -1.0), DVec3::Y),
                proj: DMat4::perspective_rh(1.2, f64::from(w) / f64::from(h), 0.05, 50.0),
                width: w,
                height: h,
                cull_back_faces: cull,
            };
            let g64 = rasterize::<f64>(m.tris(), &params);
            let g32 = rasterize::<f32>(m.tris(), &params);
            assert_all_finite(&g64);
            assert_all_finite(&g32);
            if (w, h) == (40, 30) {
                // The good triangle is still drawn.
                assert!(g64.covered.get(20, 15) && g32.covered.get(20, 15));
            }
        }
    }
    // Non-finite matrices.
    let params = RasterParams {
        view: DMat4::from_cols_array(&[f64::NAN; 16]),
        proj: DMat4::IDENTITY,
        width: 8,
        height: 8,
        cull_back_faces: false,
    };
    assert!(!rasterize::<f32>(m.tris(), &params).covered.data.iter().any(|&c| c));
    let params = RasterParams {
        view: DMat4::ZERO,
        proj: DMat4::from_scale(DVec3::splat(1e300)),
        ..params
    };
    assert_all_finite(&rasterize::<f32>(m.tris(), &params));
    assert_all_finite(&rasterize::<f64>(m.tris(), &params));
}

#[test]
fn zero_size_images_and_empty_meshes() {
    let m = full_screen_quad(0.5, true);
    for (w, h) in [(0, 0), (0, 5), (5, 0)] {
        let g = rasterize::<f64>(m.tris(), &ndc_params(w, h, false));
        assert_eq!((g.width(), g.height()), (w, h));
        assert!(g.depth.data.is_empty() && g.covered.data.is_empty() && g.normal.data.is_empty());
    }
    let empty = Mesh::default();
    let g = rasterize::<f32>(empty.tris(), &ndc_params(5, 3, false));
    assert_eq!(g, GBuffer::cleared(5, 3));
}

fn cube(centre: DVec3, half: f64) -> (Mesh, Vec<DVec3>) {
    let corners: Vec<DVec3> = (0..8)
        .map(|k| {
            centre
                + DVec3::new(
                    if k & 1 == 0 { -half } else { half },
                    if k & 2 == 0 { -half } else { half },
                    if k & 4 == 0 { -half } else { half },
                )
        })
        .collect();
    let mut m = Mesh::default();
    for c in &corners {
        m.vertex(
            c.as_vec3().to_array(),
            (*c - centre).normalize().as_vec3().to_array(),
            [1.0; 4],
        );
    }
    let faces = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    for f in faces {
        m.i.extend([f[0], f[1], f[2], f[0], f[2], f[3]]);
    }
    (m, corners)
}

/// A `w × h` camera of `view` and `proj`, both faces drawn.
fn seen_through(view: DMat4, proj: DMat4, w: u32, h: u32) -> RasterParams {
    RasterParams {
        view,
        proj,
        width: w,
        height: h,
        cull_back_faces: false,
    }
}

#[test]
fn projected_bounds_contain_the_rasterised_box() {
    let (w, h) = (64u32, 48u32);
    let proj = DMat4::perspective_rh(1.0, f64::from(w) / f64::from(h), 0.1, 100.0);
    let mut rng = Rng(9);
    for _ in 0..20 {
        let centre = DVec3::new(rng.range(-3.0, 3.0), rng.range(-2.0, 2.0), rng.range(-1.0, 1.0));
        let (m, corners) = cube(centre, rng.range(0.1, 1.0));
        let view = DMat4::look_at_rh(DVec3::new(0.0, 0.0, 6.0), DVec3::ZERO, DVec3::Y);
        let params = seen_through(view, proj, w, h);
        let g = rasterize::<f64>(m.tris(), &params);
        let b = projected_bounds(&corners, proj * view, w, h);
        let any = g.covered.data.iter().any(|&c| c);
        let Some([x0, y0, x1, y1]) = b else {
            assert!(!any);
            continue;
        };
        assert!(x0 < x1 && y0 < y1 && x1 <= w && y1 <= h);
        for y in 0..h {
            for x in 0..w {
                if g.covered.get(x, y) {
                    assert!(x >= x0 && x < x1 && y >= y0 && y < y1);
                }
            }
        }
    }
}

#[test]
fn projected_bounds_edge_cases() {
    let (w, h) = (64u32, 48u32);
    let proj = DMat4::perspective_rh(1.0, 64.0 / 48.0, 0.1, 100.0);
    let vp = proj * DMat4::look_at_rh(DVec3::new(0.0, 0.0, 5.0), DVec3::ZERO, DVec3::Y);
    let (_, in_front) = cube(DVec3::ZERO, 0.5);
    let b = projected_bounds(&in_front, vp, w, h).unwrap();
    assert!(b[0] > 0 && b[1] > 0 && b[2] < w && b[3] < h, "{b:?}");
    // Symmetric about the centre.
    assert_eq!(b[0] + b[2], w);
    assert_eq!(b[1] + b[3], h);
    // Behind the camera.
    let (_, behind) = cube(DVec3::new(0.0, 0.0, 10.0), 0.5);
    assert_eq!(projected_bounds(&behind, vp, w, h), None);
    // Straddling the camera plane: conservative whole screen.
    let (_, around) = cube(DVec3::new(0.0, 0.0, 5.0), 1.0);
    assert_eq!(projected_bounds(&around, vp, w, h), Some([0, 0, w, h]));
    // Off screen to the side.
    let (_, aside) = cube(DVec3::new(50.0, 0.0, 0.0), 0.5);
    assert_eq!(projected_bounds(&aside, vp, w, h), None);
    // Zero size, empty input, NaN.
    assert_eq!(projected_bounds(&in_front, vp, 0, h), None);
    assert_eq!(projected_bounds(&[], vp, w, h), None);
    assert_eq!(projected_bounds(&[DVec3::NAN], vp, w, h), None);
    let mut with_nan = in_front.clone();
    with_nan.push(DVec3::NAN);
    assert_eq!(projected_bounds(&with_nan, vp, w, h), Some([0, 0, w, h]));
    // Everything covered by a full-screen quad in NDC.
    let quad = [DVec3::new(-1.0, -1.0, 0.5), DVec3::new(1.0, 1.0, 0.5)];
    assert_eq!(projected_bounds(&quad, DMat4::IDENTITY, w, h), Some([0, 0, w, h]));
    // A single point on a pixel: a 1-pixel (or up to 2) rectangle.
    let p = [DVec3::new(0.0, 0.0, 0.5)];
    let b = projected_bounds(&p, DMat4::IDENTITY, w, h);
    assert_eq!(b, None, "a zero-area point at a pixel corner is an empty rectangle");
    let p = [DVec3::new(0.01, 0.01, 0.5)];
    assert_eq!(projected_bounds(&p, DMat4::IDENTITY, w, h), Some([32, 23, 33, 24]));
}

#[test]
fn normal_matrix_is_rotation_for_rigid_views_and_defined_otherwise() {
    let view = DMat4::look_at_rh(DVec3::new(1.0, 2.0, 3.0), DVec3::ZERO, DVec3::Y);
    let n = normal_matrix(view);
    assert!((n - DMat3::from_mat4(view))
        .abs()
        .to_cols_array()
        .iter()
        .all(|&d| d < 1e-12));
    let scaled = DMat4::from_scale(DVec3::new(2.0, 1.0, 1.0));
    let n = normal_matrix(scaled);
    assert!((n.x_axis.x - 0.5).abs() < 1e-15);
    let n = normal_matrix(DMat4::ZERO);
    assert_eq!(n, DMat3::ZERO);
    assert!(normal_matrix(DMat4::from_cols_array(&[f64::NAN; 16])).is_nan());
}

/// The painted tiles hold every pixel the rasteriser covers, grown by the margin, and their
/// spans are disjoint and cover exactly the set's tiles: bumpy spheres seen from random
/// places, some partly off-screen or behind the camera, at several tile sizes and margins.
#[test]
fn painted_tiles_hold_the_coverage_grown_by_the_margin() {
    let (w, h) = (83u32, 61u32);
    let proj = DMat4::perspective_rh(0.9, f64::from(w) / f64::from(h), 0.1, 100.0);
    let mut rng = Rng(31);
    let mut seen = [0usize; 3]; // empty, partial, full masks
    for case in 0..60 {
        let mut m = bumpy_sphere(&mut rng, 6, 9);
        let (s, off) = (
            rng.range(0.05, 0.6) as f32,
            [rng.range(-2.0, 2.0), rng.range(-1.5, 1.5)],
        );
        for p in &mut m.p {
            *p = [p[0] * s + off[0] as f32, p[1] * s + off[1] as f32, p[2] * s];
        }
        let eye = DVec3::new(0.0, 0.0, if case % 10 == 0 { 0.3 } else { rng.range(1.5, 6.0) });
        let view = DMat4::look_at_rh(eye, DVec3::new(0.0, 0.0, -1.0), DVec3::Y);
        let params = seen_through(view, proj, w, h);
        let g = rasterize::<f64>(m.tris(), &params);
        let tile = [1, 7, 16, 32][case % 4];
        let margin = [0, 3, 9, 40][(case / 4) % 4];
        let covered = covered_tiles(&m.tris(), proj * view, w, h, tile);
        let grown = covered.grown(margin);
        seen[usize::from(grown.count() > 0) + usize::from(grown.is_full())] += 1;
        let spans = grown.spans();
        let mut hits = vec![0u32; (w * h) as usize];
        for s in &spans {
            assert!(s[0] < s[2] && s[1] < s[3] && s[2] <= w && s[3] <= h, "{s:?}");
            for y in s[1]..s[3] {
                for x in s[0]..s[2] {
                    hits[(y * w + x) as usize] += 1;
                }
            }
        }
        for y in 0..h {
            for x in 0..w {
                let k = (y * w + x) as usize;
                let in_set = grown.set[((y / grown.tile) * grown.cols + x / grown.tile) as usize];
                assert_eq!(hits[k], u32::from(in_set), "case {case}: pixel ({x}, {y})");
            }
        }
        let m = margin as i64;
        for y in 0..h as i64 {
            for x in 0..w as i64 {
                if !g.covered.get(x as u32, y as u32) {
                    continue;
                }
                for yy in (y - m).max(0)..(y + m + 1).min(h as i64) {
                    for xx in (x - m).max(0)..(x + m + 1).min(w as i64) {
                        assert_eq!(
                            hits[(yy * w as i64 + xx) as usize],
                            1,
                            "case {case}: ({xx}, {yy}) is within {margin} px of the covered ({x}, {y}) but not painted"
                        );
                    }
                }
            }
        }
        assert_eq!(spans.is_empty(), grown.count() == 0);
        if grown.is_full() {
            assert_eq!(spans, vec![[0, 0, w, h]]);
        }
    }
    assert!(
        seen.iter().all(|&n| n > 0),
        "empty, partial and full masks all occur: {seen:?}"
    );
}

/// Spans merge vertically only over the same columns, and a mask's bounds and fraction are
/// its spans'.
#[test]
fn tile_spans_bounds_and_fraction() {
    let mut m = TileMask::empty(100, 70, 32); // 4 × 3 tiles, the last column 4 px, the last row 6 px
    assert_eq!((m.cols, m.rows), (4, 3));
    assert!(m.spans().is_empty() && m.bounds().is_none() && m.fraction() == 0.0);
    m.add_rect([40, 10, 41, 11]); // tile (1, 0)
    m.add_rect([33, 40, 63, 50]); // tile (1, 1)
    m.add_rect([97, 65, 100, 70]); // tile (3, 2)
    assert_eq!(m.spans(), vec![[32, 0, 64, 64], [96, 64, 100, 70]]);
    assert_eq!(m.bounds(), Some([32, 0, 100, 70]));
    assert_eq!(m.fraction(), (32.0 * 64.0 + 4.0 * 6.0) / 7000.0);
    // One pixel of margin reaches one tile around: every tile but (3, 0).
    let g = m.grown(1);
    assert_eq!(g.count(), 11);
    assert_eq!(g.spans(), vec![[0, 0, 96, 32], [0, 32, 100, 70]]);
    let g = m.grown(33);
    assert!(g.is_full());
    assert_eq!(g.spans(), vec![[0, 0, 100, 70]]);
    assert_eq!(m.grown(0), m);
    // What a grown set adds, and a union that restores it.
    let g = m.grown(1);
    let extra = g.without(&m);
    assert_eq!(extra.count(), 11 - 3);
    assert_eq!(extra.without(&g).count(), 0);
    let mut u = m.clone();
    u.add(&extra);
    assert_eq!(u, g);
    assert_eq!(m.without(&TileMask::empty(100, 70, 32)), m);
    assert_eq!(g.without(&TileMask::full(100, 70, 32)).count(), 0);
}
