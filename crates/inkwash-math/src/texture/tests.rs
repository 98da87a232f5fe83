use super::*;

/// Mean and standard deviation of a grey image's bytes.
fn stats(img: &Image<u8>) -> (f64, f64) {
    let n = img.data.len() as f64;
    let mean = img.data.iter().map(|&v| f64::from(v)).sum::<f64>() / n;
    let var = img
        .data
        .iter()
        .map(|&v| (f64::from(v) - mean) * (f64::from(v) - mean))
        .sum::<f64>()
        / n;
    (mean, var.sqrt())
}

/// Mean absolute difference between columns `a` and `b`.
fn col_mad(img: &Image<u8>, a: u32, b: u32) -> f64 {
    let s: f64 = (0..img.height)
        .map(|y| (f64::from(img.get(a, y)) - f64::from(img.get(b, y))).abs())
        .sum();
    s / f64::from(img.height)
}

/// Mean absolute difference between rows `a` and `b`.
fn row_mad(img: &Image<u8>, a: u32, b: u32) -> f64 {
    let s: f64 = (0..img.width)
        .map(|x| (f64::from(img.get(x, a)) - f64::from(img.get(x, b))).abs())
        .sum();
    s / f64::from(img.width)
}

/// `(wrap, interior mean, far)` for columns: the wrap pair (last, first), the mean over
/// adjacent interior pairs, and a far-apart pair (as a no-seam-free baseline).
fn col_seam(img: &Image<u8>) -> (f64, f64, f64) {
    let w = img.width;
    let wrap = col_mad(img, w - 1, 0);
    let interior = (0..w - 1).map(|x| col_mad(img, x, x + 1)).sum::<f64>() / f64::from(w - 1);
    (wrap, interior, col_mad(img, 0, w / 2))
}

fn row_seam(img: &Image<u8>) -> (f64, f64, f64) {
    let h = img.height;
    let wrap = row_mad(img, h - 1, 0);
    let interior = (0..h - 1).map(|y| row_mad(img, y, y + 1)).sum::<f64>() / f64::from(h - 1);
    (wrap, interior, row_mad(img, 0, h / 2))
}

fn decode(p: [u8; 4]) -> [f64; 3] {
    [0, 1, 2].map(|i| f64::from(p[i]) / 255.0 * 2.0 - 1.0)
}

#[test]
fn fnv1a64_reference_vectors() {
    assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
    assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
    assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
}

#[test]
fn deterministic_for_a_seed_and_different_across_seeds() {
    let a = ProceduralTextures::generate(64, 48, 7);
    let b = ProceduralTextures::generate(64, 48, 7);
    assert_eq!(a, b);
    let c = ProceduralTextures::generate(64, 48, 8);
    assert_ne!(a.paper, c.paper);
    assert_ne!(a.turbulence, c.turbulence);
    assert_ne!(a.normals, c.normals);
    // The two grey layers are independent for one seed.
    assert_ne!(a.paper.data, a.turbulence.data);
}

#[test]
fn independent_of_thread_count() {
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let three = rayon::ThreadPoolBuilder::new().num_threads(3).build().unwrap();
    let a = one.install(|| ProceduralTextures::generate(97, 61, 3));
    let b = three.install(|| ProceduralTextures::generate(97, 61, 3));
    assert_eq!(a, b);
}

#[test]
fn generate_matches_the_individual_functions() {
    let t = ProceduralTextures::generate(40, 30, 11);
    assert_eq!(t.paper, paper_grain(40, 30, 11));
    assert_eq!(t.turbulence, turbulence(40, 30, 11));
    assert_eq!(t.normals, paper_normals(&t.paper));
    assert_eq!(t.bytes(TextureKind::PaperGrain).len(), 40 * 30);
    assert_eq!(t.bytes(TextureKind::Turbulence).len(), 40 * 30);
    assert_eq!(t.bytes(TextureKind::PaperNormals).len(), 40 * 30 * 4);
    let names: Vec<_> = TextureKind::ALL.iter().map(|k| k.name()).collect();
    assert_eq!(names, ["paper", "turbulence", "normals"]);
}

/// `fnv1a64` of (paper, turbulence, normals) bytes. Pinned: any change to the
/// generators changes these on purpose, and must be deliberate (the GPU goldens and
/// the CLI's `--seed` depend on the bytes).
fn hashes(w: u32, h: u32, seed: u64) -> [u64; 3] {
    let t = ProceduralTextures::generate(w, h, seed);
    TextureKind::ALL.map(|k| fnv1a64(t.bytes(k)))
}

/// Like [`hashes`], of the seed's default tile ([`ProceduralTextures::tile`]).
fn tile_hashes(seed: u64) -> [u64; 3] {
    let t = ProceduralTextures::tile(seed);
    TextureKind::ALL.map(|k| fnv1a64(t.bytes(k)))
}

#[test]
fn pinned_hashes() {
    let small = hashes(64, 48, 7);
    let odd = hashes(257, 129, 1);
    assert_eq!(small, PINNED_64X48_SEED7);
    assert_eq!(odd, PINNED_257X129_SEED1);
    // The default tile of the default seed: what every frame and golden reads.
    assert_eq!(tile_hashes(1), PINNED_TILE_SEED1);
}

#[test]
fn the_tile_is_generated_once_per_seed_at_the_tile_size() {
    let a = ProceduralTextures::tile(5);
    assert_eq!((a.paper.width, a.paper.height), (TILE, TILE));
    assert_eq!(*a, ProceduralTextures::generate(TILE, TILE, 5));
    // Shared from the in-process cache, not generated again.
    assert!(std::sync::Arc::ptr_eq(&a, &ProceduralTextures::tile(5)));
    // Other seeds give other tiles; the cache keeps the last TILE_CACHE_SEEDS of them.
    let others: Vec<_> = (0..TILE_CACHE_SEEDS as u64)
        .map(|s| ProceduralTextures::tile(100 + s))
        .collect();
    assert_ne!(others[0].turbulence, a.turbulence);
    assert!(std::sync::Arc::ptr_eq(
        &others[TILE_CACHE_SEEDS - 1],
        &ProceduralTextures::tile(99 + TILE_CACHE_SEEDS as u64)
    ));
}

const PINNED_64X48_SEED7: [u64; 3] = [0xf2c3_6636_7c5c_9a74, 0xdbd6_c194_391b_0f00, 0x13ef_fe18_5aaa_92ff];
const PINNED_TILE_SEED1: [u64; 3] = [0xd63b_0c35_11f0_70a4, 0x94dd_a235_3072_d967, 0xec6a_4246_5f2d_f75f];
const PINNED_257X129_SEED1: [u64; 3] = [0x05c2_1d40_80a6_d9c7, 0xf589_380a_072e_3010, 0xe115_62cd_10aa_6d37];

#[test]
fn tiles_seamlessly() {
    // (texture, largest wrap/interior ratio allowed, smallest far/interior ratio that shows the
    // test has power). The paper is a fine tooth of a few texels, so even adjacent columns are
    // far apart (interior 36 to 40) and unrelated ones only 1.30 to 1.57 times farther; its
    // window is therefore tight: measured wrap/interior 0.92 to 1.08 over these sizes. A broken
    // seam reads as a far pair, ≥ 1.30, outside it. The turbulence is smooth (interior 4 to 12,
    // far ≥ 46): measured 0.82 to 1.29 against 1.5, far ≥ 3.8× the interior.
    for &(w, h, seed) in &[(257u32, 129u32, 1u64), (200, 150, 5), (96, 320, 9), (640, 360, 2)] {
        let t = ProceduralTextures::generate(w, h, seed);
        for (name, img, window, power) in [("paper", &t.paper, 1.15, 1.25), ("turbulence", &t.turbulence, 1.5, 2.0)] {
            for (axis, (wrap, interior, far)) in [("cols", col_seam(img)), ("rows", row_seam(img))] {
                let ratio = wrap / interior;
                assert!(
                    (1.0 / window..=window).contains(&ratio),
                    "{name} {w}x{h} {axis}: wrap {wrap:.2} vs interior {interior:.2}"
                );
                // The test has power: unrelated columns/rows differ more than the window.
                assert!(far > power * interior, "{name} {w}x{h} {axis}: far {far:.2}");
            }
        }
    }
}

#[test]
fn period_lattice_is_a_hermite_basis_of_the_image_periods() {
    for &(a, b) in &[(1i64, 0i64), (2, 1), (1, -2), (3, 1), (-1, 3), (3, 2)] {
        for &(px, py) in &[(1i64, 1i64), (1, 7), (6, 4), (11, 6), (37, 21)] {
            let (la, lb, lc) = period_lattice(a, b, px, py);
            assert!(la > 0 && lb > 0 && (0..lb).contains(&lc));
            assert_eq!(la * lb, (a * a + b * b) * px * py, "det for {a},{b} {px}x{py}");
            for u in -9..9 {
                for v in -9..9 {
                    let c = canonical(la, lb, lc, u, v);
                    assert!((0..la).contains(&c.0) && (0..lb).contains(&c.1));
                    // Whole-image shifts right and down land on the same representative.
                    assert_eq!(c, canonical(la, lb, lc, u + a * px, v + b * px));
                    assert_eq!(c, canonical(la, lb, lc, u - b * py, v + a * py));
                }
            }
        }
    }
}

#[test]
fn octave_tables_hold_the_canonical_gradients() {
    for (k, &spec) in PAPER_OCTAVES.iter().chain(&turbulence_octaves(33)).enumerate() {
        let oct = Octave::new(spec, 47, 33, 5, k as u64);
        let (a, b) = spec.rot;
        let r = ((a * a + b * b) as f64).sqrt();
        let (px, py) = (period(47, spec.cell_x * r), period(33, spec.cell_y * r));
        let (la, lb, lc) = period_lattice(a, b, px, py);
        let key = hash_key(5, k as u64);
        for (i, g) in oct.grads.iter().enumerate() {
            let u = oct.u_min as i64 + (i % oct.stride) as i64;
            let v = oct.v_min as i64 + (i / oct.stride) as i64;
            let (cu, cv) = canonical(la, lb, lc, u, v);
            assert_eq!(*g, lattice_gradient(key, cu as u64, cv as u64));
            assert!((g[0] * g[0] + g[1] * g[1] - 1.0).abs() < 1e-12);
        }
    }
}

/// Reference Perlin noise for one octave straight from the definition: corner
/// gradients hashed at their canonical representatives (no table).
fn noise_ref(spec: OctaveSpec, px: i64, py: i64, key: u64, x: f64, y: f64) -> f64 {
    let (a, b) = spec.rot;
    let (la, lb, lc) = period_lattice(a, b, px, py);
    let (af, bf) = (a as f64, b as f64);
    let (u, v) = (af * x - bf * y, bf * x + af * y);
    let (iu, iv) = (u.floor() as i64, v.floor() as i64);
    let (tu, tv) = (u - u.floor(), v - v.floor());
    let corner = |du: i64, dv: i64| {
        let (cu, cv) = canonical(la, lb, lc, iu + du, iv + dv);
        let g = lattice_gradient(key, cu as u64, cv as u64);
        g[0] * (tu - du as f64) + g[1] * (tv - dv as f64)
    };
    let (su, sv) = (fade(tu), fade(tv));
    let p = corner(0, 0) + su * (corner(1, 0) - corner(0, 0));
    let q = corner(0, 1) + su * (corner(1, 1) - corner(0, 1));
    p + sv * (q - p)
}

#[test]
fn octave_noise_matches_reference_and_wraps_column_w_onto_column_0() {
    for &(w, h) in &[(130u32, 90u32), (1, 5), (3, 7), (64, 48)] {
        let specs: Vec<OctaveSpec> = PAPER_OCTAVES
            .iter()
            .copied()
            .chain(turbulence_octaves(w.min(h)))
            .collect();
        for (k, &spec) in specs.iter().enumerate() {
            let oct = Octave::new(spec, w, h, 9, k as u64);
            let (a, b) = spec.rot;
            let r = ((a * a + b * b) as f64).sqrt();
            let (px, py) = (period(w, spec.cell_x * r), period(h, spec.cell_y * r));
            let key = hash_key(9, k as u64);
            let (phx, phy) = octave_phase(key);
            // The table-driven noise is the definition at every texel (up to the
            // rounding of the table-relative coordinates).
            for &y in &oct.rows {
                for &x in &oct.cols {
                    let (n, want) = (oct.noise(x, y), noise_ref(spec, px, py, key, x, y));
                    assert!((n - want).abs() < 1e-12, "{w}x{h} #{k}: {n} vs {want}");
                }
            }
            // One past the last column / row samples what column / row 0 samples.
            let (x_w, y_h) = (axis_coord(w, w, px, phx), axis_coord(h, h, py, phy));
            let nr = |x, y| noise_ref(spec, px, py, key, x, y);
            for &y in &oct.rows {
                assert!((nr(x_w, y) - nr(oct.cols[0], y)).abs() < 1e-9, "{w}x{h} #{k}");
            }
            for &x in &oct.cols {
                assert!((nr(x, y_h) - nr(x, oct.rows[0])).abs() < 1e-9, "{w}x{h} #{k}");
            }
        }
    }
}

#[test]
fn grey_layers_use_most_of_the_range() {
    for &(w, h, seed) in &[(257u32, 129u32, 1u64), (512, 512, 3), (64, 48, 7)] {
        for (name, img) in [
            ("paper", paper_grain(w, h, seed)),
            ("turbulence", turbulence(w, h, seed)),
        ] {
            let (mean, sd) = stats(&img);
            let (lo, hi) = (img.data.iter().min().unwrap(), img.data.iter().max().unwrap());
            assert!((118.0..=138.0).contains(&mean), "{name} {w}x{h}: mean {mean}");
            assert!(sd > 35.0, "{name} {w}x{h}: sd {sd}");
            // Turbulence is skewed (Σ|n| ≥ 0 has a short lower tail): its creases
            // bottom out around 30–50, while its blobs saturate.
            let lo_max = if name == "paper" { 25 } else { 60 };
            assert!(*lo < lo_max && *hi > 230, "{name} {w}x{h}: range {lo}..{hi}");
        }
    }
}

#[test]
fn normals_are_unit_and_face_out_of_the_paper() {
    let t = ProceduralTextures::generate(257, 129, 1);
    // Each decoded component is off by at most 1/255; |n| by at most √3/255.
    let tol = 3f64.sqrt() / 255.0 + 1e-9;
    for &p in &t.normals.data {
        let n = decode(p);
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        assert!((len - 1.0).abs() <= tol, "{p:?}: |n| = {len}");
        assert!(n[2] > 0.0 && p[3] == 255, "{p:?}");
    }
    // The bumps are visible but not extreme.
    let mean_z = t.normals.data.iter().map(|&p| decode(p)[2]).sum::<f64>() / t.normals.data.len() as f64;
    assert!((0.9..0.995).contains(&mean_z), "mean z {mean_z}");
}

#[test]
fn flat_grain_gives_straight_up_normals() {
    for &(w, h) in &[(1u32, 1u32), (3, 7), (16, 9)] {
        for v in [0u8, 77, 255] {
            let n = paper_normals(&Image::filled(w, h, v));
            assert!(n.data.iter().all(|&p| p == [128, 128, 255, 255]), "{w}x{h} {v}");
        }
    }
}

#[test]
fn normal_signs_follow_x_right_y_up() {
    // Height rising to the right: the surface faces left (r < 128).
    let ramp_x = Image::from_fn(9, 9, |x, _| (x * 20) as u8);
    let p = paper_normals(&ramp_x).get(4, 4);
    assert!(p[0] < 128 && p[1] == 128, "{p:?}");
    // Height rising downwards (towards −y): the surface faces up the image (g > 128).
    let ramp_down = Image::from_fn(9, 9, |_, y| (y * 20) as u8);
    let p = paper_normals(&ramp_down).get(4, 4);
    assert!(p[0] == 128 && p[1] > 128, "{p:?}");
    // Exact value: dx = 40/510, n = normalize(−2·40/510, 0, 1).
    let n = [-2.0 * 40.0 / 510.0, 0.0, 1.0];
    let len = (n[0] * n[0] + 1.0f64).sqrt();
    let want = [
        quantise(n[0] / len * 0.5 + 0.5),
        128,
        quantise(1.0 / len * 0.5 + 0.5),
        255,
    ];
    assert_eq!(paper_normals(&ramp_x).get(4, 4), want);
    // Repeat addressing at the edges: column 0's left neighbour is column 8.
    let p = paper_normals(&ramp_x).get(0, 4);
    assert!(p[0] > 128, "wrap: {p:?}"); // h[1] − h[8] = 20 − 160 < 0: faces right
}

#[test]
fn normal_lut_is_the_formula() {
    let lut = normal_lut();
    for (dx, dr) in [(0, 0), (-255, 255), (255, -255), (17, -3), (-1, 1), (100, 0)] {
        assert_eq!(lut[normal_lut_index(dx, dr)], encode_normal(dx, dr));
    }
    assert_eq!(encode_normal(0, 0), [128, 128, 255, 255]);
    // Steepest possible slope still faces out of the paper.
    assert!(lut.iter().all(|p| p[2] > 128 && p[3] == 255));
}

#[test]
fn odd_and_tiny_sizes() {
    for &(w, h) in &[(1u32, 1u32), (1, 5), (5, 1), (2, 2), (3, 7), (7, 3)] {
        let t = ProceduralTextures::generate(w, h, 4);
        let n = (w * h) as usize;
        assert_eq!((t.paper.width, t.paper.height, t.paper.data.len()), (w, h, n));
        assert_eq!(t.turbulence.data.len(), n);
        assert_eq!(t.normals.data.len(), n);
        assert_eq!(t, ProceduralTextures::generate(w, h, 4));
        assert!(t.normals.data.iter().all(|p| p[2] > 128 && p[3] == 255));
    }
    // A single texel has no variation: mid-grey, flat.
    let t = ProceduralTextures::generate(1, 1, 4);
    assert_eq!((t.paper.data[0], t.turbulence.data[0]), (128, 128));
    assert_eq!(t.normals.data[0], [128, 128, 255, 255]);
}

#[test]
fn zero_sizes_give_empty_images() {
    for &(w, h) in &[(0u32, 0u32), (0, 5), (5, 0)] {
        let t = ProceduralTextures::generate(w, h, 1);
        for img in [&t.paper, &t.turbulence] {
            assert_eq!((img.width, img.height), (w, h));
            assert!(img.data.is_empty());
        }
        assert_eq!((t.normals.width, t.normals.height), (w, h));
        assert!(t.normals.data.is_empty());
    }
}

#[test]
fn quantise_rounds_half_up_and_clamps() {
    assert_eq!(quantise(-1.0), 0);
    assert_eq!(quantise(0.0), 0);
    assert_eq!(quantise(0.5 / 255.0), 1);
    assert_eq!(quantise(0.5), 128);
    assert_eq!(quantise(1.0), 255);
    assert_eq!(quantise(7.0), 255);
    for i in 0..=255u8 {
        assert_eq!(quantise(f64::from(i) / 255.0), i);
    }
    for x in [-3.5, -1.0, -0.5, 0.0, 0.25, 1.0, 2.75, 1e9, -1e9] {
        assert_eq!(floor_i64(x) as f64, x.floor());
    }
    let odd = [
        0.0,
        0.25,
        0.5,
        1.5,
        2.5,
        2.999_999_999_999_999_6,
        3.0,
        7.5,
        1e9 + 0.5,
        1e15 + 0.5,
    ];
    for y in odd {
        let (i, f) = floor_split(y);
        assert_eq!((i as f64, f), (y.floor(), y - y.floor()), "{y}");
    }
}
