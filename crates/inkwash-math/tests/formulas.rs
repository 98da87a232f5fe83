//! Property suites for every formula in inkwash-math: identities and fixed points,
//! monotonicity, f32-against-f64 agreement within a stated bound, and totality (no NaN or
//! Inf out for any input, including NaN, ±Inf, denormals, huge d and huge β).

use inkwash_math::common::{
    bilinear_clamp, bilinear_repeat, clamp01, clamp_texel, darken3, lerp, normalize_or, repeat_texel,
};
use inkwash_math::edge::edge_measure;
use inkwash_math::geometry::{cel, ink};
use inkwash_math::paper::paper_light;
use inkwash_math::wobble::{wobble_offset, wobble_uv};
use inkwash_math::{darken, density, intensity, Image};
use proptest::prelude::*;

/// f32 values that matter: the unit interval's ends and its ULP neighbours, NaN, ±Inf,
/// denormals, huge magnitudes, and ordinary values.
fn any_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        3 => -2.0f32..3.0,
        1 => Just(0.0f32),
        1 => Just(-0.0f32),
        1 => Just(1.0f32),
        1 => Just(1.0f32 - f32::EPSILON / 2.0),
        1 => Just(f32::MIN_POSITIVE / 4.0),
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(f32::NEG_INFINITY),
        1 => Just(f32::MAX),
        1 => Just(-f32::MAX),
        1 => -1e6f32..1e6,
        1 => any::<f32>(),
    ]
}

/// Colours in [0,1] including the ends.
fn unit_f32() -> impl Strategy<Value = f32> {
    prop_oneof![4 => 0.0f32..=1.0, 1 => Just(0.0f32), 1 => Just(1.0f32), 1 => Just(1.0f32 - f32::EPSILON / 2.0)]
}

fn finite_in_unit(x: f32) -> bool {
    x.is_finite() && (0.0..=1.0).contains(&x)
}

// f32 vs f64 bound for eq. 3.1 with c in [0,1] and |d| ≤ 1e3: each of the 4 roundings
// contributes at most ½ ULP of a quantity bounded by (1 + |d|), so 4·2⁻²⁴·(1 + |d|)
// bounds the absolute error.
fn darken_bound(d: f64) -> f64 {
    4.0 * f32::EPSILON as f64 * (1.0 + d.abs())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2048, ..ProptestConfig::default() })]

    // ---- eq. 3.1: darken -------------------------------------------------------------

    #[test]
    fn darken_is_total(c in any_f32(), d in any_f32()) {
        let out = darken(c, d);
        prop_assert!(finite_in_unit(out), "darken({c}, {d}) = {out}");
        let out64 = darken(c as f64, d as f64);
        prop_assert!(out64.is_finite() && (0.0..=1.0).contains(&out64));
    }

    #[test]
    fn darken_identity_at_d_1(c in unit_f32()) {
        prop_assert_eq!(darken(c, 1.0), c);
        prop_assert_eq!(darken(c as f64, 1.0), c as f64);
    }

    #[test]
    fn darken_fixed_points(d in any_f32()) {
        prop_assert_eq!(darken(0.0f32, d), 0.0);
        prop_assert_eq!(darken(1.0f32, d), 1.0);
        prop_assert_eq!(darken(0.0f64, d as f64), 0.0);
        prop_assert_eq!(darken(1.0f64, d as f64), 1.0);
    }

    #[test]
    fn darken_decreases_in_d(c in 0.001f64..0.999, d1 in -50.0f64..50.0, d2 in -50.0f64..50.0) {
        let (lo, hi) = if d1 <= d2 { (d1, d2) } else { (d2, d1) };
        prop_assert!(darken(c, hi) <= darken(c, lo));
        // Strictly, while neither side is clamped.
        let raw = |d: f64| c * (1.0 - (1.0 - c) * (d - 1.0));
        if hi > lo && raw(hi) > 0.0 && raw(lo) < 1.0 {
            prop_assert!(darken(c, hi) < darken(c, lo));
        }
    }

    #[test]
    fn darken_darkens_and_lightens(c in 0.01f64..0.99, d in 1.01f64..2.0) {
        prop_assert!(darken(c, d) < c);
        prop_assert!(darken(c, 2.0 - d) > c);
    }

    #[test]
    fn darken_f32_matches_f64(c in unit_f32(), d in -1e3f32..1e3) {
        let a = darken(c, d) as f64;
        let b = darken(c as f64, d as f64);
        prop_assert!((a - b).abs() <= darken_bound(d as f64), "c={c} d={d}: f32 {a} f64 {b}");
    }

    #[test]
    fn darken_nan_semantics(c in unit_f32()) {
        // NaN density is the identity; NaN colour is 0.
        prop_assert_eq!(darken(c, f32::NAN), c);
        prop_assert_eq!(darken(f32::NAN, 1.7f32), 0.0);
        // Infinite densities are the limits of huge ones.
        prop_assert_eq!(darken(c, f32::INFINITY), darken(c, 1e30));
        prop_assert_eq!(darken(c, f32::NEG_INFINITY), darken(c, -1e30));
    }

    // ---- eq. 3.2: density -------------------------------------------------------------

    #[test]
    fn density_is_total(i in any_f32(), beta in any_f32()) {
        prop_assert!(density(i, beta).is_finite());
        prop_assert!(density(i as f64, beta as f64).is_finite());
    }

    #[test]
    fn density_identities(i in unit_f32(), beta in -1e6f32..1e6) {
        prop_assert_eq!(density(i, 0.0), 1.0);
        prop_assert_eq!(density(0.5f32, beta), 1.0);
        // The composition with eq. 3.1 is the identity at β = 0.
        prop_assert_eq!(darken(i, density(0.3, 0.0)), i);
    }

    #[test]
    fn density_increases_in_i_for_positive_beta(i1 in 0.0f64..=1.0, i2 in 0.0f64..=1.0, beta in 0.0f64..100.0) {
        let (lo, hi) = if i1 <= i2 { (i1, i2) } else { (i2, i1) };
        prop_assert!(density(hi, beta) >= density(lo, beta));
    }

    #[test]
    fn density_f32_matches_f64(i in unit_f32(), beta in -1e3f32..1e3) {
        let a = density(i, beta) as f64;
        let b = density(i as f64, beta as f64);
        // Two roundings of a quantity bounded by 1 + |β|/2.
        prop_assert!((a - b).abs() <= 2.0 * f32::EPSILON as f64 * (1.0 + beta.abs() as f64));
    }

    // ---- intensity ------------------------------------------------------------------------

    #[test]
    fn intensity_is_total_and_in_range(r in any_f32(), g in any_f32(), b in any_f32()) {
        prop_assert!(finite_in_unit(intensity([r, g, b])));
    }

    #[test]
    fn intensity_is_the_mean(r in unit_f32(), g in unit_f32(), b in unit_f32()) {
        let m = (r as f64 + g as f64 + b as f64) / 3.0;
        prop_assert!((intensity([r, g, b]) as f64 - m).abs() <= 2.0 * f32::EPSILON as f64);
        prop_assert!((intensity([r as f64, g as f64, b as f64]) - m).abs() <= 1e-15);
    }

    // ---- cel --------------------------------------------------------------------------

    #[test]
    fn cel_is_total(ndl in any_f32(), c in prop::array::uniform3(any_f32()), t in prop::array::uniform3(any_f32()), s in prop::array::uniform4(any_f32())) {
        let out = cel(ndl, c, t, s);
        prop_assert!(out.iter().all(|&x| finite_in_unit(x)), "{out:?}");
    }

    #[test]
    fn cel_bands_use_strict_greater(c in prop::array::uniform3(unit_f32())) {
        let t = [0.95f32, 0.5, 0.25];
        let s = [1.0f32, 0.6, 0.4, 0.2];
        let scaled = |k: f32| c.map(|v| v * k);
        prop_assert_eq!(cel(1.0, c, t, s), scaled(1.0));
        prop_assert_eq!(cel(0.95, c, t, s), scaled(0.6)); // not > 0.95
        prop_assert_eq!(cel(0.5, c, t, s), scaled(0.4));
        prop_assert_eq!(cel(0.25, c, t, s), scaled(0.2));
        prop_assert_eq!(cel(-1.0, c, t, s), scaled(0.2));
        prop_assert_eq!(cel(f32::NAN, c, t, s), scaled(0.2));
    }

    #[test]
    fn cel_is_monotone_in_n_dot_l(a in -1.0f32..=1.0, b in -1.0f32..=1.0, c in prop::array::uniform3(unit_f32())) {
        let t = [0.95f32, 0.5, 0.25];
        let s = [1.0f32, 0.6, 0.4, 0.2];
        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
        let (x, y) = (cel(lo, c, t, s), cel(hi, c, t, s));
        prop_assert!((0..3).all(|k| x[k] <= y[k]));
    }

    #[test]
    fn cel_f32_matches_f64(ndl in -1.0f32..=1.0, c in prop::array::uniform3(unit_f32())) {
        let t = [0.95f32, 0.5, 0.25];
        let s = [1.0f32, 0.6, 0.4, 0.2];
        let a = cel(ndl, c, t, s);
        let b = cel(ndl as f64, c.map(f64::from), t.map(f64::from), s.map(f64::from));
        // Same band (the comparisons are exact on the same f32 inputs), one rounding.
        prop_assert!((0..3).all(|k| (a[k] as f64 - b[k]).abs() <= f32::EPSILON as f64));
    }

    // ---- ink ----------------------------------------------------------------------------

    #[test]
    fn ink_is_total(ndl in any_f32(), ndv in any_f32(), c in prop::array::uniform3(any_f32()), w in any_f32(), k in any_f32()) {
        let out = ink(ndl, ndv, c, w, k);
        prop_assert!(out.iter().all(|&x| finite_in_unit(x)), "{out:?}");
    }

    #[test]
    fn ink_silhouette_is_darkest(ndl in -1.0f64..=1.0, ndv in -1.0f64..=1.0, w in 0.05f64..1.0, k in 0.0f64..=1.0) {
        let c = [0.05, 0.05, 0.1];
        let sil = ink(ndl, 0.0, c, w, k);
        prop_assert_eq!(sil, c);
        let other = ink(ndl, ndv, c, w, k);
        prop_assert!((0..3).all(|i| other[i] >= sil[i]));
    }

    #[test]
    fn ink_interior_runs_dark_grey_to_white(k in 0.0f64..=1.0) {
        let black = [0.0; 3];
        // Facing the viewer (|N·V| = 1), fully lit: white; unlit: grey 1 − k.
        prop_assert_eq!(ink(1.0, 1.0, black, 0.3, k), [1.0; 3]);
        let g = ink(0.0, 1.0, black, 0.3, k);
        prop_assert!((g[0] - (1.0 - k)).abs() <= 1e-12);
    }

    #[test]
    fn ink_is_monotone(l1 in -1.0f64..=1.0, l2 in -1.0f64..=1.0, v1 in 0.0f64..=1.0, v2 in 0.0f64..=1.0) {
        let c = [0.1, 0.0, 0.2];
        let (la, lb) = if l1 <= l2 { (l1, l2) } else { (l2, l1) };
        let (va, vb) = if v1 <= v2 { (v1, v2) } else { (v2, v1) };
        prop_assert!(ink(la, 0.7, c, 0.35, 0.75)[0] <= ink(lb, 0.7, c, 0.35, 0.75)[0]);
        prop_assert!(ink(0.6, va, c, 0.35, 0.75)[0] <= ink(0.6, vb, c, 0.35, 0.75)[0]);
    }

    #[test]
    fn ink_f32_matches_f64(ndl in -1.0f32..=1.0, ndv in -1.0f32..=1.0, w in 0.05f32..1.0, k in 0.0f32..=1.0) {
        let c = [0.06f32, 0.06, 0.08];
        let a = ink(ndl, ndv, c, w, k);
        let b = ink(ndl as f64, ndv as f64, c.map(f64::from), w as f64, k as f64);
        // About ten roundings of values bounded by ~1/w.
        let bound = 16.0 * f32::EPSILON as f64 / w as f64;
        prop_assert!((0..3).all(|i| (a[i] as f64 - b[i]).abs() <= bound), "{a:?} {b:?}");
    }

    // ---- wobble -------------------------------------------------------------------------

    #[test]
    fn wobble_is_total(u in any_f32(), v in any_f32(), g in any_f32(), d in any_f32(), centred in any::<bool>()) {
        let o = wobble_offset(g, d, centred);
        prop_assert!(o.is_finite());
        if u.is_finite() && v.is_finite() && u.abs() < 1e6 && v.abs() < 1e6 {
            let w = wobble_uv([u, v], g, d, centred);
            prop_assert!(w[0].is_finite() && w[1].is_finite());
        }
    }

    #[test]
    fn wobble_identities(u in 0.0f32..1.0, v in 0.0f32..1.0, g in unit_f32(), d in -10.0f32..10.0) {
        prop_assert_eq!(wobble_uv([u, v], g, 0.0, false), [u, v]);
        prop_assert_eq!(wobble_uv([u, v], g, 0.0, true), [u, v]);
        prop_assert_eq!(wobble_uv([u, v], 0.5, d, true), [u, v]);
        prop_assert_eq!(wobble_uv([u, v], 0.0, d, false), [u, v]);
        // The same scalar offset on both axes: a diagonal displacement.
        let o = wobble_offset(g, d, false);
        prop_assert_eq!(wobble_uv([u, v], g, d, false), [u + o, v + o]);
    }

    #[test]
    fn wobble_f32_matches_f64(g in unit_f32(), d in -10.0f32..10.0, centred in any::<bool>()) {
        let a = wobble_offset(g, d, centred) as f64;
        let b = wobble_offset(g as f64, d as f64, centred);
        prop_assert!((a - b).abs() <= f32::EPSILON as f64 * d.abs() as f64);
    }

    // ---- edge -------------------------------------------------------------------------

    #[test]
    fn edge_measure_is_total(v in prop::array::uniform9(any_f32())) {
        let m = [[v[0], v[1], v[2]], [v[3], v[4], v[5]], [v[6], v[7], v[8]]];
        prop_assert!(finite_in_unit(edge_measure(m)));
    }

    #[test]
    fn edge_measure_properties(v in prop::array::uniform9(unit_f32()), k in unit_f32()) {
        let m = [[v[0], v[1], v[2]], [v[3], v[4], v[5]], [v[6], v[7], v[8]]];
        // A flat neighbourhood has no edge.
        prop_assert_eq!(edge_measure([[k; 3]; 3]), 0.0);
        // It is the mean of the 8 absolute differences.
        let c = v[4] as f64;
        let mean: f64 = v.iter().enumerate().filter(|(i, _)| *i != 4).map(|(_, &x)| (x as f64 - c).abs()).sum::<f64>() / 8.0;
        prop_assert!((edge_measure(m) as f64 - mean).abs() <= 8.0 * f32::EPSILON as f64);
        let m64 = m.map(|r| r.map(f64::from));
        prop_assert!((edge_measure(m64) - mean).abs() <= 1e-15);
        // Invariant under permuting the neighbours (here: a 180° rotation).
        let r = [[v[8], v[7], v[6]], [v[5], v[4], v[3]], [v[2], v[1], v[0]]];
        prop_assert!((edge_measure(r) as f64 - edge_measure(m) as f64).abs() <= 8.0 * f32::EPSILON as f64);
    }

    // ---- paper --------------------------------------------------------------------------

    #[test]
    fn paper_light_is_total(c in prop::array::uniform3(any_f32()), n in prop::array::uniform3(any_f32()), s in any_f32(), l in prop::array::uniform3(any_f32())) {
        let l = normalize_or(l, [0.0, 0.0, 1.0]);
        let out = paper_light(c, n, l, s);
        prop_assert!(out.iter().all(|&x| finite_in_unit(x)), "{out:?}");
    }

    #[test]
    fn paper_light_identities(c in prop::array::uniform3(unit_f32()), n in prop::array::uniform3(unit_f32()), s in 0.0f32..=1.0) {
        let l = [0.0f32, 0.0, 1.0];
        // s = 0 is the identity.
        prop_assert_eq!(paper_light(c, n, l, 0.0), c);
        // Flat paper (the normal (0,0,1) encoded as (0.5, 0.5, 1)) under the default light is 1.
        prop_assert_eq!(paper_light(c, [0.5, 0.5, 1.0], l, s), c);
        prop_assert_eq!(paper_light([1.0; 3], [0.5, 0.5, 1.0], l, s), [1.0; 3]);
        // It only darkens for s in [0,1].
        let out = paper_light(c, n, l, s);
        prop_assert!((0..3).all(|k| out[k] <= c[k]));
    }

    #[test]
    fn paper_light_f32_matches_f64(c in prop::array::uniform3(unit_f32()), n in prop::array::uniform3(unit_f32()), s in 0.0f32..=1.0) {
        let l = [0.0f32, 0.0, 1.0];
        let a = paper_light(c, n, l, s);
        let b = paper_light(c.map(f64::from), n.map(f64::from), l.map(f64::from), s as f64);
        // normalize of a vector that may be short: relative error grows as 1/|2n − 1|; the
        // sample space keeps it away from 0 except rarely, so allow 1e-5.
        prop_assert!((0..3).all(|k| (a[k] as f64 - b[k]).abs() <= 1e-5), "{a:?} {b:?}");
    }

    // ---- bilinear sampling --------------------------------------------------------------

    #[test]
    fn bilinear_at_texel_centres_is_exact(w in 1u32..9, h in 1u32..9, seed in any::<u32>()) {
        let img = Image::from_fn(w, h, |x, y| ((x * 31 + y * 17 + seed) % 256) as f32 / 255.0);
        for y in 0..h {
            for x in 0..w {
                let q = [x as f32 + 0.5, y as f32 + 0.5];
                prop_assert_eq!(bilinear_clamp(&img, q), img.get(x, y));
                prop_assert_eq!(bilinear_repeat(&img, q), img.get(x, y));
            }
        }
    }

    #[test]
    fn bilinear_is_total_and_bounded(qx in any_f32(), qy in any_f32(), w in 1u32..6, h in 1u32..6) {
        let img = Image::from_fn(w, h, |x, y| [(x as f32) / 8.0, (y as f32) / 8.0, 0.5]);
        for v in [bilinear_clamp(&img, [qx, qy]), bilinear_repeat(&img, [qx, qy])] {
            prop_assert!(v.iter().all(|&c| c.is_finite() && (0.0..=1.0).contains(&c)), "{v:?} at {qx},{qy}");
        }
    }

    #[test]
    fn bilinear_of_constant_is_exact(qx in any_f32(), qy in any_f32(), k in unit_f32()) {
        let img = Image::filled(5, 3, [k, 1.0, 0.0]);
        prop_assert_eq!(bilinear_clamp(&img, [qx, qy]), [k, 1.0, 0.0]);
        prop_assert_eq!(bilinear_repeat(&img, [qx, qy]), [k, 1.0, 0.0]);
    }
}

#[test]
fn addressing_clamp_and_repeat() {
    assert_eq!(clamp_texel(-5, 4), 0);
    assert_eq!(clamp_texel(-1, 4), 0);
    assert_eq!(clamp_texel(3, 4), 3);
    assert_eq!(clamp_texel(4, 4), 3);
    assert_eq!(clamp_texel(i32::MAX, 4), 3);
    assert_eq!(clamp_texel(0, 1), 0);
    assert_eq!(repeat_texel(-1, 4), 3);
    assert_eq!(repeat_texel(-4, 4), 0);
    assert_eq!(repeat_texel(-5, 4), 3);
    assert_eq!(repeat_texel(4, 4), 0);
    assert_eq!(repeat_texel(9, 4), 1);
    assert_eq!(repeat_texel(i32::MIN, 3), i32::MIN.rem_euclid(3) as u32);
}

#[test]
fn bilinear_borders() {
    // A 2×1 image [0, 1]: halfway between the texel centres is 0.5; beyond the left edge
    // clamp-to-edge gives texel 0, repeat blends with the right texel.
    let img = Image {
        width: 2,
        height: 1,
        data: vec![0.0f64, 1.0],
    };
    assert_eq!(bilinear_clamp(&img, [1.0, 0.5]), 0.5);
    assert_eq!(bilinear_clamp(&img, [0.25, 0.5]), 0.0);
    assert_eq!(bilinear_clamp(&img, [-100.0, 0.5]), 0.0);
    assert_eq!(bilinear_clamp(&img, [100.0, 0.5]), 1.0);
    assert_eq!(bilinear_clamp(&img, [f64::INFINITY, 0.5]), 1.0);
    assert_eq!(bilinear_clamp(&img, [f64::NEG_INFINITY, 0.5]), 0.0);
    // Repeat: at q = 0.0, p = −0.5, between texel −1 (= texel 1, value 1) and texel 0.
    assert_eq!(bilinear_repeat(&img, [0.0, 0.5]), 0.5);
    assert_eq!(bilinear_repeat(&img, [0.25, 0.5]), 0.25);
    assert_eq!(bilinear_repeat(&img, [2.5, 0.5]), 0.0); // wraps to texel 0
    assert_eq!(bilinear_repeat(&img, [-0.5, 0.5]), 1.0); // wraps to texel 1
                                                         // Vertical clamp on a 1-row image is exact.
    assert_eq!(bilinear_clamp(&img, [1.5, 7.3]), 1.0);
}

#[test]
fn lerp_and_clamp01_edge_cases() {
    assert_eq!(lerp(1.0f32, 1.0, 0.37), 1.0);
    assert_eq!(lerp(0.2f32, 0.8, 0.0), 0.2);
    assert_eq!(clamp01(f32::NAN), 0.0);
    assert_eq!(clamp01(f32::INFINITY), 1.0);
    assert_eq!(clamp01(-0.5f32), 0.0);
    assert_eq!(darken3([0.0f32, 0.5, 1.0], 1.0), [0.0, 0.5, 1.0]);
    assert_eq!(normalize_or([0.0f32; 3], [0.0, 0.0, 1.0]), [0.0, 0.0, 1.0]);
    assert_eq!(normalize_or([f32::NAN, 0.0, 1.0], [0.0, 0.0, 1.0]), [0.0, 0.0, 1.0]);
    assert_eq!(
        normalize_or([f32::INFINITY, 0.0, 0.0], [0.0, 0.0, 1.0]),
        [0.0, 0.0, 1.0]
    );
    assert_eq!(normalize_or([3.0f64, 0.0, 4.0], [0.0, 0.0, 1.0]), [0.6, 0.0, 0.8]);
}
